//! Training rollouts: one episode with any robot policy, recording the transformed state
//! before every action (CrowdNav's `last_state`) and the training reward of every step —
//! what the memory targets are computed from.

use crate::learner::StepRecord;
use crate::network::ValueNetwork;
use crate::reward_source::RewardSource;
use crate::state::{StateBatch, StateEncoding};
use crate::value_policy::phantom_human;
use socnav_policy::{ActContext, RobotPolicy};
use socnav_sim::HumanPlan;
use socnav_sim::{CrowdEnv, Outcome, ResetOptions, RewardVector, ScenarioError, Transition, World};

/// A finished episode of a training rollout.
pub struct Rollout {
    /// Steps in order.
    pub steps: Vec<StepRecord>,
    /// The reward vector of every step (what preferences over steps are judged on).
    pub vectors: Vec<RewardVector>,
    /// The transformed state after the last step (with `steps[1..]`'s states, the next
    /// state of every step).
    pub final_rows: Vec<f32>,
    /// Final outcome.
    pub outcome: Outcome,
    /// Episode duration, seconds.
    pub time: f64,
    /// Discounted return of the training reward.
    pub discounted_return: f64,
}

/// Runs one episode, recording the transformed state before every action (CrowdNav's
/// `last_state`) and the training reward of every step.
pub fn rollout(
    env: &mut CrowdEnv,
    policy: &mut dyn RobotPolicy,
    net: &ValueNetwork,
    reward: &dyn RewardSource,
    gamma: f64,
    opts: ResetOptions,
) -> Result<Rollout, ScenarioError> {
    let mut opts = opts;
    opts.multiagent = opts.multiagent && policy.multiagent();
    env.reset(opts)?;
    policy.reset(env.world());
    let enc = *net.encoding();
    let mut plan = HumanPlan::default();
    let mut steps = Vec::new();
    let mut maps = Vec::new();
    let mut transitions: Vec<Transition> = Vec::new();
    let per_step = env.world().params().time_step * env.world().robot().v_pref;
    let outcome = loop {
        let (world, rng) = env.parts_mut();
        world.plan_into(&mut plan);
        let (rows, humans) = encode(world, &enc, &mut maps);
        let decision = policy.act(&mut ActContext {
            world,
            plan: &plan,
            rng,
        });
        let t = world.apply(&plan, decision.action);
        steps.push(StepRecord {
            rows,
            humans,
            reward: 0.0,
        });
        let outcome = t.outcome;
        transitions.push(t);
        if outcome.is_terminal() {
            break outcome;
        }
    };
    // The state after the last step, then every step's reward in one call (a learned
    // reward scores all next states in one batch).
    let (final_rows, final_humans) = encode(env.world(), &enc, &mut maps);
    let next = reward
        .needs_next_states()
        .then(|| next_states(&steps, &final_rows, final_humans, enc.row_width()));
    let mut rewards = Vec::with_capacity(steps.len());
    reward.rewards(&transitions, next.as_ref(), &mut rewards);
    let mut ret = 0.0;
    for (i, (s, r)) in steps.iter_mut().zip(rewards).enumerate() {
        s.reward = r;
        ret += gamma.powf(i as f64 * per_step) * r;
    }
    Ok(Rollout {
        vectors: transitions.iter().map(|t| t.reward_vector).collect(),
        steps,
        final_rows,
        outcome,
        time: env.world().time(),
        discounted_return: ret,
    })
}

/// The world's current joint state in the network's encoding (a phantom human stands in
/// for an empty crowd); returns the rows and the human count. `maps` is scratch.
fn encode(world: &World, enc: &StateEncoding, maps: &mut Vec<f32>) -> (Vec<f32>, usize) {
    let mut humans: Vec<_> = world.human_observations().collect();
    if humans.is_empty() {
        humans.push(phantom_human(world));
    }
    let map = enc.local_map.map(|m| {
        maps.clear();
        crate::state::local_maps(&humans, &m, maps);
        &maps[..]
    });
    let mut rows = Vec::with_capacity(humans.len() * enc.row_width());
    enc.push_rows(world.robot(), &humans, map, &mut rows);
    (rows, humans.len())
}

/// The next state of every step as one batch: the states of steps 1.. and the final state.
pub fn next_states(
    steps: &[StepRecord],
    final_rows: &[f32],
    final_humans: usize,
    width: usize,
) -> StateBatch {
    let mut data = Vec::with_capacity(steps.iter().map(|s| s.rows.len()).sum());
    let mut sizes = Vec::with_capacity(steps.len());
    for s in steps.iter().skip(1) {
        data.extend_from_slice(&s.rows);
        sizes.push(s.humans);
    }
    data.extend_from_slice(final_rows);
    sizes.push(final_humans);
    StateBatch::new(data, width, &sizes)
}
