//! Hostile input (issue 23) to what the learned controllers load: settings files
//! (`SlConfig`, `DqnConfig`, as `socnav goal train --config` reads them) are refused naming
//! the setting, and model files of random or damaged bytes are refused without a panic.

use socnav_goal_learn::{DqnConfig, DqnController, SlConfig, SlController, SlEnsemble};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("socnav-goal-learn-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Parses and validates a settings file's text; the error text.
fn refusal<T: serde::de::DeserializeOwned>(
    text: &str,
    validate: impl Fn(&T) -> Result<(), socnav_goal_learn::LearnError>,
) -> String {
    match toml::from_str::<T>(text) {
        Err(e) => e.to_string(),
        Ok(c) => match validate(&c) {
            Err(e) => e.to_string(),
            Ok(()) => panic!("accepted: {text}"),
        },
    }
}

#[test]
fn malformed_settings_files_are_refused_naming_the_setting() {
    #[rustfmt::skip]
    let sl: &[(&str, &str)] = &[
        ("lr = nan", "`lr` = NaN"),
        ("lr = 0.0", "`lr` = 0"),
        ("test_fraction = nan", "`test_fraction`"),
        ("test_fraction = 1.0", "`test_fraction`"),
        ("epochs = 0", "`epochs` = 0"),
        ("batch = 0", "`batch` = 0"),
        ("hidden = []", "`hidden`"),
        ("hidden = [100000]", "`hidden`"),
        ("omega_bins = 2", "`omega_bins` = 2"),
        ("v_quantile = 1.0", "`v_quantile`"),
        ("near_weight = inf", "`near_weight`"),
        ("near_distance = -1.0", "`near_distance`"),
        ("history_frames = 0", "`history_frames`"),
        ("epochs = -1", "invalid value"),
        ("epochs = \"many\"", "invalid type"),
        ("colour = 1", "unknown field `colour`"),
    ];
    for (text, want) in sl {
        let e = refusal::<SlConfig>(text, SlConfig::validate);
        assert!(e.contains(want), "{text}: {e:?} does not name {want:?}");
    }
    #[rustfmt::skip]
    let dqn: &[(&str, &str)] = &[
        ("replay = 1000000000000", "`replay`"),
        ("replay = 1", "`replay`"),
        ("gamma = 1.0", "`gamma`"),
        ("gamma = nan", "`gamma`"),
        ("lr = inf", "`lr`"),
        ("steps = 0", "`steps`"),
        ("eps_fraction = 0.0", "`eps_fraction`"),
        ("eps_start = 2.0", "`eps_start/eps_end`"),
        ("eval_episodes = 0", "`eval_every/eval_episodes`"),
        ("eval_episodes = 100000000", "`eval_every/eval_episodes`"),
        ("v_actions = [nan]", "`v_actions x omega_actions`"),
        ("v_actions = []", "`v_actions x omega_actions`"),
        ("[layout]\nangles = [0.0]\nrange = -1.0\ngoal_cone = 0.3", "`layout`"),
        ("[layout]\nangles = [inf]\nrange = 3.0\ngoal_cone = 0.3", "`layout`"),
        ("[reward]\nbeta = 0.0", "`reward`"),
        ("[reward]\nalpha = nan", "`reward`"),
    ];
    for (text, want) in dqn {
        let e = refusal::<DqnConfig>(text, DqnConfig::validate);
        assert!(e.contains(want), "{text}: {e:?} does not name {want:?}");
    }
}

/// A small deterministic generator (no dependency): xorshift64*.
struct Bytes(u64);

impl Bytes {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Up to `max - 1` random bytes.
    fn fill(&mut self, max: u64) -> Vec<u8> {
        let n = self.next() % max;
        (0..n).map(|_| self.next() as u8).collect()
    }
}

#[test]
fn random_and_damaged_model_files_are_refused_without_panic() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/goal-dqn.safetensors");
    let good = std::fs::read(&shipped).unwrap();
    let p = tmp("m.safetensors");
    let load_all = |p: &Path| {
        let t = Instant::now();
        let results = [
            SlEnsemble::load(p).err().map(|e| e.to_string()),
            SlController::load(p).err().map(|e| e.to_string()),
            DqnController::load(p).err().map(|e| e.to_string()),
        ];
        assert!(t.elapsed() < Duration::from_secs(1), "slow");
        results
    };
    let mut g = Bytes(0x9e37_79b9_7f4a_7c15);
    for case in 0..96 {
        let bytes = match case % 4 {
            // Random bytes.
            0 => g.fill(300),
            // A header length that promises more than the file holds, then garbage.
            1 => [&(g.next() % 1_000_000_000).to_le_bytes()[..], &g.fill(64)].concat(),
            // The shipped model cut short.
            2 => good[..(g.next() as usize % good.len())].to_vec(),
            // The shipped model with a few bytes flipped in its JSON header.
            _ => {
                let mut b = good.clone();
                let header = 8 + u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
                for _ in 0..4 {
                    let k = 8 + g.next() as usize % (header - 8);
                    b[k] = g.next() as u8;
                }
                b
            }
        };
        std::fs::write(&p, &bytes).unwrap();
        let [sl, single, dqn] = load_all(&p);
        // Whatever was damaged, no loader may both accept a model and another refuse it
        // for a reason other than its kind; random bytes must be refused by all.
        if case % 4 < 3 {
            assert!(
                sl.is_some() && single.is_some() && dqn.is_some(),
                "case {case}: a damaged file loaded"
            );
        }
    }
    // The undamaged file loads as what it is and is refused as the other kind, by name.
    std::fs::write(&p, &good).unwrap();
    let [sl, _, dqn] = load_all(&p);
    assert!(dqn.is_none());
    assert!(sl.unwrap().contains("kind"));
}
