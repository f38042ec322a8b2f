//! The `train.csv` schema: the header, the stage of a row ([`Stage`]) and a row as the
//! trainer writes it ([`Row`]), and why a record CSV could not be read ([`CsvError`]).
//! Public through `crate::train_csv`.

/// Why a record CSV (`train.csv`, `predictor.csv`) could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The file could not be opened or read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file has no header, no data rows, or a bad line or field.
    #[error("{path}:{line}: {message}")]
    Bad {
        /// The file (or the label given to [`parse`](crate::train_csv::parse)).
        path: String,
        /// 1-based line number (1 = header).
        line: usize,
        /// What is wrong, naming the column.
        message: String,
    },
}

/// The header line of `train.csv` (the columns [`Row::to_line`] writes, in order).
pub const HEADER: &str = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";

/// The stage a row belongs to (the `stage` column).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Stage {
    /// One imitation-learning demonstration episode.
    #[default]
    Il,
    /// One imitation-learning epoch (its loss).
    IlEpoch,
    /// One reinforcement-learning episode.
    Rl,
    /// A validation run during RL.
    Val,
    /// The final test.
    Test,
}

impl Stage {
    /// Every stage, in the order a run writes them.
    pub const ALL: [Stage; 5] = [
        Stage::Il,
        Stage::IlEpoch,
        Stage::Rl,
        Stage::Val,
        Stage::Test,
    ];

    /// The name in the `stage` column.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Il => "il",
            Stage::IlEpoch => "il_epoch",
            Stage::Rl => "rl",
            Stage::Val => "val",
            Stage::Test => "test",
        }
    }
}

/// The evaluation figures of a `val` or `test` row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowMetrics {
    /// Success rate.
    pub success_rate: f64,
    /// Collision rate.
    pub collision_rate: f64,
    /// Timeout rate.
    pub timeout_rate: f64,
    /// Mean navigation time of successful episodes, seconds.
    pub nav_time: f64,
    /// Mean discounted return (`total_reward` column).
    pub total_reward: f64,
}

/// One line of `train.csv`, as a run writes it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    /// Stage of the row.
    pub stage: Stage,
    /// Episode (or epoch) index within the stage.
    pub episode: usize,
    /// Outcome name (episode rows).
    pub outcome: Option<&'static str>,
    /// Episode time, seconds.
    pub time: Option<f64>,
    /// Discounted return.
    pub discounted_return: Option<f64>,
    /// Exploration rate.
    pub epsilon: Option<f64>,
    /// Mean batch loss after the episode (or the epoch's loss).
    pub loss: Option<f32>,
    /// Validation / test figures.
    pub metrics: Option<RowMetrics>,
    /// Seconds since the run started (counted on across resumes).
    pub wall_seconds: f64,
    /// Environment steps per second over the last episode (episode rows).
    pub steps_per_second: Option<f64>,
}

impl Row {
    /// The row as a line of `train.csv` (with its line end), columns as in [`HEADER`].
    /// Numbers print in Rust's shortest round-trip form; the wall time to milliseconds.
    pub fn to_line(&self) -> String {
        let o = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let m = self.metrics.as_ref();
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{}\n",
            self.stage.name(),
            self.episode,
            self.outcome.unwrap_or(""),
            o(self.time),
            o(self.discounted_return),
            o(self.epsilon),
            self.loss.map(|l| l.to_string()).unwrap_or_default(),
            o(m.map(|m| m.success_rate)),
            o(m.map(|m| m.collision_rate)),
            o(m.map(|m| m.timeout_rate)),
            o(m.map(|m| m.nav_time)),
            o(m.map(|m| m.total_reward)),
            self.wall_seconds,
            o(self.steps_per_second),
        )
    }
}
