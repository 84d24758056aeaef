//! Forward kinematics: single joint vectors, batches for swarms, and the geometric Jacobian.

// Lane loops index several arrays in step, which is what the vectoriser needs to see.
#![allow(clippy::needless_range_loop)]

use super::frame::Frame;
use super::robot::{FixedTransform, Motion, Robot};
use super::sincos::sin_cos_lanes;
use crate::error::Result;
use nalgebra::DMatrix;

impl Robot {
    /// Poses of every end-effector (in [`Robot::end_effectors`] order) for joint vector `q`.
    ///
    /// Checks the length and finiteness of `q`, not the limits (see [`Robot::check_joints`]).
    pub fn fk(&self, q: &[f64]) -> Result<Vec<Frame>> {
        self.check_joints(q, true)?;
        let mut ws = FkWorkspace::new(self);
        let mut out = vec![Frame::IDENTITY; self.end_effectors().len()];
        self.fk_into(q, &mut ws, &mut out);
        Ok(out)
    }

    /// Allocation-free FK into `out` (one frame per end-effector), using `ws` for the
    /// intermediate frames. `q` must have [`Robot::dof`] values (not checked).
    pub fn fk_into(&self, q: &[f64], ws: &mut FkWorkspace, out: &mut [Frame]) {
        let frames = &mut ws.frames;
        for (i, s) in self.segments().iter().enumerate() {
            let parent = match s.parent {
                Some(p) => frames[p],
                None => *self.base(),
            };
            let jf = s.joint_frame(&parent);
            ws.joint_frames[i] = jf;
            frames[i] = s.after_joint(&jf, q);
        }
        for (o, e) in out.iter_mut().zip(self.end_effectors()) {
            *o = with_tool(&frames[e.segment], &e.tool);
        }
    }

    /// The geometric Jacobian of every end-effector, stacked: rows `6k..6k+3` are the linear
    /// velocity of end-effector `k` (robot unit per joint unit), rows `6k+3..6k+6` its angular
    /// velocity (rad per joint unit), both in the base frame. Columns follow the joint order;
    /// joints that do not move an end-effector have zero columns in its rows.
    pub fn jacobian(&self, q: &[f64]) -> Result<DMatrix<f64>> {
        self.check_joints(q, true)?;
        let mut ws = FkWorkspace::new(self);
        let mut poses = vec![Frame::IDENTITY; self.end_effectors().len()];
        let mut jac = DMatrix::zeros(6 * poses.len(), self.dof());
        self.jacobian_into(q, &mut ws, &mut poses, &mut jac);
        Ok(jac)
    }

    /// Allocation-free Jacobian (see [`Robot::jacobian`]); also writes the poses into `poses`.
    /// `jac` must be `6·n_ee × dof`.
    pub fn jacobian_into(
        &self,
        q: &[f64],
        ws: &mut FkWorkspace,
        poses: &mut [Frame],
        jac: &mut DMatrix<f64>,
    ) {
        self.fk_into(q, ws, poses);
        jac.fill(0.0);
        for (k, (e, pose)) in self.end_effectors().iter().zip(poses.iter()).enumerate() {
            let pe = pose.p;
            for &j in &e.joints {
                let s = self.segment_of_joint(j);
                let jf = &ws.joint_frames[s];
                let z = jf.z;
                let r = 6 * k;
                match self.segments()[s].motion {
                    Motion::Revolute(_) => {
                        let d = [pe[0] - jf.p[0], pe[1] - jf.p[1], pe[2] - jf.p[2]];
                        jac[(r, j)] = z[1] * d[2] - z[2] * d[1];
                        jac[(r + 1, j)] = z[2] * d[0] - z[0] * d[2];
                        jac[(r + 2, j)] = z[0] * d[1] - z[1] * d[0];
                        jac[(r + 3, j)] = z[0];
                        jac[(r + 4, j)] = z[1];
                        jac[(r + 5, j)] = z[2];
                    }
                    Motion::Prismatic(_) => {
                        jac[(r, j)] = z[0];
                        jac[(r + 1, j)] = z[1];
                        jac[(r + 2, j)] = z[2];
                    }
                    Motion::Fixed => {}
                }
            }
        }
    }
}

/// `f · tool`, skipping the product when the tool is the identity (the usual case).
#[inline(always)]
fn with_tool(f: &Frame, tool: &Frame) -> Frame {
    if *tool == Frame::IDENTITY {
        *f
    } else {
        f.compose(tool)
    }
}

/// Scratch space for [`Robot::fk_into`] and [`Robot::jacobian_into`]: one frame per segment.
#[derive(Debug, Clone)]
pub struct FkWorkspace {
    frames: Vec<Frame>,
    joint_frames: Vec<Frame>,
}

impl FkWorkspace {
    /// Scratch space sized for `robot`.
    pub fn new(robot: &Robot) -> FkWorkspace {
        FkWorkspace {
            frames: vec![Frame::IDENTITY; robot.segments().len()],
            joint_frames: vec![Frame::IDENTITY; robot.segments().len()],
        }
    }
}

/// Number of joint vectors evaluated together by [`BatchFk`].
pub const LANES: usize = 4;

type L = [f64; LANES];

/// A frame for [`LANES`] joint vectors at once (structure of arrays).
#[derive(Debug, Clone, Copy)]
struct FrameLanes {
    r: [[L; 3]; 3], // r[col][row][lane]
    p: [L; 3],
}

impl FrameLanes {
    fn splat(f: &Frame) -> FrameLanes {
        let s = |v: f64| [v; LANES];
        let c = |v: [f64; 3]| [s(v[0]), s(v[1]), s(v[2])];
        FrameLanes {
            r: [c(f.x), c(f.y), c(f.z)],
            p: c(f.p),
        }
    }

    #[inline(always)]
    fn lane(&self, l: usize) -> Frame {
        let c = |v: &[L; 3]| [v[0][l], v[1][l], v[2][l]];
        Frame {
            x: c(&self.r[0]),
            y: c(&self.r[1]),
            z: c(&self.r[2]),
            p: c(&self.p),
        }
    }

    #[inline(always)]
    fn row(&self, row: usize) -> RowLanes {
        RowLanes {
            x: self.r[0][row],
            y: self.r[1][row],
            z: self.r[2][row],
            p: self.p[row],
        }
    }

    #[inline(always)]
    fn set_row(&mut self, row: usize, v: &RowLanes) {
        self.r[0][row] = v.x;
        self.r[1][row] = v.y;
        self.r[2][row] = v.z;
        self.p[row] = v.p;
    }
}

/// One row `(x, y, z | p)` of a frame for [`LANES`] joint vectors.
///
/// Right-multiplying a frame by a transform acts on each of its three rows separately, so
/// [`BatchFk`] runs the whole chain one row at a time: a row is 8 SSE registers and stays in
/// registers from the base to the tip.
#[derive(Debug, Clone, Copy)]
struct RowLanes {
    x: L,
    y: L,
    z: L,
    p: L,
}

impl RowLanes {
    /// `· Rz(θ)·Tz(d)`; the operations of [`Frame::rot_z_trans_z`] (the `d` part only when
    /// `with_d`: adding `0·z` changes no value).
    #[inline(always)]
    fn rot_z_trans_z(&mut self, c: &L, s: &L, d: &L, with_d: bool) {
        for l in 0..LANES {
            let (x, y) = (self.x[l], self.y[l]);
            self.x[l] = c[l] * x + s[l] * y;
            self.y[l] = c[l] * y - s[l] * x;
        }
        if with_d {
            for l in 0..LANES {
                self.p[l] += d[l] * self.z[l];
            }
        }
    }

    /// `· Tx(a)`.
    #[inline(always)]
    fn trans_x(&mut self, a: f64) {
        for l in 0..LANES {
            self.p[l] += a * self.x[l];
        }
    }

    /// `· Pre` or `· Post` as planned by [`LinkOp`]. Each special case drops only products
    /// with an exact 0 or ±1 and sums with an exact 0, so every non-zero result has the same
    /// bits as the general formulas of [`Frame::trans_x_rot_x`] and [`Frame::compose`].
    #[inline(always)]
    fn apply(&mut self, op: &LinkOp, t: &FixedTransform) {
        match *op {
            LinkOp::Identity => {}
            LinkOp::Tx { a } => self.trans_x(a),
            LinkOp::Quarter { a, neg } => {
                // Rx(±π/2): y' = ±z, z' = ∓y.
                if a != 0.0 {
                    self.trans_x(a);
                }
                let (y, z) = (self.y, self.z);
                if neg {
                    self.y = z.map(|v| -v);
                    self.z = y;
                } else {
                    self.y = z;
                    self.z = y.map(|v| -v);
                }
            }
            LinkOp::General => match *t {
                FixedTransform::Identity => {}
                FixedTransform::TransXRotX { a, ca, sa } => {
                    for l in 0..LANES {
                        let (x, y, z) = (self.x[l], self.y[l], self.z[l]);
                        self.y[l] = ca * y + sa * z;
                        self.z[l] = ca * z - sa * y;
                        self.p[l] += a * x;
                    }
                }
                FixedTransform::General(g) => {
                    for l in 0..LANES {
                        let (x, y, z) = (self.x[l], self.y[l], self.z[l]);
                        self.x[l] = x * g.x[0] + y * g.x[1] + z * g.x[2];
                        self.y[l] = x * g.y[0] + y * g.y[1] + z * g.y[2];
                        self.z[l] = x * g.z[0] + y * g.z[1] + z * g.z[2];
                        self.p[l] += x * g.p[0] + y * g.p[1] + z * g.p[2];
                    }
                }
            },
        }
    }
}

/// How [`BatchFk`] applies one `Pre`/`Post` transform, chosen once per robot.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LinkOp {
    /// Nothing to do (identity, or `Tx(0)·Rx(0)`).
    Identity,
    /// `Tx(a)` (α = 0 exactly: cos α = 1, sin α = 0).
    Tx { a: f64 },
    /// `Tx(a)·Rx(±π/2)` (cos α = 0, sin α = ±1 exactly; `neg` for −π/2).
    Quarter { a: f64, neg: bool },
    /// Anything else: the general formulas.
    General,
}

impl LinkOp {
    fn of(t: &FixedTransform) -> LinkOp {
        match *t {
            FixedTransform::Identity => LinkOp::Identity,
            FixedTransform::TransXRotX { a, ca, sa } if ca == 1.0 && sa == 0.0 => {
                if a == 0.0 {
                    LinkOp::Identity
                } else {
                    LinkOp::Tx { a }
                }
            }
            FixedTransform::TransXRotX { a, ca, sa } if ca == 0.0 && sa.abs() == 1.0 => {
                LinkOp::Quarter { a, neg: sa < 0.0 }
            }
            _ => LinkOp::General,
        }
    }
}

/// Per-segment plan of [`BatchFk`], fixed at construction.
#[derive(Debug, Clone, Copy)]
struct SegmentPlan {
    pre: LinkOp,
    post: LinkOp,
    /// Whether `Tz(d)` is needed (d varies, or is a non-zero constant).
    with_d: bool,
    /// The frame is read later by an end-effector or by a child other than the next segment
    /// (which takes it straight from the running row).
    keep: bool,
}

/// Batch forward kinematics: many joint vectors per call, [`LANES`] at a time in a
/// structure-of-arrays layout the compiler vectorises. Allocation-free after construction.
///
/// Per chunk of [`LANES`] joint vectors it first computes the sine and cosine of every joint
/// angle, then runs the chain one frame row at a time. It performs the floating-point
/// operations of [`Robot::fk_into`] (minus products with exact zeros and ones), so both give
/// the same values.
#[derive(Debug, Clone)]
pub struct BatchFk {
    /// Lane frames of the segments marked `keep`.
    frames: Vec<FrameLanes>,
    plan: Vec<SegmentPlan>,
    /// Per segment: `(sin θ, cos θ, d)` lanes for the current chunk.
    scd: Vec<(L, L, L)>,
    /// Whether end-effector `k` has an identity tool.
    plain_tool: Vec<bool>,
    base: FrameLanes,
    dof: usize,
}

impl BatchFk {
    /// Scratch space for `robot`.
    pub fn new(robot: &Robot) -> BatchFk {
        let base = FrameLanes::splat(robot.base());
        let segs = robot.segments();
        let n = segs.len();
        let mut keep = vec![false; n];
        for (i, s) in segs.iter().enumerate() {
            if let Some(p) = s.parent {
                if p + 1 != i {
                    keep[p] = true;
                }
            }
        }
        for e in robot.end_effectors() {
            keep[e.segment] = true;
        }
        let plan = segs
            .iter()
            .zip(&keep)
            .map(|(s, &keep)| SegmentPlan {
                pre: LinkOp::of(&s.pre),
                post: LinkOp::of(&s.post),
                with_d: matches!(s.motion, Motion::Prismatic(_)) || s.d != 0.0,
                keep,
            })
            .collect();
        let scd = segs
            .iter()
            .map(|s| {
                let (c0, s0) = s.cs0();
                ([s0; LANES], [c0; LANES], [s.d; LANES])
            })
            .collect();
        BatchFk {
            frames: vec![base; n],
            plan,
            scd,
            plain_tool: robot
                .end_effectors()
                .iter()
                .map(|e| e.tool == Frame::IDENTITY)
                .collect(),
            base,
            dof: robot.dof(),
        }
    }

    /// Evaluates `qs.len() / dof` joint vectors stored one after another (particle-major),
    /// writing `n_ee` frames per joint vector into `out` (joint vector `i`'s end-effector `k`
    /// at `out[i·n_ee + k]`). Panics if `out` is too short or `robot` is not the robot this
    /// `BatchFk` was made for (programming errors, not user ones).
    pub fn eval(&mut self, robot: &Robot, qs: &[f64], out: &mut [Frame]) {
        let dof = self.dof;
        assert!(
            robot.dof() == dof && robot.segments().len() == self.frames.len(),
            "BatchFk::eval: a different robot than the one given to BatchFk::new"
        );
        let n = qs.len() / dof;
        let ne = robot.end_effectors().len();
        assert!(out.len() >= n * ne, "BatchFk::eval: output too short");
        let mut start = 0;
        while start < n {
            let m = (n - start).min(LANES);
            self.eval_chunk(robot, &qs[start * dof..(start + m) * dof], m);
            for (k, e) in robot.end_effectors().iter().enumerate() {
                let f = &self.frames[e.segment];
                let o = &mut out[start * ne..(start + m) * ne];
                if self.plain_tool[k] {
                    for l in 0..m {
                        o[l * ne + k] = f.lane(l);
                    }
                } else {
                    for l in 0..m {
                        o[l * ne + k] = f.lane(l).compose(&e.tool);
                    }
                }
            }
            start += m;
        }
    }

    fn eval_chunk(&mut self, robot: &Robot, qs: &[f64], m: usize) {
        let dof = self.dof;
        let segs = robot.segments();
        // Phase 1: sin and cos of every revolute joint angle, d of every prismatic joint.
        // These are independent of each other and of the frames, so they pipeline well.
        for (s, scd) in segs.iter().zip(self.scd.iter_mut()) {
            match s.motion {
                Motion::Fixed => {}
                Motion::Revolute(j) => {
                    let mut q = [0.0; LANES];
                    for (l, ql) in q.iter_mut().enumerate().take(m) {
                        *ql = qs[l * dof + j];
                    }
                    for ql in q.iter_mut() {
                        *ql += s.theta;
                    }
                    (scd.0, scd.1) = sin_cos_lanes(&q);
                }
                Motion::Prismatic(j) => {
                    for (l, dl) in scd.2.iter_mut().enumerate().take(m) {
                        *dl = s.d + qs[l * dof + j];
                    }
                }
            }
        }
        // Phase 2: the chain, parents first, one frame row at a time.
        for row in 0..3 {
            let mut cur = self.base.row(row);
            // The segment whose frame `cur` holds.
            let mut held: Option<usize> = None;
            for (i, s) in segs.iter().enumerate() {
                if s.parent != held {
                    cur = match s.parent {
                        Some(p) => self.frames[p].row(row),
                        None => self.base.row(row),
                    };
                }
                let plan = &self.plan[i];
                let (sn, cs, d) = &self.scd[i];
                cur.apply(&plan.pre, &s.pre);
                cur.rot_z_trans_z(cs, sn, d, plan.with_d);
                cur.apply(&plan.post, &s.post);
                if plan.keep {
                    self.frames[i].set_row(row, &cur);
                }
                held = Some(i);
            }
        }
    }
}
