//! The episode loop: reset, then `plan -> act -> apply` until a terminal outcome, optionally
//! recording an [`EpisodeLog`]. Evaluation, training rollouts and benchmarks all use it.

use crate::policy::{ActContext, RobotPolicy};
use socnav_sim::HumanPlan;
use socnav_sim::{CaseId, CrowdEnv, EpisodeLog, Outcome, ResetOptions, ScenarioError};

/// The essentials of an episode, without its trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeSummary {
    /// The scene.
    pub case: CaseId,
    /// Final outcome.
    pub outcome: Outcome,
    /// Steps taken.
    pub steps: u32,
    /// Episode duration, seconds.
    pub time: f64,
}

fn run(
    env: &mut CrowdEnv,
    policy: &mut dyn RobotPolicy,
    mut opts: ResetOptions,
    keep_log: bool,
) -> Result<(EpisodeSummary, Option<EpisodeLog>), ScenarioError> {
    opts.multiagent = opts.multiagent && policy.multiagent();
    let case = env.reset(opts)?;
    policy.reset(env.world());
    let mut log = keep_log.then(|| EpisodeLog::begin(case, policy.name(), env.world()));
    let mut plan = HumanPlan::default();
    let outcome = loop {
        let (world, rng) = env.parts_mut();
        world.plan_into(&mut plan);
        let decision = policy.act(&mut ActContext {
            world,
            plan: &plan,
            rng,
        });
        let t = world.apply(&plan, decision.action);
        if let Some(log) = log.as_mut() {
            log.record(decision.action, &t, decision.info, world);
        }
        if t.outcome.is_terminal() {
            break t.outcome;
        }
    };
    let world = env.world();
    let summary = EpisodeSummary {
        case,
        outcome,
        steps: world.steps(),
        time: world.time(),
    };
    policy.episode_end(log.as_ref());
    Ok((summary, log))
}

/// Runs one episode and returns its full log. `opts.multiagent` is combined with the
/// policy's own [`RobotPolicy::multiagent`].
pub fn run_episode(
    env: &mut CrowdEnv,
    policy: &mut dyn RobotPolicy,
    opts: ResetOptions,
) -> Result<EpisodeLog, ScenarioError> {
    let (_, log) = run(env, policy, opts, true)?;
    Ok(log.expect("log requested"))
}

/// Runs one episode without recording it (benchmarks, fast rollouts).
pub fn run_episode_summary(
    env: &mut CrowdEnv,
    policy: &mut dyn RobotPolicy,
    opts: ResetOptions,
) -> Result<EpisodeSummary, ScenarioError> {
    Ok(run(env, policy, opts, false)?.0)
}
