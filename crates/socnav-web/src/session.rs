//! One playing session of the web game ([`WebGame`]): the terminal game's session
//! ([`socnav_goal::GameSession`]: the same keys, ticks and episodes, episode k on
//! `episode_seed(seed, k)`) and the page's views of it. Unlike the terminal game, which puts
//! its file in place when the session ends, every finished episode rewrites the whole
//! demonstration file atomically (header and the finished episodes' frames, through a
//! temporary file renamed): the page can be closed, or the server stopped, at any time and
//! only the episode in progress is lost.

use crate::error::WebError;
use serde::Serialize;
use socnav_goal::{
    Command, DemoFrame, DemoWriter, GameSession, GoalMap, GoalOutcome, Key, SensorLayout,
    demo_header,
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

/// One session: a [`GameSession`] whose finished episodes are written after each one.
pub struct WebGame {
    session: GameSession,
    output: PathBuf,
    /// The frames of the episode in progress.
    current: Vec<DemoFrame>,
    /// The frames of the finished episodes (what the file holds).
    saved: Vec<DemoFrame>,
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
        let session = GameSession::new(map, layout, episodes, seed)?;
        Ok(Self {
            session,
            output: output.to_path_buf(),
            current: Vec::new(),
            saved: Vec::new(),
        })
    }

    /// The map for the page.
    pub fn map_view(&self, frame_ms: u64) -> MapView {
        let m = self.session.map();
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
            sensor_angles: self.session.layout().angles.clone(),
            range: self.session.layout().range,
            frame_ms,
        }
    }

    /// The current frame for the page.
    pub fn frame_view(&self) -> FrameView {
        let s = &self.session;
        let w = &s.world;
        let command = s.command();
        FrameView {
            robot: [w.pose.position.x, w.pose.position.y, w.pose.heading],
            goal: [w.goal.x, w.goal.y],
            discs: w
                .dynamic()
                .discs()
                .iter()
                .map(|d| [d.position.x, d.position.y, d.radius])
                .collect(),
            readings: w.observe(s.layout()).readings,
            command: [command.v, command.omega],
            episode: s.episode,
            episodes: s.episodes(),
            time: w.time,
            outcomes: s.outcomes.clone(),
            finished: s.finished,
            saved: s.outcomes.len(),
        }
    }

    /// Applies a key to the next tick's command (as the terminal game).
    pub fn key(&mut self, k: Key) {
        self.session.key(k);
    }

    /// The command the next tick sends.
    pub fn command(&self) -> Command {
        self.session.command()
    }

    /// Whether the session is over.
    pub fn finished(&self) -> bool {
        self.session.finished
    }

    /// One frame ([`GameSession::tick`]), kept; after a terminal outcome the finished
    /// episodes are written.
    pub fn tick(&mut self) -> Result<(), WebError> {
        if let Some(t) = self.session.tick() {
            self.current.push(t.frame);
            if t.ended_episode {
                self.saved.append(&mut self.current);
                self.save()?;
            }
        }
        Ok(())
    }

    /// Rewrites the demonstration file with the finished episodes, atomically.
    fn save(&self) -> Result<(), WebError> {
        let header = demo_header(self.session.map(), self.session.layout(), "human");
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
        while g.session.outcomes.is_empty() {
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
            Err(WebError::Session(socnav_goal::GameError::NoEpisodes))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
