//! Property tests over every fuzz target: random bytes, random JSON values, random TOML
//! documents and mutated seed-corpus files must never panic and must each finish within
//! two seconds (measured on a watchdog thread, so a hang fails its case instead of
//! blocking the test binary). An `Err` from a parser is fine.

use proptest::prelude::*;
use socnav_fuzz::rng::Rng;
use socnav_fuzz::tree::Tree;
use socnav_fuzz::{Format, TARGETS, Target, Verdict, corpus, mutate, run_bounded};
use std::sync::OnceLock;
use std::time::Duration;

const BOUND: Duration = Duration::from_secs(2);
const CASES: u32 = 64;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: CASES,
        failure_persistence: None,
        // Fixed: the same cases on every run (exploration is the fuzzer's job).
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5_0c7a_f022),
        ..ProptestConfig::default()
    }
}

/// Runs `input` through every target; the message lists the targets that panicked or
/// outlived the bound.
fn check_all(input: &[u8], what: &str) -> Result<(), TestCaseError> {
    let failures: Vec<String> = TARGETS.iter().filter_map(|t| failure(t, input)).collect();
    prop_assert!(
        failures.is_empty(),
        "{what} ({} bytes): {}",
        input.len(),
        failures.join("; ")
    );
    Ok(())
}

fn failure(t: &Target, input: &[u8]) -> Option<String> {
    let v = run_bounded(t, input, BOUND);
    match v {
        Verdict::Returned { elapsed, .. } if elapsed <= BOUND => None,
        other => Some(format!("{}: {}", t.name, other.describe())),
    }
}

/// Every target's seeds, read once.
fn seeds() -> &'static Vec<Vec<Vec<u8>>> {
    static SEEDS: OnceLock<Vec<Vec<Vec<u8>>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        TARGETS
            .iter()
            .map(|t| corpus::seeds(t).into_iter().map(|s| s.bytes).collect())
            .collect()
    })
}

/// A random JSON-able tree (no NaN: the JSON strategy writes valid JSON only).
fn json_tree() -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        Just(Tree::Null),
        any::<bool>().prop_map(Tree::Bool),
        any::<i64>().prop_map(Tree::Int),
        prop_oneof![
            Just(1e308),
            Just(-1e308),
            Just(1e-300),
            Just(0.0),
            Just(-1.0),
            -1e6..1e6f64
        ]
        .prop_map(Tree::Float),
        "[a-z_/]{0,12}".prop_map(Tree::Str),
        Just(Tree::Str("NaN".into())),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Tree::Arr),
            prop::collection::vec(("[a-z_]{1,10}", inner), 0..6).prop_map(Tree::Map),
        ]
    })
}

/// A random TOML document: a table of scalars, arrays and sub-tables with the keys the
/// workspace's configs use, plus random ones, and NaN / infinities.
fn toml_tree() -> impl Strategy<Value = Tree> {
    let key = prop_oneof![
        Just("sim".to_string()),
        Just("robot".to_string()),
        Just("humans".to_string()),
        Just("reward".to_string()),
        Just("env".to_string()),
        Just("policy".to_string()),
        Just("human_num".to_string()),
        Just("radius".to_string()),
        Just("bounds".to_string()),
        Just("min".to_string()),
        Just("max".to_string()),
        Just("hidden".to_string()),
        "[a-z_]{1,10}",
    ];
    let leaf = prop_oneof![
        any::<bool>().prop_map(Tree::Bool),
        any::<i64>().prop_map(Tree::Int),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(1e308),
            Just(-1e308),
            Just(1e-300),
            -1e3..1e3f64
        ]
        .prop_map(Tree::Float),
        "[a-z_]{0,12}".prop_map(Tree::Str),
    ];
    let value = leaf.prop_recursive(3, 32, 5, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..5).prop_map(Tree::Arr),
            prop::collection::vec(("[a-z_]{1,8}", inner), 0..5).prop_map(Tree::Map),
        ]
    });
    prop::collection::vec((key, value), 0..8).prop_map(Tree::Map)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn every_parser_survives_random_bytes_within_two_seconds(
        bytes in prop::collection::vec(any::<u8>(), 0..2048)
    ) {
        check_all(&bytes, "random bytes")?;
    }

    #[test]
    fn every_parser_survives_random_json_values_within_two_seconds(tree in json_tree()) {
        let text = tree.to_json();
        check_all(text.as_bytes(), "random JSON")?;
        // The same value as JSON Lines: three copies, one per line.
        let lines = format!("{text}\n{text}\n\n{text}\n");
        check_all(lines.as_bytes(), "random JSON Lines")?;
    }

    #[test]
    fn every_parser_survives_random_toml_documents_within_two_seconds(tree in toml_tree()) {
        check_all(tree.to_toml().as_bytes(), "random TOML")?;
    }

    #[test]
    fn every_parser_survives_mutated_seed_files_within_two_seconds(seed in any::<u64>()) {
        // Each target gets a mutation of its own seed corpus (byte-level or structure-aware).
        let mut rng = Rng::new(seed);
        let mut failures = Vec::new();
        for (t, seeds) in TARGETS.iter().zip(seeds()) {
            let input = mutate::next_input(&mut rng, t.format, seeds);
            if let Some(f) = failure(t, &input) {
                failures.push(format!("{f} [mutated seed, rng seed {seed}]"));
            }
        }
        prop_assert!(failures.is_empty(), "{}", failures.join("; "));
    }
}

#[test]
fn every_target_has_a_seed_and_its_seeds_run_within_two_seconds() {
    for (t, seeds) in TARGETS.iter().zip(seeds()) {
        assert!(!seeds.is_empty(), "{} has no seed", t.name);
        for s in seeds {
            if let Some(f) = failure(t, s) {
                panic!("seed of {}: {f}", t.name);
            }
        }
    }
}

#[test]
fn structured_targets_accept_at_least_one_of_their_seeds() {
    // A seed corpus the parser rejects entirely would make the mutations start from
    // nothing useful; this catches a target wired to the wrong files.
    for (t, seeds) in TARGETS.iter().zip(seeds()) {
        let accepted = seeds.iter().any(|s| {
            matches!(
                run_bounded(t, s, BOUND),
                Verdict::Returned {
                    parsed: socnav_fuzz::Parsed::Ok,
                    ..
                }
            )
        });
        assert!(accepted, "{}: no seed is accepted", t.name);
    }
}

#[test]
fn a_panicking_target_is_reported_with_its_location_and_a_slow_one_as_a_hang() {
    fn boom(_: &[u8]) -> socnav_fuzz::Parsed {
        panic!("deliberate")
    }
    fn slow(_: &[u8]) -> socnav_fuzz::Parsed {
        std::thread::sleep(Duration::from_millis(400));
        socnav_fuzz::Parsed::Ok
    }
    let t = Target {
        name: "boom",
        function: "test",
        format: Format::Bytes,
        run: boom,
    };
    let v = run_bounded(&t, b"", BOUND);
    assert!(
        matches!(&v, Verdict::Panicked { message, .. } if message.contains("deliberate") && message.contains("parsers.rs")),
        "{v:?}"
    );
    let s = Target { run: slow, ..t };
    assert!(matches!(
        run_bounded(&s, b"", Duration::from_millis(50)),
        Verdict::Hung { .. }
    ));
}
