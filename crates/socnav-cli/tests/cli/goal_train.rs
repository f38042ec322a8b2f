//! The goal-seeking workflow end to end through the binary: `socnav demos`, then `socnav
//! goal train` of both controllers, then `socnav experiment goal-seeking` writes its report;
//! on the way the training flags that the library refuses come back in the words of the
//! flags. The smallest run that shows it: 4 demonstrations, 2 epochs, 600 DQN steps, 3
//! comparison episodes. (What each run writes is checked in socnav-goal-learn's tests.)

use super::{TempDir, socnav, text};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn goal_demos_train_sl_and_dqn_then_experiment_writes_report() {
    let dir = TempDir::new("goal-train");
    let map = root().join("maps/open.toml");
    let map = map.to_str().unwrap();
    let demo = dir.path("demos.jsonl");
    let demo = demo.to_str().unwrap();
    let o = socnav(&[
        "demos",
        "--map",
        map,
        "--episodes",
        "4",
        "--seed",
        "0",
        "--layout",
        "fan6",
        "--output",
        demo,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = |name: &str| dir.path(name).display().to_string();
    // Flags over `--dagger-rounds 0 --dagger-episodes 1 --seed 1 --epochs 2 --steps 600`.
    let train = |policy: &str, output: &str, extra: &[&str]| {
        let rounds = if extra.contains(&"--dagger-rounds") {
            &[][..]
        } else {
            &["--dagger-rounds", "0"][..]
        };
        let mut args = vec![
            "goal",
            "train",
            "--policy",
            policy,
            "--demos",
            demo,
            "--map",
            map,
            "--dagger-episodes",
            "1",
            "--seed",
            "1",
            "--epochs",
            "2",
            "--steps",
            "600",
        ];
        args.extend_from_slice(rounds);
        args.extend_from_slice(extra);
        let output = out(output);
        args.extend_from_slice(&["--output", &output]);
        socnav(&args)
    };
    for policy in ["sl", "dqn"] {
        let o = train(policy, policy, &[]);
        assert!(o.status.success(), "{policy}: {}", text(&o));
    }
    for f in [
        "sl/model.safetensors",
        "sl/metrics.json",
        "sl/test_predictions.csv",
        "sl/fig_v.svg",
        "dqn/curve.csv",
        "dqn/fig5a_distance_to_goal.svg",
        "dqn/metrics.json",
        "dqn/model.safetensors",
        "dqn/final.safetensors",
    ] {
        assert!(dir.path(f).is_file(), "{f} missing");
    }
    // The same run from a recipe file (paths relative to it) trains the same model.
    let recipe = dir.path("recipe.toml");
    std::fs::write(
        &recipe,
        format!(
            "policy = \"sl\"\ndemos = [\"demos.jsonl\"]\nmaps = [{map:?}]\n\
             [sl]\nseed = 1\nepochs = 2\n[dagger]\ndagger_episodes = 1\n"
        ),
    )
    .unwrap();
    let o = socnav(&[
        "goal",
        "train",
        "--recipe",
        recipe.to_str().unwrap(),
        "--output",
        &out("sl-recipe"),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["model.safetensors", "config.json"] {
        assert_eq!(
            std::fs::read(dir.path(&format!("sl-recipe/{f}"))).unwrap(),
            std::fs::read(dir.path(&format!("sl/{f}"))).unwrap(),
            "{f}: the recipe trains as the flags do"
        );
    }
    // A second run into the same directory is refused without --force.
    let o = train("sl", "sl", &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("not empty") && text(&o).contains("--force"),
        "{}",
        text(&o)
    );
    // Members trained together: one model file with both, each member's RMSE recorded;
    // without DAgger rounds the flag is refused.
    let o = train("sl", "sl2", &["--dagger-members", "2"]);
    assert!(
        text(&o).contains("--dagger-members 2 needs --dagger-rounds"),
        "{}",
        text(&o)
    );
    let o = train(
        "sl",
        "sl2",
        &["--dagger-solo-rounds", "1", "--dagger-rounds", "1"],
    );
    assert!(
        text(&o).contains("--dagger-solo-rounds 1 needs --dagger-members > 1"),
        "{}",
        text(&o)
    );
    let o = train(
        "sl",
        "sl2",
        &[
            "--dagger-members",
            "2",
            "--dagger-rounds",
            "1",
            "--dagger-consequence-weight",
            "20",
            "--dagger-consequence-learner",
            "--force",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let pair = socnav_goal_learn::SlEnsemble::load(&dir.path("sl2/model.safetensors")).unwrap();
    assert_eq!(pair.len(), 2);
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("sl2/metrics.json")).unwrap())
            .unwrap();
    assert_eq!(metrics["members"].as_array().map(Vec::len), Some(2));
    assert_eq!(metrics["dagger_consequences"]["learner_continues"], true);
    let (sl, dqn, exp) = (
        out("sl/model.safetensors"),
        out("dqn/model.safetensors"),
        out("exp"),
    );
    let o = socnav(&[
        "experiment",
        "goal-seeking",
        "--sl",
        &sl,
        "--dqn",
        &dqn,
        "--map",
        map,
        "--episodes",
        "3",
        "--seed",
        "1000000",
        "--with-expert",
        "--output",
        &exp,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let report = std::fs::read_to_string(dir.path("exp/report.md")).unwrap();
    assert!(
        report.contains("| open | SL |") && report.contains("The paper's finding"),
        "{report}"
    );
    assert!(
        dir.path("exp/fig6_distance.svg").is_file() && dir.path("exp/render_open.svg").is_file()
    );
}

#[test]
fn goal_train_refusals_name_the_flags() {
    let dir = TempDir::new("goal-train-flags");
    let map = root().join("maps/open.toml").display().to_string();
    let output = dir.path("never").display().to_string();
    let recipe = |name: &str, body: &str| {
        let p = dir.path(name);
        std::fs::write(&p, body).unwrap();
        p.display().to_string()
    };
    let dqn_recipe = recipe("dqn.toml", "policy = \"dqn\"\n");
    let bad_sl = recipe(
        "bad-sl.toml",
        "policy = \"sl\"\ndemos = [\"x.jsonl\"]\n[sl]\nepochs = 0\n",
    );
    let typo = recipe("typo.toml", "policy = \"sl\"\n[sl]\nepoch = 2\n");
    let unused = recipe(
        "unused.toml",
        "policy = \"dqn\"\n[dagger]\ndagger_rounds = 1\n",
    );
    for (args, want) in [
        (vec!["--policy", "sl"], "--policy sl needs --demos FILE..."),
        (vec!["--policy", "dqn"], "--policy dqn needs --map FILE..."),
        (
            vec!["--policy", "expert"],
            "the expert is scripted: nothing to train",
        ),
        (
            vec![
                "--policy",
                "sl",
                "--demos",
                "x.jsonl",
                "--dagger-rounds",
                "1",
            ],
            "--dagger-rounds needs --map FILE...",
        ),
        (
            vec![
                "--policy",
                "sl",
                "--demos",
                "x.jsonl",
                "--dagger-rounds",
                "1",
                "--dagger-episodes",
                "0",
                "--map",
                &map,
            ],
            "--dagger-episodes must be at least 1 with --dagger-rounds",
        ),
        (
            vec![
                "--policy",
                "sl",
                "--demos",
                "x.jsonl",
                "--dagger-rounds",
                "1",
                "--expert-margin",
                "2",
                "--map",
                &map,
            ],
            "--expert-margin 2: allowed [0, 1]",
        ),
        (
            vec!["--recipe", &dqn_recipe, "--policy", "sl"],
            "the --recipe",
        ),
        (vec!["--recipe", &bad_sl], "[sl]: `epochs` = 0"),
        (vec!["--recipe", &typo], "unknown field `epoch`"),
        (
            vec!["--recipe", &unused],
            "`dagger` is not used by a dqn recipe",
        ),
    ] {
        let mut all = vec!["goal", "train"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["--output", &output]);
        let o = socnav(&all);
        assert!(
            o.status.code() == Some(2) && text(&o).contains(want),
            "{args:?}: {}",
            text(&o)
        );
    }
    assert!(
        !dir.path("never").exists(),
        "a refused run created its output"
    );
}
