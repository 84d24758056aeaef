//! The robot model: joints, segments (one transform each) arranged as a tree, end-effectors.
//!
//! Every segment's transform relative to its parent is
//!
//! ```text
//! T_seg = Pre · Rz(θ₀ + s·q_rev) · Tz(d₀ + s·q_pri) · Post
//! ```
//!
//! where `s` is the segment's joint-variable scale: 1 for an ordinary joint, −1 for a DH row
//! that turns the other way (`flip`), a mimic joint's multiplier for a segment moved by its
//! leader (see [`JointMap`]).
//!
//! which covers standard DH (`Pre = I`, `Post = Tx(a)·Rx(α)`), modified DH
//! (`Pre = Tx(a)·Rx(α)`, `Post = I`) and URDF joints (`Pre = origin·align`, `Post = alignᵀ`,
//! where `align` turns the joint axis into z). Parents are indices that always precede their
//! children, so forward kinematics is one forward pass. The model is immutable once built.

use super::frame::Frame;
use super::joint::{Joint, JointKind};
use super::joint_map::{JointMap, JointRole, Mimic, ModelJoint};
use crate::error::{Error, Result};
use crate::kinematics::sincos::{sin_cos, sin_cos_body};
use serde::{Deserialize, Serialize};

/// Largest magnitude of a revolute joint value, limit or angle offset (rad) the kinematics
/// accept: the sine/cosine reduction is within 2 ulp up to this size (about 16 000 turns).
pub const MAX_ANGLE_RAD: f64 = 1e5;

/// Largest sum of a robot's lengths ([`Robot::reach`], robot length unit) the kinematics
/// accept, and the largest magnitude of a prismatic joint value: every product and sum of the
/// forward kinematics and the Jacobian then stays far from overflow.
pub const MAX_REACH: f64 = 1e12;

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
    /// The joint-variable scale `s` (θ = θ₀ + s·q, or d = d₀ + s·q): 1 unless the joint turns
    /// the other way (−1, DH `flip`) or the segment belongs to a mimic joint (its multiplier).
    scale: f64,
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
            scale: 1.0,
            cs0: (c, s),
        }
    }

    /// The same segment with joint-variable scale `scale` (θ = θ₀ + scale·q, or
    /// d = d₀ + scale·q); `-1.0` makes the joint turn the other way (the DH `flip`).
    pub fn with_scale(mut self, scale: f64) -> Segment {
        self.scale = scale;
        self
    }

    /// The joint-variable scale (see [`Segment::with_scale`]).
    pub fn scale(&self) -> f64 {
        self.scale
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
                // `1.0 · q` is `q` exactly: an ordinary joint keeps its bits.
                let (s, c) = sin_cos_body(self.theta + self.scale * q[j]);
                joint_frame.rot_z_trans_z(c, s, self.d)
            }
            Motion::Prismatic(j) => {
                joint_frame.rot_z_trans_z(self.cs0.0, self.cs0.1, self.d + self.scale * q[j])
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
    /// The joint variables that move it, base first (each once, also when a mimic joint
    /// makes one variable move several of its segments).
    pub joints: Vec<usize>,
    /// The segments on its path that move, base first.
    pub moving: Vec<usize>,
}

/// An immutable robot model. Build it with [`Robot::try_new`] or load it with
/// [`crate::model::load`] (or `load_with` for URDF and MJCF files).
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    name: String,
    unit: LengthUnit,
    description: String,
    joints: Vec<Joint>,
    segments: Vec<Segment>,
    end_effectors: Vec<EndEffector>,
    base: Frame,
    /// `segments_of_joint[j]` = the segments joint variable `j` moves (more than one when a
    /// mimic joint follows it).
    segments_of_joint: Vec<Vec<usize>>,
    /// How the model's joints (mimic followers and locked joints included) get their values
    /// from the joint variables.
    joint_map: JointMap,
    /// A length scale of the robot (sum of |a| and |d| of every segment, in its unit).
    reach: f64,
    /// A reference joint vector (the paper's ideal parameters), if the file gives one.
    ideal_joints: Option<Vec<f64>>,
    /// The closed-form solver (or why there is none), built on first use
    /// ([`Robot::analytic`]); shared by clones, which have the same geometry.
    analytic: crate::analytic::AnalyticCache,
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
    /// Segments must be ordered so that a parent precedes its children; every joint must move
    /// at least one segment (more than one only with a non-unit [`Segment::scale`] mimic map); limits must be finite with `lower ≤ upper`; there must be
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
        let mut joint_names = std::collections::HashSet::with_capacity(joints.len());
        for j in &joints {
            if !(j.lower.is_finite() && j.upper.is_finite()) {
                return bad(format!("joint `{}` has non-finite limits", j.name));
            }
            if j.lower > j.upper {
                return bad(format!(
                    "joint `{}` has lower limit {} above upper limit {}",
                    j.name, j.lower, j.upper
                ));
            }
            let bound = match j.kind {
                JointKind::Revolute => MAX_ANGLE_RAD,
                JointKind::Prismatic => MAX_REACH,
            };
            if j.lower.abs().max(j.upper.abs()) > bound {
                return bad(format!(
                    "joint `{}` has limits [{}, {}] beyond ±{bound:e} {} (the kinematics' bound)",
                    j.name,
                    j.lower,
                    j.upper,
                    match j.kind {
                        JointKind::Revolute => "rad",
                        JointKind::Prismatic => unit.symbol(),
                    }
                ));
            }
            if !joint_names.insert(j.name.as_str()) {
                return bad(format!("duplicate joint name `{}`", j.name));
            }
        }
        if !base.is_finite() {
            return bad("the base transform is not finite".into());
        }
        let mut segments_of_joint = vec![Vec::new(); joints.len()];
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
                && s.scale.is_finite()
                && fixed_is_finite(&s.pre)
                && fixed_is_finite(&s.post))
            {
                return bad(format!("segment `{}` has a non-finite parameter", s.name));
            }
            if s.theta.abs() > MAX_ANGLE_RAD {
                return bad(format!(
                    "segment `{}` has an angle offset {} beyond ±{MAX_ANGLE_RAD:e} rad (the kinematics' bound)",
                    s.name, s.theta
                ));
            }
            if let Some(j) = s.motion.joint() {
                if j >= joints.len() {
                    return bad(format!("segment `{}` refers to missing joint {j}", s.name));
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
                segments_of_joint[j].push(i);
            }
        }
        if let Some(j) = segments_of_joint.iter().position(Vec::is_empty) {
            return bad(format!("joint `{}` moves no segment", joints[j].name));
        }
        let mut ees = Vec::with_capacity(end_effectors.len());
        let mut ee_names = std::collections::HashSet::with_capacity(end_effectors.len());
        for e in &end_effectors {
            if e.segment >= segments.len() {
                return bad(format!(
                    "end-effector `{}` refers to a missing segment",
                    e.name
                ));
            }
            if !ee_names.insert(e.name.as_str()) {
                return bad(format!("duplicate end-effector name `{}`", e.name));
            }
            if !e.tool.is_finite() {
                return bad(format!(
                    "end-effector `{}` has a non-finite tool transform",
                    e.name
                ));
            }
            let mut moving = Vec::new();
            let mut cur = Some(e.segment);
            while let Some(s) = cur {
                if segments[s].motion.joint().is_some() {
                    moving.push(s);
                }
                cur = segments[s].parent;
            }
            moving.reverse();
            let mut path: Vec<usize> = Vec::new();
            for &s in &moving {
                if let Some(j) = segments[s].motion.joint() {
                    if !path.contains(&j) {
                        path.push(j);
                    }
                }
            }
            ees.push(EndEffector {
                name: e.name.clone(),
                segment: e.segment,
                tool: e.tool,
                joints: path,
                moving,
            });
        }
        let reach = segments
            .iter()
            .map(|s| {
                let a = fixed_length(&s.pre) + fixed_length(&s.post);
                let d_range = match s.motion {
                    Motion::Prismatic(j) => {
                        s.scale.abs() * joints[j].lower.abs().max(joints[j].upper.abs())
                    }
                    _ => 0.0,
                };
                a + s.d.abs() + d_range
            })
            .sum::<f64>()
            + ees.iter().map(|e| e.tool.translation().norm()).sum::<f64>();
        let total = reach + base.translation().norm();
        if total.is_nan() || total > MAX_REACH {
            return bad(format!(
                "the lengths sum to {total:e} {}, beyond the kinematics' bound {MAX_REACH:e}",
                unit.symbol()
            ));
        }
        let joint_map = JointMap::identity(&joints);
        Ok(Robot {
            name,
            unit,
            description: String::new(),
            joints,
            segments,
            end_effectors: ees,
            base,
            segments_of_joint,
            joint_map,
            reach: reach.max(f64::MIN_POSITIVE),
            ideal_joints: None,
            analytic: crate::analytic::AnalyticCache::default(),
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

    /// The robot's closed-form IK solver ([`crate::analytic::AnalyticIk`]), or why it has
    /// none. Detected on the first call and kept with the robot (the model is immutable), so
    /// repeated solves pay for the family detection once.
    pub fn analytic(
        &self,
    ) -> std::result::Result<&crate::analytic::AnalyticIk, &crate::analytic::Refusal> {
        self.analytic
            .get_or_init(|| crate::analytic::AnalyticIk::new(self))
            .as_ref()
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
    /// The segments moved by joint variable `j` (one, or more when mimic joints follow it).
    pub fn segments_of_joint(&self, j: usize) -> &[usize] {
        &self.segments_of_joint[j]
    }
    /// How the model's joints (the variables, mimic followers and locked joints) get their
    /// values from the joint variables.
    pub fn joint_map(&self) -> &JointMap {
        &self.joint_map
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
            let bound = match j.kind {
                JointKind::Revolute => MAX_ANGLE_RAD,
                JointKind::Prismatic => MAX_REACH,
            };
            if v.abs() > bound {
                return Err(Error::BeyondBound {
                    index: i,
                    name: j.name.clone(),
                    value: v,
                    bound,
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

/// What an old joint variable becomes when a robot is remapped: `mult · q_new[var] + off`, or
/// a constant.
#[derive(Debug, Clone, Copy)]
enum NewValue {
    /// `keep`: the old variable is the new variable `var` itself (`mult` 1, `off` 0).
    Var {
        var: usize,
        mult: f64,
        off: f64,
        keep: bool,
    },
    Const(f64),
}

impl Robot {
    /// The values of every model joint (mimic followers and locked joints included, in
    /// declaration order) for the joint variables `q`; see [`JointMap::expand`].
    pub fn model_joints(&self, q: &[f64]) -> Vec<f64> {
        self.joint_map.expand(q)
    }

    /// The robot with the mimic relations `mimics`: each follower stops being a joint
    /// variable and moves as `multiplier · leader + offset`, in the FK and the Jacobian.
    ///
    /// The leader's range becomes its own range intersected with the range that keeps every
    /// follower inside the follower's limits, so solutions respect both. Errors name the
    /// joint: an unknown follower or leader, a follower that is itself a leader or already
    /// follows, a leader of another kind, non-finite numbers, or limits no leader value meets.
    pub fn with_mimic(&self, mimics: &[Mimic]) -> Result<Robot> {
        let bad = |m: String| Err(Error::InvalidRobot(format!("robot `{}`: {m}", self.name)));
        let var = |name: &str| self.joints.iter().position(|j| j.name == name);
        let mut new: Vec<Option<NewValue>> = vec![None; self.dof()];
        for (k, m) in mimics.iter().enumerate() {
            let Some(f) = var(&m.follower) else {
                return bad(format!(
                    "mimic joint `{}` is not a joint variable of the robot",
                    m.follower
                ));
            };
            let Some(l) = var(&m.leader) else {
                return bad(format!(
                    "joint `{}` mimics `{}`, which is not a joint variable of the robot",
                    m.follower, m.leader
                ));
            };
            if !(m.multiplier.is_finite() && m.offset.is_finite()) {
                return bad(format!(
                    "mimic joint `{}` has a non-finite multiplier or offset",
                    m.follower
                ));
            }
            if f == l {
                return bad(format!("joint `{}` mimics itself", m.follower));
            }
            if mimics[..k].iter().any(|o| o.follower == m.follower) {
                return bad(format!("joint `{}` mimics two joints", m.follower));
            }
            if mimics.iter().any(|o| o.follower == m.leader) {
                return bad(format!(
                    "joint `{}` mimics `{}`, which itself mimics a joint (chains of mimic joints are not supported)",
                    m.follower, m.leader
                ));
            }
            if self.joints[f].kind != self.joints[l].kind {
                return bad(format!(
                    "joint `{}` ({}) mimics `{}` ({}): a mimic joint must be of its leader's kind",
                    m.follower,
                    self.joints[f].kind.as_str(),
                    m.leader,
                    self.joints[l].kind.as_str()
                ));
            }
            new[f] = Some(NewValue::Var {
                var: l,
                mult: m.multiplier,
                off: m.offset,
                keep: false,
            });
        }
        // Renumber the variables that stay.
        let mut next = 0;
        let mut renumber = vec![usize::MAX; self.dof()];
        for (v, n) in new.iter().enumerate() {
            if n.is_none() {
                renumber[v] = next;
                next += 1;
            }
        }
        let new: Vec<NewValue> = new
            .iter()
            .enumerate()
            .map(|(v, n)| match *n {
                Some(NewValue::Var { var, mult, off, .. }) => NewValue::Var {
                    var: renumber[var],
                    mult,
                    off,
                    keep: false,
                },
                Some(c) => c,
                None => NewValue::Var {
                    var: renumber[v],
                    mult: 1.0,
                    off: 0.0,
                    keep: true,
                },
            })
            .collect();
        self.remap(&new)
    }

    /// The robot with the joints `locks` (name, value) held at those values: they stop being
    /// joint variables (solve with the others), and mimic joints that follow them are held
    /// too. Values are radians or the robot's length unit and must lie inside the joint's
    /// limits; errors name the joint.
    pub fn lock(&self, locks: &[(String, f64)]) -> Result<Robot> {
        let bad = |m: String| Err(Error::InvalidRobot(format!("robot `{}`: {m}", self.name)));
        let mut new: Vec<Option<NewValue>> = vec![None; self.dof()];
        for (k, (name, value)) in locks.iter().enumerate() {
            let Some(v) = self.joints.iter().position(|j| &j.name == name) else {
                let known = self
                    .joint_map
                    .index(name)
                    .map(|i| &self.joint_map.joints()[i]);
                return match known.map(|m| m.role) {
                    Some(JointRole::Mimic { leader, .. }) => bad(format!(
                        "joint `{name}` mimics `{}`: lock `{}` instead",
                        self.joint_map.joints()[leader].joint.name,
                        self.joint_map.joints()[leader].joint.name
                    )),
                    Some(_) => bad(format!("joint `{name}` is already locked")),
                    None => bad(format!(
                        "cannot lock `{name}`: the robot has no such joint (joints: {})",
                        self.joints
                            .iter()
                            .map(|j| j.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )),
                };
            };
            if locks[..k].iter().any(|(o, _)| o == name) {
                return bad(format!("joint `{name}` is locked twice"));
            }
            let j = &self.joints[v];
            if !value.is_finite() {
                return bad(format!(
                    "joint `{name}`: the locked value {value} is not finite"
                ));
            }
            let tol = 1e-12 * (1.0 + j.lower.abs().max(j.upper.abs()));
            if *value < j.lower - tol || *value > j.upper + tol {
                return bad(format!(
                    "joint `{name}`: the locked value {value} is outside its limits [{}, {}]",
                    j.lower, j.upper
                ));
            }
            new[v] = Some(NewValue::Const(value.clamp(j.lower, j.upper)));
        }
        if new.iter().all(Option::is_some) {
            return bad("every joint is locked: nothing is left to solve for".into());
        }
        let mut next = 0;
        let new: Vec<NewValue> = new
            .iter()
            .map(|n| match n {
                Some(c) => *c,
                None => {
                    next += 1;
                    NewValue::Var {
                        var: next - 1,
                        mult: 1.0,
                        off: 0.0,
                        keep: true,
                    }
                }
            })
            .collect();
        self.remap(&new)
    }

    /// The robot whose old joint variable `v` takes the value `new[v]` of the new variables.
    fn remap(&self, new: &[NewValue]) -> Result<Robot> {
        let bad = |m: String| Error::InvalidRobot(format!("robot `{}`: {m}", self.name));
        let n_new = new
            .iter()
            .filter_map(|n| match n {
                NewValue::Var { var, .. } => Some(var + 1),
                NewValue::Const(_) => None,
            })
            .max()
            .unwrap_or(0);
        // The new variables: the old ones mapped with multiplier 1 and offset 0, their limits
        // narrowed to keep every follower inside its own limits.
        let mut joints: Vec<Option<Joint>> = vec![None; n_new];
        for (v, n) in new.iter().enumerate() {
            if let NewValue::Var {
                var, keep: true, ..
            } = *n
            {
                joints[var] = Some(self.joints[v].clone());
            }
        }
        let mut joints: Vec<Joint> = joints
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| bad("internal: a new joint variable has no leader".into()))?;
        for (v, n) in new.iter().enumerate() {
            let NewValue::Var {
                var,
                mult,
                off,
                keep: false,
            } = *n
            else {
                continue;
            };
            let f = &self.joints[v];
            let leader = &mut joints[var];
            if mult == 0.0 {
                if !f.contains(off) {
                    return Err(bad(format!(
                        "mimic joint `{}` is held at {off} by a zero multiplier, outside its limits [{}, {}]",
                        f.name, f.lower, f.upper
                    )));
                }
                continue;
            }
            let (a, b) = ((f.lower - off) / mult, (f.upper - off) / mult);
            let (lo, hi) = (a.min(b), a.max(b));
            let (new_lo, new_hi) = (leader.lower.max(lo), leader.upper.min(hi));
            if new_lo > new_hi || new_lo.is_nan() || new_hi.is_nan() {
                return Err(bad(format!(
                    "mimic joint `{}` = {mult}·`{}` + {off} cannot stay inside its limits [{}, {}] for any value of `{}` in [{}, {}]",
                    f.name, leader.name, f.lower, f.upper, leader.name, leader.lower, leader.upper
                )));
            }
            leader.lower = new_lo;
            leader.upper = new_hi;
        }
        let segments: Vec<Segment> = self
            .segments
            .iter()
            .map(|s| {
                let Some(v) = s.motion.joint() else {
                    return s.clone();
                };
                let revolute = matches!(s.motion, Motion::Revolute(_));
                let (theta, d, motion, scale) = match new[v] {
                    NewValue::Var { var, mult, off, .. } => {
                        let motion = if revolute {
                            Motion::Revolute(var)
                        } else {
                            Motion::Prismatic(var)
                        };
                        // Exact for an ordinary joint: 1·s = s and θ + s·0 = θ.
                        let shift = if off == 0.0 { 0.0 } else { s.scale * off };
                        let (theta, d) = if revolute {
                            (s.theta + shift, s.d)
                        } else {
                            (s.theta, s.d + shift)
                        };
                        (theta, d, motion, s.scale * mult)
                    }
                    NewValue::Const(x) => {
                        let shift = s.scale * x;
                        if revolute {
                            (s.theta + shift, s.d, Motion::Fixed, 1.0)
                        } else {
                            (s.theta, s.d + shift, Motion::Fixed, 1.0)
                        }
                    }
                };
                Segment::new(s.name.clone(), s.parent, s.pre, theta, d, motion, s.post)
                    .with_scale(scale)
            })
            .collect();
        let ees: Vec<EndEffectorSpec> = self
            .end_effectors
            .iter()
            .map(|e| EndEffectorSpec {
                name: e.name.clone(),
                segment: e.segment,
                tool: e.tool,
            })
            .collect();
        let mut robot = Robot::try_new(
            self.name.clone(),
            self.unit,
            joints,
            segments,
            ees,
            self.base,
        )?
        .with_description(self.description.clone());
        // The model's joints: compose each old role with the new values of the variables.
        let model = self.joint_map.joints();
        let var_model = |var: usize| -> usize {
            // The model joint of new variable `var`: the one mapped with multiplier 1, offset 0.
            new.iter()
                .enumerate()
                .find_map(|(v, n)| match *n {
                    NewValue::Var {
                        var: w, keep: true, ..
                    } if w == var => model.iter().position(|m| m.role == JointRole::Variable(v)),
                    _ => None,
                })
                .unwrap_or(usize::MAX)
        };
        let roles: Vec<JointRole> = model
            .iter()
            .map(|m| {
                let through = |v: usize, m1: f64, o1: f64, direct: bool| match new[v] {
                    NewValue::Var {
                        var,
                        mult,
                        off,
                        keep,
                    } => {
                        if direct && keep {
                            JointRole::Variable(var)
                        } else {
                            JointRole::Mimic {
                                leader: var_model(var),
                                multiplier: m1 * mult,
                                offset: if off == 0.0 { o1 } else { m1 * off + o1 },
                            }
                        }
                    }
                    NewValue::Const(x) => JointRole::Locked(m1 * x + o1),
                };
                match m.role {
                    JointRole::Variable(v) => through(v, 1.0, 0.0, true),
                    JointRole::Mimic {
                        leader,
                        multiplier,
                        offset,
                    } => match model[leader].role {
                        JointRole::Variable(v) => through(v, multiplier, offset, false),
                        other => other,
                    },
                    JointRole::Locked(x) => JointRole::Locked(x),
                }
            })
            .collect();
        if roles
            .iter()
            .any(|r| matches!(r, JointRole::Mimic { leader, .. } if *leader == usize::MAX))
        {
            return Err(bad("internal: a mimic joint lost its leader".into()));
        }
        robot.joint_map = JointMap::from_joints(
            model
                .iter()
                .zip(roles)
                .map(|(m, role)| ModelJoint {
                    joint: m.joint.clone(),
                    role,
                })
                .collect(),
        );
        Ok(robot)
    }
}
