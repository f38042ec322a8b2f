//! Command-line definitions of the goal-seeking commands (Khare et al. 2018):
//! `socnav play`, `socnav demos`, `socnav goal train|eval|check-map` and
//! `socnav experiment goal-seeking`. Raw arguments only; the `cmd_goal*` modules validate.

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Subcommand, ValueEnum};
use socnav_goal_learn::PredictionSetting;
use std::path::PathBuf;

/// Sensor layouts by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum LayoutName {
    /// Three sensors fanned ahead (-45, 0, +45 degrees), each sweeping 45 degrees, 3 m: the paper's RL robot.
    Front3,
    /// Six sensors every 60 degrees all around, each sweeping 60 degrees, 3 m.
    Around6,
    /// Six sensors fanned ahead (+-20, +-60, +-100 degrees), each sweeping 40 degrees, 3 m:
    /// the supervised robot's default (two sensors straddle the heading).
    Fan6,
    /// Twelve sensors fanned ahead (every 20 degrees from +-10 to +-110), each sweeping 20
    /// degrees, 3 m: fan6's field of view at twice its bearing resolution.
    Fan12,
    /// Twelve sensors every 30 degrees all around, each sweeping 30 degrees, 3 m (no blind side).
    Ring12,
}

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
    pub layout: LayoutName,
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
    pub layout: LayoutName,
    /// Keep episodes the expert failed (collision, timeout); by default only successes are written.
    #[arg(long)]
    pub keep_failures: bool,
    /// How the expert drives.
    #[command(flatten)]
    pub expert: ExpertArgs,
}

/// How the scripted expert drives (demonstrations and DAgger labels). Each flag left out
/// keeps the recipe's value (`socnav goal train --recipe`), or the expert's default.
#[derive(Clone, Debug, Args)]
pub struct ExpertArgs {
    /// The expert plans only locally (straight-line cost, no path over the map): easier
    /// to imitate from the sensors, trapped by walls between it and the goal.
    #[arg(long)]
    pub local_expert: bool,
    /// The expert perceives like the robot (72 ray hits, taken as static) and plans
    /// locally: the easiest expert to imitate.
    #[arg(long)]
    pub sensed_expert: bool,
    /// How the expert predicts moving obstacles over its rollouts: `full` (their true
    /// velocity), `range-rate` (only the part along the line from the robot, which range
    /// sensors measure: a teacher that decides on what its student can see), `still`
    /// (held where they are: purely reactive) or `simulated` (the world's own motion
    /// models stepped forward, bounces and ORCA steering included: a privileged teacher).
    /// Default full.
    #[arg(long, value_name = "HOW", value_parser = prediction())]
    pub expert_prediction: Option<PredictionSetting>,
    /// Extra clearance of the expert's planned path from static obstacles, metres, in [0, 1].
    /// Default 0.15.
    #[arg(long, value_name = "M")]
    pub expert_margin: Option<f64>,
    /// Distance from static obstacles the expert keeps while following its path, metres,
    /// in [0, 1] (its obstacle-avoiding search keeps 0.6 of it). Default 0.2.
    #[arg(long, value_name = "M")]
    pub expert_static_gap: Option<f64>,
    /// Distance from moving obstacles the expert keeps while following its path, metres,
    /// in [0, 2] (its search keeps 0.625 of it). Larger: a more careful driver. Default 0.4.
    #[arg(long, value_name = "M")]
    pub expert_dynamic_gap: Option<f64>,
    /// Lowest speed the expert drives at, m/s, in [0, 1] (capped at the robot's v_max): with
    /// 0.2, like the DQN's slowest action, it steers around moving obstacles instead of
    /// waiting for them. Default 0.
    #[arg(long, value_name = "M/S")]
    pub expert_min_speed: Option<f64>,
    /// How far ahead the expert's obstacle-avoiding search rolls out its candidate
    /// commands against obstacles moving at constant velocity, seconds, in (0, 10].
    /// Default 1.6.
    #[arg(long, value_name = "S")]
    pub expert_horizon: Option<f64>,
    /// How far ahead that search (and the path-following check) keeps the gap to moving
    /// obstacles, seconds, in (0, 10]; beyond it only static obstacles count. With
    /// `--expert-prediction simulated` use the horizon (1.6): 97.6 % on cluttered against
    /// 94.9 % at the default 1 s.
    #[arg(long, value_name = "S")]
    pub expert_dynamic_horizon: Option<f64>,
    /// Linear x angular velocity samples of that search, e.g. 6x11 (v in 2..=50, omega in
    /// 3..=101). Default 6x11.
    #[arg(long, value_name = "VxW", value_parser = parse_samples)]
    pub expert_samples: Option<(usize, usize)>,
}

/// The parser of `--expert-prediction`: the library's names, listed in `--help`.
fn prediction() -> impl TypedValueParser<Value = PredictionSetting> {
    PossibleValuesParser::new(PredictionSetting::ALL.map(PredictionSetting::name))
        .try_map(|s| s.parse::<PredictionSetting>())
}

fn parse_samples(s: &str) -> Result<(usize, usize), String> {
    let (v, w) = s
        .split_once('x')
        .ok_or_else(|| format!("{s:?}: expected VxW, e.g. 6x11"))?;
    let n = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|e| format!("{s:?}: {t:?} is not a count ({e})"))
    };
    Ok((n(v)?, n(w)?))
}

/// `X,Y`: two finite numbers (spaces around them allowed), each within +-1e6.
pub(crate) fn parse_xy(s: &str) -> Result<(f64, f64), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("{s:?}: expected X,Y, e.g. 5,0 or -1,2"))?;
    let n = |t: &str| match t.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= socnav_goal::bridge::MAX_POSITION => Ok(v),
        Ok(v) => Err(format!(
            "{s:?}: {v} is out of range (allowed finite values within +-{})",
            socnav_goal::bridge::MAX_POSITION
        )),
        Err(e) => Err(format!("{s:?}: {t:?} is not a number ({e}); expected X,Y")),
    };
    Ok((n(x)?, n(y)?))
}

/// Goal-seeking controllers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum GoalPolicy {
    /// Supervised regressor observation -> (v, omega), trained on demonstrations.
    Sl,
    /// DQN over discrete (v, omega), trained on the maps.
    Dqn,
    /// The scripted expert (path planner + dynamic window); nothing to train.
    Expert,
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
    pub policy: Option<GoalPolicy>,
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
    /// sl: DAgger rounds after the first fit — the regressor drives, the expert labels the
    /// states it visits, the frames join the training set (0: plain behaviour cloning).
    /// Default 0.
    #[arg(long)]
    pub dagger_rounds: Option<usize>,
    /// sl: episodes per map and DAgger round. Default 40.
    #[arg(long)]
    pub dagger_episodes: Option<usize>,
    /// sl: return the DAgger round's regressor that drove best (each scored on the
    /// episodes it drove; the last one on one more set) instead of the last one.
    #[arg(long)]
    pub dagger_keep_best: bool,
    /// sl: extra loss weight of DAgger frames where the regressor's command, held for
    /// --dagger-consequence-hold and followed by the expert, collides while the expert's
    /// own label does not (consequence weighting after AggreVaTe; 0: off), in [0, 100].
    /// Default 0.
    #[arg(long, value_name = "W")]
    pub dagger_consequence_weight: Option<f64>,
    /// sl: how long the tried command is held for --dagger-consequence-weight, seconds, in
    /// (0, 5]. Default 0.6.
    #[arg(long, value_name = "S")]
    pub dagger_consequence_hold: Option<f64>,
    /// sl: how long the expert drives on after it, seconds, in (0, 10]. Default 1.6.
    #[arg(long, value_name = "S")]
    pub dagger_consequence_horizon: Option<f64>,
    /// sl: with --dagger-consequence-weight, where the expert's own label collides within
    /// the hold and horizon, train on the closest command of its 6x11 search grid that does
    /// not (weighed up) instead.
    #[arg(long)]
    pub dagger_consequence_relabel: bool,
    /// sl: with --dagger-consequence-weight, the regressor itself (not the expert) drives
    /// on after the held command: frames weigh up where the label would have saved the
    /// regressor as it is (measured: no gain over the expert driving on; docs/goal-seeking.md).
    #[arg(long)]
    pub dagger_consequence_learner: bool,
    /// sl: train K regressors together (seeds --seed .. --seed + K - 1) on the same
    /// aggregated data, their ensemble driving every DAgger round, so the states labelled
    /// are those the deployed ensemble visits; model.safetensors holds all K. In 1..=32.
    /// Measured worse than training the members apart and combining them with `socnav goal
    /// ensemble` (docs/goal-seeking.md). Default 1.
    #[arg(long, value_name = "K")]
    pub dagger_members: Option<usize>,
    /// sl: with --dagger-members K, the first N rounds each member drives alone and keeps
    /// the frames it gathers (as if trained apart: member k is exactly the model of seed
    /// --seed + k), the rounds after them the ensemble drives and every member learns its
    /// frames. 0 (default): the ensemble drives from the first round. In 0..=--dagger-rounds.
    #[arg(long, value_name = "N")]
    pub dagger_solo_rounds: Option<usize>,
    /// sl: the expert that labels the DAgger rounds (use the settings the demonstrations
    /// were recorded with).
    #[command(flatten)]
    pub expert: ExpertArgs,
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
    pub policy: GoalPolicy,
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
    pub expert: ExpertArgs,
}

/// `socnav experiment goal-seeking`.
#[derive(Debug, Args)]
pub struct GoalExperimentArgs {
    /// Supervised model.
    #[arg(
        long,
        value_name = "FILE",
        default_value = "models/goal-sl.safetensors"
    )]
    pub sl: PathBuf,
    /// DQN model.
    #[arg(
        long,
        value_name = "FILE",
        default_value = "models/goal-dqn.safetensors"
    )]
    pub dqn: PathBuf,
    /// Maps to compare on.
    #[arg(long, value_name = "FILE", num_args = 1.., default_values = ["maps/open.toml", "maps/cluttered.toml", "maps/corridor.toml", "maps/corner.toml"])]
    pub map: Vec<PathBuf>,
    /// Episodes per map and controller.
    #[arg(long, default_value_t = 1000)]
    pub episodes: u64,
    /// First seed (the default keeps clear of training and demonstration seeds).
    #[arg(long, default_value_t = 1_000_000)]
    pub seed: u64,
    /// Also run the scripted expert as a reference.
    #[arg(long)]
    pub with_expert: bool,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub output: PathBuf,
}

/// `socnav goal bridge`.
#[derive(Debug, Args)]
pub struct GoalBridgeArgs {
    /// Which learned controller (sl or dqn; the expert needs the map and cannot drive blind).
    #[arg(long, value_enum)]
    pub policy: GoalPolicy,
    /// Model file.
    #[arg(long, value_name = "FILE")]
    pub model: PathBuf,
    /// Goal position `X,Y` in the odometry frame, metres, finite within +-1e6 (otherwise
    /// the goal topic sets it), e.g. `--goal 5,0`, `--goal -1,2` or `--goal=-1.5,2`.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_xy)]
    pub goal: Option<(f64, f64)>,
    /// Stop (publish zero velocity) within this distance of the goal, metres, in (0, 10].
    #[arg(long, default_value_t = 0.1, value_name = "M")]
    pub goal_tolerance: f64,
    /// sensor_msgs/LaserScan topic.
    #[arg(long, default_value = "/scan")]
    pub scan_topic: String,
    /// One sensor_msgs/Range topic per sensor of the model's layout, in its order
    /// (replaces the scan), e.g. /sonar/0,/sonar/1,/sonar/2.
    #[arg(long, value_delimiter = ',', value_name = "TOPICS")]
    pub range_topics: Vec<String>,
    /// The Range values are raw AmigoBot sonar units (0..4820), mapped by its profile.
    #[arg(long)]
    pub amigobot_ranges: bool,
    /// nav_msgs/Odometry topic.
    #[arg(long, default_value = "/odom")]
    pub odom_topic: String,
    /// geometry_msgs/PoseStamped goal topic.
    #[arg(long, default_value = "/goal_pose")]
    pub goal_topic: String,
    /// geometry_msgs/Twist command topic.
    #[arg(long, default_value = "/cmd_vel")]
    pub cmd_topic: String,
    /// Distance from the robot's centre to its range sensors, metres, in [0, 5] (the
    /// simulated sensors read from the rim of the 0.2 m robot: 0.2 for a centred lidar).
    #[arg(long, default_value_t = 0.2, value_name = "M")]
    pub sensor_offset: f64,
    /// Largest forward speed sent, m/s, in (0, 10].
    #[arg(long, default_value_t = 1.0, value_name = "M/S")]
    pub v_max: f64,
    /// Largest turn rate sent, rad/s, in (0, 20].
    #[arg(long, default_value_t = 2.0, value_name = "RAD/S")]
    pub omega_max: f64,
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
