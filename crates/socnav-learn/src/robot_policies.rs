//! The robot an evaluation runs, chosen by name: CrowdNav's ORCA robot, the straight-line
//! robot, or a trained value network from its model file. [`RobotPolicySpec`] is what a
//! front end parses its inputs into (the CLI's `socnav eval` flags, Python keywords), and
//! [`RobotPolicySpec::policies`] checks it once and returns the per-thread policies that
//! `socnav_eval::evaluate` runs, with the discount of the discounted-reward metric. A
//! learned model goes through [`crate::policy_loader::load_policy`], with every
//! check it makes.

use crate::policy_loader::{CROWDNAV_GAMMA, LoadPolicyError, load_policy};
use crate::{LookaheadOrder, NetKind};
use socnav_eval::Policies;
use socnav_policy::{LinearRobot, OrcaRobot, RobotPolicy};
use socnav_sim::EnvConfig;
use std::path::PathBuf;

/// The largest ORCA safety space accepted, metres.
pub const MAX_SAFETY_SPACE: f64 = 10.0;

/// The robots an evaluation can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RobotPolicyKind {
    /// CrowdNav's ORCA robot (RVO2 semantics, with a safety space).
    Orca,
    /// Straight to the goal at v_pref, ignoring humans.
    Linear,
    /// CADRL value network (needs a model file).
    Cadrl,
    /// LSTM-RL value network (needs a model file).
    LstmRl,
    /// SARL value network (needs a model file).
    Sarl,
    /// LM-SARL value network (needs a model file).
    LmSarl,
}

socnav_sim::impl_from_name!(RobotPolicyKind, "policy");

impl RobotPolicyKind {
    /// Every robot, scripted ones first.
    pub const ALL: [RobotPolicyKind; 6] = [
        RobotPolicyKind::Orca,
        RobotPolicyKind::Linear,
        RobotPolicyKind::Cadrl,
        RobotPolicyKind::LstmRl,
        RobotPolicyKind::Sarl,
        RobotPolicyKind::LmSarl,
    ];

    /// The name on the command line and in files (`orca`, `linear`, `cadrl`, `lstm_rl`,
    /// `sarl`, `lm_sarl`).
    pub fn name(self) -> &'static str {
        match self.learned() {
            Some(kind) => kind.name(),
            None if self == RobotPolicyKind::Orca => "orca",
            None => "linear",
        }
    }

    /// The network family of a learned robot; `None` for the scripted ones.
    pub fn learned(self) -> Option<NetKind> {
        match self {
            RobotPolicyKind::Orca | RobotPolicyKind::Linear => None,
            RobotPolicyKind::Cadrl => Some(NetKind::Cadrl),
            RobotPolicyKind::LstmRl => Some(NetKind::LstmRl),
            RobotPolicyKind::Sarl => Some(NetKind::Sarl),
            RobotPolicyKind::LmSarl => Some(NetKind::LmSarl),
        }
    }
}

impl From<NetKind> for RobotPolicyKind {
    fn from(kind: NetKind) -> Self {
        match kind {
            NetKind::Cadrl => RobotPolicyKind::Cadrl,
            NetKind::LstmRl => RobotPolicyKind::LstmRl,
            NetKind::Sarl => RobotPolicyKind::Sarl,
            NetKind::LmSarl => RobotPolicyKind::LmSarl,
        }
    }
}

/// An evaluated robot, as a front end gives it. With the `clap` feature, the robot flags
/// of `socnav eval` (the docs are their help).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct RobotPolicySpec {
    /// Robot policy: orca (CrowdNav's ORCA robot, see --safety-space), linear (straight to
    /// the goal) or a value network from --model (cadrl, lstm_rl, sarl, lm_sarl).
    #[cfg_attr(feature = "clap", arg(long = "policy", id = "policy", value_name = "POLICY", default_value = "orca",
        value_parser = socnav_sim::named_parser::<RobotPolicyKind>()))]
    pub kind: RobotPolicyKind,
    /// Weights of a learned policy (`model.safetensors` from `socnav train`, or a file in
    /// `models/`); required for them, refused for the scripted ones.
    #[cfg_attr(feature = "clap", arg(long, value_name = "FILE"))]
    pub model: Option<PathBuf>,
    /// Reward model of a policy trained with `--reward predictor` (SARL_f):
    /// `reward_model.safetensors` from its run. Its predicted reward replaces CrowdNav's in
    /// the one-step look-ahead, as in training.
    #[cfg_attr(feature = "clap", arg(long, value_name = "FILE", requires = "model"))]
    pub reward_model: Option<PathBuf>,
    /// ORCA robot: extra radius in its solver, metres, in [0, 10] (CrowdNav tests with 0;
    /// its imitation demonstrator uses 0.15).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 0.0))]
    pub safety_space: f64,
    /// Discount of the discounted-reward metric, in (0, 1]. A learned policy's look-ahead
    /// discounts with it too, so for a model it defaults to the gamma saved in the file
    /// (CrowdNav's 0.9 for files that do not record one) and must equal it; for orca and
    /// linear the default is 0.9.
    #[cfg_attr(feature = "clap", arg(long))]
    pub gamma: Option<f64>,
    /// Order of the humans in a value network's look-ahead (only LSTM-RL depends on it):
    /// `network` (default: by decreasing distance, as the LSTM-RL paper says and socnav
    /// trains) or `crowdnav` (the simulator's order, what CrowdNav's code scores; use it to
    /// evaluate LSTM-RL weights trained by CrowdNav as CrowdNav does). Refused for the
    /// scripted robots.
    #[cfg_attr(feature = "clap", arg(long, value_name = "ORDER",
        value_parser = socnav_sim::named_parser::<LookaheadOrder>()))]
    pub lookahead_order: Option<LookaheadOrder>,
}

impl RobotPolicySpec {
    /// The robot `kind` with every other field at its default.
    pub fn new(kind: RobotPolicyKind) -> Self {
        Self {
            kind,
            model: None,
            reward_model: None,
            gamma: None,
            safety_space: 0.0,
            lookahead_order: None,
        }
    }
}

/// A robot specification that cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum RobotPolicyError {
    /// A field is missing, out of range or not used by this robot. `field` is the
    /// [`RobotPolicySpec`] field's name; front ends word it as their own flag or keyword.
    #[error("{field}: {message}")]
    Field {
        /// The field (`model`, `gamma`, `safety_space`, ...).
        field: &'static str,
        /// What is wrong and what is allowed.
        message: String,
    },
    /// The model file cannot be used as asked.
    #[error(transparent)]
    Load(#[from] LoadPolicyError),
}

fn field(field: &'static str, message: String) -> RobotPolicyError {
    RobotPolicyError::Field { field, message }
}

impl RobotPolicySpec {
    /// Checks the specification against `config` and makes the policies (one per worker
    /// thread) with the discount of the discounted-reward metric.
    pub fn policies(&self, config: &EnvConfig) -> Result<Policies<'static>, RobotPolicyError> {
        self.policies_logging(config, false)
    }

    /// As [`RobotPolicySpec::policies`]; with `action_values`, a learned robot's decisions
    /// also report every action's look-ahead value (`PolicyInfo::action_values`, what the
    /// episode viewer shows). The decisions themselves are the same.
    pub fn policies_logging(
        &self,
        config: &EnvConfig,
        action_values: bool,
    ) -> Result<Policies<'static>, RobotPolicyError> {
        if let Some(g) = self.gamma
            && !(g > 0.0 && g <= 1.0)
        {
            return Err(field("gamma", format!("{g}: allowed (0, 1]")));
        }
        if !(self.safety_space.is_finite() && (0.0..=MAX_SAFETY_SPACE).contains(&self.safety_space))
        {
            return Err(field(
                "safety_space",
                format!(
                    "{}: allowed a number in [0, {MAX_SAFETY_SPACE}] m",
                    self.safety_space
                ),
            ));
        }
        let learned_names = "cadrl, lstm_rl, sarl, lm_sarl";
        if let Some(kind) = self.kind.learned() {
            let Some(path) = &self.model else {
                return Err(field(
                    "model",
                    format!(
                        "policy {} needs a model file (weights from `socnav train`, e.g. \
                         models/{}.safetensors)",
                        kind.name(),
                        kind.name()
                    ),
                ));
            };
            let (mut policy, gamma) = load_policy(
                path,
                self.reward_model.as_deref(),
                Some(kind),
                config,
                self.gamma,
            )?;
            policy.lookahead_order = self.lookahead_order.unwrap_or_default();
            policy.log_action_values = action_values;
            return Ok(Policies::cloned(policy, gamma));
        }
        let unused = |name: &'static str| {
            field(
                name,
                format!("only used by learned policies ({learned_names})"),
            )
        };
        if self.model.is_some() {
            return Err(unused("model"));
        }
        if self.reward_model.is_some() {
            return Err(unused("reward_model"));
        }
        if self.lookahead_order.is_some() {
            return Err(unused("lookahead_order"));
        }
        if action_values {
            return Err(unused("log_action_values"));
        }
        let gamma = self.gamma.unwrap_or(CROWDNAV_GAMMA);
        Ok(match self.kind {
            RobotPolicyKind::Orca => {
                let (ss, orca, dt) = (self.safety_space, config.orca.clone(), config.env.time_step);
                Policies::new(gamma, move || {
                    Box::new(OrcaRobot::new(ss, orca.clone(), dt)) as Box<dyn RobotPolicy>
                })
            }
            _ => Policies::cloned(LinearRobot, gamma),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_names_round_trip_and_learned_ones_map_to_their_network_family() {
        for k in RobotPolicyKind::ALL {
            assert_eq!(k.name().parse::<RobotPolicyKind>().unwrap(), k);
            if let Some(net) = k.learned() {
                assert_eq!(RobotPolicyKind::from(net), k);
                assert_eq!(net.name(), k.name());
            }
        }
        let e = "rvo".parse::<RobotPolicyKind>().unwrap_err().to_string();
        assert!(e.contains("orca, linear, cadrl"), "{e}");
    }

    #[test]
    fn bad_specifications_name_the_field_and_what_is_allowed() {
        let config = EnvConfig::default();
        let err = |spec: RobotPolicySpec| spec.policies(&config).err().unwrap().to_string();
        let mut s = RobotPolicySpec::new(RobotPolicyKind::Sarl);
        assert!(err(s.clone()).starts_with("model: policy sarl needs a model file"));
        s.kind = RobotPolicyKind::Orca;
        s.safety_space = f64::NAN;
        assert!(err(s.clone()).starts_with("safety_space: NaN: allowed a number in [0, 10]"));
        s.safety_space = 0.1;
        s.gamma = Some(1.5);
        assert_eq!(err(s.clone()), "gamma: 1.5: allowed (0, 1]");
        s.gamma = None;
        s.lookahead_order = Some(LookaheadOrder::Crowdnav);
        assert!(err(s.clone()).starts_with("lookahead_order: only used by learned policies"));
        s.lookahead_order = None;
        s.model = Some("x.safetensors".into());
        assert!(err(s.clone()).starts_with("model: only used by learned policies"));
        s.model = None;
        let p = s.policies(&config).unwrap();
        assert_eq!(p.gamma(), CROWDNAV_GAMMA);
        assert_eq!(p.make().name(), "orca");
    }
}
