//! `OrcaError`, the crate's error type.
//!
//! Every variant carries structured fields so callers (and the CLI) can report *which*
//! parameter or obstacle was rejected and what range would have been accepted.

/// Errors returned by parameter validation and obstacle construction.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum OrcaError {
    /// An agent or simulator parameter is outside its allowed range.
    #[error("invalid ORCA parameter `{field}` = {value}: must be {allowed}")]
    InvalidParameter {
        /// The parameter's name (e.g. `"time_horizon"`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The allowed range, in words (e.g. `"finite and > 0"`).
        allowed: &'static str,
    },
    /// An obstacle polygon has fewer than two vertices.
    #[error("obstacle polygon has {count} vertices: must have at least 2")]
    TooFewVertices {
        /// The number of vertices given.
        count: usize,
    },
    /// An obstacle vertex has a non-finite coordinate.
    #[error("obstacle vertex {index} = ({x}, {y}) is not finite: coordinates must be finite")]
    NonFiniteVertex {
        /// Index of the vertex inside the polygon.
        index: usize,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
    },
    /// Two consecutive obstacle vertices coincide, so the edge between them has no direction.
    #[error(
        "obstacle edge from vertex {index} to vertex {next} has zero length: consecutive vertices must differ"
    )]
    DegenerateEdge {
        /// Index of the edge's first vertex.
        index: usize,
        /// Index of the edge's second vertex.
        next: usize,
    },
    /// An obstacle polygon (3 or more vertices) is not in counter-clockwise order.
    #[error(
        "obstacle polygon has signed area {signed_area}: vertices must be counter-clockwise (signed area > 0)"
    )]
    NotCounterClockwise {
        /// Twice the signed area of the polygon (shoelace formula, in f64).
        signed_area: f64,
    },
    /// `add_obstacle` was called after `process_obstacles`.
    #[error(
        "obstacles were already processed: add every obstacle before calling process_obstacles"
    )]
    ObstaclesAlreadyProcessed,
}
