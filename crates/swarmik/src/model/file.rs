//! The robot file format (TOML). See `docs/robot-files.md` for the reference.
//!
//! ```toml
//! name = "articulated3"
//! unit = "mm"                 # required: "mm" or "m"
//! convention = "standard"     # "standard" (distal, the paper's) or "modified" (Craig)
//! angles = "rad"              # unit of alpha, theta and revolute limits: "rad" or "deg"
//!
//! [[joints]]                  # a serial chain; use [[chains]] for a tree
//! name = "j1"
//! type = "revolute"           # "revolute", "prismatic" or "fixed"
//! a = 70.0
//! alpha = -1.5707963267948966
//! d = 200.0
//! theta = 0.0                 # constant offset added to a revolute joint's value
//! limits = [-1.5707963267948966, 1.5707963267948966]
//! ```

use crate::error::{Error, Result};
use crate::model::{EndEffectorSpec, Frame, Joint, JointKind, LengthUnit, Motion, Robot, Segment};
use serde::{Deserialize, Serialize};

/// The DH convention of a robot file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// Standard (distal) DH: `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
    #[default]
    Standard,
    /// Modified (proximal, Craig) DH: `Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
    Modified,
}

/// Angle unit used in a robot file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Radians.
    #[default]
    Rad,
    /// Degrees.
    Deg,
}

/// Joint type in a robot file (`fixed` is a constant DH row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RowType {
    /// θ varies.
    Revolute,
    /// d varies.
    Prismatic,
    /// Nothing varies.
    Fixed,
}

/// A rigid transform in a file: translation `xyz` with roll–pitch–yaw `rpy` (in the file's
/// angle unit) or a unit quaternion `quat = [w, x, y, z]`, or a row-major 4×4 `matrix`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformSpec {
    /// Translation, robot length unit.
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (`R = Rz(yaw)·Ry(pitch)·Rx(roll)`).
    #[serde(default)]
    pub rpy: [f64; 3],
    /// A unit quaternion `[w, x, y, z]` (instead of `rpy`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quat: Option<[f64; 4]>,
    /// A row-major 4×4 homogeneous matrix (instead of `xyz`, `rpy` and `quat`); its last row
    /// must be `[0, 0, 0, 1]` and its rotation orthonormal within 1e-6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 4]>,
}

impl TransformSpec {
    /// The frame, `ang` converting the file's angle unit to radians; `what` names the
    /// transform in errors (`base`, `tool`, `chain \`left\` tool`).
    pub fn to_frame(&self, ang: f64, what: &str) -> std::result::Result<Frame, String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&self.xyz) || !finite(&self.rpy) {
            return Err(format!("{what}: `xyz` or `rpy` has a non-finite value"));
        }
        if let Some(m) = &self.matrix {
            if self.xyz != [0.0; 3] || self.rpy != [0.0; 3] || self.quat.is_some() {
                return Err(format!(
                    "{what}: give either `matrix` or `xyz` with `rpy` or `quat`, not both"
                ));
            }
            if !m.iter().all(|r| finite(r)) {
                return Err(format!("{what}: `matrix` has a non-finite entry"));
            }
            if m[3] != [0.0, 0.0, 0.0, 1.0] {
                return Err(format!(
                    "{what}: the last row of `matrix` must be [0, 0, 0, 1], got {:?}",
                    m[3]
                ));
            }
            let f = Frame::from_rows(m);
            let e = f.orthonormality_error();
            if e > 1e-6 {
                return Err(format!(
                    "{what}: the rotation part of `matrix` is not orthonormal (RᵀR differs from I by {e:.3e}; at most 1e-6)"
                ));
            }
            return Ok(f);
        }
        if let Some(q) = self.quat {
            if self.rpy != [0.0; 3] {
                return Err(format!("{what}: give either `rpy` or `quat`, not both"));
            }
            if !finite(&q) {
                return Err(format!("{what}: `quat` has a non-finite entry"));
            }
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 1e-6 {
                return Err(format!(
                    "{what}: `quat = [w, x, y, z]` must be a unit quaternion (its norm is {n})"
                ));
            }
            let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q[0], q[1], q[2], q[3],
            ));
            return Ok(Frame::from_parts(
                uq.to_rotation_matrix().matrix(),
                &nalgebra::Vector3::from(self.xyz),
            ));
        }
        Ok(Frame::from_xyz_rpy(
            self.xyz,
            [self.rpy[0] * ang, self.rpy[1] * ang, self.rpy[2] * ang],
        ))
    }
}

/// One DH row of a robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowSpec {
    /// Joint name (defaults to `j1`, `j2`, ... in flat order).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Joint type.
    #[serde(rename = "type")]
    pub kind: RowType,
    /// Link length.
    #[serde(default)]
    pub a: f64,
    /// Link twist.
    #[serde(default)]
    pub alpha: f64,
    /// Link offset (for a prismatic joint: added to the joint value).
    #[serde(default)]
    pub d: f64,
    /// Joint angle (for a revolute joint: added to the joint value).
    #[serde(default)]
    pub theta: f64,
    /// Joint limits `[lower, upper]`; required for prismatic joints; revolute default ±π.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
    /// The joint moves the other way: θ = theta − q (or d = d − q), the Robotics Toolbox's
    /// `flip`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub flip: bool,
    /// A collision capsule from the origin of the frame this row starts from to the origin of
    /// its own frame (see `crate::collision`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<RowCollision>,
}

/// The collision capsule of a DH row: `collision = { radius = R }` (robot length unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowCollision {
    /// Capsule radius.
    pub radius: f64,
}

/// One chain of a tree: a parent chain (or the base), rows, and optionally an end-effector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainSpec {
    /// Chain name (referred to by children's `parent`).
    pub name: String,
    /// The chain this one is attached to (at its last row); the base if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    /// Name of the end-effector at the end of this chain, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_effector: Option<String>,
    /// Tool transform of that end-effector.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<TransformSpec>,
    /// The rows.
    pub joints: Vec<RowSpec>,
}

/// A robot file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Robot name.
    pub name: String,
    /// Length unit (required).
    pub unit: LengthUnit,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// DH convention.
    #[serde(default)]
    pub convention: Convention,
    /// Angle unit of the file.
    #[serde(default)]
    pub angles: AngleUnit,
    /// Base transform.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<TransformSpec>,
    /// End-effector name of a serial chain (default `tool`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_effector: Option<String>,
    /// Tool transform of a serial chain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<TransformSpec>,
    /// Rows of a serial chain.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<RowSpec>,
    /// Chains of a tree.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub chains: Vec<ChainSpec>,
    /// A reference joint vector (the paper's "ideal parameters"), revolute values in the
    /// file's angle unit; experiments use `FK(ideal_joints)` as their default target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ideal_joints: Option<Vec<f64>>,
}

impl RobotFile {
    /// Parses TOML text; `file` names the source in messages.
    pub fn parse(text: &str, file: &str) -> Result<RobotFile> {
        toml::from_str(text).map_err(|e| Error::RobotFile {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Writes the file back as TOML.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string_pretty(self).map_err(|e| Error::RobotFile {
            file: self.name.clone(),
            message: e.to_string(),
        })
    }

    /// Builds the robot model.
    pub fn build(&self) -> Result<Robot> {
        let bad = |m: String| Error::InvalidRobot(format!("robot `{}`: {m}", self.name));
        let ang = match self.angles {
            AngleUnit::Rad => 1.0,
            AngleUnit::Deg => std::f64::consts::PI / 180.0,
        };
        let xf = |t: &TransformSpec, what: &str| t.to_frame(ang, what).map_err(&bad);
        let chains: Vec<ChainSpec> = match (self.joints.is_empty(), self.chains.is_empty()) {
            (false, true) => vec![ChainSpec {
                name: "chain".into(),
                parent: None,
                end_effector: Some(self.end_effector.clone().unwrap_or_else(|| "tool".into())),
                tool: self.tool,
                joints: self.joints.clone(),
            }],
            (true, false) => {
                if self.end_effector.is_some() || self.tool.is_some() {
                    return Err(bad(
                        "with [[chains]], give end_effector and tool per chain".into()
                    ));
                }
                self.chains.clone()
            }
            (false, false) => {
                return Err(bad("give either [[joints]] or [[chains]], not both".into()))
            }
            (true, true) => {
                return Err(bad(
                    "the kinematic chain is empty (no [[joints]] or [[chains]])".into(),
                ))
            }
        };
        // Order the chains so that parents come first; detect dangling parents and cycles.
        let mut order: Vec<usize> = Vec::with_capacity(chains.len());
        let mut placed = vec![false; chains.len()];
        for (i, c) in chains.iter().enumerate() {
            if chains[..i].iter().any(|o| o.name == c.name) {
                return Err(bad(format!("duplicate chain name `{}`", c.name)));
            }
            if let Some(p) = &c.parent {
                if !chains.iter().any(|o| &o.name == p) {
                    return Err(bad(format!(
                        "chain `{}` has a dangling parent `{p}`",
                        c.name
                    )));
                }
            }
            if c.joints.is_empty() {
                return Err(bad(format!("chain `{}` is empty", c.name)));
            }
        }
        while order.len() < chains.len() {
            let before = order.len();
            for (i, c) in chains.iter().enumerate() {
                if placed[i] {
                    continue;
                }
                let ready = match &c.parent {
                    None => true,
                    Some(p) => chains
                        .iter()
                        .enumerate()
                        .any(|(k, o)| &o.name == p && placed[k]),
                };
                if ready {
                    placed[i] = true;
                    order.push(i);
                }
            }
            if order.len() == before {
                let stuck: Vec<&str> = chains
                    .iter()
                    .zip(&placed)
                    .filter(|(_, p)| !**p)
                    .map(|(c, _)| c.name.as_str())
                    .collect();
                return Err(bad(format!("the chains {stuck:?} form a cycle")));
            }
        }
        let mut joints = Vec::new();
        let mut segments: Vec<Segment> = Vec::new();
        let mut ees = Vec::new();
        let mut chain_end: Vec<Option<usize>> = vec![None; chains.len()];
        for &ci in &order {
            let c = &chains[ci];
            let mut parent = match &c.parent {
                None => None,
                Some(p) => {
                    let k = chains
                        .iter()
                        .position(|o| &o.name == p)
                        .unwrap_or(usize::MAX);
                    chain_end.get(k).copied().flatten()
                }
            };
            for (ri, row) in c.joints.iter().enumerate() {
                for (label, v) in [
                    ("a", row.a),
                    ("alpha", row.alpha),
                    ("d", row.d),
                    ("theta", row.theta),
                ] {
                    if !v.is_finite() {
                        return Err(bad(format!(
                            "chain `{}` row {}: `{label}` is not finite",
                            c.name,
                            ri + 1
                        )));
                    }
                }
                let motion = match row.kind {
                    RowType::Fixed => Motion::Fixed,
                    RowType::Revolute => Motion::Revolute(joints.len()),
                    RowType::Prismatic => Motion::Prismatic(joints.len()),
                };
                let default_name = format!("j{}", joints.len() + 1);
                if let Some(j) = motion.joint() {
                    let (kind, limits) = match row.kind {
                        RowType::Prismatic => (
                            JointKind::Prismatic,
                            row.limits.ok_or_else(|| {
                                bad(format!(
                                    "prismatic joint `{}` needs a range (`limits = [lower, upper]`)",
                                    row.name.clone().unwrap_or(default_name.clone())
                                ))
                            })?,
                        ),
                        _ => (
                            JointKind::Revolute,
                            row.limits
                                .map(|l| [l[0] * ang, l[1] * ang])
                                .unwrap_or([-std::f64::consts::PI, std::f64::consts::PI]),
                        ),
                    };
                    debug_assert_eq!(j, joints.len());
                    joints.push(Joint {
                        name: row.name.clone().unwrap_or(default_name.clone()),
                        kind,
                        lower: limits[0],
                        upper: limits[1],
                    });
                } else if row.limits.is_some() || row.flip {
                    return Err(bad(format!(
                        "fixed row {} of chain `{}` cannot have {}",
                        ri + 1,
                        c.name,
                        if row.flip {
                            "`flip` (nothing moves)"
                        } else {
                            "limits"
                        }
                    )));
                }
                let seg_name = row
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{}_{}", c.name, ri + 1));
                let (a, alpha, d, theta) = (row.a, row.alpha * ang, row.d, row.theta * ang);
                let seg = match self.convention {
                    Convention::Standard => {
                        Segment::dh_standard(seg_name, parent, a, alpha, d, theta, motion)
                    }
                    Convention::Modified => {
                        Segment::dh_modified(seg_name, parent, a, alpha, d, theta, motion)
                    }
                };
                segments.push(if row.flip { seg.with_scale(-1.0) } else { seg });
                parent = Some(segments.len() - 1);
            }
            chain_end[ci] = parent;
            if let Some(e) = &c.end_effector {
                ees.push(EndEffectorSpec {
                    name: e.clone(),
                    segment: parent.unwrap_or(0),
                    tool: match &c.tool {
                        Some(t) if self.chains.is_empty() => xf(t, "tool")?,
                        Some(t) => xf(t, &format!("chain `{}` tool", c.name))?,
                        None => Frame::IDENTITY,
                    },
                });
            } else if c.tool.is_some() {
                return Err(bad(format!(
                    "chain `{}` has a tool but no end_effector",
                    c.name
                )));
            }
        }
        if ees.is_empty() {
            return Err(bad("no chain declares an end_effector".into()));
        }
        let base = match &self.base {
            Some(t) => xf(t, "base")?,
            None => Frame::IDENTITY,
        };
        let mut robot = Robot::try_new(self.name.clone(), self.unit, joints, segments, ees, base)?
            .with_description(self.description.clone());
        if let Some(ideal) = &self.ideal_joints {
            let q: Vec<f64> = ideal
                .iter()
                .zip(robot.joints())
                .map(|(v, j)| {
                    if j.kind == JointKind::Revolute {
                        v * ang
                    } else {
                        *v
                    }
                })
                .collect();
            if ideal.len() != robot.dof() {
                return Err(bad(format!(
                    "ideal_joints has {} values for {} joints",
                    ideal.len(),
                    robot.dof()
                )));
            }
            robot
                .check_joints(&q)
                .map_err(|e| bad(format!("ideal_joints: {e}")))?;
            robot = robot.with_ideal_joints(q);
        }
        Ok(robot)
    }
}
