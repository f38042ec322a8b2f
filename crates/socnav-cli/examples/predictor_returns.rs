//! How a trained reward predictor scores behaviours: the mean discounted return, under a
//! SARL_f run's calibrated reward, of ORCA, of a robot that stands still, and of a learned
//! policy, on the first 100 CrowdNav test cases at one density. It separates "the reward
//! prefers waiting" from "the learner did not find the better policy" (docs/sarl-f.md).
//!
//! ```text
//! cargo run --release -p socnav-cli --example predictor_returns -- \
//!     HUMANS REWARD_MODEL POLICY_MODEL [crowdnav]
//! ```
//! `crowdnav` gives the policy CrowdNav's reward in its look-ahead (a SARL model);
//! without it the policy looks ahead with the reward model (a SARL_f model).

#![allow(clippy::print_stdout)] // the example's output is its table

use anyhow::{Context, Result, bail};
use socnav_learn::NetKind;
use socnav_learn::PredictorReward;
use socnav_learn::load_policy;
use socnav_learn::rollout;
use socnav_policy::{ActContext, Decision, OrcaRobot, RobotPolicy};
use socnav_sim::{Action, Outcome, Phase, ResetOptions};
use socnav_sim::{CrowdEnv, EnvConfig};
use std::path::Path;

/// A robot that never moves.
struct StandStill;

impl RobotPolicy for StandStill {
    fn name(&self) -> &str {
        "stand still"
    }
    fn act(&mut self, _: &mut ActContext<'_>) -> Decision {
        Action::Holonomic { vx: 0.0, vy: 0.0 }.into()
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !(3..=4).contains(&args.len()) || args.get(3).is_some_and(|a| a != "crowdnav") {
        bail!("usage: predictor_returns HUMANS REWARD_MODEL POLICY_MODEL [crowdnav]");
    }
    let crowdnav = args.len() == 4;
    // The environment at the density, the run's reward model as the reward every rollout
    // is scored with, and the policy through the library's loader, with every check
    // `socnav eval` makes (family, kinematics, recorded discount and reward, the reward
    // model's fingerprint); `crowdnav` gives it CrowdNav's reward in its look-ahead.
    let h = &args[0];
    let humans: u32 = h
        .parse()
        .with_context(|| format!("HUMANS: `{h}` is not a count"))?;
    let mut config = EnvConfig::default();
    config.sim.human_num = humans;
    config.validate()?;
    let mut env = CrowdEnv::new(config)?;
    let (reward_model, policy_model) = (Path::new(&args[1]), Path::new(&args[2]));
    let reward = PredictorReward::load(reward_model)?;
    let reward_in_lookahead = (!crowdnav).then_some(reward_model);
    let (learned, _gamma) = load_policy(
        policy_model,
        reward_in_lookahead,
        Some(NetKind::Sarl),
        env.config(),
        None,
    )?;
    let net = (**learned.network()).clone();
    let cfg = env.config();
    let orca = OrcaRobot::new(0.0, cfg.orca.clone(), cfg.env.time_step);
    let policies: Vec<(&str, Box<dyn RobotPolicy>)> = vec![
        ("orca", Box::new(orca)),
        ("stand still", Box::new(StandStill)),
        ("policy model", Box::new(learned)),
    ];
    println!("{} humans, 100 test cases, reward {}", args[0], args[1]);
    println!("| behaviour | success | mean discounted return | mean step reward |");
    println!("|---|---|---|---|");
    for (name, mut policy) in policies {
        let (mut ret, mut success, mut reward_sum, mut steps) = (0.0, 0, 0.0, 0usize);
        for case in 0..100 {
            let opts = ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            };
            let r = rollout(&mut env, policy.as_mut(), &net, &reward, 0.9, opts)?;
            ret += r.discounted_return;
            success += usize::from(r.outcome == Outcome::ReachGoal);
            reward_sum += r.steps.iter().map(|s| s.reward).sum::<f64>();
            steps += r.steps.len();
        }
        println!(
            "| {name} | {:.2} | {:.3} | {:.4} |",
            success as f64 / 100.0,
            ret / 100.0,
            reward_sum / steps.max(1) as f64
        );
    }
    Ok(())
}
