//! Mapping CLI policy names to socnav-learn's networks; loading a trained model is
//! [`socnav_learn::policy_loader`]'s job.

use crate::cli::{LearnedPolicy, PolicyName};
use socnav_learn::NetKind;

/// The network family of a learnable policy.
pub fn kind(p: LearnedPolicy) -> NetKind {
    match p {
        LearnedPolicy::Cadrl => NetKind::Cadrl,
        LearnedPolicy::LstmRl => NetKind::LstmRl,
        LearnedPolicy::Sarl => NetKind::Sarl,
        LearnedPolicy::LmSarl => NetKind::LmSarl,
    }
}

/// The family of an `eval` policy name, if it is a learned one.
pub fn eval_kind(p: PolicyName) -> Option<NetKind> {
    match p {
        PolicyName::Orca | PolicyName::Linear => None,
        PolicyName::Cadrl => Some(NetKind::Cadrl),
        PolicyName::LstmRl => Some(NetKind::LstmRl),
        PolicyName::Sarl => Some(NetKind::Sarl),
        PolicyName::LmSarl => Some(NetKind::LmSarl),
    }
}
