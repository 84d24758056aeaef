//! `swarmik robots`.

use anyhow::Result;
use clap::Args;
use serde_json::json;
use std::process::ExitCode;

/// Arguments of `swarmik robots`.
#[derive(Args)]
pub struct RobotsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Lists the built-in robots.
pub fn run(a: RobotsArgs) -> Result<ExitCode> {
    let mut all = Vec::new();
    for name in swarmik::model::builtin_names() {
        all.push(swarmik::model::builtin(name)?);
    }
    if a.json {
        let v: Vec<_> = all
            .iter()
            .map(|r| {
                json!({
                    "name": r.name(),
                    "dof": r.dof(),
                    "unit": r.unit().symbol(),
                    "end_effectors": r.end_effectors().iter().map(|e| e.name.clone()).collect::<Vec<_>>(),
                    "joints": r.joints().iter().map(|j| json!({
                        "name": j.name, "type": j.kind.as_str(), "lower": j.lower, "upper": j.upper,
                    })).collect::<Vec<_>>(),
                    "ideal_joints": r.ideal_joints(),
                    "description": r.description(),
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(ExitCode::SUCCESS);
    }
    for r in &all {
        let ees: Vec<&str> = r.end_effectors().iter().map(|e| e.name.as_str()).collect();
        println!(
            "{}  ({} DOF, unit {}, end-effectors: {})",
            r.name(),
            r.dof(),
            r.unit(),
            ees.join(", ")
        );
        for j in r.joints() {
            let (lo, hi, u) = match j.kind {
                swarmik::model::JointKind::Revolute => {
                    (j.lower.to_degrees(), j.upper.to_degrees(), "deg")
                }
                swarmik::model::JointKind::Prismatic => (j.lower, j.upper, r.unit().symbol()),
            };
            println!(
                "    {:<8} {:<9} [{lo:>8.2}, {hi:>8.2}] {u}",
                j.name,
                j.kind.as_str()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
