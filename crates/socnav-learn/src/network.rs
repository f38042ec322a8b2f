//! CrowdNav's value networks on the robot-centred joint state, with PyTorch's parameter
//! names: CADRL (one MLP per human, minimum over humans), LSTM-RL (an LSTM over humans
//! sorted by decreasing distance), SARL (pairwise embedding, attention pooling with the
//! crowd's mean embedding, value head) and LM-SARL (SARL with a local map per human).

use crate::state::{JOINT_DIM, LocalMap, SELF_DIM, StateBatch, StateEncoding};
use serde::{Deserialize, Serialize};
use socnav_nn::{Lstm, Matrix, Mlp, ParamSet, SplitMix64, Tape, TapePool, Var};
use socnav_sim::Kinematics;

/// The value-network families.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetKind {
    /// Chen et al. 2017: `13 -> 150 -> 100 -> 100 -> 1` per human, min over humans.
    Cadrl,
    /// Everett et al. 2018: LSTM(13 -> 50) over humans + self state -> MLP.
    LstmRl,
    /// Chen et al. 2019: self-attention pooling over humans.
    Sarl,
    /// SARL with a 4 x 4 x 3 local map per human.
    LmSarl,
}

socnav_sim::impl_from_name!(NetKind, "policy");

impl NetKind {
    /// Every family.
    pub const ALL: [NetKind; 4] = [
        NetKind::Cadrl,
        NetKind::LstmRl,
        NetKind::Sarl,
        NetKind::LmSarl,
    ];

    /// The CLI / file name (`cadrl`, `lstm_rl`, `sarl`, `lm_sarl`).
    pub fn name(self) -> &'static str {
        match self {
            NetKind::Cadrl => "cadrl",
            NetKind::LstmRl => "lstm_rl",
            NetKind::Sarl => "sarl",
            NetKind::LmSarl => "lm_sarl",
        }
    }

    /// Whether CrowdNav trains it against a whole crowd (CADRL trains with one human).
    pub fn multiagent(self) -> bool {
        !matches!(self, NetKind::Cadrl)
    }

    /// How this network wants its states encoded.
    pub fn encoding(self, kinematics: Kinematics) -> StateEncoding {
        StateEncoding {
            kinematics,
            sort_by_distance: self == NetKind::LstmRl,
            local_map: (self == NetKind::LmSarl).then_some(LocalMap::CROWDNAV),
        }
    }
}

#[derive(Clone, Debug)]
enum Arch {
    Cadrl {
        value: Mlp,
    },
    LstmRl {
        lstm: Lstm,
        mlp: Mlp,
    },
    Sarl {
        mlp1: Mlp,
        mlp2: Mlp,
        attention: Mlp,
        mlp3: Mlp,
    },
}

/// A value network and its parameters.
#[derive(Clone, Debug)]
pub struct ValueNetwork {
    kind: NetKind,
    encoding: StateEncoding,
    arch: Arch,
    /// The weights (PyTorch `state_dict` names).
    pub params: ParamSet,
}

/// The result of a forward pass.
#[derive(Clone, Copy, Debug)]
pub struct Forward {
    /// `[batch, 1]` values (CADRL: the minimum over the sample's humans).
    pub value: Var,
    /// SARL's `[rows, 1]` attention weights.
    pub attention: Option<Var>,
}

impl ValueNetwork {
    /// A freshly initialised network (PyTorch's default init, from `seed`).
    pub fn new(kind: NetKind, kinematics: Kinematics, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let mut p = ParamSet::new();
        let encoding = kind.encoding(kinematics);
        let width = encoding.row_width();
        let arch = match kind {
            NetKind::Cadrl => Arch::Cadrl {
                value: Mlp::new(
                    &mut p,
                    "value_network",
                    JOINT_DIM,
                    &[150, 100, 100, 1],
                    false,
                    &mut rng,
                ),
            },
            NetKind::LstmRl => {
                let mlp = Mlp::new(
                    &mut p,
                    "mlp",
                    SELF_DIM + 50,
                    &[150, 100, 100, 1],
                    false,
                    &mut rng,
                );
                let lstm = Lstm::new(&mut p, "lstm", JOINT_DIM, 50, &mut rng);
                Arch::LstmRl { lstm, mlp }
            }
            NetKind::Sarl | NetKind::LmSarl => {
                sarl_arch(&mut p, width, &SarlSizes::default(), &mut rng)
            }
        };
        Self {
            kind,
            encoding,
            arch,
            params: p,
        }
    }

    /// A SARL-shaped network with other layer sizes (the reward predictor's
    /// embedding / attention / prediction modules are SARL's modules).
    pub fn sarl_sized(kinematics: Kinematics, sizes: &SarlSizes, seed: u64) -> Self {
        let mut rng = SplitMix64::new(seed);
        let mut p = ParamSet::new();
        let encoding = NetKind::Sarl.encoding(kinematics);
        let arch = sarl_arch(&mut p, encoding.row_width(), sizes, &mut rng);
        Self {
            kind: NetKind::Sarl,
            encoding,
            arch,
            params: p,
        }
    }

    /// The family.
    pub fn kind(&self) -> NetKind {
        self.kind
    }

    /// The state encoding the network expects.
    pub fn encoding(&self) -> &StateEncoding {
        &self.encoding
    }

    /// Multiply-adds of one forward pass over `batch` samples of `humans` humans each, as
    /// computed (`socnav bench policy` turns it into GFLOP/s).
    pub fn macs(&self, batch: usize, humans: usize) -> usize {
        let rows = batch * humans;
        match &self.arch {
            Arch::Cadrl { value } => rows * value.macs_per_row(),
            Arch::LstmRl { lstm, mlp } => {
                rows * 4 * lstm.hidden * (lstm.input + lstm.hidden) + batch * mlp.macs_per_row()
            }
            Arch::Sarl {
                mlp1,
                mlp2,
                attention,
                mlp3,
            } => {
                // The attention's first layer multiplies the crowd half of its input once
                // per sample (see `forward`).
                let crowd = mlp1.output() * attention.layers()[0].output;
                rows * (mlp1.macs_per_row() + mlp2.macs_per_row() + attention.macs_per_row()
                    - crowd)
                    + batch * (crowd + mlp3.macs_per_row())
            }
        }
    }

    /// Records a forward pass of `batch` on `tape` (which must read `self.params`).
    pub fn forward(&self, tape: &mut Tape<'_>, batch: &StateBatch) -> Forward {
        let groups = &batch.groups;
        let x = tape.input(batch.rows.clone());
        let firsts: Vec<Option<usize>> = (0..groups.batch())
            .map(|b| Some(groups.range(b).start))
            .collect();
        match &self.arch {
            Arch::Cadrl { value } => {
                let x = if batch.rows.cols == JOINT_DIM {
                    x
                } else {
                    tape.slice(x, 0, JOINT_DIM)
                };
                let per_human = value.forward(tape, x);
                Forward {
                    value: tape.group_min(per_human, groups),
                    attention: None,
                }
            }
            Arch::LstmRl { lstm, mlp } => {
                let max_len = (0..groups.batch())
                    .map(|b| groups.range(b).len())
                    .max()
                    .unwrap_or(0);
                let uneven = (0..groups.batch()).any(|b| groups.range(b).len() != max_len);
                let mut steps = Vec::with_capacity(max_len);
                let mut masks = Vec::with_capacity(max_len);
                for t in 0..max_len {
                    // Front padding: a sample with L humans starts at step max_len - L.
                    let rows: Vec<Option<usize>> = (0..groups.batch())
                        .map(|b| {
                            let r = groups.range(b);
                            let pad = max_len - r.len();
                            (t >= pad).then(|| r.start + t - pad)
                        })
                        .collect();
                    if uneven {
                        let mut m = Matrix::zeros(rows.len(), lstm.hidden);
                        for (i, r) in rows.iter().enumerate() {
                            if r.is_some() {
                                m.row_mut(i).iter_mut().for_each(|v| *v = 1.0);
                            }
                        }
                        masks.push(tape.input(m));
                    }
                    let xt = tape.gather(x, rows);
                    steps.push(if batch.rows.cols == JOINT_DIM {
                        xt
                    } else {
                        tape.slice(xt, 0, JOINT_DIM)
                    });
                }
                let h = lstm.forward(tape, &steps, uneven.then_some(&masks[..]));
                let first = tape.gather(x, firsts);
                let self_state = tape.slice(first, 0, SELF_DIM);
                let joint = tape.concat(&[self_state, h]);
                Forward {
                    value: mlp.forward(tape, joint),
                    attention: None,
                }
            }
            Arch::Sarl {
                mlp1,
                mlp2,
                attention,
                mlp3,
            } => {
                let e1 = mlp1.forward(tape, x);
                let e2 = mlp2.forward(tape, e1);
                // attention([e1, mean(e1)]): the first layer's product is split by input
                // columns, so the crowd's part is computed once per sample, not per human.
                let mean = tape.group_mean(e1, groups);
                let first = attention.layers()[0];
                let own = tape.linear_cols(e1, first.w, Some(first.b), 0);
                let crowd = tape.linear_cols(mean, first.w, None, e1_width(mlp1));
                let crowd = tape.broadcast(crowd, groups);
                let pre = tape.add(own, crowd);
                let scores = attention.forward_after_first(tape, pre);
                let weights = tape.group_softmax(scores, groups);
                let pooled = tape.group_weighted_sum(e2, weights, groups);
                let first = tape.gather(x, firsts);
                let self_state = tape.slice(first, 0, SELF_DIM);
                let joint = tape.concat(&[self_state, pooled]);
                Forward {
                    value: mlp3.forward(tape, joint),
                    attention: Some(weights),
                }
            }
        }
    }

    /// The value of every sample, and SARL's
    /// attention weights per row.
    pub fn values(&self, batch: &StateBatch) -> (Vec<f32>, Option<Vec<f32>>) {
        self.values_pooled(batch, &mut TapePool::default())
    }

    /// As [`ValueNetwork::values`], allocating from (and returning buffers to) `pool`.
    pub fn values_pooled(
        &self,
        batch: &StateBatch,
        pool: &mut TapePool,
    ) -> (Vec<f32>, Option<Vec<f32>>) {
        let mut tape = Tape::with_pool(&self.params, std::mem::take(pool));
        let out = self.forward(&mut tape, batch);
        let values = tape.value(out.value).data.clone();
        let attention = out.attention.map(|a| tape.value(a).data.clone());
        *pool = tape.into_pool();
        (values, attention)
    }
}

/// Layer widths of a SARL-shaped network (CrowdNav's by default). The last widths of
/// `attention` and `value` must be 1.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SarlSizes {
    /// Per-human embedding (`mlp1`), ReLU after every layer.
    pub embedding: Vec<usize>,
    /// Per-human features that get pooled (`mlp2`).
    pub features: Vec<usize>,
    /// Attention scorer on `[embedding, crowd mean embedding]`.
    pub attention: Vec<usize>,
    /// Head on `[self state, pooled features]` (`mlp3`).
    pub value: Vec<usize>,
}

impl Default for SarlSizes {
    fn default() -> Self {
        Self {
            embedding: vec![150, 100],
            features: vec![100, 50],
            attention: vec![100, 100, 1],
            value: vec![150, 100, 100, 1],
        }
    }
}

impl SarlSizes {
    /// Checks that every module has layers of positive width and scalar outputs where
    /// needed; the error names the module.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("embedding", &self.embedding),
            ("features", &self.features),
            ("attention", &self.attention),
            ("value", &self.value),
        ] {
            if v.is_empty() || v.iter().any(|&w| w == 0 || w > 4096) {
                return Err(format!(
                    "{name} sizes {v:?}: need at least one layer, each width in 1..=4096"
                ));
            }
        }
        for (name, v) in [("attention", &self.attention), ("value", &self.value)] {
            if v.last() != Some(&1) {
                return Err(format!("{name} sizes {v:?}: the last width must be 1"));
            }
        }
        Ok(())
    }
}

fn sarl_arch(p: &mut ParamSet, width: usize, sizes: &SarlSizes, rng: &mut SplitMix64) -> Arch {
    let e = *sizes.embedding.last().expect("validated sizes");
    let f = *sizes.features.last().expect("validated sizes");
    Arch::Sarl {
        mlp1: Mlp::new(p, "mlp1", width, &sizes.embedding, true, rng),
        mlp2: Mlp::new(p, "mlp2", e, &sizes.features, false, rng),
        attention: Mlp::new(p, "attention", 2 * e, &sizes.attention, false, rng),
        mlp3: Mlp::new(p, "mlp3", f + SELF_DIM, &sizes.value, false, rng),
    }
}

fn e1_width(mlp1: &Mlp) -> usize {
    mlp1.output()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_counts_match_crowdnav() {
        let count = |k| {
            ValueNetwork::new(k, Kinematics::Holonomic, 0)
                .params
                .num_scalars()
        };
        assert_eq!(count(NetKind::Sarl), 96_502);
        // CADRL: 13*150+150 + 150*100+100 + 100*100+100 + 100+1
        assert_eq!(count(NetKind::Cadrl), 2100 + 15_100 + 10_100 + 101);
        // LSTM-RL: 4*50*(13+50) + 2*200 + MLP 56 -> 150 -> 100 -> 100 -> 1
        assert_eq!(
            count(NetKind::LstmRl),
            4 * 50 * 63 + 400 + 8550 + 15_100 + 10_100 + 101
        );
        assert_eq!(count(NetKind::LmSarl), 96_502 + 48 * 150);
    }

    #[test]
    fn sarl_flop_count_matches_the_spec_with_the_split_attention() {
        let n = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0);
        // spec: 55.7 MFLOP for 81 actions x 5 humans with the unsplit attention layer;
        // splitting saves 100 x 100 multiply-adds for each of 405 rows but 81.
        let unsplit = 405 * (16_950 + 15_000 + 30_100) + 81 * 33_500;
        assert_eq!(2 * unsplit, 55_687_500); // 55.7 MFLOP
        assert_eq!(n.macs(81, 5), unsplit - (405 - 81) * 10_000);
    }

    #[test]
    fn pytorch_names_are_used() {
        let n = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0);
        for name in [
            "mlp1.0.weight",
            "mlp1.2.bias",
            "mlp2.2.weight",
            "attention.4.weight",
            "mlp3.6.bias",
        ] {
            assert!(n.params.find(name).is_some(), "{name}");
        }
        let l = ValueNetwork::new(NetKind::LstmRl, Kinematics::Holonomic, 0);
        assert!(
            l.params.find("lstm.weight_hh_l0").is_some() && l.params.find("mlp.6.weight").is_some()
        );
    }
}
