//! The messages a robot would publish, made from a simulated world: a 360-beam
//! `LaserScan` from the robot's centre, its `Odometry` and its goal. With these the bridge
//! runs end to end without a robot (tests, `socnav goal bridge --loopback`).
//! Public as `crate::bridge::loopback` (declared there).

use crate::GoalWorld;
use socnav_sim::Vec2;

/// A `LaserScan` publication: `beams` beams over the full circle from straight
/// behind, measured from the robot's centre, `range_max` metres.
pub fn scan_line(world: &GoalWorld, topic: &str, beams: usize, range_max: f64) -> String {
    let inc = std::f64::consts::TAU / beams as f64;
    let min = -std::f64::consts::PI;
    let ranges: Vec<Option<f64>> = (0..beams)
        .map(|i| {
            let th = world.pose.heading + min + i as f64 * inc;
            let t = world.cast(world.pose.position, Vec2::new(th.cos(), th.sin()));
            (t <= range_max).then_some(t)
        })
        .collect();
    serde_json::json!({"op": "publish", "topic": topic, "msg": {
        "angle_min": min, "angle_max": min + inc * (beams - 1) as f64,
        "angle_increment": inc, "range_min": 0.0, "range_max": range_max,
        "ranges": ranges,
    }})
    .to_string()
}

/// A `geometry_msgs/Pose` at `p` facing `yaw`.
fn pose(p: Vec2, yaw: f64) -> serde_json::Value {
    serde_json::json!({
        "position": {"x": p.x, "y": p.y, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()},
    })
}

/// An `Odometry` publication of the robot's pose (`msg.pose.pose`).
pub fn odometry_line(world: &GoalWorld, topic: &str) -> String {
    let msg = serde_json::json!({
        "header": {"frame_id": "odom"},
        "child_frame_id": "base_link",
        "pose": {"pose": pose(world.pose.position, world.pose.heading)},
    });
    serde_json::json!({"op": "publish", "topic": topic, "msg": msg}).to_string()
}

/// A `PoseStamped` publication of the goal (`msg.pose`).
pub fn goal_line(world: &GoalWorld, topic: &str) -> String {
    let msg = serde_json::json!({
        "header": {"frame_id": "odom"},
        "pose": pose(world.goal, 0.0),
    });
    serde_json::json!({"op": "publish", "topic": topic, "msg": msg}).to_string()
}
