//! Error text of the JSON record readers (`metrics.json`, `episodes.jsonl`, run records):
//! a serde_json error restated with the JSON path of the value it stopped at
//! (`frames[3].humans[1]`), whether the text was cut short, and where, so a user can find
//! the bad value in a file of thousands of lines.

/// A serde_json error on `text`, with the JSON path of the value where it happened;
/// `kind` names what the text should have been (`episode record`, `metrics file`).
pub fn describe(text: &str, e: &serde_json::Error, kind: &str) -> String {
    let msg = e.to_string();
    let msg = msg
        .rsplit_once(" at line ")
        .map_or(msg.as_str(), |(m, _)| m)
        .to_string();
    let offset = offset_of(text, e.line(), e.column());
    let path = json_path_at(text, offset);
    let what = match e.classify() {
        serde_json::error::Category::Eof => format!("truncated {kind}"),
        serde_json::error::Category::Syntax => "not JSON".to_string(),
        _ => format!("not a valid {kind}"),
    };
    let at = if path.is_empty() {
        String::new()
    } else {
        format!(" at `{path}`")
    };
    format!(
        "{what}{at}: {msg} (line {}, column {})",
        e.line(),
        e.column()
    )
}

/// Byte offset of serde_json's 1-based (`line`, `column`) in `text` (column counts bytes).
pub fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for _ in 1..line.max(1) {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    (start + column).min(text.len())
}

/// The JSON path (`frames[3].humans[1]`, `time_step`) of the innermost value being read
/// at byte `offset` of `text`: a plain scan of brackets, keys and commas.
pub fn json_path_at(text: &str, offset: usize) -> String {
    enum Level {
        Obj { key: Option<String>, want_key: bool },
        Arr { index: usize },
    }
    let bytes = text.as_bytes();
    let end = offset.min(bytes.len());
    let mut stack: Vec<Level> = Vec::new();
    let mut i = 0;
    while i < end {
        match bytes[i] {
            b'"' => {
                let start = i + 1;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                if let Some(Level::Obj { key, want_key }) = stack.last_mut()
                    && *want_key
                {
                    *key = Some(
                        text.get(start..i.min(bytes.len()))
                            .unwrap_or("?")
                            .to_string(),
                    );
                    *want_key = false;
                }
            }
            b'{' => stack.push(Level::Obj {
                key: None,
                want_key: true,
            }),
            b'[' => stack.push(Level::Arr { index: 0 }),
            b'}' | b']' => {
                stack.pop();
            }
            b',' => match stack.last_mut() {
                Some(Level::Obj { want_key, .. }) => *want_key = true,
                Some(Level::Arr { index }) => *index += 1,
                None => {}
            },
            _ => {}
        }
        i += 1;
    }
    let mut path = String::new();
    for level in &stack {
        match level {
            Level::Obj { key: Some(k), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Level::Obj { key: None, .. } => {}
            Level::Arr { index } => path.push_str(&format!("[{index}]")),
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_paths_follow_keys_and_indices() {
        let t = r#"{"a": 1, "frames": [{"t": 0}, {"t": "x"}], "b": {"c": [1, 2, 3]}}"#;
        let at = |s: &str| json_path_at(t, t.find(s).unwrap() + s.len());
        assert_eq!(at(r#""x""#), "frames[1].t");
        assert_eq!(at("2, "), "b.c[2]");
        assert_eq!(at(r#""a": 1"#), "a");
        assert_eq!(json_path_at(t, 0), "");
        assert_eq!(json_path_at(r#"{"k\"q": ["#, 99), r#"k\"q[0]"#);
    }

    #[test]
    fn errors_say_where_and_whether_the_text_was_cut_short() {
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct R {
            a: f64,
        }
        let bad = r#"{"a": "x"}"#;
        let e = serde_json::from_str::<R>(bad).unwrap_err();
        let m = describe(bad, &e, "record");
        assert!(
            m.starts_with("not a valid record at `a`: invalid type"),
            "{m}"
        );
        let cut = r#"{"a": 1"#;
        let e = serde_json::from_str::<R>(cut).unwrap_err();
        assert!(describe(cut, &e, "record").starts_with("truncated record"));
    }
}
