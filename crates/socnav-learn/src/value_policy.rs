//! The value-network robot policy: CrowdNav's one-step look-ahead. For every candidate
//! action, value = reward(s, a) + gamma^(dt * v_pref) * V(s'), with the humans' next
//! states from the simulator's plan (`query_env`); all candidates are evaluated as one
//! batch. In training, epsilon-greedy exploration draws from the scenario stream exactly
//! as CrowdNav does (one `random()` per step after the at-goal check, `choice(81)` when
//! exploring).

use crate::network::ValueNetwork;
use crate::reward_source::RewardSource;
use crate::state::StateBatch;
use socnav_nn::TapePool;
use socnav_policy::action_space;
use socnav_policy::{ActContext, Decision, RobotPolicy};
use socnav_sim::{Action, Kinematics, ObservableState, PolicyInfo, Transition, World};
use std::sync::Arc;

/// Whether the policy explores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Epsilon-greedy (training episodes).
    Explore,
    /// Greedy (validation, test, deployment).
    Greedy,
}

/// The order in which the look-ahead feeds the humans' next states to the network. Only
/// LSTM-RL, whose LSTM reads the humans in sequence, depends on it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LookaheadOrder {
    /// The network's own encoding: LSTM-RL by decreasing distance to the robot, as the
    /// LSTM-RL paper says and as socnav trains it.
    #[default]
    Network,
    /// The simulator's human order, unsorted: what CrowdNav's `MultiHumanRL.predict`
    /// scores (its `query_env` look-ahead returns the humans in the environment's order,
    /// so the distance sort of `LstmRL.predict` never reaches them). Use it to evaluate
    /// LSTM-RL weights trained by CrowdNav as CrowdNav does.
    Crowdnav,
}

impl LookaheadOrder {
    /// Every order.
    pub const ALL: [LookaheadOrder; 2] = [LookaheadOrder::Network, LookaheadOrder::Crowdnav];

    /// The name (`network`, `crowdnav`).
    pub fn name(self) -> &'static str {
        match self {
            LookaheadOrder::Network => "network",
            LookaheadOrder::Crowdnav => "crowdnav",
        }
    }
}
socnav_sim::impl_from_name!(LookaheadOrder, "look-ahead order");

/// A robot policy driven by a value network.
#[derive(Debug, Clone)]
pub struct ValuePolicy {
    net: Arc<ValueNetwork>,
    reward: Arc<dyn RewardSource>,
    gamma: f64,
    kinematics: Kinematics,
    max_rotation: f64,
    actions: Vec<Action>,
    /// Exploration rate in [`Mode::Explore`].
    pub epsilon: f64,
    /// Explore or act greedily.
    pub mode: Mode,
    /// The order of the humans in the look-ahead (see [`LookaheadOrder`]).
    pub lookahead_order: LookaheadOrder,
    /// Whether decisions report every action's look-ahead value
    /// ([`PolicyInfo::action_values`], for the episode viewer).
    pub log_action_values: bool,
    rows: Vec<f32>,
    maps: Vec<f32>,
    rewards: Vec<f64>,
    transitions: Vec<Transition>,
    pool: TapePool,
}

/// A stand-in for an empty crowd: one motionless human far away (the networks need at
/// least one human; CrowdNav's mixed scenes do the same).
pub fn phantom_human(world: &World) -> ObservableState {
    let r = world.robot();
    ObservableState {
        px: r.px + 1e3,
        py: r.py + 1e3,
        vx: 0.0,
        vy: 0.0,
        radius: 0.3,
    }
}

impl ValuePolicy {
    /// A greedy policy with discount `gamma` (CrowdNav: 0.9).
    pub fn new(
        net: Arc<ValueNetwork>,
        reward: Arc<dyn RewardSource>,
        gamma: f64,
        kinematics: Kinematics,
        max_rotation: f64,
    ) -> Self {
        Self {
            net,
            reward,
            gamma,
            kinematics,
            max_rotation,
            actions: Vec::new(),
            epsilon: 0.0,
            mode: Mode::Greedy,
            lookahead_order: LookaheadOrder::Network,
            log_action_values: false,
            rows: Vec::new(),
            maps: Vec::new(),
            rewards: Vec::new(),
            transitions: Vec::new(),
            pool: TapePool::default(),
        }
    }

    /// The network.
    pub fn network(&self) -> &Arc<ValueNetwork> {
        &self.net
    }

    /// Replaces the network (after training steps).
    pub fn set_network(&mut self, net: Arc<ValueNetwork>) {
        self.net = net;
    }

    fn ensure_actions(&mut self, v_pref: f64) {
        if self.actions.is_empty() {
            self.actions = match self.kinematics {
                Kinematics::Holonomic => action_space::holonomic(v_pref),
                Kinematics::Unicycle => action_space::unicycle(v_pref, self.max_rotation),
            };
        }
    }

    /// Every candidate action's look-ahead terms, in action-space order: the action, its
    /// immediate reward r(s, a) and V(s') of the state it leads to (its score is
    /// `r + gamma^(dt * v_pref) * V(s')`, [`ValuePolicy::discount_per_step`]). For
    /// diagnostics (what the policy weighs where it stalls); [`ValuePolicy::greedy`] is
    /// the same computation without the copies.
    pub fn action_scores(
        &mut self,
        world: &World,
        next_humans: &[ObservableState],
    ) -> Vec<(Action, f64, f64)> {
        let (values, _) = self.score(world, next_humans);
        self.actions
            .iter()
            .zip(&self.rewards)
            .zip(&values)
            .map(|((a, r), v)| (*a, *r, *v as f64))
            .collect()
    }

    /// The look-ahead's discount for one step in `world`: gamma^(dt * v_pref).
    pub fn discount_per_step(&self, world: &World) -> f64 {
        self.gamma
            .powf(world.params().time_step * world.robot().v_pref)
    }

    /// Scores every action by one-step look-ahead; returns (index, value, attention of the
    /// chosen action's humans).
    pub fn greedy(
        &mut self,
        world: &World,
        next_humans: &[ObservableState],
    ) -> (usize, f64, Option<Vec<f64>>) {
        let (values, attention) = self.score(world, next_humans);
        let gamma_bar = self.discount_per_step(world);
        let mut best = (0, f64::NEG_INFINITY);
        for (i, (r, v)) in self.rewards.iter().zip(&values).enumerate() {
            let q = r + gamma_bar * *v as f64;
            if q > best.1 {
                best = (i, q);
            }
        }
        let att = attention.map(|a| {
            let n = next_humans.len().max(1);
            a[best.0 * n..(best.0 + 1) * n]
                .iter()
                .map(|&w| w as f64)
                .collect()
        });
        (
            best.0,
            best.1,
            if next_humans.is_empty() { None } else { att },
        )
    }

    /// Fills `self.rewards` with every action's immediate reward and returns V(s') of
    /// every action with the attention weights (actions x humans) where the net has them.
    fn score(
        &mut self,
        world: &World,
        next_humans: &[ObservableState],
    ) -> (Vec<f32>, Option<Vec<f32>>) {
        let robot = *world.robot();
        self.ensure_actions(robot.v_pref);
        let mut enc = *self.net.encoding();
        if self.lookahead_order == LookaheadOrder::Crowdnav {
            enc.sort_by_distance = false;
        }
        let phantom;
        let humans: &[ObservableState] = if next_humans.is_empty() {
            phantom = [phantom_human(world)];
            &phantom
        } else {
            next_humans
        };
        let maps = enc.local_map.map(|m| {
            self.maps.clear();
            crate::state::local_maps(humans, &m, &mut self.maps);
            &self.maps[..]
        });
        self.rows.clear();
        self.rewards.clear();
        self.transitions.clear();
        for a in &self.actions {
            let t = world.lookahead(*a);
            enc.push_rows(&t.robot_state(&robot), humans, maps, &mut self.rows);
            self.transitions.push(t);
        }
        let sizes = vec![humans.len(); self.actions.len()];
        let batch = StateBatch::new(std::mem::take(&mut self.rows), enc.row_width(), &sizes);
        self.reward
            .rewards(&self.transitions, Some(&batch), &mut self.rewards);
        let (values, attention) = self.net.values_pooled(&batch, &mut self.pool);
        self.rows = batch.rows.data;
        (values, attention)
    }
}

impl RobotPolicy for ValuePolicy {
    fn name(&self) -> &str {
        self.net.kind().name()
    }

    fn multiagent(&self) -> bool {
        self.net.kind().multiagent()
    }

    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision {
        let robot = *ctx.world.robot();
        if robot.reached_goal() {
            return match self.kinematics {
                Kinematics::Holonomic => Action::Holonomic { vx: 0.0, vy: 0.0 },
                Kinematics::Unicycle => Action::Unicycle { v: 0.0, r: 0.0 },
            }
            .into();
        }
        self.ensure_actions(robot.v_pref);
        let p = ctx.rng.random();
        if self.mode == Mode::Explore && p < self.epsilon {
            let i = ctx.rng.below(self.actions.len() as u64) as usize;
            return self.actions[i].into();
        }
        if self.log_action_values {
            let scores = self.action_scores(ctx.world, &ctx.plan.next_states);
            let gamma_bar = self.discount_per_step(ctx.world);
            let q: Vec<f64> = scores.iter().map(|(_, r, v)| r + gamma_bar * v).collect();
            let (i, value, attention) = self.greedy(ctx.world, &ctx.plan.next_states);
            return Decision {
                action: self.actions[i],
                info: Some(PolicyInfo {
                    attention,
                    value: Some(value),
                    action_values: Some(q),
                }),
            };
        }
        let (i, value, attention) = self.greedy(ctx.world, &ctx.plan.next_states);
        Decision {
            action: self.actions[i],
            info: Some(PolicyInfo {
                attention,
                value: Some(value),
                action_values: None,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::NetKind;
    use crate::reward_source::CrowdNavReward;
    use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};

    /// The scores of every action on test case 0's first step, with the humans' planned
    /// next states, under `order`.
    fn scores(kind: NetKind, order: LookaheadOrder) -> Vec<(Action, f64, f64)> {
        let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
        env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(0),
            multiagent: true,
        })
        .unwrap();
        let world = env.world_mut();
        let plan = world.plan();
        let net = ValueNetwork::new(kind, Kinematics::Holonomic, 3);
        let mut policy = ValuePolicy::new(
            Arc::new(net),
            Arc::new(CrowdNavReward),
            0.9,
            Kinematics::Holonomic,
            std::f64::consts::FRAC_PI_4,
        );
        policy.lookahead_order = order;
        policy.action_scores(world, &plan.next_states)
    }

    #[test]
    fn the_crowdnav_look_ahead_order_changes_lstm_rl_values_and_nothing_else() {
        let lstm = |o| scores(NetKind::LstmRl, o);
        assert_ne!(
            lstm(LookaheadOrder::Network),
            lstm(LookaheadOrder::Crowdnav),
            "LSTM-RL reads the humans in sequence"
        );
        for kind in [NetKind::Cadrl, NetKind::Sarl] {
            assert_eq!(
                scores(kind, LookaheadOrder::Network),
                scores(kind, LookaheadOrder::Crowdnav),
                "{}",
                kind.name()
            );
        }
        for o in LookaheadOrder::ALL {
            assert_eq!(o.name().parse::<LookaheadOrder>().unwrap(), o);
        }
        assert!("sorted".parse::<LookaheadOrder>().is_err());
    }

    /// Logging the action values changes no decision, and the logged values are the
    /// look-ahead's: 81 of them, the chosen action's the largest and the decision's value.
    #[test]
    fn logged_action_values_are_the_lookahead_scores_and_change_no_decision() {
        let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
        env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(1),
            multiagent: true,
        })
        .unwrap();
        let net = Arc::new(ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 5));
        let make = |log: bool| {
            let mut p = ValuePolicy::new(
                Arc::clone(&net),
                Arc::new(CrowdNavReward),
                0.9,
                Kinematics::Holonomic,
                std::f64::consts::FRAC_PI_4,
            );
            p.log_action_values = log;
            p
        };
        let (mut plain, mut logging) = (make(false), make(true));
        let mut rng = socnav_sim::NumpyRandom::new(0);
        for _ in 0..5 {
            let world = env.world_mut();
            let plan = world.plan();
            let mut ctx = ActContext {
                world,
                plan: &plan,
                rng: &mut rng,
            };
            let a = plain.act(&mut ctx);
            let b = logging.act(&mut ctx);
            assert_eq!(a.action, b.action);
            let info = b.info.unwrap();
            let q = info.action_values.unwrap();
            assert_eq!(q.len(), 81);
            assert!(a.info.unwrap().action_values.is_none());
            let best = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!((best - info.value.unwrap()).abs() < 1e-12);
            env.world_mut().step(b.action);
        }
    }
}
