//! Hostile input (issue 23): every parser and loader of the goal-seeking world refuses
//! malformed input with an error naming the field, and the rosbridge bridge never
//! commands motion from an unusable message. Table-driven tests, one row per kind of bad
//! input, and property tests feeding random bytes / JSON / TOML-ish text to each parser
//! (no panic, each case well under a second).

use proptest::prelude::*;
use socnav_goal::bridge::{
    BridgeReply, LaserScan, MAX_LINE_BYTES, STALE_POSE_FRAMES, scan_readings,
};
use socnav_goal::{
    Bridge, BridgeConfig, Demos, GoalMap, MapFile, Pgm, RosMap, SensorLayout, SensorProfile,
};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn tmp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("socnav-goal-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn config(range_topics: &[&str]) -> BridgeConfig {
    BridgeConfig {
        layout: SensorLayout::front3(),
        scan_topic: "/scan".into(),
        range_topics: range_topics.iter().map(|t| t.to_string()).collect(),
        odom_topic: "/odom".into(),
        goal_topic: "/goal_pose".into(),
        cmd_topic: "/cmd_vel".into(),
        sensor_offset: 0.0,
        profile: None,
    }
}

fn odom(x: &str, y: &str) -> String {
    format!(
        r#"{{"op":"publish","topic":"/odom","msg":{{"pose":{{"pose":{{"position":{{"x":{x},"y":{y},"z":0}},"orientation":{{"x":0,"y":0,"z":0,"w":1}}}}}}}}}}"#
    )
}

fn goal(x: &str, y: &str) -> String {
    format!(
        r#"{{"op":"publish","topic":"/goal_pose","msg":{{"pose":{{"position":{{"x":{x},"y":{y},"z":0}},"orientation":{{"w":1}}}}}}}}"#
    )
}

/// A scan publication with the given fields (JSON text).
fn scan(angle_min: &str, inc: &str, range_min: &str, range_max: &str, ranges: &str) -> String {
    format!(
        r#"{{"op":"publish","topic":"/scan","msg":{{"angle_min":{angle_min},"angle_increment":{inc},"range_min":{range_min},"range_max":{range_max},"ranges":{ranges}}}}}"#
    )
}

/// 13 beams from -1.2 to 1.2 rad, all `v`.
fn beams(v: &str) -> String {
    format!("[{}]", vec![v; 13].join(","))
}

fn good_scan() -> String {
    scan("-1.2", "0.2", "0.05", "10.0", &beams("2.0"))
}

fn range(topic: &str, msg: &str) -> String {
    format!(r#"{{"op":"publish","topic":"{topic}","msg":{msg}}}"#)
}

/// Feeds `lines` to a bridge (after odometry and a goal unless `cold`); every reply must
/// be Quiet or Stop, and the last one a Stop whose reason contains `want`.
fn assert_stops(b: &mut Bridge, name: &str, lines: &[Vec<u8>], want: &str) {
    let mut last = None;
    for l in lines {
        let t = Instant::now();
        let r = b.handle_bytes(l);
        assert!(t.elapsed() < Duration::from_secs(1), "{name}: slow");
        assert!(
            !matches!(r, BridgeReply::Drive(_)),
            "{name}: drove on {:?}",
            String::from_utf8_lossy(l)
        );
        last = Some(r);
    }
    match last {
        Some(BridgeReply::Stop(e)) => {
            let e = e.to_string();
            assert!(e.contains(want), "{name}: {e:?} does not name {want:?}");
        }
        other => panic!("{name}: no stop: {other:?}"),
    }
}

#[test]
fn the_bridge_never_commands_motion_from_an_unusable_input() {
    let s = |t: &str| t.as_bytes().to_vec();
    let narrow = scan("-0.1", "0.1", "0", "10", "[1.0, 1.0, 1.0]");
    let one_sector_null = scan(
        "-1.2",
        "0.2",
        "0",
        "10",
        "[2,2,2,2,2,null,null,null,2,2,2,2,2]",
    );
    let mut long = vec![b' '; MAX_LINE_BYTES + 1];
    long[0] = b'{';
    #[rustfmt::skip]
    let rows: Vec<(&str, bool, Vec<Vec<u8>>, &str)> = vec![
        ("all null", false, vec![s(&scan("-1.2", "0.2", "0", "10", &beams("null")))], "no usable return among 13 beams"),
        ("empty", false, vec![s(&scan("-1.2", "0.2", "0", "10", "[]"))], "no beams"),
        ("all negative", false, vec![s(&scan("-1.2", "0.2", "0", "10", &beams("-1.0")))], "no usable return"),
        ("all NaN tokens", false, vec![s(&scan("-1.2", "0.2", "0", "10", &beams("NaN")))], "no usable return"),
        ("all beyond range_max", false, vec![s(&scan("-1.2", "0.2", "0", "10", &beams("1e300")))], "no usable return"),
        ("all below range_min", false, vec![s(&scan("-1.2", "0.2", "0.5", "10", &beams("0.1")))], "no usable return"),
        ("range_max negative", false, vec![s(&scan("-1.2", "0.2", "0", "-5", &beams("2.0")))], "range_max -5.0"),
        ("range_min > range_max", false, vec![s(&scan("-1.2", "0.2", "6", "5", &beams("2.0")))], "range_min 6.0 / range_max 5.0"),
        ("range_max huge", false, vec![s(&scan("-1.2", "0.2", "0", "1e308", &beams("2.0")))], "range_max 1e308"),
        ("range_max missing", false, vec![s(r#"{"op":"publish","topic":"/scan","msg":{"angle_min":0,"angle_increment":0.1,"ranges":[1]}}"#)], "`msg.range_max` missing"),
        ("angle_min 1e300", false, vec![s(&scan("1e300", "0.2", "0", "10", &beams("2.0")))], "angle_min 1e300"),
        ("angle_increment 1e-300", false, vec![s(&scan("-1.2", "1e-300", "0", "10", &beams("2.0")))], "angle_increment 1e-300"),
        ("angle_increment 0", false, vec![s(&scan("-1.2", "0", "0", "10", &beams("2.0")))], "angle_increment 0.0"),
        ("angle_increment negative", false, vec![s(&scan("1.2", "-0.2", "0", "10", &beams("2.0")))], "angle_increment -0.2"),
        ("angle_increment huge", false, vec![s(&scan("0", "100", "0", "10", &beams("2.0")))], "angle_increment 100.0"),
        ("NaN angle_min", false, vec![s(&scan("NaN", "0.2", "0", "10", &beams("2.0")))], "angle_min NaN"),
        ("null angle_increment", false, vec![s(&scan("-1.2", "null", "0", "10", &beams("2.0")))], "angle_increment NaN"),
        ("more than a turn", false, vec![s(&scan("0", "1.0", "0", "10", &beams("2.0")))], "allowed at most one turn"),
        ("angle as a string", false, vec![s(&scan("\"left\"", "0.2", "0", "10", &beams("2.0")))], "`msg.angle_min` = \"left\": expected a number"),
        ("ranges not an array", false, vec![s(&scan("-1.2", "0.2", "0", "10", "\"far\""))], "`msg.ranges`: expected an array"),
        ("a beam of the wrong type", false, vec![s(&scan("-1.2", "0.2", "0", "10", "[1.0, {}, 1.0]"))], "`msg.ranges[1]`: expected a number"),
        ("one sensor without returns", false, vec![s(&one_sector_null)], "sensor 1 at 0 deg"),
        ("a sensor outside the scan", false, vec![s(&narrow)], "the scan does not cover it"),
        ("scan before odometry", true, vec![s(&good_scan())], "no odometry on /odom"),
        ("scan before a goal", true, vec![s(&odom("0", "0")), s(&good_scan())], "no goal yet"),
        ("odometry 1e308", false, vec![s(&odom("1e308", "0"))], "`msg.pose.pose.position` = (1e308, 0.0)"),
        ("odometry NaN", false, vec![s(&odom("NaN", "0"))], "`msg.pose.pose.position` = (NaN, 0.0)"),
        ("odometry null", false, vec![s(&odom("null", "0"))], "allowed finite coordinates"),
        ("then a scan on the forgotten pose", false, vec![s(&odom("1e308", "0")), s(&good_scan())], "no odometry on /odom"),
        ("odometry without position", false, vec![s(r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"orientation":{"w":1}}}}}"#)], "`msg.pose.pose.position` missing"),
        ("odometry zero quaternion", false, vec![s(&odom("0", "0").replace("\"w\":1", "\"w\":0"))], "non-zero norm"),
        ("odometry as a goal", false, vec![s(&odom("0", "0").replace("/odom", "/goal_pose"))], "`msg.pose.position` missing"),
        ("goal 1e308 then a scan", false, vec![s(&goal("1e308", "0")), s(&good_scan())], "no goal yet"),
        ("goal Infinity", false, vec![s(&goal("Infinity", "0"))], "(inf, 0.0)"),
        ("invalid UTF-8", false, vec![b"{\"op\":\"publish\",\xff\xfe}".to_vec()], "not UTF-8"),
        ("truncated JSON", false, vec![s(&good_scan()[..40])], "bridge message line"),
        ("not an object", false, vec![s("[1, 2, 3]")], "expected a JSON object"),
        ("no op", false, vec![s(r#"{"topic":"/scan"}"#)], "no `op` string"),
        ("publish without topic", false, vec![s(r#"{"op":"publish","msg":{}}"#)], "without a `topic`"),
        ("scan without msg", false, vec![s(r#"{"op":"publish","topic":"/scan"}"#)], "without `msg`"),
        ("a line too long", false, vec![long], "allowed at most"),
    ];
    for (name, cold, lines, want) in &rows {
        let mut b = Bridge::new(config(&[]), None).unwrap();
        if !cold {
            assert_eq!(b.handle(&odom("0", "0")), Ok(None), "{name}");
            assert_eq!(b.handle(&goal("5", "0")), Ok(None), "{name}");
            // The setup drives on a good scan: the row's input is what stops it.
            assert!(b.handle(&good_scan()).unwrap().is_some(), "{name}");
            assert_eq!(b.handle(&odom("0", "0")), Ok(None), "{name}");
        }
        assert_stops(&mut b, name, lines, want);
    }

    // Stale odometry: one odometry message serves STALE_POSE_FRAMES frames, then stops.
    let mut b = Bridge::new(config(&[]), None).unwrap();
    b.handle(&odom("0", "0")).unwrap();
    b.handle(&goal("5", "0")).unwrap();
    for _ in 0..STALE_POSE_FRAMES {
        assert!(b.handle(&good_scan()).unwrap().is_some());
    }
    assert_stops(&mut b, "stale odometry", &[s(&good_scan())], "is stale");
    b.handle(&odom("0", "0")).unwrap();
    assert!(b.handle(&good_scan()).unwrap().is_some());

    // Range topics: one reading per sensor.
    let r3 = ["/s0", "/s1", "/s2"];
    #[rustfmt::skip]
    let range_rows: Vec<(&str, Option<SensorProfile>, Vec<String>, &str)> = vec![
        ("negative Range", None, vec![range("/s0", r#"{"range":-1.0}"#)], "`msg.range` = -1.0: no usable reading"),
        ("Range null", None, vec![range("/s0", r#"{"range":null}"#)], "`msg.range` = NaN"),
        ("Range NaN token", None, vec![range("/s0", r#"{"range":NaN}"#)], "`msg.range` = NaN"),
        ("Range above max_range", None, vec![range("/s0", r#"{"range":5.0,"max_range":4.0}"#)], "outside [0, 4] m"),
        ("Range below min_range", None, vec![range("/s0", r#"{"range":0.01,"min_range":0.05,"max_range":4.0}"#)], "outside [0.05, 4] m"),
        ("min_range > max_range", None, vec![range("/s0", r#"{"range":1.0,"min_range":5,"max_range":4}"#)], "min_range 5.0 / max_range 4.0"),
        ("max_range negative", None, vec![range("/s0", r#"{"range":1.0,"max_range":-4}"#)], "max_range -4.0"),
        ("Range of the wrong type", None, vec![range("/s0", r#"{"range":"near"}"#)], "`msg.range` = \"near\""),
        ("Range missing", None, vec![range("/s0", r#"{"radiation_type":0}"#)], "`msg.range` missing"),
        ("a silent sensor", None, vec![range("/s0", r#"{"range":1.0}"#), range("/s0", r#"{"range":1.0}"#), range("/s0", r#"{"range":1.0}"#)], "no reading from /s1, /s2"),
        ("raw sonar negative", Some(SensorProfile::AMIGOBOT), vec![range("/s0", r#"{"range":-3}"#)], "raw sonar units"),
        ("raw sonar null", Some(SensorProfile::AMIGOBOT), vec![range("/s0", r#"{"range":null}"#)], "raw sonar units"),
        ("complete frame, no odometry", None, vec![range("/s0", r#"{"range":1.0}"#), range("/s1", r#"{"range":1.0}"#), range("/s2", r#"{"range":1.0}"#)], "no odometry"),
    ];
    for (name, profile, lines, want) in &range_rows {
        let mut c = config(&r3);
        c.profile = *profile;
        let mut b = Bridge::new(c, Some(socnav_sim::Vec2::new(5.0, 0.0))).unwrap();
        if !name.contains("no odometry") {
            b.handle(&odom("0", "0")).unwrap();
        }
        let lines: Vec<Vec<u8>> = lines.iter().map(|l| l.as_bytes().to_vec()).collect();
        assert_stops(&mut b, name, &lines, want);
    }
    // Control: three good readings drive.
    let mut b = Bridge::new(config(&r3), Some(socnav_sim::Vec2::new(5.0, 0.0))).unwrap();
    b.handle(&odom("0", "0")).unwrap();
    for t in ["/s0", "/s1"] {
        assert_eq!(b.handle(&range(t, r#"{"range":1.0}"#)), Ok(None));
    }
    let o = b
        .handle(&range("/s2", r#"{"range":Infinity}"#))
        .unwrap()
        .unwrap();
    assert_eq!(o.readings, [1.0, 1.0, 3.0]);
}

#[test]
fn rep_117_values_read_as_documented() {
    let c = config(&[]);
    let mut sc = LaserScan {
        angle_min: -1.2,
        angle_increment: 0.2,
        range_min: 0.1,
        range_max: 10.0,
        ranges: vec![2.0; 13],
    };
    // Sensor 0 (+45 deg) covers beams 8..=10 (0.4, 0.6, 0.8, 1.0 rad: 9..=11 here).
    for (value, want) in [
        (f64::INFINITY, 3.0),     // nothing within range_max: free
        (f64::NEG_INFINITY, 0.0), // too close: touching
        (1.5, 1.5),               // a return
    ] {
        for k in 8..=11 {
            sc.ranges[k] = value;
        }
        let r = scan_readings(&sc, &c, 100.0, 3.0).unwrap();
        assert_eq!(r[0], want, "{value}");
    }
    // NaN, below range_min, above range_max: no usable return, the sensor has none.
    for bad in [f64::NAN, 0.05, 11.0, -1.0] {
        for k in 8..=11 {
            sc.ranges[k] = bad;
        }
        let e = scan_readings(&sc, &c, 100.0, 3.0).unwrap_err();
        assert!(e.contains("sensor 0 at 45 deg"), "{bad}: {e}");
        // ...but one usable beam among them is enough.
        sc.ranges[10] = 2.5;
        assert_eq!(scan_readings(&sc, &c, 100.0, 3.0).unwrap()[0], 2.5);
    }
}

fn map_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps")
}

const HEAD: &str = "name = \"t\"\n[bounds]\nmin = [0.0, 0.0]\nmax = [10.0, 10.0]\n[start]\nmin = [1.0, 1.0]\nmax = [2.0, 2.0]\n[goal]\nmin = [8.0, 8.0]\nmax = [9.0, 9.0]\n";

fn map_err(name: &str, text: &str) -> String {
    let p = tmp_dir().join(format!("{}.toml", name.replace(' ', "_")));
    std::fs::write(&p, text).unwrap();
    match GoalMap::load(&p) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn malformed_maps_are_refused_naming_the_field() {
    let h = |from: &str, to: &str| {
        assert!(HEAD.contains(from), "{from}");
        HEAD.replacen(from, to, 1)
    };
    let lin = |extra: &str| {
        format!(
            "{HEAD}[[dynamic]]\nmotion = \"linear\"\nradius = 0.3\nspeed = [0.1, 0.2]\nmin = [3.0, 3.0]\nmax = [7.0, 7.0]\n{extra}"
        )
    };
    let wp = |extra: &str| format!("{HEAD}[[dynamic]]\nmotion = \"waypoints\"\n{extra}");
    let block = "[[obstacles]]\nvertices = [[0.5, 0.5], [3.0, 0.5], [3.0, 3.0], [0.5, 3.0]]\n";
    let ring = "[[obstacles]]\nvertices = [[7.0, 7.0], [9.9, 7.0], [9.9, 9.9], [7.0, 9.9]]\n";
    let groups = (0..51)
        .map(|_| "[[dynamic]]\nmotion = \"waypoints\"\nradius = 0.1\nspeed = 0.1\nwaypoints = [[3.0, 3.0], [4.0, 3.0]]\n")
        .collect::<String>();
    #[rustfmt::skip]
    let rows: Vec<(&str, String, &str)> = vec![
        ("missing name", HEAD.replace("name = \"t\"\n", ""), "missing field `name`"),
        ("unknown field", format!("{HEAD}colour = 3\n"), "unknown field `colour`"),
        ("wrong type", h("max = [10.0, 10.0]", "max = \"big\""), "invalid type"),
        ("bounds NaN", h("min = [0.0, 0.0]", "min = [nan, 0.0]"), "`bounds`"),
        ("bounds 1e308", h("min = [0.0, 0.0]", "min = [-1e308, -1e308]").replacen("max = [10.0, 10.0]", "max = [1e308, 1e308]", 1), "`bounds`"),
        ("bounds far away", HEAD.replace("0.0, 0.0", "2e6, 2e6").replace("10.0, 10.0", "2000010.0, 2000010.0"), "within +-1000000 m"),
        ("bounds zero area", h("max = [10.0, 10.0]", "max = [10.0, 0.0]"), "`bounds`"),
        ("robot radius negative", format!("{HEAD}[robot]\nradius = -0.2\n"), "`robot.radius` = -0.2"),
        ("robot v_max inf", format!("{HEAD}[robot]\nv_max = inf\n"), "`robot.v_max` = inf"),
        ("robot v_min below -v_max", format!("{HEAD}[robot]\nv_min = -3.0\n"), "`robot.v_min`"),
        ("robot omega_max 0", format!("{HEAD}[robot]\nomega_max = 0.0\n"), "`robot.omega_max`"),
        ("time step 0", format!("{HEAD}[robot]\ntime_step = 0.0\n"), "`robot.time_step` = 0"),
        ("time step 1e-300", format!("{HEAD}[robot]\ntime_step = 1e-300\n"), "`robot.time_step` = 1e-300"),
        ("too many steps", format!("{HEAD}[robot]\ntime_step = 0.01\ntime_limit = 1e5\n"), "at most 1000000 steps"),
        ("time limit NaN", format!("{HEAD}[robot]\ntime_limit = nan\n"), "`robot.time_limit`"),
        ("start heading huge", h("max = [2.0, 2.0]", "max = [2.0, 2.0]\nheading = [-1e300, 0.0]"), "`start.heading`"),
        ("start heading reversed", h("max = [2.0, 2.0]", "max = [2.0, 2.0]\nheading = [1.0, 0.0]"), "`start.heading`"),
        ("start outside bounds", h("max = [2.0, 2.0]", "max = [12.0, 2.0]"), "`start`"),
        ("goal tolerance NaN", h("max = [9.0, 9.0]", "max = [9.0, 9.0]\ntolerance = nan"), "`goal.tolerance` = NaN"),
        ("goal heading 1e308", h("max = [9.0, 9.0]", "max = [9.0, 9.0]\nheading = 1e308"), "`goal.heading` = 1e308"),
        ("goal heading tolerance 0", h("max = [9.0, 9.0]", "max = [9.0, 9.0]\nheading = 0.0\nheading_tolerance = 0.0"), "`goal.heading_tolerance`"),
        ("start inside an obstacle", format!("{HEAD}{block}"), "start region lies inside obstacles"),
        ("goal inside an obstacle", format!("{HEAD}{ring}"), "goal region is unreachable"),
        ("vertex inf", format!("{HEAD}[[obstacles]]\nvertices = [[4.0, 4.0], [inf, 4.0], [5.0, 5.0]]\n"), "`obstacles[0].vertices`"),
        ("two vertices", format!("{HEAD}[[obstacles]]\nvertices = [[4.0, 4.0], [5.0, 4.0]]\n"), "3..=1000 vertices"),
        ("zero-area polygon", format!("{HEAD}[[obstacles]]\nvertices = [[4.0, 4.0], [5.0, 4.0], [6.0, 4.0]]\n"), "area > 0"),
        ("too many groups", format!("{HEAD}{groups}"), "at most 50 groups"),
        ("disc radius negative", lin("").replace("radius = 0.3", "radius = -0.3"), "`dynamic[0].radius` = -0.3"),
        ("disc radius huge", lin("").replace("radius = 0.3", "radius = 1e300"), "`dynamic[0].radius` = 1e300"),
        ("speeds reversed", lin("").replace("[0.1, 0.2]", "[0.5, 0.1]"), "`dynamic[0].speed[1]`"),
        ("speed NaN", lin("").replace("[0.1, 0.2]", "[nan, 0.1]"), "`dynamic[0].speed[0]`"),
        ("count 0", lin("count = 0\n"), "`dynamic[0].count` = 0"),
        ("count 51", lin("count = 51\n"), "`dynamic[0].count` = 51"),
        ("count overflows", lin("count = 99999999999999999999999\n"), "line 17"),
        ("too many discs for the box", lin("count = 50\n").replace("radius = 0.3", "radius = 0.5"), "50 discs of radius 0.5 m cover 39.27 m², more than the 25.00 m² free"),
        ("disc box outside bounds", lin("").replace("max = [7.0, 7.0]", "max = [17.0, 7.0]"), "`dynamic[0] box`"),
        ("disc box inside a block", format!("{}[[obstacles]]\nvertices = [[2.5, 2.5], [7.5, 2.5], [7.5, 7.5], [2.5, 7.5]]\n", lin("")), "room for a disc of radius 0.3 m"),
        ("one waypoint", wp("radius = 0.3\nspeed = 0.5\nwaypoints = [[3.0, 3.0]]\n"), "`dynamic[0].waypoints`"),
        ("waypoint outside", wp("radius = 0.3\nspeed = 0.5\nwaypoints = [[3.0, 3.0], [30.0, 3.0]]\n"), "points inside the bounds"),
        ("waypoint NaN", wp("radius = 0.3\nspeed = 0.5\nwaypoints = [[3.0, 3.0], [nan, 3.0]]\n"), "points inside the bounds"),
        ("waypoint speed 0", wp("radius = 0.3\nspeed = 0.0\nwaypoints = [[3.0, 3.0], [4.0, 3.0]]\n"), "`dynamic[0].speed` = 0"),
        ("unknown motion", lin("").replace("\"linear\"", "\"teleport\""), "unknown variant `teleport`"),
        ("static map missing", format!("static_map = \"nope.yaml\"\n{HEAD}"), "nope.yaml"),
    ];
    for (name, text, want) in &rows {
        let e = map_err(name, text);
        assert!(e.contains(want), "{name}: {e:?} does not name {want:?}");
    }
}

/// Writes `yaml` (as `r.yaml`) and `pgm` (as `r.pgm`) into a fresh folder; the load error.
fn ros_err(name: &str, yaml: &str, pgm: &[u8]) -> String {
    let d = tmp_dir().join(format!("ros-{}", name.replace(' ', "_")));
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("r.yaml"), yaml).unwrap();
    std::fs::write(d.join("r.pgm"), pgm).unwrap();
    std::fs::write(d.join("m.toml"), "name = \"r\"\nstatic_map = \"r.yaml\"\n[start]\nmin = [0.2, 0.2]\nmax = [0.4, 0.4]\n[goal]\nmin = [0.6, 0.6]\nmax = [0.8, 0.8]\n").unwrap();
    match GoalMap::load(&d.join("m.toml")) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn malformed_ros_maps_and_pgm_images_are_refused_naming_the_field() {
    let yaml = "image: r.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    let y = |from: &str, to: &str| {
        assert!(yaml.contains(from), "{from}");
        yaml.replacen(from, to, 1)
    };
    let pgm = b"P5\n10 10\n255\n"
        .iter()
        .copied()
        .chain([254u8; 100])
        .collect::<Vec<u8>>();
    let mut speckle = b"P5\n300 300\n255\n".to_vec();
    speckle.extend((0..90_000).map(|k| {
        if (k / 300 + k % 300) % 2 == 0 {
            0u8
        } else {
            254
        }
    }));
    #[rustfmt::skip]
    let rows: Vec<(&str, String, Vec<u8>, &str)> = vec![
        ("resolution 0", y("resolution: 0.1", "resolution: 0"), pgm.clone(), "`resolution`"),
        ("resolution NaN", y("resolution: 0.1", "resolution: nan"), pgm.clone(), "`resolution`"),
        ("resolution text", y("resolution: 0.1", "resolution: fine"), pgm.clone(), "`resolution` = `fine`"),
        ("resolution missing", y("resolution: 0.1\n", ""), pgm.clone(), "`resolution` = `missing`"),
        ("origin 1e300", y("[0.0, 0.0, 0.0]", "[1e300, 0.0, 0.0]"), pgm.clone(), "`origin`"),
        ("origin short", y("[0.0, 0.0, 0.0]", "[0.0, 0.0]"), pgm.clone(), "`origin`"),
        ("origin rotated", y("[0.0, 0.0, 0.0]", "[0.0, 0.0, 0.5]"), pgm.clone(), "yaw 0"),
        ("negate 2", y("negate: 0", "negate: 2"), pgm.clone(), "`negate`"),
        ("occupied_thresh 1.5", y("occupied_thresh: 0.65", "occupied_thresh: 1.5"), pgm.clone(), "`occupied_thresh`"),
        ("free_thresh -1", y("free_thresh: 0.196", "free_thresh: -1"), pgm.clone(), "`free_thresh`"),
        ("mode raw", format!("{yaml}mode: raw\n"), pgm.clone(), "`mode`"),
        ("image missing", y("image: r.pgm\n", ""), pgm.clone(), "`image`"),
        ("pgm empty", yaml.into(), Vec::new(), "empty file"),
        ("pgm magic", yaml.into(), b"P6\n1 1\n255\n\x00".to_vec(), "magic number `P6`"),
        ("pgm width 0", yaml.into(), b"P5\n0 10\n255\n".to_vec(), "allowed 1..=20000"),
        ("pgm width text", yaml.into(), b"P5\nten 10\n255\n".to_vec(), "`width` = `ten`"),
        ("pgm negative height", yaml.into(), b"P5\n10 -10\n255\n".to_vec(), "`height` = `-10`"),
        ("pgm too many pixels", yaml.into(), b"P2\n20000 20000\n255\n0 0 0\n".to_vec(), "pixels: allowed at most 50000000"),
        ("pgm maxval 0", yaml.into(), b"P5\n1 1\n0\n\x00".to_vec(), "maxval 0"),
        ("pgm maxval 65535", yaml.into(), b"P5\n1 1\n65535\n\x00\x00".to_vec(), "maxval 65535"),
        ("pgm truncated", yaml.into(), b"P5\n10 10\n255\n\x00\x00".to_vec(), "2 pixel bytes"),
        ("pgm P2 value too big", yaml.into(), b"P2\n2 1\n100\n5 200\n".to_vec(), "pixel 1 = 200"),
        ("pgm P2 text value", yaml.into(), b"P2\n2 1\n100\n5 x\n".to_vec(), "pixel 1 = `x`"),
        ("pgm P2 short", yaml.into(), b"P2\n20000 100\n255\n1 2 3\n".to_vec(), "3 pixel values"),
        ("pgm P5 value above maxval", yaml.into(), b"P5\n2 1\n100\n\x05\xff".to_vec(), "pixel 1 = 255"),
        ("speckled image", yaml.into(), speckle, "at most 20000 rectangles"),
    ];
    for (name, yaml, pgm, want) in &rows {
        let t = Instant::now();
        let e = ros_err(name, yaml, pgm);
        assert!(e.contains(want), "{name}: {e:?} does not name {want:?}");
        assert!(t.elapsed() < Duration::from_secs(2), "{name}: slow");
    }
}

#[test]
fn malformed_demonstration_files_are_refused_naming_the_line_and_field() {
    let layout = serde_json::to_string(&SensorLayout::front3()).unwrap();
    let header = format!(
        r#"{{"format":"socnav-demos","version":1,"map":"open","layout":{layout},"distance_scale":14.1,"v_max":1.0,"omega_max":2.0,"source":"expert"}}"#
    );
    let frame = r#"{"episode":0,"step":0,"goal_distance":7.1,"heading_error":0.3,"readings":[3.0,1.0,2.0],"v":0.8,"omega":0.4,"outcome":"running"}"#;
    let hd = |from: &str, to: &str| {
        assert!(header.contains(from), "{from}");
        format!("{}\n{frame}\n", header.replacen(from, to, 1))
    };
    let fr = |from: &str, to: &str| {
        assert!(frame.contains(from), "{from}");
        format!("{header}\n{}\n", frame.replacen(from, to, 1))
    };
    #[rustfmt::skip]
    let rows: Vec<(&str, String, &str)> = vec![
        ("empty", String::new(), "empty file"),
        ("header not JSON", "nope\n".into(), "line 1 (header)"),
        ("wrong format", hd("socnav-demos", "other"), "format/version"),
        ("wrong version", hd("\"version\":1", "\"version\":7"), "format/version"),
        ("layout range negative", hd("\"range\":3.0", "\"range\":-3.0"), "`layout`"),
        ("layout no angles", hd(&layout, r#"{"angles":[],"range":3.0,"goal_cone":0.3}"#), "`layout`"),
        ("distance_scale 0", hd("14.1", "0"), "line 1 (header): distance_scale"),
        ("distance_scale 1e300", hd("14.1", "1e300"), "line 1 (header): distance_scale"),
        ("v_max negative", hd("\"v_max\":1.0", "\"v_max\":-1.0"), "line 1 (header): v_max"),
        ("omega_max 1e300", hd("\"omega_max\":2.0", "\"omega_max\":1e300"), "line 1 (header): omega_max"),
        ("header field of the wrong type", hd("\"v_max\":1.0", "\"v_max\":\"fast\""), "line 1 (header)"),
        ("readings count", fr("[3.0,1.0,2.0]", "[3.0]"), "line 2: readings"),
        ("reading negative", fr("[3.0,1.0,2.0]", "[-3.0,1.0,2.0]"), "line 2: readings[0]"),
        ("reading 1e300", fr("[3.0,1.0,2.0]", "[3.0,1e300,2.0]"), "line 2: readings[1]"),
        ("reading null", fr("[3.0,1.0,2.0]", "[3.0,null,2.0]"), "line 2"),
        ("goal distance negative", fr("7.1", "-7.1"), "line 2: goal_distance"),
        ("goal distance 1e308", fr("7.1", "1e308"), "line 2: goal_distance"),
        ("heading error 1e10", fr("0.3", "1e10"), "line 2: heading_error"),
        ("v beyond v_max", fr("\"v\":0.8", "\"v\":100"), "line 2: v"),
        ("omega beyond omega_max", fr("\"omega\":0.4", "\"omega\":-50"), "line 2: omega"),
        ("executed v beyond v_max", fr("\"outcome\"", "\"executed\":{\"v\":9,\"omega\":0},\"outcome\""), "line 2: executed.v"),
        ("weight negative", fr("\"outcome\"", "\"weight\":-1,\"outcome\""), "line 2: weight"),
        ("weight huge", fr("\"outcome\"", "\"weight\":1e30,\"outcome\""), "line 2: weight"),
        ("unknown outcome", fr("running", "flying"), "line 2"),
        ("negative episode", fr("\"episode\":0", "\"episode\":-1"), "line 2"),
        ("number overflow", fr("7.1", "1e999"), "line 2"),
        ("truncated frame", format!("{header}\n{}\n", &frame[..30]), "line 2"),
        ("invalid UTF-8", format!("{header}\n\u{0}").replace('\u{0}', "\u{FFFD}") + "\n", "line 2"),
    ];
    let d = tmp_dir();
    for (k, (name, text, want)) in rows.iter().enumerate() {
        let p = d.join(format!("demo-{k}.jsonl"));
        std::fs::write(&p, text).unwrap();
        let e = match Demos::load(&p) {
            Ok(_) => panic!("{name}: loaded"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(want), "{name}: {e:?} does not name {want:?}");
    }
    // Raw invalid UTF-8 bytes in a frame line.
    let p = d.join("demo-bytes.jsonl");
    std::fs::write(&p, [header.as_bytes(), b"\n\xff\xfe\n"].concat()).unwrap();
    assert!(Demos::load(&p).is_err());
    // The unchanged file loads.
    std::fs::write(&p, format!("{header}\n{frame}\n")).unwrap();
    assert_eq!(Demos::load(&p).unwrap().frames.len(), 1);
}

/// Hostile floats, as JSON / TOML text.
fn hostile_number() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "0",
        "-0.0",
        "1",
        "-1",
        "0.2",
        "3.0",
        "1e-300",
        "1e300",
        "-1e308",
        "1e308",
        "1e999",
        "NaN",
        "Infinity",
        "-Infinity",
        "null",
        "\"x\"",
        "[]",
        "{}",
        "true",
        "12345678901234567890",
    ])
}

fn slow(t: Instant) -> bool {
    t.elapsed() > Duration::from_secs(1)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_drive_the_bridge_nor_panic(lines in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..200), 1..8)) {
        let mut b = Bridge::new(config(&[]), Some(socnav_sim::Vec2::new(1.0, 0.0))).unwrap();
        b.handle(&odom("0", "0")).unwrap();
        for l in &lines {
            let t = Instant::now();
            let r = b.handle_bytes(l);
            prop_assert!(!slow(t));
            prop_assert!(!matches!(r, BridgeReply::Drive(_)));
        }
    }

    #[test]
    fn random_scans_and_poses_drive_only_on_finite_readings_within_range(
        fields in prop::collection::vec(hostile_number(), 8),
        ranges in prop::collection::vec(hostile_number(), 0..40),
        odometry in prop::collection::vec(hostile_number(), 2),
    ) {
        let mut b = Bridge::new(config(&[]), Some(socnav_sim::Vec2::new(2.0, 1.0))).unwrap();
        let t = Instant::now();
        let _ = b.handle_bytes(odom(odometry[0], odometry[1]).as_bytes());
        let _ = b.handle_bytes(goal(fields[5], fields[6]).as_bytes());
        let line = scan(fields[0], fields[1], fields[2], fields[3], &format!("[{}]", ranges.join(",")));
        let r = b.handle_bytes(line.as_bytes());
        prop_assert!(!slow(t));
        if let BridgeReply::Drive(o) = r {
            prop_assert!(o.goal_distance.is_finite() && o.heading_error.is_finite());
            prop_assert!(o.readings.iter().all(|r| (0.0..=3.0).contains(r)), "{:?}", o.readings);
        }
        // Range messages too.
        let mut b = Bridge::new(config(&["/a", "/b", "/c"]), Some(socnav_sim::Vec2::new(2.0, 1.0))).unwrap();
        let _ = b.handle_bytes(odom(odometry[0], odometry[1]).as_bytes());
        for (t, v) in ["/a", "/b", "/c"].iter().zip(&fields[..3]) {
            let msg = format!(r#"{{"range":{v},"min_range":{},"max_range":{}}}"#, fields[4], fields[7]);
            if let BridgeReply::Drive(o) = b.handle_bytes(range(t, &msg).as_bytes()) {
                prop_assert!(o.readings.iter().all(|r| (0.0..=3.0).contains(r)), "{:?}", o.readings);
            }
        }
    }

    #[test]
    fn random_toml_maps_load_or_fail_without_panic(
        v in prop::collection::vec(prop::sample::select(vec![
            "0.0", "-1.0", "0.3", "2.0", "5.0", "9.0", "10.0", "1e-300", "1e300", "-1e308", "nan", "inf", "-inf", "\"x\"", "[]",
        ]), 16),
        count in prop::sample::select(vec!["0", "1", "3", "50", "51", "-1", "1e3"]),
        motion in prop::sample::select(vec!["linear", "orca", "waypoints", "other"]),
    ) {
        let text = format!(
            "name = \"f\"\n[bounds]\nmin = [{}, {}]\nmax = [{}, {}]\n[robot]\nradius = {}\ntime_step = {}\n[start]\nmin = [{}, {}]\nmax = [2.0, 2.0]\n[goal]\nmin = [8.0, 8.0]\nmax = [9.0, 9.0]\ntolerance = {}\n[[obstacles]]\nvertices = [[4.0, 4.0], [{}, 4.0], [5.0, {}]]\n[[dynamic]]\nmotion = \"{motion}\"\ncount = {count}\nradius = {}\nspeed = [{}, {}]\nmin = [3.0, 3.0]\nmax = [{}, {}]\n",
            v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14], v[15]
        );
        let t = Instant::now();
        if let Ok(file) = toml::from_str::<MapFile>(&text) {
            let _ = GoalMap::from_file(file, "fuzz.toml", &map_dir());
        }
        prop_assert!(t.elapsed() < Duration::from_secs(2), "{text}");
    }

    #[test]
    fn random_bytes_as_pgm_toml_and_demos_fail_without_panic(bytes in prop::collection::vec(any::<u8>(), 0..400), head in prop::sample::select(vec!["P5", "P2", "P5\n3 2\n255\n", "P2\n20000 20000\n255\n", "P5\n1 1\n1\n", ""])) {
        let t = Instant::now();
        let data = [head.as_bytes(), &bytes].concat();
        if let Ok(p) = Pgm::parse(&data, "fuzz.pgm") {
            prop_assert_eq!(p.pixels.len(), p.width * p.height);
            let m = RosMap::from_pgm(&p, 0.1, socnav_sim::Vec2::ZERO, false, 0.65);
            let _ = m.obstacle_polygons_at_most(1000);
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(file) = toml::from_str::<MapFile>(&text) {
            let _ = GoalMap::from_file(file, "fuzz.toml", &map_dir());
        }
        let p = tmp_dir().join(format!("fuzz-{}.jsonl", std::thread::current().name().unwrap_or("t").len()));
        std::fs::write(&p, &data).unwrap();
        let _ = Demos::load(&p);
        prop_assert!(!slow(t));
    }

    #[test]
    fn random_ros_yaml_fails_without_panic(v in prop::collection::vec(hostile_number(), 6), mode in prop::sample::select(vec!["trinary", "scale", "raw", "", "[1]"])) {
        let d = tmp_dir().join("fuzz-ros");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("r.pgm"), b"P2\n2 2\n255\n0 254 254 0\n").unwrap();
        let yaml = format!(
            "image: r.pgm\nresolution: {}\norigin: [{}, {}, {}]\nnegate: {}\noccupied_thresh: {}\nmode: {mode}\n",
            v[0], v[1], v[2], v[3], v[4], v[5]
        );
        std::fs::write(d.join("r.yaml"), &yaml).unwrap();
        let t = Instant::now();
        if let Ok(m) = RosMap::load(&d.join("r.yaml")) {
            prop_assert!(m.resolution.is_finite() && m.origin.is_finite(), "{yaml}");
            let e = m.extent();
            prop_assert!(e.max.is_finite(), "{yaml}");
        }
        prop_assert!(!slow(t));
    }
}
