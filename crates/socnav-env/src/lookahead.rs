//! The one-step look-ahead batch of a [`CrowdNavEnv`]: for every action of CrowdNav's
//! discrete set, the observation it leads to and its step result (reward, reward vector,
//! flags, outcome), in action order. This is what a SARL-style value policy evaluates
//! as one tensor (`value = r + gamma^(dt v_pref) V(s')`).
//!
//! Nothing is re-simulated: the humans' next states are the simulator's plan for the
//! step (`HumanPlan::next_states`, computed once and shared by all candidates, then
//! reused by the following [`Env::step_into`](crate::Env::step_into)), and each
//! candidate is scored by `World::lookahead`, the same function `World::apply` commits,
//! so row `a` equals what stepping with action `a` gives.

use crate::crowdnav::{CrowdNavEnv, CrowdStep, crowd_step};
use crate::error::{EnvError, check_len};

/// The look-ahead of every discrete action, owned.
#[derive(Clone, Debug, PartialEq)]
pub struct Lookahead {
    /// Values per observation.
    pub obs_len: usize,
    /// `actions x obs_len` observations, action-major.
    pub observations: Vec<f32>,
    /// Each action's step result.
    pub steps: Vec<CrowdStep>,
}

impl Lookahead {
    /// Number of candidate actions.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// True without candidates (never for CrowdNav's set).
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// The observation after action `a`.
    pub fn observation(&self, a: usize) -> &[f32] {
        &self.observations[a * self.obs_len..(a + 1) * self.obs_len]
    }
}

impl CrowdNavEnv {
    /// Number of look-ahead candidates (the discrete set's size, 81).
    pub fn lookahead_len(&self) -> usize {
        self.actions.discrete_set().len()
    }

    /// Writes the observation after each discrete action into `observations`
    /// (`lookahead_len() x obs_len`, action-major) and its step result into `steps`
    /// (cleared first). The world does not change.
    pub fn lookahead_into(
        &mut self,
        observations: &mut [f32],
        steps: &mut Vec<CrowdStep>,
    ) -> Result<(), EnvError> {
        if !self.running {
            return Err(EnvError::NeedsReset);
        }
        let width = self.layout.len();
        check_len(
            "lookahead observations",
            self.lookahead_len() * width,
            observations.len(),
        )?;
        self.ensure_plan();
        steps.clear();
        let world = self.env.world();
        let robot = *world.robot();
        for (a, out) in self
            .actions
            .discrete_set()
            .iter()
            .zip(observations.chunks_exact_mut(width))
        {
            let t = world.lookahead(*a);
            let next = t.robot_state(&robot);
            self.layout
                .write(&next, self.plan.next_states.iter().copied(), out);
            steps.push(crowd_step(&t));
        }
        Ok(())
    }

    /// [`CrowdNavEnv::lookahead_into`] into new buffers.
    pub fn lookahead(&mut self) -> Result<Lookahead, EnvError> {
        let obs_len = self.layout.len();
        let mut observations = vec![0.0; self.lookahead_len() * obs_len];
        let mut steps = Vec::with_capacity(self.lookahead_len());
        self.lookahead_into(&mut observations, &mut steps)?;
        Ok(Lookahead {
            obs_len,
            observations,
            steps,
        })
    }
}
