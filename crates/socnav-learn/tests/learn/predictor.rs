//! The reward predictor on real crowd data: fitted on ORCA-robot episodes at 5 humans
//! (invisible robot, so collisions, discomfort and successes all occur), it ranks held-out
//! state and segment pairs as the objective order does, and its normalised reward orders
//! the four probe classes Success > Other > Discomfort > Collision.

use socnav_learn::preference_data::{PreferenceData, StepClass};
use socnav_learn::reward_predictor::{FitConfig, RewardPredictor};
use socnav_learn::rollout::rollout;
use socnav_learn::{CrowdNavReward, NetKind, SarlSizes, ValueNetwork};
use socnav_mo::ObjectiveOrder;
use socnav_policy::baselines::OrcaRobot;
use socnav_sim::{CrowdEnv, EnvConfig, Kinematics, Phase, ResetOptions};

fn crowd_data(episodes: usize) -> PreferenceData {
    let config = EnvConfig::default();
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0);
    let mut data = PreferenceData::new(net.encoding().row_width(), 1_000_000);
    for e in 0..episodes {
        // Alternate a cautious and a bold demonstrator for a mix of outcomes.
        let safety = if e % 2 == 0 { 0.15 } else { 0.0 };
        let mut robot =
            OrcaRobot::new(safety, config.orca.clone(), config.env.time_step).with_multiagent(true);
        let r = rollout(
            &mut env,
            &mut robot,
            &net,
            &CrowdNavReward,
            0.9,
            ResetOptions {
                phase: Phase::Train,
                case: None,
                multiagent: true,
            },
        )
        .unwrap();
        data.push_rollout(&r);
    }
    data
}

#[test]
fn predictor_ranks_held_out_pairs_like_the_order_and_orders_the_probe_classes() {
    let data = crowd_data(300);
    let order = ObjectiveOrder::sarl_f_default();
    let mut p = RewardPredictor::new(
        order.clone(),
        FitConfig::default(),
        &SarlSizes::default(),
        Kinematics::Holonomic,
        1,
    );
    let before = p.accuracy(&data, 1000);
    let mut curve = Vec::new();
    for _ in 0..4 {
        let loss = p.fit_steps(&data, 250);
        curve.push((loss, p.accuracy(&data, 1000)));
    }
    let after = curve.last().unwrap().1;
    eprintln!("before {before:?}");
    for (loss, acc) in &curve {
        eprintln!(
            "loss {loss:.4}  state {:.3} (balanced {:.3})  segment {:.3}",
            acc.state, acc.state_balanced, acc.segment
        );
    }
    assert!(
        after.state_pairs >= 900 && after.segment_pairs >= 900,
        "{after:?}"
    );
    // A short fit (1000 SGD steps; the reported fits run longer and reach >= 0.95 / 0.9).
    assert!(after.state >= 0.85, "state ranking accuracy {after:?}");
    assert!(after.segment >= 0.85, "segment ranking accuracy {after:?}");
    assert!(after.state > before.state + 0.2 && after.segment > before.segment + 0.4);
    // Median normalised reward per class on the fit data.
    let (fit, _) = data.split(0.2);
    let classes = data.classes(&order, &fit);
    let median = |c: StepClass| {
        let refs = &classes[&c];
        let mut r = p.predict(&data.batch(refs.iter().take(400).map(|&s| data.step(s))));
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    let success = median(StepClass::First(2, true));
    let other = median(StepClass::Other);
    let discomfort = median(StepClass::First(1, false));
    let collision = median(StepClass::First(0, false));
    eprintln!(
        "success {success:.3} other {other:.3} discomfort {discomfort:.3} collision {collision:.3}"
    );
    assert!(success > other && other > discomfort && discomfort > collision);
    // The normalisation: Other near 0, Success - Collision near 1.25 (medians of another
    // sample than the one the scale was set on).
    assert!(other.abs() < 0.1, "Other's median is the zero of the scale");
    assert!(
        (success - collision - 1.25).abs() < 0.1,
        "success - collision spans 1.25"
    );
}
