//! Non-learned robot policies: CrowdNav's ORCA robot and straight-line go-to-goal.

use crate::policy::{ActContext, Decision, RobotPolicy};
use socnav_orca::{AgentState, Simulator, Vector2};
use socnav_sim::OrcaSection;
use socnav_sim::linear_velocity;
use socnav_sim::{Action, Vec2, World};

/// The ORCA robot (CrowdNav's `ORCA` policy driving the robot): the robot is agent 0 of its
/// own RVO2 simulator, the observed humans the others (preferred velocity 0, speed 1);
/// every radius grows by `radius_margin + safety_space`. CrowdNav tests it with
/// safety_space 0 and uses 0.15 for the imitation-learning demonstrator.
#[derive(Clone, Debug)]
pub struct OrcaRobot {
    safety_space: f64,
    multiagent: bool,
    orca: OrcaSection,
    time_step: f64,
    sim: Option<Simulator>,
}

impl OrcaRobot {
    /// An ORCA robot with the given safety space (metres) and ORCA parameters.
    pub fn new(safety_space: f64, orca: OrcaSection, time_step: f64) -> Self {
        Self {
            safety_space,
            multiagent: false,
            orca,
            time_step,
            sim: None,
        }
    }

    /// Whether it counts as a multi-agent policy. CrowdNav's ORCA is not (it gets one human
    /// in train/val episodes), but as an imitation-learning demonstrator it takes the
    /// learner's setting.
    pub fn with_multiagent(mut self, multiagent: bool) -> Self {
        self.multiagent = multiagent;
        self
    }

    fn build(&self, world: &World) -> Simulator {
        let mut sim = Simulator::new(self.time_step as f32);
        world.obstacles().add_to(&mut sim);
        sim
    }
}

impl RobotPolicy for OrcaRobot {
    fn name(&self) -> &str {
        "orca"
    }

    fn multiagent(&self) -> bool {
        self.multiagent
    }

    /// A fresh solver per episode: the kd-tree's agent permutation (which decides exact
    /// neighbour-distance ties) then depends on the episode alone, so results do not depend
    /// on the order episodes are run in. CrowdNav keeps one solver for the whole run.
    fn reset(&mut self, world: &World) {
        self.sim = Some(self.build(world));
    }

    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision {
        let world = ctx.world;
        let mut sim = self.sim.take().unwrap_or_else(|| self.build(world));
        let robot = *world.robot();
        let robot_params = self
            .orca
            .agent_params(robot.radius, self.safety_space, robot.v_pref);
        let n = world.humans().len() + 1;
        if sim.num_agents() != n {
            sim.clear_agents();
            let blank = AgentState {
                position: Vector2::default(),
                velocity: Vector2::default(),
                pref_velocity: Vector2::default(),
                params: robot_params,
            };
            for _ in 0..n {
                sim.add_agent(blank);
            }
        }
        let a = sim.agent_mut(0);
        a.position = robot.position().to_orca();
        a.velocity = robot.velocity().to_orca();
        a.pref_velocity = robot.orca_pref_velocity().to_orca();
        a.params = robot_params;
        for (i, h) in world.human_observations().enumerate() {
            let a = sim.agent_mut(i + 1);
            a.position = h.position().to_orca();
            a.velocity = h.velocity().to_orca();
            a.pref_velocity = Vector2::default();
            a.params =
                self.orca
                    .agent_params(h.radius, self.safety_space, self.orca.others_max_speed);
        }
        let v = Vec2::from_orca(sim.compute_new_velocity(0));
        self.sim = Some(sim);
        Action::Holonomic { vx: v.x, vy: v.y }.into()
    }
}

/// Straight at the goal at v_pref, ignoring everyone (CrowdNav's `linear` policy).
#[derive(Clone, Debug, Default)]
pub struct LinearRobot;

impl RobotPolicy for LinearRobot {
    fn name(&self) -> &str {
        "linear"
    }

    fn multiagent(&self) -> bool {
        false
    }

    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision {
        let v = linear_velocity(ctx.world.robot());
        Action::Holonomic { vx: v.x, vy: v.y }.into()
    }
}
