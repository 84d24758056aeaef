//! IK targets as data: the JSON object the CLI reads from `--target FILE.json` and from each
//! line of `--targets FILE.jsonl`, as a serde type.
//!
//! A target is `{"poses": [M, ...]}` (one 4×4 row-major matrix per end-effector, lengths in
//! the robot's unit; a 3×4 matrix is completed with `[0, 0, 0, 1]`) or `{"joints": [...]}`
//! (target = FK of those joints, radians / robot unit, inside the limits). Optional fields:
//! `"position_only": true` (ignore the rotations), `"axis_tolerance": [x, y, z, rx, ry, rz]`
//! (per-axis tolerances for every end-effector, see [`EeTarget::axis_tolerance`]), `"lock":
//! {"NAME": VALUE, ...}` (joints held for this target, radians / robot unit, see
//! [`Target::locked_robot`]) and `"id"` (any JSON value, carried through).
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
    /// Joints held for this target only: (name, value in radians or the robot's length unit),
    /// in the file's order; empty without a `lock` field. See [`Target::locked_robot`].
    pub lock: Vec<(String, f64)>,
}

const FIELDS: [&str; 6] = [
    "poses",
    "joints",
    "position_only",
    "axis_tolerance",
    "lock",
    "id",
];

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
                check_poses_shape(list)?;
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
        let lock = match obj.get("lock") {
            None => Vec::new(),
            Some(Value::Object(m)) => m
                .iter()
                .map(|(k, v)| {
                    let x = v.as_f64().ok_or_else(|| {
                        bad(format!(
                            "`lock`: the value of joint `{k}` is not a number: {}",
                            short(v)
                        ))
                    })?;
                    if !x.is_finite() {
                        return Err(bad(format!(
                            "`lock`: the value of joint `{k}` is not finite"
                        )));
                    }
                    Ok((k.clone(), x))
                })
                .collect::<Result<_>>()?,
            Some(v) => {
                return Err(bad(format!(
                    "`lock` must be an object of joint names and values, e.g. {{\"elbow\": 0.3}}, got {}",
                    short(v)
                )))
            }
        };
        Ok(Target {
            poses,
            position_only,
            axis_tolerance,
            id: obj.get("id").cloned(),
            lock,
        })
    }

    /// `locks` with this target's own [`Target::lock`] merged over them: a joint in both
    /// takes the target's value (in the place `locks` gives it), the target's other joints
    /// follow in its order.
    pub fn merged_lock(&self, locks: &[(String, f64)]) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = locks
            .iter()
            .map(|(name, v)| {
                let own = self.lock.iter().find(|(n, _)| n == name);
                (name.clone(), own.map_or(*v, |(_, x)| *x))
            })
            .collect();
        for (name, v) in &self.lock {
            if !out.iter().any(|(n, _)| n == name) {
                out.push((name.clone(), *v));
            }
        }
        out
    }

    /// The robot this target is solved on: `robot` (without locked joints) with `locks` and
    /// the target's own `lock` merged over them ([`Target::merged_lock`]) held
    /// ([`Robot::lock`]); a copy of `robot` when neither locks anything. Errors
    /// ([`Error::InvalidTarget`]) name the joint: an unknown name, a mimic follower, a
    /// non-finite value or one outside the joint's limits, every joint locked.
    pub fn locked_robot(&self, robot: &Robot, locks: &[(String, f64)]) -> Result<Robot> {
        let merged = self.merged_lock(locks);
        if merged.is_empty() {
            return Ok(robot.clone());
        }
        robot.lock(&merged).map_err(|e| match e {
            Error::InvalidRobot(m) => bad(format!("`lock`: {m}")),
            other => other,
        })
    }

    /// The goal this target sets for `robot`, checked ([`Goal::check`]); joints are checked
    /// against the limits first. With locked joints, `joints` may give the robot's variables
    /// or every listed joint ([`crate::model::JointMap::listed`]) with the locked ones at
    /// their locked values.
    pub fn to_goal(&self, robot: &Robot) -> Result<Goal> {
        let poses: Vec<Frame> = match &self.poses {
            TargetPoses::Joints(q) => {
                let map = robot.joint_map();
                let variables;
                let q = if q.len() != robot.dof()
                    && map.has_locked()
                    && q.len() == map.listed().len()
                {
                    variables = map
                        .variables_from_listed(q)
                        .map_err(|e| bad(format!("target joints: {e}")))?;
                    &variables
                } else {
                    q
                };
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
        if !t.lock.is_empty() {
            m.insert(
                "lock".into(),
                Value::Object(
                    t.lock
                        .into_iter()
                        .map(|(k, v)| (k, serde_json::json!(v)))
                        .collect(),
                ),
            );
        }
        Value::Object(m)
    }
}

/// Catches the common shape mistakes of `poses` before the per-matrix checks: one matrix
/// without the outer list, or a flat list of numbers.
fn check_poses_shape(list: &[Value]) -> Result<()> {
    let bad = |m: String| Error::InvalidTarget(m);
    let is_number_row = |v: &Value| {
        v.as_array()
            .is_some_and(|r| !r.is_empty() && r.iter().all(Value::is_number))
    };
    if !list.is_empty() && list.iter().all(Value::is_number) {
        return Err(bad(format!(
            "`poses` is a flat list of {} numbers: give each pose as 4 rows of 4 numbers, inside the list of poses (\"poses\": [[[r00, r01, r02, x], [..], [..], [0, 0, 0, 1]]])",
            list.len()
        )));
    }
    if (3..=4).contains(&list.len()) && list.iter().all(is_number_row) {
        return Err(bad(
            "`poses` is one 4×4 matrix, not a list of them: write \"poses\": [[[1, 0, 0, x], ...]] (one matrix per end-effector, inside the outer list)".into(),
        ));
    }
    for (i, m) in list.iter().enumerate() {
        if !m
            .as_array()
            .is_some_and(|rows| rows.iter().all(Value::is_array))
        {
            return Err(bad(format!(
                "poses[{i}] is not a 4×4 matrix (a list of 4 rows, each a list of 4 numbers): {}",
                short(m)
            )));
        }
    }
    Ok(())
}

/// A JSON value cut to a short excerpt for a message.
fn short(v: &Value) -> String {
    let t = v.to_string();
    match t.char_indices().nth(60) {
        Some((k, _)) => format!("{}…", &t[..k]),
        None => t,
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
            (
                r#"{"poses": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}"#,
                "`poses` is one 4×4 matrix, not a list of them: write \"poses\": [[[1, 0, 0, x], ...]]",
            ),
            (
                r#"{"poses": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}"#,
                "`poses` is a flat list of 16 numbers",
            ),
            (r#"{"poses": [[[1, 0, 0, 0]], 5]}"#, "poses[1] is not a 4×4 matrix"),
            (r#"{"joints": [1, 2], "poses": []}"#, "not both"),
            (r#"{"pose": []}"#, "unknown target field `pose`"),
            (
                r#"{"poses": [[[1, 0, 0]]]}"#,
                "poses[0]: a pose must have 4 rows",
            ),
            (r#"{"joints": [1, "x"]}"#, "`joints`[1] is not a number"),
            (r#"{"joints": [1], "lock": [1]}"#, "`lock` must be an object"),
            (
                r#"{"joints": [1], "lock": {"j2": "x"}}"#,
                "`lock`: the value of joint `j2` is not a number",
            ),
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
    fn a_targets_lock_merges_over_the_given_locks(
    ) -> std::result::Result<(), Box<dyn std::error::Error>> {
        let t: Target = r#"{"joints": [0.1], "lock": {"j3": 0.25, "j1": -0.5}}"#.parse()?;
        assert_eq!(
            t.lock,
            vec![("j3".to_string(), 0.25), ("j1".to_string(), -0.5)]
        );
        let given = [("j1".to_string(), 0.75), ("j2".to_string(), 0.5)];
        assert_eq!(
            t.merged_lock(&given),
            vec![
                ("j1".to_string(), -0.5),
                ("j2".to_string(), 0.5),
                ("j3".to_string(), 0.25)
            ]
        );
        let none: Target = r#"{"joints": [0.1]}"#.parse()?;
        assert_eq!(none.merged_lock(&given), given.to_vec());
        // The lock survives the round trip through serde.
        let back: Target = serde_json::from_str(&serde_json::to_string(&t)?)?;
        assert_eq!(back, t);
        Ok(())
    }

    #[test]
    fn a_targets_lock_holds_its_joints() -> Result<()> {
        let robot = Robot::builtin("articulated3")?;
        let t: Target = r#"{"joints": [0.1, 0.4], "lock": {"j2": 0.2}}"#.parse()?;
        let locked = t.locked_robot(&robot, &[])?;
        assert_eq!(locked.dof(), 2);
        // `joints` are the locked robot's variables, or every listed joint.
        let goal = t.to_goal(&locked)?;
        let full = Goal::from_fk(&robot, &[0.1, 0.2, 0.4])?;
        let (a, b) = (
            goal.targets[0].pose.to_rows(),
            full.targets[0].pose.to_rows(),
        );
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
            }
        }
        let listed: Target = r#"{"joints": [0.1, 0.2, 0.4], "lock": {"j2": 0.2}}"#.parse()?;
        assert_eq!(listed.to_goal(&locked)?, goal);
        let clash: Target = r#"{"joints": [0.1, 0.3, 0.4], "lock": {"j2": 0.2}}"#.parse()?;
        let e = clash.to_goal(&locked).unwrap_err().to_string();
        assert!(e.contains("`j2` is locked at 0.2"), "{e}");
        // No lock at all: the robot as given.
        let plain: Target = r#"{"joints": [0.1, 0.2, 0.4]}"#.parse()?;
        assert_eq!(plain.locked_robot(&robot, &[])?.dof(), 3);
        for (text, fragment) in [
            (
                r#"{"joints": [0], "lock": {"elbow": 0.2}}"#,
                "cannot lock `elbow`",
            ),
            (
                r#"{"joints": [0], "lock": {"j2": 99}}"#,
                "outside its limits",
            ),
            (
                r#"{"joints": [0], "lock": {"j1": 0, "j2": 0, "j3": 0}}"#,
                "every joint is locked",
            ),
        ] {
            let e = text
                .parse::<Target>()?
                .locked_robot(&robot, &[])
                .unwrap_err();
            assert!(matches!(e, Error::InvalidTarget(_)), "{e:?}");
            let e = e.to_string();
            assert!(e.contains("`lock`") && e.contains(fragment), "{text}: {e}");
        }
        Ok(())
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
