//! The two resumable stages every experiment is made of: [`train_into`] (a training into
//! its run directory, reused when finished with the same settings, continued from its
//! checkpoint when interrupted) and [`evaluate_model`] (one trained model on CrowdNav's
//! test cases at one density through [`socnav_eval::evaluate`], reused when its
//! `metrics.json` is there).

use crate::error::{ExperimentError, Result};
use crate::observer::{self, Event, ExperimentObserver};
use crate::plan::{Method, SarlFPlan, env_for};
use crate::reuse::{DONE, check_same_settings, trained};
use socnav_eval::{EvalFiles, Metrics, Policies, Suite};
use socnav_learn::{NetKind, TrainConfig, TrainRun};
use socnav_records::names::run;
use socnav_sim::Phase;
use std::path::Path;

/// How a training stage ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trained {
    /// The run is finished (now or by an earlier call) and marked done.
    Done,
    /// The observer stopped it ([`socnav_learn::TrainObserver::on_event`]); it is
    /// checkpointed and continues on the next call.
    Stopped,
}

/// Trains `config` at `humans` into `dir` unless it is already trained there: continues
/// from its checkpoint if there is one, else starts afresh (clearing an unfinished
/// directory), and marks it done. A finished or interrupted run trained with other
/// settings is an error, never silently reused.
pub fn train_into(
    dir: &Path,
    config: TrainConfig,
    humans: u32,
    method: Method,
    observer: &mut dyn ExperimentObserver,
) -> Result<Trained> {
    config.validate()?;
    let env = env_for(humans)?;
    check_same_settings(dir, &config, &env)?;
    if trained(dir, method) {
        return Ok(Trained::Done);
    }
    let resume = dir.join(run::CHECKPOINT).exists();
    if !resume && dir.exists() {
        std::fs::remove_dir_all(dir)
            .map_err(ExperimentError::io("clearing the unfinished", dir))?;
    }
    let run = TrainRun {
        dir: dir.to_path_buf(),
        config,
        env,
    };
    if observer::train(&run, resume, observer)?.stopped {
        return Ok(Trained::Stopped);
    }
    let done = dir.join(DONE);
    std::fs::write(&done, b"").map_err(ExperimentError::io("writing", done))?;
    Ok(Trained::Done)
}

/// The test metrics of the model `plan` trained at `train` humans with `method`, tested at
/// `test` humans on the plan's test cases, in `plan.eval_dir(train, method, test)`: read
/// back when a finished evaluation of as many cases is there, else evaluated (on all
/// cores, [`socnav_eval::worker_threads`]) and written (`episodes.csv`, `metrics.json`, and
/// at the training density `episodes.jsonl` for the renders).
pub fn evaluate_model(
    plan: &SarlFPlan,
    train: u32,
    method: Method,
    test: u32,
    observer: &mut dyn ExperimentObserver,
) -> Result<Metrics> {
    let dir = plan.eval_dir(train, method, test);
    let finished = |metrics: &Metrics, observer: &mut dyn ExperimentObserver| {
        observer.event(&Event::EvaluationFinished {
            method,
            train_humans: train,
            test_humans: test,
            metrics,
        });
    };
    if let Some(m) = socnav_eval::read_metrics(&dir)
        && m.episodes == plan.test_episodes
    {
        finished(&m, observer);
        return Ok(m);
    }
    let tdir = plan.train_dir(train, method);
    let env = env_for(test)?;
    let reward_model = tdir.join(run::REWARD_MODEL);
    // The schedule's own discount (the saved model's must agree), for the look-ahead and
    // the discounted-return metric alike.
    let (policy, gamma) = socnav_learn::load_policy(
        &tdir.join(run::MODEL),
        (method == Method::SarlF).then_some(reward_model.as_path()),
        Some(NetKind::Sarl),
        &env,
        Some(plan.schedule.config.gamma),
    )?;
    let suite = Suite {
        config: env,
        phase: Phase::Test,
        episodes: plan.test_episodes,
    };
    observer.event(&Event::EvaluationStarted {
        method,
        train_humans: train,
        test_humans: test,
        episodes: plan.test_episodes,
    });
    let ev = socnav_eval::evaluate(&suite, &Policies::cloned(policy, gamma), None, &|_| {})?;
    // Trajectories only at the training density (renders), to keep the output small.
    let files = EvalFiles {
        trajectories: train == test,
        config: false,
    };
    ev.write_files(&dir, files)?;
    finished(&ev.metrics, observer);
    Ok(ev.metrics)
}
