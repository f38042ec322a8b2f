//! socnav-env: Gymnasium-shaped environments over socnav's simulators (skeleton; being built).
