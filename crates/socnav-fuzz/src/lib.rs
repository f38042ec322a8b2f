//! Fuzzing every socnav parser and loader on stable Rust (no `cargo fuzz`, no libFuzzer):
//! a seeded generator of random, mutated and structure-aware inputs
//! ([`mutate`], [`corpus`]), one named target per parser ([`targets`]), and a harness that
//! runs each input under a panic catcher with a watchdog ([`harness`]). The `socnav-fuzz`
//! binary runs the targets for a fixed time (`scripts/fuzz.sh`); `tests/parsers.rs` runs a
//! few dozen property-test cases per target under `cargo test`.
//!
//! An `Err` from a parser is the expected answer to hostile input; a panic, an abort or an
//! input that takes longer than the bound (default 2 s) is a finding.

pub mod corpus;
pub mod fixtures;
pub mod harness;
pub mod mutate;
pub mod rng;
pub mod scratch;
pub mod targets;
pub mod tree;

pub use harness::{Verdict, run_bounded};
pub use targets::{Format, Parsed, TARGETS, Target};
