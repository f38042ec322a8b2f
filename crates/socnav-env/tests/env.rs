//! Integration tests of socnav-env: CrowdNav scenes and steps through the environment
//! equal the simulator's and the CLI's, the rotated observation equals socnav-learn's
//! previous transform bit for bit, the look-ahead batch equals stepping, a vector env
//! does not depend on its thread count (and its worker pool survives panics, errors,
//! sleeps, clones and moves), and bad options name their field.

#[path = "env/crowdnav.rs"]
mod crowdnav;
#[path = "env/goal.rs"]
mod goal;
#[path = "env/vec.rs"]
mod vec;
#[path = "env/vec_threads.rs"]
mod vec_threads;
