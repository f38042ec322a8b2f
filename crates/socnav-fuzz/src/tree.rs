//! A small document tree shared by the TOML and JSON mutators, with writers of its own:
//! unlike `toml::Value` / `serde_json::Value` it keeps duplicate keys, NaN and infinities,
//! integers beyond `i64` and nesting deeper than the parsers allow, so the mutated text
//! can be exactly as hostile as intended.

use std::fmt::Write;

/// A TOML or JSON value.
#[derive(Clone, Debug, PartialEq)]
pub enum Tree {
    /// JSON `null` (a TOML writer drops the entry).
    Null,
    /// A boolean.
    Bool(bool),
    /// A signed integer.
    Int(i64),
    /// An integer above `i64::MAX`.
    UInt(u64),
    /// A float (NaN and infinities allowed; JSON writes them as bare words).
    Float(f64),
    /// Text written verbatim (a huge number such as `1e999`, a TOML datetime).
    Raw(String),
    /// A string.
    Str(String),
    /// An array.
    Arr(Vec<Tree>),
    /// A table / object, in order, duplicates allowed.
    Map(Vec<(String, Tree)>),
}

impl Tree {
    /// From a parsed JSON value.
    pub fn from_json(v: &serde_json::Value) -> Self {
        use serde_json::Value as V;
        match v {
            V::Null => Tree::Null,
            V::Bool(b) => Tree::Bool(*b),
            V::Number(n) => {
                if let Some(i) = n.as_i64() {
                    Tree::Int(i)
                } else if let Some(u) = n.as_u64() {
                    Tree::UInt(u)
                } else {
                    Tree::Float(n.as_f64().unwrap_or(0.0))
                }
            }
            V::String(s) => Tree::Str(s.clone()),
            V::Array(a) => Tree::Arr(a.iter().map(Tree::from_json).collect()),
            V::Object(m) => Tree::Map(
                m.iter()
                    .map(|(k, v)| (k.clone(), Tree::from_json(v)))
                    .collect(),
            ),
        }
    }

    /// From a parsed TOML value.
    pub fn from_toml(v: &toml::Value) -> Self {
        use toml::Value as V;
        match v {
            V::Boolean(b) => Tree::Bool(*b),
            V::Integer(i) => Tree::Int(*i),
            V::Float(f) => Tree::Float(*f),
            V::String(s) => Tree::Str(s.clone()),
            V::Datetime(d) => Tree::Raw(d.to_string()),
            V::Array(a) => Tree::Arr(a.iter().map(Tree::from_toml).collect()),
            V::Table(t) => Tree::Map(
                t.iter()
                    .map(|(k, v)| (k.clone(), Tree::from_toml(v)))
                    .collect(),
            ),
        }
    }

    /// Number of nodes (this one included).
    pub fn size(&self) -> usize {
        1 + match self {
            Tree::Arr(a) => a.iter().map(Tree::size).sum(),
            Tree::Map(m) => m.iter().map(|(_, v)| v.size()).sum(),
            _ => 0,
        }
    }

    /// The `index`-th node in pre-order (0: this one); the last node when out of range.
    pub fn node_mut(&mut self, index: usize) -> &mut Tree {
        fn go<'a>(t: &'a mut Tree, index: &mut usize) -> Option<&'a mut Tree> {
            if *index == 0 {
                return Some(t);
            }
            *index -= 1;
            match t {
                Tree::Arr(a) => a.iter_mut().find_map(|c| go(c, index)),
                Tree::Map(m) => m.iter_mut().find_map(|(_, c)| go(c, index)),
                _ => None,
            }
        }
        let mut i = index.min(self.size() - 1);
        go(self, &mut i).expect("an index below the size names a node")
    }

    /// JSON text (NaN / inf written as bare words, duplicates kept).
    pub fn to_json(&self) -> String {
        let mut out = String::new();
        self.write_json(&mut out);
        out
    }

    fn write_json(&self, out: &mut String) {
        match self {
            Tree::Null => out.push_str("null"),
            Tree::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Tree::Int(i) => {
                let _ = write!(out, "{i}");
            }
            Tree::UInt(u) => {
                let _ = write!(out, "{u}");
            }
            Tree::Float(f) => {
                if f.is_nan() {
                    out.push_str("NaN");
                } else if f.is_infinite() {
                    out.push_str(if *f > 0.0 { "Infinity" } else { "-Infinity" });
                } else {
                    let _ = write!(out, "{f:?}");
                }
            }
            Tree::Raw(r) => out.push_str(r),
            Tree::Str(s) => json_string(s, out),
            Tree::Arr(a) => {
                out.push('[');
                for (i, v) in a.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    v.write_json(out);
                }
                out.push(']');
            }
            Tree::Map(m) => {
                out.push('{');
                for (i, (k, v)) in m.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    json_string(k, out);
                    out.push(':');
                    v.write_json(out);
                }
                out.push('}');
            }
        }
    }

    /// TOML text of a top-level table (`[section]` / `[[array]]` headers for nested
    /// tables, inline tables below arrays). A non-table root is written as `value = ...`.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        match self {
            Tree::Map(m) => write_table(&mut out, "", m),
            other => {
                out.push_str("value = ");
                other.write_toml_inline(&mut out);
                out.push('\n');
            }
        }
        out
    }

    fn write_toml_inline(&self, out: &mut String) {
        match self {
            Tree::Null => out.push_str("\"\""),
            Tree::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Tree::Int(i) => {
                let _ = write!(out, "{i}");
            }
            Tree::UInt(u) => {
                let _ = write!(out, "{u}");
            }
            Tree::Float(f) => {
                if f.is_nan() {
                    out.push_str("nan");
                } else if f.is_infinite() {
                    out.push_str(if *f > 0.0 { "inf" } else { "-inf" });
                } else {
                    let s = format!("{f:?}");
                    out.push_str(&s);
                }
            }
            Tree::Raw(r) => out.push_str(r),
            Tree::Str(s) => json_string(s, out),
            Tree::Arr(a) => {
                out.push('[');
                for (i, v) in a.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    v.write_toml_inline(out);
                }
                out.push(']');
            }
            Tree::Map(m) => {
                out.push('{');
                for (i, (k, v)) in m.iter().filter(|(_, v)| *v != Tree::Null).enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    toml_key(k, out);
                    out.push_str(" = ");
                    v.write_toml_inline(out);
                }
                out.push('}');
            }
        }
    }
}

fn is_table_array(v: &Tree) -> bool {
    matches!(v, Tree::Arr(a) if !a.is_empty() && a.iter().all(|e| matches!(e, Tree::Map(_))))
}

fn write_table(out: &mut String, path: &str, m: &[(String, Tree)]) {
    for (k, v) in m {
        if matches!(v, Tree::Map(_) | Tree::Null) || is_table_array(v) {
            continue;
        }
        toml_key(k, out);
        out.push_str(" = ");
        v.write_toml_inline(out);
        out.push('\n');
    }
    for (k, v) in m {
        let mut key = String::new();
        toml_key(k, &mut key);
        let sub = if path.is_empty() {
            key
        } else {
            format!("{path}.{key}")
        };
        match v {
            Tree::Map(inner) => {
                let _ = write!(out, "\n[{sub}]\n");
                write_table(out, &sub, inner);
            }
            Tree::Arr(a) if is_table_array(v) => {
                for e in a {
                    if let Tree::Map(inner) = e {
                        let _ = write!(out, "\n[[{sub}]]\n");
                        write_table(out, &sub, inner);
                    }
                }
            }
            _ => {}
        }
    }
}

fn toml_key(k: &str, out: &mut String) {
    let bare = !k.is_empty()
        && k.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    if bare {
        out.push_str(k);
    } else {
        json_string(k, out);
    }
}

/// A double-quoted string valid in both JSON and TOML.
fn json_string(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}
