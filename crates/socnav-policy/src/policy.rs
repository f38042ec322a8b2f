//! The robot-policy interface every controller implements (baselines now, learned value
//! networks later), so the episode loop, evaluation and rendering treat them alike.

use socnav_sim::{Action, EpisodeLog, HumanPlan, NumpyRandom, PolicyInfo, World};

/// What a policy sees when it decides: the world (for the robot's own state and its
/// observation of the humans), the humans' plan for the step (for one-step look-aheads:
/// `world.lookahead(action)` plus `plan.next_states`), and the scenario stream (CrowdNav's
/// exploring policy draws from it).
pub struct ActContext<'a> {
    /// The current world.
    pub world: &'a World,
    /// The humans' velocities and next states for this step.
    pub plan: &'a HumanPlan,
    /// The scenario stream.
    pub rng: &'a mut NumpyRandom,
}

/// A decision: the command and optional diagnostics for the log.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision {
    /// The command.
    pub action: Action,
    /// Attention weights, action value, ... if the policy has them.
    pub info: Option<PolicyInfo>,
}

impl From<Action> for Decision {
    fn from(action: Action) -> Self {
        Decision { action, info: None }
    }
}

/// A robot controller.
pub trait RobotPolicy: Send {
    /// Short name (`orca`, `linear`, `sarl`, ...), written into episode logs.
    fn name(&self) -> &str;

    /// Whether the policy is trained and evaluated against a whole crowd. CrowdNav gives
    /// single-agent policies (CADRL, ORCA) one human in train/val episodes.
    fn multiagent(&self) -> bool {
        true
    }

    /// Called once after every reset, before the first `act`.
    fn reset(&mut self, _world: &World) {}

    /// Chooses the command for the coming step.
    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision;

    /// Called once when an episode ends, with its log (if one was kept).
    fn episode_end(&mut self, _log: Option<&EpisodeLog>) {}
}
