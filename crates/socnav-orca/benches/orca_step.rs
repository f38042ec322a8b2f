//! `do_step` time for 5, 20 and 100 agents in a circle-crossing layout.
//!
//! Agents start evenly spaced on a circle (radius 4 m as in CrowdNav, larger for 100
//! agents so they do not overlap) and head for the antipodal point with CrowdNav's ORCA
//! parameters and time step 0.25 s. Before every step the preferred velocities are
//! recomputed with the golden-data rule; every 80 steps (after the crossing) the agents are
//! put back on the circle, so the measurement averages over the whole crossing. The
//! reference measured RVO2 C++ at -O3: 1.3 / 11.8 / 79 µs per step.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use socnav_orca::{AgentParams, AgentState, Simulator, Vector2, preferred_velocity};

const RESET_EVERY: usize = 80;

struct Crossing {
    sim: Simulator,
    starts: Vec<Vector2>,
    goals: Vec<Vector2>,
    step: usize,
}

impl Crossing {
    fn new(n: usize) -> Self {
        let radius = (n as f32 * 0.75 / std::f32::consts::TAU).max(4.0);
        let mut sim = Simulator::new(0.25);
        sim.process_obstacles();
        let mut starts = Vec::with_capacity(n);
        let mut goals = Vec::with_capacity(n);
        for k in 0..n {
            // A small angular offset avoids exactly symmetric head-on pairs.
            let angle = k as f32 * std::f32::consts::TAU / n as f32 + 0.01 * k as f32;
            let p = Vector2::new(radius * angle.cos(), radius * angle.sin());
            starts.push(p);
            goals.push(-p);
            sim.add_agent(AgentState::new(p, AgentParams::CROWDNAV));
        }
        Crossing {
            sim,
            starts,
            goals,
            step: 0,
        }
    }

    fn step(&mut self) {
        if self.step.is_multiple_of(RESET_EVERY) {
            for (k, &p) in self.starts.iter().enumerate() {
                let a = self.sim.agent_mut(k);
                a.position = p;
                a.velocity = Vector2::ZERO;
            }
        }
        for (k, &goal) in self.goals.iter().enumerate() {
            let a = self.sim.agent_mut(k);
            a.pref_velocity = preferred_velocity(a.position, goal);
        }
        self.sim.do_step();
        self.step += 1;
    }
}

fn orca_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("orca_do_step_circle_crossing");
    for n in [5usize, 20, 100] {
        let mut world = Crossing::new(n);
        // Warm up the reusable buffers before measuring.
        for _ in 0..RESET_EVERY {
            world.step();
        }
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                world.step();
                black_box(world.sim.new_velocity(0));
            });
        });
    }
    group.finish();
}

criterion_group!(benches, orca_step);
criterion_main!(benches);
