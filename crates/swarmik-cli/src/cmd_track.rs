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
    /// With collision checks: time budget per pose in milliseconds.
    #[arg(long, default_value_t = 50.0)]
    timeout_ms: f64,
    /// Collision options: with --scene (or a robot with collision geometry), every pose is a
    /// collision-free solve started at the previous answer (see docs/collision.md).
    #[command(flatten)]
    collision: crate::collision_args::CollisionArgs,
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
    if let Some(model) = a.collision.model(&a.robot, &robot)? {
        return run_collision(&a, &robot, &goals, start.as_deref(), &model);
    }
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

/// `track` with collision checks: one collision-free solve per pose, started at the previous
/// answer.
fn run_collision(
    a: &TrackArgs,
    robot: &swarmik::Robot,
    goals: &[swarmik::goal::Goal],
    start: Option<&[f64]>,
    model: &swarmik::collision::CollisionModel,
) -> Result<ExitCode> {
    if !(a.timeout_ms.is_finite() && a.timeout_ms > 0.0) {
        anyhow::bail!("--timeout-ms must be a number > 0, got {}", a.timeout_ms);
    }
    let sc = swarmik::ik::solve::SolverConfig {
        tolerances: swarmik::Tolerances {
            position_m: a.position_tolerance,
            orientation_rad: a.orientation_tolerance,
        },
        timeout_ms: Some(a.timeout_ms),
        ..Default::default()
    };
    let poses = swarmik::collision::track_collision_free(
        robot,
        goals,
        model,
        &sc,
        &a.collision.solve_config(),
        a.max_step,
        start,
        a.seed,
    )?;
    let mut discontinuities = Vec::new();
    let (mut all_ok, mut max_step) = (true, 0.0f64);
    for (i, p) in poses.iter().enumerate() {
        let t = &p.pose;
        all_ok &= t.converged;
        if t.converged {
            max_step = max_step.max(t.step);
        }
        if !t.continuous {
            discontinuities.push(i);
        }
        crate::outln!(
            "{}",
            json!({"pose": i, "joints": crate::args::listed_joints(robot, &t.q), "success": t.converged, "position_error": t.position_error,
                   "orientation_error": t.orientation_error, "step": t.step, "continuous": t.continuous,
                   "collision_free": p.clearance.collision_free, "min_clearance": p.clearance.min_clearance,
                   "closest_pair": p.clearance.closest_pair})
        )?;
    }
    crate::outln!(
        "{}",
        json!({"poses": poses.len(), "all_converged": all_ok, "max_step": max_step,
               "discontinuities": discontinuities, "unit": robot.unit().symbol(),
               "clearance": model.clearance()})
    )?;
    for &i in &discontinuities {
        crate::output::warn(format_args!(
            "warning: pose {i}: not reached collision-free, or a step above {}",
            a.max_step
        ));
    }
    Ok(crate::output::exit(
        if all_ok && discontinuities.is_empty() {
            crate::output::EXIT_OK
        } else {
            crate::output::EXIT_NOT_SOLVED
        },
    ))
}
