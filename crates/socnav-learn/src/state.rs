//! CrowdNav's state transform for the networks: batches of transformed joint states.
//!
//! The transform itself (the robot-centred 13-vector per human [`rotate`], the LM-SARL
//! local maps [`local_maps`] and the row encoding [`StateEncoding`]) is pure geometry and
//! lives in `socnav_env::joint_state`, where the Gymnasium-shaped environments emit the
//! same rows; it is re-exported here unchanged, so `socnav_learn::rotate` and the
//! rest keep working with bit-identical numbers.

use socnav_nn::{Groups, Matrix};
use std::sync::Arc;

pub use socnav_env::joint_state::{
    JOINT_DIM, LocalMap, SELF_DIM, StateEncoding, local_maps, rotate,
};

/// A batch of transformed joint states: all rows stacked, one group of rows per sample.
#[derive(Clone, Debug)]
pub struct StateBatch {
    /// `[total humans, row width]`.
    pub rows: Matrix,
    /// Which rows belong to which sample.
    pub groups: Arc<Groups>,
}

impl StateBatch {
    /// Builds a batch from stacked rows and per-sample human counts.
    pub fn new(data: Vec<f32>, width: usize, sizes: &[usize]) -> Self {
        let groups = Groups::from_sizes(sizes);
        let rows = Matrix::from_vec(groups.rows(), width, data);
        Self {
            rows,
            groups: Arc::new(groups),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.groups.batch()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
