//! `node.toml`: the defaults and the shipped files load, and each bad value is refused
//! with its field and allowed range.

use socnav_ros::NodeConfig;
use socnav_ros::config::{Delivery, PeopleSource};
use std::path::Path;

fn err(text: &str) -> String {
    NodeConfig::parse(text, "node.toml")
        .unwrap_err()
        .to_string()
}

#[test]
fn defaults_and_shipped_configs_load() {
    let d = NodeConfig::default();
    d.validate().unwrap();
    assert_eq!(d.qos.sensor, Delivery::BestEffort);
    assert_eq!(d.qos.command, Delivery::Reliable);
    assert_eq!(d.topics.cmd_vel, "/cmd_vel");
    // The printed defaults read back as the defaults.
    assert_eq!(NodeConfig::parse(&d.to_toml(), "defaults").unwrap(), d);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    for name in ["sim.toml", "lidar.toml", "amigobot.toml"] {
        let c = NodeConfig::load(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        if name == "sim.toml" {
            assert!(c.lockstep.enabled && c.loopback_only);
            assert_eq!(c.qos.sensor, Delivery::Reliable);
        }
        if name == "amigobot.toml" {
            assert_eq!(c.topics.ranges.len(), 3);
            assert_eq!(c.profile(), Some(socnav_goal::SensorProfile::AMIGOBOT));
        }
    }
    let c = NodeConfig::parse("[crowd]\npeople_source = \"hunav\"", "x").unwrap();
    assert_eq!(c.crowd.people_source, PeopleSource::Hunav);
}

#[test]
fn bad_values_name_the_field_and_the_allowed_range() {
    let e = err("[qos]\ndepth = 0");
    assert!(
        e.contains("`qos.depth` = 0") && e.contains("1..=1000"),
        "{e}"
    );
    let e = err("[rates]\nstale_after_s = -1.0");
    assert!(
        e.contains("rates.stale_after_s") && e.contains("(0, 60]"),
        "{e}"
    );
    let e = err("[rates]\nwatchdog_hz = 1000.0");
    assert!(
        e.contains("rates.watchdog_hz") && e.contains("(0, 100]"),
        "{e}"
    );
    let e = err("domain_id = 300");
    assert!(e.contains("domain_id") && e.contains("0..=232"), "{e}");
    let e = err("[topics]\nscan = \"scan\"");
    assert!(e.contains("topics.scan") && e.contains("absolute"), "{e}");
    let e = err("[topics]\ncmd_vel = \"/cmd vel\"");
    assert!(e.contains("topics.cmd_vel"), "{e}");
    let e = err("[goal]\nv_max = 0.0");
    assert!(e.contains("goal.v_max") && e.contains("(0, 10]"), "{e}");
    let e = err("[goal]\nprofile = \"pioneer\"");
    assert!(e.contains("goal.profile") && e.contains("amigobot"), "{e}");
    let e = err("[frames]\nodom = \"\"");
    assert!(e.contains("frames.odom"), "{e}");
    let e = err("[qos]\nsensor = \"sometimes\"");
    assert!(e.contains("sometimes") || e.contains("variant"), "{e}");
    let e = err("[qos]\nreliability = \"reliable\"");
    assert!(e.contains("reliability"), "unknown fields are refused: {e}");
    let e = err("ros_distro = \"rolling\"");
    assert!(e.contains("ros_distro") && e.contains("jazzy"), "{e}");
}

#[test]
fn the_distribution_must_match_the_builds_gid_size() {
    let gid = socnav_ros::config_check::build_gid_bytes();
    let (good, bad) = if gid == 16 {
        ("jazzy", "humble")
    } else {
        ("humble", "jazzy")
    };
    NodeConfig::parse(&format!("ros_distro = \"{good}\""), "x").unwrap();
    let e = err(&format!("ros_distro = \"{bad}\""));
    assert!(e.contains("GIDs") && e.contains("--features"), "{e}");
}
