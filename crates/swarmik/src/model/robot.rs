//! The robot model: joints, segments (one transform each) arranged as a tree, end-effectors.
//!
//! Every segment's transform relative to its parent is
//!
//! ```text
//! T_seg = Pre · Rz(θ₀ + q_rev) · Tz(d₀ + q_pri) · Post
//! ```
//!
//! which covers standard DH (`Pre = I`, `Post = Tx(a)·Rx(α)`), modified DH
//! (`Pre = Tx(a)·Rx(α)`, `Post = I`) and URDF joints (`Pre = origin·align`, `Post = alignᵀ`,
//! where `align` turns the joint axis into z). Parents are indices that always precede their
//! children, so forward kinematics is one forward pass. The model is immutable once built.

use super::frame::Frame;
use super::joint::{Joint, JointKind};
use crate::error::{Error, Result};
use crate::kinematics::sincos::{sin_cos, sin_cos_body};
use serde::{Deserialize, Serialize};

/// The length unit of a robot: every length in its file and results is in this unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Millimetres.
    #[serde(rename = "mm")]
    Millimetre,
    /// Metres.
    #[serde(rename = "m")]
    Metre,
}

impl LengthUnit {
    /// How many metres one unit is.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Millimetre => 1e-3,
            LengthUnit::Metre => 1.0,
        }
    }

    /// Converts a length in metres into this unit.
    pub fn from_metres(self, metres: f64) -> f64 {
        metres / self.metres()
    }

    /// The symbol, `mm` or `m`.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Millimetre => "mm",
            LengthUnit::Metre => "m",
        }
    }
}

impl std::fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.symbol())
    }
}

/// A constant transform on one side of a segment's joint motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FixedTransform {
    /// No transform.
    Identity,
    /// `Tx(a)·Rx(α)`, stored as `a`, `cos α`, `sin α` (the DH link twist and length).
    TransXRotX {
        /// Link length `a`.
        a: f64,
        /// `cos α`.
        ca: f64,
        /// `sin α`.
        sa: f64,
    },
    /// Any rigid transform.
    General(Frame),
}

impl FixedTransform {
    /// `Tx(a)·Rx(α)` from the DH link length and twist.
    ///
    /// A twist within a few ulp of a multiple of π/2 (the paper's ±π/2 rows) is taken as that
    /// exact quarter turn: `cos α` and `sin α` are then exactly 0 or ±1.
    pub fn dh_link(a: f64, alpha: f64) -> FixedTransform {
        let (sa, ca) = sin_cos_snapped(alpha);
        FixedTransform::TransXRotX { a, ca, sa }
    }

    /// `f · self`.
    #[inline(always)]
    pub fn apply(&self, f: &Frame) -> Frame {
        match self {
            FixedTransform::Identity => *f,
            // An exact quarter turn (the paper robots' twists) is a swap and a negation: the
            // products with the exact 0 and ±1 change no value (only, at most, a zero's sign).
            FixedTransform::TransXRotX { a, ca, sa } if *ca == 0.0 && sa.abs() == 1.0 => {
                f.trans_x_quarter(*a, *sa > 0.0)
            }
            FixedTransform::TransXRotX { a, ca, sa } => f.trans_x_rot_x(*a, *ca, *sa),
            FixedTransform::General(g) => f.compose(g),
        }
    }

    /// As a frame.
    pub fn to_frame(&self) -> Frame {
        self.apply(&Frame::IDENTITY)
    }
}

/// `(sin x, cos x)` for a constant angle of the model. An angle within 4 ulp of a multiple of
/// π/2 is taken as that multiple, so the paper's `±1.5707963267948966` twists give exact 0 and
/// ±1 (instead of cos = 6.1e-17): the frames then meet at exact right angles, as printed.
pub(crate) fn sin_cos_snapped(x: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_PI_2;
    let k = (x / FRAC_PI_2).round();
    if x.is_finite() && (x - k * FRAC_PI_2).abs() <= 4.0 * f64::EPSILON * x.abs().max(1.0) {
        match (k as i64).rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        sin_cos(x)
    }
}

/// Whether every parameter of a fixed transform is finite.
fn fixed_is_finite(t: &FixedTransform) -> bool {
    match t {
        FixedTransform::Identity => true,
        FixedTransform::TransXRotX { a, ca, sa } => {
            a.is_finite() && ca.is_finite() && sa.is_finite()
        }
        FixedTransform::General(g) => g.is_finite(),
    }
}

/// The translation length of a fixed transform (its contribution to [`Robot::reach`]).
fn fixed_length(t: &FixedTransform) -> f64 {
    match t {
        FixedTransform::Identity => 0.0,
        FixedTransform::TransXRotX { a, .. } => a.abs(),
        FixedTransform::General(g) => (g.p[0].powi(2) + g.p[1].powi(2) + g.p[2].powi(2)).sqrt(),
    }
}

/// What moves in a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Nothing: a constant transform.
    Fixed,
    /// Joint `j` adds to θ.
    Revolute(usize),
    /// Joint `j` adds to d.
    Prismatic(usize),
}

impl Motion {
    /// The joint index, if the segment moves.
    pub fn joint(self) -> Option<usize> {
        match self {
            Motion::Fixed => None,
            Motion::Revolute(j) | Motion::Prismatic(j) => Some(j),
        }
    }
}

/// One rigid body transform in the kinematic tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Name (for messages and URDF links).
    pub name: String,
    /// Index of the parent segment; `None` for the robot base.
    pub parent: Option<usize>,
    /// Transform before the joint motion.
    pub pre: FixedTransform,
    /// Constant rotation about z (the DH θ, or the offset added to a revolute joint); private
    /// so that its cached sine and cosine cannot go stale: read it with [`Segment::theta`],
    /// change it with [`Segment::set_theta`].
    theta: f64,
    /// Constant translation along z (the DH d, or the offset added to a prismatic joint).
    pub d: f64,
    /// Which joint, if any, moves this segment.
    pub motion: Motion,
    /// Transform after the joint motion.
    pub post: FixedTransform,
    /// `cos θ`, `sin θ` of the constant θ (used when θ does not vary).
    cs0: (f64, f64),
}

impl Segment {
    /// Builds a segment.
    pub fn new(
        name: impl Into<String>,
        parent: Option<usize>,
        pre: FixedTransform,
        theta: f64,
        d: f64,
        motion: Motion,
        post: FixedTransform,
    ) -> Segment {
        let (s, c) = sin_cos_snapped(theta);
        Segment {
            name: name.into(),
            parent,
            pre,
            theta,
            d,
            motion,
            post,
            cs0: (c, s),
        }
    }

    /// A standard (distal) DH row `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
    pub fn dh_standard(
        name: impl Into<String>,
        parent: Option<usize>,
        a: f64,
        alpha: f64,
        d: f64,
        theta: f64,
        motion: Motion,
    ) -> Segment {
        Segment::new(
            name,
            parent,
            FixedTransform::Identity,
            theta,
            d,
            motion,
            FixedTransform::dh_link(a, alpha),
        )
    }

    /// A modified (Craig, proximal) DH row `Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
    pub fn dh_modified(
        name: impl Into<String>,
        parent: Option<usize>,
        a: f64,
        alpha: f64,
        d: f64,
        theta: f64,
        motion: Motion,
    ) -> Segment {
        Segment::new(
            name,
            parent,
            FixedTransform::dh_link(a, alpha),
            theta,
            d,
            motion,
            FixedTransform::Identity,
        )
    }

    /// The frame in which the joint acts (`parent · Pre`): its z axis is the joint axis.
    #[inline(always)]
    pub fn joint_frame(&self, parent: &Frame) -> Frame {
        self.pre.apply(parent)
    }

    /// `joint_frame · Rz(θ)·Tz(d) · Post` for the joint vector `q`.
    #[inline(always)]
    pub fn after_joint(&self, joint_frame: &Frame, q: &[f64]) -> Frame {
        let f = match self.motion {
            Motion::Fixed => joint_frame.rot_z_trans_z(self.cs0.0, self.cs0.1, self.d),
            Motion::Revolute(j) => {
                // The body, not the dispatching `sin_cos`: `Robot::fk_into` already runs
                // compiled with hardware FMA where the CPU has it.
                let (s, c) = sin_cos_body(self.theta + q[j]);
                joint_frame.rot_z_trans_z(c, s, self.d)
            }
            Motion::Prismatic(j) => {
                joint_frame.rot_z_trans_z(self.cs0.0, self.cs0.1, self.d + q[j])
            }
        };
        self.post.apply(&f)
    }

    /// The constant rotation θ about z (rad).
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// Sets the constant rotation θ about z (rad), with its cached sine and cosine.
    pub fn set_theta(&mut self, theta: f64) {
        let (s, c) = sin_cos_snapped(theta);
        self.theta = theta;
        self.cs0 = (c, s);
    }

    /// `cos θ₀`, `sin θ₀`.
    pub(crate) fn cs0(&self) -> (f64, f64) {
        self.cs0
    }
}

/// A named end-effector: a segment plus a tool transform.
#[derive(Debug, Clone, PartialEq)]
pub struct EndEffector {
    /// Name (`tool` for a serial chain by default; `arm_a`, `arm_b` on the dual arm).
    pub name: String,
    /// The segment it is attached to.
    pub segment: usize,
    /// Tool transform after the segment.
    pub tool: Frame,
    /// The joints that move it, base first.
    pub joints: Vec<usize>,
}

/// An immutable robot model. Build it with [`Robot::try_new`] or load it with
/// [`crate::robots`].
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    unit: LengthUnit,
    description: String,
    joints: Vec<Joint>,
    segments: Vec<Segment>,
    end_effectors: Vec<EndEffector>,
    base: Frame,
    /// `segment_of_joint[j]` = the segment joint `j` moves.
    segment_of_joint: Vec<usize>,
    /// A length scale of the robot (sum of |a| and |d| of every segment, in its unit).
    reach: f64,
    /// A reference joint vector (the paper's ideal parameters), if the file gives one.
    ideal_joints: Option<Vec<f64>>,
}

/// An end-effector as given to [`Robot::try_new`]: name, segment index and tool transform.
#[derive(Debug, Clone)]
pub struct EndEffectorSpec {
    /// Name.
    pub name: String,
    /// Segment index.
    pub segment: usize,
    /// Tool transform.
    pub tool: Frame,
}

impl Robot {
    /// Checks and builds a model.
    ///
    /// Segments must be ordered so that a parent precedes its children; every joint must be
    /// moved by exactly one segment; limits must be finite with `lower ≤ upper`; there must be
    /// at least one joint and one end-effector; names must be unique.
    pub fn try_new(
        name: impl Into<String>,
        unit: LengthUnit,
        joints: Vec<Joint>,
        segments: Vec<Segment>,
        end_effectors: Vec<EndEffectorSpec>,
        base: Frame,
    ) -> Result<Robot> {
        let name = name.into();
        let bad = |m: String| Err(Error::InvalidRobot(format!("robot `{name}`: {m}")));
        if segments.is_empty() || joints.is_empty() {
            return bad("the kinematic chain is empty (no joints)".into());
        }
        if end_effectors.is_empty() {
            return bad("no end-effector".into());
        }
        for (i, j) in joints.iter().enumerate() {
            if !(j.lower.is_finite() && j.upper.is_finite()) {
                return bad(format!("joint `{}` has non-finite limits", j.name));
            }
            if j.lower > j.upper {
                return bad(format!(
                    "joint `{}` has lower limit {} above upper limit {}",
                    j.name, j.lower, j.upper
                ));
            }
            if joints[..i].iter().any(|o| o.name == j.name) {
                return bad(format!("duplicate joint name `{}`", j.name));
            }
        }
        if !base.is_finite() {
            return bad("the base transform is not finite".into());
        }
        let mut segment_of_joint = vec![usize::MAX; joints.len()];
        for (i, s) in segments.iter().enumerate() {
            if let Some(p) = s.parent {
                if p >= i {
                    return bad(format!(
                        "segment `{}` has parent index {p} that does not precede it (a cycle or dangling parent)",
                        s.name
                    ));
                }
            }
            if !(s.theta.is_finite()
                && s.d.is_finite()
                && fixed_is_finite(&s.pre)
                && fixed_is_finite(&s.post))
            {
                return bad(format!("segment `{}` has a non-finite parameter", s.name));
            }
            if let Some(j) = s.motion.joint() {
                if j >= joints.len() {
                    return bad(format!("segment `{}` refers to missing joint {j}", s.name));
                }
                if segment_of_joint[j] != usize::MAX {
                    return bad(format!("joint `{}` moves two segments", joints[j].name));
                }
                let kind_ok = matches!(
                    (s.motion, joints[j].kind),
                    (Motion::Revolute(_), JointKind::Revolute)
                        | (Motion::Prismatic(_), JointKind::Prismatic)
                );
                if !kind_ok {
                    return bad(format!(
                        "segment `{}` and joint `{}` disagree on the joint kind",
                        s.name, joints[j].name
                    ));
                }
                segment_of_joint[j] = i;
            }
        }
        if let Some(j) = segment_of_joint.iter().position(|&s| s == usize::MAX) {
            return bad(format!("joint `{}` moves no segment", joints[j].name));
        }
        let mut ees = Vec::with_capacity(end_effectors.len());
        for (k, e) in end_effectors.iter().enumerate() {
            if e.segment >= segments.len() {
                return bad(format!(
                    "end-effector `{}` refers to a missing segment",
                    e.name
                ));
            }
            if end_effectors[..k].iter().any(|o| o.name == e.name) {
                return bad(format!("duplicate end-effector name `{}`", e.name));
            }
            if !e.tool.is_finite() {
                return bad(format!(
                    "end-effector `{}` has a non-finite tool transform",
                    e.name
                ));
            }
            let mut path = Vec::new();
            let mut cur = Some(e.segment);
            while let Some(s) = cur {
                if let Some(j) = segments[s].motion.joint() {
                    path.push(j);
                }
                cur = segments[s].parent;
            }
            path.reverse();
            ees.push(EndEffector {
                name: e.name.clone(),
                segment: e.segment,
                tool: e.tool,
                joints: path,
            });
        }
        let reach = segments
            .iter()
            .map(|s| {
                let a = fixed_length(&s.pre) + fixed_length(&s.post);
                let d_range = match s.motion {
                    Motion::Prismatic(j) => joints[j].lower.abs().max(joints[j].upper.abs()),
                    _ => 0.0,
                };
                a + s.d.abs() + d_range
            })
            .sum::<f64>()
            + ees.iter().map(|e| e.tool.translation().norm()).sum::<f64>();
        Ok(Robot {
            name,
            unit,
            description: String::new(),
            joints,
            segments,
            end_effectors: ees,
            base,
            segment_of_joint,
            reach: reach.max(f64::MIN_POSITIVE),
            ideal_joints: None,
        })
    }

    /// Sets the free-text description.
    pub fn with_description(mut self, description: impl Into<String>) -> Robot {
        self.description = description.into();
        self
    }

    /// Sets the reference ("ideal") joint vector; the caller has checked it.
    pub fn with_ideal_joints(mut self, q: Vec<f64>) -> Robot {
        self.ideal_joints = Some(q);
        self
    }

    /// The reference ("ideal") joint vector, if any.
    pub fn ideal_joints(&self) -> Option<&[f64]> {
        self.ideal_joints.as_deref()
    }

    /// Robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Free-text description.
    pub fn description(&self) -> &str {
        &self.description
    }
    /// Length unit.
    pub fn unit(&self) -> LengthUnit {
        self.unit
    }
    /// Number of joint variables.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// The joints in flat-vector order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// The segments in evaluation order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
    /// The end-effectors.
    pub fn end_effectors(&self) -> &[EndEffector] {
        &self.end_effectors
    }
    /// The base transform.
    pub fn base(&self) -> &Frame {
        &self.base
    }
    /// The segment moved by joint `j`.
    pub fn segment_of_joint(&self, j: usize) -> usize {
        self.segment_of_joint[j]
    }
    /// A length scale of the robot in its unit: the sum of all link lengths and offsets.
    pub fn reach(&self) -> f64 {
        self.reach
    }
    /// Lower limits.
    pub fn lower(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.lower).collect()
    }
    /// Upper limits.
    pub fn upper(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.upper).collect()
    }
    /// The middle of every joint range.
    pub fn middle(&self) -> Vec<f64> {
        self.joints.iter().map(Joint::middle).collect()
    }
    /// Index of the end-effector with this name.
    pub fn end_effector_index(&self, name: &str) -> Option<usize> {
        self.end_effectors.iter().position(|e| e.name == name)
    }

    /// Checks a joint vector: its length, finiteness and limits.
    pub fn check_joints(&self, q: &[f64]) -> Result<()> {
        self.check_joints_with(q, true)
    }

    /// Checks a joint vector's length and finiteness only: values outside the limits pass
    /// (for FK of arbitrary configurations and start points that are clamped later).
    pub fn check_joints_ignoring_limits(&self, q: &[f64]) -> Result<()> {
        self.check_joints_with(q, false)
    }

    fn check_joints_with(&self, q: &[f64], enforce_limits: bool) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::JointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        for (i, (&v, j)) in q.iter().zip(&self.joints).enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFiniteJoint {
                    index: i,
                    name: j.name.clone(),
                    value: v,
                });
            }
            // A tiny tolerance absorbs degree/radian round-off at the limits.
            let tol = 1e-12 * (1.0 + j.lower.abs().max(j.upper.abs()));
            if enforce_limits && (v < j.lower - tol || v > j.upper + tol) {
                return Err(Error::OutsideLimits {
                    index: i,
                    name: j.name.clone(),
                    value: v,
                    lower: j.lower,
                    upper: j.upper,
                });
            }
        }
        Ok(())
    }

    /// Whether every joint value lies inside its limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof() && q.iter().zip(&self.joints).all(|(&v, j)| j.contains(v))
    }

    /// Clamps a joint vector into the limits in place.
    pub fn clamp_to_limits(&self, q: &mut [f64]) {
        for (v, j) in q.iter_mut().zip(&self.joints) {
            *v = v.clamp(j.lower, j.upper);
        }
    }
}
