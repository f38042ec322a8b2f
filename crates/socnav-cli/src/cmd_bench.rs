//! `socnav bench sim`: environment steps per second, reset included, ORCA robot, test cases,
//! one thread.

use anyhow::{Result, bail};
use serde::Serialize;
use socnav_policy::{OrcaRobot, run_episode_summary};
use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::time::Instant;

/// CrowdNav + Python-RVO2 as users install them, measured on this project's machine kind
/// (`spec/crowdnav.md`): env steps per second including reset.
const CROWDNAV_STEPS_PER_SECOND: [(u32, f64); 3] = [(5, 3_700.0), (10, 850.0), (20, 120.0)];

/// One measured crowd size.
#[derive(Debug, Serialize)]
pub struct SimRow {
    /// Humans in the scene.
    pub humans: u32,
    /// Environment steps per second (resets included in the time).
    pub steps_per_second: f64,
    /// Episodes per second.
    pub episodes_per_second: f64,
    /// Mean steps per episode.
    pub mean_steps: f64,
    /// Episodes measured.
    pub episodes: u64,
}

/// Measures one crowd size for at least `seconds`.
pub fn measure(humans: u32, seconds: f64) -> Result<SimRow> {
    let config = EnvConfig {
        sim: socnav_sim::config::SimSection {
            human_num: humans,
            ..Default::default()
        },
        ..Default::default()
    };
    config.validate()?;
    let test_size = config.env.test_size as u64;
    let mut env = CrowdEnv::new(config.clone())?;
    let mut robot = OrcaRobot::new(0.0, config.orca.clone(), config.env.time_step);
    // Warm-up: one pass over a few cases.
    for case in 0..5.min(test_size) {
        run_episode_summary(
            &mut env,
            &mut robot,
            ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            },
        )?;
    }
    let (mut steps, mut episodes) = (0u64, 0u64);
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        let case = episodes % test_size;
        let s = run_episode_summary(
            &mut env,
            &mut robot,
            ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            },
        )?;
        steps += s.steps as u64;
        episodes += 1;
    }
    let elapsed = start.elapsed().as_secs_f64();
    Ok(SimRow {
        humans,
        steps_per_second: steps as f64 / elapsed,
        episodes_per_second: episodes as f64 / elapsed,
        mean_steps: steps as f64 / episodes as f64,
        episodes,
    })
}

/// Runs `socnav bench sim`.
pub fn run(humans: &[u32], seconds: f64, json: bool) -> Result<()> {
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seconds must be a positive number, got {seconds}");
    }
    let rows = humans
        .iter()
        .map(|&h| measure(h, seconds))
        .collect::<Result<Vec<_>>>()?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    println!(
        "{:>6}  {:>14}  {:>12}  {:>10}  {:>18}",
        "humans", "steps/s", "episodes/s", "steps/ep", "vs CrowdNav"
    );
    for r in &rows {
        let reference = CROWDNAV_STEPS_PER_SECOND
            .iter()
            .find(|(h, _)| *h == r.humans);
        let ratio = reference.map_or("-".to_string(), |(_, s)| {
            format!("{:.0}x ({s:.0}/s)", r.steps_per_second / s)
        });
        println!(
            "{:>6}  {:>14.0}  {:>12.0}  {:>10.1}  {:>18}",
            r.humans, r.steps_per_second, r.episodes_per_second, r.mean_steps, ratio
        );
    }
    println!(
        "one thread, ORCA robot, CrowdNav test cases, reset included; CrowdNav figures measured on this machine kind"
    );
    Ok(())
}

/// One action-selection measurement.
#[derive(Debug, Serialize)]
struct ActRow {
    policy: &'static str,
    /// The look-ahead's reward: `crowdnav` (the scalar) or `predictor` (SARL_f's f).
    reward: &'static str,
    humans: u32,
    ms: f64,
    /// Achieved rate of the network's multiply-adds (2 FLOP each), for comparison with the
    /// sgemm peak.
    gflops: f64,
}

/// One training-batch measurement.
#[derive(Debug, Serialize)]
struct BatchRow {
    policy: &'static str,
    humans: u32,
    batch: usize,
    /// Threads the batch's gradient was split over (the trainer's default is 2).
    threads: usize,
    ms: f64,
}

/// The default schedule's wall time, extrapolated from the medians.
#[derive(Debug, Serialize)]
struct ScheduleEstimate {
    policy: &'static str,
    minutes: f64,
    assumption: &'static str,
}

#[derive(Debug, Serialize)]
struct PolicyBench {
    act_ms: Vec<ActRow>,
    train_batch_ms: Vec<BatchRow>,
    full_schedule_estimate: Vec<ScheduleEstimate>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs `socnav bench policy`.
pub fn policy(
    policies: &[crate::cli::LearnedPolicy],
    humans: &[u32],
    repeats: usize,
    json: bool,
    with_predictor: bool,
) -> Result<()> {
    use socnav_learn::learner::Learner;
    use socnav_learn::memory::{ReplayMemory, Sample};
    use socnav_learn::reward_predictor::{PredictorReward, RewardPredictor};
    use socnav_learn::{CrowdNavReward, ValueNetwork, ValuePolicy};
    use std::sync::{Arc, RwLock};
    if repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let mut out = PolicyBench {
        act_ms: Vec::new(),
        train_batch_ms: Vec::new(),
        full_schedule_estimate: Vec::new(),
    };
    for &p in policies {
        let kind = crate::learned::kind(p);
        let net = Arc::new(ValueNetwork::new(
            kind,
            socnav_sim::Kinematics::Holonomic,
            0,
        ));
        for &h in humans {
            let config = EnvConfig {
                sim: socnav_sim::config::SimSection {
                    human_num: h,
                    ..Default::default()
                },
                ..Default::default()
            };
            let mut env = CrowdEnv::new(config)?;
            env.reset(ResetOptions {
                phase: Phase::Test,
                case: Some(0),
                multiagent: true,
            })?;
            let predictor = with_predictor.then(|| {
                let config = socnav_learn::reward_config::PredictorConfig::default();
                RewardPredictor::new(
                    socnav_mo::ObjectiveOrder::sarl_f_default(),
                    config.fit(),
                    &config.sizes,
                    socnav_sim::Kinematics::Holonomic,
                    0,
                )
            });
            let mut sources: Vec<(&'static str, Arc<dyn socnav_learn::RewardSource>, usize)> =
                vec![("crowdnav", Arc::new(CrowdNavReward), 0)];
            if let Some(p) = predictor {
                let macs = p.net.macs(81, h as usize);
                sources.push((
                    "predictor",
                    Arc::new(PredictorReward::new(Arc::new(RwLock::new(p)))),
                    macs,
                ));
            }
            for (reward, source, extra_macs) in sources {
                let mut policy = ValuePolicy::new(
                    net.clone(),
                    source,
                    0.9,
                    socnav_sim::Kinematics::Holonomic,
                    std::f64::consts::FRAC_PI_4,
                );
                let world = env.world_mut();
                let plan = world.plan();
                let mut times = Vec::with_capacity(repeats);
                for _ in 0..repeats + 3 {
                    let t = Instant::now();
                    std::hint::black_box(policy.greedy(world, &plan.next_states));
                    times.push(t.elapsed().as_secs_f64() * 1e3);
                }
                let ms = median(times[3..].to_vec());
                let flop = 2.0 * (net.macs(81, h as usize) + extra_macs) as f64;
                out.act_ms.push(ActRow {
                    policy: kind.name(),
                    reward,
                    humans: h,
                    ms,
                    gflops: flop / (ms * 1e6),
                });
            }
        }
        // One training batch: B = 100 states of 5 humans, one thread.
        let width = net.encoding().row_width();
        let mut memory = ReplayMemory::new(1000, width);
        let mut rng = socnav_nn::SplitMix64::new(1);
        for _ in 0..1000 {
            let rows = (0..5 * width).map(|_| rng.next_f64() as f32).collect();
            memory.push(Sample {
                rows,
                humans: 5,
                value: rng.next_f64() as f32,
            });
        }
        let mut batch_ms = [0.0; 2];
        for (k, threads) in [1usize, 2].into_iter().enumerate() {
            let mut learner = Learner::new((*net).clone(), memory.clone(), 0.001, 0.9, threads, 0);
            let mut times = Vec::with_capacity(repeats);
            // Batches run in groups of 10 per call, as training runs them (100 per RL
            // episode): the gradient workers start once per call.
            for _ in 0..repeats + 3 {
                let t = Instant::now();
                learner.optimize_batches(10, 100);
                times.push(t.elapsed().as_secs_f64() * 1e3 / 10.0);
            }
            batch_ms[k] = median(times[3..].to_vec());
            out.train_batch_ms.push(BatchRow {
                policy: kind.name(),
                humans: 5,
                batch: 100,
                threads,
                ms: batch_ms[k],
            });
        }
        // CrowdNav's schedule: 50 IL epochs of ~1000 batches, 10,000 RL episodes of 100
        // batches and one exploration episode, 10 validations of 100 episodes.
        let act = out
            .act_ms
            .iter()
            .find(|r| r.policy == kind.name() && r.reward == "crowdnav" && r.humans == 5)
            .map_or(1.0, |r| r.ms);
        let steps = 30.0;
        let ms = (50.0 * 1000.0 + 10_000.0 * 100.0) * batch_ms[1]
            + 10_000.0 * steps * act
            + 10.0 * 100.0 * steps * act / 2.0;
        out.full_schedule_estimate.push(ScheduleEstimate {
            policy: kind.name(),
            minutes: ms / 60_000.0,
            assumption: "extrapolated from these medians: 2-thread batches, ~30 steps per episode, 5 humans",
        });
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "action selection (81 one-step look-aheads in one batch), one thread, median of {repeats}:"
    );
    for r in &out.act_ms {
        let name = if r.reward == "predictor" {
            format!("{}+f", r.policy)
        } else {
            r.policy.to_string()
        };
        println!(
            "  {:<10} {:>3} humans  {:>8.3} ms  ({:.0} GFLOP/s)",
            name, r.humans, r.ms, r.gflops
        );
    }
    println!("one training batch (forward + backward + SGD step), B = 100, 5 humans:");
    for r in &out.train_batch_ms {
        println!("  {:<8} {} thread(s) {:>8.3} ms", r.policy, r.threads, r.ms);
    }
    println!(
        "CrowdNav's full default schedule, extrapolated from these medians (~30 steps per episode):"
    );
    for e in &out.full_schedule_estimate {
        println!("  {:<8} {:>6.1} min", e.policy, e.minutes);
    }
    println!(
        "CrowdNav on this machine kind: SARL action selection ~79 ms (5 humans), a SARL batch ~5 ms"
    );
    Ok(())
}
