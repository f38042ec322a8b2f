//! What reading `train.csv` gives: a run's records ([`TrainLog`]: its RL [`Episode`]s,
//! [`Validation`]s, imitation losses and test) and the trailing moving windows the plots
//! draw from them ([`moving_mean`]). Public through `crate::train_csv`.

/// One RL episode row.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// RL episode index.
    pub episode: usize,
    /// `reach_goal`, `collision`, `timeout`.
    pub outcome: String,
    /// Discounted return.
    pub discounted_return: Option<f64>,
    /// Exploration rate.
    pub epsilon: Option<f64>,
    /// Mean batch loss after the episode.
    pub loss: Option<f64>,
}

/// One validation (or test) row.
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// RL episode at which it ran.
    pub episode: usize,
    /// Success rate.
    pub success_rate: Option<f64>,
    /// Collision rate.
    pub collision_rate: Option<f64>,
    /// Timeout rate.
    pub timeout_rate: Option<f64>,
    /// Mean discounted return.
    pub total_reward: Option<f64>,
}

/// A training run's records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainLog {
    /// RL episodes, in order.
    pub rl: Vec<Episode>,
    /// Validations during RL.
    pub val: Vec<Validation>,
    /// Imitation-learning epoch losses `(epoch, loss)`.
    pub il_loss: Vec<(usize, f64)>,
    /// Imitation demonstration episodes.
    pub il_episodes: usize,
    /// The final test row, if the run finished.
    pub test: Option<Validation>,
    /// Wall time of the last row that logs one, seconds: the run's wall time so far,
    /// counted on across resumes (`None` without a `wall_seconds` column or value).
    pub wall_seconds: Option<f64>,
    /// Bytes of the file before its first `test` row (all of it without one): what a run
    /// that goes on keeps (it tests again at its end).
    pub bytes_before_test: u64,
}

/// Trailing moving average of `values` over `window` points (shorter at the start).
pub fn moving_mean(values: &[(usize, f64)], window: usize) -> Vec<(f64, f64)> {
    let w = window.max(1);
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(values.len());
    for (i, &(x, v)) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w].1;
        }
        out.push((x as f64, sum / (i + 1).min(w) as f64));
    }
    out
}

impl TrainLog {
    /// Moving-window rate of RL episodes ending in `outcome`.
    pub fn rate(&self, outcome: &str, window: usize) -> Vec<(f64, f64)> {
        let v: Vec<(usize, f64)> = self
            .rl
            .iter()
            .map(|e| (e.episode, if e.outcome == outcome { 1.0 } else { 0.0 }))
            .collect();
        moving_mean(&v, window)
    }

    /// Moving-window mean of a per-episode figure (episodes without it are skipped).
    pub fn smoothed(&self, f: impl Fn(&Episode) -> Option<f64>, window: usize) -> Vec<(f64, f64)> {
        let v: Vec<(usize, f64)> = self
            .rl
            .iter()
            .filter_map(|e| f(e).map(|x| (e.episode, x)))
            .collect();
        moving_mean(&v, window)
    }
}
