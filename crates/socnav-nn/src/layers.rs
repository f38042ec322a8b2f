//! Layers built from tape operations, with PyTorch's parameter names and default
//! initialisation: `Linear`, `Mlp` (CrowdNav's `mlp()` helper: Linear layers with ReLU
//! between) and a single-layer `Lstm`.

use crate::matrix::Matrix;
use crate::params::{ParamId, ParamSet, SplitMix64};
use crate::tape::{Tape, Var};

/// A fully connected layer `y = x W^T + b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Linear {
    /// Weight `[out, in]`.
    pub w: ParamId,
    /// Bias `[out]`.
    pub b: ParamId,
    /// Input width.
    pub input: usize,
    /// Output width.
    pub output: usize,
}

impl Linear {
    /// Registers `{name}.weight` and `{name}.bias`, initialised as `torch.nn.Linear`
    /// (U(-1/sqrt(in), 1/sqrt(in)) for both).
    pub fn new(
        params: &mut ParamSet,
        name: &str,
        input: usize,
        output: usize,
        rng: &mut SplitMix64,
    ) -> Self {
        let w = params.add(&format!("{name}.weight"), output, input, false);
        let b = params.add(&format!("{name}.bias"), 1, output, true);
        let bound = 1.0 / (input as f32).sqrt();
        params.init_uniform(w, bound, rng);
        params.init_uniform(b, bound, rng);
        Self {
            w,
            b,
            input,
            output,
        }
    }

    /// Applies the layer.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Var {
        tape.linear(x, self.w, self.b)
    }
}

/// CrowdNav's `mlp(input_dim, dims, last_relu)`: Linear layers with ReLU between, and
/// after the last one only when `last_relu`. Names follow `nn.Sequential`: `{name}.0`,
/// `{name}.2`, ... (ReLUs occupy the odd indices).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mlp {
    layers: Vec<Linear>,
    last_relu: bool,
}

impl Mlp {
    /// Registers the layers.
    pub fn new(
        params: &mut ParamSet,
        name: &str,
        input: usize,
        dims: &[usize],
        last_relu: bool,
        rng: &mut SplitMix64,
    ) -> Self {
        let mut layers = Vec::with_capacity(dims.len());
        let mut width = input;
        for (i, &d) in dims.iter().enumerate() {
            layers.push(Linear::new(
                params,
                &format!("{name}.{}", 2 * i),
                width,
                d,
                rng,
            ));
            width = d;
        }
        Self { layers, last_relu }
    }

    /// Output width.
    pub fn output(&self) -> usize {
        self.layers.last().map_or(0, |l| l.output)
    }

    /// Input width.
    pub fn input(&self) -> usize {
        self.layers.first().map_or(0, |l| l.input)
    }

    /// Applies the layers.
    pub fn forward(&self, tape: &mut Tape<'_>, mut x: Var) -> Var {
        let n = self.layers.len();
        for (i, layer) in self.layers.iter().enumerate() {
            x = if i + 1 < n || self.last_relu {
                tape.linear_relu(x, layer.w, layer.b)
            } else {
                layer.forward(tape, x)
            };
        }
        x
    }

    /// The layers.
    pub fn layers(&self) -> &[Linear] {
        &self.layers
    }

    /// Applies the layers after the first to `h`, the first layer's output before its
    /// activation (for a first layer computed in parts with [`Tape::linear_cols`]).
    pub fn forward_after_first(&self, tape: &mut Tape<'_>, mut h: Var) -> Var {
        let n = self.layers.len();
        if n > 1 || self.last_relu {
            h = tape.relu(h);
        }
        for (i, layer) in self.layers.iter().enumerate().skip(1) {
            h = if i + 1 < n || self.last_relu {
                tape.linear_relu(h, layer.w, layer.b)
            } else {
                layer.forward(tape, h)
            };
        }
        h
    }

    /// Multiply-adds per input row (for FLOP accounting).
    pub fn macs_per_row(&self) -> usize {
        self.layers.iter().map(|l| l.input * l.output).sum()
    }
}

/// A single-layer LSTM (`torch.nn.LSTM(input, hidden, batch_first=True)`), gates in
/// PyTorch's order i, f, g, o.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lstm {
    w_ih: ParamId,
    w_hh: ParamId,
    b_ih: ParamId,
    b_hh: ParamId,
    /// Input width.
    pub input: usize,
    /// Hidden width.
    pub hidden: usize,
}

impl Lstm {
    /// Registers `{name}.weight_ih_l0`, `weight_hh_l0`, `bias_ih_l0`, `bias_hh_l0`,
    /// initialised U(-1/sqrt(hidden), 1/sqrt(hidden)) as PyTorch does.
    pub fn new(
        params: &mut ParamSet,
        name: &str,
        input: usize,
        hidden: usize,
        rng: &mut SplitMix64,
    ) -> Self {
        let w_ih = params.add(&format!("{name}.weight_ih_l0"), 4 * hidden, input, false);
        let w_hh = params.add(&format!("{name}.weight_hh_l0"), 4 * hidden, hidden, false);
        let b_ih = params.add(&format!("{name}.bias_ih_l0"), 1, 4 * hidden, true);
        let b_hh = params.add(&format!("{name}.bias_hh_l0"), 1, 4 * hidden, true);
        let bound = 1.0 / (hidden as f32).sqrt();
        for id in [w_ih, w_hh, b_ih, b_hh] {
            params.init_uniform(id, bound, rng);
        }
        Self {
            w_ih,
            w_hh,
            b_ih,
            b_hh,
            input,
            hidden,
        }
    }

    /// Runs the LSTM over a sequence given as one `[batch, input]` variable per time step,
    /// from zero state. `masks[t]` (a `[batch, hidden]` 0/1 input, optional) keeps a
    /// sample's state unchanged at steps where it has no element (front padding for
    /// sequences of different lengths). Returns the final hidden state `[batch, hidden]`.
    pub fn forward(&self, tape: &mut Tape<'_>, steps: &[Var], masks: Option<&[Var]>) -> Var {
        let batch = tape.value(steps[0]).rows;
        let hd = self.hidden;
        let mut h = tape.input(Matrix::zeros(batch, hd));
        let mut c = tape.input(Matrix::zeros(batch, hd));
        for (t, &x) in steps.iter().enumerate() {
            let gi = tape.linear(x, self.w_ih, self.b_ih);
            let gh = tape.linear(h, self.w_hh, self.b_hh);
            let gates = tape.add(gi, gh);
            let i = tape.slice(gates, 0, hd);
            let f = tape.slice(gates, hd, hd);
            let g = tape.slice(gates, 2 * hd, hd);
            let o = tape.slice(gates, 3 * hd, hd);
            let (i, f, g, o) = (
                tape.sigmoid(i),
                tape.sigmoid(f),
                tape.tanh(g),
                tape.sigmoid(o),
            );
            let fc = tape.mul(f, c);
            let ig = tape.mul(i, g);
            let c_new = tape.add(fc, ig);
            let tc = tape.tanh(c_new);
            let h_new = tape.mul(o, tc);
            match masks {
                Some(m) => {
                    // state = prev + mask * (new - prev)
                    let dc = tape.sub(c_new, c);
                    let dc = tape.mul(m[t], dc);
                    c = tape.add(c, dc);
                    let dh = tape.sub(h_new, h);
                    let dh = tape.mul(m[t], dh);
                    h = tape.add(h, dh);
                }
                None => {
                    c = c_new;
                    h = h_new;
                }
            }
        }
        h
    }
}
