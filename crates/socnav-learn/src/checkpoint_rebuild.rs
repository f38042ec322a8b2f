//! Rebuilding a lost `checkpoint.safetensors` from what a run keeps when its state is gone
//! (a pruned or committed record): `config.toml`, `env.toml`, `train.csv`, `train.log`,
//! `model.safetensors` and, for the reward predictor, `predictor.csv` and
//! `reward_model.safetensors`. This is CrowdNav's own `train.py --resume`: the weights go
//! into the network and the target network, and the replay memory, which a model file does
//! not hold, is refilled with `refill` episodes of the loaded policy at the schedule's
//! epsilon, without optimising. An ordinary `--resume` then continues the RL episodes.
//!
//! What cannot come back is said in `train.log`: the optimiser's momentum starts at zero,
//! the memory (and the predictor's stored steps) hold only the refill episodes, and the
//! generators are reseeded from the run's seed and episode count. The predictor's four
//! probe states are drawn again from the replayed ORCA demonstrations with the run's seed,
//! which gives back the run's own probes; the log compares their predicted rewards with the
//! last row of `predictor.csv`.

use crate::checkpoint::{self, Progress, Stage};
use crate::learner::Learner;
use crate::memory::ReplayMemory;
use crate::predictor_run::{PROBE_NAMES, PredictorRun};
use crate::reward_config::RewardKind;
use crate::reward_predictor::RewardPredictor;
use crate::rollout::rollout;
use crate::run_guard::prefix_hash;
use crate::train_error::TrainError;
use crate::train_events::{TrainEvent, TrainObserver, TrainStage};
use crate::train_run::{TRAINING_CASE, TrainRun, store_rl_episode};
use socnav_sim::CrowdEnv;
use std::io::Write;
use std::path::Path;

/// CrowdNav's number of memory-filling episodes on `--resume`.
pub const CROWDNAV_REFILL_EPISODES: usize = 100;

/// The most refill episodes allowed (a replay memory of 100,000 samples fills in about
/// 2,000 episodes at 20 humans).
pub const MAX_REFILL_EPISODES: usize = 100_000;

/// What a rebuild did.
#[derive(Clone, Debug, PartialEq)]
pub struct RebuildSummary {
    /// RL episodes the run had completed (rows of `train.csv`).
    pub episode: usize,
    /// Samples in the refilled replay memory.
    pub memory: usize,
    /// For the predictor: the probes' predicted rewards now and as `predictor.csv` last
    /// recorded them (success, other, discomfort, collision).
    pub probes: Option<([f64; 4], [f64; 4])>,
}

/// What `train.csv` says of the run: IL and RL episodes done (the RL rows must be
/// episodes 0, 1, ... in order) and the bytes to keep, which end before a final test's row
/// (the resumed run tests again at its end). Read by the records' one reader.
#[derive(Debug)]
struct CsvProgress {
    il: usize,
    rl: usize,
    keep_bytes: u64,
}

fn episodes_done(path: &Path) -> Result<CsvProgress, TrainError> {
    let log =
        socnav_records::train_csv::read(path).map_err(|e| TrainError::Resume(e.to_string()))?;
    if let Some((i, e)) = log.rl.iter().enumerate().find(|(i, e)| e.episode != *i) {
        return Err(TrainError::Resume(format!(
            "{}: RL episode {} where episode {i} was expected (the RL rows must be 0, 1, ... in order)",
            path.display(),
            e.episode
        )));
    }
    Ok(CsvProgress {
        il: log.il_episodes,
        rl: log.rl.len(),
        keep_bytes: log.bytes_before_test,
    })
}

/// The cumulative fit steps and the probe rewards of the last row of `predictor.csv` (read
/// by the records' one reader).
fn last_predictor_row(path: &Path) -> Result<(usize, [f64; 4]), TrainError> {
    let fits =
        socnav_records::predictor_csv::read(path).map_err(|e| TrainError::Resume(e.to_string()))?;
    let last = fits.last().expect("the reader refuses a file without fits");
    let steps = last.fit_steps;
    if !(steps.is_finite() && steps >= 0.0 && steps.fract() == 0.0) {
        return Err(TrainError::Resume(format!(
            "{}: last fit_steps is not a whole number",
            path.display()
        )));
    }
    Ok((steps as usize, last.probes))
}

fn file_len(path: &Path) -> Result<u64, TrainError> {
    std::fs::metadata(path)
        .map(|m| m.len())
        .map_err(|e| TrainError::Resume(format!("{}: {e}", path.display())))
}

impl TrainRun {
    /// Writes `checkpoint.safetensors` (and the predictor's state) for a run directory that
    /// has lost it, from `model.safetensors` (and `reward_model.safetensors`), refilling the
    /// replay memory with `refill` episodes of the loaded policy. Refuses a directory that
    /// still has its checkpoint.
    pub fn rebuild_checkpoint(
        &self,
        refill: usize,
        observer: &mut dyn TrainObserver,
    ) -> Result<RebuildSummary, TrainError> {
        let cfg = &self.config;
        let dir = &self.dir;
        let _lock = crate::run_guard::RunLock::acquire(dir)?;
        let ckpt_path = dir.join(socnav_records::names::run::CHECKPOINT);
        if ckpt_path.exists() {
            return Err(TrainError::Resume(format!(
                "{} exists: resume from it instead of rebuilding it",
                ckpt_path.display()
            )));
        }
        if !(1..=MAX_REFILL_EPISODES).contains(&refill) {
            return Err(TrainError::Resume(format!(
                "refill episodes {refill}: allowed 1..={MAX_REFILL_EPISODES}"
            )));
        }
        let csv_path = dir.join(socnav_records::names::run::TRAIN_CSV);
        let CsvProgress {
            il: il_done,
            rl: episode,
            keep_bytes: csv_bytes,
        } = episodes_done(&csv_path)?;
        if episode > cfg.rl.episodes {
            return Err(TrainError::Resume(format!(
                "{} holds {episode} RL episodes, more than the config's rl.episodes {}",
                csv_path.display(),
                cfg.rl.episodes
            )));
        }
        let kin = self.env.robot.kinematics;
        let model_path = dir.join(socnav_records::names::run::MODEL);
        let saved = checkpoint::load_saved_model(&model_path, Some(cfg.policy))?;
        let model_name = model_path.display().to_string();
        if saved.net.encoding().kinematics != kin {
            return Err(TrainError::Resume(format!(
                "{model_name}: built for a {:?} robot, env.toml's robot is {kin:?}",
                saved.net.encoding().kinematics
            )));
        }
        if let Some(g) = saved.gamma.filter(|g| *g != cfg.gamma) {
            return Err(TrainError::Resume(format!(
                "{model_name}: trained with gamma {g}, config.toml has {}",
                cfg.gamma
            )));
        }
        if let Some(r) = saved
            .reward
            .as_ref()
            .filter(|r| **r != cfg.reward.training_reward())
        {
            return Err(TrainError::Resume(format!(
                "{model_name}: trained on reward {r:?}, config.toml has {:?}",
                cfg.reward.training_reward()
            )));
        }

        let saved_reward_model = saved.reward_model.clone();
        let width = saved.net.encoding().row_width();
        let mut learner = Learner::new(
            saved.net,
            ReplayMemory::new(cfg.capacity, width),
            cfg.rl.learning_rate,
            cfg.momentum,
            cfg.batch_parts,
            cfg.seed ^ 0x5eed_ba7c ^ (episode as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
        );
        learner.update_target();
        let mut env = CrowdEnv::new(self.env.clone())?;

        let mut predictor = None;
        let mut recorded_probes = None;
        if cfg.reward.source == RewardKind::Predictor {
            let predictor_csv = dir.join(socnav_records::names::run::PREDICTOR_CSV);
            let (fit_steps, probes) = last_predictor_row(&predictor_csv)?;
            let mut p = PredictorRun::new(
                dir,
                &cfg.reward.predictor,
                cfg.reward.objective_order()?,
                kin,
                width,
                cfg.seed ^ 0x00f0_f0f0 ^ episode as u64,
                Some(file_len(&predictor_csv)?),
            )?;
            let reward_path = dir.join(socnav_records::names::run::REWARD_MODEL);
            let name = reward_path.display().to_string();
            let model = RewardPredictor::load_model(&reward_path)
                .map_err(|e| TrainError::Resume(e.to_string()))?;
            if let Some(fp) = saved_reward_model.filter(|fp| *fp != model.fingerprint()) {
                return Err(TrainError::Resume(format!(
                    "{name} (fingerprint {}) is not the reward model {model_name} was trained \
                     with (fingerprint {fp})",
                    model.fingerprint()
                )));
            }
            p.adopt_model(model, fit_steps, &name)?;
            // The warm-up drew the probes from the demonstrations with the run's seed;
            // replaying them (ORCA, seeded cases 0..) gives the same states back.
            let reward = p.source();
            let mut demo = self.demonstrator();
            let _ = observer.on_event(TrainEvent::StageStarted {
                stage: TrainStage::ReplayingDemonstrations,
                total: cfg.imitation.episodes,
                done: 0,
            });
            for _ in 0..cfg.imitation.episodes {
                let r = rollout(
                    &mut env,
                    &mut demo,
                    &learner.net,
                    &*reward,
                    cfg.gamma,
                    TRAINING_CASE,
                )?;
                p.data.push_rollout(&r);
            }
            p.redraw_probes(cfg.seed);
            recorded_probes = Some(probes);
            // The run's data held RL steps only by now; its episode count goes on.
            p.clear_data((il_done + episode) as u64);
            predictor = Some(p);
        }
        let reward = self.reward_source(predictor.as_ref())?;
        // Training cases go on after the ones the run played (skipped infeasible cases,
        // if any, are not in train.csv, so a few cases may come again).
        env.set_counters([(il_done + episode) as u64, 0, 0]);

        let gamma_bar = self.gamma_bar();
        let mut policy = self.explorer(&learner.net, &reward);
        policy.epsilon = cfg.epsilon(episode);
        let _ = observer.on_event(TrainEvent::StageStarted {
            stage: TrainStage::RefillingMemory,
            total: refill,
            done: 0,
        });
        for _ in 0..refill {
            let r = rollout(
                &mut env,
                &mut policy,
                &learner.net,
                &*reward,
                cfg.gamma,
                TRAINING_CASE,
            )?;
            if let Some(p) = predictor.as_mut() {
                p.data.push_rollout(&r);
            }
            store_rl_episode(&mut learner, &r, cfg.rl.store_timeouts, gamma_bar);
        }

        let probes = match (&predictor, recorded_probes) {
            (Some(p), Some(recorded)) => Some((p.probe_rewards(), recorded)),
            _ => None,
        };
        let mut line = format!(
            "checkpoint rebuilt at RL episode {episode} from {} (no checkpoint.safetensors): \
             replay memory refilled with {refill} episodes at epsilon {:.3}, {} samples; \
             optimiser momentum restarts at zero, generators reseeded",
            model_path.display(),
            cfg.epsilon(episode),
            learner.memory.len()
        );
        if let (Some(p), Some((now, then))) = (&predictor, probes) {
            line.push_str(&format!(
                "; reward predictor from reward_model.safetensors, its data the refill's {} steps; \
                 probes redrawn from the demonstrations predict {} (predictor.csv last recorded {})",
                p.data.steps(),
                fmt4(&now),
                fmt4(&then)
            ));
        }
        let log_path = dir.join(socnav_records::names::run::TRAIN_LOG);
        let mut log = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(&log_path)
            .map_err(|e| TrainError::Resume(format!("opening {}: {e}", log_path.display())))?;
        log.write_all(format!("{line}\n").as_bytes())
            .map_err(|e| TrainError::Resume(format!("writing {}: {e}", log_path.display())))?;
        let _ = observer.on_event(TrainEvent::Log(&line));

        let mut progress = Progress {
            version: 1,
            policy: cfg.policy,
            kinematics: kin,
            reward: self.reward_name()?,
            stage: if episode == cfg.rl.episodes {
                Stage::Done
            } else {
                Stage::Rl
            },
            episode,
            rng_state: learner.rng.state().to_string(),
            env_counters: env.counters(),
            memory_position: learner.memory.position(),
            optim_started: false,
            learning_rate: cfg.rl.learning_rate as f32,
            csv_bytes,
            log_bytes: file_len(&log_path)?,
            predictor_file: None,
            predictor_csv_bytes: 0,
            identity: Some(self.identity(
                prefix_hash(&csv_path, csv_bytes)?.hex(),
                prefix_hash(&log_path, file_len(&log_path)?)?.hex(),
            )),
            imitation_epoch: None,
        };
        if let Some(p) = &predictor {
            let name = format!("predictor-{episode}.safetensors");
            p.save(&dir.join(&name))?;
            progress.predictor_file = Some(name);
            progress.predictor_csv_bytes = p.csv_bytes;
        }
        checkpoint::save(&ckpt_path, &learner, &progress)?;
        Ok(RebuildSummary {
            episode,
            memory: learner.memory.len(),
            probes,
        })
    }
}

fn fmt4(v: &[f64; 4]) -> String {
    PROBE_NAMES
        .iter()
        .zip(v)
        .map(|(n, x)| format!("{n} {x:.4}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train_log::CSV_HEADER;

    #[test]
    fn train_csv_progress_counts_episodes_and_keeps_the_bytes_before_a_final_test() {
        let dir = std::env::temp_dir().join(format!("socnav-rebuild-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(socnav_records::names::run::TRAIN_CSV);
        let il = "il,0,reach_goal,10,0.1,,,,,,,,1.0,100\n";
        let rl = |e: usize| format!("rl,{e},reach_goal,10,0.1,0.5,0.01,,,,,,2.0,100\n");
        let val = "val,0,,,,,,1,0,0,10,0.2,3.0,\n";
        let body = format!("{CSV_HEADER}{il}{val}{}{}", rl(0), rl(1));
        std::fs::write(&path, format!("{body}test,2,,,,,,1,0,0,10,0.2,4.0,\n")).unwrap();
        let p = episodes_done(&path).unwrap();
        assert_eq!((p.il, p.rl, p.keep_bytes), (1, 2, body.len() as u64));
        std::fs::write(&path, format!("{CSV_HEADER}{}{}", rl(0), rl(2))).unwrap();
        let e = episodes_done(&path).unwrap_err().to_string();
        assert!(
            e.contains("RL episode 2 where episode 1 was expected"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn last_predictor_row_reads_fit_steps_and_probes_by_column_name() {
        let dir = std::env::temp_dir().join(format!("socnav-rebuild-pred-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(socnav_records::names::run::PREDICTOR_CSV);
        let header = crate::predictor_run::PREDICTOR_CSV_HEADER;
        std::fs::write(&path, header).unwrap();
        assert!(
            last_predictor_row(&path)
                .unwrap_err()
                .to_string()
                .contains("no fit")
        );
        let row = "refit,300,400,1000,0.3,0.99,0.98,0.97,-0.01,-0.02,,-0.9,1.0,8.0\n";
        std::fs::write(&path, format!("{header}{row}")).unwrap();
        let (steps, probes) = last_predictor_row(&path).unwrap();
        assert_eq!(steps, 400);
        assert_eq!((probes[0], probes[1], probes[3]), (-0.01, -0.02, -0.9));
        assert!(probes[2].is_nan(), "an absent probe reads as NaN");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
