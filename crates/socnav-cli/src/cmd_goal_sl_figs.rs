//! Empty: the supervised regressor's figures are written by the training run itself
//! (`socnav_goal_learn::train_charts`). Left only for its `mod` line in `main.rs`; delete
//! both together.
