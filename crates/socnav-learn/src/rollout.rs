//! Training rollouts: one episode with any robot policy, recording the transformed state
//! before every action (CrowdNav's `last_state`) and the training reward of every step —
//! what the memory targets are computed from.

use crate::learner::StepRecord;
use crate::network::ValueNetwork;
use crate::reward_source::RewardSource;
use crate::value_policy::phantom_human;
use socnav_policy::{ActContext, RobotPolicy};
use socnav_sim::world::HumanPlan;
use socnav_sim::{CrowdEnv, Outcome, ResetOptions, ScenarioError};

/// A finished episode of a training rollout.
pub struct Rollout {
    /// Steps in order.
    pub steps: Vec<StepRecord>,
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
    let mut ret = 0.0;
    let per_step = env.world().params().time_step * env.world().robot().v_pref;
    let outcome = loop {
        let (world, rng) = env.parts_mut();
        world.plan_into(&mut plan);
        let mut humans: Vec<_> = world.human_observations().collect();
        if humans.is_empty() {
            humans.push(phantom_human(world));
        }
        let map = enc.local_map.map(|m| {
            maps.clear();
            crate::state::local_maps(&humans, &m, &mut maps);
            &maps[..]
        });
        let mut rows = Vec::with_capacity(humans.len() * enc.row_width());
        enc.push_rows(world.robot(), &humans, map, &mut rows);
        let decision = policy.act(&mut ActContext {
            world,
            plan: &plan,
            rng,
        });
        let t = world.apply(&plan, decision.action);
        let r = reward.reward(&t);
        ret += gamma.powf(steps.len() as f64 * per_step) * r;
        steps.push(StepRecord {
            rows,
            humans: humans.len(),
            reward: r,
        });
        if t.outcome.is_terminal() {
            break t.outcome;
        }
    };
    Ok(Rollout {
        steps,
        outcome,
        time: env.world().time(),
        discounted_return: ret,
    })
}
