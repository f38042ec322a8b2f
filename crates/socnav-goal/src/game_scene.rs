//! The demonstrations game drawn as text: [`scene`] renders a [`GameSession`]'s state (walls,
//! obstacles, goal, sensor rays, the robot as an arrow) as lines of characters, which
//! `socnav play` puts in a terminal frame and any other text front end can print. Apart
//! from [`crate::game`] and [`crate::game_session`] (keys, ticks, episodes, the file),
//! which do not draw.

use crate::game_session::GameSession;
use socnav_sim::Vec2;

/// The scene as `rows` lines of `cols` characters: `#` walls and obstacles, `o`
/// moving obstacles, `G` the goal, `.` sensor rays, the robot as an arrow.
pub fn scene(game: &GameSession, cols: usize, rows: usize) -> Vec<String> {
    let (cols, rows) = (cols.max(4), rows.max(4));
    let b = game.map().bounds;
    let size = b.max - b.min;
    // Terminal cells are about twice as tall as wide.
    let scale = (size.x / cols as f64)
        .max(size.y * 0.5 / rows as f64)
        .max(1e-9);
    let (w, h) = (
        ((size.x / scale).ceil() as usize).clamp(1, cols),
        ((size.y / (2.0 * scale)).ceil() as usize).clamp(1, rows),
    );
    let mut g = vec![vec![' '; w]; h];
    let cell = |p: Vec2| -> Option<(usize, usize)> {
        let c = ((p.x - b.min.x) / scale).floor();
        let r = ((b.max.y - p.y) / (2.0 * scale)).floor();
        (c >= 0.0 && r >= 0.0 && (c as usize) < w && (r as usize) < h)
            .then_some((r as usize, c as usize))
    };
    for (r, row) in g.iter_mut().enumerate() {
        for (c, ch) in row.iter_mut().enumerate() {
            let p = Vec2::new(
                b.min.x + (c as f64 + 0.5) * scale,
                b.max.y - (r as f64 + 0.5) * 2.0 * scale,
            );
            if r == 0
                || c == 0
                || r + 1 == h
                || c + 1 == w
                || game
                    .map()
                    .polygons
                    .iter()
                    .any(|poly| socnav_sim::point_in_polygon(p, poly))
            {
                *ch = '#';
            }
        }
    }
    let pose = game.world.pose;
    let offsets = game.layout().sweep_offsets();
    let obs = game.world.observe(game.layout());
    for (a, reading) in game.layout().angles.iter().zip(&obs.readings) {
        let mid = offsets[offsets.len() / 2];
        let th = pose.heading + a + mid;
        let dir = Vec2::new(th.cos(), th.sin());
        let start = pose.position + dir * game.map().robot.radius;
        let n = ((reading / scale).ceil() as usize).max(1);
        for k in 1..=n {
            if let Some((r, c)) = cell(start + dir * (reading * k as f64 / n as f64))
                && g[r][c] == ' '
            {
                g[r][c] = '.';
            }
        }
    }
    for d in game.world.dynamic().discs() {
        if let Some((r, c)) = cell(d.position) {
            g[r][c] = 'o';
        }
    }
    if let Some((r, c)) = cell(game.world.goal) {
        g[r][c] = 'G';
    }
    if let Some((r, c)) = cell(pose.position) {
        let arrows = ['>', '/', '^', '\\', '<', '/', 'v', '\\'];
        let k = ((pose.heading.rem_euclid(std::f64::consts::TAU) / (std::f64::consts::TAU / 8.0))
            .round() as usize)
            % 8;
        g[r][c] = arrows[k];
    }
    g.into_iter().map(|row| row.into_iter().collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GoalMap, SensorLayout};
    use std::path::Path;
    use std::sync::Arc;

    #[test]
    fn the_scene_shows_robot_goal_walls_and_rays_within_the_size() {
        let map = Arc::new(
            GoalMap::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml"))
                .unwrap(),
        );
        let game = GameSession::new(map, SensorLayout::front3(), 3, 0).unwrap();
        let lines = scene(&game, 60, 20);
        let text = lines.join("\n");
        assert!(
            text.contains('G') && text.contains('#') && text.contains('.'),
            "{text}"
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 60) && lines.len() <= 20);
        assert!(
            ["<", ">", "^", "v", "/", "\\"]
                .iter()
                .any(|a| text.contains(a))
        );
    }
}
