//! The demonstrations game without its terminal: keys change the command, each tick steps
//! the world and appends the frame (observation, v, omega, outcome) to the demonstration
//! file, episodes follow one another, and [`Game::render`] draws the scene as text. The
//! terminal front end (`cmd_goal_play`) and the headless tests drive the same state.

use crate::cmd_goal::demo_header;
use socnav_goal::{Command, DemoFrame, DemoWriter, GoalMap, GoalOutcome, GoalWorld, SensorLayout};
use socnav_sim::Vec2;
use std::path::Path;
use std::sync::Arc;

/// A player's input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// Faster (v + 0.25 m/s).
    Up,
    /// Slower (v - 0.25 m/s).
    Down,
    /// Turn left this frame.
    Left,
    /// Turn right this frame.
    Right,
    /// Stop (v = 0).
    Stop,
    /// End the session.
    Quit,
}

impl Key {
    /// Keys of a script: `u` `d` `l` `r` `s` `q`; `.` (or any other character) is a
    /// frame without a key. [`parse_script`] refuses the other characters.
    pub fn from_script(c: char) -> Option<Key> {
        match c {
            'u' => Some(Key::Up),
            'd' => Some(Key::Down),
            'l' => Some(Key::Left),
            'r' => Some(Key::Right),
            's' => Some(Key::Stop),
            'q' => Some(Key::Quit),
            _ => None,
        }
    }
}

/// The keys a `--script` may hold.
pub const SCRIPT_KEYS: &str =
    "u (up), d (down), l (left), r (right), s (stop), q (quit), . (a frame without a key)";

/// A `--script` string, one frame per character: `Some(key)` or `None` for `.`; any
/// other character is refused naming it, its position (1-based) and the allowed keys.
pub fn parse_script(script: &str) -> Result<Vec<Option<Key>>, String> {
    script
        .chars()
        .enumerate()
        .map(|(i, c)| match (c, Key::from_script(c)) {
            (_, Some(k)) => Ok(Some(k)),
            ('.', None) => Ok(None),
            (c, None) => Err(format!(
                "--script: unknown key {c:?} at position {}: allowed {SCRIPT_KEYS}",
                i + 1
            )),
        })
        .collect()
}

/// One playing session.
pub struct Game {
    map: Arc<GoalMap>,
    /// The current episode's world.
    pub world: GoalWorld,
    layout: SensorLayout,
    writer: DemoWriter,
    /// Episode being played (0-based).
    pub episode: u32,
    episodes: u32,
    seed: u64,
    v: f64,
    turn: f64,
    step: u32,
    /// Outcomes of finished episodes.
    pub outcomes: Vec<GoalOutcome>,
    /// True when the session is over (all episodes played, or quit).
    pub finished: bool,
}

impl Game {
    /// Starts a session writing to `output`.
    pub fn new(
        map: Arc<GoalMap>,
        layout: SensorLayout,
        episodes: u32,
        seed: u64,
        output: &Path,
    ) -> anyhow::Result<Self> {
        if episodes == 0 {
            anyhow::bail!("--episodes must be at least 1");
        }
        let writer = DemoWriter::create(output, &demo_header(&map, &layout, "human"))?;
        let world = GoalWorld::new(Arc::clone(&map), seed);
        Ok(Self {
            map,
            world,
            layout,
            writer,
            episode: 0,
            episodes,
            seed,
            v: 0.0,
            turn: 0.0,
            step: 0,
            outcomes: Vec::new(),
            finished: false,
        })
    }

    /// Applies a key to the command of the next tick.
    pub fn key(&mut self, k: Key) {
        let l = self.map.robot.limits();
        match k {
            Key::Up => self.v = (self.v + 0.25).min(l.v_max),
            Key::Down => self.v = (self.v - 0.25).max(l.v_min),
            Key::Left => self.turn = 1.0,
            Key::Right => self.turn = -1.0,
            Key::Stop => self.v = 0.0,
            Key::Quit => self.finished = true,
        }
    }

    /// The command the next tick will send.
    pub fn command(&self) -> Command {
        Command {
            v: self.v,
            omega: self.turn * self.map.robot.omega_max * 0.5,
        }
    }

    /// One frame: step with the current command, record it, start the next episode after
    /// a terminal outcome. Turning lasts one frame (terminals send no key releases).
    pub fn tick(&mut self) -> anyhow::Result<()> {
        if self.finished {
            return Ok(());
        }
        let observation = self.world.observe(&self.layout);
        let info = self.world.step(self.command());
        self.writer.frame(&DemoFrame {
            episode: self.episode,
            step: self.step,
            observation,
            v: info.command.v,
            omega: info.command.omega,
            outcome: info.outcome,
            executed: None,
            weight: None,
        })?;
        self.step += 1;
        self.turn = 0.0;
        if info.outcome.is_terminal() {
            self.writer.flush()?;
            self.outcomes.push(info.outcome);
            self.episode += 1;
            self.step = 0;
            self.v = 0.0;
            if self.episode >= self.episodes {
                self.finished = true;
            } else {
                self.world = GoalWorld::new(
                    Arc::clone(&self.map),
                    self.seed.wrapping_add(self.episode as u64),
                );
            }
        }
        Ok(())
    }

    /// Flushes the demonstration file.
    pub fn finish(&mut self) -> anyhow::Result<()> {
        self.writer.flush()?;
        Ok(())
    }

    /// The scene as `rows` lines of `cols` characters: `#` walls and obstacles, `o`
    /// moving obstacles, `G` the goal, `.` sensor rays, the robot as an arrow.
    pub fn render(&self, cols: usize, rows: usize) -> Vec<String> {
        let (cols, rows) = (cols.max(4), rows.max(4));
        let b = self.map.bounds;
        let size = b.max - b.min;
        // Terminal cells are about twice as tall as wide.
        let scale = (size.x / cols as f64)
            .max(size.y * 0.5 / rows as f64)
            .max(1e-9);
        let (w, h) = (
            ((size.x / scale).ceil() as usize).clamp(1, cols),
            ((size.y / (2.0 * scale)).ceil() as usize).clamp(1, rows),
        );
        let mut g = vec![vec![' '; w]; h];
        let cell = |p: Vec2| -> Option<(usize, usize)> {
            let c = ((p.x - b.min.x) / scale).floor();
            let r = ((b.max.y - p.y) / (2.0 * scale)).floor();
            (c >= 0.0 && r >= 0.0 && (c as usize) < w && (r as usize) < h)
                .then_some((r as usize, c as usize))
        };
        for (r, row) in g.iter_mut().enumerate() {
            for (c, ch) in row.iter_mut().enumerate() {
                let p = Vec2::new(
                    b.min.x + (c as f64 + 0.5) * scale,
                    b.max.y - (r as f64 + 0.5) * 2.0 * scale,
                );
                if r == 0
                    || c == 0
                    || r + 1 == h
                    || c + 1 == w
                    || self
                        .map
                        .polygons
                        .iter()
                        .any(|poly| socnav_sim::geometry::point_in_polygon(p, poly))
                {
                    *ch = '#';
                }
            }
        }
        let pose = self.world.pose;
        let offsets = self.layout.sweep_offsets();
        let obs = self.world.observe(&self.layout);
        for (a, reading) in self.layout.angles.iter().zip(&obs.readings) {
            let mid = offsets[offsets.len() / 2];
            let th = pose.heading + a + mid;
            let dir = Vec2::new(th.cos(), th.sin());
            let start = pose.position + dir * self.map.robot.radius;
            let n = ((reading / scale).ceil() as usize).max(1);
            for k in 1..=n {
                if let Some((r, c)) = cell(start + dir * (reading * k as f64 / n as f64))
                    && g[r][c] == ' '
                {
                    g[r][c] = '.';
                }
            }
        }
        for d in self.world.dynamic().discs() {
            if let Some((r, c)) = cell(d.position) {
                g[r][c] = 'o';
            }
        }
        if let Some((r, c)) = cell(self.world.goal) {
            g[r][c] = 'G';
        }
        if let Some((r, c)) = cell(pose.position) {
            let arrows = ['>', '/', '^', '\\', '<', '/', 'v', '\\'];
            let k = ((pose.heading.rem_euclid(std::f64::consts::TAU)
                / (std::f64::consts::TAU / 8.0))
                .round() as usize)
                % 8;
            g[r][c] = arrows[k];
        }
        g.into_iter().map(|row| row.into_iter().collect()).collect()
    }

    /// One status line.
    pub fn status(&self) -> String {
        let c = self.command();
        format!(
            "episode {}/{}  t {:.1} s  v {:.2} m/s  omega {:+.2} rad/s  goal {:.2} m  done: {} reached / {}",
            (self.episode + 1).min(self.episodes),
            self.episodes,
            self.world.time,
            c.v,
            c.omega,
            self.world.goal_distance(),
            self.outcomes
                .iter()
                .filter(|o| **o == GoalOutcome::Reached)
                .count(),
            self.outcomes.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_goal::Demos;

    fn map() -> Arc<GoalMap> {
        Arc::new(
            GoalMap::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml"))
                .unwrap(),
        )
    }

    #[test]
    fn scripted_keys_record_episodes_whose_demo_file_reloads() {
        let path = std::env::temp_dir().join(format!("socnav-game-{}.jsonl", std::process::id()));
        let mut game = Game::new(map(), SensorLayout::fan6(), 2, 5, &path).unwrap();
        // An autopilot pressing keys: accelerate to 0.75 m/s, steer towards the goal.
        let mut frames = 0;
        while !game.finished && frames < 2000 {
            let err = game.world.heading_error();
            if game.command().v < 0.75 {
                game.key(Key::Up);
            }
            if err > 0.15 {
                game.key(Key::Left);
            } else if err < -0.15 {
                game.key(Key::Right);
            }
            game.tick().unwrap();
            frames += 1;
        }
        game.finish().unwrap();
        assert!(
            game.finished && game.outcomes.len() == 2,
            "{:?}",
            game.outcomes
        );
        let demos = Demos::load(&path).unwrap();
        assert_eq!(demos.header.source, "human");
        assert_eq!(demos.episodes(), 2);
        assert_eq!(demos.frames.len(), frames);
        assert!(demos.frames.last().unwrap().outcome.is_terminal());
        assert!(
            demos.frames.iter().any(|f| f.omega != 0.0) && demos.frames.iter().any(|f| f.v > 0.5)
        );
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn scripts_with_unknown_keys_are_refused_naming_key_position_and_allowed_keys() {
        assert_eq!(
            parse_script("u.q").unwrap(),
            [Some(Key::Up), None, Some(Key::Quit)]
        );
        let e = parse_script("uuxq").unwrap_err();
        assert!(
            e.contains("unknown key 'x' at position 3") && e.contains("u (up)"),
            "{e}"
        );
        assert!(
            parse_script("u u")
                .unwrap_err()
                .contains("' ' at position 2")
        );
        let path = std::env::temp_dir().join(format!("socnav-game-0-{}.jsonl", std::process::id()));
        let e = Game::new(map(), SensorLayout::front3(), 0, 0, &path)
            .err()
            .unwrap();
        assert!(
            e.to_string().contains("--episodes must be at least 1"),
            "{e}"
        );
    }

    #[test]
    fn quit_key_ends_session_and_render_shows_robot_goal_and_walls() {
        let path = std::env::temp_dir().join(format!("socnav-game-q-{}.jsonl", std::process::id()));
        let mut game = Game::new(map(), SensorLayout::front3(), 3, 0, &path).unwrap();
        let lines = game.render(60, 20);
        let text = lines.join("\n");
        assert!(
            text.contains('G') && text.contains('#') && text.contains('.'),
            "{text}"
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 60) && lines.len() <= 20);
        for c in "uu.l.q".chars() {
            if let Some(k) = Key::from_script(c) {
                game.key(k);
            }
            game.tick().unwrap();
        }
        assert!(game.finished);
        game.finish().unwrap();
        assert_eq!(Demos::load(&path).unwrap().frames.len(), 5);
        let _ = std::fs::remove_file(&path);
    }
}
