//! `socnav experiment sarl-f` and `socnav experiment orders`.
//!
//! `sarl-f`: the slides' experiment end to end (`spec/sarl-f.md` 6). For
//! every human count, train SARL (CrowdNav's reward) and SARL_f (the reward predictor),
//! evaluate each at its own density and at every other one (the generalisation matrix) on
//! CrowdNav's test cases, and write the tables (with 95 % intervals), plots, renders of a
//! case where the two differ, and a Markdown report.
//!
//! `orders` (the slides' future work) lives in [`crate::cmd_experiment_orders`] and reuses
//! the training and evaluation stages here.
//!
//! Every stage is resumable: a finished training (its `model.safetensors` and, for SARL_f,
//! `reward_model.safetensors`) or evaluation (`metrics.json`) is reused, an interrupted
//! training continues from its checkpoint, so the command can be re-run until it is done;
//! a directory trained with other settings is refused ([`crate::run_reuse`]). While some
//! trainings are missing, a call evaluates the models trained so far.

use crate::cmd_train;
use crate::learned;
use anyhow::{Context, Result, bail};
use socnav_eval::report::{write_episodes_csv, write_episodes_jsonl, write_json};
use socnav_eval::{EpisodeStats, Metrics, Suite, aggregate, run_suite};
use socnav_learn::reward_config::RewardKind;
use socnav_learn::{NetKind, TrainConfig, TrainRun};
use socnav_policy::RobotPolicy;
use socnav_sim::{EnvConfig, EpisodeLog, Outcome, Phase};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `socnav experiment sarl-f` was asked to do (validated CLI values).
pub struct SarlFPlan {
    /// Human counts, each trained and tested.
    pub humans: Vec<u32>,
    /// The training schedule both methods share (RL episodes, imitation, predictor
    /// settings, `batch_parts`); policy, seed and reward source are set per training.
    pub base: TrainConfig,
    /// Where `base` came from, for the report ("CrowdNav's", "quick preset", a file).
    pub base_name: String,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Objective order of SARL_f.
    pub order: Option<String>,
    /// Methods to train in this call (`sarl`, `sarl_f`); the evaluations and the report
    /// run once both are trained at every density.
    pub methods: Vec<String>,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of both trainings.
    pub seed: u64,
}

const METHODS: [(&str, RewardKind); 2] = [
    ("sarl", RewardKind::Crowdnav),
    ("sarl_f", RewardKind::Predictor),
];

pub(crate) fn env_for(humans: u32) -> Result<EnvConfig> {
    let mut env = EnvConfig::default();
    env.sim.human_num = humans;
    env.validate().context("environment for the experiment")?;
    Ok(env)
}

pub(crate) fn train_dir(plan: &SarlFPlan, humans: u32, method: &str) -> PathBuf {
    plan.output
        .join("train")
        .join(format!("h{humans}-{method}"))
}

pub(crate) fn eval_dir(plan: &SarlFPlan, train: u32, method: &str, test: u32) -> PathBuf {
    plan.output
        .join("eval")
        .join(format!("{method}-train{train}-test{test}"))
}

fn trained(dir: &Path, kind: RewardKind) -> bool {
    dir.join("model.safetensors").exists()
        && dir.join("done").exists()
        && (kind != RewardKind::Predictor || dir.join("reward_model.safetensors").exists())
}

/// Trains `config` at `humans` into `dir` unless it is already trained there: continues
/// from its checkpoint if there is one, else starts afresh (clearing an unfinished
/// directory), and marks it `done`. A finished or interrupted run trained with other
/// settings is an error, never silently reused.
pub(crate) fn train_into(
    dir: &Path,
    config: TrainConfig,
    humans: u32,
    kind: RewardKind,
) -> Result<()> {
    config.validate()?;
    let env = env_for(humans)?;
    crate::run_reuse::check_same_settings(dir, &config, &env)?;
    if trained(dir, kind) {
        return Ok(());
    }
    let resume = dir.join("checkpoint.safetensors").exists();
    if !resume && dir.exists() {
        std::fs::remove_dir_all(dir)
            .with_context(|| format!("clearing the unfinished {}", dir.display()))?;
    }
    let run = TrainRun {
        dir: dir.to_path_buf(),
        config,
        env,
    };
    cmd_train::train(run, resume)?;
    std::fs::write(dir.join("done"), b"").with_context(|| format!("marking {} done", dir.display()))
}

/// Runs the experiment (resuming whatever a previous call finished).
pub fn sarl_f(plan: &SarlFPlan, command: &str) -> Result<()> {
    if plan.humans.is_empty() {
        bail!("--humans needs at least one human count, e.g. 5,10,15,20");
    }
    std::fs::create_dir_all(&plan.output)
        .with_context(|| format!("creating {}", plan.output.display()))?;
    // 1. Trainings.
    for &h in &plan.humans {
        for (method, kind) in METHODS {
            let dir = train_dir(plan, h, method);
            let mut config = plan.base.clone();
            config.policy = NetKind::Sarl;
            config.seed = plan.seed;
            config.test_episodes = 0;
            config.reward.source = kind;
            if let Some(order) = &plan.order {
                config.reward.order = order.split(',').map(|s| s.trim().to_string()).collect();
            }
            if trained(&dir, kind) {
                crate::run_reuse::check_same_settings(&dir, &config, &env_for(h)?)?;
                eprintln!("{method} at {h} humans: trained ({})", dir.display());
                continue;
            }
            if !plan.methods.iter().any(|m| m == method) {
                continue;
            }
            train_into(&dir, config, h, kind)?;
        }
    }
    let missing: Vec<String> = plan
        .humans
        .iter()
        .flat_map(|&h| {
            METHODS
                .iter()
                .filter(move |(m, k)| !trained(&train_dir(plan, h, m), *k))
                .map(move |(m, _)| format!("{m} at {h} humans"))
        })
        .collect();
    // 2. Evaluations: every trained model at every density (while some trainings are
    // missing, the models trained so far, so the cores are not idle at the end).
    let mut results: Vec<(u32, &str, u32, Metrics)> = Vec::new();
    for &h in &plan.humans {
        for (method, kind) in METHODS {
            if !trained(&train_dir(plan, h, method), kind) {
                continue;
            }
            for &t in &plan.humans {
                let dir = eval_dir(plan, h, method, t);
                let m = evaluate(plan, h, method, kind, t, &dir)?;
                results.push((h, method, t, m));
            }
        }
    }
    if !missing.is_empty() {
        eprintln!(
            "not trained yet: {}; evaluated the {} model(s) trained so far; run again with \
             --methods sarl,sarl_f for the rest and the report",
            missing.join(", "),
            results.len() / plan.humans.len()
        );
        return Ok(());
    }
    // 3. Tables, plots, renders, report.
    write_json(&plan.output.join("results.json"), &results_json(&results))
        .context("writing results.json")?;
    let report = report(plan, &results, command)?;
    let path = plan.output.join("report.md");
    socnav_eval::report::write_atomic(&path, |out| {
        std::io::Write::write_all(out, report.as_bytes())
    })
    .with_context(|| format!("writing {}", path.display()))?;
    println!("{report}");
    eprintln!("wrote {}", path.display());
    Ok(())
}

pub(crate) fn evaluate(
    plan: &SarlFPlan,
    train: u32,
    method: &str,
    kind: RewardKind,
    test: u32,
    dir: &Path,
) -> Result<Metrics> {
    let metrics_path = dir.join("metrics.json");
    if let Ok(text) = std::fs::read_to_string(&metrics_path)
        && let Ok(m) = serde_json::from_str::<Metrics>(&text)
        && m.episodes == plan.test_episodes
    {
        return Ok(m);
    }
    let tdir = train_dir(plan, train, method);
    let env = env_for(test)?;
    let reward_model = tdir.join("reward_model.safetensors");
    let policy = learned::load_policy(
        &tdir.join("model.safetensors"),
        (kind == RewardKind::Predictor).then_some(reward_model.as_path()),
        NetKind::Sarl,
        &env,
        0.9,
    )?;
    let suite = Suite {
        config: env.clone(),
        phase: Phase::Test,
        episodes: plan.test_episodes,
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    eprintln!(
        "evaluating {method} (trained at {train}) at {test} humans on {} test cases",
        plan.test_episodes
    );
    let logs = run_suite(
        &suite,
        &|| Box::new(policy.clone()) as Box<dyn RobotPolicy>,
        threads,
        &|_| {},
    )?;
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, 0.9)).collect();
    let m = aggregate(&stats, env.env.time_limit, env.env.time_step);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_episodes_csv(&dir.join("episodes.csv"), &stats).context("writing episodes.csv")?;
    if train == test {
        // Trajectories only at the training density (renders), to keep the output small.
        write_episodes_jsonl(&dir.join("episodes.jsonl"), &logs)
            .context("writing episodes.jsonl")?;
    }
    write_json(&metrics_path, &m).context("writing metrics.json")?;
    Ok(m)
}

/// The schedule an experiment starts from: `--config FILE`, the quick preset, or
/// CrowdNav's with `default_episodes` RL episodes; `--episodes` overrides the RL length.
pub fn base_schedule(
    quick: bool,
    config: Option<&Path>,
    episodes: Option<usize>,
    default_episodes: usize,
) -> Result<(TrainConfig, String)> {
    let (mut base, name) = match config {
        Some(path) => (
            TrainConfig::load(path).with_context(|| {
                format!("loading the experiment's base config {}", path.display())
            })?,
            format!("`{}`", path.display()),
        ),
        None if quick => (TrainConfig::quick(), "quick preset".to_string()),
        None => {
            let mut c = TrainConfig::default();
            c.rl.episodes = default_episodes;
            (c, "CrowdNav's".to_string())
        }
    };
    if let Some(n) = episodes {
        base.rl.episodes = n;
    }
    base.validate().context("the experiment's schedule")?;
    Ok((base, name))
}

/// One line naming everything that sets a training's length and exploration.
pub fn schedule_summary(c: &TrainConfig) -> String {
    format!(
        "{} imitation demonstrations x {} epochs, {} RL episodes x {} batches of {}, \
         epsilon {} -> {} over {} episodes, target update every {} episodes, \
         gradient in {} part(s); SARL_f: predictor warm-up {} steps, refit every {} episodes",
        c.imitation.episodes,
        c.imitation.epochs,
        c.rl.episodes,
        c.rl.batches_per_episode,
        c.batch_size,
        c.rl.epsilon_start,
        c.rl.epsilon_end,
        c.rl.epsilon_decay,
        c.rl.target_update_interval,
        c.batch_parts,
        c.reward.predictor.warmup_steps,
        c.reward.predictor.refit_interval,
    )
}

fn results_json(results: &[(u32, &str, u32, Metrics)]) -> serde_json::Value {
    serde_json::Value::Array(
        results
            .iter()
            .map(|(h, method, t, m)| {
                serde_json::json!({
                    "method": method, "train_humans": h, "test_humans": t, "metrics": m
                })
            })
            .collect(),
    )
}

fn ci(v: f64, c: [f64; 2]) -> String {
    format!("{v:.3} [{:.3}, {:.3}]", c[0], c[1])
}

fn opt_ci(v: Option<f64>, c: Option<[f64; 2]>) -> String {
    match (v, c) {
        (Some(v), Some(c)) => format!("{v:.2} [{:.2}, {:.2}]", c[0], c[1]),
        (Some(v), None) => format!("{v:.2}"),
        _ => "-".into(),
    }
}

/// The cells both reports share: success, collision, timeout, nav time, discomfort.
pub(crate) fn outcome_cells(m: &Metrics) -> String {
    format!(
        "{} | {} | {:.3} | {} | {}",
        ci(m.success_rate, m.success_rate_ci),
        ci(m.collision_rate, m.collision_rate_ci),
        m.timeout_rate,
        opt_ci(Some(m.nav_time), m.nav_time_ci),
        opt_ci(Some(m.discomfort_frequency), m.discomfort_frequency_ci),
    )
}

fn report(
    plan: &SarlFPlan,
    results: &[(u32, &str, u32, Metrics)],
    command: &str,
) -> Result<String> {
    let get = |h: u32, method: &str, t: u32| {
        results
            .iter()
            .find(|r| r.0 == h && r.1 == method && r.2 == t)
            .map(|r| &r.3)
    };
    let mut s = String::new();
    let _ = writeln!(s, "# SARL vs SARL_f\n");
    let _ = writeln!(
        s,
        "Command: `{command}`\n\nSchedule ({}): {}; seed {}, \
         robot invisible and holonomic, circle crossing; each model evaluated on CrowdNav's \
         first {} test cases. 95 % intervals: Wilson for rates, normal for means.\n",
        plan.base_name,
        schedule_summary(&plan.base),
        plan.seed,
        plan.test_episodes
    );
    let _ = writeln!(s, "## At the training density\n");
    let _ = writeln!(
        s,
        "| humans | method | success | collision | timeout | nav time (s) | discomfort freq. | min separation (m) | path length (m) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for &h in &plan.humans {
        for (method, _) in METHODS {
            if let Some(m) = get(h, method, h) {
                let _ = writeln!(
                    s,
                    "| {h} | {method} | {} | {} | {} |",
                    outcome_cells(m),
                    opt_ci(m.min_distance, m.min_distance_ci),
                    opt_ci(m.path_length, m.path_length_ci),
                );
            }
        }
    }
    for (title, f) in [
        (
            "success rate",
            (|m: &Metrics| m.success_rate) as fn(&Metrics) -> f64,
        ),
        ("discomfort frequency", |m: &Metrics| m.discomfort_frequency),
    ] {
        let _ = writeln!(
            s,
            "\n## Generalisation: {title} (rows: trained at, columns: tested at)\n"
        );
        let header: Vec<String> = plan.humans.iter().map(|t| format!("{t} humans")).collect();
        let _ = writeln!(s, "| method | trained at | {} |", header.join(" | "));
        let _ = writeln!(s, "|---|---|{}", "---|".repeat(plan.humans.len()));
        for (method, _) in METHODS {
            for &h in &plan.humans {
                let cells: Vec<String> = plan
                    .humans
                    .iter()
                    .map(|&t| get(h, method, t).map_or("-".into(), |m| format!("{:.3}", f(m))))
                    .collect();
                let _ = writeln!(s, "| {method} | {h} | {} |", cells.join(" | "));
            }
        }
    }
    let _ = writeln!(s, "\n## The slides' claims, checked here\n");
    for &h in &plan.humans {
        if let (Some(a), Some(b)) = (get(h, "sarl", h), get(h, "sarl_f", h)) {
            let _ = writeln!(
                s,
                "- {h} humans: discomfort SARL_f {:.3} vs SARL {:.3} ({}); success SARL_f {:.3} vs SARL {:.3} ({}).",
                b.discomfort_frequency,
                a.discomfort_frequency,
                if b.discomfort_frequency < a.discomfort_frequency {
                    "lower, as claimed"
                } else {
                    "not lower"
                },
                b.success_rate,
                a.success_rate,
                match (h <= 10, b.success_rate < a.success_rate) {
                    (true, true) => "lower, as claimed at 5 and 10",
                    (true, false) => "not lower, unlike the slides at 5 and 10",
                    (false, false) => "not lower, as claimed at 15 and 20",
                    (false, true) => "lower, unlike the slides at 15 and 20",
                }
            );
        }
    }
    predictor_and_cost(plan, &mut s)?;
    plots_and_renders(plan, &mut s)?;
    Ok(s)
}

/// The wall time of a finished training: the last `wall_seconds` of its `train.csv`.
pub(crate) fn train_wall_seconds(csv: &Path) -> Result<f64> {
    let text =
        std::fs::read_to_string(csv).with_context(|| format!("reading {}", csv.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    let col = header
        .split(',')
        .position(|c| c == "wall_seconds")
        .with_context(|| format!("{} has no wall_seconds column", csv.display()))?;
    lines
        .rev()
        .find_map(|l| l.split(',').nth(col)?.parse::<f64>().ok())
        .with_context(|| format!("{} has no timed row", csv.display()))
}

/// The predictor's last fit per density (held-out accuracy, probe order) and what the
/// predictor cost in wall time against plain SARL on the same schedule.
fn predictor_and_cost(plan: &SarlFPlan, s: &mut String) -> Result<()> {
    let _ = writeln!(
        s,
        "\n## Reward predictor at the end of training\n\n\
         Held-out pairwise ranking accuracy of the last refit (state pairs uniform and \
         class-balanced, 8-step segment pairs) and the probe rewards (acceptance: state >= 0.95, \
         segment >= 0.9, Success > Other > Discomfort > Collision).\n\n\
         | humans | fits | state acc. | balanced | segment acc. | Success | Other | Discomfort | Collision | probes ordered |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for &h in &plan.humans {
        let csv = train_dir(plan, h, "sarl_f").join("predictor.csv");
        let Ok(fits) = socnav_render::probes_plot::read(&csv) else {
            continue;
        };
        let Some(last) = fits.last() else { continue };
        let p = last.probes;
        let ordered = p[0] > p[1] && p[1] > p[2] && p[2] > p[3];
        let _ = writeln!(
            s,
            "| {h} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
            fits.len(),
            last.accuracy[0],
            last.accuracy[1],
            last.accuracy[2],
            p[0],
            p[1],
            p[2],
            p[3],
            if ordered { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        s,
        "\n## Training cost\n\n\
         Wall time of each training as logged in its `train.csv` (demonstrations, predictor \
         warm-up, imitation, RL; the acceptance bound is SARL_f <= 1.5x SARL). Trainings that \
         ran while other work shared the cores are not comparable across rows, only within.\n\n\
         | humans | SARL (min) | SARL_f (min) | ratio |\n|---|---|---|---|"
    );
    for &h in &plan.humans {
        let a = train_wall_seconds(&train_dir(plan, h, "sarl").join("train.csv"));
        let b = train_wall_seconds(&train_dir(plan, h, "sarl_f").join("train.csv"));
        if let (Ok(a), Ok(b)) = (a, b) {
            let _ = writeln!(
                s,
                "| {h} | {:.1} | {:.1} | {:.2} |",
                a / 60.0,
                b / 60.0,
                b / a
            );
        }
    }
    Ok(())
}

fn plots_and_renders(plan: &SarlFPlan, s: &mut String) -> Result<()> {
    let plots = plan.output.join("plots");
    std::fs::create_dir_all(&plots).context("creating plots/")?;
    let write_png = |path: &Path, canvas: socnav_render::canvas::Canvas| -> Result<()> {
        socnav_render::replay::write_atomic(path, &canvas.png())
            .with_context(|| format!("writing {}", path.display()))
    };
    let _ = writeln!(s, "\n## Plots and renders\n");
    for &h in &plan.humans {
        let mut bars = Vec::new();
        let mut curves = Vec::new();
        for (method, _) in METHODS {
            let e = eval_dir(plan, h, method, h);
            bars.push((
                method.to_string(),
                socnav_render::eval_plot::read_dir_metrics(&e)?,
            ));
            let csv = train_dir(plan, h, method).join("train.csv");
            curves.push((method.to_string(), socnav_render::train_csv::read(&csv)?));
        }
        let bar_png = plots.join(format!("h{h}-eval.png"));
        write_png(&bar_png, socnav_render::eval_plot::eval_bars(&bars)?)?;
        let curve_png = plots.join(format!("h{h}-train.png"));
        write_png(
            &curve_png,
            socnav_render::curves::learning_curves(&curves, 200)?,
        )?;
        let _ = writeln!(
            s,
            "### {h} humans\n\n![test metrics](plots/h{h}-eval.png)\n\n![learning curves](plots/h{h}-train.png)\n"
        );
        let probes_csv = train_dir(plan, h, "sarl_f").join("predictor.csv");
        if let Ok(fits) = socnav_render::probes_plot::read(&probes_csv) {
            write_png(
                &plots.join(format!("h{h}-probes.png")),
                socnav_render::probes_plot::probes_figure(&fits)?,
            )?;
            let _ = writeln!(s, "![reward predictor probes](plots/h{h}-probes.png)\n");
        }
        for (case, why) in differing_cases(plan, h)? {
            let renders = plan.output.join("renders");
            std::fs::create_dir_all(&renders).context("creating renders/")?;
            let mut cells = Vec::new();
            for (method, _) in METHODS {
                let jsonl = eval_dir(plan, h, method, h).join("episodes.jsonl");
                let log = socnav_render::episodes::load_case(&jsonl, case)?;
                let name = format!("h{h}-case{case}-{method}.gif");
                socnav_render::render_episode(&log, &renders.join(&name), &Default::default())?;
                cells.push(format!("![{method}](renders/{name})"));
            }
            let _ = writeln!(
                s,
                "Test case {case} ({why}):\n\n| SARL | SARL_f |\n|---|---|\n| {} | {} |\n",
                cells[0], cells[1]
            );
        }
    }
    Ok(())
}

/// Up to two test cases where SARL and SARL_f behave most differently at `h` humans: the
/// first where one reaches the goal and the other does not, and the one where both reach it
/// with the largest difference in navigation time (a detour or a wait).
fn differing_cases(plan: &SarlFPlan, h: u32) -> Result<Vec<(u64, String)>> {
    let read = |method: &str| -> Result<Vec<EpisodeLog>> {
        let path = eval_dir(plan, h, method, h).join("episodes.jsonl");
        socnav_sim::episode::read_jsonl(&path)
            .with_context(|| format!("reading {}", path.display()))
    };
    let (a, b) = (read("sarl")?, read("sarl_f")?);
    let mut outcome: Option<(u64, String)> = None;
    let mut timing: Option<(usize, u64, String)> = None;
    for (x, y) in a.iter().zip(&b) {
        let (xs, ys) = (
            matches!(x.outcome, Outcome::ReachGoal),
            matches!(y.outcome, Outcome::ReachGoal),
        );
        if xs != ys {
            if outcome.is_none() {
                let why = format!("SARL: {}, SARL_f: {}", x.outcome.name(), y.outcome.name());
                outcome = Some((x.case.case, why));
            }
        } else if xs {
            let (tx, ty) = (x.steps.len(), y.steps.len());
            if timing.as_ref().is_none_or(|t| tx.abs_diff(ty) > t.0) {
                let why = format!("both reach the goal, in {tx} vs {ty} steps");
                timing = Some((tx.abs_diff(ty), x.case.case, why));
            }
        }
    }
    Ok(outcome
        .into_iter()
        .chain(timing.map(|(_, c, w)| (c, w)))
        .collect())
}
