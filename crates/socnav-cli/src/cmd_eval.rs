//! `socnav eval`: run a suite with a policy, print the table, write the result files.

use crate::cli::EvalArgs;
use crate::progress::bar;
use anyhow::{Result, anyhow};
use socnav_eval::table;
use socnav_eval::{EvalRequest, EvalRequestError, Policies, Suite};
use socnav_learn::RobotPolicyError;
use socnav_records::OutputDirError;
use socnav_sim::EnvConfig;
use std::time::Instant;

/// The evaluated policy (one per worker thread) with the discount of the discounted-reward
/// metric, from the flags through `RobotPolicySpec::policies_logging`; its field errors are
/// worded with the flag names.
fn policies(args: &EvalArgs, config: &EnvConfig) -> Result<Policies<'static>> {
    args.robot
        .policies_logging(config, args.log_action_values)
        .map_err(|e| match e {
            RobotPolicyError::Field { field, message } => {
                anyhow::anyhow!("--{}: {message}", field.replace('_', "-"))
            }
            other => other.into(),
        })
}

/// The library's refusal of a request in the words of the flags.
fn request_error(e: EvalRequestError) -> anyhow::Error {
    match e {
        EvalRequestError::Episodes { .. } => anyhow!("--episodes must be at least 1"),
        EvalRequestError::Threads { value } => {
            anyhow!(
                "--threads {value}: allowed 1..={}",
                socnav_eval::MAX_THREADS
            )
        }
        EvalRequestError::Output(OutputDirError::NotEmpty { path }) => anyhow!(
            "--output {} is not empty: its files would sit beside the new results; give \
             --force to replace its contents, or choose another --output",
            path.display()
        ),
        EvalRequestError::Output(e @ OutputDirError::NotADirectory { .. }) => {
            anyhow!("--output {e}")
        }
        EvalRequestError::Output(e) => e.into(),
    }
}

/// Runs `socnav eval`.
pub fn run(args: EvalArgs) -> Result<()> {
    let request = EvalRequest::new(
        args.episodes,
        args.threads,
        Some(args.output.clone()),
        args.force,
    )
    .map_err(request_error)?;
    let phase = args.phase;
    let config = args.env.resolve(phase)?;
    let policies = policies(&args, &config)?;
    if phase != socnav_sim::Phase::Test && !policies.make().multiagent() {
        eprintln!(
            "note: as in CrowdNav, the single-agent policy `{}` gets 1 human and circle crossing in {} episodes",
            policies.name(),
            phase.name()
        );
    }
    request.prepare_output().map_err(request_error)?;

    let suite = Suite {
        config,
        phase,
        episodes: args.episodes,
    };
    let pb = bar(args.episodes as u64, "episodes");
    let ev = socnav_eval::evaluate(&suite, &policies, request.threads(), &|done| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    print!("{}", table(&ev.title(), &ev.metrics));

    let out = &args.output;
    ev.write(out)?;
    ev.write_run_info(out, &std::env::args().collect::<Vec<_>>())?;
    let (renders, start) = (out.join("renders"), Instant::now());
    let n =
        socnav_render::render_evaluation(&ev.logs, &renders, args.render, args.render_failures)?;
    if n > 0 {
        let seconds = start.elapsed().as_secs_f64();
        eprintln!(
            "rendered {n} episode(s) to {} in {seconds:.2} s",
            renders.display()
        );
    }
    if args.render_html {
        let episodes: Vec<socnav_view::ViewerEpisode> = ev
            .logs
            .iter()
            .map(|l| socnav_view::ViewerEpisode::labelled(l.clone(), None))
            .collect();
        let page = out.join("view.html");
        socnav_view::write_viewer(&episodes, &ev.title(), &page)?;
        eprintln!("wrote {} (the episode viewer)", page.display());
    }
    eprintln!(
        "wrote {} ({} episodes in {:.2} s on {} threads)",
        out.display(),
        args.episodes,
        ev.wall_seconds,
        ev.threads
    );
    Ok(())
}
