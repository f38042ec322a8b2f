//! Adam (Kingma & Ba, 2015) over a parameter set, with PyTorch's defaults (beta1 0.9,
//! beta2 0.999, eps 1e-8, bias correction), in `f32` with the bias corrections computed
//! per step as `1 - beta^t`. Both goal-seeking learners (`socnav-goal-learn`) use it:
//! plain SGD needs far more steps on these small regression and Q-learning problems. The
//! committed goal models were trained with exactly this arithmetic; keep it bit-identical.

use crate::matrix::Matrix;
use crate::params::{Grads, ParamSet};

/// Adam's moment buffers and step count.
#[derive(Clone, Debug)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    m: Vec<Matrix>,
    v: Vec<Matrix>,
    t: i32,
}

impl Adam {
    /// Fresh moments for `params`.
    pub fn new(params: &ParamSet, lr: f32) -> Self {
        let zeros = || {
            params
                .values()
                .iter()
                .map(|p| Matrix::zeros(p.rows, p.cols))
                .collect()
        };
        Self {
            lr,
            m: zeros(),
            v: zeros(),
            t: 0,
        }
    }

    /// One update.
    pub fn step(&mut self, params: &mut ParamSet, grads: &Grads) {
        const B1: f32 = 0.9;
        const B2: f32 = 0.999;
        self.t += 1;
        let c1 = 1.0 - B1.powi(self.t);
        let c2 = 1.0 - B2.powi(self.t);
        for (((p, g), m), v) in params
            .values_mut()
            .iter_mut()
            .zip(&grads.values)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            for (((pv, gv), mv), vv) in p
                .data
                .iter_mut()
                .zip(&g.data)
                .zip(&mut m.data)
                .zip(&mut v.data)
            {
                *mv = B1 * *mv + (1.0 - B1) * gv;
                *vv = B2 * *vv + (1.0 - B2) * gv * gv;
                let mhat = *mv / c1;
                let vhat = *vv / c2;
                *pv -= self.lr * mhat / (vhat.sqrt() + 1e-8);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_step_moves_each_weight_by_lr_against_gradient_sign() {
        let mut ps = ParamSet::new();
        let id = ps.add("w", 1, 2, false);
        let mut g = ps.zeros_like();
        g.get_mut(id).data = vec![3.0, -0.5];
        let mut adam = Adam::new(&ps, 0.01);
        adam.step(&mut ps, &g);
        let w = &ps.get(id).data;
        assert!(
            (w[0] + 0.01).abs() < 1e-6 && (w[1] - 0.01).abs() < 1e-6,
            "{w:?}"
        );
    }
}
