//! `swarmik fk`.

use crate::args::{load_robot_with, parse_joints, RobotArgs};
use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::process::ExitCode;

/// Arguments of `swarmik fk`.
#[derive(Args)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Joint values in flat joint order, comma-separated: radians for revolute joints (degrees
    /// with --degrees), the robot's length unit for prismatic ones.
    #[arg(long, allow_hyphen_values = true)]
    joints: String,
    /// Revolute joint values are in degrees.
    #[arg(long)]
    degrees: bool,
    /// Evaluate joint values outside the joint limits instead of rejecting them.
    #[arg(long)]
    allow_outside_limits: bool,
    /// Print JSON: {"robot", "unit", "end_effectors": [{"name", "matrix"}]}.
    #[arg(long)]
    json: bool,
}

/// Prints every end-effector pose.
pub fn run(a: FkArgs) -> Result<ExitCode> {
    let robot = load_robot_with(&a.robot)?;
    let q = parse_joints(&robot, &a.joints, a.degrees, Some(a.allow_outside_limits))?;
    let poses = robot.fk(&q)?;
    if a.json {
        let ees: Vec<_> = robot
            .end_effectors()
            .iter()
            .zip(&poses)
            .map(|(e, p)| json!({"name": e.name, "matrix": p.to_rows()}))
            .collect();
        let v = json!({"robot": robot.name(), "unit": robot.unit().symbol(), "end_effectors": ees});
        crate::outln!("{}", serde_json::to_string(&v)?)?;
    } else {
        crate::outln!("robot {} (lengths in {})", robot.name(), robot.unit())?;
        for (e, p) in robot.end_effectors().iter().zip(&poses) {
            crate::outln!("end-effector {}:", e.name)?;
            for row in p.to_rows() {
                crate::outln!(
                    "  [{:>14.6} {:>14.6} {:>14.6} {:>14.6}]",
                    row[0],
                    row[1],
                    row[2],
                    row[3]
                )?;
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
