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

#[cfg(test)]
mod tests {
    use super::*;

    fn config(lockstep: bool) -> NodeConfig {
        let mut c = NodeConfig::default();
        c.rates.stale_after_s = 0.5;
        c.rates.watchdog_hz = 4.0;
        c.lockstep.enabled = lockstep;
        c.lockstep.wait_s = 1.0;
        c
    }

    #[test]
    fn the_watchdog_stops_a_robot_whose_frames_stopped_at_its_rate() {
        let mut w = Watchdog::new(&config(false));
        let t0 = Instant::now();
        assert_eq!(
            w.due(t0 + Duration::from_secs(9)),
            None,
            "no frame yet: nothing"
        );
        w.frame(t0);
        assert_eq!(w.due(t0 + Duration::from_millis(400)), None);
        let age = w.due(t0 + Duration::from_millis(600)).unwrap();
        assert!((age - 0.6).abs() < 1e-9);
        assert_eq!(
            w.due(t0 + Duration::from_millis(700)),
            None,
            "one stop per period"
        );
        assert!(w.due(t0 + Duration::from_millis(900)).is_some());
        assert!(w.stale(Some(t0), t0 + Duration::from_secs(1)));
        assert!(!w.stale(None, t0 + Duration::from_secs(1)));
        let mut lockstep = Watchdog::new(&config(true));
        lockstep.frame(t0);
        assert_eq!(
            lockstep.due(t0 + Duration::from_secs(9)),
            None,
            "off in lock-step"
        );
    }

    #[test]
    fn the_stamp_gate_holds_a_frame_until_its_odometry_and_goal_arrived() {
        let t = |s: f64| Time::from_secs(s);
        let now = Instant::now();
        let mut g = StampGate::new(&config(true), false);
        assert_eq!(g.check(t(2.0), now, now), Gate::Hold);
        g.odom(t(2.0));
        assert_eq!(
            g.check(t(2.0), now, now),
            Gate::Hold,
            "no goal of that stamp yet"
        );
        g.goal(t(1.0));
        assert_eq!(g.check(t(2.0), now, now), Gate::Hold);
        g.goal(t(2.0));
        assert_eq!(g.check(t(2.0), now, now), Gate::Go);
        match g.check(t(3.0), now, now + Duration::from_secs(2)) {
            Gate::GiveUp(why) => assert!(why.contains("odometry stamped 3.000"), "{why}"),
            other => panic!("{other:?}"),
        }
        let fixed = StampGate::new(&config(true), true);
        let mut fixed = fixed;
        fixed.odom(t(5.0));
        assert_eq!(
            fixed.check(t(5.0), now, now),
            Gate::Go,
            "a fixed goal is not waited for"
        );
        assert_eq!(
            StampGate::new(&config(false), false).check(t(9.0), now, now),
            Gate::Go
        );
    }
}
