//! socnav-experiment: experiment plans and reports (skeleton; being built).
