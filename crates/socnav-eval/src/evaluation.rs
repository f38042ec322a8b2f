//! The one evaluation pipeline every front end calls (`socnav eval`, the experiments, the
//! trainer's validation and test, bindings): a [`Suite`] and [`Policies`] in, an
//! [`Evaluation`] (episode logs, per-episode figures, aggregate metrics) out, written by
//! [`Evaluation::write`] under the names of [`socnav_records::names::eval`].
//!
//! # Thread rule
//!
//! [`worker_threads`]: the requested count, or every core the system reports
//! ([`std::thread::available_parallelism`], 1 if unknown) when none is requested; then at
//! most one worker per episode and at least one. The count reported in
//! [`Evaluation::threads`] is the one that ran. Results do not depend on it: every case is
//! seeded on its own, each worker builds its own policy and resets it for every episode, and
//! the logs are ordered by case ([`crate::suite::run_suite`]), so one thread and 64 write
//! byte-identical files.

use crate::episode_stats::EpisodeStats;
use crate::metrics::{Metrics, aggregate};
use crate::report::{write_atomic, write_episodes_csv, write_episodes_jsonl, write_json};
use crate::suite::{Suite, SuiteError, run_suite};
use socnav_policy::RobotPolicy;
use socnav_records::names::eval as names;
use socnav_sim::{EnvConfig, EpisodeLog, Phase};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to make the evaluated policy, once per worker thread, and the discount of the
/// discounted-reward metric (a learned policy's training gamma, so that the metric
/// discounts as its look-ahead does).
pub struct Policies<'a> {
    make: Box<dyn Fn() -> Box<dyn RobotPolicy> + Sync + 'a>,
    gamma: f64,
}

impl<'a> Policies<'a> {
    /// Policies made by `make`, with the discount `gamma`.
    pub fn new(gamma: f64, make: impl Fn() -> Box<dyn RobotPolicy> + Sync + 'a) -> Self {
        Self {
            make: Box::new(make),
            gamma,
        }
    }

    /// Clones of `policy` (a learned policy shares its network between the clones).
    pub fn cloned<P: RobotPolicy + Clone + Sync + 'static>(policy: P, gamma: f64) -> Self {
        Self::new(gamma, move || {
            Box::new(policy.clone()) as Box<dyn RobotPolicy>
        })
    }

    /// A fresh policy.
    pub fn make(&self) -> Box<dyn RobotPolicy> {
        (self.make)()
    }

    /// The discount of the discounted-reward metric.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The policy's name, as written into the episode logs.
    pub fn name(&self) -> String {
        self.make().name().to_string()
    }
}

/// The worker count of an evaluation of `episodes` episodes (the thread rule of this
/// module): `requested`, or all cores when `None`, clamped to `1..=episodes`.
pub fn worker_threads(requested: Option<usize>, episodes: usize) -> usize {
    requested
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, episodes.max(1))
}

/// An evaluated suite.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// The environment it ran in.
    pub config: EnvConfig,
    /// The case set.
    pub phase: Phase,
    /// The policy's name.
    pub policy: String,
    /// The discount of the discounted-reward metric.
    pub gamma: f64,
    /// Worker threads used ([`worker_threads`]).
    pub threads: usize,
    /// Wall time of the episodes, seconds.
    pub wall_seconds: f64,
    /// One log per case, ordered by case.
    pub logs: Vec<EpisodeLog>,
    /// One row of figures per case.
    pub stats: Vec<EpisodeStats>,
    /// The aggregate metrics.
    pub metrics: Metrics,
}

/// Which files [`Evaluation::write_files`] writes; `metrics.json` and `episodes.csv` are
/// always written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EvalFiles {
    /// `episodes.jsonl`: every trajectory (large; what renders replay).
    pub trajectories: bool,
    /// `config.toml`: the environment configuration.
    pub config: bool,
}

impl EvalFiles {
    /// Every file.
    pub const ALL: Self = Self {
        trajectories: true,
        config: true,
    };
    /// `metrics.json` and `episodes.csv` only.
    pub const SUMMARY: Self = Self {
        trajectories: false,
        config: false,
    };
}

/// A result file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("writing {}: {source}", path.display())]
pub struct WriteError {
    /// The file (or the directory that could not be created).
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

/// Runs `policies` on `suite` with [`worker_threads`]`(threads, suite.episodes)` workers;
/// `progress` is called after each finished episode with the number finished so far.
/// The same suite and policies give the same [`Evaluation`] (but its wall time) for any
/// thread count.
pub fn evaluate(
    suite: &Suite,
    policies: &Policies<'_>,
    threads: Option<usize>,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Evaluation, SuiteError> {
    let threads = worker_threads(threads, suite.episodes);
    let start = Instant::now();
    let logs = run_suite(suite, &*policies.make, threads, progress)?;
    let wall_seconds = start.elapsed().as_secs_f64();
    let gamma = policies.gamma;
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, gamma)).collect();
    let env = &suite.config.env;
    let metrics = aggregate(&stats, env.time_limit, env.time_step);
    Ok(Evaluation {
        config: suite.config.clone(),
        phase: suite.phase,
        policy: policies.name(),
        gamma,
        threads,
        wall_seconds,
        logs,
        stats,
        metrics,
    })
}

impl Evaluation {
    /// The title of [`crate::report::table`]: policy, phase, humans, scenario, robot
    /// visibility.
    pub fn title(&self) -> String {
        let c = &self.config;
        format!(
            "{} | {} | {} humans | {} | robot {}",
            self.policy,
            self.phase.name().to_uppercase(),
            c.sim.human_num,
            match self.phase {
                Phase::Test => c.sim.test_sim.name(),
                _ => c.sim.train_val_sim.name(),
            },
            if c.robot.visible {
                "visible"
            } else {
                "invisible"
            }
        )
    }

    /// Writes every result file into `dir` (created if missing): `metrics.json`,
    /// `episodes.csv`, `episodes.jsonl` and `config.toml`.
    pub fn write(&self, dir: &Path) -> Result<(), WriteError> {
        self.write_files(dir, EvalFiles::ALL)
    }

    /// Writes `episodes.csv`, the chosen `files` and, last (so that its presence means a
    /// finished evaluation), `metrics.json` into `dir` (created if missing), each
    /// atomically.
    pub fn write_files(&self, dir: &Path, files: EvalFiles) -> Result<(), WriteError> {
        let at = |name: &str| dir.join(name);
        let err = |path: PathBuf| move |source| WriteError { path, source };
        std::fs::create_dir_all(dir).map_err(err(dir.to_path_buf()))?;
        let csv = at(names::EPISODES_CSV);
        write_episodes_csv(&csv, &self.stats).map_err(err(csv))?;
        if files.trajectories {
            let jsonl = at(names::EPISODES_JSONL);
            write_episodes_jsonl(&jsonl, &self.logs).map_err(err(jsonl))?;
        }
        if files.config {
            let toml = at(names::CONFIG_TOML);
            write_atomic(&toml, |w| {
                w.write_all(self.config.to_toml_string().as_bytes())
            })
            .map_err(err(toml))?;
        }
        let metrics = at(names::METRICS_JSON);
        write_json(&metrics, &self.metrics).map_err(err(metrics))
    }
}

/// The metrics of a finished evaluation in `dir` (its `metrics.json`), if there is one that
/// parses and checks ([`socnav_records::metrics_json::read`]).
pub fn read_metrics(dir: &Path) -> Option<Metrics> {
    socnav_records::metrics_json::read(&dir.join(names::METRICS_JSON)).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_policy::OrcaRobot;

    fn orca(config: &EnvConfig) -> Policies<'static> {
        let (orca, dt) = (config.orca.clone(), config.env.time_step);
        Policies::new(0.9, move || Box::new(OrcaRobot::new(0.0, orca.clone(), dt)))
    }

    #[test]
    fn the_thread_rule_clamps_to_one_per_episode_and_at_least_one() {
        assert_eq!(worker_threads(Some(8), 3), 3);
        assert_eq!(worker_threads(Some(0), 3), 1);
        assert_eq!(worker_threads(Some(2), 0), 1);
        assert!((1..=5).contains(&worker_threads(None, 5)));
    }

    #[test]
    fn one_thread_and_three_write_the_same_files() {
        let mut config = EnvConfig::default();
        config.sim.human_num = 3;
        let suite = Suite {
            config: config.clone(),
            phase: Phase::Test,
            episodes: 6,
        };
        let root = std::env::temp_dir().join(format!("socnav-eval-threads-{}", std::process::id()));
        let mut files = Vec::new();
        for t in [1, 3] {
            let ev = evaluate(&suite, &orca(&config), Some(t), &|_| {}).unwrap();
            assert_eq!(
                (ev.threads, ev.logs.len(), ev.policy.as_str()),
                (t, 6, "orca")
            );
            let dir = root.join(t.to_string());
            ev.write(&dir).unwrap();
            files.push(
                [
                    names::METRICS_JSON,
                    names::EPISODES_CSV,
                    names::EPISODES_JSONL,
                    names::CONFIG_TOML,
                ]
                .map(|f| std::fs::read(dir.join(f)).unwrap()),
            );
        }
        let m = socnav_records::metrics_json::read(&root.join("1").join(names::METRICS_JSON));
        assert_eq!(m.unwrap().episodes, 6);
        let _ = std::fs::remove_dir_all(&root);
        assert!(files[0] == files[1]);
    }

    #[test]
    fn a_summary_leaves_out_the_trajectories_and_the_config() {
        let config = EnvConfig::default();
        let suite = Suite {
            config: config.clone(),
            phase: Phase::Test,
            episodes: 1,
        };
        let ev = evaluate(&suite, &orca(&config), None, &|_| {}).unwrap();
        let dir = std::env::temp_dir().join(format!("socnav-eval-summary-{}", std::process::id()));
        ev.write_files(&dir, EvalFiles::SUMMARY).unwrap();
        let exists = |f: &str| dir.join(f).exists();
        let seen = [
            exists(names::METRICS_JSON),
            exists(names::EPISODES_CSV),
            exists(names::EPISODES_JSONL),
            exists(names::CONFIG_TOML),
        ];
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(seen, [true, true, false, false]);
    }
}
