//! Human motion: computes every human's velocity for the coming step from the current
//! state, once per step.
//!
//! CrowdNav gives each human its own RVO2 simulator holding the human, the other humans and
//! (when visible) the robot, and keeps only that human's new velocity. An agent's ORCA
//! solution depends on the others' positions, velocities and radii only, so one shared
//! solve of all humans gives the same velocities (up to the order of exactly tied
//! neighbour distances) at a fraction of the cost. Inputs are rounded to float32 as
//! Python-RVO2 does, outputs widened back to f64.

use crate::agent::FullState;
use crate::config::{HumanPolicyKind, OrcaSection};
use crate::geometry::Vec2;
use crate::obstacles::Obstacles;
use socnav_orca::{AgentState, Simulator, Vector2};

/// A human: its state and motion model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Human {
    /// Full state (goal and v_pref included).
    pub state: FullState,
    /// How it moves.
    pub policy: HumanPolicyKind,
}

/// Reusable ORCA solver for the crowd (one simulator, agents updated in place).
#[derive(Clone, Debug)]
pub struct CrowdSolver {
    sim: Simulator,
    orca: OrcaSection,
}

impl CrowdSolver {
    /// A solver with the given static obstacles.
    pub fn new(time_step: f64, orca: &OrcaSection, obstacles: &Obstacles) -> Self {
        let mut sim = Simulator::new(time_step as f32);
        obstacles.add_to(&mut sim);
        Self {
            sim,
            orca: orca.clone(),
        }
    }

    /// Writes each human's velocity for the coming step into `out` (cleared first).
    /// `robot` is `Some` when humans can see the robot.
    pub fn plan(&mut self, humans: &[Human], robot: Option<&FullState>, out: &mut Vec<Vec2>) {
        out.clear();
        let any_orca = humans.iter().any(|h| h.policy == HumanPolicyKind::Orca);
        if any_orca {
            let n = humans.len() + usize::from(robot.is_some());
            if self.sim.num_agents() != n {
                self.sim.clear_agents();
                for _ in 0..n {
                    self.sim.add_agent(AgentState {
                        position: Vector2::default(),
                        velocity: Vector2::default(),
                        pref_velocity: Vector2::default(),
                        params: self.orca.agent_params(0.0, 0.0, 0.0),
                    });
                }
            }
            for (i, h) in humans.iter().enumerate() {
                let params = self.orca.agent_params(h.state.radius, 0.0, h.state.v_pref);
                let agent = self.sim.agent_mut(i);
                agent.position = h.state.position().to_orca();
                agent.velocity = h.state.velocity().to_orca();
                agent.pref_velocity = h.state.orca_pref_velocity().to_orca();
                agent.params = params;
            }
            if let Some(r) = robot {
                let params = self
                    .orca
                    .agent_params(r.radius, 0.0, self.orca.others_max_speed);
                let agent = self.sim.agent_mut(humans.len());
                agent.position = r.position().to_orca();
                agent.velocity = r.velocity().to_orca();
                agent.pref_velocity = Vector2::default();
                agent.params = params;
            }
            self.sim.compute_new_velocities();
        }
        for (i, h) in humans.iter().enumerate() {
            let v = match h.policy {
                HumanPolicyKind::Orca => Vec2::from_orca(self.sim.new_velocity(i)),
                HumanPolicyKind::Linear => linear_velocity(&h.state),
                HumanPolicyKind::Static => Vec2::ZERO,
            };
            out.push(v);
        }
    }
}

/// CrowdNav's `linear` policy: straight at the goal at v_pref (through atan2, cos, sin).
pub fn linear_velocity(s: &FullState) -> Vec2 {
    let theta = (s.gy - s.py).atan2(s.gx - s.px);
    Vec2::new(theta.cos() * s.v_pref, theta.sin() * s.v_pref)
}
