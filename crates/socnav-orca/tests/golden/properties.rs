//! Property tests: random valid worlds never panic and never produce NaN or infinite
//! velocities/positions; with the speed clamp on, no speed exceeds `max_speed` by more than
//! rounding.
//!
//! Without the clamp (exact RVO2 semantics) the speed bound does **not** hold: RVO2's
//! float32 linear program 3 can exceed `max_speed` (0.1 % in the golden data, several times
//! in near-degenerate worlds), so that mode is checked for finiteness only; the golden test
//! `rvo2_overspeed_from_float32_cancellation_is_reproduced` pins the RVO2 behaviour.
//!
//! The worlds deliberately include the degenerate inputs RVO2 users hit: coincident agents
//! (identical positions, often with identical velocities), zero velocity and zero preferred
//! velocity, 0, 1 and up to 50 agents, `max_neighbors` 0, zero radius or speed, and agents
//! inside obstacles, exactly on an obstacle vertex or on an edge.

use proptest::prelude::*;
use socnav_orca::{AgentParams, AgentState, Simulator, Vector2};

/// Obstacle layouts (counter-clockwise, non-overlapping): none, a box, a box + triangle,
/// a non-convex L, a 2-vertex segment.
fn layout(kind: usize) -> Vec<Vec<Vector2>> {
    let v = Vector2::new;
    let rect = vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)];
    let tri = vec![v(2.0, 2.0), v(4.0, 2.5), v(2.5, 4.0)];
    let ell = vec![
        v(-4.0, -4.0),
        v(-1.5, -4.0),
        v(-1.5, -3.0),
        v(-3.0, -3.0),
        v(-3.0, -1.5),
        v(-4.0, -1.5),
    ];
    let seg = vec![v(1.5, -3.0), v(4.0, -1.5)];
    match kind {
        0 => vec![],
        1 => vec![rect],
        2 => vec![rect, tri],
        3 => vec![ell, seg],
        _ => vec![rect, tri, ell, seg],
    }
}

fn coord() -> impl Strategy<Value = f32> {
    prop_oneof![4 => -5.0f32..5.0, 1 => Just(0.0f32), 1 => Just(1.0f32), 1 => Just(-1.0f32)]
}

fn vel() -> impl Strategy<Value = Vector2> {
    prop_oneof![
        2 => (-3.0f32..3.0, -3.0f32..3.0).prop_map(|(x, y)| Vector2::new(x, y)),
        1 => Just(Vector2::ZERO),
    ]
}

prop_compose! {
    fn params()(
        neighbor_dist in prop_oneof![Just(0.0f32), 0.0f32..12.0],
        max_neighbors in prop_oneof![Just(0usize), 0usize..12],
        time_horizon in 0.05f32..10.0,
        time_horizon_obst in 0.05f32..10.0,
        radius in prop_oneof![Just(0.0f32), 0.0f32..0.6],
        max_speed in prop_oneof![Just(0.0f32), 0.0f32..2.0],
    ) -> AgentParams {
        AgentParams { neighbor_dist, max_neighbors, time_horizon, time_horizon_obst, radius, max_speed }
    }
}

prop_compose! {
    fn agent()(x in coord(), y in coord(), velocity in vel(), pref in vel(), params in params())
        -> AgentState {
        AgentState { position: Vector2::new(x, y), velocity, pref_velocity: pref, params }
    }
}

/// A world: agents (with some forced coincident), an obstacle layout, special placements.
#[derive(Debug, Clone)]
struct World {
    time_step: f32,
    obstacles: usize,
    agents: Vec<AgentState>,
}

fn world() -> impl Strategy<Value = World> {
    let count = prop_oneof![Just(0usize), Just(1usize), 2usize..50];
    (
        count,
        0.05f32..0.5,
        0usize..5,
        proptest::collection::vec(
            (
                any::<prop::sample::Index>(),
                any::<prop::sample::Index>(),
                any::<bool>(),
            ),
            0..6,
        ),
        0usize..5,
    )
        .prop_flat_map(|(n, time_step, obstacles, copies, special)| {
            proptest::collection::vec(agent(), n).prop_map(move |mut agents| {
                let n = agents.len();
                if n > 1 {
                    for (a, b, same_velocity) in &copies {
                        let (a, b) = (a.index(n), b.index(n));
                        agents[b].position = agents[a].position;
                        if *same_velocity {
                            agents[b].velocity = agents[a].velocity;
                        }
                    }
                }
                if let Some(first) = agents.first_mut() {
                    first.position = match special {
                        1 => Vector2::new(0.0, 0.0),   // centre of the box
                        2 => Vector2::new(1.0, 1.0),   // a box vertex
                        3 => Vector2::new(0.0, -1.0),  // middle of a box edge
                        4 => Vector2::new(-3.0, -3.0), // the L's reflex vertex
                        _ => first.position,
                    };
                }
                World {
                    time_step,
                    obstacles,
                    agents: agents.clone(),
                }
            })
        })
}

fn build(world: &World, speed_clamp: bool) -> Simulator {
    let mut sim = Simulator::new(world.time_step);
    sim.set_speed_clamp(speed_clamp);
    for polygon in layout(world.obstacles) {
        sim.add_obstacle(&polygon).expect("valid layout");
    }
    sim.process_obstacles();
    for a in &world.agents {
        a.params.validate().expect("generated params are valid");
        sim.add_agent(*a);
    }
    sim
}

/// Every new velocity and position is finite; with `speed_bound`, no speed exceeds
/// `max_speed` by more than a relative 1e-6 (the rounding of the rescaling).
fn check(sim: &Simulator, speed_bound: bool) -> Result<(), TestCaseError> {
    for (i, a) in sim.agents().iter().enumerate() {
        let v = sim.new_velocity(i);
        prop_assert!(v.is_finite(), "agent {i}: new velocity {v:?}");
        prop_assert!(
            a.position.is_finite(),
            "agent {i}: position {:?}",
            a.position
        );
        if speed_bound {
            let limit = a.params.max_speed * (1.0 + 1e-6);
            prop_assert!(
                v.abs() <= limit,
                "agent {i}: speed {} > max {}",
                v.abs(),
                a.params.max_speed
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn random_worlds_never_panic_or_produce_nan(world in world()) {
        let mut sim = build(&world, false);
        for _ in 0..5 {
            sim.do_step();
            check(&sim, false)?;
        }
    }

    #[test]
    fn with_speed_clamp_no_speed_exceeds_max_speed(world in world()) {
        let mut sim = build(&world, true);
        for _ in 0..5 {
            sim.do_step();
            check(&sim, true)?;
        }
    }

    #[test]
    fn single_agent_solve_matches_full_solve(world in world()) {
        let mut sim = build(&world, false);
        sim.do_step();
        let mut full = sim.clone();
        full.compute_new_velocities();
        for i in 0..sim.num_agents() {
            let v = sim.compute_new_velocity(i);
            prop_assert!(v.bits_eq(full.new_velocity(i)), "agent {i}: {v:?} vs {:?}", full.new_velocity(i));
        }
    }
}

#[test]
fn coincident_agents_with_equal_velocities_stay_finite() {
    // Relative position and relative velocity both zero: RVO2's collision branch divides
    // 0 by 0, and the resulting NaN half-plane is ignored by the linear programs.
    let mut sim = Simulator::new(0.25);
    sim.process_obstacles();
    for _ in 0..3 {
        let mut a = AgentState::new(Vector2::new(1.0, 2.0), AgentParams::CROWDNAV);
        a.pref_velocity = Vector2::new(0.5, 0.0);
        sim.add_agent(a);
    }
    for _ in 0..10 {
        sim.do_step();
        check(&sim, false).unwrap();
    }
}

#[test]
fn fifty_agents_in_a_crowd_stay_finite() {
    let mut sim = Simulator::new(0.25);
    sim.process_obstacles();
    for k in 0..50 {
        let angle = k as f32 * (std::f32::consts::TAU / 50.0);
        let p = Vector2::new(3.0 * angle.cos(), 3.0 * angle.sin());
        let mut a = AgentState::new(p, AgentParams::CROWDNAV);
        a.pref_velocity = -p * (1.0 / 3.0);
        sim.add_agent(a);
    }
    for _ in 0..40 {
        sim.do_step();
        check(&sim, false).unwrap();
    }
}
