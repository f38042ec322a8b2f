//! Typed ROS messages to and from the rosbridge JSON that `socnav_goal`'s bridge reads, so
//! that the DDS node drives through the very same [`socnav_goal::Bridges`] (sector
//! readings, sensor profiles, REP 117, staleness and safety rules) as `socnav goal
//! bridge`, and the simulator publishes the very same scan as the bridge's loopback.
//!
//! Non-finite floats, which JSON cannot write, go as the strings `"NaN"`, `"inf"` and
//! `"-inf"` that the bridge reads (unlike rosbridge's `null`, this keeps +inf "nothing in
//! range" apart from NaN "no return").

use crate::msgs::{Header, Odometry, Pose, PoseStamped, Time};
use crate::msgs_sensor::{LaserScan, Range};
use serde_json::{Value, json};

/// A float as the bridge reads it.
fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x.is_nan() {
        json!("NaN")
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

fn pose(p: &Pose) -> Value {
    json!({
        "position": {"x": num(p.position.x), "y": num(p.position.y), "z": num(p.position.z)},
        "orientation": {
            "x": num(p.orientation.x), "y": num(p.orientation.y),
            "z": num(p.orientation.z), "w": num(p.orientation.w),
        },
    })
}

fn publish(topic: &str, msg: Value) -> String {
    json!({"op": "publish", "topic": topic, "msg": msg}).to_string()
}

/// The publication of a `LaserScan` on `topic`.
pub fn scan_line(topic: &str, s: &LaserScan) -> String {
    let ranges: Vec<Value> = s.ranges.iter().map(|&r| num(f64::from(r))).collect();
    publish(
        topic,
        json!({
            "angle_min": num(f64::from(s.angle_min)),
            "angle_max": num(f64::from(s.angle_max)),
            "angle_increment": num(f64::from(s.angle_increment)),
            "range_min": num(f64::from(s.range_min)),
            "range_max": num(f64::from(s.range_max)),
            "ranges": ranges,
        }),
    )
}

/// The publication of a `Range` on `topic`.
pub fn range_line(topic: &str, r: &Range) -> String {
    publish(
        topic,
        json!({
            "radiation_type": r.radiation_type,
            "field_of_view": num(f64::from(r.field_of_view)),
            "min_range": num(f64::from(r.min_range)),
            "max_range": num(f64::from(r.max_range)),
            "range": num(f64::from(r.range)),
        }),
    )
}

/// The publication of an `Odometry` on `topic` (the bridge reads `pose.pose`).
pub fn odometry_line(topic: &str, o: &Odometry) -> String {
    publish(
        topic,
        json!({
            "header": {"frame_id": o.header.frame_id},
            "child_frame_id": o.child_frame_id,
            "pose": {"pose": pose(&o.pose.pose)},
        }),
    )
}

/// The publication of a goal `PoseStamped` on `topic`.
pub fn goal_line(topic: &str, g: &PoseStamped) -> String {
    publish(
        topic,
        json!({"header": {"frame_id": g.header.frame_id}, "pose": pose(&g.pose)}),
    )
}

/// Why a bridge JSON scan cannot be made a `LaserScan`.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("loopback scan: {0}")]
pub struct ScanLineError(String);

/// The `LaserScan` of a rosbridge scan publication (`socnav_goal`'s loopback scan), in
/// `frame` at `stamp`; `null` ranges become NaN. Values are rounded to `float32`, as on
/// the wire.
pub fn scan_of_line(line: &str, frame: &str, stamp: Time) -> Result<LaserScan, ScanLineError> {
    let v: Value = serde_json::from_str(line).map_err(|e| ScanLineError(e.to_string()))?;
    let msg = v
        .get("msg")
        .ok_or_else(|| ScanLineError("no `msg`".into()))?;
    let f = |name: &str| -> Result<f32, ScanLineError> {
        msg.get(name)
            .and_then(Value::as_f64)
            .map(|x| x as f32)
            .ok_or_else(|| ScanLineError(format!("no number `{name}`")))
    };
    let ranges = msg
        .get("ranges")
        .and_then(Value::as_array)
        .ok_or_else(|| ScanLineError("no array `ranges`".into()))?
        .iter()
        .map(|r| r.as_f64().map_or(f32::NAN, |x| x as f32))
        .collect();
    Ok(LaserScan {
        header: Header::new(stamp, frame),
        angle_min: f("angle_min")?,
        angle_max: f("angle_max")?,
        angle_increment: f("angle_increment")?,
        time_increment: 0.0,
        scan_time: 0.0,
        range_min: f("range_min")?,
        range_max: f("range_max")?,
        ranges,
        intensities: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_ranges_keep_their_rep117_meaning_and_scans_round_trip() {
        let s = LaserScan {
            angle_min: -1.0,
            angle_max: 1.0,
            angle_increment: 0.5,
            range_min: 0.1,
            range_max: 10.0,
            ranges: vec![1.5, f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 2.25],
            ..LaserScan::default()
        };
        let line = scan_line("/scan", &s);
        assert!(line.contains(r#"["#) && line.contains(r#""inf""#) && line.contains(r#""-inf""#));
        assert!(line.contains(r#""NaN""#), "{line}");
        let back = scan_of_line(&line, "base_link", Time::default()).unwrap();
        assert_eq!(back.ranges[0], 1.5);
        assert_eq!(back.ranges[4], 2.25);
        assert!(back.ranges[3].is_nan());
        assert_eq!(back.angle_increment, 0.5);
        let bad = scan_of_line("{\"msg\": {}}", "f", Time::default()).unwrap_err();
        assert!(bad.to_string().contains("ranges"), "{bad}");
    }
}
