//! Bad input is reported and skipped, never a crash: a scan with NaN ranges or angle
//! increment 0, a goal (odometry, people) in another frame, a person at NaN, a model of
//! the wrong kind. Samples of the wrong size are in `closed_loop.rs` (they fail in DDS
//! decoding) and `cdr.rs`.

use socnav_goal_learn::PolicyKind;
use socnav_learn::{RobotPolicyKind, RobotPolicySpec};
use socnav_ros::NodeConfig;
use socnav_ros::crowd_node::CrowdCore;
use socnav_ros::goal_node::{GoalCore, GoalInput};
use socnav_ros::msgs::{Time, Twist};
use socnav_ros::sim_worlds::{CrowdSim, GoalSim, Sensor, SimWorld, StepFrame};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn goal_core() -> (GoalCore, StepFrame) {
    let map = Arc::new(socnav_goal::GoalMap::load(&root().join("maps/open.toml")).unwrap());
    let c = socnav_goal_learn::sensing_controller(
        PolicyKind::Dqn,
        &root().join("models/goal-dqn.safetensors"),
    )
    .unwrap();
    let core = GoalCore::new(c, &NodeConfig::default(), Some(&map)).unwrap();
    let mut sim = GoalSim::new(map, 7, 1);
    sim.begin(0);
    (core, sim.frame(Time::from_secs(1.0)))
}

fn scan_of(f: &StepFrame) -> socnav_ros::msgs_perception::LaserScan {
    match &f.sensor {
        Sensor::Scan(s) => s.clone(),
        _ => unreachable!(),
    }
}

#[test]
fn nan_ranges_and_a_zero_increment_stop_the_robot_then_a_good_scan_drives() {
    let (mut core, f) = goal_core();
    assert_eq!(core.handle(GoalInput::Odom(&f.odom)).command, None);
    assert_eq!(core.handle(GoalInput::Goal(&f.goal)).command, None);
    let mut nan = scan_of(&f);
    nan.ranges.iter_mut().for_each(|r| *r = f32::NAN);
    let a = core.handle(GoalInput::Scan(&nan));
    assert_eq!(a.command, Some(socnav_goal::Command { v: 0.0, omega: 0.0 }));
    let r = a.report.unwrap();
    assert!(r.contains("no usable"), "{r}");
    // The same reason again: still a stop, reported once.
    let again = core.handle(GoalInput::Scan(&nan));
    assert!(again.command.is_some() && again.report.is_none());
    let mut flat = scan_of(&f);
    flat.angle_increment = 0.0;
    let a = core.handle(GoalInput::Scan(&flat));
    let r = a.report.unwrap();
    assert!(r.contains("angle_increment 0"), "{r}");
    // Some NaN beams among good ones are only holes.
    let mut holes = scan_of(&f);
    for i in (0..holes.ranges.len()).step_by(3) {
        holes.ranges[i] = f32::NAN;
    }
    assert!(core.handle(GoalInput::Scan(&holes)).report.is_none());
    let a = core.handle(GoalInput::Scan(&scan_of(&f)));
    assert!(a.report.is_none(), "{a:?}");
    let c = a.command.unwrap();
    assert!(c.v > 0.0 || c.omega != 0.0, "{c:?}");
}

#[test]
fn a_goal_or_odometry_in_another_frame_is_reported_and_skipped() {
    let (mut core, f) = goal_core();
    core.handle(GoalInput::Odom(&f.odom));
    let mut map_goal = f.goal.clone();
    map_goal.header.frame_id = "map".into();
    let a = core.handle(GoalInput::Goal(&map_goal));
    let r = a.report.unwrap();
    assert!(
        r.contains("\"map\"") && r.contains("\"odom\"") && r.contains("skipped"),
        "{r}"
    );
    assert_eq!(
        core.goal(),
        None,
        "the goal in the other frame was not taken"
    );
    let a = core.handle(GoalInput::Scan(&scan_of(&f)));
    assert!(a.report.unwrap().contains("no goal yet"));
    core.handle(GoalInput::Goal(&f.goal));
    assert!(core.goal().is_some());
    let mut odom = f.odom.clone();
    odom.header.frame_id = "world".into();
    assert!(
        core.handle(GoalInput::Odom(&odom))
            .report
            .unwrap()
            .contains("\"world\"")
    );
    let mut scan = scan_of(&f);
    scan.header.frame_id = "laser_upside_down".into();
    assert!(
        core.handle(GoalInput::Scan(&scan))
            .report
            .unwrap()
            .contains("laser_upside_down")
    );
}

#[test]
fn models_of_the_wrong_kind_are_refused_with_a_message() {
    let sarl = root().join("models/sarl.safetensors");
    let e = socnav_goal_learn::sensing_controller(PolicyKind::Dqn, &sarl)
        .err()
        .unwrap()
        .to_string();
    assert!(!e.is_empty());
    let spec = RobotPolicySpec {
        model: Some(root().join("models/goal-dqn.safetensors")),
        ..RobotPolicySpec::new(RobotPolicyKind::Sarl)
    };
    let e = spec
        .policies(&socnav_sim::EnvConfig::default())
        .err()
        .unwrap();
    assert!(!e.to_string().is_empty());
    // And from the command line: an error, no panic.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_socnav-ros"))
        .args(["goal", "--model"])
        .arg(&sarl)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("goal model") && !err.contains("panicked"),
        "{err}"
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_socnav-ros"))
        .args(["crowd", "--policy", "sarl", "--model"])
        .arg(root().join("models/goal-dqn.safetensors"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("crowd policy sarl") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn crowd_inputs_in_another_frame_or_at_nan_are_reported_and_skipped() {
    let env = socnav_sim::EnvConfig::default();
    let policy = RobotPolicySpec::new(RobotPolicyKind::Orca)
        .policies(&env)
        .unwrap()
        .make();
    let mut core = CrowdCore::new(policy, &env, &NodeConfig::default()).unwrap();
    let mut sim = CrowdSim::new(env, 0, 1, false).unwrap();
    sim.begin(0);
    let f = sim.frame(Time::from_secs(0.25));
    let Sensor::People(people) = &f.sensor else {
        unreachable!()
    };
    assert!(
        core.people(people)
            .report
            .unwrap()
            .contains("no (usable) odometry")
    );
    core.odom(&f.odom);
    assert!(core.people(people).report.unwrap().contains("no goal"));
    let mut g = f.goal.clone();
    g.header.frame_id = "map".into();
    assert!(core.goal(&g).report.unwrap().contains("\"map\""));
    core.goal(&f.goal);
    let a = core.people(people);
    assert!(a.report.is_none() && a.command.is_some(), "{a:?}");
    let mut nan = people.clone();
    nan.people[1].position.y = f64::NAN;
    let a = core.people(&nan);
    assert_eq!(a.command, Some(Twist::STOP));
    assert!(a.report.unwrap().contains("humans[1].py"));
    let mut other = people.clone();
    other.header.frame_id = "camera".into();
    assert!(core.people(&other).report.unwrap().contains("\"camera\""));
}

#[test]
fn within_the_goal_tolerance_the_goal_node_stops_without_a_report() {
    let (mut core, f) = goal_core();
    let mut at_goal = f.odom.clone();
    at_goal.pose.pose.position.x = f.goal.pose.position.x + 0.01;
    at_goal.pose.pose.position.y = f.goal.pose.position.y;
    core.handle(GoalInput::Odom(&at_goal));
    core.handle(GoalInput::Goal(&f.goal));
    let a = core.handle(GoalInput::Scan(&scan_of(&f)));
    assert_eq!(a.command, Some(socnav_goal::Command { v: 0.0, omega: 0.0 }));
    assert!(a.report.is_none(), "{a:?}");
}
