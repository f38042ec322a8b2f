//! The shipped learned controllers through the bridge runtime (`socnav_goal::bridge_run`):
//! the loopback drives them as well as the simulator does, and their sensor layouts are
//! checked against the range topics.

use socnav_goal::loopback_episode;
use socnav_goal::{BridgeDriver, DriverSettings, GoalMap, GoalOutcome, SensorLayout};
use socnav_goal_learn::{PolicyKind, controller, run_episode, sensing_controller};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn learned_controllers_reach_the_goal_through_the_bridge_as_in_simulation() {
    let map = Arc::new(GoalMap::load(&root().join("maps/open.toml")).unwrap());
    for (kind, model) in [
        (PolicyKind::Dqn, "models/goal-dqn.safetensors"),
        (PolicyKind::Sl, "models/goal-sl.safetensors"),
    ] {
        let model = root().join(model);
        let c = sensing_controller(kind, &model).unwrap();
        let mut d = BridgeDriver::new(c, &DriverSettings::default()).unwrap();
        d.for_map(&map);
        let params = socnav_goal::ExpertParams::default();
        let mut direct = controller(kind, Some(&model), &map, params).unwrap();
        let (mut via_bridge, mut in_sim) = (0, 0);
        for seed in 1_000_000..1_000_010 {
            let (o, _) = loopback_episode(&mut d, &map, seed).unwrap();
            via_bridge += usize::from(o == GoalOutcome::Reached);
            let r = run_episode(&map, seed, direct.as_mut(), None);
            in_sim += usize::from(r.outcome == GoalOutcome::Reached);
        }
        // The scan has more beams than the simulated sweeps, so episodes may differ
        // a little, not the controller's competence.
        assert!(
            via_bridge + 2 >= in_sim && via_bridge >= 6,
            "{kind:?}: {via_bridge}/10 through the bridge, {in_sim}/10 in simulation"
        );
    }
}

#[test]
fn the_shipped_sl_model_reads_two_layouts_so_range_topics_are_refused() {
    let model = root().join("models/goal-sl.safetensors");
    let d = BridgeDriver::new(
        sensing_controller(PolicyKind::Sl, &model).unwrap(),
        &DriverSettings::default(),
    )
    .unwrap();
    assert_eq!(d.layouts, [SensorLayout::fan6(), SensorLayout::fan12()]);
    let ranges = DriverSettings {
        range_topics: (0..6).map(|k| format!("/s{k}")).collect(),
        ..DriverSettings::default()
    };
    let e = BridgeDriver::new(sensing_controller(PolicyKind::Sl, &model).unwrap(), &ranges)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("read 2 different sensor layouts"), "{e}");
}
