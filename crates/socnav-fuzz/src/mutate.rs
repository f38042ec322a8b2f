//! Input generation: random bytes, byte-level mutations of seeds (flip, insert, delete,
//! splice, repeat chunks, hostile numbers as text) and structure-aware mutations of TOML,
//! JSON, JSON Lines and safetensors inputs (parse the seed, mutate the tree — hostile
//! numbers, type changes, dropped or duplicated keys, deep nesting, long strings and
//! arrays, JSON nested inside strings such as safetensors metadata — and write it back).

use crate::rng::Rng;
use crate::targets::Format;
use crate::tree::Tree;

/// Generated inputs are cut to this many bytes.
pub const MAX_INPUT: usize = 4 << 20;

/// Numbers that break arithmetic, written as text.
const HOSTILE_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "1e308",
    "-1e308",
    "1e309",
    "1e-300",
    "5e-324",
    "NaN",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "Infinity",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999999999999999999999999",
    "4294967296",
    "2147483648",
    "1e18",
    "0.1",
    "1.7976931348623157e308",
    "0x7fffffff",
    "1_000",
];

/// Interesting float values for tree leaves.
const HOSTILE_FLOATS: &[f64] = &[
    0.0,
    -0.0,
    -1.0,
    1.0,
    1e308,
    -1e308,
    1e-300,
    5e-324,
    f64::MAX,
    f64::MIN,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e18,
    4294967296.0,
    0.5,
];

/// Interesting integers for tree leaves.
const HOSTILE_INTS: &[i64] = &[
    0,
    -1,
    1,
    2,
    i64::MAX,
    i64::MIN,
    i32::MAX as i64,
    u32::MAX as i64 + 1,
    1 << 40,
    1_000_000_000,
    -1_000_000,
];

/// Interesting strings for tree leaves.
const HOSTILE_STRINGS: &[&str] = &[
    "",
    "NaN",
    "inf",
    "-1",
    "1e308",
    "18446744073709551616",
    "collision",
    "sarl",
    "cadrl",
    "holonomic",
    "unicycle",
    "crowdnav",
    "predictor",
    "weighted",
    "\u{0}",
    "\u{202e}\u{fffd}",
    "../../..",
    "nonexistent.yaml",
    "lab.pgm",
    "ros/lab.yaml",
    "F16",
    "I64",
    "publish",
    "/odom",
    "/scan",
    "/goal",
    "/sonar0",
];

/// Tokens for the byte-level mutator.
const TOKENS: &[&str] = &[
    "[", "]", "{", "}", "[[", "]]", "=", ":", ",", "\"", "'", "\n", "#", "[sim]", "[robot]",
    "[humans]", "[reward]", "[env]", "null", "true", "false", "\"\":", "\\u0000", "P5", "P2",
    "\r\n", "\t", "'''", "\"\"\"",
];

/// A random input: random bytes, printable text or a soup of tokens and numbers.
pub fn random_input(rng: &mut Rng) -> Vec<u8> {
    let len = match rng.below(10) {
        0 => 0,
        1..=6 => rng.below(64),
        7 | 8 => rng.below(1024),
        _ => rng.below(16 * 1024),
    };
    match rng.below(3) {
        0 => (0..len).map(|_| rng.next_u64() as u8).collect(),
        1 => (0..len).map(|_| 0x20 + rng.below(0x5f) as u8).collect(),
        _ => {
            let mut out = Vec::new();
            while out.len() < len {
                let t = if rng.one_in(2) {
                    *rng.pick(TOKENS)
                } else {
                    *rng.pick(HOSTILE_NUMBERS)
                };
                out.extend_from_slice(t.as_bytes());
                if rng.one_in(3) {
                    out.push(b' ');
                }
            }
            out
        }
    }
}

/// One to four byte-level mutations of `seed`; `other` is spliced from.
pub fn mutate_bytes(rng: &mut Rng, seed: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        let n = b.len();
        match rng.below(10) {
            0 if n > 0 => {
                let i = rng.below(n);
                b[i] ^= 1 << rng.below(8);
            }
            1 if n > 0 => {
                let i = rng.below(n);
                b[i] = *rng.pick(&[0u8, 0xff, b'"', b'\n', b'0', b'-', b'9', b'[', b'{']);
            }
            2 => {
                let i = rng.below(n + 1);
                let k = 1 + rng.below(16);
                let bytes: Vec<u8> = (0..k).map(|_| rng.next_u64() as u8).collect();
                b.splice(i..i, bytes);
            }
            3 if n > 0 => {
                let i = rng.below(n);
                let k = 1 + rng.below((n - i).min(256));
                b.drain(i..i + k);
            }
            4 if !other.is_empty() => {
                // Splice: our head, the other input's tail.
                let i = rng.below(n + 1);
                let j = rng.below(other.len());
                b.truncate(i);
                b.extend_from_slice(&other[j..]);
            }
            5 if n > 0 => {
                // Repeat a chunk many times.
                let i = rng.below(n);
                let k = 1 + rng.below((n - i).min(64));
                let chunk = b[i..i + k].to_vec();
                let cap = if rng.one_in(8) { 10_000 } else { 16 };
                let times = 1 + rng.below(cap);
                let rep: Vec<u8> = chunk.iter().copied().cycle().take(k * times).collect();
                b.splice(i..i, rep);
            }
            6 => {
                // Replace a number in the text (or insert one) with a hostile one.
                let t = rng.pick(HOSTILE_NUMBERS).as_bytes().to_vec();
                match number_span(&b, rng.below(n + 1)) {
                    Some((s, e)) => {
                        b.splice(s..e, t);
                    }
                    None => {
                        let i = rng.below(n + 1);
                        b.splice(i..i, t);
                    }
                }
            }
            7 => {
                let i = rng.below(n + 1);
                let t = rng.pick(TOKENS).as_bytes().to_vec();
                b.splice(i..i, t);
            }
            8 if n > 0 => b.truncate(rng.below(n)),
            _ => {
                // Swap two lines.
                let mut lines: Vec<&[u8]> = b.split(|&c| c == b'\n').collect();
                if lines.len() > 1 {
                    let i = rng.below(lines.len());
                    let j = rng.below(lines.len());
                    lines.swap(i, j);
                    b = lines.join(&b'\n');
                }
            }
        }
        if b.len() > MAX_INPUT {
            b.truncate(MAX_INPUT);
        }
    }
    b
}

/// The first run of number characters at or after `from`.
fn number_span(b: &[u8], from: usize) -> Option<(usize, usize)> {
    let is_num = |c: u8| c.is_ascii_digit() || matches!(c, b'.' | b'-' | b'+' | b'e' | b'E');
    let start = (from..b.len()).find(|&i| b[i].is_ascii_digit())?;
    let mut s = start;
    while s > 0 && is_num(b[s - 1]) {
        s -= 1;
    }
    let mut e = start;
    while e < b.len() && is_num(b[e]) {
        e += 1;
    }
    Some((s, e))
}

/// A random scalar or small container.
fn random_leaf(rng: &mut Rng) -> Tree {
    match rng.below(9) {
        0 => Tree::Null,
        1 => Tree::Bool(rng.one_in(2)),
        2 => Tree::Int(*rng.pick(HOSTILE_INTS)),
        3 => Tree::Float(*rng.pick(HOSTILE_FLOATS)),
        4 => Tree::Str(rng.pick(HOSTILE_STRINGS).to_string()),
        5 => Tree::Arr(Vec::new()),
        6 => Tree::Map(Vec::new()),
        7 => Tree::UInt(u64::MAX - rng.below(2) as u64),
        _ => Tree::Raw(
            rng.pick(&["1e999", "-1e999", "123456789012345678901234567890"])
                .to_string(),
        ),
    }
}

/// One structural mutation of a node chosen at random.
fn mutate_tree(rng: &mut Rng, root: &mut Tree) {
    let size = root.size();
    let pick = rng.below(size);
    // A copy of some other node, for splices.
    let donor = root.node_mut(rng.below(size)).clone();
    let node = root.node_mut(pick);
    match rng.below(12) {
        0 | 1 => {
            // Hostile number in place of a numeric leaf (or anything).
            *node = match &*node {
                Tree::Int(i) => match rng.below(3) {
                    0 => Tree::Int(*rng.pick(HOSTILE_INTS)),
                    1 => Tree::Int(i.wrapping_neg()),
                    _ => Tree::Float(*rng.pick(HOSTILE_FLOATS)),
                },
                Tree::Float(f) => match rng.below(3) {
                    0 => Tree::Float(*f * 1e6),
                    1 => Tree::Int(*rng.pick(HOSTILE_INTS)),
                    _ => Tree::Float(*rng.pick(HOSTILE_FLOATS)),
                },
                _ => Tree::Float(*rng.pick(HOSTILE_FLOATS)),
            };
        }
        2 => *node = random_leaf(rng),
        3 => {
            // Drop a key / element.
            match node {
                Tree::Map(m) if !m.is_empty() => {
                    m.remove(rng.below(m.len()));
                }
                Tree::Arr(a) if !a.is_empty() => {
                    a.remove(rng.below(a.len()));
                }
                _ => *node = Tree::Null,
            }
        }
        4 => {
            // Duplicate a key (same or other value) / an element.
            match node {
                Tree::Map(m) if !m.is_empty() => {
                    let i = rng.below(m.len());
                    let mut e = m[i].clone();
                    if rng.one_in(2) {
                        e.1 = random_leaf(rng);
                    }
                    m.insert(rng.below(m.len() + 1), e);
                }
                Tree::Arr(a) if !a.is_empty() => {
                    let e = a[rng.below(a.len())].clone();
                    a.insert(rng.below(a.len() + 1), e);
                }
                _ => {}
            }
        }
        5 => {
            // Deep nesting.
            let cap = if rng.one_in(4) { 5000 } else { 200 };
            let depth = 1 + rng.below(cap);
            let mut t = std::mem::replace(node, Tree::Null);
            for _ in 0..depth {
                t = if rng.one_in(2) {
                    Tree::Arr(vec![t])
                } else {
                    Tree::Map(vec![("a".into(), t)])
                };
            }
            *node = t;
        }
        6 => {
            // Very long string.
            let cap = if rng.one_in(4) { 1 << 20 } else { 4096 };
            let len = 1 + rng.below(cap);
            let c = *rng.pick(&['a', '9', '\u{e9}', '"', '\u{0}']);
            *node = Tree::Str(std::iter::repeat_n(c, len).collect());
        }
        7 => {
            // Long array (or a longer/shorter one where there was one).
            match node {
                Tree::Arr(a) if !a.is_empty() && rng.one_in(2) => {
                    if rng.one_in(2) {
                        a.truncate(rng.below(a.len()));
                    } else {
                        let e = a[0].clone();
                        let extra = 1 + rng.below(a.len().max(4));
                        a.extend(std::iter::repeat_n(e, extra));
                    }
                }
                _ => {
                    let cap = if rng.one_in(4) { 200_000 } else { 100 };
                    let len = rng.below(cap);
                    let e = random_leaf(rng);
                    *node = Tree::Arr(vec![e; len]);
                }
            }
        }
        8 => {
            // An unknown key, or a key renamed.
            if let Tree::Map(m) = node {
                if !m.is_empty() && rng.one_in(2) {
                    let i = rng.below(m.len());
                    m[i].0.push('x');
                } else {
                    m.push(("unexpected_key".into(), random_leaf(rng)));
                }
            } else {
                *node = Tree::Map(vec![("unexpected_key".into(), random_leaf(rng))]);
            }
        }
        9 => *node = donor,
        10 => {
            // JSON nested in a string (safetensors metadata, checkpoint progress).
            if let Tree::Str(s) = node {
                if let Ok(v) = serde_json::from_str::<serde_json::Value>(s) {
                    let mut inner = Tree::from_json(&v);
                    for _ in 0..1 + rng.below(3) {
                        mutate_tree(rng, &mut inner);
                    }
                    *s = inner.to_json();
                } else {
                    *node = Tree::Str(rng.pick(HOSTILE_STRINGS).to_string());
                }
            } else {
                *node = Tree::Str(rng.pick(HOSTILE_STRINGS).to_string());
            }
        }
        _ => {
            // Scalar type swap: number <-> string of it.
            *node = match &*node {
                Tree::Int(i) => Tree::Str(i.to_string()),
                Tree::Float(f) => Tree::Str(f.to_string()),
                Tree::Str(s) => match s.parse::<f64>() {
                    Ok(f) => Tree::Float(f),
                    Err(_) => Tree::Bool(true),
                },
                Tree::Bool(b) => Tree::Int(*b as i64),
                other => Tree::Arr(vec![other.clone()]),
            };
        }
    }
}

/// Mutates a tree one to three times, preferring strings that hold JSON when `nested` (a
/// safetensors header, whose interesting parts live in its metadata strings).
fn mutate_tree_n(rng: &mut Rng, t: &mut Tree) {
    for _ in 0..1 + rng.below(3) {
        mutate_tree(rng, t);
    }
}

/// Structure-aware mutation of a TOML seed (None when the seed does not parse).
pub fn mutate_toml(rng: &mut Rng, seed: &[u8]) -> Option<Vec<u8>> {
    let text = std::str::from_utf8(seed).ok()?;
    let table: toml::Table = toml::from_str(text).ok()?;
    let mut t = Tree::from_toml(&toml::Value::Table(table));
    mutate_tree_n(rng, &mut t);
    Some(t.to_toml().into_bytes())
}

/// Structure-aware mutation of a JSON seed (None when the seed does not parse).
pub fn mutate_json(rng: &mut Rng, seed: &[u8]) -> Option<Vec<u8>> {
    let v: serde_json::Value = serde_json::from_slice(seed).ok()?;
    let mut t = Tree::from_json(&v);
    mutate_tree_n(rng, &mut t);
    Some(t.to_json().into_bytes())
}

/// Structure-aware mutation of JSON Lines: mutate one line as JSON, or drop, duplicate,
/// reorder or blank lines.
pub fn mutate_json_lines(rng: &mut Rng, seed: &[u8]) -> Option<Vec<u8>> {
    let mut lines: Vec<Vec<u8>> = seed
        .split(|&c| c == b'\n')
        .filter(|l| !l.is_empty())
        .map(<[u8]>::to_vec)
        .collect();
    if lines.is_empty() {
        return None;
    }
    match rng.below(6) {
        0 => {
            lines.remove(rng.below(lines.len()));
        }
        1 => {
            let l = lines[rng.below(lines.len())].clone();
            let cap = if rng.one_in(4) { 500 } else { 3 };
            let times = 1 + rng.below(cap);
            let at = rng.below(lines.len() + 1);
            for _ in 0..times {
                lines.insert(at, l.clone());
            }
        }
        2 => {
            let (i, j) = (rng.below(lines.len()), rng.below(lines.len()));
            lines.swap(i, j);
        }
        _ => {
            let i = rng.below(lines.len());
            lines[i] = mutate_json(rng, &lines[i])?;
        }
    }
    let mut out = lines.join(&b'\n');
    out.push(b'\n');
    Some(out)
}

/// Structure-aware mutation of a safetensors file: its JSON header (shapes, offsets,
/// dtypes, the metadata strings and the JSON inside them) rewritten with a correct length
/// prefix, hostile floats written into the tensor data, or a wrong length prefix.
pub fn mutate_safetensors(rng: &mut Rng, seed: &[u8]) -> Option<Vec<u8>> {
    if seed.len() < 8 {
        return None;
    }
    let n = u64::from_le_bytes(seed[..8].try_into().ok()?) as usize;
    let header = seed.get(8..8usize.checked_add(n)?)?;
    let data = &seed[8 + n..];
    let prefixed = |h: &[u8], d: &[u8]| {
        let mut out = (h.len() as u64).to_le_bytes().to_vec();
        out.extend_from_slice(h);
        out.extend_from_slice(d);
        out
    };
    match rng.below(8) {
        0..=3 => {
            let v: serde_json::Value = serde_json::from_slice(header).ok()?;
            let mut t = Tree::from_json(&v);
            // Half the time mutate inside the metadata, where socnav keeps its JSON.
            if rng.one_in(2)
                && let Tree::Map(m) = &mut t
                && let Some((_, meta)) = m.iter_mut().find(|(k, _)| k == "__metadata__")
            {
                mutate_tree_n(rng, meta);
                if let Tree::Map(entries) = meta
                    && !entries.is_empty()
                {
                    let i = rng.below(entries.len());
                    for _ in 0..1 + rng.below(3) {
                        let size = entries[i].1.size();
                        let pick = rng.below(size);
                        if let Tree::Str(_) = entries[i].1.node_mut(pick) {
                            mutate_nested_string(rng, entries[i].1.node_mut(pick));
                        } else {
                            mutate_nested_string(rng, &mut entries[i].1);
                        }
                    }
                }
            } else {
                mutate_tree_n(rng, &mut t);
            }
            Some(prefixed(t.to_json().as_bytes(), data))
        }
        4 | 5 if data.len() >= 4 => {
            let mut d = data.to_vec();
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(d.len() / 4) * 4;
                let f = *rng.pick(&[
                    f32::NAN,
                    f32::INFINITY,
                    f32::NEG_INFINITY,
                    f32::MAX,
                    -1.0,
                    0.0,
                    1e30,
                    0.5,
                    1e6,
                ]);
                d[i..i + 4].copy_from_slice(&f.to_le_bytes());
            }
            Some(prefixed(header, &d))
        }
        6 => {
            // Truncated or extended data.
            let mut d = data.to_vec();
            if rng.one_in(2) {
                d.truncate(rng.below(d.len() + 1));
            } else {
                d.extend(std::iter::repeat_n(0u8, 1 + rng.below(64)));
            }
            Some(prefixed(header, &d))
        }
        _ => {
            let mut out = seed.to_vec();
            let bad = *rng.pick(&[
                0u64,
                1,
                n as u64 + 1,
                (n as u64).wrapping_sub(1),
                u64::MAX,
                1 << 40,
                seed.len() as u64,
            ]);
            out[..8].copy_from_slice(&bad.to_le_bytes());
            Some(out)
        }
    }
}

/// A string that holds JSON: parse it, mutate the inner tree, write it back; otherwise a
/// hostile string.
fn mutate_nested_string(rng: &mut Rng, node: &mut Tree) {
    if let Tree::Str(s) = node
        && let Ok(v) = serde_json::from_str::<serde_json::Value>(s)
    {
        let mut inner = Tree::from_json(&v);
        mutate_tree_n(rng, &mut inner);
        // Sometimes one level deeper: JSON in a string in the JSON in a string.
        if rng.one_in(2)
            && let Tree::Map(m) = &mut inner
            && !m.is_empty()
        {
            let i = rng.below(m.len());
            mutate_nested_string(rng, &mut m[i].1);
        }
        *s = inner.to_json();
        return;
    }
    mutate_tree(rng, node);
}

/// The next input for a target: random bytes (1 in 8), a byte-level mutation of a seed,
/// or (for structured formats, about half the time) a structure-aware one.
pub fn next_input(rng: &mut Rng, format: Format, seeds: &[Vec<u8>]) -> Vec<u8> {
    if seeds.is_empty() || rng.one_in(8) {
        return random_input(rng);
    }
    let seed = &seeds[rng.below(seeds.len())];
    if rng.one_in(2) {
        let structured = match format {
            Format::Toml => mutate_toml(rng, seed),
            Format::Json => mutate_json(rng, seed),
            Format::JsonLines => mutate_json_lines(rng, seed),
            Format::SafeTensors => mutate_safetensors(rng, seed),
            Format::Text | Format::Bytes => None,
        };
        if let Some(mut b) = structured {
            // Stack a byte-level mutation on top now and then.
            if rng.one_in(6) {
                b = mutate_bytes(rng, &b, &[]);
            }
            b.truncate(MAX_INPUT);
            return b;
        }
    }
    let other = &seeds[rng.below(seeds.len())];
    mutate_bytes(rng, seed, other)
}
