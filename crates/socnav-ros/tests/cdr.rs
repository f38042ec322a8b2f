//! CDR round trips of every message type, the byte layout of a few against the ROS 2
//! wire format (little-endian plain CDR, 4-byte encapsulation header, sequences with a
//! u32 length, strings with a u32 length and a NUL, fixed arrays without a length), and
//! payloads of the wrong size refused.

use socnav_ros::cdr::{CdrError, decode, encode, round_trip};
use socnav_ros::msgs::*;
use socnav_ros::msgs_people::*;
use socnav_ros::msgs_sensor::*;

fn stamp() -> Time {
    Time {
        sec: 12,
        nanosec: 500_000_000,
    }
}

fn same<T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug>(m: T) {
    assert_eq!(round_trip(&m).unwrap(), m);
}

#[test]
fn every_message_round_trips() {
    let mut odom = Odometry {
        header: Header::new(stamp(), "odom"),
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    odom.pose.pose = Pose::planar(1.0, -2.0, 0.7);
    odom.pose.covariance.0[35] = 0.01;
    odom.twist.twist = Twist::planar(0.3, 0.0, -0.2);
    same(odom);
    same(PoseStamped {
        header: Header::new(stamp(), "map"),
        pose: Pose::planar(3.0, 4.0, -1.0),
    });
    same(Twist::planar(0.5, -0.1, 1.25));
    same(Clock { clock: stamp() });
    same(Range {
        header: Header::new(stamp(), "sonar_3"),
        radiation_type: Range::ULTRASOUND,
        field_of_view: 0.5,
        min_range: 0.1,
        max_range: 5.0,
        range: 2.5,
    });
    let scan = LaserScan {
        header: Header::new(stamp(), "base_scan"),
        angle_min: -3.1,
        angle_max: 3.1,
        angle_increment: 0.0175,
        range_min: 0.12,
        range_max: 12.0,
        ranges: vec![1.0, f32::INFINITY, f32::NEG_INFINITY, 3.5],
        intensities: vec![100.0; 4],
        ..LaserScan::default()
    };
    same(scan.clone());
    let mut nan = scan;
    nan.ranges[0] = f32::NAN;
    let back = round_trip(&nan).unwrap();
    assert!(back.ranges[0].is_nan() && back.ranges[1..] == nan.ranges[1..]);
    same(People {
        header: Header::new(stamp(), "odom"),
        people: vec![Person {
            name: "p1".into(),
            position: Point {
                x: 1.0,
                y: 2.0,
                z: 0.0,
            },
            velocity: Point {
                x: 0.5,
                y: 0.0,
                z: 0.0,
            },
            reliability: 0.9,
            tagnames: vec!["group".into()],
            tags: vec!["a".into()],
        }],
    });
    same(Agents {
        header: Header::new(stamp(), "map"),
        agents: vec![Agent {
            id: 3,
            r#type: Agent::PERSON,
            skin: 1,
            behavior: 1,
            name: "agent3".into(),
            behavior_state: 0,
            group_id: -1,
            position: Pose::planar(1.0, 1.0, 0.5),
            yaw: 0.5,
            velocity: Twist::planar(0.2, 0.1, 0.0),
            desired_velocity: 1.0,
            radius: 0.35,
            linear_vel: 0.22,
            angular_vel: 0.0,
            goals: vec![Pose::planar(5.0, 5.0, 0.0)],
            cyclic_goals: true,
            goal_radius: 0.3,
            closest_obs: vec![Point::default()],
        }],
    });
}

#[test]
fn twist_and_header_have_the_ros_2_byte_layout() {
    let t = Twist::planar(1.0, 0.0, -0.5);
    let b = encode(&t);
    assert_eq!(b.len(), 4 + 6 * 8, "encapsulation + six float64");
    assert_eq!(b[..4], [0, 1, 0, 0]);
    assert_eq!(b[4..12], 1.0f64.to_le_bytes());
    assert_eq!(b[44..52], (-0.5f64).to_le_bytes());
    let h = Header::new(Time { sec: 1, nanosec: 2 }, "odom");
    let b = encode(&h);
    // sec, nanosec, then the string: u32 length 5 ("odom" + NUL).
    assert_eq!(
        b[4..],
        [
            1, 0, 0, 0, 2, 0, 0, 0, 5, 0, 0, 0, b'o', b'd', b'o', b'm', 0
        ]
    );
    // A covariance is a fixed array: 36 float64, no length before it.
    let p = PoseWithCovariance::default();
    assert_eq!(encode(&p).len(), 4 + 7 * 8 + 36 * 8);
}

#[test]
fn payloads_of_the_wrong_size_or_encoding_are_refused() {
    let scan = LaserScan {
        ranges: vec![1.0; 8],
        ..LaserScan::default()
    };
    let b = encode(&scan);
    let e = decode::<LaserScan>(&b[..b.len() - 6]).unwrap_err();
    assert!(matches!(e, CdrError::Body(_)), "{e}");
    // A Twist is no LaserScan, and a LaserScan no Twist.
    assert!(decode::<LaserScan>(&encode(&Twist::planar(1.0, 2.0, 3.0))).is_err());
    let e = decode::<Twist>(&b).unwrap_err();
    assert!(matches!(e, CdrError::Trailing { .. }), "{e}");
    let mut xcdr2 = encode(&Twist::STOP);
    xcdr2[1] = 0x07;
    assert!(matches!(
        decode::<Twist>(&xcdr2),
        Err(CdrError::Encapsulation(_))
    ));
    assert!(decode::<Twist>(&[0, 1]).is_err());
}

#[test]
fn type_names_are_the_ros_2_dds_names() {
    assert_eq!(
        LaserScan::dds_type_name(),
        "sensor_msgs::msg::dds_::LaserScan_"
    );
    assert_eq!(Twist::dds_type_name(), "geometry_msgs::msg::dds_::Twist_");
    assert_eq!(Agents::dds_type_name(), "hunav_msgs::msg::dds_::Agents_");
    assert_eq!(People::dds_type_name(), "people_msgs::msg::dds_::People_");
    assert_eq!(Clock::dds_type_name(), "rosgraph_msgs::msg::dds_::Clock_");
    assert_eq!(
        Odometry::type_name().dds_msg_type(),
        "nav_msgs::msg::dds_::Odometry_"
    );
    let q = Quaternion::from_yaw(2.5);
    assert!((q.yaw() - 2.5).abs() < 1e-12);
    assert_eq!(Time::from_secs(12.5), stamp());
    assert!((stamp().secs() - 12.5).abs() < 1e-12);
}
