//! `socnav play`: the demonstrations game in the terminal (ratatui + crossterm; works over
//! SSH and in tmux). Arrow keys drive (up/down change speed, left/right turn while held),
//! space stops, q quits; every frame is recorded by `socnav_goal::Game`, whose file
//! appears when the session ends. `--script` plays a key string without a terminal (for
//! tests and batch recording). `--web` serves the same game to a browser instead
//! (`socnav_web`).
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::PlayArgs;
use crate::goal_common::load_map;
use anyhow::Context;
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind};
use ratatui::layout::{Constraint, Layout};
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph};
use socnav_goal::game_scene;
use socnav_goal::{Game, GameError, Key, parse_script};
use std::time::{Duration, Instant};

/// A game error in the words of the command line.
fn game_error(e: GameError) -> anyhow::Error {
    match e {
        GameError::NoEpisodes => anyhow::anyhow!("--episodes must be at least 1"),
        GameError::UnknownKey { .. } => anyhow::anyhow!("--script: {e}"),
        GameError::Demos(e) => e.into(),
    }
}

/// `--web`: the game served to a browser on 127.0.0.1 ([`socnav_web::serve`]).
fn run_web(a: PlayArgs) -> anyhow::Result<()> {
    let map = load_map(&a.map)?;
    let game = socnav_web::WebGame::new(map, a.layout.layout(), a.episodes, a.seed, &a.output)
        .map_err(|e| match e {
            socnav_web::WebError::Session(e) => game_error(e),
            other => other.into(),
        })?;
    let options = socnav_web::ServeOptions {
        port: a.port,
        frame_ms: a.frame_ms.max(10),
    };
    let game = socnav_web::serve(game, options, &mut |port| {
        println!(
            "socnav play: open http://127.0.0.1:{port}/ in a browser (Ctrl-C stops; finished episodes are saved)"
        );
    })?;
    let v = game.frame_view();
    println!(
        "{} of {} episode(s) played; wrote {}",
        v.saved,
        v.episodes,
        a.output.display()
    );
    Ok(())
}

/// Runs the game.
pub fn run(a: PlayArgs) -> anyhow::Result<()> {
    if a.web {
        return run_web(a);
    }
    let script = a
        .script
        .as_deref()
        .map(parse_script)
        .transpose()
        .map_err(game_error)?;
    let map = load_map(&a.map)?;
    let mut game =
        Game::new(map, a.layout.layout(), a.episodes, a.seed, &a.output).map_err(game_error)?;
    if let Some(script) = script {
        game.play_script(&script).map_err(game_error)?;
    } else {
        let mut terminal =
            ratatui::try_init().context("opening the terminal (use --script KEYS without one)")?;
        let frame = Duration::from_millis(a.frame_ms.max(10));
        let result = play(&mut terminal, &mut game, frame);
        ratatui::restore();
        result?;
    }
    game.finish().map_err(game_error)?;
    println!("{}; wrote {}", game.status(), a.output.display());
    Ok(())
}

fn play(
    terminal: &mut ratatui::DefaultTerminal,
    game: &mut Game,
    frame: Duration,
) -> anyhow::Result<()> {
    let mut next = Instant::now() + frame;
    while !game.finished() {
        terminal.draw(|f| {
            let [top, status, help] = Layout::vertical([
                Constraint::Min(5),
                Constraint::Length(1),
                Constraint::Length(1),
            ])
            .areas(f.area());
            let inner = Block::default()
                .borders(Borders::ALL)
                .title(" socnav play ");
            let w = top.width.saturating_sub(2) as usize;
            let h = top.height.saturating_sub(2) as usize;
            let lines: Vec<Line> = game_scene(game.session(), w, h)
                .into_iter()
                .map(Line::from)
                .collect();
            f.render_widget(Paragraph::new(lines).block(inner), top);
            f.render_widget(Paragraph::new(game.status()), status);
            f.render_widget(
                Paragraph::new("arrows: up/down speed, left/right turn   space: stop   q: quit"),
                help,
            );
        })?;
        let now = Instant::now();
        if event::poll(next.saturating_duration_since(now))? {
            if let Event::Key(k) = event::read()?
                && k.kind != KeyEventKind::Release
            {
                let key = match k.code {
                    KeyCode::Up => Some(Key::Up),
                    KeyCode::Down => Some(Key::Down),
                    KeyCode::Left => Some(Key::Left),
                    KeyCode::Right => Some(Key::Right),
                    KeyCode::Char(' ') => Some(Key::Stop),
                    KeyCode::Char('q') | KeyCode::Esc => Some(Key::Quit),
                    _ => None,
                };
                if let Some(key) = key {
                    game.key(key);
                }
            }
        } else {
            game.tick().map_err(game_error)?;
            next = Instant::now() + frame;
        }
    }
    Ok(())
}
