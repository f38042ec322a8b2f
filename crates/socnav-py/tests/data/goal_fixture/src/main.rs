//! Drives `socnav_env::GoalSeekingEnv` through fixed action sequences and writes every
//! observation, reward, flag and info to `../goal_episodes.json`.

use serde_json::{Value, json};
use socnav_env::{ActionKind, Env, EnvAction, GoalEnvOptions, GoalSeekingEnv};
use std::path::Path;

/// How an episode picks its actions.
#[derive(Clone, Copy)]
enum Driver {
    /// Discrete action `(4 t + 7) mod n`.
    Cycle,
    /// `(0.6 + 0.6 sin 0.3 t, 2.5 cos 0.17 t)`: sweeps the box and past it (clamping).
    Sweep,
    /// `(0.6, 3 * heading error)` from the observation's sine and cosine: heads for the goal.
    Greedy,
    /// `(0, 1)`: turns on the spot until the time limit (or a moving obstacle) ends it.
    Spin,
}

fn action(driver: Driver, n: usize, t: usize, obs: &[f32]) -> EnvAction {
    match driver {
        Driver::Cycle => EnvAction::Discrete((t * 4 + 7) % n),
        Driver::Sweep => {
            let t = t as f64;
            EnvAction::Continuous([0.6 + 0.6 * (0.3 * t).sin(), 2.5 * (0.17 * t).cos()])
        }
        Driver::Greedy => {
            let err = f64::from(obs[2]).atan2(f64::from(obs[3]));
            EnvAction::Continuous([0.6, 3.0 * err])
        }
        Driver::Spin => EnvAction::Continuous([0.0, 1.0]),
    }
}

fn action_json(a: EnvAction) -> Value {
    match a {
        EnvAction::Discrete(i) => json!(i),
        EnvAction::Continuous(v) => json!(v),
    }
}

fn episode(map: &str, driver: Driver, seed: u64, max_steps: usize) -> Value {
    let kind = match driver {
        Driver::Cycle => ActionKind::Discrete,
        Driver::Sweep | Driver::Greedy | Driver::Spin => ActionKind::Continuous,
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../../..");
    let options = GoalEnvOptions {
        action: kind,
        ..Default::default()
    };
    let mut env = GoalSeekingEnv::from_map_file(&root.join(map), options).unwrap();
    let n = env.commands().len();
    let (obs0, info) = env.reset(Some(seed)).unwrap();
    let mut buf = obs0.clone();
    let mut steps = Vec::new();
    for t in 0..max_steps {
        let a = action(driver, n, t, &buf);
        let s = env.step_into(a, &mut buf).unwrap();
        let w = env.world().unwrap();
        let done = s.terminated || s.truncated;
        if t >= 20 && t % 25 != 0 && !done {
            // Long episodes keep every reward and flag, and the full step now and then.
            steps.push(json!({
                "action": action_json(a),
                "reward": s.reward,
                "terminated": s.terminated,
                "truncated": s.truncated,
            }));
            continue;
        }
        steps.push(json!({
            "action": action_json(a),
            "obs": buf,
            "reward": s.reward,
            "terminated": s.terminated,
            "truncated": s.truncated,
            "outcome": s.info.outcome.name(),
            "travelled": s.info.travelled,
            "min_reading": s.info.min_reading,
            "command": [s.info.command.v, s.info.command.omega],
            "pose": [w.pose.position.x, w.pose.position.y, w.pose.heading],
        }));
        if done {
            break;
        }
    }
    json!({
        "map": map,
        "action": match kind { ActionKind::Discrete => "discrete", ActionKind::Continuous => "continuous" },
        "seed": seed,
        "episode": info.episode,
        "obs0": obs0,
        "goal": [env.world().unwrap().goal.x, env.world().unwrap().goal.y],
        "steps": steps,
    })
}

fn main() {
    let out = json!({
        "source": "socnav_env::GoalSeekingEnv driven by tests/data/goal_fixture \
                   (`cargo run` there); discrete action t = (4 t + 7) mod n, \
                   continuous (0.6 + 0.6 sin 0.3 t, 2.5 cos 0.17 t) or (0.6, 3 * heading error) or (0, 1)",
        "episodes": [
            episode("maps/open.toml", Driver::Cycle, 7, 400),
            episode("maps/cluttered.toml", Driver::Cycle, 12345, 400),
            episode("maps/lab.toml", Driver::Sweep, 3, 400),
            episode("maps/open.toml", Driver::Greedy, 21, 400),
            episode("maps/corner.toml", Driver::Spin, 2, 400),
        ],
    });
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../goal_episodes.json");
    std::fs::write(&path, serde_json::to_string(&out).unwrap() + "\n").unwrap();
    println!("wrote {}", path.display());
}
