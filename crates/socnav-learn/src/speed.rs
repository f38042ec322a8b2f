//! Speed of the value networks as training and deployment meet them (`socnav bench
//! policy`): one action selection (81 one-step look-aheads in one batch) per network,
//! reward and crowd size, one training batch per thread count, and CrowdNav's full schedule
//! extrapolated from those medians. The FLOP rate is reported beside each time, so the
//! distance to the sgemm peak is visible.

use crate::learner::Learner;
use crate::memory::{ReplayMemory, Sample};
use crate::network::NetKind;
use crate::reward_predictor::{PredictorReward, RewardPredictor};
use crate::train_error::TrainError;
use crate::{CrowdNavReward, ValueNetwork, ValuePolicy};
use serde::Serialize;
use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::sync::Arc;
use std::time::Instant;

/// One action-selection measurement.
#[derive(Clone, Debug, Serialize)]
pub struct ActRow {
    /// The value network.
    pub policy: &'static str,
    /// The look-ahead's reward: `crowdnav` (the scalar) or `predictor` (SARL_f's f).
    pub reward: &'static str,
    /// Humans in the scene.
    pub humans: u32,
    /// Median milliseconds.
    pub ms: f64,
    /// Achieved rate of the network's multiply-adds (2 FLOP each), for comparison with the
    /// sgemm peak.
    pub gflops: f64,
}

/// One training-batch measurement.
#[derive(Clone, Debug, Serialize)]
pub struct BatchRow {
    /// The value network.
    pub policy: &'static str,
    /// Humans in the scene.
    pub humans: u32,
    /// States per batch.
    pub batch: usize,
    /// Threads the batch's gradient was split over (the trainer's default is 2).
    pub threads: usize,
    /// Median milliseconds.
    pub ms: f64,
}

/// The default schedule's wall time, extrapolated from the medians.
#[derive(Clone, Debug, Serialize)]
pub struct ScheduleEstimate {
    /// The value network.
    pub policy: &'static str,
    /// Estimated wall time, minutes.
    pub minutes: f64,
    /// What the estimate assumes.
    pub assumption: &'static str,
}

/// What `socnav bench policy` measures.
#[derive(Clone, Debug, Serialize)]
pub struct PolicyBench {
    /// Action selection per network, reward and crowd size.
    pub act_ms: Vec<ActRow>,
    /// One training batch per network and thread count.
    pub train_batch_ms: Vec<BatchRow>,
    /// CrowdNav's full schedule per network, extrapolated.
    pub full_schedule_estimate: Vec<ScheduleEstimate>,
}

impl PolicyBench {
    /// The measurements as `socnav bench policy` prints them (`repeats`: the median's
    /// sample count), with CrowdNav's figures on the same machine kind last.
    pub fn table(&self, repeats: usize) -> String {
        let mut s = format!(
            "action selection (81 one-step look-aheads in one batch), one thread, median of {repeats}:\n"
        );
        for r in &self.act_ms {
            let name = if r.reward == "predictor" {
                format!("{}+f", r.policy)
            } else {
                r.policy.to_string()
            };
            s += &format!(
                "  {:<10} {:>3} humans  {:>8.3} ms  ({:.0} GFLOP/s)\n",
                name, r.humans, r.ms, r.gflops
            );
        }
        s += "one training batch (forward + backward + SGD step), B = 100, 5 humans:\n";
        for r in &self.train_batch_ms {
            s += &format!(
                "  {:<8} {} thread(s) {:>8.3} ms\n",
                r.policy, r.threads, r.ms
            );
        }
        s += "CrowdNav's full default schedule, extrapolated from these medians (~30 steps per episode):\n";
        for e in &self.full_schedule_estimate {
            s += &format!("  {:<8} {:>6.1} min\n", e.policy, e.minutes);
        }
        s + "CrowdNav on this machine kind: SARL action selection ~79 ms (5 humans), a SARL batch ~5 ms\n"
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Measures `kinds` at each of `humans`, `repeats` times each (the median is kept; at
/// least 1), with SARL_f's reward predictor in the look-ahead too if `with_predictor`.
pub fn bench_policies(
    kinds: &[NetKind],
    humans: &[u32],
    repeats: usize,
    with_predictor: bool,
) -> Result<PolicyBench, TrainError> {
    let repeats = repeats.max(1);
    let mut out = PolicyBench {
        act_ms: Vec::new(),
        train_batch_ms: Vec::new(),
        full_schedule_estimate: Vec::new(),
    };
    for &kind in kinds {
        let net = Arc::new(ValueNetwork::new(
            kind,
            socnav_sim::Kinematics::Holonomic,
            0,
        ));
        for &h in humans {
            let config = EnvConfig {
                sim: socnav_sim::SimSection {
                    human_num: h,
                    ..Default::default()
                },
                ..Default::default()
            };
            let mut env = CrowdEnv::new(config).map_err(TrainError::from)?;
            env.reset(ResetOptions {
                phase: Phase::Test,
                case: Some(0),
                multiagent: true,
            })
            .map_err(TrainError::from)?;
            let predictor = with_predictor.then(|| {
                let config = crate::reward_config::PredictorConfig::default();
                RewardPredictor::new(
                    socnav_mo::ObjectiveOrder::sarl_f_default(),
                    config.fit(),
                    &config.sizes,
                    socnav_sim::Kinematics::Holonomic,
                    0,
                )
            });
            let mut sources: Vec<(&'static str, Arc<dyn crate::RewardSource>, usize)> =
                vec![("crowdnav", Arc::new(CrowdNavReward), 0)];
            if let Some(p) = predictor {
                let macs = p.net.macs(81, h as usize);
                sources.push(("predictor", Arc::new(PredictorReward::fixed(p)), macs));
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
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_one_repeat_bench_times_every_network_reward_and_thread_count() {
        let b = bench_policies(&[NetKind::Cadrl, NetKind::Sarl], &[2], 1, true).unwrap();
        assert_eq!(b.act_ms.len(), 4, "two networks x (crowdnav, predictor)");
        assert_eq!(b.train_batch_ms.len(), 4, "two networks x (1, 2 threads)");
        assert_eq!(b.full_schedule_estimate.len(), 2);
        assert!(b.act_ms.iter().all(|r| r.ms > 0.0 && r.gflops > 0.0));
        let t = b.table(1);
        assert!(t.starts_with("action selection (81 one-step"), "{t}");
        assert!(t.contains("  sarl+f       2 humans"), "{t}");
        assert_eq!(t.lines().count(), 4 + 4 + 4 + 2, "{t}");
    }
}
