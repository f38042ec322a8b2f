use socnav_learn::learner::Learner;
use socnav_learn::memory::{ReplayMemory, Sample};
use socnav_learn::{NetKind, ValueNetwork};
use socnav_nn::SplitMix64;
use socnav_sim::Kinematics;
fn main() {
    for parts in [1usize, 2, 1, 2] {
        let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0);
        let mut mem = ReplayMemory::new(10000, 13);
        let mut rng = SplitMix64::new(3);
        for _ in 0..5000 {
            let rows = (0..65).map(|_| rng.next_f64() as f32).collect();
            mem.push(Sample { rows, humans: 5, value: 0.5 });
        }
        let mut l = Learner::new(net, mem, 0.01, 0.9, parts, 0);
        l.optimize_batches(20, 100);
        let t = std::time::Instant::now();
        l.optimize_batches(500, 100);
        println!("parts {parts}: {:.3} ms per batch", t.elapsed().as_secs_f64() * 1e3 / 500.0);
    }
}
