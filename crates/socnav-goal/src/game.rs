//! The terminal game without a screen, [`Game`]: a [`GameSession`] (the rules: keys, each
//! tick steps the world, episodes follow one another on [`crate::episode_seed`]`(seed, k)`)
//! whose frames are appended to the demonstration file, which [`Game::finish`] puts in
//! place atomically. `socnav play` draws this state; the browser game (socnav-web) plays
//! the same session. The keys and scripts are in [`crate::game_input`].

use crate::demos::DemoWriter;
use crate::diff_drive::Command;
use crate::game_input::{GameError, Key};
use crate::game_session::GameSession;
use crate::map::GoalMap;
use crate::recording::demo_header;
use crate::sensors::SensorLayout;
use crate::world::GoalWorld;
use std::path::Path;
use std::sync::Arc;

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
    use crate::game_input::parse_script;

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
