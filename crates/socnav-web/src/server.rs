//! The web game's HTTP server, on 127.0.0.1 only (`tiny_http`, one thread: requests are
//! handled one at a time, so the session needs no lock). The page drives the clock:
//!
//! - `GET /` — the page (`assets/game.html`, script and style inline; nothing else is
//!   fetched);
//! - `GET /map` — the map, the sensors and the frame period ([`MapView`](crate::MapView));
//! - `POST /tick?key=K` — applies key `K` (`u` `d` `l` `r` `s` `q`, or none) and steps one
//!   frame; returns the frame ([`FrameView`](crate::FrameView));
//! - `GET /frame` — the current frame without stepping.
//!
//! The server ends when the session does (every episode played, or `q`).

use crate::error::WebError;
use crate::session::WebGame;
use socnav_goal::Key;
use tiny_http::{Header, Method, Response, Server};

const PAGE: &str = include_str!("../assets/game.html");

/// Where and how fast to serve.
#[derive(Clone, Copy, Debug)]
pub struct ServeOptions {
    /// TCP port on 127.0.0.1 (0: any free port).
    pub port: u16,
    /// Milliseconds per frame the page ticks at.
    pub frame_ms: u64,
}

fn json(body: String) -> Response<std::io::Cursor<Vec<u8>>> {
    let h = Header::from_bytes("Content-Type", "application/json").expect("static header");
    Response::from_string(body).with_header(h)
}

fn text(code: u16, body: &str) -> Response<std::io::Cursor<Vec<u8>>> {
    Response::from_string(body).with_status_code(code)
}

/// The key of a `key=` query value.
fn key_of(query: &str) -> Result<Option<Key>, String> {
    for pair in query.split('&') {
        if let Some(v) = pair.strip_prefix("key=") {
            let mut chars = v.chars();
            return match (chars.next(), chars.next()) {
                (None, _) => Ok(None),
                (Some(c), None) if "udlrsq".contains(c) => Ok(Key::from_script(c)),
                _ => Err(format!("key={v}: allowed u, d, l, r, s, q or nothing")),
            };
        }
    }
    Ok(None)
}

/// Serves `game` on 127.0.0.1 until the session ends; `ready(port)` is called once the
/// server listens (to print the address, open a browser, or start a test's client).
pub fn serve(
    mut game: WebGame,
    options: ServeOptions,
    ready: &mut dyn FnMut(u16),
) -> Result<WebGame, WebError> {
    let addr = format!("127.0.0.1:{}", options.port);
    let server = Server::http(&addr).map_err(|e| WebError::Bind {
        addr: addr.clone(),
        message: e.to_string(),
    })?;
    let port = server
        .server_addr()
        .to_ip()
        .map(|a| a.port())
        .unwrap_or(options.port);
    ready(port);
    for request in server.incoming_requests() {
        let url = request.url().to_string();
        let (path, query) = url.split_once('?').unwrap_or((url.as_str(), ""));
        let response = match (request.method(), path) {
            (Method::Get, "/") => {
                let h = Header::from_bytes("Content-Type", "text/html; charset=utf-8")
                    .expect("static header");
                Response::from_string(PAGE).with_header(h)
            }
            (Method::Get, "/map") => json(to_json(&game.map_view(options.frame_ms))),
            (Method::Get, "/frame") => json(to_json(&game.frame_view())),
            (Method::Post, "/tick") => match key_of(query) {
                Ok(key) => {
                    if let Some(k) = key {
                        game.key(k);
                    }
                    game.tick()?;
                    json(to_json(&game.frame_view()))
                }
                Err(message) => text(400, &message),
            },
            _ => text(404, "not found: GET /, /map, /frame; POST /tick?key=K"),
        };
        // A client that went away mid-response is not the session's problem.
        let _ = request.respond(response);
        if game.finished() {
            break;
        }
    }
    Ok(game)
}

fn to_json(v: &impl serde::Serialize) -> String {
    serde_json::to_string(v).expect("plain data serialises")
}

#[cfg(test)]
mod tests {
    use super::key_of;
    use socnav_goal::Key;

    #[test]
    fn keys_parse_from_the_query_and_others_are_refused() {
        assert_eq!(key_of("key=u").unwrap(), Some(Key::Up));
        assert_eq!(key_of("x=1&key=q").unwrap(), Some(Key::Quit));
        assert_eq!(key_of("key=").unwrap(), None);
        assert_eq!(key_of("").unwrap(), None);
        assert!(key_of("key=z").unwrap_err().contains("allowed u, d"));
        assert!(key_of("key=uu").is_err());
    }
}
