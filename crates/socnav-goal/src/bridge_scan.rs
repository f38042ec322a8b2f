//! From sensor messages to the layout's readings: a `sensor_msgs/LaserScan`
//! ([`LaserScan`], checked against the bridge's bounds, read per sensor sector by
//! [`scan_readings`]) and one `sensor_msgs/Range` reading, under REP 117 (see
//! `crate::bridge` for the table of values and the rules).

use crate::bridge_config::{
    BridgeConfig, MAX_BEAMS, MAX_RANGE, MAX_SCAN_ANGLE, MIN_ANGLE_INCREMENT,
};
use crate::bridge_json::{at, kind, number, number_at};
use crate::diff_drive::wrap_angle;
use crate::sensors::SensorProfile;
use serde_json::Value;
use std::f64::consts::{PI, TAU};

/// `sensor_msgs/LaserScan`, the fields the bridge reads.
#[derive(Clone, Debug, PartialEq)]
pub struct LaserScan {
    /// Angle of the first beam, radians (0: straight ahead, positive: left).
    pub angle_min: f64,
    /// Angle between beams, radians.
    pub angle_increment: f64,
    /// Returns below this are out of range (default 0 when absent).
    pub range_min: f64,
    /// Returns above this are out of range.
    pub range_max: f64,
    /// One return per beam, metres, with REP 117's NaN and infinities (`null`: NaN).
    pub ranges: Vec<f64>,
}

impl LaserScan {
    /// The fields of a `LaserScan` message (`msg` of the publication); the error names the
    /// field that is missing or of the wrong type.
    pub fn from_msg(msg: &Value) -> Result<Self, String> {
        let range_min = match at(msg, &["range_min"]) {
            Ok(v) => number(v, "msg.range_min")?,
            Err(_) => 0.0,
        };
        let ranges = match at(msg, &["ranges"])? {
            Value::Array(a) => {
                if a.len() > MAX_BEAMS {
                    return Err(format!(
                        "`msg.ranges`: {} beams, allowed at most {MAX_BEAMS}",
                        a.len()
                    ));
                }
                a.iter()
                    .enumerate()
                    .map(|(i, v)| number(v, &format!("msg.ranges[{i}]")))
                    .collect::<Result<Vec<f64>, String>>()?
            }
            other => {
                return Err(format!(
                    "`msg.ranges`: expected an array, found {}",
                    kind(other)
                ));
            }
        };
        Ok(Self {
            angle_min: number_at(msg, &["angle_min"])?,
            angle_increment: number_at(msg, &["angle_increment"])?,
            range_min,
            range_max: number_at(msg, &["range_max"])?,
            ranges,
        })
    }

    /// Checks the angles and limits against the module's bounds.
    pub fn check(&self) -> Result<(), String> {
        let (a, inc) = (self.angle_min, self.angle_increment);
        if !(a.is_finite() && a.abs() <= MAX_SCAN_ANGLE) {
            return Err(format!(
                "angle_min {a:?}: allowed a finite angle within +-{MAX_SCAN_ANGLE:.4} rad (4 pi)"
            ));
        }
        if !(inc.is_finite() && (MIN_ANGLE_INCREMENT..=TAU).contains(&inc)) {
            return Err(format!(
                "angle_increment {inc:?}: allowed [{MIN_ANGLE_INCREMENT}, {TAU:.4}] rad (a counter-clockwise scan; 0, negative or tinier increments are refused)"
            ));
        }
        let n = self.ranges.len();
        if n == 0 {
            return Err("no beams (`ranges` is empty): no usable reading".into());
        }
        if n > MAX_BEAMS {
            return Err(format!("{n} beams: allowed at most {MAX_BEAMS}"));
        }
        let span = (n - 1) as f64 * inc;
        if span > TAU + inc + 1e-9 {
            return Err(format!(
                "{n} beams of {inc:?} rad span {span:.3} rad: allowed at most one turn (2 pi) plus one increment"
            ));
        }
        let (lo, hi) = (self.range_min, self.range_max);
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi && hi <= MAX_RANGE) {
            return Err(format!(
                "range_min {lo:?} / range_max {hi:?}: allowed 0 <= range_min < range_max <= {MAX_RANGE} m"
            ));
        }
        Ok(())
    }

    /// A beam's return under REP 117 (see the module docs): `Some(distance)` (0 for -inf,
    /// +inf for nothing within range) or `None` for no usable return.
    pub(crate) fn usable(&self, r: f64) -> Option<f64> {
        if r == f64::INFINITY {
            Some(f64::INFINITY)
        } else if r == f64::NEG_INFINITY {
            Some(0.0)
        } else if r.is_finite() && r >= self.range_min && r <= self.range_max {
            Some(r)
        } else {
            None
        }
    }
}

/// The reading of one `Range` message in metres (with a profile: on the layout's scale),
/// REP 117 as for scans; `Err` says why it is unusable.
pub(crate) fn range_reading(
    msg: &Value,
    profile: Option<SensorProfile>,
    scale: f64,
) -> Result<f64, String> {
    let r = number_at(msg, &["range"])?;
    if let Some(p) = profile {
        return match r {
            r if r == f64::INFINITY => Ok(f64::INFINITY),
            r if r == f64::NEG_INFINITY => Ok(0.0),
            r if r.is_finite() && r >= 0.0 => Ok(p.to_normalised(r) * scale),
            r => Err(format!(
                "`msg.range` = {r:?}: no usable reading (raw sonar units are in [0, {}])",
                p.raw_max
            )),
        };
    }
    let bound = |name: &str, default: f64| -> Result<f64, String> {
        match at(msg, &[name]) {
            Ok(v) => number(v, &format!("msg.{name}")),
            Err(_) => Ok(default),
        }
    };
    let lo = bound("min_range", 0.0)?;
    let hi = bound("max_range", MAX_RANGE)?;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi && hi <= MAX_RANGE) {
        return Err(format!(
            "min_range {lo:?} / max_range {hi:?}: allowed 0 <= min_range <= max_range <= {MAX_RANGE} m"
        ));
    }
    match r {
        r if r == f64::INFINITY => Ok(f64::INFINITY),
        r if r == f64::NEG_INFINITY => Ok(0.0),
        r if r.is_finite() && r >= lo && r <= hi => Ok(r),
        r => Err(format!(
            "`msg.range` = {r:?}: no usable reading (NaN, null or outside [{lo}, {hi}] m)"
        )),
    }
}

/// The layout's readings from a scan (see the module docs); `goal_distance` is measured
/// from the sensors (the robot's centre distance less the sensor offset). `Err` says why
/// the scan cannot be used: it fails [`LaserScan::check`], or a sensor has no usable return.
pub fn scan_readings(
    scan: &LaserScan,
    config: &BridgeConfig,
    goal_distance: f64,
    heading_error: f64,
) -> Result<Vec<f64>, String> {
    scan.check()?;
    let layout = &config.layout;
    // (angle, hit from the sensors or None for no usable return)
    let beams: Vec<(f64, Option<f64>)> = scan
        .ranges
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let a = wrap_angle(scan.angle_min + i as f64 * scan.angle_increment);
            (
                a,
                scan.usable(r).map(|r| (r - config.sensor_offset).max(0.0)),
            )
        })
        .collect();
    if beams.iter().all(|(_, h)| h.is_none()) {
        return Err(format!(
            "no usable return among {} beams (all NaN / null or outside [range_min {}, range_max {}]): no usable reading",
            beams.len(),
            scan.range_min,
            scan.range_max
        ));
    }
    let half = layout.sweep / 2.0 + 1e-9;
    let deg = 180.0 / PI;
    layout
        .angles
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            let read = |b: f64, hit: f64| layout.reading(hit, goal_distance, wrap_angle(heading_error - b));
            let mut in_sector = 0usize;
            let mut best: Option<f64> = None;
            for &(b, hit) in beams.iter().filter(|(b, _)| wrap_angle(b - a).abs() <= half) {
                in_sector += 1;
                if let Some(h) = hit {
                    let r = read(b, h);
                    best = Some(best.map_or(r, |x: f64| x.min(r)));
                }
            }
            if let Some(r) = best {
                return Ok(r);
            }
            if in_sector > 0 {
                return Err(format!(
                    "sensor {k} at {:.0} deg: none of its {in_sector} beams has a usable return (NaN / null or outside [range_min, range_max]): no usable reading",
                    a * deg
                ));
            }
            // No beam inside the sector (a sweep narrower than the beam spacing): the
            // nearest beam, when it is within one increment of the sector.
            let (b, hit) = beams
                .iter()
                .copied()
                .min_by(|x, y| wrap_angle(x.0 - a).abs().total_cmp(&wrap_angle(y.0 - a).abs()))
                .unwrap_or((0.0, None));
            if wrap_angle(b - a).abs() > half + scan.angle_increment {
                return Err(format!(
                    "sensor {k} at {:.0} deg: the scan does not cover it (nearest beam at {:.0} deg): no usable reading",
                    a * deg,
                    b * deg
                ));
            }
            match hit {
                Some(h) => Ok(read(b, h)),
                None => Err(format!(
                    "sensor {k} at {:.0} deg: its nearest beam has no usable return: no usable reading",
                    a * deg
                )),
            }
        })
        .collect()
}
