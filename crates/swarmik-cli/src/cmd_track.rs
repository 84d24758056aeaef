//! `swarmik track`: a trajectory of poses with warm starts and branch continuity.

use crate::args::{load_robot_with, parse_joints, RobotArgs};
use crate::cmd_solve::{input_name, open_input};
use crate::targets::goal_from_json;
use anyhow::{Context, Result};
use clap::Args;
use serde_json::{json, Value};
use std::io::BufRead;
use std::path::PathBuf;
use std::process::ExitCode;
use swarmik::ik::track::{track, TrackConfig};
use swarmik::lm::RefineConfig;

/// Arguments of `swarmik track`.
#[derive(Args)]
pub struct TrackArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// JSON lines, one target per line ({"poses": [...]} or {"joints": [...]}), in path order;
    /// `-` reads standard input.
    #[arg(long)]
    path: PathBuf,
    /// Start from these joints (flat order, radians, or degrees with --degrees, / robot unit).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
    /// --start is in degrees (revolute joints).
    #[arg(long)]
    degrees: bool,
    /// Largest joint step between consecutive poses that counts as continuous (rad / unit).
    #[arg(long, default_value_t = 0.2)]
    max_step: f64,
    /// Position tolerance in metres.
    #[arg(long, default_value_t = 1e-6)]
    position_tolerance: f64,
    /// Orientation tolerance in radians.
    #[arg(long, default_value_t = 1e-6)]
    orientation_tolerance: f64,
    /// Seed of the restarts.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Solves the path; one JSON line per pose, then a summary line.
pub fn run(a: TrackArgs) -> Result<ExitCode> {
    let robot = load_robot_with(&a.robot)?;
    let name = input_name(&a.path);
    let mut goals = Vec::new();
    for (i, l) in open_input(&a.path)?.lines().enumerate() {
        let l = l.with_context(|| format!("{name}: cannot read line {}", i + 1))?;
        if l.trim().is_empty() {
            continue;
        }
        let v: Value = serde_json::from_str(&l)
            .with_context(|| format!("{name}: line {}: malformed JSON", i + 1))?;
        goals.push(goal_from_json(&robot, &v).with_context(|| format!("{name}: line {}", i + 1))?);
    }
    if goals.is_empty() {
        anyhow::bail!("{name} holds no poses");
    }
    let start = a
        .start
        .as_deref()
        .map(|s| parse_joints(&robot, s, a.degrees, None))
        .transpose()
        .context("--start")?;
    let rc = RefineConfig::default()
        .check()?
        .with_tolerances(swarmik::Tolerances {
            position_m: a.position_tolerance,
            orientation_rad: a.orientation_tolerance,
        })?;
    let tc = TrackConfig {
        max_step: a.max_step,
        seed: a.seed,
        ..TrackConfig::default()
    };
    let rep = track(&robot, &goals, &rc, &tc, start.as_deref())?;
    for (i, p) in rep.poses.iter().enumerate() {
        crate::outln!(
            "{}",
            json!({"pose": i, "joints": crate::args::listed_joints(&robot, &p.q), "success": p.converged, "position_error": p.position_error,
                   "orientation_error": p.orientation_error, "step": p.step, "continuous": p.continuous})
        )?;
    }
    crate::outln!(
        "{}",
        json!({"poses": rep.poses.len(), "all_converged": rep.all_converged, "max_step": rep.max_step,
               "discontinuities": rep.discontinuities, "unit": robot.unit().symbol()})
    )?;
    for &i in &rep.discontinuities {
        crate::output::warn(format_args!(
            "warning: pose {i}: continuity impossible (step above {} or not reached)",
            a.max_step
        ));
    }
    Ok(crate::output::exit(
        if rep.all_converged && rep.discontinuities.is_empty() {
            crate::output::EXIT_OK
        } else {
            crate::output::EXIT_NOT_SOLVED
        },
    ))
}
