//! Seed corpus: the inputs mutations start from. The repository's real files (configs,
//! maps, the ROS example map, the ORCA reference fixture, small models, committed run
//! results), read at run time by path relative to the workspace root and skipped when
//! larger than [`MAX_SEED_BYTES`], plus valid inputs generated here with the libraries' own
//! writers (a checkpoint, a model file, a reward model, predictor state, an episode log, a
//! demonstration file, rosbridge messages) and a few hand-written ones.

pub use crate::fixtures::{LAB_YAML, lab_pgm, workspace_root};
use crate::targets::Target;
use std::path::{Path, PathBuf};

/// Repository files larger than this are not used as seeds.
pub const MAX_SEED_BYTES: u64 = 2 * 1024 * 1024;

/// One seed input.
#[derive(Clone, Debug)]
pub struct Seed {
    /// Where it came from (a repository path or `generated:<what>`).
    pub name: String,
    /// The bytes.
    pub bytes: Vec<u8>,
}

/// A repository file as a seed (None when missing or too large).
fn file(rel: &str) -> Option<Seed> {
    let path = workspace_root().join(rel);
    let meta = std::fs::metadata(&path).ok()?;
    if !meta.is_file() || meta.len() > MAX_SEED_BYTES {
        return None;
    }
    Some(Seed {
        name: rel.to_string(),
        bytes: std::fs::read(&path).ok()?,
    })
}

/// Files of `dir` (relative to the root) whose names end with `suffix`, sorted, at most
/// `limit`, searched `depth` folders deep.
fn files(dir: &str, suffix: &str, depth: usize, limit: usize) -> Vec<Seed> {
    fn walk(root: &Path, rel: &Path, suffix: &str, depth: usize, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(root.join(rel)) else {
            return;
        };
        let mut entries: Vec<_> = entries.flatten().map(|e| e.file_name()).collect();
        entries.sort();
        for name in entries {
            let r = rel.join(&name);
            let full = root.join(&r);
            if full.is_dir() {
                if depth > 0 {
                    walk(root, &r, suffix, depth - 1, out);
                }
            } else if name.to_string_lossy().ends_with(suffix) {
                out.push(r);
            }
        }
    }
    let mut paths = Vec::new();
    walk(&workspace_root(), Path::new(dir), suffix, depth, &mut paths);
    paths
        .iter()
        .filter_map(|p| file(&p.to_string_lossy()))
        .take(limit)
        .collect()
}

fn hand(name: &str, text: &str) -> Seed {
    Seed {
        name: format!("hand:{name}"),
        bytes: text.as_bytes().to_vec(),
    }
}

fn generated(name: &str, bytes: Option<Vec<u8>>) -> Option<Seed> {
    Some(Seed {
        name: format!("generated:{name}"),
        bytes: bytes?,
    })
}

/// Saves something with a library writer into the scratch folder and reads it back.
fn saved(name: &str, save: impl FnOnce(&Path) -> bool) -> Option<Vec<u8>> {
    let path = crate::scratch::thread_dir().join(format!("seed-{name}"));
    if !save(&path) {
        return None;
    }
    let bytes = std::fs::read(&path).ok();
    let _ = std::fs::remove_file(&path);
    bytes
}

/// A checkpoint of [`crate::targets::checkpoint_learner`] written by
/// `socnav_learn::checkpoint::save`.
pub fn checkpoint_bytes() -> Option<Vec<u8>> {
    use socnav_learn::checkpoint::Progress;
    let learner = crate::targets::checkpoint_learner();
    // Built from JSON so fields added later (all optional) need no change here.
    let progress: Progress = serde_json::from_value(serde_json::json!({
        "version": 1,
        "policy": "cadrl",
        "kinematics": "holonomic",
        "reward": "crowdnav",
        "stage": "rl",
        "episode": 12,
        "rng_state": "1234567",
        "env_counters": [3, 0, 0],
        "memory_position": 3,
        "optim_started": true,
        "learning_rate": 0.001,
        "csv_bytes": 100,
        "log_bytes": 200,
        "predictor_csv_bytes": 0,
    }))
    .ok()?;
    saved("checkpoint", |p| {
        socnav_learn::checkpoint::save(p, learner, &progress).is_ok()
    })
}

/// A CADRL model written by `socnav_learn::checkpoint::save_model`.
pub fn model_bytes() -> Option<Vec<u8>> {
    use socnav_learn::checkpoint::{TrainedWith, TrainingReward};
    let trained = TrainedWith {
        kinematics: socnav_sim::Kinematics::Holonomic,
        gamma: 0.9,
        reward: TrainingReward::Weighted {
            weights: "collision=1,discomfort=1,goal=1".into(),
        },
        reward_model: Some("0123456789abcdef".into()),
    };
    saved("model", |p| {
        socnav_learn::checkpoint::save_model(p, &crate::targets::checkpoint_learner().net, &trained)
            .is_ok()
    })
}

/// A fresh predictor's state (`PredictorRun::save`) and its reward model
/// (`RewardPredictor::save_model`).
pub fn predictor_bytes() -> (Option<Vec<u8>>, Option<Vec<u8>>) {
    let Some(run) = crate::targets::predictor_run("seed-predictor-run") else {
        return (None, None);
    };
    let state = saved("predictor", |p| run.save(p).is_ok());
    let order = socnav_mo::ObjectiveOrder::parse("collision,discomfort,goal").ok();
    let model = order.and_then(|order| {
        let sizes = socnav_learn::SarlSizes::default();
        let predictor = socnav_learn::RewardPredictor::new(
            order,
            socnav_learn::FitConfig::default(),
            &sizes,
            socnav_sim::Kinematics::Holonomic,
            5,
        );
        saved("reward-model", |p| predictor.save_model(p).is_ok())
    });
    (state, model)
}

/// One short episode (linear robot, the default environment, test case 0) as
/// `socnav_sim::write_jsonl_line` writes it.
pub fn episode_jsonl() -> Option<Vec<u8>> {
    let mut config = socnav_sim::EnvConfig::default();
    config.sim.human_num = 2;
    let mut env = socnav_sim::CrowdEnv::new(config).ok()?;
    let log = socnav_policy::run_episode(
        &mut env,
        &mut socnav_policy::LinearRobot,
        socnav_sim::ResetOptions {
            phase: socnav_sim::Phase::Test,
            case: Some(0),
            multiagent: true,
        },
    )
    .ok()?;
    let mut out = Vec::new();
    socnav_sim::write_jsonl_line(&mut out, &log).ok()?;
    Some(out)
}

/// A two-episode demonstration file as `socnav_goal::DemoWriter` writes it.
pub fn demos_jsonl() -> Option<Vec<u8>> {
    use socnav_goal::{DemoFrame, DemoHeader, DemoWriter, GoalOutcome, Observation};
    let layout = socnav_goal::SensorLayout::fan6();
    let header = DemoHeader {
        format: socnav_goal::DEMO_FORMAT.into(),
        version: 1,
        map: "open".into(),
        layout: layout.clone(),
        distance_scale: 14.1,
        v_max: 1.0,
        omega_max: 2.0,
        source: "expert".into(),
    };
    saved("demos.jsonl", |p| {
        let Ok(mut w) = DemoWriter::create(p, &header) else {
            return false;
        };
        for episode in 0..2u32 {
            for step in 0..3u32 {
                let frame = DemoFrame {
                    episode,
                    step,
                    observation: Observation {
                        goal_distance: 7.0 - step as f64,
                        heading_error: 0.3,
                        readings: vec![layout.range * 0.5; layout.angles.len()],
                    },
                    v: 0.8,
                    omega: 0.4,
                    outcome: if step == 2 {
                        GoalOutcome::Reached
                    } else {
                        GoalOutcome::Running
                    },
                    executed: (step == 1).then_some(socnav_goal::Command { v: 0.7, omega: 0.3 }),
                    weight: (step == 0).then_some(2.0),
                };
                if w.frame(&frame).is_err() {
                    return false;
                }
            }
        }
        w.flush().is_ok()
    })
}

/// rosbridge lines: odometry, a goal, a 36-beam scan and six sonar ranges.
pub fn bridge_lines() -> Vec<u8> {
    let pose = |x: f64, y: f64, yaw: f64| {
        serde_json::json!({
            "position": {"x": x, "y": y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()},
        })
    };
    let n = 36;
    let inc = std::f64::consts::TAU / n as f64;
    let ranges: Vec<serde_json::Value> = (0..n)
        .map(|i| {
            if i % 7 == 3 {
                serde_json::Value::Null
            } else {
                (1.0 + 0.1 * i as f64).into()
            }
        })
        .collect();
    let mut lines = vec![
        serde_json::json!({"op": "status", "level": "info", "msg": "hello"}),
        serde_json::json!({"op": "publish", "topic": "/odom", "msg": {
            "header": {"frame_id": "odom"}, "child_frame_id": "base_link",
            "pose": {"pose": pose(1.0, 2.0, 0.5)}}}),
        serde_json::json!({"op": "publish", "topic": "/goal", "msg": {
            "header": {"frame_id": "odom"}, "pose": pose(6.0, 7.0, 0.0)}}),
        serde_json::json!({"op": "publish", "topic": "/scan", "msg": {
            "angle_min": -std::f64::consts::PI, "angle_max": std::f64::consts::PI - inc,
            "angle_increment": inc, "range_min": 0.05, "range_max": 5.0, "ranges": ranges}}),
    ];
    for k in 0..6 {
        lines.push(
            serde_json::json!({"op": "publish", "topic": format!("/sonar{k}"),
            "msg": {"range": 500.0 + 100.0 * k as f64, "max_range": 5000.0}}),
        );
    }
    let mut out = Vec::new();
    for l in lines {
        out.extend_from_slice(l.to_string().as_bytes());
        out.push(b'\n');
    }
    out
}

/// The reference fixture cut to its first two cases, three frames and one rollout each:
/// small enough to replay in a few milliseconds.
pub fn small_fixture() -> Option<Vec<u8>> {
    let full = file("crates/socnav-orca/tests/data/rvo2-reference.json")?;
    let mut v: serde_json::Value = serde_json::from_slice(&full.bytes).ok()?;
    let cases = v.get_mut("cases")?.as_array_mut()?;
    cases.truncate(2);
    for c in cases.iter_mut() {
        if let Some(f) = c.get_mut("frames").and_then(|f| f.as_array_mut()) {
            f.truncate(3);
        }
        if let Some(r) = c.get_mut("rollouts").and_then(|r| r.as_array_mut()) {
            r.truncate(1);
        }
    }
    serde_json::to_vec(&v).ok()
}

/// One `SlController` file: the first member of `models/goal-sl.safetensors` saved alone.
fn sl_single() -> Option<Vec<u8>> {
    let path = workspace_root().join("models/goal-sl.safetensors");
    let ensemble = socnav_goal_learn::SlEnsemble::load(&path).ok()?;
    let first = ensemble.into_members().into_iter().next()?;
    saved("goal-sl-single", |p| first.save(p).is_ok())
}

/// Every seed of `target` (never empty: a target without repository files gets at least
/// a hand-written input).
pub fn seeds(target: &Target) -> Vec<Seed> {
    let mut out: Vec<Seed> = Vec::new();
    let mut add = |s: Option<Seed>| out.extend(s);
    match target.name {
        "sim_env_config_toml" | "sim_env_config_file" | "sim_env_build" => {
            for s in files("configs", ".toml", 0, 16) {
                add(Some(s));
            }
            for s in files("docs/results", "env.toml", 2, 4) {
                add(Some(s));
            }
            add(Some(hand("env-minimal", "[sim]\nhuman_num = 3\n")));
        }
        "learn_train_config_toml" | "learn_train_config_file" => {
            for s in files("configs/train", ".toml", 0, 16) {
                add(Some(s));
            }
            for s in files("docs/results", "config.toml", 2, 4) {
                add(Some(s));
            }
            add(Some(hand("train-minimal", "policy = \"cadrl\"\n")));
        }
        "learn_checkpoint" => add(generated("checkpoint", checkpoint_bytes())),
        "learn_saved_model" => {
            add(generated("model", model_bytes()));
            add(file("models/cadrl.safetensors"));
            add(file("models/lstm_rl.safetensors"));
            add(file("models/sarl.safetensors"));
        }
        "learn_reward_model" => {
            add(generated("reward-model", predictor_bytes().1));
            add(file("models/sarl_f-5-reward.safetensors"));
            add(file("models/sarl_f-5-capped-reward.safetensors"));
        }
        "learn_predictor_state" => add(generated("predictor-state", predictor_bytes().0)),
        "learn_train_log_wall_seconds" | "render_train_csv" => {
            for s in files("docs/results", "train.csv", 2, 4) {
                add(Some(s));
            }
            add(Some(hand(
                "train-csv",
                "episode,success,collision,wall_seconds\n1,0.5,0.1,3.5\n2,0.6,0.0,7.25\n",
            )));
        }
        "learn_anchors_json" => {
            add(Some(hand(
                "anchors",
                "[[-1.5, -10.0], [0.0, -0.1], [2.5, 1.0]]",
            )));
            add(Some(hand("anchors-empty", "[]")));
        }
        "nn_tensor_file_bytes" | "nn_tensor_file_load" => {
            add(generated("model", model_bytes()));
            add(generated("checkpoint", checkpoint_bytes()));
            add(file("models/goal-dqn.safetensors"));
            add(file("models/cadrl.safetensors"));
        }
        "orca_fixture_json" => {
            add(generated("small-fixture", small_fixture()));
            add(file("crates/socnav-orca/tests/data/rvo2-reference.json"));
        }
        "orca_fixture_replay" => add(generated("small-fixture", small_fixture())),
        "mo_objective_order" => {
            add(Some(hand("order", "collision,discomfort,goal")));
            add(Some(hand("order-2", "goal, collision")));
        }
        "mo_weighted_sum" => {
            add(Some(hand("weights", "collision=1,discomfort=0.5,goal=1")));
            add(Some(hand("weights-2", "goal=2, collision=-1e3")));
        }
        "sim_episodes_jsonl" | "render_episode_case" => {
            add(generated("episode", episode_jsonl()));
        }
        "render_probes_csv" => {
            for s in files("docs/results", "predictor.csv", 2, 4) {
                add(Some(s));
            }
        }
        "render_metrics_json" => {
            for s in files("docs/results", "metrics.json", 3, 6) {
                add(Some(s));
            }
        }
        "goal_map_toml" => {
            for s in files("maps", ".toml", 0, 16) {
                add(Some(s));
            }
        }
        "goal_ros_map_yaml" => {
            add(file("maps/ros/lab.yaml"));
            add(Some(hand("ros-yaml", LAB_YAML)));
        }
        "goal_ros_map_pgm" | "goal_pgm" => {
            add(file("maps/ros/lab.pgm"));
            add(Some(hand(
                "pgm-p2",
                "P2\n# a 4 x 3 ASCII map\n4 3\n255\n0 0 0 0\n0 254 254 0\n0 0 205 0\n",
            )));
        }
        "goal_demos_jsonl" => add(generated("demos", demos_jsonl())),
        "goal_bridge_lines" => add(generated("bridge", Some(bridge_lines()))),
        "goal_learn_dqn_model" => add(file("models/goal-dqn.safetensors")),
        "goal_learn_sl_model" => add(generated("goal-sl-single", sl_single())),
        "goal_learn_sl_ensemble" => add(file("models/goal-sl.safetensors")),
        "goal_learn_net_members" => {
            add(file("models/goal-sl.safetensors"));
            add(file("models/goal-dqn.safetensors"));
            add(generated("goal-sl-single", sl_single()));
        }
        "goal_learn_dqn_config" => {
            add(file("configs/goal/dqn.toml"));
            add(Some(hand("dqn-minimal", "steps = 1000\nhidden = [8]\n")));
        }
        "goal_learn_sl_config" => {
            add(file("configs/goal/sl.toml"));
            add(Some(hand("sl-minimal", "epochs = 2\n")));
        }
        _ => {}
    }
    if out.is_empty() {
        out.push(hand("empty", ""));
    }
    out
}
