//! Integration tests of the goal-seeking world: shipped maps, map validation errors, the
//! ROS map import round trip, ray-cast properties, sensors, dynamic obstacles, determinism
//! and the scripted expert; the per-step episode logs in `goal/episode_log.rs`.

use proptest::prelude::*;
use socnav_goal::Aabb;
use socnav_goal::{
    Command, Expert, ExpertParams, GoalError, GoalMap, GoalOutcome, GoalWorld, MotionPrediction,
    Pgm, Pose, RosMap, SensorLayout,
};
use socnav_goal::{point_polygon_edge_dist, ray_box_inside, ray_circle, ray_polygon};
use socnav_sim::Vec2;
use socnav_sim::point_in_polygon;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn maps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps")
}

fn load(name: &str) -> Arc<GoalMap> {
    Arc::new(GoalMap::load(&maps_dir().join(format!("{name}.toml"))).unwrap())
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("socnav-goal-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn map_error(text: &str) -> String {
    let p = tmp("bad.toml");
    std::fs::write(&p, text).unwrap();
    GoalMap::load(&p).unwrap_err().to_string()
}

const HEAD: &str = "name = \"t\"\n[bounds]\nmin = [0.0, 0.0]\nmax = [10.0, 10.0]\n[start]\nmin = [1.0, 1.0]\nmax = [2.0, 2.0]\n[goal]\nmin = [8.0, 8.0]\nmax = [9.0, 9.0]\n";

#[test]
fn every_shipped_map_loads_and_samples_free_episodes() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(maps_dir()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let map = Arc::new(GoalMap::load(&p).unwrap_or_else(|e| panic!("{e}")));
            for seed in 0..20 {
                let w = GoalWorld::new(Arc::clone(&map), seed);
                assert!(
                    !map.grid.is_blocked(map.grid.cell_of(w.pose.position)),
                    "{}: start blocked",
                    map.name
                );
                assert!(w.goal_distance() > 1.0);
            }
            names.push(map.name.clone());
        }
    }
    names.sort();
    assert_eq!(names, ["cluttered", "corner", "corridor", "lab", "open"]);
}

#[test]
fn self_intersecting_polygon_is_rejected_by_index() {
    let e = map_error(&format!(
        "{HEAD}[[obstacles]]\nvertices = [[4.0, 4.0], [6.0, 6.0], [6.0, 4.0], [4.0, 6.0]]\n"
    ));
    assert!(e.contains("obstacles[0] is self-intersecting"), "{e}");
}

#[test]
fn start_region_inside_obstacle_is_rejected() {
    let e = map_error(&format!(
        "{HEAD}[[obstacles]]\nvertices = [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5], [0.5, 2.5]]\n"
    ));
    assert!(e.contains("start region lies inside obstacles"), "{e}");
}

#[test]
fn dynamic_box_without_room_outside_obstacles_is_rejected_by_index() {
    let block = "[[obstacles]]\nvertices = [[4.0, 4.0], [7.0, 4.0], [7.0, 7.0], [4.0, 7.0]]\n";
    let group = |motion: &str, min: &str, max: &str| {
        let extra = if motion == "linear" {
            "speed = [0.1, 0.2]"
        } else {
            "speed = 0.3"
        };
        format!(
            "[[dynamic]]\nmotion = \"{motion}\"\nradius = 0.3\n{extra}\nmin = {min}\nmax = {max}\n"
        )
    };
    // Both boxes lie inside the block: no disc of theirs could ever be placed.
    for motion in ["linear", "orca"] {
        let e = map_error(&format!(
            "{HEAD}{block}{}",
            group(motion, "[5.0, 5.0]", "[6.0, 6.0]")
        ));
        assert!(
            e.contains("dynamic[0] box") && e.contains("room for a disc of radius 0.3 m"),
            "{motion}: {e}"
        );
    }
    // A box that reaches out of the block has room and loads.
    let p = tmp("room.toml");
    std::fs::write(
        &p,
        format!(
            "{HEAD}{block}{}",
            group("linear", "[5.0, 5.0]", "[8.0, 6.0]")
        ),
    )
    .unwrap();
    GoalMap::load(&p).unwrap();
}

#[test]
fn discs_of_a_crowded_box_are_never_placed_inside_an_obstacle() {
    // The box [5, 8] x [5, 6] is two thirds inside the block: its free strip holds four
    // discs of radius 0.3 only where they touch, so some of the four are placed after 200
    // failed draws. (Ten would not fit at all; loading refuses them.)
    let block = "[[obstacles]]\nvertices = [[4.0, 4.0], [7.0, 4.0], [7.0, 7.0], [4.0, 7.0]]\n";
    let group = "[[dynamic]]\nmotion = \"linear\"\ncount = 4\nradius = 0.3\nspeed = [0.0, 0.0]\nmin = [5.0, 5.0]\nmax = [8.0, 6.0]\n";
    let e = map_error(&format!(
        "{HEAD}{block}{}",
        group.replace("count = 4", "count = 10")
    ));
    assert!(
        e.contains("`dynamic[0].count` = 10") && e.contains("2.83 m²"),
        "{e}"
    );
    let p = tmp("crowded.toml");
    std::fs::write(&p, format!("{HEAD}{block}{group}")).unwrap();
    let map = Arc::new(GoalMap::load(&p).unwrap());
    for seed in 0..5 {
        let w = GoalWorld::new(Arc::clone(&map), seed);
        let discs = w.dynamic().discs();
        assert_eq!(discs.len(), 4);
        for d in discs {
            assert!(
                d.position.x - d.radius >= 7.0 - 1e-9,
                "seed {seed}: disc at {:?} overlaps the block",
                d.position
            );
        }
    }
}

#[test]
fn goal_walled_off_is_reported_unreachable() {
    let e = map_error(&format!(
        "{HEAD}[[obstacles]]\nvertices = [[5.0, 0.0], [5.5, 0.0], [5.5, 10.0], [5.0, 10.0]]\n"
    ));
    assert!(e.contains("goal region is unreachable"), "{e}");
}

#[test]
fn out_of_range_field_names_field_and_range() {
    let e = map_error(&HEAD.replace("max = [9.0, 9.0]\n", "max = [9.0, 9.0]\ntolerance = -1.0\n"));
    assert!(
        e.contains("`goal.tolerance` = -1") && e.contains("(0, 5]"),
        "{e}"
    );
    let e = map_error(&format!("{HEAD}[robot]\nspeed = 3.0\n"));
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = map_error(&format!(
        "{HEAD}[[dynamic]]\nmotion = \"linear\"\ncount = 0\nradius = 0.3\nspeed = [0.1, 0.2]\nmin = [3.0, 3.0]\nmax = [4.0, 4.0]\n"
    ));
    assert!(
        e.contains("dynamic[0].count") && e.contains("1..=50"),
        "{e}"
    );
    // A map too large for its occupancy grid is refused before anything is allocated.
    for max in ["[1e9, 1e9]", "[10000.0, 10000.0]"] {
        let e = map_error(&HEAD.replace("max = [10.0, 10.0]", &format!("max = {max}")));
        assert!(
            e.contains("`bounds`") && e.contains("at most 125000 m²"),
            "{max}: {e}"
        );
    }
}

#[test]
fn broken_pgm_behind_yaml_is_reported() {
    let dir = tmp("broken");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("m.yaml"),
        "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    std::fs::write(dir.join("m.pgm"), b"P5\n10 10\n255\n\x00\x00\x00").unwrap();
    let e = RosMap::load(&dir.join("m.yaml")).unwrap_err();
    assert!(matches!(e, GoalError::Pgm { .. }), "{e}");
    std::fs::write(
        dir.join("m.yaml"),
        "image: m.pgm\nresolution: -2\norigin: [0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let e = RosMap::load(&dir.join("m.yaml")).unwrap_err().to_string();
    assert!(e.contains("`resolution`"), "{e}");
}

#[test]
fn ros_map_round_trips_through_pgm_and_yaml() {
    let lab = RosMap::load(&maps_dir().join("ros/lab.yaml")).unwrap();
    let dir = tmp("roundtrip");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("copy.pgm"), lab.to_pgm().to_p5()).unwrap();
    std::fs::write(dir.join("copy.yaml"), lab.to_yaml("copy.pgm")).unwrap();
    let back = RosMap::load(&dir.join("copy.yaml")).unwrap();
    assert_eq!(back, lab);
    assert_eq!(back.obstacle_polygons(), lab.obstacle_polygons());
    let pgm = Pgm::parse(&lab.to_pgm().to_p5(), "x").unwrap();
    assert_eq!(pgm, lab.to_pgm());
}

#[test]
fn ros_lab_golden_geometry_table_and_extent() {
    let lab = RosMap::load(&maps_dir().join("ros/lab.yaml")).unwrap();
    let e = lab.extent();
    assert_eq!((e.max.x, e.max.y), (10.0, 8.0));
    // The table: image rows 30..=45 (from the top), columns 40..=55 -> x 4.0..5.6, y 3.4..5.0.
    let table = [
        Vec2::new(4.0, 3.4),
        Vec2::new(5.6, 3.4),
        Vec2::new(5.6, 5.0),
        Vec2::new(4.0, 5.0),
    ];
    let polys = lab.obstacle_polygons();
    let close = |a: Vec2, b: Vec2| a.distance(b) < 1e-9;
    assert!(
        polys
            .iter()
            .any(|p| p.iter().zip(&table).all(|(a, b)| close(*a, *b))),
        "{polys:?}"
    );
    // A ray from (1, 4.2) along +x hits the table face at x = 4.0.
    let hit = polys
        .iter()
        .filter_map(|p| ray_polygon(Vec2::new(1.0, 4.2), Vec2::new(1.0, 0.0), p))
        .fold(f64::INFINITY, f64::min);
    assert!((hit - 3.0).abs() < 1e-9, "{hit}");
}

#[test]
fn sensor_facing_wall_reads_known_distance_and_clips_at_range() {
    let map = load("corridor");
    let mut w = GoalWorld::new(map, 0);
    w.pose = Pose {
        position: Vec2::new(2.0, 2.0),
        heading: std::f64::consts::FRAC_PI_2,
    };
    w.goal = Vec2::new(13.0, 2.0);
    let layout = SensorLayout {
        angles: vec![0.0, std::f64::consts::PI],
        range: 3.0,
        goal_cone: 0.0,
        sweep: 0.0,
        sweep_rays: 1,
    };
    let o = w.observe(&layout);
    // Walls at y = 4 and y = 0, robot radius 0.2: 1.8 m of free space up and down (the
    // patrolling disc stays at x >= 3).
    assert!((o.readings[0] - 1.8).abs() < 1e-9, "{:?}", o.readings);
    assert!((o.readings[1] - 1.8).abs() < 1e-9, "{:?}", o.readings);
    // Far from everything the reading clips at the range.
    w.pose = Pose {
        position: Vec2::new(1.0, 2.0),
        heading: 0.0,
    };
    w.goal = Vec2::new(1.0, 3.5);
    let far = SensorLayout {
        angles: vec![0.0],
        range: 1.0,
        goal_cone: 0.0,
        sweep: 0.0,
        sweep_rays: 1,
    };
    assert_eq!(w.observe(&far).readings, vec![1.0]);
    assert!((o.heading_error + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn same_seed_gives_same_trajectory_and_different_seeds_differ() {
    let map = load("cluttered");
    let run = |seed| {
        let mut w = GoalWorld::new(Arc::clone(&map), seed);
        let mut trace = Vec::new();
        for k in 0..60 {
            w.step(Command {
                v: 0.6,
                omega: (k as f64 * 0.1).sin(),
            });
            trace.push((
                w.pose.position.x,
                w.pose.position.y,
                w.dynamic()
                    .discs()
                    .iter()
                    .map(|d| d.position.x)
                    .sum::<f64>(),
            ));
        }
        trace
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
}

#[test]
fn dynamic_obstacles_stay_inside_bounds_and_out_of_static_polygons() {
    for name in ["open", "cluttered", "corridor", "corner", "lab"] {
        let map = load(name);
        let mut w = GoalWorld::new(Arc::clone(&map), 11);
        for _ in 0..400 {
            w.step(Command { v: 0.0, omega: 0.5 });
            // Keep stepping even after a collision with the robot: reset the outcome.
            w.outcome = GoalOutcome::Running;
            w.time = 0.0;
            for d in w.dynamic().discs() {
                let b = map.bounds;
                assert!(
                    d.position.x >= b.min.x - 0.35 && d.position.x <= b.max.x + 0.35,
                    "{name}: {:?}",
                    d.position
                );
                for p in &map.polygons {
                    assert!(
                        !point_in_polygon(d.position, p),
                        "{name}: disc centre inside a polygon"
                    );
                }
            }
        }
    }
}

fn expert_successes(
    map: &Arc<GoalMap>,
    params: ExpertParams,
    seeds: std::ops::Range<u64>,
) -> usize {
    let mut expert = Expert::new(map, params);
    let mut reached = 0;
    for seed in seeds {
        let mut w = GoalWorld::new(Arc::clone(map), seed);
        expert.reset(&w);
        while !w.outcome.is_terminal() {
            let c = expert.act(&w);
            w.step(c);
        }
        reached += usize::from(w.outcome == GoalOutcome::Reached);
    }
    reached
}

#[test]
fn expert_reaches_goal_in_at_least_80_percent_on_open_and_cluttered_maps() {
    for name in ["open", "cluttered"] {
        let reached = expert_successes(&load(name), ExpertParams::default(), 0..40);
        // Measured: open 40/40, cluttered 34/40 on these seeds (95 % over 1000 others).
        assert!(reached >= 32, "{name}: expert reached {reached}/40");
    }
}

#[test]
fn predicted_dynamic_obstacles_are_where_the_world_takes_them() {
    // The robot stands still, so "keeps its velocity" is exact and so is the prediction,
    // ORCA walkers and the generator's waypoint draws included.
    let map = load("cluttered");
    let mut w = GoalWorld::new(Arc::clone(&map), 5);
    let twin = w.clone();
    let future = w.predict_dynamic(30);
    assert_eq!(future.len(), 30);
    assert_eq!(future, w.predict_dynamic(30), "predicting changes nothing");
    for (k, expected) in future.iter().enumerate() {
        w.step(Command { v: 0.0, omega: 0.0 });
        if w.outcome.is_terminal() {
            assert!(k > 0, "hit at once: pick another seed");
            break;
        }
        let now: Vec<Vec2> = w.dynamic().discs().iter().map(|d| d.position).collect();
        assert_eq!(&now, expected, "step {}", k + 1);
    }
    let mut t = twin;
    t.step(Command { v: 0.0, omega: 0.0 });
    assert_eq!(
        t.dynamic().discs()[0].position,
        future[0][0],
        "a world that never predicted moves the same"
    );
}

#[test]
fn expert_that_simulates_moving_obstacles_drives_cluttered_better() {
    let map = load("cluttered");
    let constant = expert_successes(&map, ExpertParams::default(), 0..40);
    let simulated = ExpertParams {
        prediction: MotionPrediction::Simulated,
        dynamic_horizon: 1.6,
        ..ExpertParams::default()
    };
    let privileged = expert_successes(&map, simulated, 0..40);
    // Measured on these seeds: 34 and 37 of 40 (1000 others: 94.6 % and 97.6 %).
    assert!(privileged > constant, "{privileged} vs {constant} of 40");
    let bad = ExpertParams {
        dynamic_horizon: 0.0,
        ..simulated
    };
    assert_eq!(bad.validate().unwrap_err().0, "dynamic_horizon");
}

fn box_strategy() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (-5.0..5.0f64, -5.0..5.0f64, 0.5..4.0f64, 0.5..4.0f64)
}

proptest! {
    #[test]
    fn ray_from_inside_box_ends_on_its_boundary((x0, y0, w, h) in box_strategy(), fx in 0.01..0.99f64, fy in 0.01..0.99f64, th in -3.2..3.2f64) {
        let (min, max) = (Vec2::new(x0, y0), Vec2::new(x0 + w, y0 + h));
        let o = Vec2::new(x0 + fx * w, y0 + fy * h);
        let d = Vec2::new(th.cos(), th.sin());
        let t = ray_box_inside(o, d, min, max);
        let p = o + d * t;
        let edge = (p.x - min.x).abs().min((p.x - max.x).abs()).min((p.y - min.y).abs()).min((p.y - max.y).abs());
        prop_assert!(t > 0.0 && edge < 1e-9);
        let grown = Aabb { min: min - Vec2::new(1e-9, 1e-9), max: max + Vec2::new(1e-9, 1e-9) };
        prop_assert!(grown.contains(p));
    }

    #[test]
    fn ray_circle_hit_lies_on_circle_and_is_first_contact(cx in -5.0..5.0f64, cy in -5.0..5.0f64, r in 0.1..2.0f64, th in -3.2..3.2f64) {
        let c = Vec2::new(cx, cy);
        let d = Vec2::new(th.cos(), th.sin());
        if let Some(t) = ray_circle(Vec2::ZERO, d, c, r) {
            if c.norm() > r {
                prop_assert!(((d * t).distance(c) - r).abs() < 1e-7);
                // Just before the hit the ray is still outside.
                prop_assert!((d * (t - 1e-6).max(0.0)).distance(c) >= r - 1e-9);
            }
        } else {
            // A miss: the closest approach is outside the disc or behind the origin.
            let s = c.dot(d);
            prop_assert!(s < 0.0 || (c - d * s).norm() >= r - 1e-9);
        }
    }

    #[test]
    fn ray_polygon_hit_is_on_outline_and_nothing_earlier_is_inside((x0, y0, w, h) in box_strategy(), th in -3.2..3.2f64, skew in -0.5..0.5f64) {
        let poly = vec![Vec2::new(x0, y0), Vec2::new(x0 + w, y0 + skew), Vec2::new(x0 + w, y0 + h), Vec2::new(x0 + 0.3 * w, y0 + h * 0.7)];
        let o = Vec2::new(-8.0, -8.0);
        let d = Vec2::new(th.cos(), th.sin());
        if let Some(t) = ray_polygon(o, d, &poly) {
            prop_assert!(point_polygon_edge_dist(o + d * t, &poly) < 1e-7);
            for k in 0..50 {
                let s = t * k as f64 / 50.0;
                prop_assert!(!point_in_polygon(o + d * (s - 1e-9).max(0.0), &poly) || s > t - 1e-6);
            }
        }
    }

    #[test]
    fn ray_casts_are_translation_invariant(dx in -20.0..20.0f64, dy in -20.0..20.0f64, th in -3.2..3.2f64) {
        let poly = vec![Vec2::new(1.0, -1.0), Vec2::new(3.0, -1.0), Vec2::new(3.0, 2.0), Vec2::new(1.0, 2.0)];
        let shift = Vec2::new(dx, dy);
        let moved: Vec<Vec2> = poly.iter().map(|v| *v + shift).collect();
        let d = Vec2::new(th.cos(), th.sin());
        let a = ray_polygon(Vec2::ZERO, d, &poly);
        let b = ray_polygon(shift, d, &moved);
        prop_assert_eq!(a.is_some(), b.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            prop_assert!((a - b).abs() < 1e-7);
        }
    }
}

/// The bridge fed with a simulated robot's scan and odometry reads what the simulator's
/// own sensors read: exactly for single rays on beam angles, and never farther (it takes
/// the nearest of more beams) for sweeping sensors.
#[test]
fn bridge_readings_from_a_simulated_scan_match_the_simulated_sensors() {
    use socnav_goal::bridge::loopback;
    use socnav_goal::{Bridge, BridgeConfig};
    let deg = std::f64::consts::PI / 180.0;
    let rays = SensorLayout {
        angles: vec![0.0, 30.0 * deg, -90.0 * deg, 150.0 * deg],
        range: 3.0,
        goal_cone: 0.35,
        sweep: 0.0,
        sweep_rays: 1,
    };
    for layout in [
        rays,
        SensorLayout::fan6(),
        SensorLayout::fan12(),
        SensorLayout::ring12(),
    ] {
        for (name, seed) in [("cluttered", 3), ("corridor", 5), ("open", 9)] {
            let map = load(name);
            let mut world = GoalWorld::new(Arc::clone(&map), seed);
            for _ in 0..15 {
                world.step(Command { v: 0.6, omega: 0.3 });
            }
            let config = BridgeConfig {
                layout: layout.clone(),
                scan_topic: "/scan".into(),
                range_topics: Vec::new(),
                odom_topic: "/odom".into(),
                goal_topic: "/goal_pose".into(),
                cmd_topic: "/cmd_vel".into(),
                sensor_offset: map.robot.radius,
                profile: None,
            };
            let mut bridge = Bridge::new(config, None).unwrap();
            bridge
                .handle(&loopback::odometry_line(&world, "/odom"))
                .unwrap();
            bridge
                .handle(&loopback::goal_line(&world, "/goal_pose"))
                .unwrap();
            let got = bridge
                .handle(&loopback::scan_line(&world, "/scan", 360, 20.0))
                .unwrap()
                .unwrap();
            let want = world.observe(&layout);
            assert!((got.goal_distance - want.goal_distance).abs() < 1e-9);
            assert!((got.heading_error - want.heading_error).abs() < 1e-9);
            for (g, w) in got.readings.iter().zip(&want.readings) {
                if layout.sweep == 0.0 {
                    assert!(
                        (g - w).abs() < 1e-6,
                        "{name}: {:?} vs {:?}",
                        got.readings,
                        want.readings
                    );
                } else {
                    assert!(
                        *g <= w + 1e-6,
                        "{name}: {:?} vs {:?}",
                        got.readings,
                        want.readings
                    );
                }
            }
        }
    }
}

#[path = "goal/hostile.rs"]
mod hostile;

#[path = "goal/episode_log.rs"]
mod episode_log;
