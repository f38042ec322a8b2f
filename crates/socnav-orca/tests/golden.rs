//! Golden tests against RVO2 (the crate's only integration-test binary).
//!
//! `tests/data/rvo2-reference.json` is a copy of `shared/data/orca/rvo2-reference.json`:
//! outputs of the RVO2 C++ library (through Python-RVO2 at commit c2c46ba) for 198
//! single-step frames (2,676 agent solves) and 14 rollouts of 40 steps, all float32.
//! Every test here compares by `f32::to_bits`: no tolerance.
//!
//! The property tests (random worlds never panic or produce NaN) live in
//! `golden/properties.rs`, a module of this binary.

#[path = "golden/properties.rs"]
mod properties;

use std::sync::OnceLock;

use socnav_orca::fixture::{self, Fixture};
use socnav_orca::{Simulator, Vector2, preferred_velocity};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/rvo2-reference.json"
);

fn golden() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| fixture::load(FIXTURE).expect("golden fixture loads"))
}

fn bits(v: Vector2) -> (u32, u32) {
    (v.x.to_bits(), v.y.to_bits())
}

/// Runs every frame and returns `(case, frame, agent, ours, rvo2)` for each mismatch of the
/// chosen quantity (`velocity` or `position`).
fn frame_mismatches(position: bool) -> Vec<(String, usize, usize, Vector2, Vector2)> {
    let mut out = Vec::new();
    for case in &golden().cases {
        for (f, frame) in case.frames.iter().enumerate() {
            let sim = fixture::step_frame(case, frame);
            let expected = if position {
                &frame.new_positions
            } else {
                &frame.new_velocities
            };
            for (i, &want) in expected.iter().enumerate() {
                let a = sim.agent(i);
                let got = if position { a.position } else { a.velocity };
                if bits(got) != bits(want) {
                    out.push((case.name.clone(), f, i, got, want));
                }
            }
        }
    }
    out
}

#[test]
fn golden_file_has_the_documented_size() {
    let g = golden();
    let frames: usize = g.cases.iter().map(|c| c.frames.len()).sum();
    let solves: usize = g
        .cases
        .iter()
        .flat_map(|c| &c.frames)
        .map(|f| f.agents.len())
        .sum();
    let rollouts: usize = g.cases.iter().map(|c| c.rollouts.len()).sum();
    assert_eq!(
        (g.cases.len(), frames, solves, rollouts),
        (5, 198, 2676, 14)
    );
}

#[test]
fn every_frame_velocity_matches_rvo2_bit_for_bit() {
    let bad = frame_mismatches(false);
    assert!(
        bad.is_empty(),
        "{} velocity mismatches, first: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}

#[test]
fn every_frame_position_matches_rvo2_bit_for_bit() {
    let bad = frame_mismatches(true);
    assert!(
        bad.is_empty(),
        "{} position mismatches, first: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}

#[test]
fn heterogeneous_tie_frames_follow_kdtree_visiting_order() {
    let case = golden()
        .cases
        .iter()
        .find(|c| c.name == "heterogeneous_12")
        .expect("case heterogeneous_12");
    let ties = &case.frames[case.frames.len() - 6..];
    for (k, frame) in ties.iter().enumerate() {
        let note = frame.note.as_deref().unwrap_or("");
        assert!(note.contains("identical distance"), "frame {k}: {note}");
        assert_eq!(frame.agents.len(), 8, "a single kd-tree leaf");
        let sim = fixture::step_frame(case, frame);
        // A fresh simulator visits the leaf in agent index order.
        assert_eq!(sim.kdtree_order(), &[0, 1, 2, 3, 4, 5, 6, 7]);
        for (i, &want) in frame.new_velocities.iter().enumerate() {
            assert_eq!(
                bits(sim.agent(i).velocity),
                bits(want),
                "tie frame {k}, agent {i}: {note}"
            );
        }
    }
}

#[test]
fn rollouts_match_rvo2_for_40_steps() {
    for case in &golden().cases {
        for rollout in &case.rollouts {
            assert_eq!(rollout.steps, 40);
            let mut sim = case.simulator().unwrap();
            for a in &rollout.initial_agents {
                sim.add_agent(a.state());
            }
            for (step, positions) in rollout.positions.iter().enumerate() {
                for (i, &goal) in rollout.goals.iter().enumerate() {
                    let pref = preferred_velocity(sim.agent(i).position, goal);
                    sim.agent_mut(i).pref_velocity = pref;
                }
                sim.do_step();
                for (i, &want) in positions.iter().enumerate() {
                    assert_eq!(
                        bits(sim.agent(i).position),
                        bits(want),
                        "{} / {}: step {step}, agent {i}",
                        case.name,
                        rollout.name
                    );
                }
            }
        }
    }
}

#[test]
fn rollout_pref_velocities_follow_the_float32_rule() {
    for case in &golden().cases {
        for rollout in &case.rollouts {
            let mut sim = case.simulator().unwrap();
            for a in &rollout.initial_agents {
                sim.add_agent(a.state());
            }
            for (step, prefs) in rollout.pref_velocities.iter().enumerate() {
                for (i, &stored) in prefs.iter().enumerate() {
                    let pref = preferred_velocity(sim.agent(i).position, rollout.goals[i]);
                    assert_eq!(
                        bits(pref),
                        bits(stored),
                        "{}: step {step}, agent {i}",
                        rollout.name
                    );
                    sim.agent_mut(i).pref_velocity = stored;
                }
                sim.do_step();
            }
        }
    }
}

#[test]
fn obstacle_tree_splits_edges_like_rvo2() {
    for case in &golden().cases {
        let sim = case.simulator().unwrap();
        assert_eq!(
            sim.obstacle_vertex_count(),
            case.obstacle_vertices_after_processing,
            "{}",
            case.name
        );
    }
    let polygons = golden()
        .cases
        .iter()
        .find(|c| c.name == "static_polygons_10")
        .expect("case static_polygons_10");
    let input: usize = polygons.obstacles.iter().map(Vec::len).sum();
    assert_eq!(
        (input, polygons.obstacle_vertices_after_processing),
        (11, 13)
    );
}

#[test]
fn fixture_replay_reports_bit_exact_agreement() {
    let report = fixture::replay(golden());
    let t = &report.total;
    assert_eq!(
        (t.frames, t.agent_solves, t.rollouts, t.rollout_steps),
        (198, 2676, 14, 560)
    );
    assert!(report.is_bit_exact(), "{t:?}");
    assert_eq!(t.max_velocity_error, 0.0);
    assert_eq!(t.max_rollout_position_error, 0.0);
}

#[test]
fn one_agent_solve_equals_the_full_step() {
    // `compute_new_velocity(0)` (the ORCA-robot use) gives agent 0's RVO2 velocity.
    for case in &golden().cases {
        for frame in &case.frames {
            let mut sim: Simulator = case.simulator().unwrap();
            for a in &frame.agents {
                sim.add_agent(a.state());
            }
            let v = sim.compute_new_velocity(0);
            assert_eq!(bits(v), bits(frame.new_velocities[0]), "{}", case.name);
        }
    }
}

#[test]
fn rvo2_overspeed_from_float32_cancellation_is_reproduced() {
    // RVO2 does not keep every new velocity inside the max-speed disc: linear program 3
    // can intersect nearly parallel lines far away, where the float32 discriminant of
    // linear program 1 cancels. Frame 20 of dense_square_20_overlaps, agent 4, is 0.105 %
    // faster than max_speed in RVO2's own output, and this crate reproduces it exactly.
    let case = golden()
        .cases
        .iter()
        .find(|c| c.name == "dense_square_20_overlaps")
        .expect("case dense_square_20_overlaps");
    let frame = &case.frames[20];
    let max_speed = frame.agents[4].max_speed;
    let rvo2 = frame.new_velocities[4];
    assert!(rvo2.abs() > max_speed * 1.001, "{rvo2:?}");
    let sim = fixture::step_frame(case, frame);
    assert_eq!(bits(sim.agent(4).velocity), bits(rvo2));

    // The opt-in clamp rescales it onto the disc (and so departs from RVO2 there).
    let mut clamped = case.simulator().unwrap();
    clamped.set_speed_clamp(true);
    for a in &frame.agents {
        clamped.add_agent(a.state());
    }
    let v = clamped.compute_new_velocity(4);
    assert!(v.abs() <= max_speed * (1.0 + 1e-6), "{v:?}");
}

/// A fixture that would pass vacuously or compare nonsense is refused at load (issue 23):
/// no case, no frame or rollout, a time step <= 0, a negative radius or horizon.
#[test]
fn fixtures_with_nothing_to_compare_or_impossible_parameters_are_refused_by_name() {
    let text = std::fs::read_to_string(FIXTURE).unwrap();
    let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = golden.clone();
        f(&mut v);
        fixture::parse(&v.to_string())
            .expect_err("refused")
            .to_string()
    };
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let rows: [(&str, Edit, &str); 6] = [
        (
            "no cases",
            Box::new(|v| v["cases"] = serde_json::json!([])),
            "`cases` is empty",
        ),
        (
            "no frames or rollouts",
            Box::new(|v| {
                for c in v["cases"].as_array_mut().unwrap() {
                    c["frames"] = serde_json::json!([]);
                    c["rollouts"] = serde_json::json!([]);
                }
            }),
            "no case has a frame or a rollout",
        ),
        (
            "time step 0",
            Box::new(|v| v["cases"][0]["time_step"] = 0.0.into()),
            "`time_step` is 0",
        ),
        (
            "negative time step",
            Box::new(|v| v["cases"][1]["time_step"] = (-0.25).into()),
            "`time_step` is -0.25",
        ),
        (
            "negative radius",
            Box::new(|v| v["cases"][0]["frames"][0]["agents"][0]["radius"] = (-1.0).into()),
            "frame 0 agent 0: `radius` is -1",
        ),
        (
            "zero time horizon",
            Box::new(|v| v["cases"][0]["frames"][0]["agents"][0]["time_horizon"] = 0.0.into()),
            "`time_horizon` is 0",
        ),
    ];
    for (what, f, expected) in rows {
        let err = edit(&*f);
        assert!(err.contains(expected), "{what}: {err}");
    }
}
