//! [`CrowdNavEnv`]: CrowdNav's `CrowdSim-v0` as a Gymnasium-shaped environment over
//! `socnav_sim::CrowdEnv`, with declared spaces, `terminated` / `truncated` kept apart and
//! the named reward vector beside CrowdNav's scalar reward.
//!
//! A step is the episode runner's (`socnav_policy::run_episode`): the humans are planned
//! once from the current state and the command is applied with that plan. The plan is
//! kept between [`CrowdNavEnv::lookahead`] and the following step, so looking ahead does
//! not change the trajectory (ORCA's kd-tree carries state from solve to solve).

use crate::action::{CrowdActions, EnvAction};
use crate::crowdnav_options::{CrowdNavOptions, ResetRequest};
use crate::env::{Env, StepResult};
use crate::error::{EnvError, check_len};
use crate::observation::ObservationLayout;
use crate::space::Space;
use socnav_policy::{ActContext, Decision, RobotPolicy};
use socnav_sim::{
    Action, CaseId, CrowdEnv, EnvConfig, HumanPlan, NumpyRandom, Outcome, Phase, ResetOptions,
    RewardVector, World,
};

/// What a step ended in, in CrowdNav's `info` vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Event {
    /// The robot reached its goal (terminated).
    ReachGoal,
    /// The robot hit a human or an obstacle (terminated).
    Collision,
    /// The time limit was reached (truncated).
    Timeout,
    /// The robot came closer to a human than the discomfort distance.
    Danger,
    /// Nothing notable.
    Nothing,
}

impl Event {
    /// The event of an outcome.
    pub fn of(outcome: &Outcome) -> Self {
        match outcome {
            Outcome::ReachGoal => Event::ReachGoal,
            Outcome::Collision { .. } => Event::Collision,
            Outcome::Timeout => Event::Timeout,
            Outcome::Danger { .. } => Event::Danger,
            Outcome::Nothing => Event::Nothing,
        }
    }

    /// CrowdNav's name (`reach_goal`, `collision`, `timeout`, `danger`, `nothing`).
    pub fn name(self) -> &'static str {
        match self {
            Event::ReachGoal => "reach_goal",
            Event::Collision => "collision",
            Event::Timeout => "timeout",
            Event::Danger => "danger",
            Event::Nothing => "nothing",
        }
    }
}

/// A CrowdNav step's diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrowdInfo {
    /// What the step ended in.
    pub event: Event,
    /// Closest robot–human gap during the step, metres (infinite without humans,
    /// negative on collision).
    pub dmin: f64,
    /// The simulator's outcome (with the collider or the danger gap).
    pub outcome: Outcome,
}

/// A CrowdNav step.
pub type CrowdStep = StepResult<CrowdInfo, RewardVector>;

/// The step of a transition: terminated on goal or collision, truncated on timeout.
pub(crate) fn crowd_step(t: &socnav_sim::Transition) -> CrowdStep {
    StepResult {
        reward: t.reward,
        reward_vector: t.reward_vector,
        terminated: matches!(t.outcome, Outcome::ReachGoal | Outcome::Collision { .. }),
        truncated: t.outcome == Outcome::Timeout,
        info: CrowdInfo {
            event: Event::of(&t.outcome),
            dmin: t.d_min,
            outcome: t.outcome,
        },
    }
}

/// CrowdNav's crowd-navigation task as a Gymnasium-shaped environment.
#[derive(Clone, Debug)]
pub struct CrowdNavEnv {
    pub(crate) env: CrowdEnv,
    pub(crate) options: CrowdNavOptions,
    pub(crate) layout: ObservationLayout,
    pub(crate) actions: CrowdActions,
    /// The humans' plan for the coming step, valid while `plan_fresh`.
    pub(crate) plan: HumanPlan,
    pub(crate) plan_fresh: bool,
    /// An episode is running (reset done, not yet ended).
    pub(crate) running: bool,
}

impl CrowdNavEnv {
    /// An environment for `config` (validated here) presented as `options` says.
    pub fn new(config: EnvConfig, options: CrowdNavOptions) -> Result<Self, EnvError> {
        let max_humans = options.resolved_max_humans(&config)?;
        let env = CrowdEnv::new(config)?;
        let kinematics = env.config().robot.kinematics;
        Ok(Self {
            layout: ObservationLayout::new(options.observation, kinematics, max_humans),
            actions: CrowdActions::new(options.action, env.config()),
            env,
            options,
            plan: HumanPlan::default(),
            plan_fresh: false,
            running: false,
        })
    }

    /// The options.
    pub fn options(&self) -> &CrowdNavOptions {
        &self.options
    }

    /// The simulator configuration.
    pub fn config(&self) -> &EnvConfig {
        self.env.config()
    }

    /// The observation writer (space, padding).
    pub fn layout(&self) -> &ObservationLayout {
        &self.layout
    }

    /// The action space and CrowdNav's discrete set.
    pub fn actions(&self) -> &CrowdActions {
        &self.actions
    }

    /// The current world.
    pub fn world(&self) -> &World {
        self.env.world()
    }

    /// The wrapped simulator environment (case counters, scenario stream).
    pub fn crowd_env(&self) -> &CrowdEnv {
        &self.env
    }

    /// The case of the last reset.
    pub fn case(&self) -> Option<CaseId> {
        self.env.case()
    }

    /// Number of cases of a phase.
    pub fn case_count(&self, phase: Phase) -> u64 {
        self.env.case_count(phase)
    }

    /// True while an episode runs (after a reset, until a step ends it).
    pub fn is_running(&self) -> bool {
        self.running
    }

    /// Draws the scene `request` asks for (see [`ResetRequest`] for what `seed` means)
    /// and writes its first observation into `obs`.
    pub fn reset_into(
        &mut self,
        request: ResetRequest,
        obs: &mut [f32],
    ) -> Result<CaseId, EnvError> {
        check_len("observation", self.layout.len(), obs.len())?;
        let case = match (request.case, request.seed) {
            (Some(c), _) => Some(c),
            (None, Some(seed)) => {
                let mut counters = self.env.counters();
                counters[phase_index(request.phase)] = seed % self.env.case_count(request.phase);
                self.env.set_counters(counters);
                None
            }
            (None, None) => None,
        };
        self.running = false;
        self.plan_fresh = false;
        let id = self.env.reset(ResetOptions {
            phase: request.phase,
            case,
            multiagent: self.options.multiagent,
        })?;
        self.running = true;
        self.write_observation(obs);
        Ok(id)
    }

    /// [`CrowdNavEnv::reset_into`] into a new buffer.
    pub fn reset(&mut self, request: ResetRequest) -> Result<(Vec<f32>, CaseId), EnvError> {
        let mut obs = vec![0.0; self.layout.len()];
        let id = self.reset_into(request, &mut obs)?;
        Ok((obs, id))
    }

    /// Writes the current world's observation into `obs` (of the layout's length).
    pub fn write_observation(&self, obs: &mut [f32]) {
        let world = self.env.world();
        self.layout
            .write(world.robot(), world.human_observations(), obs);
    }

    /// What `policy` (a scripted robot or a trained value network) does in the coming
    /// step, deciding on the humans' plan that the step will use (computed once and shared
    /// with [`CrowdNavEnv::lookahead`] and the step). Its `reset` is called on every
    /// decision at time 0 (once per episode when a driver decides once per step). `rng` is the stream an exploring policy draws from.
    pub fn decide(
        &mut self,
        policy: &mut dyn RobotPolicy,
        rng: &mut NumpyRandom,
    ) -> Result<Decision, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset);
        }
        if self.env.world().time() == 0.0 {
            policy.reset(self.env.world());
        }
        self.ensure_plan();
        Ok(policy.act(&mut ActContext {
            world: self.env.world(),
            plan: &self.plan,
            rng,
        }))
    }

    /// Steps with a simulator command outside the declared action space (a scripted
    /// robot's velocity, e.g. ORCA's, in a discrete-action env); otherwise as
    /// [`Env::step_into`].
    pub fn step_command_into(
        &mut self,
        command: Action,
        obs: &mut [f32],
    ) -> Result<CrowdStep, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset);
        }
        check_len("observation", self.layout.len(), obs.len())?;
        let values = command.components();
        if !values.iter().all(|v| v.is_finite()) {
            return Err(EnvError::ActionNotFinite { values });
        }
        let holonomic = matches!(command, Action::Holonomic { .. });
        if holonomic != (self.env.config().robot.kinematics == socnav_sim::Kinematics::Holonomic) {
            return Err(EnvError::ActionKind {
                expected: self.env.config().robot.kinematics.name(),
                got: if holonomic { "holonomic" } else { "unicycle" },
            });
        }
        self.ensure_plan();
        let t = self.env.world_mut().apply(&self.plan, command);
        self.plan_fresh = false;
        let step = crowd_step(&t);
        self.running = !step.done();
        self.write_observation(obs);
        Ok(step)
    }

    /// The action of the declared space closest in meaning to `command`: its index when
    /// the space is discrete and `command` is one of its actions, else the continuous
    /// pair (`None` for a discrete space without it: step it with
    /// [`CrowdNavEnv::step_command_into`]).
    pub fn env_action_of(&self, command: Action) -> Option<EnvAction> {
        match self.options.action {
            crate::action::ActionKind::Discrete => self
                .actions
                .discrete_set()
                .iter()
                .position(|a| *a == command)
                .map(EnvAction::Discrete),
            crate::action::ActionKind::Continuous => {
                Some(EnvAction::Continuous(command.components()))
            }
        }
    }

    /// Makes sure the plan of the coming step is computed (once per step).
    pub(crate) fn ensure_plan(&mut self) {
        if !self.plan_fresh {
            self.env.world_mut().plan_into(&mut self.plan);
            self.plan_fresh = true;
        }
    }
}

/// The index of `phase` in `CrowdEnv::counters` (train, val, test).
fn phase_index(phase: Phase) -> usize {
    match phase {
        Phase::Train => 0,
        Phase::Val => 1,
        Phase::Test => 2,
    }
}

impl Env for CrowdNavEnv {
    type ResetInfo = CaseId;
    type Info = CrowdInfo;
    type RewardVector = RewardVector;

    fn observation_space(&self) -> &Space {
        self.layout.space()
    }

    fn action_space(&self) -> &Space {
        self.actions.space()
    }

    fn check_action(&self, action: EnvAction) -> Result<(), EnvError> {
        self.actions.check(action)
    }

    /// A reset in the options' phase: `seed` as in [`ResetRequest`].
    fn reset_seeded_into(
        &mut self,
        seed: Option<u64>,
        obs: &mut [f32],
    ) -> Result<CaseId, EnvError> {
        let request = ResetRequest {
            seed,
            phase: self.options.phase,
            case: None,
        };
        self.reset_into(request, obs)
    }

    fn step_into(&mut self, action: EnvAction, obs: &mut [f32]) -> Result<CrowdStep, EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset);
        }
        check_len("observation", self.layout.len(), obs.len())?;
        self.actions.check(action)?;
        let command = self.actions.resolve(action);
        self.ensure_plan();
        let t = self.env.world_mut().apply(&self.plan, command);
        self.plan_fresh = false;
        let step = crowd_step(&t);
        self.running = !step.done();
        self.write_observation(obs);
        Ok(step)
    }
}
