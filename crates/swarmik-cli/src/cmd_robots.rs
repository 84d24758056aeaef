//! `swarmik robots`.

use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};
use std::process::ExitCode;
use swarmik::model::{JointKind, JointRole};
use swarmik::Robot;

/// Arguments of `swarmik robots`.
#[derive(Args)]
pub struct RobotsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Show this robot instead of the built-ins: a built-in name, a robot file, a URDF or an
    /// MJCF file (without --tip, a URDF's or MJCF's leaf links or bodies are the tips).
    #[arg(long)]
    robot: Option<String>,
    /// URDF: the base link (default the root link); MJCF: the base body (default the world).
    #[arg(long, requires = "robot")]
    base: Option<String>,
    /// URDF: tip links; MJCF: tip bodies or `site:NAME`; comma-separated.
    #[arg(long, requires = "robot")]
    tip: Option<String>,
    /// Hold joints at values: `NAME=VALUE[,NAME=VALUE...]` (radians / robot length unit).
    #[arg(long, requires = "robot", allow_hyphen_values = true)]
    lock: Option<String>,
}

/// Lists the built-in robots, or one robot given with `--robot`.
pub fn run(a: RobotsArgs) -> Result<ExitCode> {
    let mut all = Vec::new();
    match &a.robot {
        Some(r) => all.push(crate::args::load_robot_opts(
            &crate::args::RobotArgs {
                robot: r.clone(),
                base: a.base.clone(),
                tip: a.tip.clone(),
                lock: a.lock.clone(),
            },
            true,
        )?),
        None => {
            for name in swarmik::model::builtin_names() {
                all.push(swarmik::model::builtin(name)?);
            }
        }
    }
    if a.json {
        let v: Vec<_> = all.iter().map(robot_json).collect();
        crate::outln!("{}", serde_json::to_string_pretty(&v)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    for r in &all {
        print_robot(r)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn robot_json(r: &Robot) -> Value {
    let mut v = json!({
        "name": r.name(),
        "dof": r.dof(),
        "unit": r.unit().symbol(),
        "end_effectors": r.end_effectors().iter().map(|e| e.name.clone()).collect::<Vec<_>>(),
        "joints": r.joints().iter().map(|j| json!({
            "name": j.name, "type": j.kind.as_str(), "lower": j.lower, "upper": j.upper,
        })).collect::<Vec<_>>(),
        "ideal_joints": r.ideal_joints(),
        "family": family_json(r),
        "description": r.description(),
    });
    let map = r.joint_map();
    if !map.is_identity() {
        let followers: Vec<Value> = map
            .joints()
            .iter()
            .filter_map(|m| match m.role {
                JointRole::Mimic {
                    leader,
                    multiplier,
                    offset,
                } => Some(json!({
                    "name": m.joint.name, "type": m.joint.kind.as_str(),
                    "lower": m.joint.lower, "upper": m.joint.upper,
                    "leader": map.joints()[leader].joint.name,
                    "multiplier": multiplier, "offset": offset,
                })),
                _ => None,
            })
            .collect();
        let locked: Vec<Value> = map
            .joints()
            .iter()
            .filter_map(|m| match m.role {
                JointRole::Locked(x) => Some(json!({
                    "name": m.joint.name, "type": m.joint.kind.as_str(), "value": x,
                })),
                _ => None,
            })
            .collect();
        if let Value::Object(o) = &mut v {
            o.insert("mimic_joints".into(), json!(followers));
            o.insert("locked_joints".into(), json!(locked));
        }
    }
    v
}

fn print_robot(r: &Robot) -> Result<()> {
    let ees: Vec<&str> = r.end_effectors().iter().map(|e| e.name.as_str()).collect();
    crate::outln!(
        "{}  ({} DOF, unit {}, end-effectors: {})",
        r.name(),
        r.dof(),
        r.unit(),
        ees.join(", ")
    )?;
    crate::outln!("    family: {}", family_text(r))?;
    let range = |kind: JointKind, lo: f64, hi: f64| match kind {
        JointKind::Revolute => format!("[{:>8.2}, {:>8.2}] deg", lo.to_degrees(), hi.to_degrees()),
        JointKind::Prismatic => format!("[{lo:>8.2}, {hi:>8.2}] {}", r.unit()),
    };
    // Every joint of the model in declaration order: the variables (with their ranges, a
    // mimic leader's narrowed by its followers), the mimic followers and the locked joints.
    let map = r.joint_map();
    let w = map
        .joints()
        .iter()
        .map(|m| m.joint.name.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    for m in map.joints() {
        let (name, kind) = (&m.joint.name, m.joint.kind.as_str());
        match m.role {
            JointRole::Variable(i) => {
                let j = &r.joints()[i];
                crate::outln!(
                    "    {name:<w$} {kind:<9} {}",
                    range(j.kind, j.lower, j.upper)
                )?;
            }
            JointRole::Mimic {
                leader,
                multiplier,
                offset,
            } => crate::outln!(
                "    {name:<w$} {kind:<9} {}  mimic: {multiplier} · {} + {offset}",
                range(m.joint.kind, m.joint.lower, m.joint.upper),
                map.joints()[leader].joint.name
            )?,
            JointRole::Locked(x) => crate::outln!(
                "    {name:<w$} {kind:<9} locked at {}",
                match m.joint.kind {
                    JointKind::Revolute => format!("{:.4} deg", x.to_degrees()),
                    JointKind::Prismatic => format!("{x} {}", r.unit()),
                }
            )?,
        }
    }
    Ok(())
}

/// The kinematic family of a robot for the listing (`docs/analytic.md`).
fn family_text(r: &swarmik::Robot) -> String {
    match swarmik::analytic::detect(r) {
        Ok(d) => {
            let how = if d.family.closed_form() {
                "closed form"
            } else {
                "solved numerically"
            };
            let how = if d.family.closed_form() && swarmik::analytic::AnalyticIk::new(r).is_err() {
                "solved numerically (a prismatic joint)"
            } else {
                how
            };
            format!("{} — {} ({how})", d.label(), d.family.describe())
        }
        Err(why) => format!("none ({why})"),
    }
}

/// The family as JSON: `{"name", "reversed", "closed_form"}` or `{"none": reason}`.
fn family_json(r: &swarmik::Robot) -> serde_json::Value {
    match swarmik::analytic::detect(r) {
        Ok(d) => json!({
            "name": d.family.name(),
            "reversed": d.reversed,
            "closed_form": swarmik::analytic::AnalyticIk::new(r).is_ok(),
        }),
        Err(why) => json!({ "none": why.to_string() }),
    }
}
