//! Command-line definitions of the goal-seeking commands (Khare et al. 2018):
//! `socnav play`, `socnav demos`, `socnav goal train|eval|check-map` and
//! `socnav experiment goal-seeking` (whose flags are
//! `socnav_goal_learn::ExperimentRequest`'s). Raw arguments only; the `cmd_goal*` modules validate.

use clap::{Args, Subcommand};
use socnav_goal::LayoutPreset;
use socnav_goal_learn::{DaggerOverrides, ExpertOverrides, PolicyKind};
use std::path::PathBuf;

/// `socnav play`: drive the robot yourself and record demonstrations.
#[derive(Debug, Args)]
pub struct PlayArgs {
    /// Map file (TOML; see maps/).
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Demonstration file to write (JSON Lines; one line per frame).
    #[arg(long, value_name = "FILE", default_value = "demos-human.jsonl")]
    pub output: PathBuf,
    /// Episodes to play, at least 1 (a new one starts after each goal, collision or
    /// timeout; q quits).
    #[arg(long, default_value_t = 5)]
    pub episodes: u32,
    /// First episode seed (episode k uses seed + k, wrapping past u64::MAX).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sensors recorded in the file (and drawn).
    #[arg(long, value_enum, default_value = "fan6")]
    pub layout: LayoutPreset,
    /// Milliseconds per frame (the simulation step is the map's time step).
    #[arg(long, default_value_t = 200)]
    pub frame_ms: u64,
    /// Play these keys without a terminal, one character per frame: u(p) d(own) l(eft)
    /// r(ight) s(top) q(uit), `.` for a frame without a key; any other character is
    /// refused (naming it and its position).
    #[arg(long, value_name = "KEYS", conflicts_with = "web")]
    pub script: Option<String>,
    /// Play in a browser instead of the terminal: serves the game on
    /// http://127.0.0.1:PORT/ (each finished episode is written at once; closing the tab
    /// loses at most the episode in progress).
    #[arg(long)]
    pub web: bool,
    /// Port of --web on 127.0.0.1 (0: any free port).
    #[arg(long, default_value_t = 8765, requires = "web")]
    pub port: u16,
}

/// `socnav demos`: demonstrations from the scripted expert.
#[derive(Debug, Args)]
pub struct DemosArgs {
    /// Map file (TOML).
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Episodes to record.
    #[arg(long, default_value_t = 100)]
    pub episodes: u32,
    /// Demonstration file to write.
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
    /// First episode seed (episode k uses seed + k, wrapping past u64::MAX).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sensors recorded in the file.
    #[arg(long, value_enum, default_value = "fan6")]
    pub layout: LayoutPreset,
    /// Keep episodes the expert failed (collision, timeout); by default only successes are written.
    #[arg(long)]
    pub keep_failures: bool,
    /// How the expert drives.
    #[command(flatten)]
    pub expert: ExpertOverrides,
}

/// `socnav goal ...`.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process: size does not matter
pub enum GoalCommand {
    /// Train a goal-seeking controller: `--policy sl --demos FILE...`, `--policy dqn --map
    /// FILE...` or `--recipe FILE` (configs/goal/recipe-*.toml).
    Train(GoalTrainArgs),
    /// Evaluate a controller on a map: success, collision, timeout, distance.
    Eval(GoalEvalArgs),
    /// Drive a real robot: rosbridge JSON lines in on stdin (LaserScan or Range, Odometry,
    /// goal pose), Twist commands out on stdout; `--loopback MAP` drives a simulated robot
    /// through the same messages.
    ///
    /// With ROS 2 and rosbridge_server on the robot, one relay connects them, e.g.
    /// `websocat -t ws://ROBOT:9090 sh-c:'socnav goal bridge --policy dqn --model
    /// models/goal-dqn.safetensors'`.
    Bridge(GoalBridgeArgs),
    /// Combine supervised models trained with different seeds (or on different sensors)
    /// into one ensemble file, which `eval`, `bridge` and `experiment goal-seeking` load
    /// like a single model: each frame's command is decoded from the mean of the members'
    /// outputs, each member reading its own sensor layout.
    Ensemble {
        /// Member model files (single models or ensembles; the same output head and speed
        /// scales; sensors and inputs may differ).
        #[arg(long = "model", value_name = "FILE", required = true, num_args = 1..)]
        models: Vec<PathBuf>,
        /// The ensemble file to write (atomically).
        #[arg(long, value_name = "FILE")]
        output: PathBuf,
    },
    /// Validate map files (prints each file's first error).
    CheckMap {
        /// Map files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

/// `socnav goal train`.
#[derive(Debug, Args)]
pub struct GoalTrainArgs {
    /// Which controller (needed without --recipe; with it, it must be the recipe's).
    #[arg(long, value_enum, required_unless_present = "recipe")]
    pub policy: Option<PolicyKind>,
    /// Training recipe (TOML or JSON of GoalRecipe, e.g. configs/goal/recipe-sl-dagger.toml):
    /// policy, demonstrations, maps, `[sl]` / `[dqn]` settings, `[dagger]` and `[expert]` in one
    /// file, paths relative to it. The flags override it field by field: --demos and --map
    /// replace its lists, --config and --dagger-config its sections, the others single
    /// fields.
    #[arg(long, value_name = "FILE")]
    pub recipe: Option<PathBuf>,
    /// Demonstration files (sl).
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub demos: Vec<PathBuf>,
    /// Training maps (dqn: episodes cycle through them; sl: the maps of the DAgger rounds).
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub map: Vec<PathBuf>,
    /// sl: DAgger settings file (TOML or JSON of DaggerSettings, e.g.
    /// configs/goal/dagger.toml; every field optional, named like the --dagger-* flags,
    /// which override it).
    #[arg(long, value_name = "FILE")]
    pub dagger_config: Option<PathBuf>,
    /// sl: DAgger settings over --dagger-config (or the recipe's `[dagger]`).
    #[command(flatten)]
    pub dagger: DaggerOverrides,
    /// sl: the expert that labels the DAgger rounds (use the settings the demonstrations
    /// were recorded with).
    #[command(flatten)]
    pub expert: ExpertOverrides,
    /// Output directory (model.safetensors, metrics.json, curves, figures); refused when not empty unless --force.
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
    /// Settings file (JSON or TOML of SlConfig / DqnConfig; every field optional).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Seed (overrides the settings file).
    #[arg(long)]
    pub seed: Option<u64>,
    /// sl: epochs (overrides the settings file).
    #[arg(long)]
    pub epochs: Option<usize>,
    /// dqn: environment steps (overrides the settings file).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Also copy the model to this file (e.g. models/goal-dqn.safetensors).
    #[arg(long, value_name = "FILE")]
    pub save_model: Option<PathBuf>,
    /// Delete the output directory's contents first.
    #[arg(long)]
    pub force: bool,
}

/// `socnav goal eval`.
#[derive(Debug, Args)]
pub struct GoalEvalArgs {
    /// Which controller.
    #[arg(long, value_enum)]
    pub policy: PolicyKind,
    /// Model file (sl, dqn). With sl, several `--model` files drive as one ensemble: each
    /// frame's command is decoded from the mean of their outputs.
    #[arg(long, value_name = "FILE")]
    pub model: Vec<PathBuf>,
    /// Map file.
    #[arg(long, value_name = "FILE")]
    pub map: PathBuf,
    /// Episodes (seeds seed..seed+episodes).
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    /// First seed. The default keeps clear of training seeds.
    #[arg(long, default_value_t = 1_000_000)]
    pub seed: u64,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// List the first N failed episodes (seed, outcome, what was hit, where).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub show_failures: usize,
    /// Write every episode, step by step (map, poses, moving obstacles, sensor readings,
    /// commands, rewards), to FILE (JSON Lines, written atomically), for `socnav view`.
    #[arg(long, value_name = "FILE")]
    pub log_episodes: Option<PathBuf>,
    /// How the expert drives (`--policy expert`).
    #[command(flatten)]
    pub expert: ExpertOverrides,
}

/// `socnav goal bridge`.
#[derive(Debug, Args)]
pub struct GoalBridgeArgs {
    /// Which learned controller (sl or dqn; the expert needs the map and cannot drive blind).
    #[arg(long, value_enum)]
    pub policy: PolicyKind,
    /// Model file.
    #[arg(long, value_name = "FILE")]
    pub model: PathBuf,
    /// Topics, goal and limits.
    #[command(flatten)]
    pub driver: socnav_goal::DriverSettings,
    /// The Range values are raw AmigoBot sonar units (0..4820), mapped by its profile.
    #[arg(long)]
    pub amigobot_ranges: bool,
    /// Instead of stdin/stdout, drive a simulated robot on this map through the same
    /// messages (a 360-beam scan from its centre) and print each episode's outcome.
    #[arg(long, value_name = "MAP")]
    pub loopback: Option<PathBuf>,
    /// Loopback: episodes (seeds seed..seed+episodes).
    #[arg(long, default_value_t = 10)]
    pub episodes: u64,
    /// Loopback: first seed.
    #[arg(long, default_value_t = 1_000_000)]
    pub seed: u64,
}
