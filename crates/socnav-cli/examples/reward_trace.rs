//! Diagnostic (not shipped): discounted return of the calibrated predictor reward for
//! ORCA, a robot that stands still, and a learned policy, on test cases.
use socnav_learn::{
    reward_predictor::{PredictorReward, RewardPredictor},
    rollout::rollout,
};
use socnav_policy::{ActContext, Decision, RobotPolicy};
use socnav_sim::{Action, CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::sync::{Arc, RwLock};

struct Still;
impl RobotPolicy for Still {
    fn name(&self) -> &str {
        "still"
    }
    fn act(&mut self, _: &mut ActContext<'_>) -> Decision {
        Action::Holonomic { vx: 0.0, vy: 0.0 }.into()
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let humans: u32 = a[1].parse().unwrap();
    let reward_path = &a[2];
    let model_path = &a[3];
    let mut cfg = EnvConfig::default();
    cfg.sim.human_num = humans;
    let mut env = CrowdEnv::new(cfg.clone()).unwrap();
    let pred = RewardPredictor::load_model(std::path::Path::new(reward_path)).unwrap();
    let reward = PredictorReward::new(Arc::new(RwLock::new(pred)));
    let net = socnav_learn::checkpoint::load_model(std::path::Path::new(model_path), None).unwrap();
    let orca = socnav_policy::OrcaRobot::new(0.0, cfg.orca.clone(), cfg.env.time_step);
    let learned = socnav_learn::ValuePolicy::new(
        Arc::new(net.clone()),
        if a.len() > 4 {
            Arc::new(socnav_learn::CrowdNavReward) as Arc<dyn socnav_learn::RewardSource>
        } else {
            Arc::new(reward.clone())
        },
        0.9,
        cfg.robot.kinematics,
        cfg.robot.max_rotation,
    );
    let mut policies: Vec<(&str, Box<dyn RobotPolicy>)> =
        vec![("orca", Box::new(orca)), ("still", Box::new(Still))];
    policies.push(("learned", Box::new(learned)));
    for (name, p) in policies.iter_mut() {
        let (mut ret, mut n, mut succ, mut per_step, mut steps) = (0.0, 0, 0, 0.0, 0usize);
        let mut first = Vec::new();
        for case in 0..100u64 {
            let r = rollout(
                &mut env,
                p.as_mut(),
                &net,
                &reward,
                0.9,
                ResetOptions {
                    phase: Phase::Test,
                    case: Some(case),
                    multiagent: true,
                },
            )
            .unwrap();
            ret += r.discounted_return;
            n += 1;
            if r.outcome == socnav_sim::Outcome::ReachGoal {
                succ += 1;
            }
            for s in &r.steps {
                per_step += s.reward;
                steps += 1;
            }
            if case < 2 {
                first.push(
                    r.steps
                        .iter()
                        .map(|s| format!("{:.3}", s.reward))
                        .collect::<Vec<_>>()
                        .join(" "),
                );
            }
        }
        println!(
            "{name}: mean discounted return {:.3}, success {succ}/{n}, mean step reward {:.4}",
            ret / n as f64,
            per_step / steps as f64
        );
        for f in first {
            println!("   {f}");
        }
    }
}
