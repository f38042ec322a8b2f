//! Tests of the bridge: scans, ranges, poses and the safety rule, through its public
//! face (`crate::bridge`).

use super::*;
use crate::bridge_json::quote_non_finite;
use crate::sensors::{SensorLayout, SensorProfile};
use socnav_sim::Vec2;
use std::borrow::Cow;

fn config(layout: SensorLayout) -> BridgeConfig {
    BridgeConfig {
        layout,
        scan_topic: "/scan".into(),
        range_topics: Vec::new(),
        odom_topic: "/odom".into(),
        goal_topic: "/goal_pose".into(),
        cmd_topic: "/cmd_vel".into(),
        sensor_offset: 0.0,
        profile: None,
    }
}

#[test]
fn a_scan_waits_for_pose_and_goal_and_bad_lines_name_the_problem() {
    let mut b = Bridge::new(config(SensorLayout::front3()), None).unwrap();
    // +inf as Python's json.dumps writes it: nothing within range_max.
    let scan = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":-1.0,"angle_increment":0.5,"range_max":5.0,"ranges":[1.0,2.0,Infinity,4.0,5.0]}}"#;
    // Before the pose and the goal: stop, saying what is missing.
    let e = b.handle(scan).unwrap_err().to_string();
    assert!(e.contains("no odometry on /odom"), "{e}");
    let odom = r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}}}}"#;
    b.handle(odom).unwrap();
    let e = b.handle(scan).unwrap_err().to_string();
    assert!(e.contains("no goal yet"), "{e}");
    b.handle(odom).unwrap();
    let goal = r#"{"op":"publish","topic":"/goal_pose","msg":{"header":{"frame_id":"odom"},"pose":{"position":{"x":0,"y":2},"orientation":{"w":1}}}}"#;
    b.handle(goal).unwrap();
    assert_eq!(b.goal(), Some(Vec2::new(0.0, 2.0)));
    // The goal is a PoseStamped (`msg.pose`), not an Odometry (`msg.pose.pose`): the
    // bad goal is forgotten and the robot stops.
    let e = b
        .handle(&odom.replace("/odom", "/goal_pose"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/goal_pose") && e.contains("msg.pose.position"),
        "{e}"
    );
    assert_eq!(b.goal(), None);
    b.handle(goal).unwrap();
    let o = b.handle(scan).unwrap().unwrap();
    assert!((o.goal_distance - 2.0).abs() < 1e-12);
    assert!((o.heading_error - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // front3 sweeps 45 degrees around +45, 0 and -45 degrees: the left sensor sees
    // the beams at 0.5 and 1 rad (4 and 5 m, clipped at 3), the middle one only the
    // +inf beam at 0 (nothing within range), the right one the beams at -1 and -0.5
    // (1, 2 m).
    assert_eq!(o.readings, vec![3.0, 3.0, 1.0]);
    // The same beam as null (rosbridge's NaN or inf): that sensor has no usable return.
    let e = b
        .handle(&scan.replace("Infinity", "null"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("sensor 1 at 0 deg") && e.contains("no usable"),
        "{e}"
    );
    let e = b.handle("not json").unwrap_err().to_string();
    assert!(e.contains("bridge message line"), "{e}");
    let bad = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":0,"angle_increment":0,"range_max":5,"ranges":[1]}}"#;
    let e = b.handle(bad).unwrap_err().to_string();
    assert!(e.contains("angle_increment 0.0: allowed"), "{e}");
    assert_eq!(b.handle(r#"{"op":"status","level":"info"}"#), Ok(None));
    // One odometry message serves STALE_POSE_FRAMES frames; the next one stops.
    b.handle(odom).unwrap();
    for _ in 0..STALE_POSE_FRAMES {
        b.handle(scan).unwrap().unwrap();
    }
    let e = b.handle(scan).unwrap_err().to_string();
    assert!(e.contains("stale"), "{e}");
}

#[test]
fn non_finite_tokens_are_quoted_outside_strings_only() {
    assert_eq!(
        quote_non_finite(r#"{"a":[NaN,-Infinity,Infinity],"s":"NaN \" Infinity"}"#),
        r#"{"a":["NaN","-Infinity","Infinity"],"s":"NaN \" Infinity"}"#
    );
    assert!(matches!(quote_non_finite("{}"), Cow::Borrowed(_)));
}

#[test]
fn raw_sonar_ranges_go_through_the_profile_and_complete_a_frame_when_all_arrive() {
    let mut c = config(SensorLayout::front3());
    c.range_topics = vec!["/s0".into(), "/s1".into(), "/s2".into()];
    c.profile = Some(SensorProfile::AMIGOBOT);
    let mut wrong = c.clone();
    wrong.range_topics.pop();
    let e = Bridge::new(wrong, None).unwrap_err().to_string();
    assert!(e.contains("`range_topics`: 2 topics for 3 sensors"), "{e}");
    let mut b = Bridge::new(c, Some(Vec2::new(10.0, 0.0))).unwrap();
    b.handle(r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0},"orientation":{"w":1}}}}}"#).unwrap();
    let range =
        |t: &str, raw: f64| format!(r#"{{"op":"publish","topic":"{t}","msg":{{"range":{raw}}}}}"#);
    assert_eq!(b.handle(&range("/s0", 4820.0)), Ok(None));
    assert_eq!(b.handle(&range("/s1", 2410.0)), Ok(None));
    let o = b.handle(&range("/s2", 0.0)).unwrap().unwrap();
    assert_eq!(o.readings, vec![3.0, 1.5, 0.0]);
    let subs = b.opening_lines();
    assert!(
        subs.iter()
            .any(|l| l.contains("sensor_msgs/msg/Range") && l.contains("/s2"))
    );
    assert!(subs.last().unwrap().contains("\"advertise\""));
}

#[test]
fn twist_line_carries_v_and_omega() {
    let l = twist_line(
        "/cmd_vel",
        Command {
            v: 0.4,
            omega: -1.5,
        },
    );
    let v: serde_json::Value = serde_json::from_str(&l).unwrap();
    assert_eq!(v["topic"], "/cmd_vel");
    assert_eq!(v["msg"]["linear"]["x"], 0.4);
    assert_eq!(v["msg"]["angular"]["z"], -1.5);
}

#[test]
fn a_goal_text_is_two_finite_numbers_within_range() {
    use crate::bridge_driver::parse_goal;
    assert_eq!(parse_goal("5,0"), Ok((5.0, 0.0)));
    assert_eq!(parse_goal(" -1.5 , 2"), Ok((-1.5, 2.0)));
    let e = |s: &str| parse_goal(s).unwrap_err().to_string();
    assert_eq!(e("5"), "\"5\": expected X,Y, e.g. 5,0 or -1,2");
    assert!(e("a,b").contains("\"a\" is not a number"), "{}", e("a,b"));
    assert!(e("1,2,3").contains("is not a number"), "{}", e("1,2,3"));
    assert!(e("2e6,0").contains("out of range (allowed finite values within +-1000000)"));
    assert!(e("inf,0").contains("out of range"));
}
