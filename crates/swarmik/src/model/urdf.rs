//! URDF import: a base link and one or more tip links of a URDF file become a [`Robot`].
//!
//! ```
//! let text = r#"<robot name="two">
//!   <link name="base"/> <link name="l1"/> <link name="tip"/>
//!   <joint name="q1" type="revolute">
//!     <parent link="base"/> <child link="l1"/> <axis xyz="0 0 1"/>
//!     <limit lower="-1" upper="1" effort="1" velocity="1"/>
//!   </joint>
//!   <joint name="f" type="fixed">
//!     <parent link="l1"/> <child link="tip"/> <origin xyz="0.5 0 0"/>
//!   </joint>
//! </robot>"#;
//! let robot = swarmik::model::urdf::from_str(text, "base", &["tip"]).unwrap();
//! assert_eq!(robot.dof(), 1);
//! assert_eq!(robot.end_effectors()[0].name, "tip");
//! let pose = &robot.fk(&[std::f64::consts::FRAC_PI_2]).unwrap()[0];
//! assert!((pose.p[1] - 0.5).abs() < 1e-12);
//! ```
//!
//! # Mapping
//!
//! A URDF joint moves its child link by `origin · M(q)`, where `M` turns by `q` about (or
//! slides by `q` along) the unit axis `u` given in the joint frame. With `A` a fixed rotation
//! taking z onto `u` (`A·ẑ = u`), `M(q) = A · Rz(q) · Aᵀ` (or `A · Tz(q) · Aᵀ`), so each moving
//! joint becomes one [`Segment`] with `Pre = origin · A`, `θ₀ = d₀ = 0`, `Post = Aᵀ` (both
//! [`FixedTransform::General`]; `Post` is the identity when the axis is already z, as in every
//! URDF generated from DH tables). Fixed joints create no segment: their transforms are folded
//! into the `Pre` of the next moving joint, or into the tool transform of an end-effector; only a
//! tip with no moving joint between it and the base gets a [`Motion::Fixed`] segment.
//!
//! # Joint order
//!
//! The joints are those on the paths base → tip, for the tips in the order given: first every
//! moving joint from the base down to the first tip, base first; then the joints on the path to
//! the second tip that are not on the first path, and so on. Shared joints appear once. The
//! end-effectors are named after the tip links, in the order given.
//!
//! # Units and limits
//!
//! URDF lengths are metres: the robot's unit is [`LengthUnit::Metre`]. Revolute and prismatic
//! joints need a `<limit>` with `lower < upper`; continuous joints get `[−π, π]`.
//!
//! # Not supported (typed [`Error::Urdf`] errors)
//!
//! Floating, planar and spherical joints; mimic joints on a base→tip path; closed loops (a link
//! with two parent joints, or a cycle); a tip that is not below the base.

use crate::error::{Error, Result};
use crate::model::{
    EndEffectorSpec, FixedTransform, Frame, Joint, JointKind, LengthUnit, Motion, Robot, Segment,
};
use nalgebra::{Rotation3, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Reads a URDF file and builds the robot from `base` to the links `tips`.
///
/// See the [module documentation](self) for the mapping and the joint order.
pub fn from_file(path: impl AsRef<Path>, base: &str, tips: &[&str]) -> Result<Robot> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    from_str(&text, base, tips).map_err(|e| match e {
        Error::Urdf(m) => Error::Urdf(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// Parses URDF text and builds the robot from `base` to the links `tips`.
///
/// See the [module documentation](self) for the mapping and the joint order.
pub fn from_str(text: &str, base: &str, tips: &[&str]) -> Result<Robot> {
    let urdf = urdf_rs::read_from_string(text)
        .map_err(|e| Error::Urdf(format!("cannot parse the URDF: {e}")))?;
    build(&urdf, base, tips)
}

fn err<T>(message: String) -> Result<T> {
    Err(Error::Urdf(message))
}

/// The link tree of a URDF: for each link, the joint that has it as child.
struct LinkTree<'a> {
    urdf: &'a urdf_rs::Robot,
    parent_joint: HashMap<&'a str, usize>,
}

impl<'a> LinkTree<'a> {
    fn new(urdf: &'a urdf_rs::Robot) -> Result<LinkTree<'a>> {
        let mut links: HashMap<&str, ()> = HashMap::new();
        for l in &urdf.links {
            if links.insert(l.name.as_str(), ()).is_some() {
                return err(format!("duplicate link name `{}`", l.name));
            }
        }
        let mut parent_joint: HashMap<&str, usize> = HashMap::new();
        for (i, j) in urdf.joints.iter().enumerate() {
            if urdf.joints[..i].iter().any(|o| o.name == j.name) {
                return err(format!("duplicate joint name `{}`", j.name));
            }
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !links.contains_key(link.as_str()) {
                    return err(format!(
                        "joint `{}` names a missing {role} link `{link}`",
                        j.name
                    ));
                }
            }
            if j.parent.link == j.child.link {
                return err(format!(
                    "joint `{}` connects link `{}` to itself (a loop)",
                    j.name, j.child.link
                ));
            }
            if let Some(&other) = parent_joint.get(j.child.link.as_str()) {
                return err(format!(
                    "link `{}` has two parents (joints `{}` and `{}`): closed kinematic loops are not supported",
                    j.child.link, urdf.joints[other].name, j.name
                ));
            }
            parent_joint.insert(j.child.link.as_str(), i);
        }
        // With one parent per link, a cycle is a walk up that never reaches a root.
        for l in &urdf.links {
            let mut cur = l.name.as_str();
            for _ in 0..=urdf.joints.len() {
                match parent_joint.get(cur) {
                    Some(&j) => cur = urdf.joints[j].parent.link.as_str(),
                    None => break,
                }
            }
            if parent_joint.contains_key(cur) {
                return err(format!(
                    "the joints above link `{}` form a cycle: closed kinematic loops are not supported",
                    l.name
                ));
            }
        }
        Ok(LinkTree { urdf, parent_joint })
    }

    fn has_link(&self, name: &str) -> bool {
        self.urdf.links.iter().any(|l| l.name == name)
    }

    /// URDF joint indices from `base` down to `tip`, base first.
    fn path(&self, base: &str, tip: &str) -> Result<Vec<usize>> {
        let mut path = Vec::new();
        let mut cur = tip;
        while cur != base {
            match self.parent_joint.get(cur) {
                Some(&j) => {
                    path.push(j);
                    cur = self.urdf.joints[j].parent.link.as_str();
                }
                None => {
                    return err(format!(
                        "tip link `{tip}` is not below base link `{base}` (walking up from it reaches root `{cur}`)"
                    ))
                }
            }
        }
        path.reverse();
        Ok(path)
    }
}

/// A rotation `A` with `A·ẑ = axis` (`axis` a unit vector): the shortest turn, its angle
/// taken with `atan2` so that nearly parallel axes keep their tiny angle.
fn align_z_to(axis: &Unit<Vector3<f64>>) -> Rotation3<f64> {
    let z = Vector3::z();
    let cross = z.cross(axis);
    let (sin, cos) = (cross.norm(), z.dot(axis));
    if sin == 0.0 {
        if cos > 0.0 {
            return Rotation3::identity();
        }
        // Opposite to z: a half-turn about x.
        return Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    }
    Rotation3::from_axis_angle(&Unit::new_unchecked(cross / sin), sin.atan2(cos))
}

fn origin_frame(j: &urdf_rs::Joint) -> Result<Frame> {
    let (xyz, rpy) = (j.origin.xyz.0, j.origin.rpy.0);
    if !xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
        return err(format!("joint `{}` has a non-finite origin", j.name));
    }
    Ok(Frame::from_xyz_rpy(xyz, rpy))
}

fn build(urdf: &urdf_rs::Robot, base: &str, tips: &[&str]) -> Result<Robot> {
    let tree = LinkTree::new(urdf)?;
    if !tree.has_link(base) {
        return err(format!("base link `{base}` is not in the URDF"));
    }
    if tips.is_empty() {
        return err("no tip link given".into());
    }
    for (k, tip) in tips.iter().enumerate() {
        if tips[..k].contains(tip) {
            return err(format!("tip link `{tip}` is given twice"));
        }
        if !tree.has_link(tip) {
            return err(format!("tip link `{tip}` is not in the URDF"));
        }
        if *tip == base {
            return err(format!("tip link `{tip}` is the base link itself"));
        }
    }
    let paths: Vec<Vec<usize>> = tips
        .iter()
        .map(|t| tree.path(base, t))
        .collect::<Result<_>>()?;

    // Where each reached link sits: (segment it is attached to, offset from that segment).
    let mut placed: HashMap<&str, (Option<usize>, Frame)> = HashMap::new();
    placed.insert(base, (None, Frame::IDENTITY));
    let mut joints: Vec<Joint> = Vec::new();
    let mut segments: Vec<Segment> = Vec::new();
    for path in &paths {
        for &ji in path {
            let j = &urdf.joints[ji];
            if placed.contains_key(j.child.link.as_str()) {
                continue; // shared with an earlier tip
            }
            let (parent_seg, offset) = match placed.get(j.parent.link.as_str()) {
                Some(p) => *p,
                None => return err(format!("internal: link `{}` not placed", j.parent.link)),
            };
            let origin = offset.compose(&origin_frame(j)?);
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => {
                    placed.insert(j.child.link.as_str(), (parent_seg, origin));
                    continue;
                }
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    JointKind::Revolute
                }
                urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                ref other => {
                    return err(format!(
                        "joint `{}` is {}, which is not supported (only revolute, continuous, prismatic and fixed joints are)",
                        j.name,
                        kind_name(other)
                    ))
                }
            };
            if let Some(m) = &j.mimic {
                return err(format!(
                    "joint `{}` mimics joint `{}`: mimic joints are not supported",
                    j.name, m.joint
                ));
            }
            let (lower, upper) = if j.joint_type == urdf_rs::JointType::Continuous {
                (-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                let (lo, hi) = (j.limit.lower, j.limit.upper);
                if lo == 0.0 && hi == 0.0 {
                    return err(format!(
                        "{} joint `{}` has no limits (give <limit lower=\"..\" upper=\"..\">)",
                        kind_name(&j.joint_type),
                        j.name
                    ));
                }
                if !(lo.is_finite() && hi.is_finite()) || lo > hi {
                    return err(format!(
                        "joint `{}` has invalid limits [{lo}, {hi}]",
                        j.name
                    ));
                }
                (lo, hi)
            };
            let axis = Vector3::from(j.axis.xyz.0);
            if !axis.iter().all(|v| v.is_finite()) {
                return err(format!("joint `{}` has a non-finite axis", j.name));
            }
            let Some(axis) = Unit::try_new(axis, 1e-12) else {
                return err(format!("joint `{}` has a zero axis", j.name));
            };
            let a = align_z_to(&axis);
            let (pre, post) = if a.angle() == 0.0 {
                (origin, FixedTransform::Identity)
            } else {
                let af = Frame::from_parts(a.matrix(), &Vector3::zeros());
                let at = Frame::from_parts(&a.matrix().transpose(), &Vector3::zeros());
                (origin.compose(&af), FixedTransform::General(at))
            };
            let index = joints.len();
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                lower,
                upper,
            });
            let motion = match kind {
                JointKind::Revolute => Motion::Revolute(index),
                JointKind::Prismatic => Motion::Prismatic(index),
            };
            segments.push(Segment::new(
                j.child.link.clone(),
                parent_seg,
                FixedTransform::General(pre),
                0.0,
                0.0,
                motion,
                post,
            ));
            placed.insert(
                j.child.link.as_str(),
                (Some(segments.len() - 1), Frame::IDENTITY),
            );
        }
    }
    let mut ees = Vec::with_capacity(tips.len());
    for tip in tips {
        let (seg, tool) = match placed.get(tip) {
            Some(p) => *p,
            None => return err(format!("internal: tip `{tip}` not placed")),
        };
        let (segment, tool) = match seg {
            Some(s) => (s, tool),
            None => {
                // Only fixed joints between the base and this tip.
                segments.push(Segment::new(
                    (*tip).to_string(),
                    None,
                    FixedTransform::General(tool),
                    0.0,
                    0.0,
                    Motion::Fixed,
                    FixedTransform::Identity,
                ));
                (segments.len() - 1, Frame::IDENTITY)
            }
        };
        ees.push(EndEffectorSpec {
            name: (*tip).to_string(),
            segment,
            tool,
        });
    }
    if joints.is_empty() {
        return err(format!(
            "no revolute, continuous or prismatic joint between base `{base}` and the tips {tips:?}"
        ));
    }
    let name = if urdf.name.is_empty() {
        "urdf".to_string()
    } else {
        urdf.name.clone()
    };
    let robot = Robot::try_new(
        name,
        LengthUnit::Metre,
        joints,
        segments,
        ees,
        Frame::IDENTITY,
    )
    .map_err(|e| Error::Urdf(e.to_string()))?;
    let description = format!("imported from URDF: base `{base}`, tips {tips:?}");
    Ok(robot.with_description(description))
}

fn kind_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}
