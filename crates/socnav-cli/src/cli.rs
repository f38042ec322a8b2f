//! Command-line definitions (clap). Raw arguments only; `commands::*` turn them into
//! validated configurations.

use clap::{Args, Parser, Subcommand};
use socnav_learn::RobotPolicySpec;
use socnav_learn::{NetKind, TrainOverrides};
use socnav_sim::named_parser as named;
use socnav_sim::{EnvSelection, Phase};
use std::path::PathBuf;

/// socnav: socially aware robot navigation — a CrowdNav-compatible crowd simulator,
/// baselines and evaluation, in Rust.
///
/// Typical first steps:
///   socnav eval --policy orca --episodes 500 --output runs/orca     evaluate ORCA on CrowdNav's 500 test cases
///   socnav bench sim                                                 simulator speed at 5 / 10 / 20 humans
///   socnav config show > my.toml                                     every default, ready to edit
///   socnav render runs/orca/episodes.jsonl --case 3 --output c3.gif   watch one episode (GIF)
///   socnav plot train runs/sarl                                       learning curves (PNG)
///   socnav report runs/orca runs/sarl --output report                 Markdown report with plots
#[derive(Debug, Parser)]
#[command(name = "socnav", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process: size does not matter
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
    ///
    /// Examples:
    ///   socnav train --policy sarl --quick --output runs/sarl-quick         a few minutes
    ///   socnav train --policy sarl --reward predictor --output runs/sarl_f SARL_f, collision > discomfort > goal
    ///   socnav train --resume --output runs/sarl                            continue a killed run, bit for bit
    ///   socnav train --resume --extend-to 20000 --output runs/sarl          train a finished run longer
    ///   socnav train --resume --from-model --output runs/sarl               checkpoint lost: go on from model.safetensors
    #[command(verbatim_doc_comment)]
    Train(TrainArgs),
    /// Render one episode of `episodes.jsonl` as GIF, MP4 (ffmpeg), PNG still or SVG plot
    ///
    /// Examples:
    ///   socnav render runs/sarl/episodes.jsonl --case 0 --output sarl-0.gif
    ///   socnav render runs/sarl/episodes.jsonl --case 0 --output sarl-0.svg        still trajectory plot
    ///   socnav render runs/sarl/episodes.jsonl --case 7 --output end.png           last frame as PNG
    ///   socnav render runs/sarl/episodes.jsonl --case 7 --output sarl-7.mp4        needs ffmpeg on PATH
    ///   socnav render E.jsonl --case 0 --output small.gif --width 320 --stride 2   smaller file
    ///
    /// The GIF shows the arena, obstacles, humans as numbered discs with fading trails and
    /// their goals (crosses), the robot (yellow) with its heading, path and goal (star), the
    /// discomfort ring (dashed, filled while too close), time and outcome, and for SARL the
    /// attention weight per human (colour and label) and the chosen action's value.
    #[command(verbatim_doc_comment)]
    Render(RenderArgs),
    /// Write the interactive episode viewer: one self-contained HTML file (no network)
    /// that plays episodes of `episodes.jsonl` side by side, with the attention, the 81
    /// action values (logged by `eval --log-action-values`) and the reward vector per step;
    /// or goal-seeking episodes (`goal eval --log-episodes`) with the map, sensor rays and
    /// commands
    ///
    /// Examples:
    ///   socnav view runs/sarl/episodes.jsonl --case 3 --output view.html
    ///   socnav view runs/sarl/episodes.jsonl runs/sarl_f/episodes.jsonl --case 3 --output sarl-vs-sarl_f.html
    ///   socnav view runs/sarl/episodes.jsonl --output all.html          every episode, one panel menu each
    ///   socnav view runs/goal-sl.jsonl --case 3 --output goal.html        a goal-seeking log: its episode 3
    ///
    /// Open the file in a browser; `view.html#frame=37` opens paused at frame 37.
    #[command(verbatim_doc_comment)]
    View(ViewArgs),
    /// Draw charts: learning curves from `train.csv`, bar charts from `metrics.json`.
    #[command(subcommand)]
    Plot(PlotCommand),
    /// Write a Markdown report (tables, plots, configs, commands) over result directories
    ///
    /// Examples:
    ///   socnav report runs/orca runs/sarl --output report        writes report/report.md + PNGs
    ///   socnav report docs/results/sarl-5 docs/results/cadrl-5 --labels SARL,CADRL --output r
    #[command(verbatim_doc_comment)]
    Report(ReportArgs),
    /// Run a whole experiment (train, evaluate, tabulate, plot, render, report); re-running
    /// it resumes where it stopped.
    #[command(subcommand)]
    Experiment(ExperimentCommand),
    /// Goal seeking among static and dynamic obstacles (Khare et al. 2018): train and
    /// evaluate the supervised and DQN controllers, check maps.
    #[command(subcommand)]
    Goal(crate::cmd_goal_args::GoalCommand),
    /// Record demonstrations of the scripted goal-seeking expert.
    Demos(crate::cmd_goal_args::DemosArgs),
    /// Drive the goal-seeking robot yourself in the terminal and record demonstrations.
    Play(crate::cmd_goal_args::PlayArgs),
}

/// `socnav experiment ...`.
#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// SARL vs SARL_f (the priority-based multi-objective framework) per human count, with
    /// the generalisation matrix (each model tested at every density), 95 % intervals,
    /// learning curves, predictor probes, renders of a case where they differ, a report.
    ///
    /// Examples:
    ///   socnav experiment sarl-f --output runs/sarl-f                      the slides' 20,000 episodes at 5,10,15,20
    ///   socnav experiment sarl-f --humans 5 --episodes 2000 --output runs/sarl-f-5
    ///   socnav experiment sarl-f --config configs/train/sarl-f-short.toml --output runs/sarl-f   a schedule that fits a few hours
    ///   socnav experiment sarl-f --quick --humans 5,10 --test-episodes 100 --output /tmp/sarl-f
    #[command(verbatim_doc_comment)]
    SarlF(socnav_experiment::SarlFRequest),
    /// The effect of the objective order (the slides' future work): SARL_f trained with
    /// every permutation of --objectives at one density, tabulated.
    ///
    /// Examples:
    ///   socnav experiment orders --objectives collision,discomfort,goal --humans 5 --episodes 5000 --output runs/orders
    ///   socnav experiment orders --objectives collision,goal --quick --test-episodes 100 --output /tmp/orders
    ///
    /// Each order trains into DIR/<order joined by '-'>/ exactly as `experiment sarl-f
    /// --methods sarl_f --order A,B,C --output DIR/A-B-C` would, so orders can be trained
    /// in parallel processes that way; a last `experiment orders` call picks them all up.
    #[command(verbatim_doc_comment)]
    Orders(socnav_experiment::OrdersRequest),
    /// Supervised learning vs DQN for goal seeking (Khare et al. 2018, III.C): both
    /// controllers on the same maps and seeds, dynamic obstacles re-sampled per episode;
    /// results.json, episodes.csv, report.md, a bar chart with error bars, renders.
    ///
    /// Example:
    ///   socnav experiment goal-seeking --episodes 1000 --with-expert --output runs/goal
    #[command(verbatim_doc_comment)]
    GoalSeeking(socnav_goal_learn::ExperimentRequest),
}

/// `socnav render` (its help text is on [`Command::Render`]).
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Episode file written by `socnav eval` (`DIR/episodes.jsonl`).
    #[arg(value_name = "EPISODES.jsonl")]
    pub episodes: PathBuf,
    /// Case index to render (as in `episodes.csv`'s `case` column).
    #[arg(long, default_value_t = 0)]
    pub case: u64,
    /// Output file; the extension picks the format: .gif, .mp4, .png or .svg.
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
    /// How the replay is timed and drawn.
    #[command(flatten)]
    pub options: socnav_render::ReplayOptions,
}

/// `socnav plot ...`.
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Learning curves from one or more training runs' `train.csv`: success, collision and
    /// timeout rate (moving window), discounted return, epsilon and loss against RL episode,
    /// validation points marked.
    ///
    /// Examples:
    ///   socnav plot train runs/sarl                              writes runs/sarl/train.png
    ///   socnav plot train runs/sarl runs/cadrl --labels SARL,CADRL --output compare.png
    ///   socnav plot train runs/sarl --window 500                 smoother curves
    #[command(verbatim_doc_comment)]
    Train(PlotTrainArgs),
    /// Bar charts with 95 % intervals of success rate, collision rate, navigation time and
    /// discomfort frequency across evaluation runs (`metrics.json`).
    ///
    /// Examples:
    ///   socnav plot eval runs/orca runs/sarl runs/cadrl --output compare.png
    ///   socnav plot eval runs/sarl-h5 runs/sarl-h10 --labels "5 humans,10 humans" --output humans.png
    #[command(verbatim_doc_comment)]
    Eval {
        /// Evaluation directories (with `metrics.json`, or `test/metrics.json`).
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// One label per run, comma-separated (default: the directory names).
        #[arg(long, value_delimiter = ',')]
        labels: Vec<String>,
        /// Output PNG.
        #[arg(long, value_name = "FILE.png")]
        output: PathBuf,
    },
    /// The reward-predictor monitor of a `--reward predictor` training run: the predicted
    /// reward of the four probe states (Success, Other, Discomfort, Collision) and the
    /// held-out ranking accuracy at every fit, from `DIR/predictor.csv`.
    ///
    /// Examples:
    ///   socnav plot probes runs/sarl_f                         writes runs/sarl_f/probes.png
    ///   socnav plot probes runs/sarl_f --output probes.png
    #[command(verbatim_doc_comment)]
    Probes {
        /// Training run directory (or its `predictor.csv`).
        #[arg(value_name = "DIR")]
        dir: PathBuf,
        /// Output PNG (default: DIR/probes.png).
        #[arg(long, value_name = "FILE.png")]
        output: Option<PathBuf>,
    },
}

/// `socnav report` (its help text is on [`Command::Report`]).
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Evaluation or training directories (`metrics.json`, `test/metrics.json`,
    /// `train.csv`, `config.toml`, `env.toml`, `run.json` are used where present).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// One label per directory, comma-separated (default: the directory names).
    #[arg(long, value_delimiter = ',')]
    pub labels: Vec<String>,
    /// Output directory for report.md and its PNG plots.
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Moving-window length for the learning curves.
    #[arg(long, default_value_t = 200)]
    pub window: usize,
}

/// `socnav train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Values over the train config (`socnav_learn::TrainOverrides`).
    #[command(flatten)]
    pub overrides: TrainOverrides,
    /// Output directory (refused if it exists and is not empty, unless --resume or --force).
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Training schedule (TOML; see configs/train/crowdnav.toml). Default: CrowdNav's.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Use the few-minute schedule (configs/train/quick.toml) instead of CrowdNav's.
    #[arg(long, conflicts_with = "config")]
    pub quick: bool,
    /// Environment.
    #[command(flatten)]
    pub env: EnvSelection,
    /// Continue the run in DIR from its last checkpoint (same final weights as an
    /// uninterrupted run).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// With --resume: raise the run's RL episodes to N (above its own) and go on training,
    /// also when the run had finished. Its first episodes stay as they were; the saved
    /// config.toml is updated, and the final test runs again at the end.
    #[arg(long, value_name = "N", requires = "resume")]
    pub extend_to: Option<usize>,
    /// With --resume, for a run whose checkpoint.safetensors is lost (e.g. a committed
    /// record: config.toml, env.toml, train.csv, train.log, model.safetensors, and for the
    /// predictor predictor.csv and reward_model.safetensors): rebuild the checkpoint as
    /// CrowdNav's `train.py --resume` does, loading the weights and refilling the replay
    /// memory with --refill-episodes episodes of the loaded policy, then go on. The weights
    /// continue, but the momentum, memory and generators do not: the run no longer matches
    /// an uninterrupted one, and train.log says so.
    #[arg(long, requires = "resume")]
    pub from_model: bool,
    /// With --from-model: episodes that refill the replay memory before training goes on
    /// (1..=100000; CrowdNav's resume plays 100).
    #[arg(long, value_name = "N", requires = "from_model", default_value_t = socnav_learn::CROWDNAV_REFILL_EPISODES)]
    pub refill_episodes: usize,
    /// Delete DIR's contents first.
    #[arg(long)]
    pub force: bool,
}

/// `socnav eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The robot.
    #[command(flatten)]
    pub robot: RobotPolicySpec,
    /// Environment.
    #[command(flatten)]
    pub env: EnvSelection,
    /// Case set: train (seeds from 2000), val (seeds 0..val_size) or test (seeds
    /// 1000..1000+test_size, CrowdNav's benchmark).
    #[arg(long, value_parser = named::<Phase>(), default_value = "test")]
    pub phase: Phase,
    /// Number of cases, from case 0 (CrowdNav's test set has 500).
    #[arg(long, default_value_t = 500)]
    pub episodes: usize,
    /// Output directory for metrics.json, episodes.csv, episodes.jsonl and config.toml.
    /// It must be new or empty (so no earlier file, e.g. an old render, sits beside the
    /// new results), unless --force.
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Clear a non-empty --output first.
    #[arg(long)]
    pub force: bool,
    /// Worker threads, 1..=1024 (results are identical for any count; at most one per
    /// episode is used). Default: all cores.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Render the first N episodes as GIFs into DIR/renders/ (case-K.gif).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub render: usize,
    /// Also render every episode that did not reach the goal.
    #[arg(long)]
    pub render_failures: bool,
    /// Log every action's look-ahead value (the 81 values a value network weighs) in
    /// episodes.jsonl, for the episode viewer (about six times larger a log; decisions
    /// unchanged). Learned policies only.
    #[arg(long)]
    pub log_action_values: bool,
    /// Also write DIR/view.html, the interactive episode viewer of every episode
    /// (`socnav view`).
    #[arg(long)]
    pub render_html: bool,
}

/// `socnav view` (its help text is on [`Command::View`]).
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Episode logs (`episodes.jsonl` of `socnav eval`, or a goal-seeking log of `socnav goal
    /// eval --log-episodes`); several play side by side.
    #[arg(required = true, value_name = "EPISODES.jsonl")]
    pub logs: Vec<PathBuf>,
    /// Cases to show: a crowd log's case, a goal log's episode index (repeat the flag;
    /// default every episode of each log).
    #[arg(long = "case", value_name = "K")]
    pub cases: Vec<u64>,
    /// The page's title (default: the logs' directories).
    #[arg(long)]
    pub title: Option<String>,
    /// The HTML file to write.
    #[arg(long, value_name = "FILE", default_value = "view.html")]
    pub output: PathBuf,
}

/// `socnav check ...`.
#[derive(Debug, Subcommand)]
pub enum CheckCommand {
    /// Replay an RVO2 golden-data file (one-step frames and free-running rollouts) and
    /// report the largest velocity and position errors. Exits non-zero above --tolerance.
    Orca(CheckOrcaArgs),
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
    Policy(BenchPolicyArgs),
}

/// `socnav config ...`.
#[derive(Debug, Subcommand)]
pub enum ConfigCommand {
    /// Print the resolved configuration as TOML (defaults, or FILE with overrides applied).
    Show {
        /// Environment.
        #[command(flatten)]
        env: EnvSelection,
    },
    /// Validate configuration files (environment or training configs, told apart by their
    /// keys); prints each file's first error.
    Check {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// `socnav plot train` (its help text is on [`PlotCommand::Train`]).
#[derive(Debug, Args)]
pub struct PlotTrainArgs {
    /// Training run directories (or `train.csv` files).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// One label per run, comma-separated (default: the directory names).
    #[arg(long, value_delimiter = ',')]
    pub labels: Vec<String>,
    /// Output PNG (default: DIR/train.png of the first run).
    #[arg(long, value_name = "FILE.png")]
    pub output: Option<PathBuf>,
    /// Moving-window length in episodes for rates and returns.
    #[arg(long, default_value_t = 200)]
    pub window: usize,
}

/// `socnav check orca` (its help text is on [`CheckCommand::Orca`]).
#[derive(Debug, Args)]
pub struct CheckOrcaArgs {
    /// The fixture (JSON, schema of shared/data/orca/README.md).
    #[arg(long, value_name = "FILE.json")]
    pub fixture: PathBuf,
    /// Largest absolute error accepted, m/s or m.
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// Print the full report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `socnav bench policy` (its help text is on [`BenchCommand::Policy`]).
#[derive(Debug, Args)]
pub struct BenchPolicyArgs {
    /// Networks to measure, comma-separated.
    #[arg(
        long,
        value_parser = named::<NetKind>(),
        value_delimiter = ',',
        default_value = "sarl,cadrl,lstm_rl,lm_sarl"
    )]
    pub policies: Vec<NetKind>,
    /// Crowd sizes for action selection.
    #[arg(long, value_delimiter = ',', default_value = "5,10,20")]
    pub humans: Vec<u32>,
    /// Repetitions per measurement (the median is reported).
    #[arg(long, default_value_t = 50)]
    pub repeats: usize,
    /// Print JSON: `{"act_ms": [{"policy","humans","ms"}], "train_batch_ms": [{"policy","humans","batch","ms"}]}`.
    #[arg(long)]
    pub json: bool,
    /// Also time action selection with the reward predictor in the look-ahead (SARL_f's
    /// case: a second network of SARL's size scores the 81 next states), rows with
    /// `"reward": "predictor"`.
    #[arg(long)]
    pub with_predictor: bool,
}
