//! Reverse-mode automatic differentiation over row-major matrices.
//!
//! A [`Tape`] records every operation of one forward pass; [`Tape::backward`] walks it in
//! reverse and accumulates parameter gradients. The operation set is exactly what the
//! navigation networks need: linear layers, pointwise activations, column concatenation
//! and slicing, row gathers, and *group* operations over variable-size row groups (one
//! group of rows per sample, e.g. one row per human), so crowds of any size batch without
//! padding.

use crate::matrix::{Matrix, gemm, gemm_xwt_cols};
use crate::params::{ParamId, ParamSet};
use std::sync::Arc;

mod backward;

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
            assert!(*s > 0, "a row group (sample) must have at least one row");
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
    Linear {
        x: Var,
        w: ParamId,
        b: ParamId,
        relu: bool,
    },
    LinearCols {
        x: Var,
        w: ParamId,
        b: Option<ParamId>,
        start: usize,
    },
    Relu(Var),
    Sigmoid(Var),
    Tanh(Var),
    Add(Var, Var),
    Sub(Var, Var),
    Mul(Var, Var),
    Concat(Vec<Var>),
    Slice {
        x: Var,
        start: usize,
    },
    Gather {
        x: Var,
        rows: Vec<Option<usize>>,
    },
    GroupMean {
        x: Var,
        groups: Arc<Groups>,
    },
    Broadcast {
        x: Var,
        groups: Arc<Groups>,
    },
    GroupSoftmax {
        x: Var,
        groups: Arc<Groups>,
    },
    GroupMin {
        x: Var,
        argmin: Vec<usize>,
    },
    GroupWeightedSum {
        x: Var,
        w: Var,
        groups: Arc<Groups>,
    },
    Mse {
        pred: Var,
        target: Vec<f32>,
        denom: f32,
    },
    GroupSum {
        x: Var,
        groups: Arc<Groups>,
    },
    BceLogits {
        logits: Var,
        labels: Vec<f32>,
        denom: f32,
    },
}

#[derive(Debug)]
struct Node {
    value: Matrix,
    op: Op,
    /// Whether the value depends on a parameter (gradients flow only through such nodes).
    grad: bool,
}

/// One forward pass over the parameters `params`.
#[derive(Debug)]
pub struct Tape<'p> {
    params: &'p ParamSet,
    nodes: Vec<Node>,
    pool: Vec<Vec<f32>>,
}

/// Recycled matrix buffers, carried from one tape to the next so repeated passes of the
/// same network allocate nothing (large buffers would otherwise go back to the OS on
/// every pass and fault in again).
#[derive(Debug, Default)]
pub struct TapePool(Vec<Vec<f32>>);

impl Clone for TapePool {
    /// A clone starts empty: buffers are scratch space, not state.
    fn clone(&self) -> Self {
        TapePool::default()
    }
}

/// A zero matrix from the pool (reusing a recycled buffer when there is one).
fn alloc(pool: &mut Vec<Vec<f32>>, rows: usize, cols: usize) -> Matrix {
    let mut data = pool.pop().unwrap_or_default();
    data.clear();
    data.resize(rows * cols, 0.0);
    Matrix { rows, cols, data }
}

/// A matrix from the pool whose every element the caller is about to overwrite: a recycled
/// buffer keeps its old values (no zeroing pass), so only use it when nothing reads them
/// (element-wise outputs, `gemm` with `beta = 0`).
fn alloc_overwritten(pool: &mut Vec<Vec<f32>>, rows: usize, cols: usize) -> Matrix {
    let mut data = pool.pop().unwrap_or_default();
    data.truncate(rows * cols);
    data.resize(rows * cols, 0.0);
    Matrix { rows, cols, data }
}

fn map(pool: &mut Vec<Vec<f32>>, x: &Matrix, f: impl Fn(f32) -> f32) -> Matrix {
    let mut y = alloc_overwritten(pool, x.rows, x.cols);
    for (o, &v) in y.data.iter_mut().zip(&x.data) {
        *o = f(v);
    }
    y
}

fn zip(pool: &mut Vec<Vec<f32>>, a: &Matrix, b: &Matrix, f: impl Fn(f32, f32) -> f32) -> Matrix {
    assert_eq!(
        (a.rows, a.cols),
        (b.rows, b.cols),
        "element-wise operands differ in shape"
    );
    let mut y = alloc_overwritten(pool, a.rows, a.cols);
    for ((o, &x), &v) in y.data.iter_mut().zip(&a.data).zip(&b.data) {
        *o = f(x, v);
    }
    y
}

impl<'p> Tape<'p> {
    /// A tape reading parameters from `params`.
    pub fn new(params: &'p ParamSet) -> Self {
        Self::with_pool(params, TapePool::default())
    }

    /// A tape that allocates from buffers recycled by an earlier tape.
    pub fn with_pool(params: &'p ParamSet, pool: TapePool) -> Self {
        Self {
            params,
            nodes: Vec::with_capacity(64),
            pool: pool.0,
        }
    }

    /// Ends the tape and keeps its buffers for the next one (in allocation order, so the
    /// next pass of the same network gets each buffer back at the same place).
    pub fn into_pool(mut self) -> TapePool {
        // Buffers this pass did not use stay at the bottom (a few, not an ever-growing
        // pile: every pass brings one extra buffer, its input); this pass's buffers go on
        // top, so the next pass pops them first.
        let mut pool = std::mem::take(&mut self.pool);
        pool.truncate(16);
        pool.extend(self.nodes.drain(..).rev().map(|n| n.value.data));
        TapePool(pool)
    }

    fn push(&mut self, value: Matrix, op: Op) -> Var {
        let g = |v: &Var| self.nodes[v.0].grad;
        let grad = match &op {
            Op::Leaf => false,
            Op::Linear { .. } | Op::LinearCols { .. } => true,
            Op::Relu(x) | Op::Sigmoid(x) | Op::Tanh(x) => g(x),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) => g(a) || g(b),
            Op::Concat(parts) => parts.iter().any(g),
            Op::Slice { x, .. } | Op::Gather { x, .. } | Op::GroupMin { x, .. } => g(x),
            Op::GroupMean { x, .. } | Op::Broadcast { x, .. } | Op::GroupSoftmax { x, .. } => g(x),
            Op::GroupWeightedSum { x, w, .. } => g(x) || g(w),
            Op::Mse { pred, .. } => g(pred),
            Op::GroupSum { x, .. } => g(x),
            Op::BceLogits { logits, .. } => g(logits),
        };
        self.nodes.push(Node { value, op, grad });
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
        self.linear_impl(x, w, b, false)
    }

    /// `max(x W^T + b, 0)` in one operation (one pass over the output, one buffer).
    pub fn linear_relu(&mut self, x: Var, w: ParamId, b: ParamId) -> Var {
        self.linear_impl(x, w, b, true)
    }

    fn linear_impl(&mut self, x: Var, w: ParamId, b: ParamId, relu: bool) -> Var {
        let (wm, bm) = (self.params.get(w), self.params.get(b));
        let xm = &self.nodes[x.0].value;
        assert_eq!(xm.cols, wm.cols, "linear input width");
        // Start from the bias rows (no zeroing pass), then accumulate the product.
        let mut data = self.pool.pop().unwrap_or_default();
        data.clear();
        for _ in 0..xm.rows {
            data.extend_from_slice(&bm.data);
        }
        let mut y = Matrix {
            rows: xm.rows,
            cols: wm.rows,
            data,
        };
        gemm(1.0, xm, false, wm, true, 1.0, &mut y);
        if relu {
            y.data.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        self.push(y, Op::Linear { x, w, b, relu })
    }

    /// `x W[:, start..start + width(x)]^T (+ b)`: a linear layer through a window of its
    /// weight's input columns, for layers whose input is a concatenation whose parts are
    /// cheaper to multiply apart (SARL's attention: per-human part and per-crowd part).
    pub fn linear_cols(&mut self, x: Var, w: ParamId, b: Option<ParamId>, start: usize) -> Var {
        let wm = self.params.get(w);
        let xm = &self.nodes[x.0].value;
        assert!(
            start + xm.cols <= wm.cols,
            "linear_cols window out of range"
        );
        let mut y = alloc(&mut self.pool, xm.rows, wm.rows);
        if let Some(b) = b {
            let bm = self.params.get(b);
            for r in 0..y.rows {
                y.row_mut(r).copy_from_slice(&bm.data);
            }
        }
        gemm_xwt_cols(xm, wm, start..start + xm.cols, 1.0, &mut y);
        self.push(y, Op::LinearCols { x, w, b, start })
    }

    /// max(x, 0).
    pub fn relu(&mut self, x: Var) -> Var {
        let y = map(&mut self.pool, &self.nodes[x.0].value, |v| v.max(0.0));
        self.push(y, Op::Relu(x))
    }

    /// Logistic sigmoid.
    pub fn sigmoid(&mut self, x: Var) -> Var {
        let y = map(&mut self.pool, &self.nodes[x.0].value, |v| {
            1.0 / (1.0 + (-v).exp())
        });
        self.push(y, Op::Sigmoid(x))
    }

    /// Hyperbolic tangent.
    pub fn tanh(&mut self, x: Var) -> Var {
        let y = map(&mut self.pool, &self.nodes[x.0].value, f32::tanh);
        self.push(y, Op::Tanh(x))
    }

    /// a + b (same shape).
    pub fn add(&mut self, a: Var, b: Var) -> Var {
        let y = zip(
            &mut self.pool,
            &self.nodes[a.0].value,
            &self.nodes[b.0].value,
            |x, y| x + y,
        );
        self.push(y, Op::Add(a, b))
    }

    /// a - b (same shape).
    pub fn sub(&mut self, a: Var, b: Var) -> Var {
        let y = zip(
            &mut self.pool,
            &self.nodes[a.0].value,
            &self.nodes[b.0].value,
            |x, y| x - y,
        );
        self.push(y, Op::Sub(a, b))
    }

    /// a * b element-wise (same shape).
    pub fn mul(&mut self, a: Var, b: Var) -> Var {
        let y = zip(
            &mut self.pool,
            &self.nodes[a.0].value,
            &self.nodes[b.0].value,
            |x, y| x * y,
        );
        self.push(y, Op::Mul(a, b))
    }

    /// Columns of all parts side by side (same row count).
    pub fn concat(&mut self, parts: &[Var]) -> Var {
        let rows = self.nodes[parts[0].0].value.rows;
        let cols: usize = parts.iter().map(|p| self.nodes[p.0].value.cols).sum();
        let mut y = alloc(&mut self.pool, rows, cols);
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
        let mut y = alloc(&mut self.pool, m.rows, width);
        for r in 0..m.rows {
            y.row_mut(r)
                .copy_from_slice(&m.row(r)[start..start + width]);
        }
        self.push(y, Op::Slice { x, start })
    }

    /// Row `rows[i]` of `x` as row `i` (a zero row for `None`).
    pub fn gather(&mut self, x: Var, rows: Vec<Option<usize>>) -> Var {
        let m = &self.nodes[x.0].value;
        let mut y = alloc(&mut self.pool, rows.len(), m.cols);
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
        let mut y = alloc(&mut self.pool, groups.batch(), m.cols);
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
        let mut y = alloc(&mut self.pool, groups.rows(), m.cols);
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
        let mut y = alloc(&mut self.pool, m.rows, 1);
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
        assert_eq!(
            (m.rows, m.cols),
            (groups.rows(), 1),
            "group_min takes one column"
        );
        let mut argmin = Vec::with_capacity(groups.batch());
        let mut y = alloc(&mut self.pool, groups.batch(), 1);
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
        let mut y = alloc(&mut self.pool, groups.batch(), xm.cols);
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
        let loss = p
            .data
            .iter()
            .zip(&target)
            .map(|(a, t)| (a - t) * (a - t))
            .sum::<f32>()
            / denom;
        self.push(
            Matrix::scalar(loss),
            Op::Mse {
                pred,
                target,
                denom,
            },
        )
    }

    /// Per-group sum of rows: `[rows, c] -> [batch, c]` (e.g. a trajectory segment's summed
    /// predicted reward).
    pub fn group_sum(&mut self, x: Var, groups: &Arc<Groups>) -> Var {
        let m = &self.nodes[x.0].value;
        assert_eq!(m.rows, groups.rows(), "group_sum rows");
        let mut y = alloc(&mut self.pool, groups.batch(), m.cols);
        for b in 0..groups.batch() {
            let range = groups.range(b);
            let out = y.row_mut(b);
            for r in range {
                for (o, v) in out.iter_mut().zip(m.row(r)) {
                    *o += v;
                }
            }
        }
        self.push(
            y,
            Op::GroupSum {
                x,
                groups: groups.clone(),
            },
        )
    }

    /// Binary cross-entropy of `sigmoid(logits)` against `labels` in [0, 1], summed and
    /// divided by `denom` (`torch.nn.BCEWithLogitsLoss` when `denom` is the count), in the
    /// stable form `max(z, 0) - z y + ln(1 + e^-|z|)`.
    pub fn bce_with_logits(&mut self, logits: Var, labels: Vec<f32>, denom: f32) -> Var {
        let z = &self.nodes[logits.0].value;
        assert_eq!(z.len(), labels.len(), "bce label count");
        let loss = z
            .data
            .iter()
            .zip(&labels)
            .map(|(&z, &y)| z.max(0.0) - z * y + (-z.abs()).exp().ln_1p())
            .sum::<f32>()
            / denom;
        self.push(
            Matrix::scalar(loss),
            Op::BceLogits {
                logits,
                labels,
                denom,
            },
        )
    }
}
