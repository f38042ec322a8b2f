//! DAgger (Ross, Gordon & Bagnell, 2011) for the supervised controller: behaviour cloning
//! alone drifts into states the expert never visited and collides there. Each round runs
//! the current regressor on the maps, has the scripted expert label every visited state
//! with the command it would give, adds those frames to the training set and retrains.
//! The test split (and so the reported RMSE) stays on the original demonstration episodes.
//! Rounds after the first continue from the previous weights with a quarter of the epochs.
//!
//! With [`DaggerConfig::consequences`] the frames a round labels are also weighed by what
//! the regressor's command there would have led to ([`crate::consequence`]): the shipped
//! supervised controller is trained that way.
//!
//! With [`DaggerConfig::members`] > 1 several regressors (seeds `seed`, `seed + 1`, ...)
//! are trained side by side on the same aggregated data, and each round their ensemble
//! ([`SlEnsemble`], the mean of their outputs) drives: the states labelled are those the
//! controller that will be deployed visits, not those of any one member. Independent
//! members each gather their own states instead, and their ensemble meets states none of
//! them was corrected in. The members train in parallel threads, each on its own seed, so
//! the result does not depend on the thread count. Measured on the shipped recipe it is
//! the worse way (four members: 78.1 % on cluttered against 87.3 % for the ensemble of four
//! independently trained ones; docs/goal-seeking.md): the ensemble drives better than each
//! member, so its rounds visit fewer failures, and members fitted to one dataset disagree
//! less. Kept as an option.
//!
//! [`DaggerConfig::solo_rounds`] combines the two: members trained apart for the first
//! rounds (each its own states, so they stay diverse), then rounds in which their
//! ensemble drives and every member learns the ensemble's mistakes.
//!
//! `keep_best` returns the round's regressor that drove best instead of the last one, as
//! Ross et al. return the best policy of the sequence on validation. Each regressor is
//! scored on the episodes of the round it drives (fresh seeds, labelled only after it has
//! driven them); the last one drives one more set of episodes for its score. Off by
//! default: with the shipped recipe the round scores swing between 68 % and 84 %, but
//! mostly with the episodes drawn — the best-scored regressor (round 12) was worse on
//! held-out episodes than the last (docs/goal-seeking.md).

use crate::consequence::Consequences;
use crate::controller::{GoalController, SensingController, run_episode};
use crate::error::LearnError;
use crate::sl::{SlConfig, SlOutcome, SlScales, train_sl_from};
use crate::sl_ensemble::SlEnsemble;
use socnav_goal::{DemoFrame, Expert, ExpertParams, GoalMap, GoalOutcome, GoalWorld};
use std::sync::Arc;

/// Seeds of DAgger's episodes (disjoint from demonstration and evaluation seeds).
pub const DAGGER_SEED_BASE: u64 = 500_000;

/// One round's statistics.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DaggerRound {
    /// Round number (1-based).
    pub round: usize,
    /// Share of this round's episodes the regressor finished at the goal.
    pub success_rate: f64,
    /// Frames added this round.
    pub frames_added: usize,
    /// Of those, the frames weighed up by [`DaggerConfig::consequences`].
    pub frames_weighted: usize,
}

/// How many DAgger rounds, how many episodes per map and round, and which expert labels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DaggerConfig {
    /// Rounds after the initial fit.
    pub rounds: usize,
    /// Episodes per map and round.
    pub episodes: usize,
    /// The labelling expert (the one that made the demonstrations).
    pub expert: ExpertParams,
    /// Return the regressor that drove best (see the module docs) instead of the last.
    pub keep_best: bool,
    /// Weigh the labelled frames by the consequence of the regressor's command
    /// ([`Consequences`]); `None`: every frame weighs 1.
    pub consequences: Option<Consequences>,
    /// Regressors trained together, their ensemble driving the rounds (module docs);
    /// 1: a single regressor.
    pub members: usize,
    /// With several members: the first `solo_rounds` rounds each member drives alone and
    /// gathers its own frames (exactly as if trained apart), the rounds after them the
    /// ensemble drives and its frames go to every member (module docs). 0: the ensemble
    /// drives from the first round.
    pub solo_rounds: usize,
}

/// Most regressors [`DaggerConfig::members`] allows.
pub const MAX_MEMBERS: usize = 32;

/// What the rounds did, and which regressor [`dagger`] returned.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DaggerLog {
    /// Every round; round r's success is that of the regressor fitted after round r - 1
    /// (round 1: the initial fit).
    pub rounds: Vec<DaggerRound>,
    /// With `keep_best`: the success of the regressor fitted after the last round, on one
    /// more set of episodes.
    pub last_success: Option<f64>,
    /// Rounds of data behind the returned regressor (0: the initial fit; `rounds`: the last).
    pub kept: usize,
}

/// One episode on `map` (scenario `seed`) driven by the regressor, every visited state
/// labelled with the command `expert` would give there: each frame's `v` / `omega` are the
/// expert's, `executed` the regressor's. DAgger trains on these frames; the same run
/// shows how the regressor's commands compare with the expert's where the regressor
/// drives (paper figs. 3-4 on a driven run).
pub fn drive_and_label<L: GoalController + SensingController + Clone>(
    learner: &mut L,
    expert: &mut Expert,
    map: &Arc<GoalMap>,
    seed: u64,
) -> (Vec<DemoFrame>, GoalOutcome) {
    drive_label_and_weigh(learner, expert, map, seed, None)
}

/// [`drive_and_label`], each frame also weighed by `consequences` when given.
pub fn drive_label_and_weigh<L: GoalController + SensingController + Clone>(
    learner: &mut L,
    expert: &mut Expert,
    map: &Arc<GoalMap>,
    seed: u64,
    consequences: Option<&Consequences>,
) -> (Vec<DemoFrame>, GoalOutcome) {
    let mut world = GoalWorld::new(Arc::clone(map), seed);
    learner.reset(&world);
    expert.reset(&world);
    let mut frames = Vec::new();
    while !world.outcome.is_terminal() {
        // The frame as the learner's first layout senses it (the regressors DAgger trains
        // share one).
        let observation = world.observe(&learner.layouts()[0]);
        // The learner as it is before this frame, for rollouts it drives itself.
        let snapshot = consequences
            .filter(|c| c.learner_continues)
            .map(|_| learner.clone());
        let label = expert.act(&world);
        let cmd = learner.act(&world);
        let judged = consequences.map(|c| match &snapshot {
            Some(s) => c.judge_learner_continuing(&world, cmd, label, s),
            None => c.judge(&world, cmd, label, expert),
        });
        let label = judged.map_or(label, |j| j.label);
        let weight = judged.map(|j| j.weight).filter(|&w| w != 1.0);
        let info = world.step(cmd);
        frames.push(DemoFrame {
            episode: u32::MAX,
            step: frames.len() as u32,
            observation,
            v: label.v,
            omega: label.omega,
            outcome: info.outcome,
            executed: Some(info.command),
            weight,
        });
    }
    (frames, world.outcome)
}

/// Runs the DAgger rounds of `dc` on `maps` after an initial fit on `demos`; returns the
/// [`DaggerConfig::members`] regressors (one unless asked for more) and the rounds' log.
pub fn dagger(
    demos: Vec<Vec<DemoFrame>>,
    scales: &SlScales,
    maps: &[Arc<GoalMap>],
    dc: DaggerConfig,
    cfg: &SlConfig,
    mut on_round: impl FnMut(&DaggerRound),
) -> Result<(Vec<SlOutcome>, DaggerLog), LearnError> {
    if let Some(c) = &dc.consequences {
        c.validate()?;
    }
    if !(1..=MAX_MEMBERS).contains(&dc.members) {
        return Err(LearnError::Config {
            field: "dagger_members",
            value: dc.members.to_string(),
            allowed: "1 to 32 regressors",
        });
    }
    if dc.solo_rounds > dc.rounds {
        return Err(LearnError::Config {
            field: "dagger_solo_rounds",
            value: dc.solo_rounds.to_string(),
            allowed: "0 to the number of DAgger rounds",
        });
    }
    let (rounds, episodes) = (dc.rounds, dc.episodes);
    let seed_of = |round: usize, mi: usize, k: usize| {
        DAGGER_SEED_BASE + (round * 10_000 + mi * 1000 + k) as u64
    };
    let member_cfgs: Vec<SlConfig> = (0..dc.members)
        .map(|k| SlConfig {
            seed: cfg.seed.wrapping_add(k as u64),
            ..cfg.clone()
        })
        .collect();
    // Each member's aggregated frames (the same for all while the ensemble drives).
    let mut extra: Vec<Vec<Vec<DemoFrame>>> = vec![Vec::new(); dc.members];
    let mut outs = fit_members(&demos, &extra, scales, &member_cfgs, None)?;
    let mut log = Vec::new();
    // (success, rounds of data, regressors) of the best ones so far.
    let mut best: Option<(f64, usize, Vec<SlOutcome>)> = None;
    for round in 1..=rounds {
        let mut reached = 0;
        let mut added = 0;
        let mut weighted = 0;
        let solo = dc.members > 1 && round <= dc.solo_rounds;
        // Solo rounds: member m drives (and gathers for itself) the episodes a regressor
        // trained apart with its seed would drive; otherwise the ensemble, for everyone.
        let drivers: Vec<Vec<SlOutcome>> = if solo {
            outs.iter().map(|o| vec![o.clone()]).collect()
        } else {
            vec![outs.clone()]
        };
        for (di, driving) in drivers.iter().enumerate() {
            for (mi, map) in maps.iter().enumerate() {
                let mut expert = Expert::new(map, dc.expert);
                let mut learner = driver(driving)?;
                for k in 0..episodes {
                    let seed = seed_of(round, mi, k);
                    let (frames, outcome) = drive_label_and_weigh(
                        &mut learner,
                        &mut expert,
                        map,
                        seed,
                        dc.consequences.as_ref(),
                    );
                    reached += usize::from(outcome == GoalOutcome::Reached);
                    added += frames.len();
                    weighted += frames.iter().filter(|f| f.weight.is_some()).count();
                    if solo {
                        extra[di].push(frames);
                    } else {
                        for e in &mut extra {
                            e.push(frames.clone());
                        }
                    }
                }
            }
        }
        let r = DaggerRound {
            round,
            success_rate: reached as f64 / (episodes * maps.len() * drivers.len()).max(1) as f64,
            frames_added: added,
            frames_weighted: weighted,
        };
        on_round(&r);
        if dc.keep_best && best.as_ref().is_none_or(|b| r.success_rate > b.0) {
            best = Some((r.success_rate, round - 1, outs.clone()));
        }
        log.push(r);
        // Later rounds continue from the last weights with a quarter of the epochs.
        let round_cfgs: Vec<SlConfig> = member_cfgs
            .iter()
            .map(|c| SlConfig {
                epochs: (c.epochs / 4).max(1),
                ..c.clone()
            })
            .collect();
        outs = fit_members(&demos, &extra, scales, &round_cfgs, Some(&outs))?;
    }
    let mut last_success = None;
    let mut kept = rounds;
    if dc.keep_best && rounds > 0 {
        let mut reached = 0;
        for (mi, map) in maps.iter().enumerate() {
            let mut learner = driver(&outs)?;
            for k in 0..episodes {
                let r = run_episode(map, seed_of(rounds + 1, mi, k), &mut learner, None);
                reached += usize::from(r.outcome == GoalOutcome::Reached);
            }
        }
        let s = reached as f64 / (episodes * maps.len()).max(1) as f64;
        last_success = Some(s);
        if let Some((_, r, o)) = best.filter(|b| b.0 > s) {
            kept = r;
            outs = o;
        }
    }
    Ok((
        outs,
        DaggerLog {
            rounds: log,
            last_success,
            kept,
        },
    ))
}

/// The controller that drives a round: the members' ensemble (one member drives exactly
/// as the regressor alone).
fn driver(outs: &[SlOutcome]) -> Result<SlEnsemble, LearnError> {
    SlEnsemble::new(outs.iter().map(|o| o.controller.clone()).collect())
}

/// Fits one regressor per config on the demonstrations plus its own `extra[k]`,
/// continuing from `init`'s weights when given; one thread per member (each
/// deterministic in its seed).
fn fit_members(
    demos: &[Vec<DemoFrame>],
    extra: &[Vec<Vec<DemoFrame>>],
    scales: &SlScales,
    cfgs: &[SlConfig],
    init: Option<&[SlOutcome]>,
) -> Result<Vec<SlOutcome>, LearnError> {
    let fit = |k: usize| {
        let net = init.map(|o| &o[k].controller.net);
        train_sl_from(demos.to_vec(), &extra[k], scales, &cfgs[k], net, |_, _| {})
    };
    if cfgs.len() == 1 {
        return Ok(vec![fit(0)?]);
    }
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..cfgs.len()).map(|k| s.spawn(move || fit(k))).collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}
