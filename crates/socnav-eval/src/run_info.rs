//! `run.json`, the record of how a result directory was made ([`RunInfo`]): the socnav
//! version, the command, and the evaluation's policy, case set, size, discount, threads
//! and wall time. Written by [`Evaluation::write_run_info`]; `socnav report` quotes its
//! command.

use crate::evaluation::{Evaluation, WriteError};
use crate::report::write_json;
use serde::Serialize;
use std::path::Path;

/// The contents of `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunInfo<'a> {
    /// The socnav version that made it.
    pub socnav_version: &'a str,
    /// The command line, as its words.
    pub command: &'a [String],
    /// The evaluated policy's name.
    pub policy: &'a str,
    /// The case set.
    pub phase: &'a str,
    /// Episodes evaluated.
    pub episodes: usize,
    /// The discount of the discounted-reward metric and of a learned policy's look-ahead.
    pub gamma: f64,
    /// Worker threads used.
    pub threads: usize,
    /// Wall time of the episodes, seconds.
    pub wall_seconds: f64,
}

impl Evaluation {
    /// The record of this evaluation, made by `command`.
    pub fn run_info<'a>(&'a self, command: &'a [String]) -> RunInfo<'a> {
        RunInfo {
            socnav_version: env!("CARGO_PKG_VERSION"),
            command,
            policy: &self.policy,
            phase: self.phase.name(),
            episodes: self.stats.len(),
            gamma: self.gamma,
            threads: self.threads,
            wall_seconds: self.wall_seconds,
        }
    }

    /// Writes [`Evaluation::run_info`] as `dir/run.json`, atomically.
    pub fn write_run_info(&self, dir: &Path, command: &[String]) -> Result<(), WriteError> {
        let path = dir.join(socnav_records::names::eval::RUN_JSON);
        write_json(&path, &self.run_info(command)).map_err(|source| WriteError { path, source })
    }
}

#[cfg(test)]
mod tests {
    use crate::{Policies, Suite, evaluate};
    use socnav_policy::OrcaRobot;
    use socnav_sim::{EnvConfig, Phase};

    #[test]
    fn the_record_names_the_command_and_the_evaluation() {
        let config = EnvConfig::default();
        let (orca, step) = (config.orca.clone(), config.env.time_step);
        let suite = Suite {
            config,
            phase: Phase::Test,
            episodes: 2,
        };
        let policies = Policies::new(0.9, move || {
            Box::new(OrcaRobot::new(0.0, orca.clone(), step))
        });
        let ev = evaluate(&suite, &policies, Some(1), &|_| {}).unwrap();
        let command = vec!["socnav".to_string(), "eval".to_string()];
        let json = serde_json::to_value(ev.run_info(&command)).unwrap();
        assert_eq!(json["command"], serde_json::json!(["socnav", "eval"]));
        assert_eq!(
            (json["episodes"].as_u64(), json["phase"].as_str()),
            (Some(2), Some("test"))
        );
        assert_eq!(json["gamma"], serde_json::json!(ev.gamma));
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(keys.len(), 8, "{keys:?}");
    }
}
