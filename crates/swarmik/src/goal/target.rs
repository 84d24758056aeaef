//! IK targets as data: the JSON object the CLI reads from `--target FILE.json` and from each
//! line of `--targets FILE.jsonl`, as a serde type.
//!
//! A target is `{"poses": [M, ...]}` (one 4×4 row-major matrix per end-effector, lengths in
//! the robot's unit; a 3×4 matrix is completed with `[0, 0, 0, 1]`) or `{"joints": [...]}`
//! (target = FK of those joints, radians / robot unit, inside the limits). Optional fields:
//! `"position_only": true` (ignore the rotations), `"axis_tolerance": [x, y, z, rx, ry, rz]`
//! (per-axis tolerances for every end-effector, see [`EeTarget::axis_tolerance`]) and `"id"`
//! (any JSON value, carried through).
//!
//! ```
//! use swarmik::goal::Target;
//!
//! let robot = swarmik::Robot::builtin("articulated3")?;
//! let t: Target = r#"{"joints": [0.1, 0.2, -0.3], "position_only": true}"#.parse()?;
//! let goal = t.to_goal(&robot)?;
//! assert_eq!(goal.targets.len(), 1);
//! # Ok::<(), swarmik::Error>(())
//! ```

use super::{EeTarget, Goal, GoalMode};
use crate::error::{Error, Result};
use crate::model::{Frame, Robot};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::str::FromStr;

/// Where a [`Target`]'s poses come from.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetPoses {
    /// One 4×4 row-major pose per end-effector (robot length unit).
    Poses(Vec<[[f64; 4]; 4]>),
    /// The poses FK gives at these joints (radians / robot unit).
    Joints(Vec<f64>),
}

/// One IK target as the CLI's target files hold it (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Value", into = "Value")]
pub struct Target {
    /// The poses, given directly or as joints.
    pub poses: TargetPoses,
    /// Ignore the target rotations.
    pub position_only: bool,
    /// Per-axis tolerances `[x, y, z, rx, ry, rz]` for every end-effector.
    pub axis_tolerance: Option<[f64; 6]>,
    /// The caller's identifier, carried through unchanged.
    pub id: Option<Value>,
}

const FIELDS: [&str; 5] = ["poses", "joints", "position_only", "axis_tolerance", "id"];

fn bad(m: impl Into<String>) -> Error {
    Error::InvalidTarget(m.into())
}

impl Target {
    /// Reads a target from a JSON value, with messages that name the faulty field.
    pub fn from_json(v: &Value) -> Result<Target> {
        let obj = v
            .as_object()
            .ok_or_else(|| bad("a target must be a JSON object with `poses` or `joints`"))?;
        for k in obj.keys() {
            if !FIELDS.contains(&k.as_str()) {
                return Err(bad(format!(
                    "unknown target field `{k}` (expected {})",
                    FIELDS.join(", ")
                )));
            }
        }
        let poses = match (obj.get("poses"), obj.get("joints")) {
            (Some(_), Some(_)) => return Err(bad("give either `poses` or `joints`, not both")),
            (None, None) => return Err(bad("a target needs `poses` (4×4 matrices) or `joints`")),
            (None, Some(j)) => TargetPoses::Joints(numbers(j, "joints")?),
            (Some(p), None) => {
                let list = p
                    .as_array()
                    .ok_or_else(|| bad("`poses` must be a list of 4×4 matrices"))?;
                TargetPoses::Poses(
                    list.iter()
                        .enumerate()
                        .map(|(i, m)| {
                            matrix(m).map_err(|e| match e {
                                Error::InvalidTarget(m) => bad(format!("poses[{i}]: {m}")),
                                other => other,
                            })
                        })
                        .collect::<Result<_>>()?,
                )
            }
        };
        let position_only = match obj.get("position_only") {
            None => false,
            Some(Value::Bool(b)) => *b,
            Some(_) => return Err(bad("`position_only` must be true or false")),
        };
        let axis_tolerance = match obj.get("axis_tolerance") {
            None => None,
            Some(t) => {
                let v = numbers(t, "axis_tolerance")?;
                let arr: [f64; 6] = v
                    .try_into()
                    .map_err(|_| bad("`axis_tolerance` needs 6 numbers [x, y, z, rx, ry, rz]"))?;
                Some(arr)
            }
        };
        Ok(Target {
            poses,
            position_only,
            axis_tolerance,
            id: obj.get("id").cloned(),
        })
    }

    /// The goal this target sets for `robot`, checked ([`Goal::check`]); joints are checked
    /// against the limits first.
    pub fn to_goal(&self, robot: &Robot) -> Result<Goal> {
        let poses: Vec<Frame> = match &self.poses {
            TargetPoses::Joints(q) => {
                robot
                    .check_joints(q)
                    .map_err(|e| bad(format!("target joints: {e}")))?;
                robot.fk(q)?
            }
            TargetPoses::Poses(ms) => ms.iter().map(Frame::from_rows).collect(),
        };
        let mode = if self.position_only {
            GoalMode::PositionOnly
        } else {
            GoalMode::FullPose
        };
        let goal = Goal {
            targets: poses
                .into_iter()
                .map(|pose| EeTarget {
                    pose,
                    mode,
                    axis_tolerance: self.axis_tolerance,
                })
                .collect(),
        };
        goal.check(robot)?;
        Ok(goal)
    }
}

impl FromStr for Target {
    type Err = Error;

    /// Parses one target from JSON text.
    fn from_str(s: &str) -> Result<Target> {
        let v: Value = serde_json::from_str(s).map_err(|e| bad(format!("not valid JSON: {e}")))?;
        Target::from_json(&v)
    }
}

impl TryFrom<Value> for Target {
    type Error = Error;

    fn try_from(v: Value) -> Result<Target> {
        Target::from_json(&v)
    }
}

impl From<Target> for Value {
    fn from(t: Target) -> Value {
        let mut m = serde_json::Map::new();
        if let Some(id) = t.id {
            m.insert("id".into(), id);
        }
        match t.poses {
            TargetPoses::Poses(ps) => {
                m.insert("poses".into(), serde_json::json!(ps));
            }
            TargetPoses::Joints(q) => {
                m.insert("joints".into(), serde_json::json!(q));
            }
        }
        if t.position_only {
            m.insert("position_only".into(), Value::Bool(true));
        }
        if let Some(a) = t.axis_tolerance {
            m.insert("axis_tolerance".into(), serde_json::json!(a));
        }
        Value::Object(m)
    }
}

fn numbers(v: &Value, what: &str) -> Result<Vec<f64>> {
    let a = v
        .as_array()
        .ok_or_else(|| bad(format!("`{what}` must be a list of numbers")))?;
    a.iter()
        .enumerate()
        .map(|(i, x)| {
            let f = x
                .as_f64()
                .ok_or_else(|| bad(format!("`{what}`[{i}] is not a number: {x}")))?;
            if !f.is_finite() {
                return Err(bad(format!("`{what}`[{i}] is not finite")));
            }
            Ok(f)
        })
        .collect()
}

fn matrix(v: &Value) -> Result<[[f64; 4]; 4]> {
    let rows = v
        .as_array()
        .ok_or_else(|| bad("a pose must be a 4×4 row-major matrix"))?;
    if rows.len() != 4 && rows.len() != 3 {
        return Err(bad(format!(
            "a pose must have 4 rows (or 3 rows of a 3×4 matrix), got {}",
            rows.len()
        )));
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
            return Err(bad(format!(
                "row {i} of a pose must have 4 numbers, got {}",
                r.len()
            )));
        }
        m[i].copy_from_slice(&r);
    }
    if rows.len() == 4 && m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(bad("the last row of a pose must be [0, 0, 0, 1]"));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_through_serde() -> std::result::Result<(), Box<dyn std::error::Error>> {
        let text = r#"{"id":"a","poses":[[[1,0,0,0.5],[0,1,0,0],[0,0,1,0.25],[0,0,0,1]]],"position_only":true,"axis_tolerance":[1,1,1,1,1,1]}"#;
        let t: Target = serde_json::from_str(text)?;
        assert!(t.position_only);
        assert_eq!(t.id, Some(Value::from("a")));
        let back: Target = serde_json::from_str(&serde_json::to_string(&t)?)?;
        assert_eq!(back, t);
        Ok(())
    }

    #[test]
    fn errors_name_the_field() {
        let cases = [
            (r#"{"joints": [1, 2], "poses": []}"#, "not both"),
            (r#"{"pose": []}"#, "unknown target field `pose`"),
            (
                r#"{"poses": [[[1, 0, 0]]]}"#,
                "poses[0]: a pose must have 4 rows",
            ),
            (r#"{"joints": [1, "x"]}"#, "`joints`[1] is not a number"),
            (
                r#"{"joints": [1], "axis_tolerance": [1]}"#,
                "needs 6 numbers",
            ),
            ("[1]", "must be a JSON object"),
        ];
        for (text, fragment) in cases {
            let e = text.parse::<Target>().err().map(|e| e.to_string());
            assert!(
                e.as_deref().is_some_and(|m| m.contains(fragment)),
                "{text}: {e:?}"
            );
        }
    }

    #[test]
    fn joints_are_checked_against_the_robot() -> Result<()> {
        let robot = Robot::builtin("articulated3")?;
        let t: Target = r#"{"joints": [0.1, 0.2]}"#.parse()?;
        assert!(t.to_goal(&robot).is_err());
        let t: Target = r#"{"joints": [0.1, 0.2, -0.3]}"#.parse()?;
        assert_eq!(
            t.to_goal(&robot)?,
            Goal::from_fk(&robot, &[0.1, 0.2, -0.3])?
        );
        Ok(())
    }
}
