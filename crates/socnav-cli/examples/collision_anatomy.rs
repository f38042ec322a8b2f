//! Where a goal-seeking controller's collisions with moving obstacles come from: for each
//! collision with a dynamic obstacle, the bearing it came from (relative to the robot's
//! heading: could the sensors see it?), the robot's speed just before (was it waiting?)
//! and the obstacle's speed; then one line per static hit (where the box was, the robot's
//! speed, the expert's). Used to find why the supervised regressor loses to moving
//! obstacles, and that it crept into boxes while waiting (docs/goal-seeking.md).
//!
//! ```text
//! cargo run --release -p socnav-cli --example collision_anatomy -- \
//!     sl|dqn|expert MODEL|- MAP [EPISODES]
//! ```

#![allow(clippy::print_stdout)] // the example's output is its table

use anyhow::{Context, Result, bail};
use socnav_goal::Collider;
use socnav_goal::{Expert, ExpertParams, GoalMap, GoalWorld};
use socnav_goal_learn::{DqnController, GoalController, SlEnsemble};
use std::path::Path;
use std::sync::Arc;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !(3..=4).contains(&args.len()) {
        bail!("usage: collision_anatomy sl|dqn|expert MODEL|- MAP [EPISODES]");
    }
    let map = Arc::new(GoalMap::load(Path::new(&args[2])).context("MAP")?);
    let episodes: u64 = args
        .get(3)
        .map_or(Ok(300), |e| e.parse())
        .context("EPISODES")?;
    let mut controller: Box<dyn GoalController> = match args[0].as_str() {
        "sl" => Box::new(SlEnsemble::load(Path::new(&args[1]))?),
        "dqn" => Box::new(DqnController::load(Path::new(&args[1]))?),
        "expert" => Box::new(Expert::new(&map, ExpertParams::default())),
        p => bail!("unknown policy {p}"),
    };
    // The expert labels the states before each collision: would it have driven on?
    let mut teacher = Expert::new(&map, ExpertParams::default());
    let mut static_rows = Vec::new();
    let (mut dyn_hits, mut static_hits, mut behind, mut waiting, mut teacher_drives) =
        (0, 0, 0, 0, 0);
    println!(
        "seed,bearing_deg,robot_v_last,robot_v_mean5,expert_v_mean5,obstacle_speed,approach_deg"
    );
    for seed in 1_000_000..1_000_000 + episodes {
        let mut world = GoalWorld::new(Arc::clone(&map), seed);
        controller.reset(&world);
        teacher.reset(&world);
        let mut vs = Vec::new();
        // The last five states before each step.
        let mut recent: std::collections::VecDeque<GoalWorld> = Default::default();
        while !world.outcome.is_terminal() {
            let cmd = controller.act(&world);
            vs.push(cmd.v);
            if recent.len() == 5 {
                recent.pop_front();
            }
            recent.push_back(world.clone());
            world.step(cmd);
        }
        let Some(before) = recent.back() else {
            continue;
        };
        let expert_mean5 =
            recent.iter().map(|w| teacher.act(w).v).sum::<f64>() / recent.len() as f64;
        match world.collider {
            Some(Collider::Dynamic(i)) => {
                dyn_hits += 1;
                let d = &before.dynamic().discs()[i];
                let rel = d.position - before.pose.position;
                let bearing =
                    socnav_goal::wrap_angle(rel.y.atan2(rel.x) - before.pose.heading).to_degrees();
                // Direction the obstacle moves in, relative to the line to the robot
                // (0: straight at it).
                let approach = if d.velocity.norm() > 1e-9 {
                    socnav_goal::wrap_angle(
                        d.velocity.y.atan2(d.velocity.x) - (-rel.y).atan2(-rel.x),
                    )
                    .to_degrees()
                } else {
                    f64::NAN
                };
                let n = vs.len();
                let mean5 = vs[n.saturating_sub(5)..].iter().sum::<f64>()
                    / vs[n.saturating_sub(5)..].len() as f64;
                if bearing.abs() > 120.0 {
                    behind += 1;
                }
                if mean5 < 0.15 {
                    waiting += 1;
                }
                if expert_mean5 > 0.3 && mean5 < 0.15 {
                    teacher_drives += 1;
                }
                println!(
                    "{seed},{bearing:.0},{:.2},{mean5:.2},{expert_mean5:.2},{:.2},{approach:.0}",
                    vs[n - 1],
                    d.velocity.norm()
                );
            }
            Some(_) => {
                static_hits += 1;
                // Where the box was: the direction of the nearest hit from the robot's
                // last pose before the collision, relative to its heading.
                let (mut best, mut bearing) = (f64::INFINITY, 0.0);
                for k in 0..72 {
                    let rel = (k as f64 * 5.0 - 180.0).to_radians();
                    let a = before.pose.heading + rel;
                    let d = before.cast(
                        before.pose.position,
                        socnav_sim::Vec2::new(a.cos(), a.sin()),
                    );
                    if d < best {
                        (best, bearing) = (d, rel.to_degrees());
                    }
                }
                let n = vs.len();
                let mean5 = vs[n.saturating_sub(5)..].iter().sum::<f64>()
                    / vs[n.saturating_sub(5)..].len() as f64;
                static_rows.push(format!(
                    "# static {seed}: box at {bearing:.0} deg, {best:.2} m; v last {:.2}, mean5 {mean5:.2}, expert mean5 {expert_mean5:.2}",
                    vs[n - 1]
                ));
            }
            None => {}
        }
    }
    for r in &static_rows {
        println!("{r}");
    }
    println!(
        "# {episodes} episodes: {dyn_hits} hits by moving obstacles ({behind} from behind the \
         sensors' +-120 degrees, {waiting} while the robot drove < 0.15 m/s over its last \
         5 frames; of those {teacher_drives} where the expert would have driven on at > 0.3 m/s), \
         {static_hits} static"
    );
    Ok(())
}
