//! Why the web game could not start or stopped: no episodes asked for, the address could
//! not be bound, or the demonstration file could not be written (naming the file).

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
    /// A session of no episodes.
    #[error("episodes: 0: allowed at least 1")]
    NoEpisodes,
    /// The session failed (writing the demonstrations).
    #[error(transparent)]
    Game(#[from] socnav_goal::GoalError),
}
