//! One playing session of the web game ([`WebGame`]): the keys of the terminal game
//! ([`socnav_goal::Key`]: faster, slower, turn, stop, quit) change the command, each
//! [`WebGame::tick`] steps the world one frame, and episodes follow one another (episode k
//! on `episode_seed(seed, k)`, as the terminal game). Unlike the terminal game, which puts
//! its file in place when the session ends, every finished episode rewrites the whole
//! demonstration file atomically (header and the finished episodes' frames, through a
//! temporary file renamed): the page can be closed, or the server stopped, at any time and
//! only the episode in progress is lost.

use crate::error::WebError;
use serde::Serialize;
use socnav_goal::{
    Command, DemoFrame, DemoWriter, GoalMap, GoalOutcome, GoalWorld, Key, KeyDrive, SensorLayout,
    demo_header, episode_seed,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The map as the page draws it (sent once).
#[derive(Clone, Debug, Serialize)]
pub struct MapView {
    /// Its name.
    pub name: String,
    /// The walls `[xmin, ymin, xmax, ymax]`.
    pub bounds: [f64; 4],
    /// Static polygons.
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// The goal region `[xmin, ymin, xmax, ymax]` and tolerance.
    pub goal_region: [f64; 4],
    /// Goal tolerance, metres.
    pub tolerance: f64,
    /// Robot radius, metres.
    pub robot_radius: f64,
    /// Sensor bearings relative to the heading, radians.
    pub sensor_angles: Vec<f64>,
    /// Sensor range, metres.
    pub range: f64,
    /// Milliseconds per frame the page should tick at.
    pub frame_ms: u64,
}

/// One frame as the page draws it.
#[derive(Clone, Debug, Serialize)]
pub struct FrameView {
    /// Robot `[x, y, heading]`.
    pub robot: [f64; 3],
    /// The goal.
    pub goal: [f64; 2],
    /// Moving obstacles `[x, y, radius]`.
    pub discs: Vec<[f64; 3]>,
    /// The sensors' readings, metres.
    pub readings: Vec<f64>,
    /// The command the next tick sends `(v, omega)`.
    pub command: [f64; 2],
    /// Episode being played (0-based) and how many there are.
    pub episode: u32,
    /// Episodes in the session.
    pub episodes: u32,
    /// Simulated time of the episode, seconds.
    pub time: f64,
    /// Outcomes of the finished episodes.
    pub outcomes: Vec<GoalOutcome>,
    /// Whether the session is over.
    pub finished: bool,
    /// Episodes written to the file so far.
    pub saved: usize,
}

/// One session.
pub struct WebGame {
    map: Arc<GoalMap>,
    layout: SensorLayout,
    world: GoalWorld,
    output: PathBuf,
    episodes: u32,
    seed: u64,
    episode: u32,
    step: u32,
    drive: KeyDrive,
    current: Vec<DemoFrame>,
    saved: Vec<DemoFrame>,
    outcomes: Vec<GoalOutcome>,
    finished: bool,
}

impl WebGame {
    /// A session of `episodes` (at least 1) on `map` from `seed`, recording through
    /// `layout` to `output` (written after each finished episode).
    pub fn new(
        map: Arc<GoalMap>,
        layout: SensorLayout,
        episodes: u32,
        seed: u64,
        output: &Path,
    ) -> Result<Self, WebError> {
        if episodes == 0 {
            return Err(WebError::NoEpisodes);
        }
        let world = GoalWorld::new(Arc::clone(&map), seed);
        Ok(Self {
            map,
            layout,
            world,
            output: output.to_path_buf(),
            episodes,
            seed,
            episode: 0,
            step: 0,
            drive: KeyDrive::default(),
            current: Vec::new(),
            saved: Vec::new(),
            outcomes: Vec::new(),
            finished: false,
        })
    }

    /// The map for the page.
    pub fn map_view(&self, frame_ms: u64) -> MapView {
        let m = &self.map;
        MapView {
            name: m.name.clone(),
            bounds: [
                m.bounds.min.x,
                m.bounds.min.y,
                m.bounds.max.x,
                m.bounds.max.y,
            ],
            polygons: m
                .polygons
                .iter()
                .map(|p| p.iter().map(|v| [v.x, v.y]).collect())
                .collect(),
            goal_region: [m.goal.min.x, m.goal.min.y, m.goal.max.x, m.goal.max.y],
            tolerance: m.goal_spec.tolerance,
            robot_radius: m.robot.radius,
            sensor_angles: self.layout.angles.clone(),
            range: self.layout.range,
            frame_ms,
        }
    }

    /// The current frame for the page.
    pub fn frame_view(&self) -> FrameView {
        let w = &self.world;
        FrameView {
            robot: [w.pose.position.x, w.pose.position.y, w.pose.heading],
            goal: [w.goal.x, w.goal.y],
            discs: w
                .dynamic()
                .discs()
                .iter()
                .map(|d| [d.position.x, d.position.y, d.radius])
                .collect(),
            readings: w.observe(&self.layout).readings,
            command: [self.command().v, self.command().omega],
            episode: self.episode,
            episodes: self.episodes,
            time: w.time,
            outcomes: self.outcomes.clone(),
            finished: self.finished,
            saved: self.outcomes.len(),
        }
    }

    /// Applies a key to the next tick's command (as the terminal game).
    pub fn key(&mut self, k: Key) {
        if self.drive.press(k, &self.map) {
            self.finished = true;
        }
    }

    /// The command the next tick sends.
    pub fn command(&self) -> Command {
        self.drive.command(&self.map)
    }

    /// Whether the session is over.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// One frame: step with the command, keep the frame; after a terminal outcome write
    /// the finished episodes and start the next one (or end the session).
    pub fn tick(&mut self) -> Result<(), WebError> {
        if self.finished {
            return Ok(());
        }
        let observation = self.world.observe(&self.layout);
        let info = self.world.step(self.command());
        self.current.push(DemoFrame {
            episode: self.episode,
            step: self.step,
            observation,
            v: info.command.v,
            omega: info.command.omega,
            outcome: info.outcome,
            executed: None,
            weight: None,
        });
        self.step += 1;
        self.drive.frame_done();
        if info.outcome.is_terminal() {
            self.saved.append(&mut self.current);
            self.outcomes.push(info.outcome);
            self.save()?;
            self.episode += 1;
            self.step = 0;
            self.drive.episode_done();
            if self.episode >= self.episodes {
                self.finished = true;
            } else {
                let seed = episode_seed(self.seed, u64::from(self.episode));
                self.world = GoalWorld::new(Arc::clone(&self.map), seed);
            }
        }
        Ok(())
    }

    /// Rewrites the demonstration file with the finished episodes, atomically.
    fn save(&self) -> Result<(), WebError> {
        let header = demo_header(&self.map, &self.layout, "human");
        let mut w = DemoWriter::create_atomic(&self.output, &header)?;
        for f in &self.saved {
            w.frame(f)?;
        }
        w.finish()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_goal::Demos;

    fn map() -> Arc<GoalMap> {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        Arc::new(GoalMap::load(&path).unwrap())
    }

    #[test]
    fn each_finished_episode_is_on_disk_and_the_one_in_progress_is_not() {
        let dir = std::env::temp_dir().join(format!("socnav-web-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("demos.jsonl");
        let layout = SensorLayout::preset("fan6").unwrap();
        let mut g = WebGame::new(map(), layout, 3, 7, &out).unwrap();
        g.key(Key::Up);
        g.key(Key::Up);
        let mut guard = 0;
        while g.outcomes.is_empty() {
            g.tick().unwrap();
            guard += 1;
            assert!(guard < 10_000);
        }
        let first = Demos::load(&out).unwrap();
        let n = first.frames.len();
        assert!(n > 0 && first.frames.iter().all(|f| f.episode == 0));
        assert!(first.frames.iter().any(|f| f.v > 0.0));
        // A few frames of the second episode: not written yet.
        g.key(Key::Up);
        for _ in 0..3 {
            g.tick().unwrap();
        }
        assert_eq!(Demos::load(&out).unwrap().frames.len(), n);
        assert_eq!(g.frame_view().episode, 1);
        assert!(matches!(
            WebGame::new(map(), SensorLayout::preset("fan6").unwrap(), 0, 0, &out),
            Err(WebError::NoEpisodes)
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
