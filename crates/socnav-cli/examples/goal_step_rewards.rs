//! What a SARL_f run's calibrated reward pays for reaching the goal, and where its timed-out
//! episodes end: for a policy on the first test cases at one density, the quantiles of the
//! reward of every goal-reaching step (the step CrowdNav pays +1) and of the final distance
//! to the goal of every timed-out episode (docs/sarl-f.md, "Why SARL_f waits").
//!
//! ```text
//! cargo run --release -p socnav-cli --example goal_step_rewards -- \
//!     HUMANS REWARD_MODEL POLICY_MODEL [crowdnav] [CASES]
//! ```
//! `crowdnav` gives the policy CrowdNav's reward in its look-ahead (a SARL model);
//! without it the policy looks ahead with the reward model (a SARL_f model).

#![allow(clippy::print_stdout)] // the example's output is its table

use anyhow::{Context, Result, bail};
use socnav_learn::NetKind;
use socnav_learn::PredictorReward;
use socnav_learn::ValuePolicy;
use socnav_learn::load_policy;
use socnav_learn::rollout;
use socnav_sim::HumanPlan;
use socnav_sim::{Action, Outcome, Phase, ResetOptions, World};
use socnav_sim::{CrowdEnv, EnvConfig};
use std::path::Path;

/// Upper ends of the distance-to-goal bands, metres.
const BANDS: [f64; 6] = [0.5, 0.8, 1.2, 2.0, 4.0, f64::INFINITY];

fn quantiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    format!(
        "n {} | min {:.3} | 10 % {:.3} | 25 % {:.3} | median {:.3} | 75 % {:.3} | max {:.3}",
        v.len(),
        q(0.0),
        q(0.1),
        q(0.25),
        q(0.5),
        q(0.75),
        q(1.0)
    )
}

/// The five best-scored actions where a timed-out episode ended, next to the action that
/// heads straight for the goal at full speed.
fn show_stall(policy: &mut ValuePolicy, world: &mut World, case: u64) {
    let mut plan = HumanPlan::default();
    world.plan_into(&mut plan);
    let scores = policy.action_scores(world, &plan.next_states);
    let g = policy.discount_per_step(world);
    let r = *world.robot();
    let heading = (r.gy - r.py).atan2(r.gx - r.px);
    let describe = |(a, rew, v): (Action, f64, f64)| {
        let Action::Holonomic { vx, vy } = a else {
            return format!("{a:?}");
        };
        let off = (vy.atan2(vx) - heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        format!(
            "speed {:.2} off-goal {:+.0} deg: r {rew:+.4} V {v:+.4} q {:+.4}",
            vx.hypot(vy),
            off.to_degrees(),
            rew + g * v
        )
    };
    let mut sorted = scores.clone();
    sorted.sort_by(|a, b| (b.1 + g * b.2).total_cmp(&(a.1 + g * a.2)));
    println!(
        "case {case}: timed out {:.2} m from the goal, speed {:.2}",
        (r.px - r.gx).hypot(r.py - r.gy),
        r.vx.hypot(r.vy)
    );
    for s in sorted.iter().take(5) {
        println!("  best: {}", describe(*s));
    }
    let straight = scores
        .iter()
        .copied()
        .filter(|(a, ..)| matches!(a, Action::Holonomic { .. }))
        .max_by(|a, b| {
            let d = |x: &(Action, f64, f64)| {
                let Action::Holonomic { vx, vy } = x.0 else {
                    return f64::MIN;
                };
                vx * heading.cos() + vy * heading.sin()
            };
            d(a).total_cmp(&d(b))
        });
    if let Some(s) = straight {
        println!("  straight at the goal: {}", describe(s));
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let crowdnav = args.get(3).is_some_and(|a| a == "crowdnav");
    let cases_arg = args.get(if crowdnav { 4 } else { 3 });
    if args.len() < 3 || args.len() > 5 {
        bail!("usage: goal_step_rewards HUMANS REWARD_MODEL POLICY_MODEL [crowdnav] [CASES]");
    }
    let cases: u64 = match cases_arg {
        Some(c) => c
            .parse()
            .with_context(|| format!("CASES: `{c}` is not a count"))?,
        None => 200,
    };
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
    let (mut policy, _gamma) = load_policy(
        policy_model,
        reward_in_lookahead,
        Some(NetKind::Sarl),
        env.config(),
        None,
    )?;
    let net = (**policy.network()).clone();
    let (mut goal_rewards, mut timeout_gaps, mut last_rewards) =
        (Vec::new(), Vec::new(), Vec::new());
    let mut counts = [0usize; 3];
    let mut shown = 0;
    // Per band: the rewards of the non-terminal steps ending there, and how many of them
    // were discomfort steps (a human inside the discomfort distance).
    let mut by_band: Vec<Vec<f64>> = vec![Vec::new(); BANDS.len()];
    let mut discomfort_by_band = [0usize; BANDS.len()];
    for case in 0..cases {
        let opts = ResetOptions {
            phase: Phase::Test,
            case: Some(case),
            multiagent: true,
        };
        let r = rollout(&mut env, &mut policy, &net, &reward, 0.9, opts)?;
        let last = r.steps.last().map_or(0.0, |s| s.reward);
        // The reward of every uneventful step by the distance to the goal it ends at.
        for (i, step) in r.steps.iter().enumerate() {
            let next_dg = r.steps.get(i + 1).map_or(r.final_rows[0], |s| s.rows[0]) as f64;
            let uneventful = i + 1 < r.steps.len() || r.outcome == Outcome::Timeout;
            if uneventful && let Some(b) = BANDS.iter().position(|&top| next_dg < top) {
                by_band[b].push(step.reward);
                if r.vectors[i].discomfort != 0.0 {
                    discomfort_by_band[b] += 1;
                }
            }
        }
        match r.outcome {
            Outcome::ReachGoal => {
                counts[0] += 1;
                goal_rewards.push(last);
            }
            Outcome::Timeout => {
                counts[2] += 1;
                let s = *env.world().robot();
                timeout_gaps.push((s.px - s.gx).hypot(s.py - s.gy));
                last_rewards.push(last);
                if shown < 3 {
                    shown += 1;
                    show_stall(&mut policy, env.world_mut(), case);
                }
            }
            _ => counts[1] += 1,
        }
    }
    println!(
        "{} humans, {cases} test cases, reward {}, policy {}",
        args[0], args[1], args[2]
    );
    println!(
        "success {} / collision {} / timeout {}",
        counts[0], counts[1], counts[2]
    );
    println!(
        "reward of the goal-reaching step: {}",
        quantiles(goal_rewards)
    );
    println!(
        "timeouts, final distance to goal (m): {}",
        quantiles(timeout_gaps)
    );
    println!(
        "timeouts, reward of the last step: {}",
        quantiles(last_rewards)
    );
    println!(
        "reward of non-terminal steps (discomfort steps included) by the distance to the goal \
         they end at:"
    );
    let mut low = 0.0;
    for ((top, rewards), discomfort) in BANDS.iter().zip(by_band).zip(discomfort_by_band) {
        let positive = rewards.iter().filter(|&&r| r > 0.0).count();
        println!(
            "  [{low:.1}, {top:.1}) m: positive {positive}, discomfort steps {discomfort}, {}",
            quantiles(rewards)
        );
        low = *top;
    }
    Ok(())
}
