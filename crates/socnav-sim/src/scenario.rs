//! Scenario sampling: where humans start and go, drawn from the NumPy-compatible stream in
//! exactly CrowdNav's draw order, so a seed gives CrowdNav's scene.
//!
//! Rejection sampling is bounded by `env.max_sampling_attempts` draws per human and
//! position; an infeasible scene (too many humans for the space) is a clear error instead
//! of CrowdNav's endless loop.

use crate::agent::FullState;
use crate::config::{EnvConfig, ScenarioKind};
use crate::crowd::Human;
use crate::error::ScenarioError;
use crate::geometry::Vec2;
use crate::rng::NumpyRandom;
use std::f64::consts::PI;

/// The robot's start state: (0, -circle_radius) facing +y, goal (0, +circle_radius).
pub fn robot_start(config: &EnvConfig) -> FullState {
    let r = config.sim.circle_radius;
    FullState {
        px: 0.0,
        py: -r,
        vx: 0.0,
        vy: 0.0,
        radius: config.robot.radius,
        gx: 0.0,
        gy: r,
        v_pref: config.robot.v_pref,
        theta: PI / 2.0,
    }
}

struct Sampler<'a> {
    config: &'a EnvConfig,
    rng: &'a mut NumpyRandom,
    robot: FullState,
    humans: Vec<Human>,
    scenario: ScenarioKind,
}

impl Sampler<'_> {
    fn new_human(&mut self, randomize: bool) -> FullState {
        let h = &self.config.humans;
        let (mut v_pref, mut radius) = (h.v_pref, h.radius);
        if randomize {
            v_pref = self.rng.uniform(0.5, 1.5);
            radius = self.rng.uniform(0.3, 0.5);
        }
        FullState {
            px: 0.0,
            py: 0.0,
            vx: 0.0,
            vy: 0.0,
            radius,
            gx: 0.0,
            gy: 0.0,
            v_pref,
            theta: 0.0,
        }
    }

    fn others(&self) -> impl Iterator<Item = &FullState> {
        std::iter::once(&self.robot).chain(self.humans.iter().map(|h| &h.state))
    }

    fn crowded(&self, human: usize, what: &'static str) -> ScenarioError {
        ScenarioError::Crowded {
            scenario: self.scenario.name(),
            human,
            what,
            attempts: self.config.env.max_sampling_attempts,
        }
    }

    fn push(&mut self, state: FullState) {
        let policy = self.config.humans.policy;
        self.humans.push(Human { state, policy });
    }

    fn circle_crossing(&mut self) -> Result<(), ScenarioError> {
        let mut s = self.new_human(self.config.env.randomize_attributes);
        let dd = self.config.reward.discomfort_dist;
        let cr = self.config.sim.circle_radius;
        for _ in 0..self.config.env.max_sampling_attempts {
            let angle = self.rng.random() * PI * 2.0;
            let px_noise = (self.rng.random() - 0.5) * s.v_pref;
            let py_noise = (self.rng.random() - 0.5) * s.v_pref;
            let px = cr * angle.cos() + px_noise;
            let py = cr * angle.sin() + py_noise;
            let collide = self.others().any(|a| {
                let min_dist = s.radius + a.radius + dd;
                Vec2::new(px - a.px, py - a.py).norm() < min_dist
                    || Vec2::new(px - a.gx, py - a.gy).norm() < min_dist
            });
            if !collide {
                (s.px, s.py, s.gx, s.gy) = (px, py, -px, -py);
                self.push(s);
                return Ok(());
            }
        }
        Err(self.crowded(self.humans.len(), "start"))
    }

    fn square_crossing(&mut self) -> Result<(), ScenarioError> {
        let mut s = self.new_human(self.config.env.randomize_attributes);
        let dd = self.config.reward.discomfort_dist;
        let w = self.config.sim.square_width;
        let sign = if self.rng.random() > 0.5 { -1.0 } else { 1.0 };
        let attempts = self.config.env.max_sampling_attempts;
        let mut start = None;
        for _ in 0..attempts {
            let px = self.rng.random() * w * 0.5 * sign;
            let py = (self.rng.random() - 0.5) * w;
            if !self
                .others()
                .any(|a| Vec2::new(px - a.px, py - a.py).norm() < s.radius + a.radius + dd)
            {
                start = Some((px, py));
                break;
            }
        }
        (s.px, s.py) = start.ok_or_else(|| self.crowded(self.humans.len(), "start"))?;
        let mut goal = None;
        for _ in 0..attempts {
            let gx = self.rng.random() * w * 0.5 * -sign;
            let gy = (self.rng.random() - 0.5) * w;
            if !self
                .others()
                .any(|a| Vec2::new(gx - a.gx, gy - a.gy).norm() < s.radius + a.radius + dd)
            {
                goal = Some((gx, gy));
                break;
            }
        }
        (s.gx, s.gy) = goal.ok_or_else(|| self.crowded(self.humans.len(), "goal"))?;
        self.push(s);
        Ok(())
    }

    /// CrowdNav's `mixed` rule. The human count comes from the rule, not from `human_num`.
    fn mixed(&mut self) -> Result<(), ScenarioError> {
        const STATIC: [(usize, f64); 6] =
            [(0, 0.05), (1, 0.2), (2, 0.2), (3, 0.3), (4, 0.1), (5, 0.15)];
        const DYNAMIC: [(usize, f64); 5] = [(1, 0.3), (2, 0.3), (3, 0.2), (4, 0.1), (5, 0.1)];
        let is_static = self.rng.random() < 0.2;
        let mut prob = self.rng.random();
        let table: &[(usize, f64)] = if is_static { &STATIC } else { &DYNAMIC };
        let mut count = table.last().map_or(0, |e| e.0);
        for &(key, value) in table {
            if prob - value <= 0.0 {
                count = key;
                break;
            }
            prob -= value;
        }
        if !is_static {
            for i in 0..count {
                if i < 2 {
                    self.circle_crossing()?
                } else {
                    self.square_crossing()?
                }
            }
            return Ok(());
        }
        let dd = self.config.reward.discomfort_dist;
        let (width, height) = (4.0, 8.0);
        if count == 0 {
            // CrowdNav places one motionless human far away so the crowd is never empty.
            let mut s = self.new_human(false);
            (s.px, s.py, s.gx, s.gy) = (0.0, -10.0, 0.0, -10.0);
            self.push(s);
        }
        for _ in 0..count {
            let mut s = self.new_human(false);
            let sign = if self.rng.random() > 0.5 { -1.0 } else { 1.0 };
            let mut placed = false;
            for _ in 0..self.config.env.max_sampling_attempts {
                let px = self.rng.random() * width * 0.5 * sign;
                let py = (self.rng.random() - 0.5) * height;
                if !self
                    .others()
                    .any(|a| Vec2::new(px - a.px, py - a.py).norm() < s.radius + a.radius + dd)
                {
                    (s.px, s.py, s.gx, s.gy) = (px, py, px, py);
                    placed = true;
                    break;
                }
            }
            if !placed {
                return Err(self.crowded(self.humans.len(), "start"));
            }
            self.push(s);
        }
        Ok(())
    }
}

/// Samples the humans of one scene with `human_num` humans (ignored by `mixed`, which
/// draws its own count), drawing from `rng` in CrowdNav's order.
pub fn sample_humans(
    config: &EnvConfig,
    scenario: ScenarioKind,
    human_num: usize,
    rng: &mut NumpyRandom,
) -> Result<Vec<Human>, ScenarioError> {
    let mut s = Sampler {
        config,
        rng,
        robot: robot_start(config),
        humans: Vec::with_capacity(human_num),
        scenario,
    };
    match scenario {
        ScenarioKind::CircleCrossing => (0..human_num).try_for_each(|_| s.circle_crossing())?,
        ScenarioKind::SquareCrossing => (0..human_num).try_for_each(|_| s.square_crossing())?,
        ScenarioKind::Mixed => s.mixed()?,
    }
    Ok(s.humans)
}
