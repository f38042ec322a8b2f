//! Recording demonstrations: the header of a file recorded on a map ([`demo_header`]),
//! the `source` that names the scripted expert's settings ([`expert_source`]) and the
//! scripted expert's episodes written to a file ([`record_expert`]). The game
//! ([`crate::game`]) records a person's episodes in the same format.

use crate::demos::{DEMO_FORMAT, DemoFrame, DemoHeader, DemoWriter};
use crate::episode::episode_seed;
use crate::error::GoalError;
use crate::expert::{Expert, ExpertParams, MotionPrediction};
use crate::map::GoalMap;
use crate::sensors::SensorLayout;
use crate::world::{GoalOutcome, GoalWorld};
use std::path::Path;
use std::sync::Arc;

/// The demonstration header for a map and layout; `source` names who drove.
pub fn demo_header(map: &GoalMap, layout: &SensorLayout, source: &str) -> DemoHeader {
    DemoHeader {
        format: DEMO_FORMAT.into(),
        version: 1,
        map: map.name.clone(),
        layout: layout.clone(),
        distance_scale: crate::distance_scale(map),
        v_max: map.robot.v_max,
        omega_max: map.robot.omega_max,
        source: source.into(),
    }
}

/// The `source` of a file the expert with `params` recorded: `expert`, `expert-local` or
/// `expert-sensed`, followed by every setting that differs from the default.
pub fn expert_source(params: &ExpertParams) -> String {
    let kind = if params.sensed {
        "expert-sensed"
    } else if params.local {
        "expert-local"
    } else {
        "expert"
    };
    let d = ExpertParams::default();
    let mut source = if (params.margin, params.static_gap, params.dynamic_gap)
        == (d.margin, d.static_gap, d.dynamic_gap)
    {
        kind.to_string()
    } else {
        format!(
            "{kind} (margin {} m, static gap {} m, dynamic gap {} m)",
            params.margin, params.static_gap, params.dynamic_gap
        )
    };
    match params.prediction {
        MotionPrediction::Full => {}
        MotionPrediction::RangeRate => source.push_str(", predicts only the range rate"),
        MotionPrediction::Still => source.push_str(", holds moving obstacles still"),
        MotionPrediction::Simulated => source.push_str(", simulates moving obstacles forward"),
    }
    if params.dynamic_horizon != d.dynamic_horizon {
        source.push_str(&format!(
            ", keeps its gap to moving obstacles for {} s",
            params.dynamic_horizon
        ));
    }
    if params.min_speed != d.min_speed {
        source.push_str(&format!(", never slower than {} m/s", params.min_speed));
    }
    source
}

/// What [`record_expert`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recorded {
    /// Episodes written to the file.
    pub written: u32,
    /// Episodes the expert finished at the goal.
    pub reached: u32,
}

/// What to record: the map, how many episodes from which seed, the sensors, whether
/// failed episodes are kept, and how the expert drives.
#[derive(Clone, Debug)]
pub struct ExpertRecording<'a> {
    /// The map.
    pub map: &'a Arc<GoalMap>,
    /// Episodes to drive, at least 1.
    pub episodes: u32,
    /// First episode seed (episode k: [`episode_seed`]`(seed, k)`).
    pub seed: u64,
    /// Sensors recorded in the file.
    pub layout: &'a SensorLayout,
    /// Keep episodes that ended in a collision or a timeout.
    pub keep_failures: bool,
    /// How the expert drives (checked with [`ExpertParams::validate`] by the caller).
    pub params: ExpertParams,
}

/// Drives the expert through `r.episodes` episodes and writes the ones it finished (all
/// of them with `keep_failures`) to `output`, atomically; `after_each` is called after
/// every episode (progress bars).
pub fn record_expert(
    r: &ExpertRecording<'_>,
    output: &Path,
    mut after_each: impl FnMut(),
) -> Result<Recorded, GoalError> {
    let source = expert_source(&r.params);
    let mut w = DemoWriter::create_atomic(output, &demo_header(r.map, r.layout, &source))?;
    let mut expert = Expert::new(r.map, r.params);
    let (mut written, mut reached) = (0, 0);
    for k in 0..r.episodes {
        let mut world = GoalWorld::new(Arc::clone(r.map), episode_seed(r.seed, u64::from(k)));
        expert.reset(&world);
        let mut frames = Vec::new();
        while !world.outcome.is_terminal() {
            let observation = world.observe(r.layout);
            let cmd = expert.act(&world);
            let info = world.step(cmd);
            let step = frames.len() as u32;
            frames.push(DemoFrame::executed_step(written, step, observation, &info));
        }
        let ok = world.outcome == GoalOutcome::Reached;
        reached += u32::from(ok);
        if ok || r.keep_failures {
            for f in &frames {
                w.frame(f)?;
            }
            written += 1;
        }
        after_each();
    }
    w.finish()?;
    Ok(Recorded { written, reached })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Demos;

    fn map() -> Arc<GoalMap> {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        Arc::new(GoalMap::load(&p).unwrap())
    }

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("socnav-goal-{name}-{}.jsonl", std::process::id()))
    }

    #[test]
    fn episode_seeds_wrap_past_the_largest_seed_instead_of_overflowing() {
        let (map, out) = (map(), temp("wrap"));
        let r = ExpertRecording {
            map: &map,
            episodes: 2,
            seed: u64::MAX,
            layout: &SensorLayout::fan6(),
            keep_failures: true,
            params: ExpertParams::default(),
        };
        let mut calls = 0;
        let rec = record_expert(&r, &out, || calls += 1).unwrap();
        assert_eq!((rec.written, calls), (2, 2));
        let d = Demos::load(&out).unwrap();
        assert_eq!(d.episodes(), 2);
        assert_eq!(d.header.source, "expert");
        let _ = std::fs::remove_file(&out);
    }

    #[test]
    fn careful_expert_settings_are_recorded_in_the_source() {
        let (map, out) = (map(), temp("careful"));
        let params = ExpertParams {
            dynamic_gap: 0.6,
            prediction: MotionPrediction::RangeRate,
            ..ExpertParams::default()
        };
        let r = ExpertRecording {
            map: &map,
            episodes: 1,
            seed: 0,
            layout: &SensorLayout::ring12(),
            keep_failures: true,
            params,
        };
        record_expert(&r, &out, || {}).unwrap();
        let d = Demos::load(&out).unwrap();
        assert_eq!(
            d.header.source,
            "expert (margin 0.15 m, static gap 0.2 m, dynamic gap 0.6 m), \
             predicts only the range rate"
        );
        assert_eq!(d.header.layout, SensorLayout::ring12());
        assert_eq!(d.frames[0].observation.readings.len(), 12);
        let sensed = ExpertParams {
            sensed: true,
            min_speed: 0.2,
            dynamic_horizon: 1.6,
            ..ExpertParams::default()
        };
        assert_eq!(
            expert_source(&sensed),
            "expert-sensed, keeps its gap to moving obstacles for 1.6 s, never slower than 0.2 m/s"
        );
        let _ = std::fs::remove_file(&out);
    }
}
