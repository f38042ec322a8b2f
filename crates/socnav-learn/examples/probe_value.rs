use socnav_learn::checkpoint::load_model;
use socnav_learn::StateBatch;
use socnav_policy::action_space;
use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};
fn main() {
    let net = load_model(std::path::Path::new("/tmp/quick-sarl/model.safetensors"), None).unwrap();
    let enc = *net.encoding();
    let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
    env.reset(ResetOptions { phase: Phase::Test, case: Some(0), multiagent: true }).unwrap();
    let w = env.world_mut();
    let plan = w.plan();
    let robot = *w.robot();
    for (i, a) in action_space::holonomic(1.0).iter().enumerate() {
        if i % 5 != 0 && i != 1 { continue; }
        let t = w.lookahead(*a);
        let mut rows = Vec::new();
        let s = t.robot_state(&robot);
        enc.push_rows(&s, &plan.next_states, None, &mut rows);
        let b = StateBatch::new(rows.clone(), enc.row_width(), &[plan.next_states.len()]);
        println!("{i:2} {:?} V = {:.4} row0 = {:?}", a, net.values(&b).0[0], &rows[..6]);
    }
}
