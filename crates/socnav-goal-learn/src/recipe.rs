//! Training recipes as files ([`GoalRecipe`], `socnav goal train --recipe FILE`): one TOML
//! (or JSON) file that says what a goal-seeking run trains and on what, DAgger included,
//! so a run is repeated from one file instead of a long command line. A front end's own
//! inputs ([`TrainInputs`], the CLI's flags) override the recipe's, field by field, and
//! [`train_recipe`] merges the two into the [`TrainRecipe`] that
//! [`train_goal`](crate::train_goal) runs.
//!
//! ```toml
//! policy = "sl"                     # required: sl or dqn
//! demos = ["../../runs/demos/open.jsonl"]   # sl; paths are relative to this file
//! maps = ["../../maps/open.toml"]   # dqn: training maps; sl: DAgger rounds, driven run
//! [sl]                              # sl: SlConfig (the configs/goal/sl.toml format)
//! epochs = 40
//! [dagger]                          # sl: DaggerSettings (the configs/goal/dagger.toml format)
//! dagger_rounds = 25
//! [expert]                          # sl: ExpertSettings (the expert that labels)
//! margin = 0.15
//! # [dqn]                           # dqn: DqnConfig (the configs/goal/dqn.toml format)
//! ```
//!
//! Every section is optional (a missing one: the defaults), every field of a section too,
//! and unknown fields are refused. A section the recipe's policy does not use (`[dqn]` in
//! an `sl` recipe, `demos` in a `dqn` one) is refused at load rather than ignored. Values
//! are checked by [`train_goal`](crate::train_goal) before the output directory is
//! touched; their errors name the recipe and its section (`FILE [sl]: ...`), or no file
//! when the value came from an override.
//!
//! Override rules of [`train_recipe`]: a given policy must be the recipe's; non-empty
//! demonstration or map lists replace the recipe's; a settings file (`config`,
//! `dagger_config`) replaces the recipe's `[sl]`/`[dqn]` or `[dagger]` section; `seed`,
//! `epochs`, `steps`, the DAgger overrides and the expert settings replace single fields.

use crate::dagger_settings::{DaggerOverrides, DaggerSettings};
use crate::dqn_config::DqnConfig;
use crate::expert_settings::ExpertSettings;
use crate::settings_file::{SettingsError, read_file};
use crate::sl_config::SlConfig;
use crate::train_request::{DqnRecipe, SettingsSource, SlRecipe, TrainRecipe};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The controller a recipe trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RecipePolicy {
    /// The supervised regressor on demonstrations (optionally with DAgger rounds).
    Sl,
    /// The DQN on maps.
    Dqn,
}

impl RecipePolicy {
    /// `sl` or `dqn`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Sl => "sl",
            Self::Dqn => "dqn",
        }
    }
}

/// A goal-seeking training recipe file (see the module docs for the format).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalRecipe {
    /// Which controller. Required.
    pub policy: RecipePolicy,
    /// sl: demonstration files (at least one, here or from the front end).
    #[serde(default)]
    pub demos: Vec<PathBuf>,
    /// dqn: training maps (episodes cycle through them); sl: the maps of the DAgger rounds,
    /// the first also hosting the run the regressor drives after training.
    #[serde(default)]
    pub maps: Vec<PathBuf>,
    /// sl: the regressor's settings. None: the defaults.
    #[serde(default)]
    pub sl: Option<SlConfig>,
    /// dqn: the DQN's settings. None: the defaults.
    #[serde(default)]
    pub dqn: Option<DqnConfig>,
    /// sl: the DAgger settings. None: the defaults (no rounds).
    #[serde(default)]
    pub dagger: Option<DaggerSettings>,
    /// sl: the expert that labels the DAgger rounds and the driven run. None: the defaults.
    #[serde(default)]
    pub expert: Option<ExpertSettings>,
}

/// A recipe that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    /// The file could not be read, is not TOML / JSON, or has an unknown field.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A section or list the recipe's policy does not use.
    #[error("{path}: `{section}` is not used by a {policy} recipe: remove it")]
    Unused {
        /// The recipe file.
        path: String,
        /// The section or field.
        section: &'static str,
        /// The recipe's policy.
        policy: &'static str,
    },
    /// The front end asked for another policy than the recipe trains.
    #[error("{path} is a recipe for {recipe}, not {given}")]
    PolicyMismatch {
        /// The recipe file.
        path: String,
        /// The recipe's policy.
        recipe: &'static str,
        /// The policy asked for.
        given: &'static str,
    },
    /// Neither the front end nor a recipe says which controller to train.
    #[error("no policy: name one, or give a recipe")]
    NoPolicy,
}

impl GoalRecipe {
    /// Reads the recipe at `path`, refuses sections its policy does not use, and makes
    /// its relative paths relative to the recipe's folder.
    pub fn load(path: &Path) -> Result<Self, RecipeError> {
        let mut r: GoalRecipe = read_file(path)?;
        let unused: &[(&'static str, bool)] = match r.policy {
            RecipePolicy::Sl => &[("dqn", r.dqn.is_some())],
            RecipePolicy::Dqn => &[
                ("sl", r.sl.is_some()),
                ("demos", !r.demos.is_empty()),
                ("dagger", r.dagger.is_some()),
                ("expert", r.expert.is_some()),
            ],
        };
        if let Some(&(section, _)) = unused.iter().find(|(_, present)| *present) {
            return Err(RecipeError::Unused {
                path: path.display().to_string(),
                section,
                policy: r.policy.name(),
            });
        }
        let base = path.parent().unwrap_or(Path::new(""));
        for p in r.demos.iter_mut().chain(r.maps.iter_mut()) {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        }
        Ok(r)
    }
}

/// A front end's inputs to a training run; each one given replaces the recipe's (the
/// rules are in the module docs). With no recipe they are the whole request.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainInputs {
    /// Which controller (needed without a recipe).
    pub policy: Option<RecipePolicy>,
    /// Demonstration files (sl); non-empty replaces the recipe's.
    pub demos: Vec<PathBuf>,
    /// Maps; non-empty replaces the recipe's.
    pub maps: Vec<PathBuf>,
    /// `SlConfig` / `DqnConfig` file, replacing the recipe's `[sl]` / `[dqn]`.
    pub config: Option<PathBuf>,
    /// Seed of the settings.
    pub seed: Option<u64>,
    /// sl: epochs.
    pub epochs: Option<usize>,
    /// dqn: environment steps.
    pub steps: Option<usize>,
    /// `DaggerSettings` file, replacing the recipe's `[dagger]`.
    pub dagger_config: Option<PathBuf>,
    /// DAgger fields over the settings.
    pub dagger: DaggerOverrides,
    /// Expert fields over the recipe's `[expert]`.
    pub expert: ExpertSettings,
}

/// The settings of `section` of the recipe at `path`, unless `file` replaces them.
fn source<T>(file: Option<PathBuf>, given: Option<(&Path, &str, &Option<T>)>) -> SettingsSource<T>
where
    T: Clone,
{
    match (file, given) {
        (Some(f), _) => SettingsSource::File(f),
        (None, Some((path, section, Some(settings)))) => SettingsSource::Given {
            settings: Box::new(settings.clone()),
            origin: format!("{} [{section}]", path.display()),
        },
        _ => SettingsSource::Defaults,
    }
}

/// The run `inputs` ask for over the recipe at `recipe` (if any): the merged
/// [`TrainRecipe`] (values not checked yet: [`train_goal`](crate::train_goal) checks them).
pub fn train_recipe(
    recipe: Option<(&Path, &GoalRecipe)>,
    inputs: TrainInputs,
) -> Result<TrainRecipe, RecipeError> {
    let policy = match (inputs.policy, recipe) {
        (Some(given), Some((path, r))) if given != r.policy => {
            return Err(RecipeError::PolicyMismatch {
                path: path.display().to_string(),
                recipe: r.policy.name(),
                given: given.name(),
            });
        }
        (Some(p), _) => p,
        (None, Some((_, r))) => r.policy,
        (None, None) => return Err(RecipeError::NoPolicy),
    };
    let or_recipe = |given: Vec<PathBuf>, of: fn(&GoalRecipe) -> &Vec<PathBuf>| match recipe {
        Some((_, r)) if given.is_empty() => of(r).clone(),
        _ => given,
    };
    let maps = or_recipe(inputs.maps, |r| &r.maps);
    Ok(match policy {
        RecipePolicy::Sl => TrainRecipe::Sl(Box::new(SlRecipe {
            demos: or_recipe(inputs.demos, |r| &r.demos),
            maps,
            config: source(inputs.config, recipe.map(|(p, r)| (p, "sl", &r.sl))),
            seed: inputs.seed,
            epochs: inputs.epochs,
            dagger_config: source(
                inputs.dagger_config,
                recipe.map(|(p, r)| (p, "dagger", &r.dagger)),
            ),
            dagger: inputs.dagger,
            expert: inputs
                .expert
                .over(&recipe.and_then(|(_, r)| r.expert).unwrap_or_default())
                .params(),
        })),
        RecipePolicy::Dqn => TrainRecipe::Dqn(DqnRecipe {
            maps,
            config: source(inputs.config, recipe.map(|(p, r)| (p, "dqn", &r.dqn))),
            seed: inputs.seed,
            steps: inputs.steps,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("socnav-recipe-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_recipe_loads_with_paths_beside_it_and_flags_override_it() {
        let p = write(
            "sl.toml",
            "policy = \"sl\"\ndemos = [\"d.jsonl\", \"/abs/e.jsonl\"]\nmaps = [\"m.toml\"]\n\
             [sl]\nepochs = 3\n[dagger]\ndagger_rounds = 2\n[expert]\nmargin = 0.3\n",
        );
        let r = GoalRecipe::load(&p).unwrap();
        let dir = p.parent().unwrap();
        assert_eq!(
            r.demos,
            [dir.join("d.jsonl"), PathBuf::from("/abs/e.jsonl")]
        );
        let TrainRecipe::Sl(sl) = train_recipe(Some((&p, &r)), TrainInputs::default()).unwrap()
        else {
            panic!("an sl recipe");
        };
        assert_eq!(sl.maps, [dir.join("m.toml")]);
        let origin = format!("{} [sl]", p.display());
        assert!(
            matches!(&sl.config, SettingsSource::Given { settings, origin: o } if settings.epochs == 3 && *o == origin)
        );
        assert_eq!(sl.expert.margin, 0.3);
        let inputs = TrainInputs {
            policy: Some(RecipePolicy::Sl),
            maps: vec!["other.toml".into()],
            dagger_config: Some("dagger.toml".into()),
            expert: ExpertSettings {
                margin: Some(0.1),
                ..ExpertSettings::default()
            },
            ..TrainInputs::default()
        };
        let TrainRecipe::Sl(sl) = train_recipe(Some((&p, &r)), inputs).unwrap() else {
            panic!("an sl recipe");
        };
        assert_eq!(sl.maps, [PathBuf::from("other.toml")]);
        assert_eq!(sl.dagger_config, SettingsSource::File("dagger.toml".into()));
        assert_eq!(sl.expert.margin, 0.1);
        let e = train_recipe(
            Some((&p, &r)),
            TrainInputs {
                policy: Some(RecipePolicy::Dqn),
                ..TrainInputs::default()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string().ends_with("is a recipe for sl, not dqn"),
            "{e}"
        );
    }

    #[test]
    fn sections_of_the_other_policy_and_unknown_fields_are_refused() {
        let p = write(
            "dqn.toml",
            "policy = \"dqn\"\n[dagger]\ndagger_rounds = 2\n",
        );
        let e = GoalRecipe::load(&p).unwrap_err().to_string();
        assert!(e.contains("`dagger` is not used by a dqn recipe"), "{e}");
        let p = write("typo.toml", "policy = \"sl\"\n[sl]\nepoch = 2\n");
        let e = GoalRecipe::load(&p).unwrap_err().to_string();
        assert!(e.contains("unknown field `epoch`"), "{e}");
        let p = write("none.toml", "demos = []\n");
        let e = GoalRecipe::load(&p).unwrap_err().to_string();
        assert!(e.contains("missing field `policy`"), "{e}");
        assert!(matches!(
            train_recipe(None, TrainInputs::default()),
            Err(RecipeError::NoPolicy)
        ));
    }

    #[test]
    fn the_example_recipes_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/goal");
        for name in ["recipe-sl-dagger.toml", "recipe-dqn.toml"] {
            let r = GoalRecipe::load(&dir.join(name)).unwrap();
            if let Some(d) = &r.dagger {
                d.validate().unwrap();
            }
            if let Some(c) = &r.sl {
                c.validate().unwrap();
            }
            if let Some(c) = &r.dqn {
                c.validate().unwrap();
            }
            r.expert.unwrap_or_default().params().validate().unwrap();
        }
        // The recipes' sections are the settings files the shipped models were trained with.
        let sl = GoalRecipe::load(&dir.join("recipe-sl-dagger.toml")).unwrap();
        let file: SlConfig = read_file(&dir.join("sl.toml")).unwrap();
        assert_eq!(sl.sl, Some(file));
        let dqn = GoalRecipe::load(&dir.join("recipe-dqn.toml")).unwrap();
        let file: DqnConfig = read_file(&dir.join("dqn.toml")).unwrap();
        assert_eq!(dqn.dqn, Some(file));
    }
}
