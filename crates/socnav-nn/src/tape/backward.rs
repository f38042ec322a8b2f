//! The reverse pass of a [`Tape`]: each operation's gradient, written next to the others so
//! the chain rule of every op can be read (and checked against the forward op) in one place.

use super::{Op, Tape, Var, alloc, alloc_overwritten, map, zip};
use crate::matrix::{Matrix, gemm, gemm_grad_w_cols, gemm_grad_x_cols};
use crate::params::Grads;

impl Tape<'_> {
    /// Back-propagates from the 1 x 1 variable `loss` and *adds* parameter gradients to `grads`.
    pub fn backward(&mut self, loss: Var, grads: &mut Grads) {
        let Self {
            params,
            nodes,
            pool,
        } = self;
        assert_eq!(nodes[loss.0].value.len(), 1, "backward needs a scalar loss");
        let mut g: Vec<Option<Matrix>> = (0..nodes.len()).map(|_| None).collect();
        g[loss.0] = Some(Matrix::scalar(1.0));
        for i in (0..=loss.0).rev() {
            let Some(mut dy) = g[i].take() else { continue };
            if !nodes[i].grad {
                pool.push(dy.data);
                continue;
            }
            let node = &nodes[i];
            let y = &node.value;
            match &node.op {
                Op::Leaf => {}
                Op::Linear { x, w, b, relu } => {
                    if *relu {
                        // A select, not a conditional store: the compiler vectorises it
                        // (the branchy form was a scalar loop and ~15 % of a training batch).
                        for (d, v) in dy.data.iter_mut().zip(&y.data) {
                            *d = if *v <= 0.0 { 0.0 } else { *d };
                        }
                    }
                    let xm = &nodes[x.0].value;
                    let wm = params.get(*w);
                    gemm(1.0, &dy, true, xm, false, 1.0, grads.get_mut(*w));
                    let gb = grads.get_mut(*b);
                    for r in 0..dy.rows {
                        for (o, v) in gb.data.iter_mut().zip(dy.row(r)) {
                            *o += v;
                        }
                    }
                    if nodes[x.0].grad {
                        let mut dx = alloc_overwritten(pool, xm.rows, xm.cols);
                        gemm(1.0, &dy, false, wm, false, 0.0, &mut dx);
                        acc(&mut g, *x, dx, pool);
                    }
                }
                Op::LinearCols { x, w, b, start } => {
                    let xm = &nodes[x.0].value;
                    let wm = params.get(*w);
                    let cols = *start..*start + xm.cols;
                    gemm_grad_w_cols(&dy, xm, grads.get_mut(*w), cols.clone());
                    if let Some(b) = b {
                        let gb = grads.get_mut(*b);
                        for r in 0..dy.rows {
                            for (o, v) in gb.data.iter_mut().zip(dy.row(r)) {
                                *o += v;
                            }
                        }
                    }
                    if nodes[x.0].grad {
                        let mut dx = alloc_overwritten(pool, xm.rows, xm.cols);
                        gemm_grad_x_cols(&dy, wm, cols, &mut dx);
                        acc(&mut g, *x, dx, pool);
                    }
                }
                Op::Relu(x) => {
                    let d = zip(pool, &dy, y, |d, v| if v > 0.0 { d } else { 0.0 });
                    acc(&mut g, *x, d, pool);
                }
                Op::Sigmoid(x) => {
                    let d = zip(pool, &dy, y, |d, v| d * v * (1.0 - v));
                    acc(&mut g, *x, d, pool);
                }
                Op::Tanh(x) => {
                    let d = zip(pool, &dy, y, |d, v| d * (1.0 - v * v));
                    acc(&mut g, *x, d, pool);
                }
                Op::Add(a, b) => {
                    let da = map(pool, &dy, |d| d);
                    acc(&mut g, *a, da, pool);
                    let db = map(pool, &dy, |d| d);
                    acc(&mut g, *b, db, pool);
                }
                Op::Sub(a, b) => {
                    let db = map(pool, &dy, |d| -d);
                    acc(&mut g, *b, db, pool);
                    let da = map(pool, &dy, |d| d);
                    acc(&mut g, *a, da, pool);
                }
                Op::Mul(a, b) => {
                    let (am, bm) = (&nodes[a.0].value, &nodes[b.0].value);
                    acc(&mut g, *a, zip(pool, &dy, bm, |d, v| d * v), pool);
                    acc(&mut g, *b, zip(pool, &dy, am, |d, v| d * v), pool);
                }
                Op::Concat(parts) => {
                    let mut c0 = 0;
                    for p in parts {
                        let cols = nodes[p.0].value.cols;
                        let mut dp = alloc(pool, dy.rows, cols);
                        for r in 0..dy.rows {
                            dp.row_mut(r).copy_from_slice(&dy.row(r)[c0..c0 + cols]);
                        }
                        c0 += cols;
                        acc(&mut g, *p, dp, pool);
                    }
                }
                Op::Slice { x, start } => {
                    let xm = &nodes[x.0].value;
                    let mut dx = alloc(pool, xm.rows, xm.cols);
                    for r in 0..dy.rows {
                        dx.row_mut(r)[*start..*start + dy.cols].copy_from_slice(dy.row(r));
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::Gather { x, rows } => {
                    let xm = &nodes[x.0].value;
                    let mut dx = alloc(pool, xm.rows, xm.cols);
                    for (i, r) in rows.iter().enumerate() {
                        if let Some(r) = r {
                            for (o, v) in dx.row_mut(*r).iter_mut().zip(dy.row(i)) {
                                *o += v;
                            }
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::GroupMean { x, groups } => {
                    let mut dx = alloc(pool, groups.rows(), dy.cols);
                    for b in 0..groups.batch() {
                        let range = groups.range(b);
                        let inv = 1.0 / range.len() as f32;
                        for r in range {
                            for (o, v) in dx.row_mut(r).iter_mut().zip(dy.row(b)) {
                                *o = v * inv;
                            }
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::Broadcast { x, groups } => {
                    let mut dx = alloc(pool, groups.batch(), dy.cols);
                    for b in 0..groups.batch() {
                        for r in groups.range(b) {
                            for (o, v) in dx.row_mut(b).iter_mut().zip(dy.row(r)) {
                                *o += v;
                            }
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::GroupSoftmax { x, groups } => {
                    let mut dx = alloc(pool, y.rows, 1);
                    for b in 0..groups.batch() {
                        let range = groups.range(b);
                        let dot: f32 = range.clone().map(|r| y.data[r] * dy.data[r]).sum();
                        for r in range {
                            dx.data[r] = y.data[r] * (dy.data[r] - dot);
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::GroupMin { x, argmin } => {
                    let xm = &nodes[x.0].value;
                    let mut dx = alloc(pool, xm.rows, 1);
                    for (b, &r) in argmin.iter().enumerate() {
                        dx.data[r] += dy.data[b];
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::GroupWeightedSum { x, w, groups } => {
                    let (xm, wm) = (&nodes[x.0].value, &nodes[w.0].value);
                    let mut dx = alloc(pool, xm.rows, xm.cols);
                    let mut dw = alloc(pool, wm.rows, 1);
                    for b in 0..groups.batch() {
                        let db = dy.row(b);
                        for r in groups.range(b) {
                            let wr = wm.data[r];
                            let mut dot = 0.0;
                            for ((o, v), d) in dx.row_mut(r).iter_mut().zip(xm.row(r)).zip(db) {
                                *o = wr * d;
                                dot += v * d;
                            }
                            dw.data[r] = dot;
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                    acc(&mut g, *w, dw, pool);
                }
                Op::Mse {
                    pred,
                    target,
                    denom,
                } => {
                    let p = &nodes[pred.0].value;
                    let scale = 2.0 * dy.data[0] / denom;
                    let d = Matrix::from_vec(
                        p.rows,
                        p.cols,
                        p.data
                            .iter()
                            .zip(target)
                            .map(|(a, t)| scale * (a - t))
                            .collect(),
                    );
                    acc(&mut g, *pred, d, pool);
                }
                Op::GroupSum { x, groups } => {
                    let mut dx = alloc(pool, groups.rows(), dy.cols);
                    for b in 0..groups.batch() {
                        for r in groups.range(b) {
                            dx.row_mut(r).copy_from_slice(dy.row(b));
                        }
                    }
                    acc(&mut g, *x, dx, pool);
                }
                Op::BceLogits {
                    logits,
                    labels,
                    denom,
                } => {
                    let z = &nodes[logits.0].value;
                    let scale = dy.data[0] / denom;
                    let mut dz = alloc(pool, z.rows, z.cols);
                    for ((o, &z), &y) in dz.data.iter_mut().zip(&z.data).zip(labels) {
                        *o = scale * (1.0 / (1.0 + (-z).exp()) - y);
                    }
                    acc(&mut g, *logits, dz, pool);
                }
            }
            pool.push(dy.data);
        }
    }
}

/// Adds `d` to the gradient of `v` (recycling `d` when it is merged into an existing one).
fn acc(g: &mut [Option<Matrix>], v: Var, d: Matrix, pool: &mut Vec<Vec<f32>>) {
    match &mut g[v.0] {
        Some(existing) => {
            existing.add_assign(&d);
            pool.push(d.data);
        }
        slot @ None => *slot = Some(d),
    }
}
