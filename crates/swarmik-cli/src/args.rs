//! Argument parsing shared by several subcommands.

use anyhow::{bail, Context, Result};
use swarmik::model::JointKind;
use swarmik::Robot;

/// Loads `--robot`: a built-in name or a robot file.
pub fn load_robot(name: &str) -> Result<Robot> {
    Ok(swarmik::model::load_with(name, None, &[])?)
}

/// Parses a comma-separated list of numbers, naming the bad token on error.
pub fn parse_list(text: &str, what: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|t| t.trim())
        .enumerate()
        .map(|(i, t)| {
            let v: f64 = t
                .parse()
                .with_context(|| format!("{what}: value {} (`{t}`) is not a number", i + 1))?;
            if !v.is_finite() {
                bail!("{what}: value {} (`{t}`) is not finite", i + 1);
            }
            Ok(v)
        })
        .collect()
}

/// Parses a joint vector: radians (or degrees with `degrees`) for revolute joints, robot
/// length unit for prismatic ones; checks count, finiteness and limits. `allow_outside` is
/// `Some(flag)` on commands with `--allow-outside-limits` (its value), `None` on the others.
///
/// The values are the robot's joint variables, or (with locked joints) every listed joint,
/// the locked ones at their locked values.
pub fn parse_joints(
    robot: &Robot,
    text: &str,
    degrees: bool,
    allow_outside: Option<bool>,
) -> Result<Vec<f64>> {
    let q = parse_list(text, "--joints")?;
    joints_from_values(robot, q, degrees, allow_outside)
}

/// [`parse_joints`] on numbers already read.
pub fn joints_from_values(
    robot: &Robot,
    mut q: Vec<f64>,
    degrees: bool,
    allow_outside: Option<bool>,
) -> Result<Vec<f64>> {
    let map = robot.joint_map();
    let listed = map.listed();
    let as_listed = map.has_locked() && q.len() == listed.len();
    if q.len() != robot.dof() && !as_listed {
        let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
        bail!(
            "robot `{}` has {} joints ({}), but {} values were given{}",
            robot.name(),
            robot.dof(),
            crate::output::short_list(&names),
            q.len(),
            if map.has_locked() {
                let listed_names: Vec<&str> = listed
                    .iter()
                    .map(|&i| map.joints()[i].joint.name.as_str())
                    .collect();
                format!(
                    " (or give all {} listed joints: {})",
                    listed.len(),
                    crate::output::short_list(&listed_names)
                )
            } else {
                String::new()
            }
        );
    }
    if degrees {
        let kinds: Vec<JointKind> = if as_listed {
            listed.iter().map(|&i| map.joints()[i].joint.kind).collect()
        } else {
            robot.joints().iter().map(|j| j.kind).collect()
        };
        for (v, k) in q.iter_mut().zip(kinds) {
            if k == JointKind::Revolute {
                *v = v.to_radians();
            }
        }
    }
    if as_listed {
        q = map.variables_from_listed(&q)?;
    }
    let checked = if allow_outside == Some(true) {
        robot.check_joints_ignoring_limits(&q)
    } else {
        robot.check_joints(&q)
    };
    checked.map_err(|e| {
        if matches!(e, swarmik::Error::OutsideLimits { .. }) && allow_outside.is_some() {
            anyhow::anyhow!("{e} (pass --allow-outside-limits to evaluate it anyway)")
        } else {
            e.into()
        }
    })?;
    Ok(q)
}

/// The values results list for the joint variables `q`: every joint but the mimic followers
/// (locked joints at their values), in declaration order.
pub fn listed_joints(robot: &Robot, q: &[f64]) -> Vec<f64> {
    robot.joint_map().listed_values(q)
}

/// Parses `--lock NAME=VALUE[,NAME=VALUE...]` (radians / robot length unit).
pub fn parse_lock(text: &str) -> Result<Vec<(String, f64)>> {
    text.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|kv| {
            let (k, v) = kv
                .split_once('=')
                .with_context(|| format!("--lock: `{kv}` is not NAME=VALUE"))?;
            let value: f64 = v.trim().parse().with_context(|| {
                format!(
                    "--lock: the value of `{}` (`{}`) is not a number",
                    k.trim(),
                    v.trim()
                )
            })?;
            Ok((k.trim().to_string(), value))
        })
        .collect()
}

/// `--robot` with the URDF/MJCF options and `--lock`.
#[derive(clap::Args, Clone)]
pub struct RobotArgs {
    /// A built-in robot (see `swarmik robots`), a robot file (.toml), a URDF file (with --base
    /// and --tip) or an MJCF file (with --tip), told apart by content.
    #[arg(long)]
    pub robot: String,
    /// URDF: the base link; MJCF: the base body (default the world body).
    #[arg(long)]
    pub base: Option<String>,
    /// URDF: the tip link(s); MJCF: the tip bodies or `site:NAME`; comma-separated; several
    /// tips make a tree.
    #[arg(long)]
    pub tip: Option<String>,
    /// Hold joints at values: `NAME=VALUE[,NAME=VALUE...]` (radians, or the robot's length
    /// unit); the IK solves for the other joints.
    #[arg(long, value_name = "NAME=VALUE,...", allow_hyphen_values = true)]
    pub lock: Option<String>,
}

/// Loads the robot of [`RobotArgs`].
pub fn load_robot_with(a: &RobotArgs) -> Result<Robot> {
    load_robot_opts(a, false)
}

/// Loads the robot of [`RobotArgs`]; with `default_tips`, a URDF or MJCF file without
/// `--tip` takes its leaf links (bodies) as tips (for `robots --robot`).
pub fn load_robot_opts(a: &RobotArgs, default_tips: bool) -> Result<Robot> {
    let tips: Vec<&str> = match &a.tip {
        Some(t) => {
            let v: Vec<&str> = t
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect();
            if v.is_empty() {
                bail!("--tip is empty");
            }
            v
        }
        None => Vec::new(),
    };
    let path = std::path::Path::new(&a.robot);
    if path.is_file() && !default_tips {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        match swarmik::model::file_kind(&text, &a.robot)? {
            swarmik::model::FileKind::Urdf if a.base.is_none() || tips.is_empty() => {
                bail!("a URDF robot needs --base LINK and --tip LINK[,LINK...] (`swarmik robots --robot {}` lists its links' joints)", a.robot)
            }
            swarmik::model::FileKind::Mjcf if tips.is_empty() => {
                bail!("an MJCF robot needs --tip BODY|site:NAME[,...] (and optionally --base BODY)")
            }
            _ => {}
        }
    }
    let robot = swarmik::model::load_with(&a.robot, a.base.as_deref(), &tips)?;
    match &a.lock {
        None => Ok(robot),
        Some(l) => Ok(robot.lock(&parse_lock(l)?)?),
    }
}
