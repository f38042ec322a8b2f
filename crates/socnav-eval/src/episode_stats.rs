//! Per-episode figures computed from an episode log: the rows of `episodes.csv` and the
//! inputs of the aggregate metrics (`spec/metrics.md`).

use serde::Serialize;
use socnav_sim::{EpisodeLog, Outcome};

/// Radius of the intimate zone (HuNavSim), metres between centres.
pub const INTIMATE_ZONE: f64 = 0.45;
/// Radius of the personal zone (HuNavSim), metres between centres.
pub const PERSONAL_ZONE: f64 = 1.2;

/// The figures of one episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeStats {
    /// Case index within the phase.
    pub case: u64,
    /// Stream seed of the case.
    pub seed: u64,
    /// Final outcome name.
    pub outcome: &'static str,
    /// Episode duration, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
    /// CrowdNav's discounted return.
    pub discounted_return: f64,
    /// Robot path length, metres.
    pub path_length: f64,
    /// Straight-line start-to-goal distance, metres.
    pub straight_distance: f64,
    /// This episode's SPL term: success * straight / max(path, straight).
    pub spl: f64,
    /// Smallest robot–human gap over the episode (negative on collision), if any humans.
    pub min_distance: Option<f64>,
    /// Steps whose outcome was Danger.
    pub danger_steps: usize,
    /// Sum of the closest gaps over the Danger steps.
    pub danger_gap_sum: f64,
    /// Mean absolute jerk, m/s^3 (needs at least 3 steps).
    pub jerk: Option<f64>,
    /// Share of steps with a human centre within 0.45 m of the robot centre.
    pub intimate_share: f64,
    /// Share of steps with a human centre within 1.2 m of the robot centre.
    pub personal_share: f64,
    /// Smallest constant-velocity time to collision over the episode, seconds, if any.
    pub min_time_to_collision: Option<f64>,
    /// Humans that never reached their goal.
    pub humans_not_at_goal: usize,
    /// Number of humans.
    pub humans: usize,
    /// Reward-vector sums: collision, discomfort, goal, progress, time.
    pub reward_collision: f64,
    /// See `reward_collision`.
    pub reward_discomfort: f64,
    /// See `reward_collision`.
    pub reward_goal: f64,
    /// See `reward_collision`.
    pub reward_progress: f64,
    /// See `reward_collision`.
    pub reward_time: f64,
}

/// Smallest t >= 0 with |p + v t| <= r (0 if already within r); `None` if never.
fn time_to_collision(p: [f64; 2], v: [f64; 2], r: f64) -> Option<f64> {
    let c = p[0] * p[0] + p[1] * p[1] - r * r;
    if c <= 0.0 {
        return Some(0.0);
    }
    let a = v[0] * v[0] + v[1] * v[1];
    let b = 2.0 * (p[0] * v[0] + p[1] * v[1]);
    if a == 0.0 || b >= 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    Some((-b - disc.sqrt()) / (2.0 * a))
}

impl EpisodeStats {
    /// Computes the figures of one episode with discount `gamma`.
    pub fn of(log: &EpisodeLog, gamma: f64) -> Self {
        let dt = log.time_step;
        let pos = |k: usize| [log.frames[k].robot[0], log.frames[k].robot[1]];
        let path_length: f64 = (1..log.frames.len())
            .map(|k| {
                let (a, b) = (pos(k - 1), pos(k));
                ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
            })
            .sum();
        let (s, g) = (log.robot.start, log.robot.goal);
        let straight = ((g[0] - s[0]).powi(2) + (g[1] - s[1]).powi(2)).sqrt();
        let success = matches!(log.outcome, Outcome::ReachGoal);
        let spl = if success {
            straight / path_length.max(straight).max(f64::MIN_POSITIVE)
        } else {
            0.0
        };

        let min_distance = log.steps.iter().filter_map(|s| s.d_min).reduce(f64::min);
        let (mut danger_steps, mut danger_gap_sum) = (0, 0.0);
        for st in &log.steps {
            if let Outcome::Danger { d_min } = st.outcome {
                danger_steps += 1;
                danger_gap_sum += d_min;
            }
        }

        let vel = |k: usize| [log.frames[k].robot[2], log.frames[k].robot[3]];
        let acc: Vec<[f64; 2]> = (1..log.frames.len())
            .map(|k| {
                let (a, b) = (vel(k - 1), vel(k));
                [(b[0] - a[0]) / dt, (b[1] - a[1]) / dt]
            })
            .collect();
        let jerks: Vec<f64> = acc
            .windows(2)
            .map(|w| {
                (((w[1][0] - w[0][0]) / dt).powi(2) + ((w[1][1] - w[0][1]) / dt).powi(2)).sqrt()
            })
            .collect();
        let jerk = (!jerks.is_empty()).then(|| jerks.iter().sum::<f64>() / jerks.len() as f64);

        let (mut intimate, mut personal) = (0usize, 0usize);
        let mut min_ttc: Option<f64> = None;
        for (k, f) in log.frames.iter().enumerate() {
            let r = f.robot;
            let near = |zone: f64| {
                f.humans
                    .iter()
                    .any(|h| (h[0] - r[0]).powi(2) + (h[1] - r[1]).powi(2) < zone * zone)
            };
            if k > 0 {
                intimate += usize::from(near(INTIMATE_ZONE));
                personal += usize::from(near(PERSONAL_ZONE));
            }
            if k + 1 < log.frames.len() {
                // Velocities that hold during step k are those recorded after it.
                let next = &log.frames[k + 1];
                for (i, h) in f.humans.iter().enumerate() {
                    let hv = next.humans[i];
                    let p = [h[0] - r[0], h[1] - r[1]];
                    let v = [hv[2] - next.robot[2], hv[3] - next.robot[3]];
                    if let Some(t) =
                        time_to_collision(p, v, log.humans[i].radius + log.robot.radius)
                    {
                        min_ttc = Some(min_ttc.map_or(t, |m: f64| m.min(t)));
                    }
                }
            }
        }
        let steps = log.steps.len();
        let share = |c: usize| {
            if steps == 0 {
                0.0
            } else {
                c as f64 / steps as f64
            }
        };
        let rv = log.reward_vector_sum();
        EpisodeStats {
            case: log.case.case,
            seed: log.case.seed,
            outcome: log.outcome.name(),
            time: log.time,
            steps,
            discounted_return: log.discounted_return(gamma),
            path_length,
            straight_distance: straight,
            spl,
            min_distance,
            danger_steps,
            danger_gap_sum,
            jerk,
            intimate_share: share(intimate),
            personal_share: share(personal),
            min_time_to_collision: min_ttc,
            humans_not_at_goal: log.human_goal_times.iter().filter(|t| t.is_none()).count(),
            humans: log.humans.len(),
            reward_collision: rv.collision,
            reward_discomfort: rv.discomfort,
            reward_goal: rv.goal,
            reward_progress: rv.progress,
            reward_time: rv.time,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::time_to_collision;

    #[test]
    fn time_to_collision_head_on_and_diverging() {
        // 2 m apart, closing at 1 m/s, radii sum 1 -> contact after 1 s.
        assert_eq!(time_to_collision([2.0, 0.0], [-1.0, 0.0], 1.0), Some(1.0));
        assert_eq!(time_to_collision([2.0, 0.0], [1.0, 0.0], 1.0), None);
        assert_eq!(time_to_collision([0.5, 0.0], [1.0, 0.0], 1.0), Some(0.0));
        assert_eq!(time_to_collision([2.0, 5.0], [-1.0, 0.0], 1.0), None);
    }
}
