//! The sonar-ring path (`configs/amigobot.toml`): one `sensor_msgs/Range` per layout
//! sensor in raw AmigoBot units, a frame complete once every topic reported, and the
//! bridge's rules for bad or missing readings.

use socnav_goal_learn::PolicyKind;
use socnav_ros::NodeConfig;
use socnav_ros::goal_node::{GoalCore, GoalInput};
use socnav_ros::msgs::{Header, Odometry, Pose, PoseStamped, Time};
use socnav_ros::msgs_sensor::Range;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn core() -> GoalCore {
    let config =
        NodeConfig::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/amigobot.toml"))
            .unwrap();
    let c = socnav_goal_learn::sensing_controller(
        PolicyKind::Dqn,
        &root().join("models/goal-dqn.safetensors"),
    )
    .unwrap();
    GoalCore::new(c, &config, None).unwrap()
}

fn sonar(raw: f32) -> Range {
    Range {
        header: Header::new(Time::from_secs(1.0), "sonar"),
        radiation_type: Range::ULTRASOUND,
        field_of_view: 0.26,
        min_range: 0.0,
        max_range: 5000.0,
        range: raw,
    }
}

fn ready(core: &mut GoalCore) {
    let mut odom = Odometry {
        header: Header::new(Time::from_secs(1.0), "odom"),
        ..Odometry::default()
    };
    odom.pose.pose = Pose::planar(0.0, 0.0, 0.0);
    let goal = PoseStamped {
        header: Header::new(Time::from_secs(1.0), "odom"),
        pose: Pose::planar(3.0, 0.0, 0.0),
    };
    assert!(core.handle(GoalInput::Odom(&odom)).report.is_none());
    assert!(core.handle(GoalInput::Goal(&goal)).report.is_none());
}

#[test]
fn a_frame_of_raw_sonar_readings_drives_once_every_sensor_reported() {
    let mut core = core();
    ready(&mut core);
    let free = sonar(4820.0);
    assert_eq!(core.handle(GoalInput::Range(0, &free)).command, None);
    assert_eq!(core.handle(GoalInput::Range(1, &free)).command, None);
    let a = core.handle(GoalInput::Range(2, &free));
    assert!(a.report.is_none(), "{a:?}");
    let c = a.command.unwrap();
    assert!(c.v > 0.0 && c.omega.is_finite(), "{c:?}");
}

#[test]
fn a_nan_sonar_or_a_silent_one_stops_the_robot_naming_it() {
    let mut core = core();
    ready(&mut core);
    let a = core.handle(GoalInput::Range(1, &sonar(f32::NAN)));
    let r = a.report.unwrap();
    assert!(r.contains("/sonar/front") && r.contains("no usable"), "{r}");
    // The left sonar reports three times, the right never: stop, naming the silent ones.
    let mut last = None;
    for _ in 0..3 {
        last = core.handle(GoalInput::Range(0, &sonar(2000.0))).report;
    }
    let r = last.unwrap();
    assert!(
        r.contains("/sonar/right") && r.contains("/sonar/front"),
        "{r}"
    );
    assert!(
        core.handle(GoalInput::Range(7, &sonar(1.0)))
            .report
            .is_some()
    );
}
