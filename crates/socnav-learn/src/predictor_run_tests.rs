//! Tests of the predictor's run state: saving, loading and refusing a tampered file.

use super::*;
use crate::reward_config::RewardConfig;
use socnav_nn::TensorFile;

fn run_in(dir: &Path) -> PredictorRun {
    let reward = RewardConfig::default();
    let order = reward.objective_order().unwrap();
    PredictorRun::new(
        dir,
        &reward.predictor,
        order,
        Kinematics::Holonomic,
        13,
        1,
        None,
    )
    .unwrap()
}

#[test]
fn a_saved_predictor_state_loads_and_a_tampered_one_is_refused_by_field() {
    let dir = std::env::temp_dir().join(format!("socnav-predictor-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("predictor-0.safetensors");
    run_in(&dir).save(&path).unwrap();
    run_in(&dir).load(&path).unwrap();
    let saved = TensorFile::load(&path).unwrap();
    let tamper = |key: &str, value: serde_json::Value| {
        let mut f = saved.clone();
        let mut meta: serde_json::Value =
            serde_json::from_str(&f.metadata["socnav_predictor"]).unwrap();
        meta[key] = value;
        f.metadata
            .insert("socnav_predictor".into(), meta.to_string());
        let bad = dir.join("tampered.safetensors");
        f.save(&bad).unwrap();
        run_in(&dir).load(&bad).unwrap_err().to_string()
    };
    let e = tamper("scale", serde_json::json!(-1.0));
    assert!(e.contains("scale -1") && e.contains("scale > 0"), "{e}");
    let e = tamper("fit_steps", serde_json::json!(-3.5));
    assert!(e.contains("fit_steps -3.5"), "{e}");
    let mut f = saved.clone();
    f.insert("data.episode_lengths", vec![1], vec![2.0]);
    f.save(&dir.join("lengths.safetensors")).unwrap();
    let e = run_in(&dir)
        .load(&dir.join("lengths.safetensors"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("do not add up"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
