//! The demonstrations game's rules, with no screen and no file: [`Key`]s change the
//! command through a [`KeyDrive`], each [`GameSession::tick`] steps the world one frame and
//! returns the frame to record, and episodes follow one another (episode k on
//! [`episode_seed`]`(seed, k)`, the robot starting each at rest).
//!
//! The terminal game ([`crate::Game`], writing each frame as it comes) and the browser
//! game (socnav-web's `WebGame`, rewriting the file after each episode) are this session
//! plus their way of recording, so a key and a tick mean the same in both.

use crate::demos::DemoFrame;
use crate::diff_drive::Command;
use crate::episode::episode_seed;
use crate::game_input::{GameError, Key, KeyDrive};
use crate::map::GoalMap;
use crate::sensors::SensorLayout;
use crate::world::{GoalOutcome, GoalWorld};
use std::sync::Arc;

/// One playing session's state.
pub struct GameSession {
    map: Arc<GoalMap>,
    layout: SensorLayout,
    /// The current episode's world.
    pub world: GoalWorld,
    /// Episode being played (0-based).
    pub episode: u32,
    episodes: u32,
    seed: u64,
    drive: KeyDrive,
    step: u32,
    /// Outcomes of finished episodes.
    pub outcomes: Vec<GoalOutcome>,
    /// True when the session is over (all episodes played, or quit).
    pub finished: bool,
}

/// What one tick did: the frame to record, and whether it ended an episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    /// The observation before the step, the command sent and the step's outcome.
    pub frame: DemoFrame,
    /// The frame's outcome was terminal (the next frame, if any, is a new episode's).
    pub ended_episode: bool,
}

impl GameSession {
    /// A session of `episodes` (at least 1) on `map` from `seed`, observed through
    /// `layout`.
    pub fn new(
        map: Arc<GoalMap>,
        layout: SensorLayout,
        episodes: u32,
        seed: u64,
    ) -> Result<Self, GameError> {
        if episodes == 0 {
            return Err(GameError::NoEpisodes);
        }
        let world = GoalWorld::new(Arc::clone(&map), seed);
        Ok(Self {
            map,
            layout,
            world,
            episode: 0,
            episodes,
            seed,
            drive: KeyDrive::default(),
            step: 0,
            outcomes: Vec::new(),
            finished: false,
        })
    }

    /// The map played on.
    pub fn map(&self) -> &Arc<GoalMap> {
        &self.map
    }

    /// The sensors recorded (and drawn).
    pub fn layout(&self) -> &SensorLayout {
        &self.layout
    }

    /// Episodes in the session.
    pub fn episodes(&self) -> u32 {
        self.episodes
    }

    /// Applies a key to the command of the next tick.
    pub fn key(&mut self, k: Key) {
        if self.drive.press(k, &self.map) {
            self.finished = true;
        }
    }

    /// The command the next tick will send.
    pub fn command(&self) -> Command {
        self.drive.command(&self.map)
    }

    /// One frame: step with the current command; after a terminal outcome start the next
    /// episode (or end the session). Turning lasts one frame (terminals and pages send no
    /// key releases). `None` once the session is over.
    pub fn tick(&mut self) -> Option<Tick> {
        if self.finished {
            return None;
        }
        let observation = self.world.observe(&self.layout);
        let info = self.world.step(self.command());
        let frame = DemoFrame::executed_step(self.episode, self.step, observation, &info);
        self.step += 1;
        self.drive.frame_done();
        let ended_episode = info.outcome.is_terminal();
        if ended_episode {
            self.outcomes.push(info.outcome);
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
        Some(Tick {
            frame,
            ended_episode,
        })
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
    use std::path::Path;

    #[test]
    fn a_session_numbers_its_frames_and_starts_each_episode_on_its_seed() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        let map = Arc::new(GoalMap::load(&path).unwrap());
        let mut s = GameSession::new(Arc::clone(&map), SensorLayout::front3(), 2, 9).unwrap();
        s.key(Key::Up);
        let mut steps = 0;
        let first = loop {
            let t = s.tick().unwrap();
            assert_eq!((t.frame.episode, t.frame.step), (0, steps));
            steps += 1;
            assert!(steps < 100_000, "the episode never ended");
            if t.ended_episode {
                break t;
            }
        };
        assert!(first.frame.outcome.is_terminal());
        assert_eq!((s.episode, s.outcomes.len()), (1, 1));
        assert_eq!(s.command().v, 0.0, "the next episode starts at rest");
        assert_eq!(s.world.goal, GoalWorld::new(map, episode_seed(9, 1)).goal);
        s.key(Key::Quit);
        assert!(s.finished && s.tick().is_none());
    }
}
