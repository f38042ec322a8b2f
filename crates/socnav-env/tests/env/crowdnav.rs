//! CrowdNavEnv: scenes, steps, observations, look-ahead and option errors.

use socnav_env::{
    ActionKind, CrowdNavEnv, CrowdNavOptions, Env, EnvAction, EnvError, Event, ObservationKind,
    ResetRequest, Space,
};
use socnav_eval::{Suite, run_suite};
use socnav_policy::{ActContext, Decision, RobotPolicy};
use socnav_sim::{
    CrowdEnv, EnvConfig, FullState, Kinematics, ObservableState, Outcome, Phase, ResetOptions,
    ScenarioKind,
};

/// The action index a scripted run takes at step `t` (varied, deterministic).
fn scripted(t: u32) -> usize {
    1 + ((t as usize * 7 + 3) % 80)
}

/// A robot policy that plays [`scripted`] through CrowdNav's holonomic set.
#[derive(Clone)]
struct Scripted(Vec<socnav_sim::Action>);

impl RobotPolicy for Scripted {
    fn name(&self) -> &str {
        "scripted"
    }
    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision {
        self.0[scripted(ctx.world.steps())].into()
    }
}

fn env(observation: ObservationKind) -> CrowdNavEnv {
    let options = CrowdNavOptions {
        observation,
        ..Default::default()
    };
    CrowdNavEnv::new(EnvConfig::default(), options).unwrap()
}

#[test]
fn test_case_k_from_reset_is_the_scene_the_cli_evaluates_step_for_step() {
    let config = EnvConfig::default();
    let mut e = env(ObservationKind::Dict);
    let set = e.actions().discrete_set().to_vec();
    let suite = Suite {
        config: config.clone(),
        phase: Phase::Test,
        episodes: 6,
    };
    let make = || Box::new(Scripted(set.clone())) as Box<dyn RobotPolicy>;
    let logs = run_suite(&suite, &make, 2, &|_| {}).unwrap();
    for (k, log) in logs.iter().enumerate() {
        let mut obs = vec![0.0; e.obs_len()];
        let case = e
            .reset_into(ResetRequest::case(Phase::Test, k as u64), &mut obs)
            .unwrap();
        assert_eq!(case, log.case);
        // The scene is socnav_sim::CrowdEnv's test case k, bit for bit.
        let mut sim = CrowdEnv::new(config.clone()).unwrap();
        sim.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(k as u64),
            multiagent: true,
        })
        .unwrap();
        assert_eq!(e.world().robot(), sim.world().robot());
        assert_eq!(e.world().humans(), sim.world().humans());
        // And every step matches the CLI's episode log.
        for (t, rec) in log.steps.iter().enumerate() {
            let step = e
                .step_into(EnvAction::Discrete(scripted(t as u32)), &mut obs)
                .unwrap();
            assert_eq!(step.reward, rec.reward, "case {k} step {t}");
            assert_eq!(step.reward_vector, rec.reward_vector);
            assert_eq!(step.info.outcome, rec.outcome);
            let f = &log.frames[t + 1];
            let r = e.world().robot();
            assert_eq!([r.px, r.py, r.vx, r.vy, r.theta], f.robot);
            let humans: Vec<[f64; 4]> = e
                .world()
                .human_observations()
                .map(|h| [h.px, h.py, h.vx, h.vy])
                .collect();
            assert_eq!(humans, f.humans);
            assert_eq!(step.done(), t + 1 == log.steps.len());
        }
    }
}

#[test]
fn test_case_0_observation_matches_the_crowdnav_golden_positions() {
    // The positions CrowdNav's test case 0 places its humans at (socnav-sim's golden test).
    let expected = [
        (-2.662555908466, -2.837985290327),
        (-3.602510721859, 0.158978184990),
        (3.767053271373, 0.745156303018),
        (1.887199241037, -3.111198654676),
        (-3.434022685176, 2.751288189028),
    ];
    let mut e = env(ObservationKind::Dict);
    let (obs, _) = e.reset(ResetRequest::case(Phase::Test, 0)).unwrap();
    let space = e.observation_space();
    let humans = space.slice("humans", &obs).unwrap();
    for (row, (x, y)) in humans.chunks(5).zip(expected) {
        assert_eq!((row[0], row[1]), (x as f32, y as f32));
    }
    let robot = space.slice("robot", &obs).unwrap();
    assert_eq!(&robot[..7], &[0.0, -4.0, 0.0, 0.0, 0.3, 0.0, 4.0]);
    assert_eq!(space.slice("humans_mask", &obs).unwrap(), &[1.0; 5]);
}

/// socnav-learn's `state::rotate` as it was before the move (commit 47aa93d), verbatim.
fn legacy_rotate(r: &FullState, h: &ObservableState, kinematics: Kinematics) -> [f32; 13] {
    let (dx, dy) = (r.gx - r.px, r.gy - r.py);
    let rot = dy.atan2(dx);
    let (s, c) = rot.sin_cos();
    let dg = (dx * dx + dy * dy).sqrt();
    let vx = r.vx * c + r.vy * s;
    let vy = r.vy * c - r.vx * s;
    let theta = match kinematics {
        Kinematics::Unicycle => r.theta - rot,
        Kinematics::Holonomic => 0.0,
    };
    let vx1 = h.vx * c + h.vy * s;
    let vy1 = h.vy * c - h.vx * s;
    let px1 = (h.px - r.px) * c + (h.py - r.py) * s;
    let py1 = (h.py - r.py) * c - (h.px - r.px) * s;
    let da = ((r.px - h.px).powi(2) + (r.py - h.py).powi(2)).sqrt();
    [
        dg as f32,
        r.v_pref as f32,
        theta as f32,
        r.radius as f32,
        vx as f32,
        vy as f32,
        px1 as f32,
        py1 as f32,
        vx1 as f32,
        vy1 as f32,
        h.radius as f32,
        da as f32,
        (r.radius + h.radius) as f32,
    ]
}

#[test]
fn rotated_observation_is_bit_identical_to_socnav_learns_previous_rotate() {
    for kinematics in [Kinematics::Holonomic, Kinematics::Unicycle] {
        let mut config = EnvConfig::default();
        config.robot.kinematics = kinematics;
        let options = CrowdNavOptions {
            observation: ObservationKind::Rotated,
            max_humans: Some(7),
            ..Default::default()
        };
        let mut e = CrowdNavEnv::new(config, options).unwrap();
        let mut obs = vec![0.0; e.obs_len()];
        let mut rows = 0;
        for case in 0..4 {
            e.reset_into(ResetRequest::case(Phase::Test, case), &mut obs)
                .unwrap();
            for t in 0.. {
                let joint = e.observation_space().slice("joint_state", &obs).unwrap();
                let robot = *e.world().robot();
                let humans: Vec<_> = e.world().human_observations().collect();
                for (row, h) in joint.chunks(13).zip(&humans) {
                    let want = legacy_rotate(&robot, h, kinematics);
                    assert_eq!(
                        row.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                        want.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                    );
                    rows += 1;
                }
                assert!(joint[humans.len() * 13..].iter().all(|v| *v == 0.0));
                let own = e.observation_space().slice("robot", &obs).unwrap();
                assert_eq!(own, &legacy_rotate(&robot, &humans[0], kinematics)[..6]);
                if e.step_into(EnvAction::Discrete(scripted(t)), &mut obs)
                    .unwrap()
                    .done()
                {
                    break;
                }
            }
        }
        assert!(rows > 100);
    }
}

#[test]
fn standing_still_times_out_as_truncated_not_terminated() {
    let mut e = env(ObservationKind::Flat);
    let mut obs = vec![0.0; e.obs_len()];
    // A scene where the crowd passes by a robot that stops: find one that times out.
    let mut seen = false;
    for case in 0..20 {
        e.reset_into(ResetRequest::case(Phase::Test, case), &mut obs)
            .unwrap();
        let last = loop {
            let s = e.step_into(EnvAction::Discrete(0), &mut obs).unwrap();
            if s.done() {
                break s;
            }
            assert!(!s.terminated && !s.truncated);
        };
        if last.info.event == Event::Timeout {
            assert!(last.truncated && !last.terminated, "{last:?}");
            assert_eq!(last.reward, 0.0);
            assert_eq!(last.info.outcome, Outcome::Timeout);
            seen = true;
        } else {
            assert!(last.terminated && !last.truncated, "{last:?}");
        }
        assert!(matches!(
            e.step_into(EnvAction::Discrete(0), &mut obs),
            Err(EnvError::NeedsReset)
        ));
    }
    assert!(seen, "no test case among 20 timed out for a standing robot");
}

#[test]
fn lookahead_batch_equals_stepping_a_clone_with_each_action() {
    for kind in [
        ObservationKind::Dict,
        ObservationKind::Rotated,
        ObservationKind::Flat,
    ] {
        let mut e = env(kind);
        let mut obs = vec![0.0; e.obs_len()];
        e.reset_into(ResetRequest::case(Phase::Test, 3), &mut obs)
            .unwrap();
        for t in 0..6 {
            let before = e.clone();
            let batch = e.lookahead().unwrap();
            assert_eq!(batch.len(), 81);
            for a in 0..81 {
                let mut c = before.clone();
                let (next, step) = c.step(EnvAction::Discrete(a)).unwrap();
                assert_eq!(batch.observation(a), &next[..], "{kind:?} t {t} action {a}");
                assert_eq!(batch.steps[a], step);
            }
            // Looking ahead does not change the trajectory.
            let mut plain = before.clone();
            let (want, want_step) = plain.step(EnvAction::Discrete(scripted(t))).unwrap();
            let got_step = e
                .step_into(EnvAction::Discrete(scripted(t)), &mut obs)
                .unwrap();
            assert_eq!((obs.clone(), got_step), (want, want_step));
        }
    }
}

#[test]
fn spaces_contain_every_observation_of_every_kind_and_kinematics() {
    for kinematics in [Kinematics::Holonomic, Kinematics::Unicycle] {
        for kind in [
            ObservationKind::Dict,
            ObservationKind::Rotated,
            ObservationKind::Flat,
        ] {
            for action in [ActionKind::Discrete, ActionKind::Continuous] {
                let mut config = EnvConfig::default();
                config.robot.kinematics = kinematics;
                config.sim.test_sim = ScenarioKind::Mixed;
                let options = CrowdNavOptions {
                    observation: kind,
                    action,
                    ..Default::default()
                };
                let mut e = CrowdNavEnv::new(config, options).unwrap();
                let mut obs = vec![0.0; e.obs_len()];
                for case in 0..5 {
                    e.reset_into(ResetRequest::case(Phase::Test, case), &mut obs)
                        .unwrap();
                    assert!(e.observation_space().contains(&obs), "{kind:?} {obs:?}");
                    for t in 0..40 {
                        let a = match action {
                            ActionKind::Discrete => EnvAction::Discrete(scripted(t)),
                            ActionKind::Continuous => {
                                EnvAction::Continuous([(t as f64 * 0.7).sin() * 2.0, 0.9])
                            }
                        };
                        let s = e.step_into(a, &mut obs).unwrap();
                        assert!(e.observation_space().contains(&obs), "{kind:?} {obs:?}");
                        if s.done() {
                            break;
                        }
                    }
                }
                if let Space::Discrete { n } = e.action_space() {
                    assert_eq!(*n, 81);
                }
            }
        }
    }
}

#[test]
fn gymnasium_seed_selects_the_case_and_unseeded_resets_continue_from_it() {
    let mut e = env(ObservationKind::Dict);
    let (a, ca) = e.reset(ResetRequest::seeded(Phase::Train, 42)).unwrap();
    let (_, cb) = e.reset(ResetRequest::next(Phase::Train)).unwrap();
    assert_eq!((ca.case, cb.case), (42, 43));
    let (a2, _) = e.reset(ResetRequest::seeded(Phase::Train, 42)).unwrap();
    assert_eq!(a, a2);
    // The trait's seeded reset uses the options' phase (train), the same mapping.
    let (a3, c3) = e.reset_seeded(Some(42)).unwrap();
    assert_eq!((a3, c3), (a, ca));
    // A seed larger than the phase wraps into it.
    let (_, c) = e
        .reset(ResetRequest::seeded(Phase::Test, 1_000_000_007))
        .unwrap();
    assert_eq!(c.case, 1_000_000_007 % 500);
    assert_eq!(c.seed, 1000 + c.case);
    // An explicit case wins over a seed.
    let r = ResetRequest {
        seed: Some(9),
        phase: Phase::Test,
        case: Some(2),
    };
    assert_eq!(e.reset(r).unwrap().1.case, 2);
}

#[test]
fn bad_options_actions_and_buffers_give_named_errors() {
    let too_few = CrowdNavOptions {
        max_humans: Some(3),
        ..Default::default()
    };
    let err = CrowdNavEnv::new(EnvConfig::default(), too_few).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("`max_humans`") && msg.contains("5..=1000"),
        "{msg}"
    );
    let too_many = CrowdNavOptions {
        max_humans: Some(1001),
        ..Default::default()
    };
    assert!(matches!(
        CrowdNavEnv::new(EnvConfig::default(), too_many),
        Err(EnvError::InvalidOption {
            field: "max_humans",
            ..
        })
    ));
    let mut bad = EnvConfig::default();
    bad.env.time_step = -1.0;
    let msg = CrowdNavEnv::new(bad, CrowdNavOptions::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("env.time_step"), "{msg}");

    let mut e = env(ObservationKind::Dict);
    let mut obs = vec![0.0; e.obs_len()];
    assert!(matches!(
        e.step_into(EnvAction::Discrete(0), &mut obs),
        Err(EnvError::NeedsReset)
    ));
    e.reset_into(ResetRequest::case(Phase::Test, 0), &mut obs)
        .unwrap();
    assert!(matches!(
        e.step_into(EnvAction::Discrete(81), &mut obs),
        Err(EnvError::ActionOutOfRange { index: 81, n: 81 })
    ));
    assert!(matches!(
        e.step_into(EnvAction::Continuous([0.0, 1.0]), &mut obs),
        Err(EnvError::ActionKind { .. })
    ));
    let mut short = vec![0.0; 3];
    assert!(matches!(
        e.step_into(EnvAction::Discrete(0), &mut short),
        Err(EnvError::BufferSize {
            what: "observation",
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        e.reset_into(ResetRequest::case(Phase::Test, 500), &mut obs),
        Err(EnvError::Scenario(_))
    ));
}
