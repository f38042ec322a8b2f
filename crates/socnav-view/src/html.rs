//! The page: one HTML document with the style, the scripts (the player and its
//! goal-seeking drawing) and the episodes' data embedded
//! (the data as JSON in a `<script type="application/json">` element, with `<` escaped so
//! no value can end the element early). Nothing is fetched: the file opens from disk, in
//! a browser with no network.

use crate::data::ViewerEpisode;

/// The player's script (`assets/viewer.js`).
pub const VIEWER_SCRIPT: &str = include_str!("../assets/viewer.js");
/// The goal-seeking episodes' drawing (`assets/viewer_goal.js`), embedded before
/// [`VIEWER_SCRIPT`], which calls it.
pub const GOAL_SCRIPT: &str = include_str!("../assets/viewer_goal.js");
const VIEWER_STYLE: &str = include_str!("../assets/viewer.css");

/// HTML-escapes text for element content and attribute values.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Decimals kept of every number in the page's data: a micrometre, a millionth of a
/// reward. Full precision would double a 500-episode page for digits nobody reads.
const DECIMALS: i32 = 6;

/// Rounds every float in `v` to [`DECIMALS`] decimals (integers stay as they are).
fn round_numbers(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Number(n) if n.is_f64() => {
            let scale = 10f64.powi(DECIMALS);
            if let Some(r) = n
                .as_f64()
                .map(|x| (x * scale).round() / scale)
                .and_then(serde_json::Number::from_f64)
            {
                *n = r;
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(round_numbers),
        serde_json::Value::Object(map) => map.values_mut().for_each(round_numbers),
        _ => {}
    }
}

/// The viewer page of `episodes` (shown side by side, one shared time slider), titled
/// `title`.
pub fn viewer_html(episodes: &[ViewerEpisode], title: &str) -> String {
    // serde_json writes no raw `<` inside strings after this replacement, so `</script>`
    // cannot appear in the data; `\u003c` reads back as `<` in JSON.
    let mut value = serde_json::to_value(episodes).expect("episode logs serialise");
    round_numbers(&mut value);
    let data = value.to_string().replace('<', "\\u003c");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta name=\"generator\" content=\"socnav view\">\n<title>{title}</title>\n\
         <style>\n{VIEWER_STYLE}</style>\n</head>\n<body>\n<header><h1>{title}</h1>\n\
         <div id=\"controls\"></div></header>\n<main id=\"panels\"></main>\n\
         <script type=\"application/json\" id=\"episodes\">{data}</script>\n\
         <script>\n{GOAL_SCRIPT}{VIEWER_SCRIPT}</script>\n</body>\n</html>\n",
        title = escape(title),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_fetches_nothing_and_data_cannot_close_its_element() {
        let html = viewer_html(&[], "a <b> title");
        assert!(html.contains("<title>a &lt;b&gt; title</title>"));
        for external in ["http://", "https://", "src=\"", "href=\""] {
            assert!(!html.contains(external), "{external} in the page");
        }
        assert_eq!(html.matches("</script>").count(), 2);
    }
}
