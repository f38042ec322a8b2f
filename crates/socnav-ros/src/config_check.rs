//! Reading `node.toml` ([`NodeConfig::load`], [`NodeConfig::parse`]) and its checks
//! ([`validate`]): each value against its range, the error
//! naming the field (as `section.field`) and what is allowed. Topic and node names must be
//! valid absolute ROS names; the distribution must be one whose GID size matches the build.

use crate::config::{ConfigError, DISTROS, NodeConfig, ProfileSetting};
use ros2_client::{Name, NodeName};
use std::path::Path;

fn value(field: &'static str, value: impl ToString, allowed: impl ToString) -> ConfigError {
    ConfigError::Value {
        field,
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// `lo < v <= hi` (or `lo <= v` when `closed`), finite.
fn in_range(
    field: &'static str,
    v: f64,
    lo: f64,
    hi: f64,
    closed: bool,
) -> Result<(), ConfigError> {
    let ok = v.is_finite() && v <= hi && if closed { v >= lo } else { v > lo };
    if ok {
        Ok(())
    } else {
        let l = if closed { "[" } else { "(" };
        Err(value(field, v, format!("{l}{lo}, {hi}]")))
    }
}

fn topic(field: &'static str, name: &str) -> Result<(), ConfigError> {
    match Name::parse(name) {
        Ok(n) if n.is_absolute() => Ok(()),
        Ok(_) => Err(value(
            field,
            format!("{name:?}"),
            "an absolute ROS name such as \"/scan\"",
        )),
        Err(e) => Err(value(
            field,
            format!("{name:?}"),
            format!("a valid ROS name ({e:?})"),
        )),
    }
}

/// The GID size of the build: 16 bytes from Iron on, 24 before.
pub fn build_gid_bytes() -> usize {
    ros2_client::gid::GID_LENGTH
}

impl NodeConfig {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses and checks TOML text (`origin` names it in errors).
    pub fn parse(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let c: NodeConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        c.validate()?;
        Ok(c)
    }

    /// Checks every value (see the fields' docs for the ranges).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate(self)
    }
}

/// Checks every value of `c`.
pub fn validate(c: &NodeConfig) -> Result<(), ConfigError> {
    let names: Vec<&str> = DISTROS.iter().map(|d| d.0).collect();
    let Some(&(_, gid)) = DISTROS.iter().find(|d| d.0 == c.ros_distro) else {
        return Err(value(
            "ros_distro",
            format!("{:?}", c.ros_distro),
            names.join(", "),
        ));
    };
    if gid != build_gid_bytes() {
        return Err(value(
            "ros_distro",
            format!("{:?}", c.ros_distro),
            format!(
                "a distribution with {}-byte GIDs, as this binary was built ({}); {} uses {gid}-byte GIDs: \
                 rebuild with `--no-default-features --features {}`",
                build_gid_bytes(),
                ros2_client::COMPILED_ROS_DISTRO,
                c.ros_distro,
                if gid == 24 { "humble" } else { "jazzy" }
            ),
        ));
    }
    if c.domain_id > 232 {
        return Err(value("domain_id", c.domain_id, "0..=232"));
    }
    if let Err(e) = NodeName::new(&c.namespace, &c.node_name) {
        return Err(value(
            "node_name",
            format!("{:?} in namespace {:?}", c.node_name, c.namespace),
            format!("a valid ROS node name and absolute namespace ({e:?})"),
        ));
    }
    let t = &c.topics;
    topic("topics.scan", &t.scan)?;
    for r in &t.ranges {
        topic("topics.ranges", r)?;
    }
    topic("topics.odom", &t.odom)?;
    topic("topics.goal", &t.goal)?;
    topic("topics.cmd_vel", &t.cmd_vel)?;
    topic("topics.people", &t.people)?;
    topic("topics.human_states", &t.human_states)?;
    topic("topics.clock", &t.clock)?;
    if !(1..=1000).contains(&c.qos.depth) {
        return Err(value("qos.depth", c.qos.depth, "1..=1000"));
    }
    for (field, f) in [
        ("frames.odom", &c.frames.odom),
        ("frames.base", &c.frames.base),
        ("frames.scan", &c.frames.scan),
    ] {
        if f.trim().is_empty() {
            return Err(value(field, "\"\"", "a non-empty frame id"));
        }
    }
    in_range(
        "rates.stale_after_s",
        c.rates.stale_after_s,
        0.0,
        60.0,
        false,
    )?;
    in_range("rates.watchdog_hz", c.rates.watchdog_hz, 0.0, 100.0, false)?;
    in_range("lockstep.wait_s", c.lockstep.wait_s, 0.0, 60.0, false)?;
    let g = &c.goal;
    if let Some([x, y]) = g.goal
        && !(x.is_finite() && y.is_finite())
    {
        return Err(value(
            "goal.goal",
            format!("[{x}, {y}]"),
            "two finite numbers [x, y]",
        ));
    }
    in_range("goal.tolerance", g.tolerance, 0.0, 10.0, false)?;
    in_range("goal.sensor_offset", g.sensor_offset, 0.0, 5.0, true)?;
    in_range("goal.v_max", g.v_max, 0.0, 10.0, false)?;
    in_range("goal.omega_max", g.omega_max, 0.0, 20.0, false)?;
    match &g.profile {
        Some(ProfileSetting::Preset(p)) if p != "amigobot" => {
            return Err(value(
                "goal.profile",
                format!("{p:?}"),
                "\"amigobot\" or a table { raw_max, sim_min, sim_max }",
            ));
        }
        Some(ProfileSetting::Custom(p)) => {
            in_range("goal.profile.raw_max", p.raw_max, 0.0, 1e9, false)?;
            if !(p.sim_min.is_finite() && p.sim_max.is_finite() && p.sim_min < p.sim_max) {
                return Err(value(
                    "goal.profile.sim_min",
                    format!("{} (sim_max {})", p.sim_min, p.sim_max),
                    "finite sim_min < sim_max",
                ));
            }
        }
        _ => {}
    }
    in_range("crowd.tolerance", c.crowd.tolerance, 0.0, 10.0, false)?;
    if !(1..=1000).contains(&c.crowd.max_people) {
        return Err(value("crowd.max_people", c.crowd.max_people, "1..=1000"));
    }
    Ok(())
}
