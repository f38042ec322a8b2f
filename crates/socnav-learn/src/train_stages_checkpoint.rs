//! The checkpoint any stage writes: the run's state (`checkpoint.safetensors`), the
//! predictor's, and the models, then the observer is told.

use crate::checkpoint::{self, Progress, Stage};
use crate::learner::Learner;
use crate::predictor_run::PredictorRun;
use crate::train_error::{TrainError, io};
use crate::train_events::TrainEvent;
use crate::train_log::Files;
use crate::train_run::TrainRun;
use crate::train_stages::Session;
use socnav_records::names::run;
use socnav_sim::CrowdEnv;

impl TrainRun {
    /// Saves the run's state (`checkpoint.safetensors`, the predictor's, the models) and
    /// tells the observer.
    pub(crate) fn checkpoint(&self, s: &mut Session<'_>) -> Result<(), TrainError> {
        self.save_checkpoint(
            &s.learner,
            &mut s.progress,
            &s.env,
            &s.files,
            s.predictor.as_ref(),
        )?;
        let (rl_episode, imitation_epoch) = (s.progress.episode, s.progress.imitation_epoch);
        s.notify(TrainEvent::Checkpointed {
            rl_episode,
            imitation_epoch,
        });
        Ok(())
    }

    fn save_checkpoint(
        &self,
        learner: &Learner,
        progress: &mut Progress,
        env: &CrowdEnv,
        files: &Files,
        predictor: Option<&PredictorRun>,
    ) -> Result<(), TrainError> {
        progress.rng_state = learner.rng.state().to_string();
        progress.env_counters = env.counters();
        progress.memory_position = learner.memory.position();
        progress.optim_started = learner.sgd.state().1;
        progress.learning_rate = learner.sgd.lr;
        progress.csv_bytes = files.csv_bytes;
        progress.log_bytes = files.log_bytes;
        progress.identity = Some(self.identity(files.csv_fnv.hex(), files.log_fnv.hex()));
        // A network that has gone non-finite is never saved over the last good one.
        if let Some(value) = learner
            .net
            .params
            .ids()
            .flat_map(|id| learner.net.params.get(id).data.iter())
            .find(|w| !w.is_finite())
        {
            let (stage, at) = match progress.stage {
                Stage::Imitation => ("imitation epoch", progress.imitation_epoch.unwrap_or(0)),
                _ => ("RL episode", progress.episode),
            };
            return Err(TrainError::Diverged {
                what: "a weight",
                stage,
                at,
                value: f64::from(*value),
            });
        }
        files.csv.sync_data().map_err(io("syncing train.csv"))?;
        files.log.sync_data().map_err(io("syncing train.log"))?;
        // The predictor's state goes to a file named after the episode, which the main
        // checkpoint then names: a kill between the two writes leaves the previous pair.
        if let Some(p) = predictor {
            let name = format!("predictor-{}.safetensors", progress.episode);
            p.save(&self.dir.join(&name))?;
            progress.predictor_file = Some(name);
            progress.predictor_csv_bytes = p.csv_bytes;
        }
        checkpoint::save(&self.dir.join(run::CHECKPOINT), learner, progress)?;
        if let Some(current) = &progress.predictor_file
            && let Ok(entries) = std::fs::read_dir(&self.dir)
        {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with("predictor-")
                    && name.ends_with(".safetensors")
                    && &name != current
                {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        self.save_models(&learner.net, predictor)
    }
}
