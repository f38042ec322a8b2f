//! The demonstrations game's input: the player's [`Key`]s, what they set ([`KeyDrive`]:
//! the speed, kept between frames, and a one-frame turn), scripts of keys
//! ([`parse_script`]) and why a game cannot start or a script cannot be played
//! ([`GameError`]). Shared by the terminal game ([`crate::Game`]) and the browser game.

use crate::diff_drive::Command;
use crate::error::GoalError;
use crate::map::GoalMap;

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
/// only; terminals and pages send no key releases). Both the terminal game ([`crate::Game`]) and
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
