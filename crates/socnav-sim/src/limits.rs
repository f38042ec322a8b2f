//! The bounds every configuration value is checked against at load (lengths, speeds,
//! rewards, horizons): far beyond any real scene, tight enough that no later arithmetic
//! overflows or loses all precision. Their own module so that `config` and `obstacles`
//! share them without importing each other.

/// The largest length a config may hold, metres: far beyond any scene, small enough that
/// squared distances and sums of positions stay finite and exact enough in `f32` ORCA.
pub const MAX_LENGTH: f64 = 1e4;
/// The largest speed a config may hold, m/s.
pub const MAX_SPEED: f64 = 100.0;
/// The largest magnitude of a reward term: episode sums of it stay finite.
pub const MAX_REWARD: f64 = 1e6;
/// The largest ORCA time horizon, seconds.
pub const MAX_HORIZON: f64 = 1e4;
