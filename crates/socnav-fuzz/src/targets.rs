//! One named fuzz target per parser or loader of the workspace. Each target is a plain
//! `fn(&[u8]) -> Parsed` that hands the bytes to the real public library function (not the
//! `socnav` binary) and only reports whether it returned `Ok` or `Err`: an `Err` is the
//! parser doing its job, a panic or a hang is a finding. Loaders that only take a path get
//! the bytes through a file in this thread's scratch folder ([`crate::scratch`]).
//!
//! Where a loader returns something the caller uses at once (a controller, a sensor map, an
//! environment), the target also makes the first use the CLI makes of it (one command, the
//! obstacle polygons, one reset), so "loads but cannot be used" panics are found too.

use socnav_goal::{Bridge, BridgeConfig, GoalMap, Pgm, RosMap, SensorLayout, SensorProfile};
use socnav_goal_learn::SensingController;
use socnav_learn::Learner;
use socnav_learn::{NetKind, ValueNetwork};
use socnav_learn::{ReplayMemory, Sample};
use socnav_sim::{EnvConfig, Kinematics, Phase, ResetOptions, Vec2};
use std::borrow::Cow;
use std::path::Path;
use std::sync::OnceLock;

/// What a target's parser said about one input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parsed {
    /// Accepted.
    Ok,
    /// Rejected with an error (the expected answer to most fuzzed inputs).
    Err,
}

impl<T, E> From<&Result<T, E>> for Parsed {
    fn from(r: &Result<T, E>) -> Self {
        if r.is_ok() { Parsed::Ok } else { Parsed::Err }
    }
}

fn parsed<T, E>(r: Result<T, E>) -> Parsed {
    Parsed::from(&r)
}

/// The shape of a target's input, which picks the structure-aware mutations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A TOML document.
    Toml,
    /// One JSON document.
    Json,
    /// JSON Lines (one JSON value per line).
    JsonLines,
    /// A safetensors file (length-prefixed JSON header, then tensor bytes).
    SafeTensors,
    /// Line-oriented text (CSV, YAML, comma lists).
    Text,
    /// Binary (an image).
    Bytes,
}

/// A fuzz target.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// The name used by `--target`, the finding folders and the tests.
    pub name: &'static str,
    /// The library function(s) the target calls.
    pub function: &'static str,
    /// What its inputs look like.
    pub format: Format,
    /// Runs one input.
    pub run: fn(&[u8]) -> Parsed,
}

/// The bytes as text: invalid UTF-8 replaced, so non-UTF-8 inputs still reach the parser.
fn text(bytes: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// Every target, in a fixed order.
pub const TARGETS: &[Target] = &[
    Target {
        name: "sim_env_config_toml",
        function: "socnav_sim::EnvConfig::from_toml_str",
        format: Format::Toml,
        run: sim_env_config_toml,
    },
    Target {
        name: "sim_env_config_file",
        function: "socnav_sim::EnvConfig::load",
        format: Format::Toml,
        run: sim_env_config_file,
    },
    Target {
        name: "sim_env_build",
        function: "EnvConfig::from_toml_str + socnav_sim::CrowdEnv::new + CrowdEnv::reset (test case 0)",
        format: Format::Toml,
        run: sim_env_build,
    },
    Target {
        name: "sim_episodes_jsonl",
        function: "socnav_sim::read_jsonl",
        format: Format::JsonLines,
        run: sim_episodes_jsonl,
    },
    Target {
        name: "learn_train_config_toml",
        function: "socnav_learn::TrainConfig::from_toml_str",
        format: Format::Toml,
        run: learn_train_config_toml,
    },
    Target {
        name: "learn_train_config_file",
        function: "socnav_learn::TrainConfig::load",
        format: Format::Toml,
        run: learn_train_config_file,
    },
    Target {
        name: "learn_checkpoint",
        function: "socnav_learn::checkpoint::load (into a CADRL learner, reward `crowdnav`)",
        format: Format::SafeTensors,
        run: learn_checkpoint,
    },
    Target {
        name: "learn_saved_model",
        function: "socnav_learn::checkpoint::load_saved_model",
        format: Format::SafeTensors,
        run: learn_saved_model,
    },
    Target {
        name: "learn_reward_model",
        function: "socnav_learn::RewardPredictor::load_model",
        format: Format::SafeTensors,
        run: learn_reward_model,
    },
    Target {
        name: "learn_predictor_state",
        function: "socnav_learn::PredictorRun::load",
        format: Format::SafeTensors,
        run: learn_predictor_state,
    },
    Target {
        name: "learn_train_log_wall_seconds",
        function: "socnav_learn::last_wall_seconds",
        format: Format::Text,
        run: learn_train_log_wall_seconds,
    },
    Target {
        name: "learn_anchors_json",
        function: "serde_json::from_slice + socnav_learn::anchors_from_json",
        format: Format::Json,
        run: learn_anchors_json,
    },
    Target {
        name: "nn_tensor_file_bytes",
        function: "socnav_nn::TensorFile::from_bytes",
        format: Format::SafeTensors,
        run: nn_tensor_file_bytes,
    },
    Target {
        name: "nn_tensor_file_load",
        function: "socnav_nn::TensorFile::load + TensorFile::read_params (CADRL)",
        format: Format::SafeTensors,
        run: nn_tensor_file_load,
    },
    Target {
        name: "orca_fixture_json",
        function: "socnav_orca::fixture::parse",
        format: Format::Json,
        run: orca_fixture_json,
    },
    Target {
        name: "orca_fixture_replay",
        function: "socnav_orca::fixture::load + fixture::replay (what `socnav check orca` runs)",
        format: Format::Json,
        run: orca_fixture_replay,
    },
    Target {
        name: "mo_objective_order",
        function: "socnav_mo::ObjectiveOrder::parse",
        format: Format::Text,
        run: mo_objective_order,
    },
    Target {
        name: "mo_weighted_sum",
        function: "socnav_mo::WeightedSum::parse",
        format: Format::Text,
        run: mo_weighted_sum,
    },
    Target {
        name: "render_episode_case",
        function: "socnav_render::load_case (the first case in the file)",
        format: Format::JsonLines,
        run: render_episode_case,
    },
    Target {
        name: "render_train_csv",
        function: "socnav_render::read_train_log",
        format: Format::Text,
        run: render_train_csv,
    },
    Target {
        name: "render_probes_csv",
        function: "socnav_render::parse_probes",
        format: Format::Text,
        run: render_probes_csv,
    },
    Target {
        name: "render_metrics_json",
        function: "socnav_render::read_metrics",
        format: Format::Json,
        run: render_metrics_json,
    },
    Target {
        name: "goal_map_toml",
        function: "socnav_goal::GoalMap::load (ros/lab.yaml + lab.pgm beside it)",
        format: Format::Toml,
        run: goal_map_toml,
    },
    Target {
        name: "goal_ros_map_yaml",
        function: "socnav_goal::RosMap::load (lab.pgm beside it) + RosMap::obstacle_polygons",
        format: Format::Text,
        run: goal_ros_map_yaml,
    },
    Target {
        name: "goal_ros_map_pgm",
        function: "socnav_goal::RosMap::load (lab.yaml naming the fuzzed image) + obstacle_polygons",
        format: Format::Bytes,
        run: goal_ros_map_pgm,
    },
    Target {
        name: "goal_pgm",
        function: "socnav_goal::Pgm::parse + RosMap::from_pgm + obstacle_polygons",
        format: Format::Bytes,
        run: goal_pgm,
    },
    Target {
        name: "goal_demos_jsonl",
        function: "socnav_goal::Demos::load + Demos::episodes",
        format: Format::JsonLines,
        run: goal_demos_jsonl,
    },
    Target {
        name: "goal_bridge_lines",
        function: "socnav_goal::Bridge::handle, every line, on a LaserScan bridge and a Range bridge",
        format: Format::JsonLines,
        run: goal_bridge_lines,
    },
    Target {
        name: "goal_learn_dqn_model",
        function: "socnav_goal_learn::DqnController::load + one act_observed",
        format: Format::SafeTensors,
        run: goal_learn_dqn_model,
    },
    Target {
        name: "goal_learn_sl_model",
        function: "socnav_goal_learn::SlController::load + one act_observed",
        format: Format::SafeTensors,
        run: goal_learn_sl_model,
    },
    Target {
        name: "goal_learn_sl_ensemble",
        function: "socnav_goal_learn::SlEnsemble::load + one act_observed",
        format: Format::SafeTensors,
        run: goal_learn_sl_ensemble,
    },
    Target {
        name: "goal_learn_net_members",
        function: "socnav_goal_learn::Net::load_members + Net::load + one forward each",
        format: Format::SafeTensors,
        run: goal_learn_net_members,
    },
    Target {
        name: "goal_learn_dqn_config",
        function: "toml::from_str::<socnav_goal_learn::DqnConfig> + DqnConfig::validate (as `socnav goal train` reads it)",
        format: Format::Toml,
        run: goal_learn_dqn_config,
    },
    Target {
        name: "goal_learn_sl_config",
        function: "toml::from_str::<socnav_goal_learn::SlConfig> + SlConfig::validate",
        format: Format::Toml,
        run: goal_learn_sl_config,
    },
];

/// The target called `name`.
pub fn find(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

fn sim_env_config_toml(b: &[u8]) -> Parsed {
    parsed(EnvConfig::from_toml_str(&text(b)))
}

fn sim_env_config_file(b: &[u8]) -> Parsed {
    parsed(EnvConfig::load(&crate::scratch::write("env.toml", b)))
}

fn sim_env_build(b: &[u8]) -> Parsed {
    let Ok(config) = EnvConfig::from_toml_str(&text(b)) else {
        return Parsed::Err;
    };
    let Ok(mut env) = socnav_sim::CrowdEnv::new(config) else {
        return Parsed::Err;
    };
    parsed(env.reset(ResetOptions {
        phase: Phase::Test,
        case: Some(0),
        multiagent: true,
    }))
}

fn sim_episodes_jsonl(b: &[u8]) -> Parsed {
    parsed(socnav_sim::read_jsonl(&crate::scratch::write(
        "episodes.jsonl",
        b,
    )))
}

fn learn_train_config_toml(b: &[u8]) -> Parsed {
    parsed(socnav_learn::TrainConfig::from_toml_str(&text(b)))
}

fn learn_train_config_file(b: &[u8]) -> Parsed {
    parsed(socnav_learn::TrainConfig::load(&crate::scratch::write(
        "config.toml",
        b,
    )))
}

/// The CADRL network and memory layout every checkpoint input is loaded into.
pub fn checkpoint_learner() -> &'static Learner {
    static LEARNER: OnceLock<Learner> = OnceLock::new();
    LEARNER.get_or_init(|| {
        let net = ValueNetwork::new(NetKind::Cadrl, Kinematics::Holonomic, 7);
        let width = net.encoding().row_width();
        let items = (0..3)
            .map(|k| Sample {
                rows: vec![0.25 * k as f32; (k + 1) * width],
                humans: k + 1,
                value: 0.5 - k as f32,
            })
            .collect();
        let memory = ReplayMemory::restore(8, width, items, 3, vec![2, 0, 1]);
        Learner::new(net, memory, 0.001, 0.9, 1, 11)
    })
}

fn learn_checkpoint(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("checkpoint.safetensors", b);
    let mut learner = checkpoint_learner().clone();
    parsed(socnav_learn::checkpoint::load(
        &path,
        &mut learner,
        "crowdnav",
    ))
}

fn learn_saved_model(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("model.safetensors", b);
    parsed(socnav_learn::checkpoint::load_saved_model(&path, None))
}

fn learn_reward_model(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("reward_model.safetensors", b);
    parsed(socnav_learn::RewardPredictor::load_model(&path))
}

/// A fresh predictor run (default `[reward.predictor]`, CrowdNav's objective order, the
/// CADRL row width) in a fresh scratch sub-folder `dir`.
pub fn predictor_run(dir: &str) -> Option<socnav_learn::PredictorRun> {
    let dir = crate::scratch::fresh_dir(dir);
    let order = socnav_mo::ObjectiveOrder::parse("collision,discomfort,goal").ok()?;
    let width = checkpoint_learner().net.encoding().row_width();
    socnav_learn::PredictorRun::new(
        &dir,
        &socnav_learn::PredictorConfig::default(),
        order,
        Kinematics::Holonomic,
        width,
        3,
        None,
    )
    .ok()
}

fn learn_predictor_state(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("predictor.safetensors", b);
    let Some(mut run) = predictor_run("predictor-run") else {
        return Parsed::Err;
    };
    parsed(run.load(&path))
}

fn learn_train_log_wall_seconds(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("train-wall.csv", b);
    match socnav_learn::last_wall_seconds(&path) {
        Some(_) => Parsed::Ok,
        None => Parsed::Err,
    }
}

fn learn_anchors_json(b: &[u8]) -> Parsed {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(b) else {
        return Parsed::Err;
    };
    parsed(socnav_learn::anchors_from_json(Some(&v)))
}

fn nn_tensor_file_bytes(b: &[u8]) -> Parsed {
    parsed(socnav_nn::TensorFile::from_bytes(b, "<fuzz>"))
}

fn nn_tensor_file_load(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("tensors.safetensors", b);
    let Ok(file) = socnav_nn::TensorFile::load(&path) else {
        return Parsed::Err;
    };
    let mut params = checkpoint_learner().net.params.clone();
    parsed(file.read_params("", &mut params, "<fuzz>"))
}

fn orca_fixture_json(b: &[u8]) -> Parsed {
    parsed(socnav_orca::fixture::parse(&text(b)))
}

fn orca_fixture_replay(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("fixture.json", b);
    let Ok(fixture) = socnav_orca::fixture::load(&path) else {
        return Parsed::Err;
    };
    let _report = socnav_orca::fixture::replay(&fixture);
    Parsed::Ok
}

fn mo_objective_order(b: &[u8]) -> Parsed {
    parsed(socnav_mo::ObjectiveOrder::parse(&text(b)))
}

fn mo_weighted_sum(b: &[u8]) -> Parsed {
    parsed(socnav_mo::WeightedSum::parse(&text(b)))
}

fn render_episode_case(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("render-episodes.jsonl", b);
    // The first case index in the file, so the consistency checks run on real entries.
    let case = text(b)
        .lines()
        .find_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).ok()?;
            v.get("case")?.get("case")?.as_u64()
        })
        .unwrap_or(0);
    parsed(socnav_render::load_case(&path, case))
}

fn render_train_csv(b: &[u8]) -> Parsed {
    parsed(socnav_render::read_train_log(&crate::scratch::write(
        "train.csv",
        b,
    )))
}

fn render_probes_csv(b: &[u8]) -> Parsed {
    parsed(socnav_render::parse_probes(&text(b), "<fuzz>"))
}

fn render_metrics_json(b: &[u8]) -> Parsed {
    parsed(socnav_render::read_metrics(&crate::scratch::write(
        "metrics.json",
        b,
    )))
}

/// Puts the repository's ROS example map (`maps/ros/lab.yaml`, `lab.pgm`) into this
/// thread's scratch folder under `ros/`, once, so fuzzed maps can name it.
fn ros_files() {
    thread_local! {
        static DONE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
    if DONE.with(|d| d.replace(true)) {
        return;
    }
    crate::scratch::write("ros/lab.yaml", crate::fixtures::LAB_YAML.as_bytes());
    crate::scratch::write("ros/lab.pgm", &crate::fixtures::lab_pgm());
}

fn goal_map_toml(b: &[u8]) -> Parsed {
    ros_files();
    let path = crate::scratch::write("map.toml", b);
    let Ok(map) = GoalMap::load(&path) else {
        return Parsed::Err;
    };
    let _ = map.dynamic_count();
    let _ = map.robot.limits();
    Parsed::Ok
}

fn ros_map_used(r: Result<RosMap, socnav_goal::GoalError>) -> Parsed {
    match r {
        Ok(m) => {
            let _ = m.extent();
            let _ = m.obstacle_polygons();
            Parsed::Ok
        }
        Err(_) => Parsed::Err,
    }
}

fn goal_ros_map_yaml(b: &[u8]) -> Parsed {
    ros_files();
    let path = crate::scratch::write("ros/fuzz.yaml", b);
    ros_map_used(RosMap::load(&path))
}

fn goal_ros_map_pgm(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("rospgm/map.yaml", crate::fixtures::LAB_YAML.as_bytes());
    crate::scratch::write("rospgm/lab.pgm", b);
    ros_map_used(RosMap::load(&path))
}

fn goal_pgm(b: &[u8]) -> Parsed {
    let Ok(pgm) = Pgm::parse(b, "<fuzz>") else {
        return Parsed::Err;
    };
    let map = RosMap::from_pgm(&pgm, 0.1, Vec2::new(0.0, 0.0), false, 0.65);
    let _ = map.obstacle_polygons();
    let _ = map.to_pgm().to_p5();
    Parsed::Ok
}

fn goal_demos_jsonl(b: &[u8]) -> Parsed {
    match socnav_goal::Demos::load(&crate::scratch::write("demos.jsonl", b)) {
        Ok(d) => {
            let _ = d.episodes();
            Parsed::Ok
        }
        Err(_) => Parsed::Err,
    }
}

/// The two bridges every bridge input is fed to: a `LaserScan` one with the fan6 layout
/// and a robot-radius offset, and a sonar one with six `Range` topics in AmigoBot units.
pub fn bridges() -> [Bridge; 2] {
    let scan = BridgeConfig {
        layout: SensorLayout::fan6(),
        scan_topic: "/scan".into(),
        range_topics: Vec::new(),
        odom_topic: "/odom".into(),
        goal_topic: "/goal".into(),
        cmd_topic: "/cmd_vel".into(),
        sensor_offset: 0.2,
        profile: None,
    };
    let ranges = BridgeConfig {
        range_topics: (0..6).map(|k| format!("/sonar{k}")).collect(),
        sensor_offset: 0.0,
        profile: Some(SensorProfile::AMIGOBOT),
        ..scan.clone()
    };
    [
        Bridge::new(scan, None).expect("a valid scan bridge"),
        Bridge::new(ranges, Some(Vec2::new(5.0, 5.0))).expect("a valid range bridge"),
    ]
}

fn goal_bridge_lines(b: &[u8]) -> Parsed {
    let mut all_ok = true;
    for mut bridge in bridges() {
        for line in text(b).lines() {
            all_ok &= bridge.handle(line).is_ok();
        }
    }
    if all_ok { Parsed::Ok } else { Parsed::Err }
}

/// One observation per layout (readings at a third of the range), and one command from
/// the controller: what the first control step after loading does.
fn act_once(c: &mut dyn SensingController) {
    let obs: Vec<socnav_goal::Observation> = c
        .layouts()
        .iter()
        .map(|l| socnav_goal::Observation {
            goal_distance: 3.0,
            heading_error: 0.4,
            readings: vec![l.range / 3.0; l.angles.len()],
        })
        .collect();
    c.start();
    let _ = c.act_observed(&obs, socnav_goal::DriveLimits::default());
}

fn goal_learn_dqn_model(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("goal-dqn.safetensors", b);
    match socnav_goal_learn::DqnController::load(&path) {
        Ok(mut c) => {
            act_once(&mut c);
            Parsed::Ok
        }
        Err(_) => Parsed::Err,
    }
}

fn goal_learn_sl_model(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("goal-sl.safetensors", b);
    match socnav_goal_learn::SlController::load(&path) {
        Ok(mut c) => {
            act_once(&mut c);
            Parsed::Ok
        }
        Err(_) => Parsed::Err,
    }
}

fn goal_learn_sl_ensemble(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("goal-sl-ensemble.safetensors", b);
    match socnav_goal_learn::SlEnsemble::load(&path) {
        Ok(mut c) => {
            act_once(&mut c);
            Parsed::Ok
        }
        Err(_) => Parsed::Err,
    }
}

fn goal_learn_net_members(b: &[u8]) -> Parsed {
    let path = crate::scratch::write("goal-net.safetensors", b);
    let Ok(members) = socnav_goal_learn::Net::load_members(&path) else {
        return Parsed::Err;
    };
    for (net, _) in &members {
        // A zero input per member (bounded: an input width is only as large as the file
        // makes it, but a network without weights could claim any width).
        if net.input <= 4096 {
            let _ = net.forward(&vec![0.0; net.input], 1);
        }
    }
    let _ = socnav_goal_learn::Net::load(Path::new(&path));
    Parsed::Ok
}

fn goal_learn_dqn_config(b: &[u8]) -> Parsed {
    match toml::from_str::<socnav_goal_learn::DqnConfig>(&text(b)) {
        Ok(c) => {
            let r = c.validate();
            if r.is_ok() {
                let _ = c.actions();
            }
            parsed(r)
        }
        Err(_) => Parsed::Err,
    }
}

fn goal_learn_sl_config(b: &[u8]) -> Parsed {
    match toml::from_str::<socnav_goal_learn::SlConfig>(&text(b)) {
        Ok(c) => {
            let r = c.validate();
            if r.is_ok() {
                let _ = c.frames();
            }
            parsed(r)
        }
        Err(_) => Parsed::Err,
    }
}
