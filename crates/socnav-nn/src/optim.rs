//! Stochastic gradient descent with momentum, exactly `torch.optim.SGD(momentum=m,
//! dampening=0, nesterov=False, weight_decay=0)`: `v = m v + g` (v = g at the first step),
//! `p -= lr v`.

use crate::matrix::Matrix;
use crate::params::{Grads, ParamSet};

/// SGD with momentum and its velocity buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct Sgd {
    /// Learning rate.
    pub lr: f32,
    /// Momentum factor.
    pub momentum: f32,
    velocity: Vec<Matrix>,
    started: bool,
}

impl Sgd {
    /// A fresh optimiser (no momentum history).
    pub fn new(params: &ParamSet, lr: f32, momentum: f32) -> Self {
        let velocity = params
            .values()
            .iter()
            .map(|m| Matrix::zeros(m.rows, m.cols))
            .collect();
        Self {
            lr,
            momentum,
            velocity,
            started: false,
        }
    }

    /// One update with `grads`.
    pub fn step(&mut self, params: &mut ParamSet, grads: &Grads) {
        for ((p, g), v) in params
            .values_mut()
            .iter_mut()
            .zip(&grads.values)
            .zip(&mut self.velocity)
        {
            if self.momentum == 0.0 {
                for (pv, gv) in p.data.iter_mut().zip(&g.data) {
                    *pv -= self.lr * gv;
                }
                continue;
            }
            if self.started {
                for ((pv, gv), vv) in p.data.iter_mut().zip(&g.data).zip(&mut v.data) {
                    *vv = self.momentum * *vv + gv;
                    *pv -= self.lr * *vv;
                }
            } else {
                for ((pv, gv), vv) in p.data.iter_mut().zip(&g.data).zip(&mut v.data) {
                    *vv = *gv;
                    *pv -= self.lr * *vv;
                }
            }
        }
        self.started = true;
    }

    /// The momentum buffers (for checkpoints) and whether a step was taken.
    pub fn state(&self) -> (&[Matrix], bool) {
        (&self.velocity, self.started)
    }

    /// Restores momentum buffers saved by [`Sgd::state`]; shapes must match.
    pub fn restore(&mut self, velocity: Vec<Matrix>, started: bool) -> Result<(), String> {
        if velocity.len() != self.velocity.len()
            || velocity
                .iter()
                .zip(&self.velocity)
                .any(|(a, b)| (a.rows, a.cols) != (b.rows, b.cols))
        {
            return Err("optimizer state does not match the network's parameter shapes".into());
        }
        self.velocity = velocity;
        self.started = started;
        Ok(())
    }
}
