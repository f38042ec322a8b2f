//! Running a suite: a phase's cases `0..episodes`, in parallel on several threads, with the
//! same results as one thread (each case is seeded on its own and the policy is reset for
//! every episode; results are ordered by case).

use socnav_policy::{RobotPolicy, run_episode};
use socnav_sim::{
    ConfigError, CrowdEnv, EnvConfig, EpisodeLog, Phase, ResetOptions, ScenarioError,
};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What to evaluate.
#[derive(Clone, Debug)]
pub struct Suite {
    /// Environment configuration (scenario, human count, ...).
    pub config: EnvConfig,
    /// Case set.
    pub phase: Phase,
    /// Number of cases, taken from case 0.
    pub episodes: usize,
}

/// A suite that cannot run.
#[derive(Debug, thiserror::Error)]
pub enum SuiteError {
    /// More episodes than the phase has cases.
    #[error(
        "{episodes} episodes requested but phase {phase} has {available} cases \
         (raise env.{phase}_size in the config, at most 1000)"
    )]
    TooManyEpisodes {
        /// Requested.
        episodes: usize,
        /// Phase name.
        phase: &'static str,
        /// Cases available.
        available: u64,
    },
    /// A scene could not be sampled.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// Evaluates `make_policy()` (called once per worker thread) on the suite. `progress` is
/// called after each finished episode with the number finished so far.
pub fn run_suite(
    suite: &Suite,
    make_policy: &(dyn Fn() -> Box<dyn RobotPolicy> + Sync),
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<EpisodeLog>, SuiteError> {
    let env = CrowdEnv::new(suite.config.clone())?;
    let available = env.case_count(suite.phase);
    if suite.episodes as u64 > available {
        return Err(SuiteError::TooManyEpisodes {
            episodes: suite.episodes,
            phase: suite.phase.name(),
            available,
        });
    }
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Result<EpisodeLog, ScenarioError>)>> =
        Mutex::new(Vec::with_capacity(suite.episodes));
    let threads = threads.clamp(1, suite.episodes.max(1));
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                let mut env = env.clone();
                let mut policy = make_policy();
                loop {
                    let case = next.fetch_add(1, Ordering::Relaxed);
                    if case >= suite.episodes {
                        break;
                    }
                    let opts = ResetOptions {
                        phase: suite.phase,
                        case: Some(case as u64),
                        multiagent: true,
                    };
                    let log = run_episode(&mut env, policy.as_mut(), opts);
                    let failed = log.is_err();
                    results
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((case, log));
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                    if failed {
                        // Stop early: the error is reported below.
                        next.store(suite.episodes, Ordering::Relaxed);
                    }
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|(case, _)| *case);
    results
        .into_iter()
        .map(|(_, r)| r.map_err(SuiteError::from))
        .collect()
}
