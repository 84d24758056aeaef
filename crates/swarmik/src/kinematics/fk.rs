//! Forward kinematics: single joint vectors, batches for swarms, and the geometric Jacobian.

use super::frame::Frame;
use super::robot::{FixedTransform, Motion, Robot};
use super::sincos::sin_cos;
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

    /// `self · Rz(θ)·Tz(d)` per lane; the same operations as [`Frame::rot_z_trans_z`].
    #[inline(always)]
    fn rot_z_trans_z(&mut self, c: &L, s: &L, d: &L) {
        for row in 0..3 {
            for l in 0..LANES {
                let x = self.r[0][row][l];
                let y = self.r[1][row][l];
                let z = self.r[2][row][l];
                self.r[0][row][l] = c[l] * x + s[l] * y;
                self.r[1][row][l] = c[l] * y - s[l] * x;
                self.p[row][l] += d[l] * z;
            }
        }
    }

    /// `self · Rz(θ)·Tz(d)` with the same θ and d in every lane.
    #[inline(always)]
    fn rot_z_trans_z_const(&mut self, c: f64, s: f64, d: f64) {
        for row in 0..3 {
            for l in 0..LANES {
                let x = self.r[0][row][l];
                let y = self.r[1][row][l];
                let z = self.r[2][row][l];
                self.r[0][row][l] = c * x + s * y;
                self.r[1][row][l] = c * y - s * x;
                self.p[row][l] += d * z;
            }
        }
    }

    /// `self · t`; the same operations as [`FixedTransform::apply`].
    #[inline(always)]
    fn apply_fixed(&mut self, t: &FixedTransform) {
        match *t {
            FixedTransform::Identity => {}
            FixedTransform::TransXRotX { a, ca, sa } => {
                for row in 0..3 {
                    for l in 0..LANES {
                        let x = self.r[0][row][l];
                        let y = self.r[1][row][l];
                        let z = self.r[2][row][l];
                        self.r[1][row][l] = ca * y + sa * z;
                        self.r[2][row][l] = ca * z - sa * y;
                        self.p[row][l] += a * x;
                    }
                }
            }
            FixedTransform::General(g) => {
                let old = *self;
                let cols = [g.x, g.y, g.z];
                for row in 0..3 {
                    for l in 0..LANES {
                        let x = old.r[0][row][l];
                        let y = old.r[1][row][l];
                        let z = old.r[2][row][l];
                        for (c, v) in cols.iter().enumerate() {
                            self.r[c][row][l] = x * v[0] + y * v[1] + z * v[2];
                        }
                        self.p[row][l] += x * g.p[0] + y * g.p[1] + z * g.p[2];
                    }
                }
            }
        }
    }
}

/// Batch forward kinematics: many joint vectors per call, [`LANES`] at a time in a
/// structure-of-arrays layout the compiler vectorises. Allocation-free after construction.
///
/// It performs exactly the floating-point operations of [`Robot::fk_into`], so both give the
/// same bits.
#[derive(Debug, Clone)]
pub struct BatchFk {
    /// Lane frames of the segments some later segment or an end-effector reads.
    frames: Vec<FrameLanes>,
    /// `keep[i]`: segment `i`'s frame is read by an end-effector or by a child other than
    /// segment `i + 1` (which takes it straight from the running frame).
    keep: Vec<bool>,
    /// Whether end-effector `k` has an identity tool.
    plain_tool: Vec<bool>,
    base: FrameLanes,
    dof: usize,
}

impl BatchFk {
    /// Scratch space for `robot`.
    pub fn new(robot: &Robot) -> BatchFk {
        let base = FrameLanes::splat(robot.base());
        let n = robot.segments().len();
        let mut keep = vec![false; n];
        for (i, s) in robot.segments().iter().enumerate() {
            if let Some(p) = s.parent {
                if p + 1 != i {
                    keep[p] = true;
                }
            }
        }
        for e in robot.end_effectors() {
            keep[e.segment] = true;
        }
        BatchFk {
            frames: vec![base; n],
            keep,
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
        let mut cur = self.base;
        // The segment whose frame `cur` holds.
        let mut held: Option<usize> = None;
        for (i, s) in robot.segments().iter().enumerate() {
            if s.parent != held {
                cur = match s.parent {
                    Some(p) => self.frames[p],
                    None => self.base,
                };
            }
            cur.apply_fixed(&s.pre);
            let (c0, s0) = s.cs0();
            match s.motion {
                Motion::Fixed => cur.rot_z_trans_z_const(c0, s0, s.d),
                Motion::Revolute(j) => {
                    let mut q = [0.0; LANES];
                    for (l, ql) in q.iter_mut().enumerate().take(m) {
                        *ql = qs[l * dof + j];
                    }
                    let mut c = [0.0; LANES];
                    let mut sn = [0.0; LANES];
                    for l in 0..LANES {
                        let (ss, cc) = sin_cos(s.theta + q[l]);
                        c[l] = cc;
                        sn[l] = ss;
                    }
                    cur.rot_z_trans_z(&c, &sn, &[s.d; LANES]);
                }
                Motion::Prismatic(j) => {
                    let mut d = [s.d; LANES];
                    for (l, dl) in d.iter_mut().enumerate().take(m) {
                        *dl += qs[l * dof + j];
                    }
                    cur.rot_z_trans_z(&[c0; LANES], &[s0; LANES], &d);
                }
            }
            cur.apply_fixed(&s.post);
            if self.keep[i] {
                self.frames[i] = cur;
            }
            held = Some(i);
        }
    }
}
