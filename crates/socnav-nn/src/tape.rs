//! Reverse-mode automatic differentiation over row-major matrices.
//!
//! A [`Tape`] records every operation of one forward pass; [`Tape::backward`] walks it in
//! reverse and accumulates parameter gradients. The operation set is exactly what the
//! navigation networks need: linear layers, pointwise activations, column concatenation
//! and slicing, row gathers, and *group* operations over variable-size row groups (one
//! group of rows per sample, e.g. one row per human), so crowds of any size batch without
//! padding.

use crate::matrix::{Matrix, gemm};
use crate::params::{Grads, ParamId, ParamSet};
use std::sync::Arc;

/// A value on the tape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Var(usize);

/// Row groups: sample `b` owns rows `offsets[b]..offsets[b + 1]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Groups {
    offsets: Vec<usize>,
}

impl Groups {
    /// `batch` groups of `n` rows each.
    pub fn uniform(batch: usize, n: usize) -> Self {
        Self {
            offsets: (0..=batch).map(|b| b * n).collect(),
        }
    }

    /// Groups with the given sizes (each >= 1).
    pub fn from_sizes(sizes: &[usize]) -> Self {
        let mut offsets = Vec::with_capacity(sizes.len() + 1);
        offsets.push(0);
        for s in sizes {
            debug_assert!(*s > 0, "empty group");
            offsets.push(offsets.last().copied().unwrap_or(0) + s);
        }
        Self { offsets }
    }

    /// Number of groups.
    pub fn batch(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Total rows.
    pub fn rows(&self) -> usize {
        *self.offsets.last().unwrap_or(&0)
    }

    /// Rows of group `b`.
    pub fn range(&self, b: usize) -> std::ops::Range<usize> {
        self.offsets[b]..self.offsets[b + 1]
    }
}

#[derive(Debug)]
enum Op {
    Leaf,
    Linear { x: Var, w: ParamId, b: ParamId },
    Relu(Var),
    Sigmoid(Var),
    Tanh(Var),
    Add(Var, Var),
    Sub(Var, Var),
    Mul(Var, Var),
    Concat(Vec<Var>),
    Slice { x: Var, start: usize },
    Gather { x: Var, rows: Vec<Option<usize>> },
    GroupMean { x: Var, groups: Arc<Groups> },
    Broadcast { x: Var, groups: Arc<Groups> },
    GroupSoftmax { x: Var, groups: Arc<Groups> },
    GroupMin { x: Var, argmin: Vec<usize> },
    GroupWeightedSum { x: Var, w: Var, groups: Arc<Groups> },
    Mse { pred: Var, target: Vec<f32>, denom: f32 },
}

#[derive(Debug)]
struct Node {
    value: Matrix,
    op: Op,
}

/// One forward pass over the parameters `params`.
#[derive(Debug)]
pub struct Tape<'p> {
    params: &'p ParamSet,
    nodes: Vec<Node>,
}

fn map(x: &Matrix, f: impl Fn(f32) -> f32) -> Matrix {
    Matrix::from_vec(x.rows, x.cols, x.data.iter().map(|&v| f(v)).collect())
}

fn zip(a: &Matrix, b: &Matrix, f: impl Fn(f32, f32) -> f32) -> Matrix {
    assert_eq!(
        (a.rows, a.cols),
        (b.rows, b.cols),
        "element-wise operands differ in shape"
    );
    Matrix::from_vec(
        a.rows,
        a.cols,
        a.data.iter().zip(&b.data).map(|(&x, &y)| f(x, y)).collect(),
    )
}

impl<'p> Tape<'p> {
    /// A tape reading parameters from `params`.
    pub fn new(params: &'p ParamSet) -> Self {
        Self {
            params,
            nodes: Vec::with_capacity(64),
        }
    }

    fn push(&mut self, value: Matrix, op: Op) -> Var {
        self.nodes.push(Node { value, op });
        Var(self.nodes.len() - 1)
    }

    /// The value of a variable.
    pub fn value(&self, v: Var) -> &Matrix {
        &self.nodes[v.0].value
    }

    /// A constant input.
    pub fn input(&mut self, m: Matrix) -> Var {
        self.push(m, Op::Leaf)
    }

    /// `x W^T + b` with `W: [out, in]`, `b: [out]`.
    pub fn linear(&mut self, x: Var, w: ParamId, b: ParamId) -> Var {
        let (wm, bm) = (self.params.get(w), self.params.get(b));
        let xm = &self.nodes[x.0].value;
        assert_eq!(xm.cols, wm.cols, "linear input width");
        let mut y = Matrix::zeros(xm.rows, wm.rows);
        for r in 0..y.rows {
            y.row_mut(r).copy_from_slice(&bm.data);
        }
        gemm(1.0, xm, false, wm, true, 1.0, &mut y);
        self.push(y, Op::Linear { x, w, b })
    }

    /// max(x, 0).
    pub fn relu(&mut self, x: Var) -> Var {
        let y = map(&self.nodes[x.0].value, |v| v.max(0.0));
        self.push(y, Op::Relu(x))
    }

    /// Logistic sigmoid.
    pub fn sigmoid(&mut self, x: Var) -> Var {
        let y = map(&self.nodes[x.0].value, |v| 1.0 / (1.0 + (-v).exp()));
        self.push(y, Op::Sigmoid(x))
    }

    /// Hyperbolic tangent.
    pub fn tanh(&mut self, x: Var) -> Var {
        let y = map(&self.nodes[x.0].value, f32::tanh);
        self.push(y, Op::Tanh(x))
    }

    /// a + b (same shape).
    pub fn add(&mut self, a: Var, b: Var) -> Var {
        let y = zip(&self.nodes[a.0].value, &self.nodes[b.0].value, |x, y| x + y);
        self.push(y, Op::Add(a, b))
    }

    /// a - b (same shape).
    pub fn sub(&mut self, a: Var, b: Var) -> Var {
        let y = zip(&self.nodes[a.0].value, &self.nodes[b.0].value, |x, y| x - y);
        self.push(y, Op::Sub(a, b))
    }

    /// a * b element-wise (same shape).
    pub fn mul(&mut self, a: Var, b: Var) -> Var {
        let y = zip(&self.nodes[a.0].value, &self.nodes[b.0].value, |x, y| x * y);
        self.push(y, Op::Mul(a, b))
    }

    /// Columns of all parts side by side (same row count).
    pub fn concat(&mut self, parts: &[Var]) -> Var {
        let rows = self.nodes[parts[0].0].value.rows;
        let cols: usize = parts.iter().map(|p| self.nodes[p.0].value.cols).sum();
        let mut y = Matrix::zeros(rows, cols);
        for r in 0..rows {
            let mut c0 = 0;
            for p in parts {
                let m = &self.nodes[p.0].value;
                assert_eq!(m.rows, rows, "concat row counts differ");
                y.row_mut(r)[c0..c0 + m.cols].copy_from_slice(m.row(r));
                c0 += m.cols;
            }
        }
        self.push(y, Op::Concat(parts.to_vec()))
    }

    /// Columns `start..start + width`.
    pub fn slice(&mut self, x: Var, start: usize, width: usize) -> Var {
        let m = &self.nodes[x.0].value;
        assert!(start + width <= m.cols, "slice out of range");
        let mut y = Matrix::zeros(m.rows, width);
        for r in 0..m.rows {
            y.row_mut(r)
                .copy_from_slice(&m.row(r)[start..start + width]);
        }
        self.push(y, Op::Slice { x, start })
    }

    /// Row `rows[i]` of `x` as row `i` (a zero row for `None`).
    pub fn gather(&mut self, x: Var, rows: Vec<Option<usize>>) -> Var {
        let m = &self.nodes[x.0].value;
        let mut y = Matrix::zeros(rows.len(), m.cols);
        for (i, r) in rows.iter().enumerate() {
            if let Some(r) = r {
                y.row_mut(i).copy_from_slice(m.row(*r));
            }
        }
        self.push(y, Op::Gather { x, rows })
    }

    /// Mean of each group's rows: `[rows, D] -> [batch, D]`.
    pub fn group_mean(&mut self, x: Var, groups: &Arc<Groups>) -> Var {
        let m = &self.nodes[x.0].value;
        assert_eq!(m.rows, groups.rows(), "group_mean rows");
        let mut y = Matrix::zeros(groups.batch(), m.cols);
        for b in 0..groups.batch() {
            let range = groups.range(b);
            let inv = 1.0 / range.len() as f32;
            let out = y.row_mut(b);
            for r in range {
                for (o, v) in out.iter_mut().zip(m.row(r)) {
                    *o += v;
                }
            }
            out.iter_mut().for_each(|o| *o *= inv);
        }
        self.push(
            y,
            Op::GroupMean {
                x,
                groups: groups.clone(),
            },
        )
    }

    /// Each group's row of `x: [batch, D]` repeated for every row of the group.
    pub fn broadcast(&mut self, x: Var, groups: &Arc<Groups>) -> Var {
        let m = &self.nodes[x.0].value;
        assert_eq!(m.rows, groups.batch(), "broadcast batch");
        let mut y = Matrix::zeros(groups.rows(), m.cols);
        for b in 0..groups.batch() {
            for r in groups.range(b) {
                y.row_mut(r).copy_from_slice(m.row(b));
            }
        }
        self.push(
            y,
            Op::Broadcast {
                x,
                groups: groups.clone(),
            },
        )
    }

    /// Softmax of a score column within each group: `[rows, 1] -> [rows, 1]`.
    pub fn group_softmax(&mut self, x: Var, groups: &Arc<Groups>) -> Var {
        let m = &self.nodes[x.0].value;
        assert_eq!(
            (m.rows, m.cols),
            (groups.rows(), 1),
            "group_softmax takes one score column"
        );
        let mut y = Matrix::zeros(m.rows, 1);
        for b in 0..groups.batch() {
            let range = groups.range(b);
            let max = range
                .clone()
                .map(|r| m.data[r])
                .fold(f32::NEG_INFINITY, f32::max);
            let mut sum = 0.0;
            for r in range.clone() {
                let e = (m.data[r] - max).exp();
                y.data[r] = e;
                sum += e;
            }
            for r in range {
                y.data[r] /= sum;
            }
        }
        self.push(
            y,
            Op::GroupSoftmax {
                x,
                groups: groups.clone(),
            },
        )
    }

    /// Per group, the smallest entry of a one-column `x`: `[rows, 1] -> [batch, 1]` (the
    /// gradient flows to the first minimal row).
    pub fn group_min(&mut self, x: Var, groups: &Arc<Groups>) -> Var {
        let m = &self.nodes[x.0].value;
        assert_eq!((m.rows, m.cols), (groups.rows(), 1), "group_min takes one column");
        let mut argmin = Vec::with_capacity(groups.batch());
        let mut y = Matrix::zeros(groups.batch(), 1);
        for b in 0..groups.batch() {
            let mut best = groups.range(b).start;
            for r in groups.range(b) {
                if m.data[r] < m.data[best] {
                    best = r;
                }
            }
            y.data[b] = m.data[best];
            argmin.push(best);
        }
        self.push(y, Op::GroupMin { x, argmin })
    }

    /// Per group, the sum of rows of `x` weighted by the column `w`: `-> [batch, D]`.
    pub fn group_weighted_sum(&mut self, x: Var, w: Var, groups: &Arc<Groups>) -> Var {
        let (xm, wm) = (&self.nodes[x.0].value, &self.nodes[w.0].value);
        assert_eq!(
            (xm.rows, wm.rows, wm.cols),
            (groups.rows(), groups.rows(), 1),
            "weighted sum shapes"
        );
        let mut y = Matrix::zeros(groups.batch(), xm.cols);
        for b in 0..groups.batch() {
            for r in groups.range(b) {
                let wr = wm.data[r];
                for (o, v) in y.row_mut(b).iter_mut().zip(xm.row(r)) {
                    *o += wr * v;
                }
            }
        }
        self.push(
            y,
            Op::GroupWeightedSum {
                x,
                w,
                groups: groups.clone(),
            },
        )
    }

    /// Mean squared error against `target` (one value per element), as `torch.nn.MSELoss`.
    pub fn mse(&mut self, pred: Var, target: Vec<f32>) -> Var {
        let n = target.len().max(1) as f32;
        self.sse_over(pred, target, n)
    }

    /// Sum of squared errors divided by `denom`: the share of one part of a batch in the
    /// batch's MSE, so parts computed apart add up to the whole batch's loss and gradient.
    pub fn sse_over(&mut self, pred: Var, target: Vec<f32>, denom: f32) -> Var {
        let p = &self.nodes[pred.0].value;
        assert_eq!(p.len(), target.len(), "mse target length");
        let loss = p.data.iter().zip(&target).map(|(a, t)| (a - t) * (a - t)).sum::<f32>() / denom;
        self.push(Matrix::scalar(loss), Op::Mse { pred, target, denom })
    }

    /// Back-propagates from the 1 x 1 variable `loss` and *adds* parameter gradients to `grads`.
    pub fn backward(&self, loss: Var, grads: &mut Grads) {
        assert_eq!(
            self.nodes[loss.0].value.len(),
            1,
            "backward needs a scalar loss"
        );
        let mut g: Vec<Option<Matrix>> = (0..self.nodes.len()).map(|_| None).collect();
        g[loss.0] = Some(Matrix::scalar(1.0));
        for i in (0..=loss.0).rev() {
            let Some(dy) = g[i].take() else { continue };
            let node = &self.nodes[i];
            let y = &node.value;
            match &node.op {
                Op::Leaf => {}
                Op::Linear { x, w, b } => {
                    let xm = &self.nodes[x.0].value;
                    let wm = self.params.get(*w);
                    gemm(1.0, &dy, true, xm, false, 1.0, grads.get_mut(*w));
                    let gb = grads.get_mut(*b);
                    for r in 0..dy.rows {
                        for (o, v) in gb.data.iter_mut().zip(dy.row(r)) {
                            *o += v;
                        }
                    }
                    let mut dx = Matrix::zeros(xm.rows, xm.cols);
                    gemm(1.0, &dy, false, wm, false, 0.0, &mut dx);
                    acc(&mut g, *x, dx);
                }
                Op::Relu(x) => acc(
                    &mut g,
                    *x,
                    zip(&dy, y, |d, v| if v > 0.0 { d } else { 0.0 }),
                ),
                Op::Sigmoid(x) => acc(&mut g, *x, zip(&dy, y, |d, v| d * v * (1.0 - v))),
                Op::Tanh(x) => acc(&mut g, *x, zip(&dy, y, |d, v| d * (1.0 - v * v))),
                Op::Add(a, b) => {
                    acc(&mut g, *a, dy.clone());
                    acc(&mut g, *b, dy);
                }
                Op::Sub(a, b) => {
                    acc(&mut g, *b, map(&dy, |d| -d));
                    acc(&mut g, *a, dy);
                }
                Op::Mul(a, b) => {
                    let (am, bm) = (&self.nodes[a.0].value, &self.nodes[b.0].value);
                    acc(&mut g, *a, zip(&dy, bm, |d, v| d * v));
                    acc(&mut g, *b, zip(&dy, am, |d, v| d * v));
                }
                Op::Concat(parts) => {
                    let mut c0 = 0;
                    for p in parts {
                        let cols = self.nodes[p.0].value.cols;
                        let mut dp = Matrix::zeros(dy.rows, cols);
                        for r in 0..dy.rows {
                            dp.row_mut(r).copy_from_slice(&dy.row(r)[c0..c0 + cols]);
                        }
                        c0 += cols;
                        acc(&mut g, *p, dp);
                    }
                }
                Op::Slice { x, start } => {
                    let xm = &self.nodes[x.0].value;
                    let mut dx = Matrix::zeros(xm.rows, xm.cols);
                    for r in 0..dy.rows {
                        dx.row_mut(r)[*start..*start + dy.cols].copy_from_slice(dy.row(r));
                    }
                    acc(&mut g, *x, dx);
                }
                Op::Gather { x, rows } => {
                    let xm = &self.nodes[x.0].value;
                    let mut dx = Matrix::zeros(xm.rows, xm.cols);
                    for (i, r) in rows.iter().enumerate() {
                        if let Some(r) = r {
                            for (o, v) in dx.row_mut(*r).iter_mut().zip(dy.row(i)) {
                                *o += v;
                            }
                        }
                    }
                    acc(&mut g, *x, dx);
                }
                Op::GroupMean { x, groups } => {
                    let mut dx = Matrix::zeros(groups.rows(), dy.cols);
                    for b in 0..groups.batch() {
                        let range = groups.range(b);
                        let inv = 1.0 / range.len() as f32;
                        for r in range {
                            for (o, v) in dx.row_mut(r).iter_mut().zip(dy.row(b)) {
                                *o = v * inv;
                            }
                        }
                    }
                    acc(&mut g, *x, dx);
                }
                Op::Broadcast { x, groups } => {
                    let mut dx = Matrix::zeros(groups.batch(), dy.cols);
                    for b in 0..groups.batch() {
                        for r in groups.range(b) {
                            for (o, v) in dx.row_mut(b).iter_mut().zip(dy.row(r)) {
                                *o += v;
                            }
                        }
                    }
                    acc(&mut g, *x, dx);
                }
                Op::GroupSoftmax { x, groups } => {
                    let mut dx = Matrix::zeros(y.rows, 1);
                    for b in 0..groups.batch() {
                        let range = groups.range(b);
                        let dot: f32 = range.clone().map(|r| y.data[r] * dy.data[r]).sum();
                        for r in range {
                            dx.data[r] = y.data[r] * (dy.data[r] - dot);
                        }
                    }
                    acc(&mut g, *x, dx);
                }
                Op::GroupMin { x, argmin } => {
                    let xm = &self.nodes[x.0].value;
                    let mut dx = Matrix::zeros(xm.rows, 1);
                    for (b, &r) in argmin.iter().enumerate() {
                        dx.data[r] += dy.data[b];
                    }
                    acc(&mut g, *x, dx);
                }
                Op::GroupWeightedSum { x, w, groups } => {
                    let (xm, wm) = (&self.nodes[x.0].value, &self.nodes[w.0].value);
                    let mut dx = Matrix::zeros(xm.rows, xm.cols);
                    let mut dw = Matrix::zeros(wm.rows, 1);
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
                    acc(&mut g, *x, dx);
                    acc(&mut g, *w, dw);
                }
                Op::Mse { pred, target, denom } => {
                    let p = &self.nodes[pred.0].value;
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
                    acc(&mut g, *pred, d);
                }
            }
        }
    }
}

fn acc(g: &mut [Option<Matrix>], v: Var, d: Matrix) {
    match &mut g[v.0] {
        Some(existing) => existing.add_assign(&d),
        slot @ None => *slot = Some(d),
    }
}
