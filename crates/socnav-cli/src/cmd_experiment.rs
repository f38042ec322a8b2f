//! `socnav experiment sarl-f` and `socnav experiment orders`.
//!
//! `sarl-f`: the slides' experiment end to end (`spec/sarl-f.md` 6). For
//! every human count, train SARL (CrowdNav's reward) and SARL_f (the reward predictor),
//! evaluate each at its own density and at every other one (the generalisation matrix) on
//! CrowdNav's test cases, and write the tables (with 95 % intervals), plots, renders of a
//! case where the two differ, and a Markdown report.
//!
//! `orders`: the slides' future work — SARL_f trained with every permutation of a set of
//! objectives at one density, tabulated (success, discomfort, navigation time).
//!
//! Every stage is resumable: a finished training (its `model.safetensors` and, for SARL_f,
//! `reward_model.safetensors`) or evaluation (`metrics.json`) is reused, an interrupted
//! training continues from its checkpoint, so the command can be re-run until it is done.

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
    /// RL episodes per training.
    pub episodes: usize,
    /// Start from the quick schedule instead of CrowdNav's.
    pub quick: bool,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Objective order of SARL_f.
    pub order: Option<String>,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of both trainings.
    pub seed: u64,
}

const METHODS: [(&str, RewardKind); 2] = [
    ("sarl", RewardKind::Crowdnav),
    ("sarl_f", RewardKind::Predictor),
];

fn env_for(humans: u32) -> Result<EnvConfig> {
    let mut env = EnvConfig::default();
    env.sim.human_num = humans;
    env.validate().context("environment for the experiment")?;
    Ok(env)
}

fn train_dir(plan: &SarlFPlan, humans: u32, method: &str) -> PathBuf {
    plan.output
        .join("train")
        .join(format!("h{humans}-{method}"))
}

fn eval_dir(plan: &SarlFPlan, train: u32, method: &str, test: u32) -> PathBuf {
    plan.output
        .join("eval")
        .join(format!("{method}-train{train}-test{test}"))
}

fn trained(dir: &Path, kind: RewardKind) -> bool {
    dir.join("model.safetensors").exists()
        && dir.join("done").exists()
        && (kind != RewardKind::Predictor || dir.join("reward_model.safetensors").exists())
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
            if trained(&dir, kind) {
                eprintln!("{method} at {h} humans: trained ({})", dir.display());
                continue;
            }
            let mut config = if plan.quick {
                TrainConfig::quick()
            } else {
                TrainConfig::default()
            };
            config.policy = NetKind::Sarl;
            config.seed = plan.seed;
            config.rl.episodes = plan.episodes;
            config.test_episodes = 0;
            config.reward.source = kind;
            if let Some(order) = &plan.order {
                config.reward.order = order.split(',').map(|s| s.trim().to_string()).collect();
            }
            config.validate()?;
            let resume = dir.join("checkpoint.safetensors").exists();
            if !resume && dir.exists() {
                std::fs::remove_dir_all(&dir)
                    .with_context(|| format!("clearing the unfinished {}", dir.display()))?;
            }
            let run = TrainRun {
                dir: dir.clone(),
                config,
                env: env_for(h)?,
            };
            cmd_train::train(run, resume)?;
            std::fs::write(dir.join("done"), b"")
                .with_context(|| format!("marking {} done", dir.display()))?;
        }
    }
    // 2. Evaluations: every trained model at every density.
    let mut results: Vec<(u32, &str, u32, Metrics)> = Vec::new();
    for &h in &plan.humans {
        for (method, kind) in METHODS {
            for &t in &plan.humans {
                let dir = eval_dir(plan, h, method, t);
                let m = evaluate(plan, h, method, kind, t, &dir)?;
                results.push((h, method, t, m));
            }
        }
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

fn evaluate(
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
        "Command: `{command}`\n\nSchedule: {} ({} RL episodes per training, seed {}), \
         robot invisible and holonomic, circle crossing; each model evaluated on CrowdNav's \
         first {} test cases. 95 % intervals: Wilson for rates, normal for means.\n",
        if plan.quick {
            "quick preset"
        } else {
            "CrowdNav's (3000 IL episodes)"
        },
        plan.episodes,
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
                    "| {h} | {method} | {} | {} | {:.3} | {} | {} | {} | {} |",
                    ci(m.success_rate, m.success_rate_ci),
                    ci(m.collision_rate, m.collision_rate_ci),
                    m.timeout_rate,
                    opt_ci(Some(m.nav_time), m.nav_time_ci),
                    opt_ci(Some(m.discomfort_frequency), m.discomfort_frequency_ci),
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
    plots_and_renders(plan, &mut s)?;
    Ok(s)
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
        if let Some((case, why)) = differing_case(plan, h)? {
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

/// A test case where SARL and SARL_f behave most differently at `h` humans: one reaches the
/// goal and the other does not, else the largest difference in navigation time.
fn differing_case(plan: &SarlFPlan, h: u32) -> Result<Option<(u64, String)>> {
    let read = |method: &str| -> Result<Vec<EpisodeLog>> {
        let path = eval_dir(plan, h, method, h).join("episodes.jsonl");
        socnav_sim::episode::read_jsonl(&path)
            .with_context(|| format!("reading {}", path.display()))
    };
    let (a, b) = (read("sarl")?, read("sarl_f")?);
    let mut best: Option<(f64, u64, String)> = None;
    for (x, y) in a.iter().zip(&b) {
        let (xs, ys) = (
            matches!(x.outcome, Outcome::ReachGoal),
            matches!(y.outcome, Outcome::ReachGoal),
        );
        let (score, why) = if xs != ys {
            (
                1e6,
                format!("SARL: {}, SARL_f: {}", x.outcome.name(), y.outcome.name()),
            )
        } else {
            let (tx, ty) = (x.steps.len() as f64, y.steps.len() as f64);
            (
                (tx - ty).abs(),
                format!("both {}, {} vs {} steps", x.outcome.name(), tx, ty),
            )
        };
        if best.as_ref().is_none_or(|b| score > b.0) {
            best = Some((score, x.case.case, why));
        }
    }
    Ok(best.map(|(_, c, w)| (c, w)))
}

/// What `socnav experiment orders` was asked to do.
pub struct OrdersPlan {
    /// The objectives whose permutations are trained.
    pub objectives: Vec<String>,
    /// Human count.
    pub humans: u32,
    /// RL episodes per training.
    pub episodes: usize,
    /// Start from the quick schedule.
    pub quick: bool,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of every training.
    pub seed: u64,
}

fn permutations(items: &[String]) -> Vec<Vec<String>> {
    if items.len() <= 1 {
        return vec![items.to_vec()];
    }
    let mut out = Vec::new();
    for i in 0..items.len() {
        let mut rest = items.to_vec();
        let first = rest.remove(i);
        for mut p in permutations(&rest) {
            p.insert(0, first.clone());
            out.push(p);
        }
    }
    out
}

/// Runs the objective-order study (resuming whatever a previous call finished).
pub fn orders(plan: &OrdersPlan, command: &str) -> Result<()> {
    if plan.objectives.is_empty() || plan.objectives.len() > 4 {
        bail!(
            "--objectives needs 1 to 4 objectives (4 gives 24 trainings), got {}",
            plan.objectives.len()
        );
    }
    socnav_mo::ObjectiveOrder::from_names(&plan.objectives)?;
    let mut rows = Vec::new();
    for order in permutations(&plan.objectives) {
        let name = order.join(">");
        let sub = SarlFPlan {
            humans: vec![plan.humans],
            episodes: plan.episodes,
            quick: plan.quick,
            test_episodes: plan.test_episodes,
            order: Some(order.join(",")),
            output: plan.output.join(order.join("-")),
            seed: plan.seed,
        };
        let dir = train_dir(&sub, plan.humans, "sarl_f");
        if !trained(&dir, RewardKind::Predictor) {
            let mut config = if plan.quick {
                TrainConfig::quick()
            } else {
                TrainConfig::default()
            };
            config.seed = plan.seed;
            config.rl.episodes = plan.episodes;
            config.test_episodes = 0;
            config.reward.source = RewardKind::Predictor;
            config.reward.order = order.clone();
            config.validate()?;
            let resume = dir.join("checkpoint.safetensors").exists();
            if !resume && dir.exists() {
                std::fs::remove_dir_all(&dir)
                    .with_context(|| format!("clearing the unfinished {}", dir.display()))?;
            }
            cmd_train::train(
                TrainRun {
                    dir: dir.clone(),
                    config,
                    env: env_for(plan.humans)?,
                },
                resume,
            )?;
            std::fs::write(dir.join("done"), b"")
                .with_context(|| format!("marking {} done", dir.display()))?;
        }
        let e = eval_dir(&sub, plan.humans, "sarl_f", plan.humans);
        let m = evaluate(
            &sub,
            plan.humans,
            "sarl_f",
            RewardKind::Predictor,
            plan.humans,
            &e,
        )?;
        rows.push((name, m));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Objective orders: SARL_f at {} humans

Command: `{command}`

{} RL episodes per training ({}), seed {}, {} test cases each.
",
        plan.humans,
        plan.episodes,
        if plan.quick {
            "quick preset"
        } else {
            "CrowdNav's schedule"
        },
        plan.seed,
        plan.test_episodes
    );
    let _ = writeln!(
        s,
        "| order (highest first) | success | collision | timeout | nav time (s) | discomfort freq. |\n|---|---|---|---|---|---|"
    );
    for (name, m) in &rows {
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {:.3} | {} | {} |",
            ci(m.success_rate, m.success_rate_ci),
            ci(m.collision_rate, m.collision_rate_ci),
            m.timeout_rate,
            opt_ci(Some(m.nav_time), m.nav_time_ci),
            opt_ci(Some(m.discomfort_frequency), m.discomfort_frequency_ci),
        );
    }
    let json = serde_json::Value::Array(
        rows.iter()
            .map(|(n, m)| serde_json::json!({"order": n, "metrics": m}))
            .collect(),
    );
    write_json(&plan.output.join("results.json"), &json).context("writing results.json")?;
    let path = plan.output.join("report.md");
    socnav_eval::report::write_atomic(&path, |out| std::io::Write::write_all(out, s.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))?;
    println!("{s}");
    eprintln!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_cover_every_order_once() {
        let items: Vec<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
        let p = permutations(&items);
        assert_eq!(p.len(), 6);
        let mut names: Vec<String> = p.iter().map(|v| v.join("")).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), 6);
    }
}
