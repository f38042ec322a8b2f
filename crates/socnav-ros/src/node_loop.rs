//! What both nodes' message loops share: shutdown on SIGINT/SIGTERM ([`Shutdown`]),
//! reporting to stderr ([`Reporter`]), the staleness watchdog ([`Watchdog`]) and the
//! lock-step gate ([`StampGate`]) that holds a sensor frame until the odometry and goal
//! of its stamp have arrived.

use crate::config::NodeConfig;
use crate::msgs::Time;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Set by SIGINT or SIGTERM (or by hand): the loop then publishes a stop and returns.
#[derive(Clone, Debug, Default)]
pub struct Shutdown(Arc<AtomicBool>);

impl Shutdown {
    /// A flag raised by SIGINT and SIGTERM.
    pub fn on_signals() -> std::io::Result<Self> {
        let s = Self::default();
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register(sig, Arc::clone(&s.0))?;
        }
        Ok(s)
    }

    /// Raises it.
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether it was raised.
    pub fn raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// Where reports go: stderr, one line each, prefixed with the node's name.
pub struct Reporter {
    prefix: String,
    count: u64,
}

impl Reporter {
    /// Reports as `name`.
    pub fn new(name: &str) -> Self {
        Self {
            prefix: name.to_string(),
            count: 0,
        }
    }

    /// Reports `what`.
    pub fn report(&mut self, what: &str) {
        self.count += 1;
        eprintln!("{}: {what}", self.prefix);
    }

    /// Reports so far.
    pub fn count(&self) -> u64 {
        self.count
    }
}

/// Stops a robot whose sensor frames stopped coming: after `stale_after` without a
/// frame (once one has come), a stop every `period`.
pub struct Watchdog {
    stale_after: Duration,
    period: Duration,
    last_frame: Option<Instant>,
    last_stop: Option<Instant>,
    enabled: bool,
}

impl Watchdog {
    /// The watchdog of `config` (off in lock-step).
    pub fn new(config: &NodeConfig) -> Self {
        Self {
            stale_after: Duration::from_secs_f64(config.rates.stale_after_s),
            period: Duration::from_secs_f64(1.0 / config.rates.watchdog_hz),
            last_frame: None,
            last_stop: None,
            enabled: !config.lockstep.enabled,
        }
    }

    /// How long the loop may sleep.
    pub fn period(&self) -> Duration {
        self.period
    }

    /// A frame arrived.
    pub fn frame(&mut self, now: Instant) {
        self.last_frame = Some(now);
        self.last_stop = None;
    }

    /// `Some(seconds since the last frame)` when a stop is due now.
    pub fn due(&mut self, now: Instant) -> Option<f64> {
        let last = self.last_frame?;
        let age = now.duration_since(last);
        if !self.enabled || age < self.stale_after {
            return None;
        }
        if self
            .last_stop
            .is_some_and(|t| now.duration_since(t) < self.period)
        {
            return None;
        }
        self.last_stop = Some(now);
        Some(age.as_secs_f64())
    }

    /// Whether an input that arrived at `at` is stale at `now`.
    pub fn stale(&self, at: Option<Instant>, now: Instant) -> bool {
        self.enabled && at.is_some_and(|t| now.duration_since(t) >= self.stale_after)
    }
}

/// The lock-step gate: a frame stamped `t` may be acted on once the odometry stamped at
/// or after `t` (and the goal, unless it is fixed) has been handled.
#[derive(Clone, Debug)]
pub struct StampGate {
    enabled: bool,
    wait: Duration,
    fixed_goal: bool,
    odom: Option<Time>,
    goal: Option<Time>,
}

/// What to do with a held frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Gate {
    /// Act on it now.
    Go,
    /// Keep holding it.
    Hold,
    /// Give it up (stop the robot) for this reason.
    GiveUp(String),
}

impl StampGate {
    /// The gate of `config` (`fixed_goal`: no goal topic to wait for).
    pub fn new(config: &NodeConfig, fixed_goal: bool) -> Self {
        Self {
            enabled: config.lockstep.enabled,
            wait: Duration::from_secs_f64(config.lockstep.wait_s),
            fixed_goal,
            odom: None,
            goal: None,
        }
    }

    /// Odometry stamped `t` was handled.
    pub fn odom(&mut self, t: Time) {
        self.odom = Some(t);
    }

    /// A goal stamped `t` was handled.
    pub fn goal(&mut self, t: Time) {
        self.goal = Some(t);
    }

    /// The gate for a frame stamped `t` that arrived at `arrived`.
    pub fn check(&self, t: Time, arrived: Instant, now: Instant) -> Gate {
        if !self.enabled {
            return Gate::Go;
        }
        let odom_ok = self.odom.is_some_and(|o| o >= t);
        let goal_ok = self.fixed_goal || self.goal.is_some_and(|g| g >= t);
        if odom_ok && goal_ok {
            Gate::Go
        } else if now.duration_since(arrived) >= self.wait {
            Gate::GiveUp(format!(
                "lock-step: no {} stamped {:.3} s within {} s of the frame",
                if odom_ok { "goal" } else { "odometry" },
                t.secs(),
                self.wait.as_secs_f64()
            ))
        } else {
            Gate::Hold
        }
    }
}
