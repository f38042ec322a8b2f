//! Reading rosbridge's JSON: the bare non-finite tokens Python writes, fields by path,
//! numbers as rosbridge may write them (`null`, `"inf"`), and planar poses, each error
//! naming the field. The message parsers of the bridge (`bridge_scan`, `bridge_state`)
//! share these.

use crate::bridge_config::MAX_POSITION;
use serde_json::Value;
use socnav_sim::Vec2;
use std::borrow::Cow;

/// Replaces the bare tokens `NaN`, `Infinity` and `-Infinity` outside JSON strings (what
/// Python's `json.dumps` writes for non-finite floats) by strings, so the line parses.
pub(crate) fn quote_non_finite(line: &str) -> Cow<'_, str> {
    if !line.contains("NaN") && !line.contains("Infinity") {
        return Cow::Borrowed(line);
    }
    let mut out = String::with_capacity(line.len() + 16);
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(tok) = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(tok);
            out.push('"');
            rest = &rest[tok.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    Cow::Owned(out)
}

/// The value at `path` below `v` (`"msg"` names the root in errors).
pub(crate) fn at<'a>(v: &'a Value, path: &[&str]) -> Result<&'a Value, String> {
    let mut cur = v;
    for (k, key) in path.iter().enumerate() {
        cur = match cur {
            Value::Object(o) => o
                .get(*key)
                .ok_or_else(|| format!("`msg.{}` missing", path[..=k].join(".")))?,
            other => {
                return Err(format!(
                    "`msg.{}`: expected an object, found {}",
                    path[..k].join("."),
                    kind(other)
                ));
            }
        };
    }
    Ok(cur)
}

pub(crate) fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// A number as rosbridge may write it: a JSON number, `null` (NaN), or one of the strings
/// of non-finite values; `name` names it in the error.
pub(crate) fn number(v: &Value, name: &str) -> Result<f64, String> {
    match v {
        Value::Number(n) => n
            .as_f64()
            .ok_or_else(|| format!("`{name}` = {n}: not a number")),
        Value::Null => Ok(f64::NAN),
        Value::String(s) => match s.as_str() {
            "NaN" | "nan" | "-nan" | "-NaN" => Ok(f64::NAN),
            "Infinity" | "+Infinity" | "inf" | "+inf" | "Inf" | "infinity" => Ok(f64::INFINITY),
            "-Infinity" | "-inf" | "-Inf" | "-infinity" => Ok(f64::NEG_INFINITY),
            _ => Err(format!("`{name}` = {s:?}: expected a number")),
        },
        other => Err(format!(
            "`{name}`: expected a number, found {}",
            kind(other)
        )),
    }
}

/// The number at `path` of `msg`.
pub(crate) fn number_at(msg: &Value, path: &[&str]) -> Result<f64, String> {
    number(at(msg, path)?, &format!("msg.{}", path.join(".")))
}

/// A planar pose (position, yaw) from a `geometry_msgs/Pose` at `path` of `msg`, checked:
/// finite position within [`MAX_POSITION`], finite quaternion of non-zero norm (any scale:
/// the yaw formula does not need a unit quaternion).
pub(crate) fn planar_pose<'p>(msg: &Value, path: &[&'p str]) -> Result<(Vec2, f64), String> {
    let sub = |tail: &[&'p str]| -> Vec<&'p str> { [path, tail].concat() };
    let x = number_at(msg, &sub(&["position", "x"]))?;
    let y = number_at(msg, &sub(&["position", "y"]))?;
    let name = format!("msg.{}.position", path.join("."));
    if !(x.is_finite() && y.is_finite() && x.abs() <= MAX_POSITION && y.abs() <= MAX_POSITION) {
        return Err(format!(
            "`{name}` = ({x:?}, {y:?}): allowed finite coordinates within +-{MAX_POSITION} m"
        ));
    }
    let q = |c: &'p str| -> Result<f64, String> {
        match at(msg, &sub(&["orientation", c])) {
            Ok(v) => number(v, &format!("msg.{}.orientation.{c}", path.join("."))),
            // ROS always writes all four; a hand-written goal may leave out the zeros.
            Err(e) if e.ends_with("missing") && at(msg, &sub(&["orientation"])).is_ok() => {
                Ok(if c == "w" { 1.0 } else { 0.0 })
            }
            Err(e) => Err(e),
        }
    };
    let (qx, qy, qz, qw) = (q("x")?, q("y")?, q("z")?, q("w")?);
    let norm2 = qx * qx + qy * qy + qz * qz + qw * qw;
    if !(norm2.is_finite() && norm2 > 1e-12) {
        return Err(format!(
            "`msg.{}.orientation` = ({qx:?}, {qy:?}, {qz:?}, {qw:?}): allowed a finite quaternion of non-zero norm",
            path.join(".")
        ));
    }
    let yaw = (2.0 * (qw * qz + qx * qy)).atan2(qw * qw + qx * qx - qy * qy - qz * qz);
    Ok((Vec2::new(x, y), yaw))
}
