//! `Simulator`: RVO2's `RVOSimulator` (agents, obstacles, kd-trees, `doStep`).
//!
//! One step is: rebuild the agent kd-tree from the current positions; for every agent in
//! index order, find its obstacle neighbours and then its agent neighbours, build the ORCA
//! lines (obstacle lines first) and solve the linear programs, reading only the pre-step
//! state; then, for every agent, `velocity = new velocity` and
//! `position += velocity * time_step`.
//!
//! All buffers of the hot path (neighbour lists, ORCA lines, the LP3 projection buffer, the
//! kd-tree arrays) live in the simulator and are reused, so a step does not allocate once
//! the buffers have grown to their working size.
//!
//! **Agent permutation.** The kd-tree's agent permutation persists across steps of one
//! simulator (RVO2 behaviour); a fresh simulator starts in agent index order. Agents added
//! after a step are appended to the permutation (as RVO2 appends them to its kd-tree array),
//! and [`Simulator::clear_agents`] resets it, so agents added afterwards start again in
//! index order, as in a fresh simulator.

use crate::error::OrcaError;
use crate::kdtree::AgentTree;
use crate::linear_program::{linear_program2, linear_program3};
use crate::lines::{Line, add_agent_lines, add_obstacle_lines};
use crate::neighbors::NeighborList;
use crate::obstacle::ObstacleSet;
use crate::params::{AgentState, validate_time_step};
use crate::vector::{Vector2, sqr};

/// Reusable per-solve buffers.
#[derive(Clone, Debug, Default)]
struct Scratch {
    obstacle_neighbors: NeighborList,
    agent_neighbors: NeighborList,
    lines: Vec<Line>,
    proj_lines: Vec<Line>,
}

/// An ORCA simulator with RVO2's exact float32 semantics.
#[derive(Clone, Debug)]
pub struct Simulator {
    time_step: f32,
    global_time: f32,
    agents: Vec<AgentState>,
    new_velocities: Vec<Vector2>,
    obstacles: ObstacleSet,
    tree: AgentTree,
    scratch: Scratch,
    speed_clamp: bool,
}

impl Simulator {
    /// A simulator without agents or obstacles, stepping `time_step` seconds per
    /// [`do_step`](Self::do_step). The time step is not checked; see
    /// [`try_new`](Self::try_new).
    pub fn new(time_step: f32) -> Self {
        Simulator {
            time_step,
            global_time: 0.0,
            agents: Vec::new(),
            new_velocities: Vec::new(),
            obstacles: ObstacleSet::default(),
            tree: AgentTree::default(),
            scratch: Scratch::default(),
            speed_clamp: false,
        }
    }

    /// Like [`new`](Self::new), but rejects a time step that is not finite and `> 0`.
    pub fn try_new(time_step: f32) -> Result<Self, OrcaError> {
        validate_time_step(time_step)?;
        Ok(Self::new(time_step))
    }

    /// Seconds per step.
    pub fn time_step(&self) -> f32 {
        self.time_step
    }

    /// Simulated time: the sum of `time_step` over every `do_step` (float32, as RVO2).
    pub fn global_time(&self) -> f32 {
        self.global_time
    }

    /// Turns the speed clamp on or off (off by default).
    ///
    /// RVO2 does not guarantee `|new velocity| <= max_speed`: its float32 3-D fallback
    /// (linear program 3) intersects nearly parallel lines far from the origin, and the
    /// 1-D program's discriminant `dot² + r² − |p|²` then cancels catastrophically. The
    /// golden data holds RVO2 outputs 0.1 % above `max_speed`; near-degenerate random
    /// worlds give several times `max_speed`, and `max_speed = 0` gives ~1e-4 m/s. With the
    /// clamp on, any result longer than `max_speed` is rescaled onto the speed disc
    /// (`normalize(v) * max_speed`, or zero when `max_speed` is 0). That departs from RVO2
    /// in exactly those solves, so keep it off when comparing with RVO2 or CrowdNav.
    pub fn set_speed_clamp(&mut self, on: bool) {
        self.speed_clamp = on;
    }

    /// Whether the speed clamp is on (see [`set_speed_clamp`](Self::set_speed_clamp)).
    pub fn speed_clamp(&self) -> bool {
        self.speed_clamp
    }

    /// Adds a polygon obstacle: vertices in counter-clockwise order, the last one joined to
    /// the first; exactly 2 vertices make a line-segment obstacle (as in RVO2).
    ///
    /// Returns the index of the polygon's first vertex in the obstacle vertex array (RVO2's
    /// `addObstacle` return value). Errors: fewer than 2 vertices, a non-finite vertex,
    /// two equal consecutive vertices, a clockwise or zero-area polygon, or a call after
    /// [`process_obstacles`](Self::process_obstacles).
    pub fn add_obstacle(&mut self, vertices: &[Vector2]) -> Result<usize, OrcaError> {
        self.obstacles.add_polygon(vertices)
    }

    /// Builds the obstacle kd-tree; this may split edges (adding vertices). Call it once
    /// after adding every obstacle; it is fine without obstacles, and later calls do
    /// nothing. Obstacles are ignored by the solver until this has been called (as RVO2).
    pub fn process_obstacles(&mut self) {
        self.obstacles.process();
    }

    /// Whether [`process_obstacles`](Self::process_obstacles) has been called.
    pub fn obstacles_processed(&self) -> bool {
        self.obstacles.is_processed()
    }

    /// Number of obstacle vertices, including those added by edge splitting during
    /// [`process_obstacles`](Self::process_obstacles) (RVO2's `getNumObstacleVertices`).
    pub fn obstacle_vertex_count(&self) -> usize {
        self.obstacles.vertices.len()
    }

    /// Position of obstacle vertex `index` (after processing, split vertices included).
    ///
    /// # Panics
    /// If `index >= obstacle_vertex_count()`.
    pub fn obstacle_vertex(&self, index: usize) -> Vector2 {
        self.obstacles.vertices[index].point
    }

    /// Adds an agent and returns its index. Parameters are not validated here (use
    /// [`AgentParams::validate`](crate::AgentParams::validate) first): like RVO2, the
    /// solver then computes with whatever it is given.
    pub fn add_agent(&mut self, state: AgentState) -> usize {
        self.agents.push(state);
        self.new_velocities.push(Vector2::ZERO);
        self.agents.len() - 1
    }

    /// Number of agents.
    pub fn num_agents(&self) -> usize {
        self.agents.len()
    }

    /// Removes every agent and resets the kd-tree permutation (obstacles stay).
    pub fn clear_agents(&mut self) {
        self.agents.clear();
        self.new_velocities.clear();
        self.tree.reset();
    }

    /// The state of agent `index`.
    ///
    /// # Panics
    /// If `index >= num_agents()`.
    pub fn agent(&self, index: usize) -> &AgentState {
        &self.agents[index]
    }

    /// Mutable state of agent `index` (position, velocity, preferred velocity, params).
    ///
    /// # Panics
    /// If `index >= num_agents()`.
    pub fn agent_mut(&mut self, index: usize) -> &mut AgentState {
        &mut self.agents[index]
    }

    /// Every agent's state, in index order.
    pub fn agents(&self) -> &[AgentState] {
        &self.agents
    }

    /// Rebuilds the agent kd-tree and solves every agent; read the results with
    /// [`new_velocity`](Self::new_velocity). No agent state changes.
    pub fn compute_new_velocities(&mut self) {
        self.tree.build(&self.agents);
        for i in 0..self.agents.len() {
            self.new_velocities[i] = self.solve(i);
        }
    }

    /// Rebuilds the agent kd-tree and solves agent `index` only; returns its new velocity
    /// (also available through [`new_velocity`](Self::new_velocity)). The result equals
    /// what [`compute_new_velocities`](Self::compute_new_velocities) would give that agent.
    ///
    /// # Panics
    /// If `index >= num_agents()`.
    pub fn compute_new_velocity(&mut self, index: usize) -> Vector2 {
        assert!(
            index < self.agents.len(),
            "agent index {index} out of range (simulator has {} agents)",
            self.agents.len()
        );
        self.tree.build(&self.agents);
        let v = self.solve(index);
        self.new_velocities[index] = v;
        v
    }

    /// The last velocity computed for agent `index` (zero before any computation).
    ///
    /// # Panics
    /// If `index >= num_agents()`.
    pub fn new_velocity(&self, index: usize) -> Vector2 {
        self.new_velocities[index]
    }

    /// RVO2's `doStep`: [`compute_new_velocities`](Self::compute_new_velocities), then
    /// every agent takes `velocity = new velocity`, `position += velocity * time_step`.
    pub fn do_step(&mut self) {
        self.compute_new_velocities();
        let dt = self.time_step;
        for (agent, &v) in self.agents.iter_mut().zip(&self.new_velocities) {
            agent.velocity = v;
            agent.position += v * dt;
        }
        self.global_time += dt;
    }

    /// Agent indices in the kd-tree's current order (the permutation that decides the
    /// visiting order of equal-distance neighbours); empty before the first computation.
    pub fn kdtree_order(&self) -> &[usize] {
        self.tree.order()
    }

    /// Neighbour search, ORCA lines and linear programs for agent `i` (tree already built).
    fn solve(&mut self, i: usize) -> Vector2 {
        let agent = &self.agents[i];
        let p = agent.params;
        let s = &mut self.scratch;

        s.obstacle_neighbors.clear();
        let range_sq = sqr(p.time_horizon_obst * p.max_speed + p.radius);
        self.obstacles
            .query(agent.position, range_sq, &mut s.obstacle_neighbors);

        s.agent_neighbors.clear();
        if p.max_neighbors > 0 {
            let mut range_sq = sqr(p.neighbor_dist);
            self.tree.query(
                i,
                agent.position,
                p.max_neighbors,
                &mut range_sq,
                &mut s.agent_neighbors,
            );
        }

        s.lines.clear();
        add_obstacle_lines(
            agent,
            &self.obstacles.vertices,
            &s.obstacle_neighbors,
            &mut s.lines,
        );
        let num_obst_lines = s.lines.len();
        add_agent_lines(
            agent,
            &self.agents,
            &s.agent_neighbors,
            self.time_step,
            &mut s.lines,
        );

        let mut result = Vector2::ZERO;
        let line_fail = linear_program2(
            &s.lines,
            p.max_speed,
            agent.pref_velocity,
            false,
            &mut result,
        );
        if line_fail < s.lines.len() {
            linear_program3(
                &s.lines,
                num_obst_lines,
                line_fail,
                p.max_speed,
                &mut result,
                &mut s.proj_lines,
            );
        }
        if self.speed_clamp && result.abs_sq() > sqr(p.max_speed) {
            result = if p.max_speed > 0.0 {
                result.normalize() * p.max_speed
            } else {
                Vector2::ZERO
            };
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::AgentParams;

    fn agent(x: f32, y: f32, px: f32, py: f32) -> AgentState {
        let mut a = AgentState::new(Vector2::new(x, y), AgentParams::CROWDNAV);
        a.pref_velocity = Vector2::new(px, py);
        a
    }

    #[test]
    fn lone_agent_moves_at_its_preferred_velocity() {
        let mut sim = Simulator::new(0.25);
        sim.process_obstacles();
        sim.add_agent(agent(0.0, 0.0, 0.5, 0.0));
        sim.do_step();
        assert_eq!(sim.agent(0).velocity, Vector2::new(0.5, 0.0));
        assert_eq!(sim.agent(0).position, Vector2::new(0.125, 0.0));
        assert_eq!(sim.global_time(), 0.25);
    }

    #[test]
    fn nearly_head_on_agents_pass_without_touching() {
        // Exactly symmetric head-on agents deadlock in ORCA; a small offset breaks it.
        let mut sim = Simulator::new(0.25);
        sim.add_agent(agent(-2.0, 0.05, 1.0, 0.0));
        sim.add_agent(agent(2.0, -0.05, -1.0, 0.0));
        for _ in 0..40 {
            sim.do_step();
            let d = (sim.agent(0).position - sim.agent(1).position).abs();
            assert!(d >= 0.62 - 1e-3, "agents collided: {d}");
        }
        assert!(sim.agent(0).position.x > 2.0);
    }

    #[test]
    fn compute_new_velocity_matches_the_full_solve() {
        let mut sim = Simulator::new(0.25);
        for k in 0..15 {
            let a = k as f32 * 0.9;
            sim.add_agent(agent(3.0 * a.cos(), 3.0 * a.sin(), -a.cos(), -a.sin()));
        }
        let mut other = sim.clone();
        other.compute_new_velocities();
        for k in 0..15 {
            assert!(sim.compute_new_velocity(k).bits_eq(other.new_velocity(k)));
        }
    }

    #[test]
    fn agents_added_after_a_step_are_appended_to_the_tree_order() {
        let mut sim = Simulator::new(0.25);
        for k in 0..12 {
            sim.add_agent(agent((11 - k) as f32, 0.0, 0.0, 0.0));
        }
        sim.do_step();
        let before = sim.kdtree_order().to_vec();
        sim.add_agent(agent(20.0, 0.0, 0.0, 0.0));
        sim.do_step();
        assert_eq!(sim.kdtree_order().len(), 13);
        sim.clear_agents();
        assert!(sim.kdtree_order().is_empty());
        assert_eq!(before.len(), 12);
    }

    /// Layout 1 permutes the kd-tree array (12 agents, so the root splits). Layout 2 puts
    /// agents 5, 7, 6, 10 at exactly distance 1 from agent 8, which keeps one neighbour
    /// only, and the other agents far away; which tied agent agent 8 keeps depends on the
    /// order of its leaf. (Found by search: many layouts happen to give the same order.)
    fn tie_layouts() -> (Vec<AgentState>, Vec<AgentState>) {
        let mut params = AgentParams::CROWDNAV;
        params.max_neighbors = 1;
        let first = [
            (3.0, 4.0),
            (9.0, 6.0),
            (0.0, 8.0),
            (3.0, 9.0),
            (7.0, 2.0),
            (0.0, 6.0),
            (0.0, 6.0),
            (8.0, 6.0),
            (7.0, 9.0),
            (4.0, 2.0),
            (1.0, 4.0),
            (2.0, 5.0),
        ];
        let second = [
            (56.0, 0.0),
            (60.0, 0.0),
            (58.0, 0.0),
            (55.0, 0.0),
            (61.0, 0.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, 0.0),
            (59.0, 0.0),
            (0.0, -1.0),
            (57.0, 0.0),
        ];
        let make = |layout: &[(f32, f32)]| -> Vec<AgentState> {
            layout
                .iter()
                .enumerate()
                .map(|(k, &(x, y))| {
                    let mut a = AgentState::new(Vector2::new(x, y), params);
                    // Distinct velocities, so the chosen neighbour shows in the result.
                    a.velocity = Vector2::new(0.1 * k as f32, -0.05 * k as f32);
                    a.pref_velocity = Vector2::new(1.0, 0.3);
                    a
                })
                .collect()
        };
        (make(&first), make(&second))
    }

    #[test]
    fn kdtree_permutation_carries_over_between_steps() {
        let (first, second) = tie_layouts();
        let mut carried = Simulator::new(0.25);
        for a in &first {
            carried.add_agent(*a);
        }
        carried.compute_new_velocities();
        for (k, a) in second.iter().enumerate() {
            *carried.agent_mut(k) = *a;
        }
        let mut fresh = Simulator::new(0.25);
        for a in &second {
            fresh.add_agent(*a);
        }
        let v_carried = carried.compute_new_velocity(8);
        let v_fresh = fresh.compute_new_velocity(8);
        assert_ne!(carried.kdtree_order(), fresh.kdtree_order());
        assert!(
            !v_carried.bits_eq(v_fresh),
            "the carried-over permutation should pick another tied neighbour"
        );
        // After clear_agents the simulator behaves like a fresh one again.
        carried.clear_agents();
        for a in &second {
            carried.add_agent(*a);
        }
        assert!(carried.compute_new_velocity(8).bits_eq(v_fresh));
    }

    #[test]
    fn obstacles_are_only_used_after_processing() {
        let square = [
            Vector2::new(1.0, -1.0),
            Vector2::new(2.0, -1.0),
            Vector2::new(2.0, 1.0),
            Vector2::new(1.0, 1.0),
        ];
        let mut unprocessed = Simulator::new(0.25);
        unprocessed.add_obstacle(&square).unwrap();
        unprocessed.add_agent(agent(0.0, 0.0, 1.0, 0.0));
        let mut processed = unprocessed.clone();
        processed.process_obstacles();
        assert_eq!(unprocessed.compute_new_velocity(0), Vector2::new(1.0, 0.0));
        let v = processed.compute_new_velocity(0);
        assert!(v.x < 1.0, "{v:?}");
        assert!(processed.add_obstacle(&square).is_err());
        assert_eq!(processed.obstacle_vertex_count(), 4);
    }
}
