//! Command-line definitions (clap). Raw arguments only; `commands::*` turn them into
//! validated configurations.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// socnav: socially aware robot navigation — a CrowdNav-compatible crowd simulator,
/// baselines and evaluation, in Rust.
///
/// Typical first steps:
///   socnav eval --policy orca --episodes 500 --output runs/orca     evaluate ORCA on CrowdNav's 500 test cases
///   socnav bench sim                                                 simulator speed at 5 / 10 / 20 humans
///   socnav config show > my.toml                                     every default, ready to edit
#[derive(Debug, Parser)]
#[command(name = "socnav", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate a robot policy on a suite of cases and write metrics, per-episode CSV and
    /// full trajectories.
    Eval(EvalArgs),
    /// Check an implementation against reference data (`socnav check orca --fixture FILE`).
    #[command(subcommand)]
    Check(CheckCommand),
    /// Measure speed (`socnav bench sim`).
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Show or validate environment configurations.
    #[command(subcommand)]
    Config(ConfigCommand),
    /// Train a value-network policy: imitation learning from ORCA, then TD reinforcement
    /// learning, with CrowdNav's schedule by default.
    Train(TrainArgs),
    /// Goal seeking among static and dynamic obstacles (Khare et al. 2018): train and
    /// evaluate the supervised and DQN controllers, check maps.
    #[command(subcommand)]
    Goal(crate::cmd_goal_args::GoalCommand),
    /// Record demonstrations of the scripted goal-seeking expert.
    Demos(crate::cmd_goal_args::DemosArgs),
    /// Drive the goal-seeking robot yourself in the terminal and record demonstrations.
    Play(crate::cmd_goal_args::PlayArgs),
    /// Run a named experiment (`socnav experiment goal-seeking`).
    #[command(subcommand)]
    Experiment(crate::cmd_goal_args::ExperimentCommand),
}

/// `socnav train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Value network to train (overrides `policy` in the train config).
    #[arg(long, value_enum)]
    pub policy: Option<LearnedPolicy>,
    /// Output directory (refused if it exists and is not empty, unless --resume or --force).
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Training schedule (TOML; see configs/train-crowdnav.toml). Default: CrowdNav's.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Use the few-minute schedule (configs/train-quick.toml) instead of CrowdNav's.
    #[arg(long, conflicts_with = "config")]
    pub quick: bool,
    /// Seed of initialisation and batch sampling (overrides the train config).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Environment.
    #[command(flatten)]
    pub env: EnvArgs,
    /// Continue the run in DIR from its last checkpoint (same final weights as an
    /// uninterrupted run).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Delete DIR's contents first.
    #[arg(long)]
    pub force: bool,
}

/// Robot policies available to `eval`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum PolicyName {
    /// CrowdNav's ORCA robot (RVO2 semantics; see --safety-space).
    Orca,
    /// Straight to the goal at v_pref, ignoring humans.
    Linear,
    /// CADRL value network (needs --model).
    Cadrl,
    /// LSTM-RL value network (needs --model).
    LstmRl,
    /// SARL value network (needs --model).
    Sarl,
    /// LM-SARL value network (needs --model).
    LmSarl,
}

/// Learnable policies (`socnav train`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum LearnedPolicy {
    /// CADRL (trains against one human, as in CrowdNav).
    Cadrl,
    /// LSTM-RL.
    LstmRl,
    /// SARL (attention over humans).
    Sarl,
    /// SARL with local maps.
    LmSarl,
}

/// Scenario names (as in CrowdNav's config).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum ScenarioName {
    /// Humans on a circle, crossing to the opposite side.
    CircleCrossing,
    /// Humans crossing a square from side to side.
    SquareCrossing,
    /// CrowdNav's mixture of static and moving crowds.
    Mixed,
}

/// Case sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PhaseName {
    /// Training cases (seeds 2000...).
    Train,
    /// Validation cases (seeds 0..val_size).
    Val,
    /// Test cases (seeds 1000..1000+test_size), CrowdNav's benchmark.
    Test,
}

/// Environment selection shared by several commands.
#[derive(Debug, Args, Clone)]
pub struct EnvArgs {
    /// Environment config (TOML). Without it, CrowdNav's defaults are used
    /// (see `socnav config show`). The flags below override the file.
    #[arg(long = "env-config", value_name = "FILE")]
    pub env_config: Option<PathBuf>,
    /// Number of humans (overrides sim.human_num).
    #[arg(long)]
    pub humans: Option<u32>,
    /// Scenario of the evaluated phase (overrides sim.test_sim, or sim.train_val_sim for
    /// train/val).
    #[arg(long, value_enum)]
    pub scenario: Option<ScenarioName>,
    /// Make the robot visible to humans (overrides robot.visible).
    #[arg(long)]
    pub visible_robot: bool,
    /// Randomise human v_pref and radius (overrides env.randomize_attributes).
    #[arg(long)]
    pub randomize_attributes: bool,
}

/// `socnav eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Robot policy.
    #[arg(long, value_enum, default_value = "orca")]
    pub policy: PolicyName,
    /// Environment.
    #[command(flatten)]
    pub env: EnvArgs,
    /// Case set.
    #[arg(long, value_enum, default_value = "test")]
    pub phase: PhaseName,
    /// Number of cases, from case 0 (CrowdNav's test set has 500).
    #[arg(long, default_value_t = 500)]
    pub episodes: usize,
    /// Output directory for metrics.json, episodes.csv, episodes.jsonl and config.toml.
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Weights of a learned policy (`model.safetensors` from `socnav train`, or a file in
    /// `models/`).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// ORCA robot: extra radius in its solver, metres (CrowdNav tests with 0; its
    /// imitation demonstrator uses 0.15).
    #[arg(long, default_value_t = 0.0)]
    pub safety_space: f64,
    /// Worker threads (results are identical for any count). Default: all cores.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Discount factor for the discounted-reward metric (CrowdNav: 0.9).
    #[arg(long, default_value_t = 0.9)]
    pub gamma: f64,
}

/// `socnav check ...`.
#[derive(Debug, Subcommand)]
pub enum CheckCommand {
    /// Replay an RVO2 golden-data file (one-step frames and free-running rollouts) and
    /// report the largest velocity and position errors. Exits non-zero above --tolerance.
    Orca {
        /// The fixture (JSON, schema of shared/data/orca/README.md).
        #[arg(long, value_name = "FILE.json")]
        fixture: PathBuf,
        /// Largest absolute error accepted, m/s or m.
        #[arg(long, default_value_t = 1e-4)]
        tolerance: f64,
        /// Print the full report as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// `socnav bench ...`.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Environment steps per second (reset included) with the ORCA robot over the test
    /// cases, one core.
    Sim {
        /// Crowd sizes to measure, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "5,10,20")]
        humans: Vec<u32>,
        /// Minimum measuring time per crowd size, seconds.
        #[arg(long, default_value_t = 2.0)]
        seconds: f64,
        /// Print the rows as JSON (`[{"humans", "steps_per_second", "episodes_per_second"}]`).
        #[arg(long)]
        json: bool,
    },
    /// Value-network speed: action selection (81 look-aheads as one batch) at 5, 10, 20
    /// humans and one training batch (B = 100, 5 humans), one thread, medians.
    Policy {
        /// Networks to measure, comma-separated.
        #[arg(
            long,
            value_enum,
            value_delimiter = ',',
            default_value = "sarl,cadrl,lstm_rl,lm_sarl"
        )]
        policies: Vec<LearnedPolicy>,
        /// Crowd sizes for action selection.
        #[arg(long, value_delimiter = ',', default_value = "5,10,20")]
        humans: Vec<u32>,
        /// Repetitions per measurement (the median is reported).
        #[arg(long, default_value_t = 50)]
        repeats: usize,
        /// Print JSON: `{"act_ms": [{"policy","humans","ms"}], "train_batch_ms": [{"policy","humans","batch","ms"}]}`.
        #[arg(long)]
        json: bool,
    },
}

/// `socnav config ...`.
#[derive(Debug, Subcommand)]
pub enum ConfigCommand {
    /// Print the resolved configuration as TOML (defaults, or FILE with overrides applied).
    Show {
        /// Environment.
        #[command(flatten)]
        env: EnvArgs,
    },
    /// Validate configuration files; prints each file's first error.
    Check {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}
