//! Empty: the comparison's figures are drawn by `socnav_goal_learn::experiment_run`.
//! Left only for its `mod` line in `main.rs`; delete both together.
