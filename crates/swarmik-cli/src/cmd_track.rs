//! `swarmik track`: a trajectory of poses with warm starts and branch continuity.

use crate::args::{load_robot_with, parse_joints, RobotArgs};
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
    /// JSON lines, one target per line ({"poses": [...]} or {"joints": [...]}), in path order.
    #[arg(long)]
    path: PathBuf,
    /// Start from these joints (flat order, radians / robot unit).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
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
    let file = std::fs::File::open(&a.path)
        .with_context(|| format!("cannot read {}", a.path.display()))?;
    let mut goals = Vec::new();
    for (i, l) in std::io::BufReader::new(file).lines().enumerate() {
        let l = l.with_context(|| format!("{}: cannot read line {}", a.path.display(), i + 1))?;
        if l.trim().is_empty() {
            continue;
        }
        let v: Value = serde_json::from_str(&l)
            .with_context(|| format!("{}: line {}: malformed JSON", a.path.display(), i + 1))?;
        goals.push(
            goal_from_json(&robot, &v)
                .with_context(|| format!("{}: line {}", a.path.display(), i + 1))?,
        );
    }
    if goals.is_empty() {
        anyhow::bail!("{} holds no poses", a.path.display());
    }
    let start = a
        .start
        .as_deref()
        .map(|s| parse_joints(&robot, s, false, false))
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
        println!(
            "{}",
            json!({"pose": i, "joints": p.q, "success": p.converged, "position_error": p.position_error,
                   "orientation_error": p.orientation_error, "step": p.step, "continuous": p.continuous})
        );
    }
    println!(
        "{}",
        json!({"poses": rep.poses.len(), "all_converged": rep.all_converged, "max_step": rep.max_step,
               "discontinuities": rep.discontinuities, "unit": robot.unit().symbol()})
    );
    for &i in &rep.discontinuities {
        eprintln!(
            "warning: pose {i}: continuity impossible (step above {} or not reached)",
            a.max_step
        );
    }
    Ok(if rep.all_converged && rep.discontinuities.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    })
}
