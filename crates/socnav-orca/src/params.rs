//! Per-agent ORCA parameters (`AgentParams`) and the full per-agent state (`AgentState`).
//!
//! These mirror the fields RVO2 keeps on each `Agent`; the simulator reads them on every
//! solve, so changing them between steps (through `Simulator::agent_mut`) takes effect on
//! the next step exactly as RVO2's `setAgent*` setters do.

use crate::error::OrcaError;
use crate::vector::Vector2;

/// The parameters of one ORCA agent (RVO2's per-agent settings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentParams {
    /// Only agents strictly closer than this (centre to centre, metres) are neighbours.
    pub neighbor_dist: f32,
    /// At most this many agent neighbours are used (the nearest ones); 0 disables them.
    pub max_neighbors: usize,
    /// Time horizon for agent-agent ORCA lines, seconds.
    pub time_horizon: f32,
    /// Time horizon for agent-obstacle ORCA lines, seconds.
    pub time_horizon_obst: f32,
    /// Radius of the agent's disc, metres.
    pub radius: f32,
    /// Maximum speed, metres per second.
    pub max_speed: f32,
}

impl AgentParams {
    /// CrowdNav's ORCA settings: neighbour distance 10, 10 neighbours, horizons 5 s,
    /// radius 0.3 + 0.01 (rounded to f32), max speed 1.
    pub const CROWDNAV: AgentParams = AgentParams {
        neighbor_dist: 10.0,
        max_neighbors: 10,
        time_horizon: 5.0,
        time_horizon_obst: 5.0,
        radius: 0.31,
        max_speed: 1.0,
    };

    /// Checks that every value is finite and in range: `neighbor_dist >= 0`,
    /// `time_horizon > 0`, `time_horizon_obst > 0`, `radius >= 0`, `max_speed >= 0`.
    ///
    /// The error names the first offending field and its allowed range.
    pub fn validate(&self) -> Result<(), OrcaError> {
        non_negative("neighbor_dist", self.neighbor_dist)?;
        positive("time_horizon", self.time_horizon)?;
        positive("time_horizon_obst", self.time_horizon_obst)?;
        non_negative("radius", self.radius)?;
        non_negative("max_speed", self.max_speed)?;
        Ok(())
    }
}

fn non_negative(field: &'static str, value: f32) -> Result<(), OrcaError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(OrcaError::InvalidParameter {
            field,
            value: f64::from(value),
            allowed: "finite and >= 0",
        })
    }
}

fn positive(field: &'static str, value: f32) -> Result<(), OrcaError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(OrcaError::InvalidParameter {
            field,
            value: f64::from(value),
            allowed: "finite and > 0",
        })
    }
}

/// Validates a simulator time step: finite and `> 0`.
pub fn validate_time_step(time_step: f32) -> Result<(), OrcaError> {
    positive("time_step", time_step)
}

/// Everything the simulator knows about one agent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentState {
    /// Position of the disc's centre, metres.
    pub position: Vector2,
    /// Current velocity, m/s; it enters ORCA as is (it is not clamped to `max_speed`).
    pub velocity: Vector2,
    /// Preferred velocity, m/s (may exceed `max_speed`; the solver projects it).
    pub pref_velocity: Vector2,
    /// The agent's ORCA parameters.
    pub params: AgentParams,
}

impl AgentState {
    /// An agent at `position` with zero velocity and zero preferred velocity.
    pub fn new(position: Vector2, params: AgentParams) -> Self {
        AgentState {
            position,
            velocity: Vector2::ZERO,
            pref_velocity: Vector2::ZERO,
            params,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowdnav_defaults_are_valid() {
        assert_eq!(AgentParams::CROWDNAV.validate(), Ok(()));
    }

    #[test]
    fn validation_names_field_and_range() {
        let mut p = AgentParams::CROWDNAV;
        p.time_horizon = 0.0;
        let err = p.validate().unwrap_err();
        assert_eq!(
            err,
            OrcaError::InvalidParameter {
                field: "time_horizon",
                value: 0.0,
                allowed: "finite and > 0"
            }
        );
        let msg = err.to_string();
        assert!(msg.contains("time_horizon") && msg.contains("> 0"), "{msg}");

        let mut p = AgentParams::CROWDNAV;
        p.radius = f32::NAN;
        assert!(matches!(
            p.validate(),
            Err(OrcaError::InvalidParameter {
                field: "radius",
                ..
            })
        ));
        let mut p = AgentParams::CROWDNAV;
        p.max_speed = -1.0;
        assert!(matches!(
            p.validate(),
            Err(OrcaError::InvalidParameter {
                field: "max_speed",
                ..
            })
        ));
        let mut p = AgentParams::CROWDNAV;
        p.neighbor_dist = f32::INFINITY;
        assert!(matches!(
            p.validate(),
            Err(OrcaError::InvalidParameter {
                field: "neighbor_dist",
                ..
            })
        ));
        let mut p = AgentParams::CROWDNAV;
        p.time_horizon_obst = -0.5;
        assert!(matches!(
            p.validate(),
            Err(OrcaError::InvalidParameter {
                field: "time_horizon_obst",
                ..
            })
        ));
        // Zero is fine where >= 0 is allowed.
        let mut p = AgentParams::CROWDNAV;
        p.radius = 0.0;
        p.max_speed = 0.0;
        p.neighbor_dist = 0.0;
        p.max_neighbors = 0;
        assert_eq!(p.validate(), Ok(()));
        assert!(validate_time_step(0.25).is_ok());
        assert!(validate_time_step(0.0).is_err());
    }
}
