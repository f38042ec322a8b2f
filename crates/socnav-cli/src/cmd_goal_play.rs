//! `socnav play` (placeholder).
use crate::cmd_goal_args::PlayArgs;
/// Runs the game.
pub fn run(_a: PlayArgs) -> anyhow::Result<()> {
    anyhow::bail!("not built yet")
}
