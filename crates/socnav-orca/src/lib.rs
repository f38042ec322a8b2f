//! Pure-Rust ORCA (optimal reciprocal collision avoidance) that reproduces the RVO2 C++
//! library (van den Berg, Guy, Lin, Manocha, "Reciprocal n-body collision avoidance")
//! **bit for bit** in float32.
//!
//! The crate follows RVO2's behaviour and operation order exactly: float32 everywhere, no
//! fused multiply-add, vector/scalar division through a rounded reciprocal, the agent
//! kd-tree's in-place permutation carried across steps, the obstacle kd-tree with edge
//! splitting, ORCA lines with responsibility 0.5, and linear programs 1/2/3 in line order.
//! The golden test (`tests/golden.rs`) checks every output of the RVO2 reference data by
//! `f32::to_bits`.
//!
//! Module map:
//! - [`vector`]: [`Vector2`] and RVO2's scalar helpers;
//! - `params`: [`AgentParams`], [`AgentState`];
//! - `obstacle_vertex`, `obstacle`, `obstacle_tree`: one vertex of a polygon ring, the polygons and the obstacle kd-tree;
//! - `kdtree`: the agent kd-tree; `neighbors`: sorted neighbour lists;
//! - `lines`: ORCA half-planes ([`Line`]); `linear_program`: LP 1/2/3;
//! - `simulator`: [`Simulator`], RVO2's `RVOSimulator`;
//! - `pref`: [`preferred_velocity`], the CrowdNav / golden-data goal-seeking rule;
//! - `fixture` (feature `fixture`): loading and replaying golden-data files.
//!
//! ```
//! use socnav_orca::{AgentParams, AgentState, Simulator, Vector2};
//!
//! let mut sim = Simulator::new(0.25);
//! sim.process_obstacles();
//! let mut a = AgentState::new(Vector2::new(0.0, -4.0), AgentParams::CROWDNAV);
//! a.pref_velocity = Vector2::new(0.0, 1.0);
//! sim.add_agent(a);
//! sim.do_step();
//! assert_eq!(sim.agent(0).position, Vector2::new(0.0, -3.75));
//! ```

mod error;
mod kdtree;
mod linear_program;
mod lines;
mod neighbors;
mod obstacle;
mod obstacle_tree;
mod obstacle_vertex;
mod params;
mod pref;
mod simulator;
pub mod vector;

#[cfg(feature = "fixture")]
pub mod fixture;

pub use error::OrcaError;
pub use lines::Line;
pub use params::{AgentParams, AgentState, validate_time_step};
pub use pref::preferred_velocity;
pub use simulator::Simulator;
pub use vector::{Vector2, det};
