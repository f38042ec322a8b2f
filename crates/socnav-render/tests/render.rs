//! Golden-image tests of the renderer: pixel colours at known world positions, frame
//! counts, sizes, exact reconstruction of the delta-encoded GIF, and clear errors for bad
//! input. Nothing compares files byte for byte, so encoder or rasteriser updates that keep
//! the picture keep these tests green.

use socnav_render::{FOOTER, HEADER};
use socnav_render::{FrameStyle, RenderError, ReplayOptions, Scene, render_episode};
use socnav_render::{Rgba, theme};
use socnav_render::{palette, quantise};
use socnav_sim::{
    Action, CaseId, EpisodeLog, Outcome, Phase, PolicyInfo, RewardVector, ScenarioKind,
};
use socnav_sim::{AgentSpec, Frame, StepRecord, write_jsonl_line};
use std::path::PathBuf;

const STEPS: usize = 100;

/// Robot drives (0,-4) → (0,4) in 100 steps; human 0 stands at (3, 0) with high attention,
/// human 1 walks from (-3, 3) to (-1, 3) with low attention; a square obstacle at (3, -3).
fn episode(case: u64) -> EpisodeLog {
    let spec = |start: [f64; 2], goal: [f64; 2]| AgentSpec {
        radius: 0.3,
        v_pref: 1.0,
        start,
        goal,
    };
    let frames = (0..=STEPS)
        .map(|k| {
            let s = k as f64 / STEPS as f64;
            Frame {
                t: 0.25 * k as f64,
                robot: [0.0, -4.0 + 8.0 * s, 0.0, 0.32, std::f64::consts::FRAC_PI_2],
                humans: vec![[3.0, 0.0, 0.0, 0.0], [-3.0 + 2.0 * s, 3.0, 0.08, 0.0]],
            }
        })
        .collect();
    let steps = (0..STEPS)
        .map(|k| StepRecord {
            action: Action::Holonomic { vx: 0.0, vy: 0.32 },
            reward: 0.0,
            reward_vector: RewardVector::default(),
            outcome: if k + 1 == STEPS {
                Outcome::ReachGoal
            } else {
                Outcome::Nothing
            },
            d_min: Some(1.0),
            policy_info: Some(PolicyInfo {
                attention: Some(vec![0.9, 0.1]),
                value: Some(0.5),
                action_values: None,
            }),
        })
        .collect();
    EpisodeLog {
        case: CaseId {
            phase: Phase::Test,
            case,
            seed: 1000 + case,
            scenario: ScenarioKind::CircleCrossing,
        },
        policy: "sarl".into(),
        time_step: 0.25,
        discomfort_dist: 0.2,
        robot: spec([0.0, -4.0], [0.0, 4.0]),
        humans: vec![spec([3.0, 0.0], [3.0, 0.0]), spec([-3.0, 3.0], [-1.0, 3.0])],
        obstacles: vec![vec![[2.5, -3.5], [3.5, -3.5], [3.5, -2.5], [2.5, -2.5]]],
        frames,
        steps,
        outcome: Outcome::ReachGoal,
        time: 25.0,
        human_goal_times: vec![Some(0.0), Some(25.0)],
    }
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("socnav-render-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn close(a: Rgba, b: (u8, u8, u8), tol: i32) -> bool {
    [(a.0, b.0), (a.1, b.1), (a.2, b.2)]
        .iter()
        .all(|(x, y)| (*x as i32 - *y as i32).abs() <= tol)
}

fn pixel(c: &socnav_render::Canvas, (x, y): (f32, f32)) -> (u8, u8, u8) {
    let p = c.pixmap.pixel(x.round() as u32, y.round() as u32).unwrap();
    (p.red(), p.green(), p.blue())
}

#[test]
fn frame_shows_robot_humans_by_attention_obstacle_and_goal_where_they_are() {
    let log = episode(0);
    let scene = Scene::new(&log, FrameStyle::default()).unwrap();
    let v = *scene.view();
    let c = scene.draw(50);
    assert_eq!((c.width(), c.height()), (480, 480 + HEADER + FOOTER));
    // Robot at frame 50 is at (0, 0): yellow just off-centre (the heading line is at the centre).
    assert!(
        close(theme::ROBOT, pixel(&c, v.px(-0.15, -0.1)), 6),
        "{:?}",
        pixel(&c, v.px(-0.15, -0.1))
    );
    // Human 0 has the largest attention: the high end of the scale; human 1 the low end.
    assert!(
        close(theme::ATTN_HIGH, pixel(&c, v.px(3.0, -0.17)), 8),
        "{:?}",
        pixel(&c, v.px(3.0, -0.17))
    );
    let low = socnav_render::attention_colour(0.1 / 0.9);
    assert!(
        close(low, pixel(&c, v.px(-2.0, 2.83)), 8),
        "{:?}",
        pixel(&c, v.px(-2.0, 2.83))
    );
    assert!(close(theme::OBSTACLE, pixel(&c, v.px(3.0, -3.0)), 4));
    assert!(close(theme::GOAL, pixel(&c, v.px(0.0, 4.0)), 6));
    // Empty arena far from everything stays background.
    assert!(close(theme::BACKGROUND, pixel(&c, v.px(-2.5, -2.5)), 2));
    // The robot's start is on its drawn path, not background.
    assert!(!close(theme::BACKGROUND, pixel(&c, v.px(0.0, -3.0)), 30));
}

#[test]
fn gif_has_one_frame_per_step_plus_the_initial_one_at_the_canvas_size() {
    let log = episode(0);
    let bytes = socnav_render::gif_bytes(&log, &ReplayOptions::default()).unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(&bytes[..]).unwrap();
    assert_eq!(
        (d.width(), d.height()),
        (480, 480 + (HEADER + FOOTER) as u16)
    );
    let mut n = 0;
    let mut delays = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        n += 1;
        delays.push(f.delay);
    }
    assert_eq!(n, STEPS + 1);
    assert_eq!(delays[0], 25, "0.25 s steps at speed 1");
    assert!(*delays.last().unwrap() > 100, "last frame is held");
}

#[test]
fn delta_encoded_gif_reconstructs_every_frame_exactly() {
    let log = episode(0);
    let opts = ReplayOptions {
        stride: 4,
        style: FrameStyle {
            width: 240,
            ..FrameStyle::default()
        },
        ..ReplayOptions::default()
    };
    let bytes = socnav_render::gif_bytes(&log, &opts).unwrap();
    let scene = Scene::new(&log, opts.style.clone()).unwrap();
    let mut dopts = gif::DecodeOptions::new();
    dopts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = dopts.read_info(&bytes[..]).unwrap();
    let w = d.width() as usize;
    let mut screen = vec![0u8; w * d.height() as usize];
    let mut shown = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        for y in 0..f.height as usize {
            for x in 0..f.width as usize {
                let i = f.buffer[y * f.width as usize + x];
                if Some(i) != f.transparent {
                    screen[(f.top as usize + y) * w + f.left as usize + x] = i;
                }
            }
        }
        shown.push(screen.clone());
    }
    let expected = socnav_render::frame_indices(STEPS + 1, 4);
    assert_eq!(shown.len(), expected.len());
    for (s, k) in shown.iter().zip(expected) {
        assert!(*s == quantise(&scene.draw(k).pixmap), "frame {k} differs");
    }
    // And the palette holds the robot's colour exactly.
    assert!(palette().contains(&[theme::ROBOT.0, theme::ROBOT.1, theme::ROBOT.2]));
}

#[test]
fn files_of_every_format_are_written_and_unknown_extensions_refused() {
    let t = TempDir::new("formats");
    let log = episode(3);
    let opts = ReplayOptions::default();
    for name in ["a.gif", "b.png", "sub/dir/c.svg"] {
        render_episode(&log, &t.0.join(name), &opts).unwrap();
        assert!(
            std::fs::metadata(t.0.join(name)).unwrap().len() > 100,
            "{name}"
        );
    }
    let svg = std::fs::read_to_string(t.0.join("sub/dir/c.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(
        svg.matches("<polyline").count(),
        3,
        "one path per human and the robot"
    );
    assert!(svg.contains("reach_goal"));
    let png = tiny_skia::Pixmap::load_png(t.0.join("b.png")).unwrap();
    assert_eq!((png.width(), png.height()), (480, 480 + HEADER + FOOTER));
    let e = render_episode(&log, &t.0.join("x.avi"), &opts).unwrap_err();
    assert!(e.to_string().contains(".gif"), "{e}");
    let e = render_episode(
        &log,
        &t.0.join("x.png"),
        &ReplayOptions {
            frame: Some(500),
            ..opts
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("0..=100"), "{e}");
}

#[test]
fn mp4_needs_ffmpeg_and_says_so_when_it_is_missing() {
    let t = TempDir::new("mp4");
    let out = t.0.join("e.mp4");
    let on_path = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok();
    let r = render_episode(&episode(0), &out, &ReplayOptions::default());
    if on_path {
        r.unwrap();
        assert!(out.is_file());
    } else {
        let e = r.unwrap_err();
        assert!(matches!(e, RenderError::NoFfmpeg));
        assert!(e.to_string().contains("ffmpeg") && e.to_string().contains(".gif"));
        assert!(!out.exists());
    }
}

#[test]
fn bad_episode_files_give_errors_naming_file_line_or_case() {
    let t = TempDir::new("bad");
    let missing = t.0.join("nope.jsonl");
    let e = socnav_render::load_case(&missing, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope.jsonl"), "{e}");

    let good = t.0.join("e.jsonl");
    let mut text = Vec::new();
    for c in 0..3 {
        write_jsonl_line(&mut text, &episode(c)).unwrap();
    }
    std::fs::write(&good, &text).unwrap();
    assert_eq!(socnav_render::load_case(&good, 2).unwrap().case.case, 2);
    let e = socnav_render::load_case(&good, 7).unwrap_err().to_string();
    assert!(e.contains("case 7") && e.contains("0..=2"), "{e}");

    // Cut the last line in half: a truncated file.
    let cut = t.0.join("cut.jsonl");
    std::fs::write(&cut, &text[..text.len() - 500]).unwrap();
    let e = socnav_render::load_case(&cut, 0).unwrap_err().to_string();
    assert!(e.contains("cut.jsonl:3"), "{e}");

    let mut broken = episode(0);
    broken.frames.pop();
    let e = render_episode(&broken, &t.0.join("b.gif"), &ReplayOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("101 frames") || e.to_string().contains("100 frames"),
        "{e}"
    );
}

const CSV_HEAD: &str = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";

fn train_csv(success_every: usize) -> String {
    let mut s = String::from(CSV_HEAD);
    s.push_str("il,0,reach_goal,12,0.2,,,,,,,,0.1,1\nil_epoch,0,,,,,0.01,,,,,,1,\n");
    for e in 0..400 {
        let o = if e % success_every == 0 {
            "reach_goal"
        } else {
            "collision"
        };
        s.push_str(&format!(
            "rl,{e},{o},10,0.3,{},0.001,,,,,,2,100\n",
            0.5 - e as f64 / 1000.0
        ));
        if e % 100 == 0 {
            let rate = 1.0 / success_every as f64;
            s.push_str(&format!(
                "val,{e},,,,,,{rate},{},0,11,0.25,3,\n",
                1.0 - rate
            ));
        }
    }
    s
}

fn count(c: &socnav_render::Canvas, col: Rgba, region: (u32, u32, u32, u32)) -> usize {
    let (x0, y0, x1, y1) = region;
    (x0..x1)
        .flat_map(|x| (y0..y1).map(move |y| (x, y)))
        .filter(|&(x, y)| close(col, pixel(c, (x as f32, y as f32)), 3))
        .count()
}

#[test]
fn learning_curves_draw_each_run_in_its_colour_at_the_right_level() {
    use socnav_render::parse_train_log;
    let runs = vec![
        (
            "always".to_string(),
            parse_train_log(&train_csv(1), "a.csv").unwrap(),
        ),
        (
            "half".to_string(),
            parse_train_log(&train_csv(2), "b.csv").unwrap(),
        ),
    ];
    let c = socnav_render::learning_curves(&runs, 50).unwrap();
    assert_eq!((c.width(), c.height()), socnav_render::CURVES_SIZE);
    // The success panel is the top-left one: plot area from y = 36 + 24 down by
    // (panel height - 62). Run 0 sits at rate 1 (its top), run 1 at 0.5 (its middle).
    let ph = (c.height() as f32 - 40.0) / 2.0;
    let (top, height) = (60.0, ph - 62.0);
    let (pw, x0) = ((c.width() as f32 - 16.0) / 3.0, 70.0);
    let mean_y = |col: Rgba| {
        let ys: Vec<f32> = (x0 as u32..(pw - 10.0) as u32)
            .flat_map(|x| (40..(36.0 + ph) as u32).map(move |y| (x, y)))
            .filter(|&(x, y)| close(col, pixel(&c, (x as f32, y as f32)), 40))
            .map(|(_, y)| y as f32)
            .collect();
        assert!(ys.len() > 100, "{col:?}: {} pixels", ys.len());
        ys.iter().sum::<f32>() / ys.len() as f32
    };
    let (y0, y1) = (mean_y(theme::SERIES[0]), mean_y(theme::SERIES[1]));
    assert!((y0 - top).abs() < 6.0, "run 0 at y {y0}, expected {top}");
    assert!(
        (y1 - (top + height / 2.0)).abs() < 6.0,
        "run 1 at y {y1}, expected {}",
        top + height / 2.0
    );
}

#[test]
fn learning_curve_of_a_real_run_renders_fast() {
    let csv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/sarl-5/train.csv");
    let start = std::time::Instant::now();
    let log = socnav_render::read_train_log(&csv).unwrap();
    let c = socnav_render::learning_curves(&[("sarl".into(), log)], 200).unwrap();
    let _ = c.png();
    // The target is 0.5 s optimised on one core; allow slack for a loaded test machine.
    assert!(start.elapsed().as_secs_f64() < 3.0, "{:?}", start.elapsed());
}

fn metrics_json(success: f64) -> String {
    format!(
        r#"{{"episodes": 100, "success_rate": {success}, "success_rate_ci": [{}, {}],
        "collision_rate": {c}, "collision_rate_ci": [0.0, 0.1], "timeout_rate": 0.0,
        "timeout_rate_ci": [0.0, 0.04], "nav_time": 10.5, "nav_time_ci": [10.0, 11.0],
        "discounted_reward": 0.3, "discounted_reward_ci": [0.29, 0.31],
        "discomfort_frequency": 0.01, "discomfort_frequency_ci": [0.005, 0.02],
        "min_separation_in_danger": 0.15, "path_length": 9.7, "spl": 0.8, "spl_ci": [0.75, 0.85],
        "jerk": 1.0, "intimate_intrusion": 0.0, "personal_intrusion": 0.02,
        "crowdnav_danger_frequency": 0.01}}"#,
        success - 0.05,
        (success + 0.05).min(1.0),
        c = 1.0 - success
    )
}

#[test]
fn eval_bars_are_as_tall_as_the_rates() {
    let m = |s: f64| serde_json::from_str(&metrics_json(s)).unwrap();
    let c = socnav_render::eval_bars(&[("a".into(), m(1.0)), ("b".into(), m(0.5))]).unwrap();
    let panel = (0, 0, c.width() / 2, c.height() / 2);
    let (a, b) = (
        count(&c, theme::SERIES[0], panel),
        count(&c, theme::SERIES[1], panel),
    );
    let ratio = a as f64 / b as f64;
    assert!((ratio - 2.0).abs() < 0.15, "bar areas {a} vs {b}");
}

#[test]
fn report_has_a_table_plots_commands_and_configs() {
    let t = TempDir::new("report");
    let run = t.0.join("sarl");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("metrics.json"), metrics_json(0.9)).unwrap();
    std::fs::write(run.join("config.toml"), "[env]\ntime_limit = 25\n").unwrap();
    std::fs::write(
        run.join("run.json"),
        r#"{"command": ["target/release/socnav", "eval", "--policy", "sarl"]}"#,
    )
    .unwrap();
    std::fs::write(run.join("train.csv"), train_csv(2)).unwrap();
    let rec = socnav_render::read_run("SARL", &run).unwrap();
    let out = t.0.join("out");
    let files = socnav_render::write_report(&[rec], &out, 50, "socnav report sarl").unwrap();
    let md = std::fs::read_to_string(&files.markdown).unwrap();
    assert!(md.contains("| SARL | 100 | 0.900 [0.850, 0.950]"), "{md}");
    assert!(md.contains("![") && md.contains("(eval.png)") && md.contains("(train.png)"));
    assert!(md.contains("`socnav eval --policy sarl`"));
    assert!(md.contains("```toml\n[env]\ntime_limit = 25\n```"));
    assert_eq!(files.images.len(), 2);
    assert!(files.images.iter().all(|p| p.is_file()));

    std::fs::write(run.join("metrics.json"), r#"{"episodes": 3}"#).unwrap();
    let e = socnav_render::read_run("SARL", &run)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("metrics.json") && e.contains("success_rate"),
        "{e}"
    );
}

/// A stand-in for the sensor-ray layer of the goal-seeking work: one ray from the robot.
struct Ray;

impl socnav_render::Overlay for Ray {
    fn draw(
        &self,
        c: &mut socnav_render::Canvas,
        v: &socnav_render::View,
        log: &EpisodeLog,
        k: usize,
    ) {
        let r = log.frames[k].robot;
        c.polyline(
            &[v.px(r[0], r[1]), v.px(r[0] - 2.0, r[1])],
            3.0,
            theme::TIMEOUT,
        );
    }
}

#[test]
fn overlays_draw_extra_layers_such_as_sensor_rays_under_the_agents() {
    let log = episode(0);
    let mut scene = Scene::new(&log, FrameStyle::default()).unwrap();
    let plain = scene.draw(50);
    scene.add_overlay(Box::new(Ray));
    let with_ray = scene.draw(50);
    let v = *scene.view();
    assert!(close(theme::TIMEOUT, pixel(&with_ray, v.px(-1.2, 0.0)), 4));
    assert!(!close(theme::TIMEOUT, pixel(&plain, v.px(-1.2, 0.0)), 30));
    // The robot is drawn over the ray.
    assert!(close(theme::ROBOT, pixel(&with_ray, v.px(-0.15, -0.1)), 6));
}

#[path = "render/hostile.rs"]
mod hostile;

#[test]
fn an_evaluation_draws_its_first_episodes_and_its_failures() {
    let mut logs: Vec<EpisodeLog> = (0..4).map(episode).collect();
    logs[2].outcome = Outcome::Timeout;
    let picked: Vec<u64> = socnav_render::chosen_episodes(&logs, 1, true)
        .iter()
        .map(|l| l.case.case)
        .collect();
    assert_eq!(picked, [0, 2]);
    assert!(socnav_render::chosen_episodes(&logs, 0, false).is_empty());
    let dir = std::env::temp_dir().join(format!("socnav-render-eval-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        socnav_render::render_evaluation(&logs, &dir, 0, false).unwrap(),
        0
    );
    assert!(!dir.exists(), "nothing to draw creates no folder");
    assert_eq!(
        socnav_render::render_evaluation(&logs, &dir, 1, true).unwrap(),
        2
    );
    assert!(dir.join("case-0.gif").is_file() && dir.join("case-2.gif").is_file());
    assert!(!dir.join("case-1.gif").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
