//! Rewrites value-network model files written before the `socnav-model/1` schema in that
//! schema, tensors untouched (see `socnav_learn::model_file`).
//!
//! ```sh
//! cargo run --release -p socnav-learn --example upgrade_model -- models/sarl.safetensors
//! cargo run --release -p socnav-learn --example upgrade_model -- models/sarl_f-5.safetensors models/sarl_f-5-reward.safetensors
//! ```
//!
//! With a second argument (a SARL_f file's reward model), its fingerprint is recorded, so
//! `socnav eval` refuses any other reward model for that file.

#![allow(clippy::print_stdout)] // a command-line tool: its output is the point

use socnav_learn::upgrade_model_file;
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let (model, reward_model) = match args.as_slice() {
        [m] => (m, None),
        [m, r] => (m, Some(r.as_path())),
        _ => {
            eprintln!("usage: upgrade_model MODEL.safetensors [REWARD_MODEL.safetensors]");
            return ExitCode::from(2);
        }
    };
    match upgrade_model_file(model, None, reward_model) {
        Ok(true) => {
            println!("{}: rewritten in socnav-model/1", model.display());
            ExitCode::SUCCESS
        }
        Ok(false) => {
            println!("{}: already in socnav-model/1", model.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
