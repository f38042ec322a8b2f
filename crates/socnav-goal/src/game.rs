//! The demonstrations game without a screen: the [`Key`]s and what they set
//! ([`KeyDrive`]), scripts of keys ([`parse_script`]), and the terminal game [`Game`]: a
//! [`GameSession`] (the rules: each tick steps the world, episodes follow one another on
//! [`crate::episode_seed`]`(seed, k)`) whose frames are appended to the demonstration file,
//! which [`Game::finish`] puts in place atomically. The terminal game (`socnav play`) draws
//! this state; the browser game (socnav-web) plays the same session.

use crate::demos::DemoWriter;
use crate::diff_drive::Command;
use crate::error::GoalError;
use crate::game_session::GameSession;
use crate::map::GoalMap;
use crate::recording::demo_header;
use crate::sensors::SensorLayout;
use crate::world::GoalWorld;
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

/// The keys a script may hold.
pub const SCRIPT_KEYS: &str =
    "u (up), d (down), l (left), r (right), s (stop), q (quit), . (a frame without a key)";

/// What the keys have set: the speed (kept between frames) and a turn (for one frame
/// only; terminals and pages send no key releases). Both the terminal game ([`Game`]) and
/// the browser game (`socnav-web`) drive through it, so a key means the same in both.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KeyDrive {
    v: f64,
    turn: f64,
}

impl KeyDrive {
    /// Applies `k` within `map`'s drive limits; returns whether it asks to quit.
    pub fn press(&mut self, k: Key, map: &GoalMap) -> bool {
        let l = map.robot.limits();
        match k {
            Key::Up => self.v = (self.v + 0.25).min(l.v_max),
            Key::Down => self.v = (self.v - 0.25).max(l.v_min),
            Key::Left => self.turn = 1.0,
            Key::Right => self.turn = -1.0,
            Key::Stop => self.v = 0.0,
            Key::Quit => return true,
        }
        false
    }

    /// The command of the coming frame: the speed, and half the map's largest turn rate
    /// while turning.
    pub fn command(&self, map: &GoalMap) -> Command {
        Command {
            v: self.v,
            omega: self.turn * map.robot.omega_max * 0.5,
        }
    }

    /// After a frame: the turn ends.
    pub fn frame_done(&mut self) {
        self.turn = 0.0;
    }

    /// After an episode: the robot starts the next one at rest.
    pub fn episode_done(&mut self) {
        *self = Self::default();
    }
}

/// Why a game cannot start or a script cannot be played.
#[derive(Debug, thiserror::Error)]
pub enum GameError {
    /// A session of no episodes.
    #[error("episodes must be at least 1")]
    NoEpisodes,
    /// A script character that is no key.
    #[error("unknown key {key:?} at position {position}: allowed {SCRIPT_KEYS}")]
    UnknownKey {
        /// The character.
        key: char,
        /// Its position in the script, 1-based.
        position: usize,
    },
    /// The demonstration file could not be written.
    #[error(transparent)]
    Demos(#[from] GoalError),
}

/// A script, one frame per character: `Some(key)` or `None` for `.`; any other
/// character is refused naming it and its position (1-based).
pub fn parse_script(script: &str) -> Result<Vec<Option<Key>>, GameError> {
    script
        .chars()
        .enumerate()
        .map(|(i, c)| match (c, Key::from_script(c)) {
            (_, Some(k)) => Ok(Some(k)),
            ('.', None) => Ok(None),
            (key, None) => Err(GameError::UnknownKey {
                key,
                position: i + 1,
            }),
        })
        .collect()
}

/// One playing session of the terminal game: a [`GameSession`] whose frames go to the
/// demonstration file as they come.
pub struct Game {
    session: GameSession,
    writer: DemoWriter,
}

impl Game {
    /// Starts a session of `episodes` (at least 1) from `seed`, recording to `output`
    /// (which appears at [`Game::finish`]).
    pub fn new(
        map: Arc<GoalMap>,
        layout: SensorLayout,
        episodes: u32,
        seed: u64,
        output: &Path,
    ) -> Result<Self, GameError> {
        let session = GameSession::new(map, layout, episodes, seed)?;
        let header = demo_header(session.map(), session.layout(), "human");
        let writer = DemoWriter::create_atomic(output, &header)?;
        Ok(Self { session, writer })
    }

    /// The session's state (world, episode, outcomes, whether it is over).
    pub fn session(&self) -> &GameSession {
        &self.session
    }

    /// The map played on.
    pub fn map(&self) -> &Arc<GoalMap> {
        self.session.map()
    }

    /// The sensors recorded (and drawn).
    pub fn layout(&self) -> &SensorLayout {
        self.session.layout()
    }

    /// The current episode's world.
    pub fn world(&self) -> &GoalWorld {
        &self.session.world
    }

    /// True when the session is over (all episodes played, or quit).
    pub fn finished(&self) -> bool {
        self.session.finished
    }

    /// Applies a key to the command of the next tick.
    pub fn key(&mut self, k: Key) {
        self.session.key(k);
    }

    /// The command the next tick will send.
    pub fn command(&self) -> Command {
        self.session.command()
    }

    /// One frame ([`GameSession::tick`]), appended to the file; the file is flushed after
    /// each episode.
    pub fn tick(&mut self) -> Result<(), GameError> {
        if let Some(t) = self.session.tick() {
            self.writer.frame(&t.frame)?;
            if t.ended_episode {
                self.writer.flush()?;
            }
        }
        Ok(())
    }

    /// Plays a parsed script: each entry is one frame (its key first), until the script
    /// or the session ends.
    pub fn play_script(&mut self, script: &[Option<Key>]) -> Result<(), GameError> {
        for k in script {
            if self.finished() {
                break;
            }
            if let Some(k) = k {
                self.key(*k);
            }
            self.tick()?;
        }
        Ok(())
    }

    /// Flushes the demonstration file and puts it in place.
    pub fn finish(&mut self) -> Result<(), GameError> {
        Ok(self.writer.finish()?)
    }

    /// One status line.
    pub fn status(&self) -> String {
        self.session.status()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Demos;

    fn map() -> Arc<GoalMap> {
        Arc::new(
            GoalMap::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml"))
                .unwrap(),
        )
    }

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("socnav-game-{name}-{}.jsonl", std::process::id()))
    }

    #[test]
    fn scripted_keys_record_episodes_whose_demo_file_reloads() {
        let path = temp("auto");
        let mut game = Game::new(map(), SensorLayout::fan6(), 2, 5, &path).unwrap();
        // An autopilot pressing keys: accelerate to 0.75 m/s, steer towards the goal.
        let mut frames = 0;
        while !game.finished() && frames < 2000 {
            let err = game.world().heading_error();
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
        assert!(!path.exists(), "the file appears when the session finishes");
        game.finish().unwrap();
        let outcomes = &game.session().outcomes;
        assert!(game.finished() && outcomes.len() == 2, "{outcomes:?}");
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
        let e = parse_script("uuxq").unwrap_err().to_string();
        assert!(
            e.contains("unknown key 'x' at position 3") && e.contains("u (up)"),
            "{e}"
        );
        assert!(
            parse_script("u u")
                .unwrap_err()
                .to_string()
                .contains("' ' at position 2")
        );
        let path = temp("zero");
        let e = Game::new(map(), SensorLayout::front3(), 0, 0, &path)
            .err()
            .unwrap();
        assert!(matches!(e, GameError::NoEpisodes), "{e}");
        assert!(!path.exists());
    }

    #[test]
    fn quit_key_ends_the_session_and_episode_seeds_wrap() {
        let path = temp("q");
        let mut game = Game::new(map(), SensorLayout::front3(), 3, 0, &path).unwrap();
        game.play_script(&parse_script("uu.l.q.").unwrap()).unwrap();
        assert!(game.finished());
        game.finish().unwrap();
        assert_eq!(Demos::load(&path).unwrap().frames.len(), 5);
        // A session starting at the largest seed goes on with seed 0 (no overflow).
        let mut game = Game::new(map(), SensorLayout::front3(), 2, u64::MAX, &path).unwrap();
        game.key(Key::Up);
        while game.session().episode == 0 {
            game.tick().unwrap();
        }
        let fresh = GoalWorld::new(map(), 0);
        assert_eq!(game.world().goal, fresh.goal);
        let _ = std::fs::remove_file(&path);
    }
}
