//! Reading IK targets: `--target-joints`, `--target FILE.json`, `--targets FILE.jsonl`.
//!
//! A target is `{"poses": [M, ...]}` (one 4×4 row-major matrix per end-effector, lengths in
//! the robot's unit) or `{"joints": [...]}` (target = FK of those joints, radians / robot
//! unit). Optional fields: `"position_only": true` (ignore the rotations) and
//! `"axis_tolerance": [x, y, z, rx, ry, rz]` (per-axis tolerances for every end-effector).

use anyhow::{anyhow, bail, Context, Result};
use serde_json::Value;
use swarmik::goal::{EeTarget, Goal, GoalMode};
use swarmik::{Frame, Robot};

/// Builds a goal from one JSON target value.
pub fn goal_from_json(robot: &Robot, v: &Value) -> Result<Goal> {
    let obj = v
        .as_object()
        .ok_or_else(|| anyhow!("a target must be a JSON object with `poses` or `joints`"))?;
    for k in obj.keys() {
        if !["poses", "joints", "position_only", "axis_tolerance", "id"].contains(&k.as_str()) {
            bail!("unknown target field `{k}` (expected poses, joints, position_only, axis_tolerance, id)");
        }
    }
    let poses: Vec<Frame> = match (obj.get("poses"), obj.get("joints")) {
        (Some(_), Some(_)) => bail!("give either `poses` or `joints`, not both"),
        (None, None) => bail!("a target needs `poses` (4×4 matrices) or `joints`"),
        (None, Some(j)) => {
            let q = numbers(j, "joints")?;
            let q =
                crate::args::joints_from_values(robot, q, false, false).context("target joints")?;
            robot.fk(&q)?
        }
        (Some(p), None) => {
            let list = p
                .as_array()
                .ok_or_else(|| anyhow!("`poses` must be a list of 4×4 matrices"))?;
            list.iter()
                .enumerate()
                .map(|(i, m)| matrix(m).with_context(|| format!("poses[{i}]")))
                .collect::<Result<_>>()?
        }
    };
    let position_only = match obj.get("position_only") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(_) => bail!("`position_only` must be true or false"),
    };
    let axis_tolerance = match obj.get("axis_tolerance") {
        None => None,
        Some(t) => {
            let v = numbers(t, "axis_tolerance")?;
            let arr: [f64; 6] = v
                .try_into()
                .map_err(|_| anyhow!("`axis_tolerance` needs 6 numbers [x, y, z, rx, ry, rz]"))?;
            Some(arr)
        }
    };
    let goal = Goal {
        targets: poses
            .into_iter()
            .map(|pose| EeTarget {
                pose,
                mode: if position_only {
                    GoalMode::PositionOnly
                } else {
                    GoalMode::FullPose
                },
                axis_tolerance,
            })
            .collect(),
    };
    goal.check(robot)?;
    Ok(goal)
}

fn numbers(v: &Value, what: &str) -> Result<Vec<f64>> {
    let a = v
        .as_array()
        .ok_or_else(|| anyhow!("`{what}` must be a list of numbers"))?;
    a.iter()
        .enumerate()
        .map(|(i, x)| {
            let f = x
                .as_f64()
                .ok_or_else(|| anyhow!("`{what}`[{i}] is not a number: {x}"))?;
            if !f.is_finite() {
                bail!("`{what}`[{i}] is not finite");
            }
            Ok(f)
        })
        .collect()
}

fn matrix(v: &Value) -> Result<Frame> {
    let rows = v
        .as_array()
        .ok_or_else(|| anyhow!("a pose must be a 4×4 row-major matrix"))?;
    if rows.len() != 4 && rows.len() != 3 {
        bail!(
            "a pose must have 4 rows (or 3 rows of a 3×4 matrix), got {}",
            rows.len()
        );
    }
    let mut m = [
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for (i, r) in rows.iter().enumerate() {
        let r = numbers(r, &format!("row {i}"))?;
        if r.len() != 4 {
            bail!("row {i} of a pose must have 4 numbers, got {}", r.len());
        }
        m[i].copy_from_slice(&r);
    }
    if rows.len() == 4 && m[3] != [0.0, 0.0, 0.0, 1.0] {
        bail!("the last row of a pose must be [0, 0, 0, 1]");
    }
    Ok(Frame::from_rows(&m))
}
