//! Argument parsing shared by several subcommands.

use anyhow::{bail, Context, Result};
use swarmik::model::JointKind;
use swarmik::Robot;

/// Loads `--robot`: a built-in name or a robot file.
pub fn load_robot(name: &str) -> Result<Robot> {
    Ok(swarmik::model::load(name)?)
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
/// length unit for prismatic ones; checks count, finiteness and (unless allowed) limits.
pub fn parse_joints(
    robot: &Robot,
    text: &str,
    degrees: bool,
    allow_outside: bool,
) -> Result<Vec<f64>> {
    let mut q = parse_list(text, "--joints")?;
    if q.len() != robot.dof() {
        bail!(
            "robot `{}` has {} joints ({}), but {} values were given",
            robot.name(),
            robot.dof(),
            robot
                .joints()
                .iter()
                .map(|j| j.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            q.len()
        );
    }
    if degrees {
        for (v, j) in q.iter_mut().zip(robot.joints()) {
            if j.kind == JointKind::Revolute {
                *v = v.to_radians();
            }
        }
    }
    let checked = if allow_outside {
        robot.check_joints_ignoring_limits(&q)
    } else {
        robot.check_joints(&q)
    };
    checked.map_err(|e| {
        if matches!(e, swarmik::Error::OutsideLimits { .. }) {
            anyhow::anyhow!("{e} (pass --allow-outside-limits to evaluate it anyway)")
        } else {
            e.into()
        }
    })?;
    Ok(q)
}

/// `--robot` with the URDF options.
#[derive(clap::Args, Clone)]
pub struct RobotArgs {
    /// A built-in robot (see `swarmik robots`), a robot file (.toml) or a URDF file (.urdf,
    /// with --base and --tip).
    #[arg(long)]
    pub robot: String,
    /// URDF only: the base link.
    #[arg(long)]
    pub base: Option<String>,
    /// URDF only: the tip link(s), comma-separated; several tips make a tree.
    #[arg(long)]
    pub tip: Option<String>,
}

/// Loads the robot of [`RobotArgs`].
pub fn load_robot_with(a: &RobotArgs) -> Result<Robot> {
    let is_urdf = a.robot.to_ascii_lowercase().ends_with(".urdf");
    match (is_urdf, &a.base, &a.tip) {
        (true, Some(base), Some(tip)) => {
            let tips: Vec<&str> = tip
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect();
            if tips.is_empty() {
                bail!("--tip is empty");
            }
            Ok(swarmik::model::urdf::from_file(&a.robot, base, &tips)?)
        }
        (true, _, _) => bail!("a URDF robot needs --base LINK and --tip LINK[,LINK...]"),
        (false, None, None) => load_robot(&a.robot),
        (false, _, _) => bail!("--base and --tip apply only to URDF files (.urdf)"),
    }
}
