//! Why the web game could not start or stopped: the session could not start (no episodes
//! asked for), the address could not be bound, or the demonstration file could not be
//! written (naming the file).

/// A web game error.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    /// The server could not listen.
    #[error("listening on {addr}: {message}")]
    Bind {
        /// The address.
        addr: String,
        /// Why.
        message: String,
    },
    /// The session could not start (no episodes asked for).
    #[error(transparent)]
    Session(#[from] socnav_goal::GameError),
    /// The session failed (writing the demonstrations).
    #[error(transparent)]
    Game(#[from] socnav_goal::GoalError),
}
