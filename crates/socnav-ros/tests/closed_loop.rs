//! Closed loops over DDS on the loopback interface: `socnav-ros sim` and `socnav-ros goal`
//! (and `crowd`) as separate processes reach the outcomes of the in-process reference on
//! the same seeds, with the same commands bit for bit; a sample of the wrong size sent
//! to the node from this process is reported and skipped, and the node stops the robot
//! on shutdown. Each test runs on its own DDS domain. (`scripts/ros_closed_loop.sh` runs
//! the full 100 episodes.)

use socnav_goal_learn::PolicyKind;
use socnav_learn::{RobotPolicyKind, RobotPolicySpec};
use socnav_ros::NodeConfig;
use socnav_ros::crowd_node::CrowdCore;
use socnav_ros::episodes::EpisodeRecord;
use socnav_ros::goal_node::GoalCore;
use socnav_ros::inprocess;
use socnav_ros::msgs::{Header, Odometry, PoseStamped, RosType, Time, Twist};
use socnav_ros::msgs_perception::LaserScan;
use socnav_ros::sim_worlds::{CrowdSim, GoalSim, Sensor, SimWorld};
use socnav_ros::transport::{RosNode, Waiter, qos_profile};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_socnav-ros");

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A scratch directory and the sim config on a domain of this test's own.
fn setup(name: &str, k: u16, lockstep: bool, extra: &str) -> (PathBuf, PathBuf, NodeConfig) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let domain = 20 + (std::process::id() % 50) as u16 * 4 + k;
    let base =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/sim.toml"))
            .unwrap()
            .replace("domain_id = 0", &format!("domain_id = {domain}"))
            .replace("enabled = true", &format!("enabled = {lockstep}"))
            + extra;
    let cfg = dir.join("node.toml");
    std::fs::write(&cfg, &base).unwrap();
    let config = NodeConfig::load(&cfg).unwrap();
    (dir, cfg, config)
}

fn spawn(args: &[&str], stderr: &Path) -> Child {
    Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(std::fs::File::create(stderr).unwrap())
        .spawn()
        .unwrap()
}

/// SIGTERM, then the exit status (killed after 10 s).
fn terminate(mut c: Child) -> Option<i32> {
    let _ = Command::new("kill")
        .args(["-TERM", &c.id().to_string()])
        .status();
    let end = Instant::now() + Duration::from_secs(10);
    while Instant::now() < end {
        if let Ok(Some(s)) = c.try_wait() {
            return s.code();
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = c.kill();
    None
}

fn run_to_end(mut c: Child, limit: Duration) -> (bool, String) {
    let end = Instant::now() + limit;
    loop {
        if let Ok(Some(s)) = c.try_wait() {
            let mut out = String::new();
            use std::io::Read;
            c.stdout.take().unwrap().read_to_string(&mut out).unwrap();
            return (s.success(), out);
        }
        if Instant::now() > end {
            let _ = c.kill();
            return (false, "timed out".into());
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn records(path: &Path) -> Vec<EpisodeRecord> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn goal_model() -> PathBuf {
    root().join("models/goal-dqn.safetensors")
}

#[test]
fn goal_node_over_dds_equals_the_in_process_run() {
    let (dir, cfg, config) = setup("goal-loop", 0, true, "");
    let map_path = root().join("maps/cluttered.toml");
    let (episodes, seed) = (6u64, 0u64);
    let node = spawn(
        &[
            "goal",
            "--model",
            goal_model().to_str().unwrap(),
            "--map",
            map_path.to_str().unwrap(),
            "--config",
            cfg.to_str().unwrap(),
        ],
        &dir.join("node.err"),
    );
    let out = dir.join("dds.jsonl");
    let sim = spawn(
        &[
            "sim",
            "--map",
            map_path.to_str().unwrap(),
            "--episodes",
            &episodes.to_string(),
            "--seed",
            &seed.to_string(),
            "--config",
            cfg.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
        &dir.join("sim.err"),
    );
    let (ok, summary) = run_to_end(sim, Duration::from_secs(600));
    let node_status = terminate(node);
    let sim_err = std::fs::read_to_string(dir.join("sim.err")).unwrap_or_default();
    let node_err = std::fs::read_to_string(dir.join("node.err")).unwrap_or_default();
    assert!(ok, "sim failed: {summary}\n{sim_err}\nnode:\n{node_err}");
    assert_eq!(node_status, Some(0), "{node_err}");
    assert!(
        node_err.contains("shutdown: published a stop"),
        "{node_err}"
    );
    let dds = records(&out);
    // The same episodes in process.
    let map = Arc::new(socnav_goal::GoalMap::load(&map_path).unwrap());
    let c = socnav_goal_learn::sensing_controller(PolicyKind::Dqn, &goal_model()).unwrap();
    let mut core = GoalCore::new(c, &config, Some(&map)).unwrap();
    let mut sim = GoalSim::new(map, seed, episodes);
    let reference = inprocess::goal_reference(&mut sim, &mut core, true, |_| {}).unwrap();
    assert_eq!(dds.len(), episodes as usize);
    for (d, r) in dds.iter().zip(&reference) {
        assert_eq!((d.seed, &d.outcome, d.steps), (r.seed, &r.outcome, r.steps));
        assert_eq!(
            d.commands, r.commands,
            "episode {}: commands differ",
            d.episode
        );
    }
    assert!(summary.contains("\"success_rate\""), "{summary}");
}

/// The crowd node against the simulator with `extra` settings: the DDS run equals the
/// in-process one.
fn crowd_loop(name: &str, k: u16, extra: &str, policy: &str, episodes: u64) {
    let (dir, cfg, config) = setup(name, k, true, extra);
    let model = root().join(format!("models/{policy}.safetensors"));
    let first = 0u64;
    let node = spawn(
        &[
            "crowd",
            "--policy",
            policy,
            "--model",
            model.to_str().unwrap(),
            "--config",
            cfg.to_str().unwrap(),
        ],
        &dir.join("node.err"),
    );
    let out = dir.join("dds.jsonl");
    let sim = spawn(
        &[
            "sim",
            "--humans",
            "5",
            "--episodes",
            &episodes.to_string(),
            "--seed",
            &first.to_string(),
            "--config",
            cfg.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
        &dir.join("sim.err"),
    );
    let (ok, summary) = run_to_end(sim, Duration::from_secs(600));
    let node_status = terminate(node);
    let node_err = std::fs::read_to_string(dir.join("node.err")).unwrap_or_default();
    let sim_err = std::fs::read_to_string(dir.join("sim.err")).unwrap_or_default();
    assert!(ok, "sim failed: {summary}\n{sim_err}\nnode:\n{node_err}");
    assert_eq!(node_status, Some(0), "{node_err}");
    let dds = records(&out);
    let env = socnav_sim::EnvConfig::default();
    let spec = RobotPolicySpec {
        model: Some(model),
        ..RobotPolicySpec::new(policy.parse::<RobotPolicyKind>().unwrap())
    };
    let mut core = CrowdCore::new(spec.policies(&env).unwrap().make(), &env, &config).unwrap();
    let hunav = config.crowd.people_source == socnav_ros::config::PeopleSource::Hunav;
    let mut sim = CrowdSim::new(env, first, episodes, hunav).unwrap();
    let reference = inprocess::crowd_reference(&mut sim, &mut core, true, |_| {}).unwrap();
    assert_eq!(dds.len(), episodes as usize);
    for (d, r) in dds.iter().zip(&reference) {
        assert_eq!((d.seed, &d.outcome, d.steps), (r.seed, &r.outcome, r.steps));
        assert_eq!(d.commands, r.commands, "case {}: commands differ", d.seed);
    }
}

#[test]
fn crowd_node_over_dds_equals_the_in_process_run() {
    crowd_loop("crowd-loop", 1, "", "sarl", 4);
}

#[test]
fn crowd_node_reads_hunav_agents_over_dds() {
    crowd_loop(
        "hunav-loop",
        3,
        "\n[crowd]\npeople_source = \"hunav\"\n",
        "lm_sarl",
        2,
    );
}

/// A `LaserScan` that is only a header: the wrong size for its type name.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct ShortScan {
    header: Header,
}
impl ros2_client::Message for ShortScan {}
impl RosType for ShortScan {
    const PACKAGE: &'static str = "sensor_msgs";
    const NAME: &'static str = "LaserScan";
}

#[test]
fn a_sample_of_the_wrong_size_is_reported_and_skipped_and_shutdown_stops_the_robot() {
    let (dir, cfg, config) = setup("bad-sample", 2, false, "");
    let map_path = root().join("maps/open.toml");
    let node = spawn(
        &[
            "goal",
            "--model",
            goal_model().to_str().unwrap(),
            "--map",
            map_path.to_str().unwrap(),
            "--config",
            cfg.to_str().unwrap(),
        ],
        &dir.join("node.err"),
    );
    let mut me = RosNode::new(&config, "tester").unwrap();
    let q = qos_profile(config.qos.sensor, 10);
    let t = &config.topics;
    let bad = me.publisher::<ShortScan>(&t.scan, &q).unwrap();
    let scan = me.publisher::<LaserScan>(&t.scan, &q).unwrap();
    let odom = me.publisher::<Odometry>(&t.odom, &q).unwrap();
    let goal = me.publisher::<PoseStamped>(&t.goal, &q).unwrap();
    let mut cmd = me.subscription::<Twist>(&t.cmd_vel, &q).unwrap();
    let mut waiter = Waiter::new().unwrap();
    waiter.register(&mut cmd).unwrap();
    let wait = Duration::from_secs(60);
    me.wait_subscriber(&bad, wait).unwrap();
    me.wait_subscriber(&odom, wait).unwrap();
    me.wait_subscriber(&goal, wait).unwrap();
    me.wait_publisher(&cmd, wait).unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    let next = |waiter: &mut Waiter| -> Option<Twist> {
        let end = Instant::now() + Duration::from_secs(20);
        while Instant::now() < end {
            if let Ok(Some(t)) = cmd.take() {
                return Some(t);
            }
            waiter.wait(Duration::from_millis(50));
        }
        None
    };
    bad.publish(ShortScan {
        header: Header::new(Time::from_secs(1.0), "base_link"),
    })
    .unwrap();
    let stop = next(&mut waiter).expect("a stop for the undecodable sample");
    assert_eq!(stop, Twist::STOP);
    // Good inputs still drive.
    let map = Arc::new(socnav_goal::GoalMap::load(&map_path).unwrap());
    let mut sim = GoalSim::new(map, 3, 1);
    sim.begin(0);
    let f = sim.frame(Time::from_secs(2.0));
    odom.publish(f.odom.clone()).unwrap();
    goal.publish(f.goal.clone()).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let Sensor::Scan(s) = f.sensor else {
        unreachable!()
    };
    scan.publish(s).unwrap();
    let drive = next(&mut waiter).expect("a command for the good scan");
    assert_ne!(drive, Twist::STOP);
    // No more frames: after `rates.stale_after_s` (1 s) the watchdog stops the robot.
    let t0 = Instant::now();
    let stale = next(&mut waiter).expect("a watchdog stop");
    assert_eq!(stale, Twist::STOP);
    assert!(
        t0.elapsed() > Duration::from_millis(500),
        "{:?}",
        t0.elapsed()
    );
    // SIGTERM: read on while the node shuts down (it sends its stops while still alive);
    // the last command received is a stop.
    let _ = Command::new("kill")
        .args(["-TERM", &node.id().to_string()])
        .status();
    let mut node = node;
    let mut last = None;
    let end = Instant::now() + Duration::from_secs(10);
    let mut status = None;
    while Instant::now() < end {
        while let Ok(Some(t)) = cmd.take() {
            last = Some(t);
        }
        if status.is_none()
            && let Ok(Some(s)) = node.try_wait()
        {
            status = s.code();
        }
        if status.is_some() && last.is_some() {
            break;
        }
        waiter.wait(Duration::from_millis(50));
    }
    assert_eq!(last, Some(Twist::STOP));
    let err = std::fs::read_to_string(dir.join("node.err")).unwrap();
    assert_eq!(status, Some(0), "{err}");
    assert!(
        err.contains("does not decode") && err.contains("skipped"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}
