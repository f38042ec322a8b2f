//! DAgger's training recipe as a settings file ([`DaggerSettings`], the
//! `configs/goal/dagger.toml` format): rounds, episodes per map and round, keeping the best
//! round, consequence weighting ([`Consequences`]) and members trained together. Every
//! field is optional, defaulting to the `socnav goal train` flag of the same name
//! (`dagger_rounds` is `--dagger-rounds`), and the flags override the file. Checked once
//! by [`DaggerSettings::validate`], whose errors name the field. A front end's flags
//! over the file are [`DaggerOverrides`].

use crate::consequence::Consequences;
use crate::dagger::{DaggerConfig, MAX_MEMBERS};
use crate::error::{LearnError, check};
use serde::{Deserialize, Serialize};
use socnav_goal::ExpertParams;

/// DAgger settings of the supervised regressor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DaggerSettings {
    /// DAgger rounds after the first fit (0: plain behaviour cloning). Default 0.
    pub dagger_rounds: usize,
    /// Episodes per map and round, at least 1 with rounds. Default 40.
    pub dagger_episodes: usize,
    /// Return the round's regressor that drove best instead of the last. Default false.
    pub dagger_keep_best: bool,
    /// Extra loss weight of consequential frames, in [0, 100] (0: off). Default 0.
    pub dagger_consequence_weight: f64,
    /// How long the tried command is held, seconds, in (0, 5]. Default 0.6.
    pub dagger_consequence_hold: f64,
    /// How long the expert drives on after it, seconds, in (0, 10]. Default 1.6.
    pub dagger_consequence_horizon: f64,
    /// Relabel where the expert's own label collides. Default false.
    pub dagger_consequence_relabel: bool,
    /// The regressor, not the expert, drives on after the held command. Default false.
    pub dagger_consequence_learner: bool,
    /// Regressors trained together, in 1..=32 (more than 1 needs rounds). Default 1.
    pub dagger_members: usize,
    /// Rounds each member drives alone first, in 0..=rounds (needs members > 1). Default 0.
    pub dagger_solo_rounds: usize,
}

impl Default for DaggerSettings {
    fn default() -> Self {
        Self {
            dagger_rounds: 0,
            dagger_episodes: 40,
            dagger_keep_best: false,
            dagger_consequence_weight: 0.0,
            dagger_consequence_hold: 0.6,
            dagger_consequence_horizon: 1.6,
            dagger_consequence_relabel: false,
            dagger_consequence_learner: false,
            dagger_members: 1,
            dagger_solo_rounds: 0,
        }
    }
}

impl DaggerSettings {
    /// The consequence weighting, when `dagger_consequence_weight` is not 0.
    pub fn consequences(&self) -> Option<Consequences> {
        (self.dagger_consequence_weight != 0.0).then_some(Consequences {
            weight: self.dagger_consequence_weight,
            hold: self.dagger_consequence_hold,
            horizon: self.dagger_consequence_horizon,
            relabel: self.dagger_consequence_relabel,
            learner_continues: self.dagger_consequence_learner,
        })
    }

    /// Checks the settings; the error names the field. In order: episodes with rounds,
    /// members without rounds, solo rounds of a single member; then, with rounds, the
    /// consequence weighting, the member count and the solo rounds against the rounds.
    pub fn validate(&self) -> Result<(), LearnError> {
        let rounds = self.dagger_rounds;
        check(
            rounds == 0 || self.dagger_episodes > 0,
            "dagger_episodes",
            self.dagger_episodes,
            "at least 1 with dagger_rounds",
        )?;
        check(
            self.dagger_members == 1 || rounds > 0,
            "dagger_members",
            self.dagger_members,
            "1 without dagger_rounds (to combine models trained apart, use an ensemble)",
        )?;
        check(
            self.dagger_solo_rounds == 0 || self.dagger_members > 1,
            "dagger_solo_rounds",
            self.dagger_solo_rounds,
            "0 with a single member (it always drives alone)",
        )?;
        if rounds == 0 {
            return Ok(());
        }
        if let Some(c) = self.consequences() {
            c.validate()?;
        }
        check(
            (1..=MAX_MEMBERS).contains(&self.dagger_members),
            "dagger_members",
            self.dagger_members,
            "1 to 32 regressors",
        )?;
        check(
            self.dagger_solo_rounds <= rounds,
            "dagger_solo_rounds",
            self.dagger_solo_rounds,
            "0 to the number of DAgger rounds",
        )
    }

    /// The rounds' configuration with `expert` labelling.
    pub fn to_config(&self, expert: ExpertParams) -> DaggerConfig {
        DaggerConfig {
            rounds: self.dagger_rounds,
            episodes: self.dagger_episodes,
            expert,
            keep_best: self.dagger_keep_best,
            consequences: self.consequences(),
            members: self.dagger_members,
            solo_rounds: self.dagger_solo_rounds,
        }
    }
}

/// Values that override a [`DaggerSettings`] file (a front end's flags): each `Some`
/// replaces its field, each `true` switches its field on. With the `clap` feature these
/// are the `--dagger-*` flags of `socnav goal train` (the docs are their help).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct DaggerOverrides {
    /// sl: DAgger rounds after the first fit — the regressor drives, the expert labels the
    /// states it visits, the frames join the training set (0: plain behaviour cloning).
    /// Default 0.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-rounds",
            id = "dagger_rounds",
            value_name = "DAGGER_ROUNDS"
        )
    )]
    pub rounds: Option<usize>,
    /// sl: episodes per map and DAgger round. Default 40.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-episodes",
            id = "dagger_episodes",
            value_name = "DAGGER_EPISODES"
        )
    )]
    pub episodes: Option<usize>,
    /// sl: return the DAgger round's regressor that drove best (each scored on the
    /// episodes it drove; the last one on one more set) instead of the last one.
    #[cfg_attr(
        feature = "clap",
        arg(long = "dagger-keep-best", id = "dagger_keep_best")
    )]
    pub keep_best: bool,
    /// sl: extra loss weight of DAgger frames where the regressor's command, held for
    /// --dagger-consequence-hold and followed by the expert, collides while the expert's
    /// own label does not (consequence weighting after AggreVaTe; 0: off), in [0, 100].
    /// Default 0.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-consequence-weight",
            id = "dagger_consequence_weight",
            value_name = "W"
        )
    )]
    pub consequence_weight: Option<f64>,
    /// sl: how long the tried command is held for --dagger-consequence-weight, seconds, in
    /// (0, 5]. Default 0.6.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-consequence-hold",
            id = "dagger_consequence_hold",
            value_name = "S"
        )
    )]
    pub consequence_hold: Option<f64>,
    /// sl: how long the expert drives on after it, seconds, in (0, 10]. Default 1.6.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-consequence-horizon",
            id = "dagger_consequence_horizon",
            value_name = "S"
        )
    )]
    pub consequence_horizon: Option<f64>,
    /// sl: with --dagger-consequence-weight, where the expert's own label collides within
    /// the hold and horizon, train on the closest command of its 6x11 search grid that does
    /// not (weighed up) instead.
    #[cfg_attr(
        feature = "clap",
        arg(long = "dagger-consequence-relabel", id = "dagger_consequence_relabel")
    )]
    pub consequence_relabel: bool,
    /// sl: with --dagger-consequence-weight, the regressor itself (not the expert) drives
    /// on after the held command: frames weigh up where the label would have saved the
    /// regressor as it is (measured: no gain over the expert driving on; docs/goal-seeking.md).
    #[cfg_attr(
        feature = "clap",
        arg(long = "dagger-consequence-learner", id = "dagger_consequence_learner")
    )]
    pub consequence_learner: bool,
    /// sl: train K regressors together (seeds --seed .. --seed + K - 1) on the same
    /// aggregated data, their ensemble driving every DAgger round, so the states labelled
    /// are those the deployed ensemble visits; model.safetensors holds all K. In 1..=32.
    /// Measured worse than training the members apart and combining them with `socnav goal
    /// ensemble` (docs/goal-seeking.md). Default 1.
    #[cfg_attr(
        feature = "clap",
        arg(long = "dagger-members", id = "dagger_members", value_name = "K")
    )]
    pub members: Option<usize>,
    /// sl: with --dagger-members K, the first N rounds each member drives alone and keeps
    /// the frames it gathers (as if trained apart: member k is exactly the model of seed
    /// --seed + k), the rounds after them the ensemble drives and every member learns its
    /// frames. 0 (default): the ensemble drives from the first round. In 0..=--dagger-rounds.
    #[cfg_attr(
        feature = "clap",
        arg(
            long = "dagger-solo-rounds",
            id = "dagger_solo_rounds",
            value_name = "N"
        )
    )]
    pub solo_rounds: Option<usize>,
}

impl DaggerOverrides {
    /// `d` with these overrides applied (not checked).
    pub fn apply(&self, d: &mut DaggerSettings) {
        let set = |field: &mut usize, v: Option<usize>| *field = v.unwrap_or(*field);
        set(&mut d.dagger_rounds, self.rounds);
        set(&mut d.dagger_episodes, self.episodes);
        set(&mut d.dagger_members, self.members);
        set(&mut d.dagger_solo_rounds, self.solo_rounds);
        let setf = |field: &mut f64, v: Option<f64>| *field = v.unwrap_or(*field);
        setf(&mut d.dagger_consequence_weight, self.consequence_weight);
        setf(&mut d.dagger_consequence_hold, self.consequence_hold);
        setf(&mut d.dagger_consequence_horizon, self.consequence_horizon);
        d.dagger_keep_best |= self.keep_best;
        d.dagger_consequence_relabel |= self.consequence_relabel;
        d.dagger_consequence_learner |= self.consequence_learner;
    }

    /// The [`DaggerSettings`] fields these overrides set.
    pub fn fields(&self) -> Vec<&'static str> {
        [
            ("dagger_rounds", self.rounds.is_some()),
            ("dagger_episodes", self.episodes.is_some()),
            ("dagger_members", self.members.is_some()),
            ("dagger_solo_rounds", self.solo_rounds.is_some()),
            (
                "dagger_consequence_weight",
                self.consequence_weight.is_some(),
            ),
            ("dagger_consequence_hold", self.consequence_hold.is_some()),
            (
                "dagger_consequence_horizon",
                self.consequence_horizon.is_some(),
            ),
            ("dagger_keep_best", self.keep_best),
            ("dagger_consequence_relabel", self.consequence_relabel),
            ("dagger_consequence_learner", self.consequence_learner),
        ]
        .into_iter()
        .filter_map(|(f, set)| set.then_some(f))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn preset() -> String {
        let p =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/goal/dagger.toml");
        std::fs::read_to_string(p).unwrap()
    }

    #[test]
    fn the_preset_loads_and_equals_the_defaults() {
        let s: DaggerSettings = toml::from_str(&preset()).unwrap();
        assert_eq!(s, DaggerSettings::default());
        s.validate().unwrap();
        assert_eq!(s.consequences(), None);
        let empty: DaggerSettings = toml::from_str("").unwrap();
        assert_eq!(empty, s);
    }

    #[test]
    fn unknown_fields_are_refused_and_ranges_name_the_field() {
        let e = toml::from_str::<DaggerSettings>("dagger_round = 3").unwrap_err();
        assert!(
            e.to_string().contains("unknown field `dagger_round`"),
            "{e}"
        );
        let bad = |s: DaggerSettings| s.validate().unwrap_err().to_string();
        let d = DaggerSettings {
            dagger_rounds: 2,
            ..DaggerSettings::default()
        };
        let e = bad(DaggerSettings {
            dagger_episodes: 0,
            ..d.clone()
        });
        assert!(e.starts_with("`dagger_episodes` = 0"), "{e}");
        let e = bad(DaggerSettings {
            dagger_consequence_weight: 200.0,
            ..d.clone()
        });
        assert!(e.starts_with("`dagger_consequence_weight` = 200"), "{e}");
        let e = bad(DaggerSettings {
            dagger_members: 33,
            ..d.clone()
        });
        assert!(e.contains("1 to 32 regressors"), "{e}");
        let e = bad(DaggerSettings {
            dagger_members: 2,
            dagger_solo_rounds: 3,
            ..d.clone()
        });
        assert!(e.starts_with("`dagger_solo_rounds` = 3"), "{e}");
        let e = bad(DaggerSettings {
            dagger_members: 2,
            ..DaggerSettings::default()
        });
        assert!(e.starts_with("`dagger_members` = 2"), "{e}");
        // Without rounds the weighting is not used, so not checked (as before).
        DaggerSettings {
            dagger_consequence_weight: 500.0,
            ..DaggerSettings::default()
        }
        .validate()
        .unwrap();
        let c = DaggerSettings {
            dagger_consequence_weight: 20.0,
            ..d
        }
        .to_config(ExpertParams::default());
        assert_eq!(c.consequences.map(|c| c.hold), Some(0.6));
    }

    #[test]
    fn overrides_replace_and_switch_on_and_name_their_fields() {
        let mut d = DaggerSettings {
            dagger_keep_best: true,
            dagger_episodes: 7,
            ..DaggerSettings::default()
        };
        let o = DaggerOverrides {
            rounds: Some(3),
            consequence_weight: Some(20.0),
            consequence_learner: true,
            ..DaggerOverrides::default()
        };
        o.apply(&mut d);
        assert_eq!(
            (d.dagger_rounds, d.dagger_episodes, d.dagger_keep_best),
            (3, 7, true)
        );
        assert_eq!(d.dagger_consequence_weight, 20.0);
        assert!(d.dagger_consequence_learner && !d.dagger_consequence_relabel);
        assert_eq!(
            o.fields(),
            [
                "dagger_rounds",
                "dagger_consequence_weight",
                "dagger_consequence_learner"
            ]
        );
        assert!(DaggerOverrides::default().fields().is_empty());
    }
}
