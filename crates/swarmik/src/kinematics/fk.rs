//! Forward kinematics: single joint vectors, batches for swarms, and the geometric Jacobian.

// Lane loops index several arrays in step, which is what the vectoriser needs to see.
#![allow(clippy::needless_range_loop)]

use super::sincos::sin_cos_lanes;
use crate::error::Result;
use crate::model::Frame;
use crate::model::{FixedTransform, Motion, Robot};
use nalgebra::DMatrix;

use crate::simd::{CpuLevel, Kernels};

impl Robot {
    /// Poses of every end-effector (in [`Robot::end_effectors`] order) for joint vector `q`.
    ///
    /// Checks the length, finiteness and kinematic bounds of `q`, not the limits (see
    /// [`Robot::check_joints`]), and refuses a non-finite pose.
    pub fn fk(&self, q: &[f64]) -> Result<Vec<Frame>> {
        self.check_joints_ignoring_limits(q)?;
        let mut ws = FkWorkspace::new(self);
        let mut out = vec![Frame::IDENTITY; self.end_effectors().len()];
        self.fk_into(q, &mut ws, &mut out);
        if let Some((e, _)) = self
            .end_effectors()
            .iter()
            .zip(&out)
            .find(|(_, p)| !p.is_finite())
        {
            return Err(crate::Error::NonFiniteResult(format!(
                "the pose of end-effector `{}`",
                e.name
            )));
        }
        Ok(out)
    }

    /// Allocation-free FK into `out` (one frame per end-effector), using `ws` for the
    /// intermediate frames. `q` must have [`Robot::dof`] values (not checked).
    ///
    /// Compiled with hardware FMA where the CPU has it (the frames' fused multiply-adds in
    /// hardware: the same bits as the software `fma` of a CPU without it, faster).
    pub fn fk_into(&self, q: &[f64], ws: &mut FkWorkspace, out: &mut [Frame]) {
        Kernels::detect().fused(FkCall {
            robot: self,
            q,
            ws,
            out,
        });
    }

    #[inline(always)]
    fn fk_into_body(&self, q: &[f64], ws: &mut FkWorkspace, out: &mut [Frame]) {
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
        self.check_joints_ignoring_limits(q)?;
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
        let rows = jac.nrows();
        // Column-major storage: rows 6k..6k+6 of column j are contiguous.
        let data = jac.as_mut_slice();
        data.fill(0.0);
        for (k, (e, pose)) in self.end_effectors().iter().zip(poses.iter()).enumerate() {
            let pe = pose.p;
            // Each moving segment adds its motion, times its joint-variable scale, to its
            // variable's column (the chain rule through the joint map: a mimic leader's column
            // sums its followers' motions). An ordinary joint's column is written once, and
            // `0 + x` and `1·x` change no value.
            for &s in &e.moving {
                let seg = &self.segments()[s];
                let Some(j) = seg.motion.joint() else {
                    continue;
                };
                let jf = &ws.joint_frames[s];
                let z = jf.z;
                let scale = seg.scale();
                let col = &mut data[j * rows + 6 * k..j * rows + 6 * k + 6];
                let mut add = |i: usize, v: f64| col[i] += scale * v;
                match seg.motion {
                    Motion::Revolute(_) => {
                        let d = [pe[0] - jf.p[0], pe[1] - jf.p[1], pe[2] - jf.p[2]];
                        add(0, z[1] * d[2] - z[2] * d[1]);
                        add(1, z[2] * d[0] - z[0] * d[2]);
                        add(2, z[0] * d[1] - z[1] * d[0]);
                        add(3, z[0]);
                        add(4, z[1]);
                        add(5, z[2]);
                    }
                    Motion::Prismatic(_) => {
                        add(0, z[0]);
                        add(1, z[1]);
                        add(2, z[2]);
                    }
                    Motion::Fixed => {}
                }
            }
        }
    }
}

/// One call of [`Robot::fk_into`]'s body, for `Kernels::fused`.
struct FkCall<'a> {
    robot: &'a Robot,
    q: &'a [f64],
    ws: &'a mut FkWorkspace,
    out: &'a mut [Frame],
}

impl crate::simd::Body for FkCall<'_> {
    type Out = ();
    #[inline(always)]
    fn run(self) {
        self.robot.fk_into_body(self.q, self.ws, self.out);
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

    /// The frame of every segment after the last [`Robot::fk_into`] (or Jacobian), in the
    /// base frame, in [`Robot::segments`] order: the link frames that collision bodies follow.
    pub fn segment_frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame each segment's joint acts in (its z axis is the joint axis) after the last
    /// [`Robot::fk_into`], in [`Robot::segments`] order.
    pub fn joint_frames(&self) -> &[Frame] {
        &self.joint_frames
    }
}

/// Number of joint vectors evaluated together by [`BatchFk`].
pub const LANES: usize = 4;

/// One value for each of [`LANES`] joint vectors.
pub type Lanes = [f64; LANES];
type L = Lanes;

/// A pose for [`LANES`] joint vectors at once (structure of arrays): what [`BatchFk`]
/// computes, and what a batch objective reads without unpacking it into [`Frame`]s.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(align(64))]
pub struct PoseLanes {
    /// `r[c][i]`: row `i` of rotation column `c` (columns: the frame's x, y and z axes), one
    /// value per lane.
    pub r: [[L; 3]; 3],
    /// `p[i]`: row `i` of the position, one value per lane.
    pub p: [L; 3],
}

impl PoseLanes {
    /// `f` in every lane.
    pub fn splat(f: &Frame) -> PoseLanes {
        let s = |v: f64| [v; LANES];
        let c = |v: [f64; 3]| [s(v[0]), s(v[1]), s(v[2])];
        PoseLanes {
            r: [c(f.x), c(f.y), c(f.z)],
            p: c(f.p),
        }
    }

    /// The pose of lane `l` (`l < LANES`).
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Frame {
        let c = |v: &[L; 3]| [v[0][l], v[1][l], v[2][l]];
        Frame {
            x: c(&self.r[0]),
            y: c(&self.r[1]),
            z: c(&self.r[2]),
            p: c(&self.p),
        }
    }

    /// `self · tool` in every lane, with the operations of [`Frame::compose`].
    pub fn compose(&self, tool: &Frame) -> PoseLanes {
        let mut rows = self.rows::<LANES>(0);
        apply(&mut rows, &LinkOp::General(*tool));
        let mut out = *self;
        out.set_rows(0, &rows);
        out
    }

    /// The three rows of lanes `o..o + N`.
    #[inline(always)]
    fn rows<const N: usize>(&self, o: usize) -> [RowLanes<N>; 3] {
        let part = |v: &L| -> [f64; N] { std::array::from_fn(|l| v[o + l]) };
        std::array::from_fn(|row| RowLanes {
            x: part(&self.r[0][row]),
            y: part(&self.r[1][row]),
            z: part(&self.r[2][row]),
            p: part(&self.p[row]),
        })
    }

    /// Stores the three rows of lanes `o..o + N`.
    #[inline(always)]
    fn set_rows<const N: usize>(&mut self, o: usize, rows: &[RowLanes<N>; 3]) {
        for (row, v) in rows.iter().enumerate() {
            for l in 0..N {
                self.r[0][row][o + l] = v.x[l];
                self.r[1][row][o + l] = v.y[l];
                self.r[2][row][o + l] = v.z[l];
                self.p[row][o + l] = v.p[l];
            }
        }
    }
}

/// One row `(x, y, z | p)` of a frame for `N` joint vectors.
///
/// Right-multiplying a frame by a transform acts on each of its three rows separately. The
/// chain of [`BatchFk`] carries the three rows at once, so three independent dependency
/// chains keep the floating-point units busy.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowLanes<const N: usize> {
    x: [f64; N],
    y: [f64; N],
    z: [f64; N],
    p: [f64; N],
}

impl<const N: usize> RowLanes<N> {
    /// `· Rz(θ)·Tz(d)`: the operations of [`Frame::rot_z_trans_z`] (the `d` part only when
    /// `WITH_D`: adding `0·z` changes no value).
    #[inline(always)]
    fn rot_z_trans_z<const WITH_D: bool>(&mut self, j: &JointPart<N>) {
        for l in 0..N {
            let (x, y) = (self.x[l], self.y[l]);
            self.x[l] = j.c[l].mul_add(x, j.s[l] * y);
            self.y[l] = (-j.s[l]).mul_add(x, j.c[l] * y);
        }
        if WITH_D {
            for l in 0..N {
                self.p[l] = j.d[l].mul_add(self.z[l], self.p[l]);
            }
        }
    }

    /// `· Tx(a)`.
    #[inline(always)]
    fn trans_x(&mut self, a: f64) {
        for l in 0..N {
            self.p[l] = a.mul_add(self.x[l], self.p[l]);
        }
    }

    /// `· Rx(π/2)`: y' = z, z' = −y.
    #[inline(always)]
    fn quarter_pos(&mut self) {
        let (y, z) = (self.y, self.z);
        self.y = z;
        self.z = y.map(|v| -v);
    }

    /// `· Rx(−π/2)`: y' = −z, z' = y.
    #[inline(always)]
    fn quarter_neg(&mut self) {
        let (y, z) = (self.y, self.z);
        self.y = z.map(|v| -v);
        self.z = y;
    }

    /// `· Tx(a)·Rx(α)`, the operations of [`Frame::trans_x_rot_x`].
    #[inline(always)]
    fn trans_x_rot_x(&mut self, a: f64, ca: f64, sa: f64) {
        for l in 0..N {
            let (x, y, z) = (self.x[l], self.y[l], self.z[l]);
            self.y[l] = ca.mul_add(y, sa * z);
            self.z[l] = (-sa).mul_add(y, ca * z);
            self.p[l] = a.mul_add(x, self.p[l]);
        }
    }

    /// `· g`, the operations of [`Frame::compose`].
    #[inline(always)]
    fn general(&mut self, g: &Frame) {
        for l in 0..N {
            let (x, y, z) = (self.x[l], self.y[l], self.z[l]);
            self.x[l] = x * g.x[0] + y * g.x[1] + z * g.x[2];
            self.y[l] = x * g.y[0] + y * g.y[1] + z * g.y[2];
            self.z[l] = x * g.z[0] + y * g.z[1] + z * g.z[2];
            self.p[l] += x * g.p[0] + y * g.p[1] + z * g.p[2];
        }
    }
}

/// `· Pre` or `· Post` as planned by [`LinkOp`] on all three rows. Each special case drops
/// only products with an exact 0 or ±1 and sums with an exact 0, so every non-zero result
/// has the same bits as the general formulas of [`Frame::trans_x_rot_x`] and
/// [`Frame::compose`].
#[inline(always)]
fn apply<const N: usize>(rows: &mut [RowLanes<N>; 3], op: &LinkOp) {
    match *op {
        LinkOp::Identity => {}
        LinkOp::Tx { a } => {
            for r in rows.iter_mut() {
                r.trans_x(a);
            }
        }
        LinkOp::RxPos => {
            for r in rows.iter_mut() {
                r.quarter_pos();
            }
        }
        LinkOp::RxNeg => {
            for r in rows.iter_mut() {
                r.quarter_neg();
            }
        }
        LinkOp::TxRxPos { a } => {
            for r in rows.iter_mut() {
                r.trans_x(a);
                r.quarter_pos();
            }
        }
        LinkOp::TxRxNeg { a } => {
            for r in rows.iter_mut() {
                r.trans_x(a);
                r.quarter_neg();
            }
        }
        LinkOp::TxRx { a, ca, sa } => {
            for r in rows.iter_mut() {
                r.trans_x_rot_x(a, ca, sa);
            }
        }
        LinkOp::General(ref g) => {
            for r in rows.iter_mut() {
                r.general(g);
            }
        }
    }
}

/// One segment's joint motion and `Post` on all three rows.
#[inline(always)]
fn joint_and_post<const N: usize>(
    rows: &mut [RowLanes<N>; 3],
    j: &JointPart<N>,
    with_d: bool,
    post: &LinkOp,
) {
    if with_d {
        for r in rows.iter_mut() {
            r.rot_z_trans_z::<true>(j);
        }
    } else {
        for r in rows.iter_mut() {
            r.rot_z_trans_z::<false>(j);
        }
    }
    apply(rows, post);
}

/// How [`BatchFk`] applies one `Pre`/`Post` transform, chosen once per robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LinkOp {
    /// Nothing to do (identity, or `Tx(0)·Rx(0)`).
    Identity,
    /// `Tx(a)` (α = 0 exactly: cos α = 1, sin α = 0).
    Tx { a: f64 },
    /// `Rx(π/2)` (cos α = 0, sin α = 1 exactly, a = 0): a swap and a negation.
    RxPos,
    /// `Rx(−π/2)`.
    RxNeg,
    /// `Tx(a)·Rx(π/2)`.
    TxRxPos { a: f64 },
    /// `Tx(a)·Rx(−π/2)`.
    TxRxNeg { a: f64 },
    /// `Tx(a)·Rx(α)`, any other α.
    TxRx { a: f64, ca: f64, sa: f64 },
    /// A general transform.
    General(Frame),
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
                match (a == 0.0, sa > 0.0) {
                    (true, true) => LinkOp::RxPos,
                    (true, false) => LinkOp::RxNeg,
                    (false, true) => LinkOp::TxRxPos { a },
                    (false, false) => LinkOp::TxRxNeg { a },
                }
            }
            FixedTransform::TransXRotX { a, ca, sa } => LinkOp::TxRx { a, ca, sa },
            FixedTransform::General(g) => LinkOp::General(g),
        }
    }
}

/// Where a segment's chain continues from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum From {
    /// The running row (the parent is the previous segment).
    Running,
    /// The robot base.
    Base,
    /// The stored frame of an earlier segment (a branch point of a tree).
    Stored(usize),
}

/// Per-segment plan of [`BatchFk`], fixed at construction.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    pub(crate) from: From,
    pub(crate) pre: LinkOp,
    /// Whether `Tz(d)` is needed (d varies, or is a non-zero constant).
    pub(crate) with_d: bool,
    pub(crate) post: LinkOp,
    /// The frame is read later by an end-effector or by a child other than the next segment
    /// (which takes it straight from the running row).
    pub(crate) keep: bool,
}

/// `cos θ`, `sin θ` and `d` of one segment for every lane of the current chunk.
#[derive(Debug, Clone, Copy)]
#[repr(align(32))]
pub(crate) struct JointLanes {
    pub(crate) c: L,
    pub(crate) s: L,
    pub(crate) d: L,
}

impl JointLanes {
    /// Lanes `o..o + N`.
    #[inline(always)]
    fn part<const N: usize>(&self, o: usize) -> JointPart<N> {
        let part = |v: &L| -> [f64; N] { std::array::from_fn(|l| v[o + l]) };
        JointPart {
            c: part(&self.c),
            s: part(&self.s),
            d: part(&self.d),
        }
    }
}

/// `cos θ`, `sin θ` and `d` of one segment for `N` lanes.
#[derive(Debug, Clone, Copy)]
struct JointPart<const N: usize> {
    c: [f64; N],
    s: [f64; N],
    d: [f64; N],
}

/// Batch forward kinematics: many joint vectors per call, [`LANES`] at a time in a
/// structure-of-arrays layout the compiler vectorises. Allocation-free after construction.
///
/// Per chunk of [`LANES`] joint vectors it first computes the sine and cosine of every joint
/// angle, then runs the chain one frame row at a time, each segment one straight-line body
/// chosen at construction for its kind of link. It performs the floating-point operations
/// of [`Robot::fk_into`] (minus products with exact zeros and ones), so both give the same
/// values. On x86-64 CPUs with AVX2 (detected at run time) the chunks run in a kernel
/// written with AVX2 intrinsics, which gives the same bits as the portable one
/// ([`BatchKernel`]).
#[derive(Debug, Clone)]
pub struct BatchFk {
    /// Lane frames of the segments marked `keep`.
    pub(crate) frames: Vec<PoseLanes>,
    pub(crate) steps: Vec<Step>,
    /// `(segment, joint, θ₀)` of every revolute segment.
    pub(crate) revolute: Vec<(usize, usize, f64)>,
    /// `(segment, joint, d₀)` of every prismatic segment.
    pub(crate) prismatic: Vec<(usize, usize, f64)>,
    /// Per segment: `(cos θ, sin θ, d)` lanes for the current chunk.
    pub(crate) joints: Vec<JointLanes>,
    /// Per joint: its values in the current chunk.
    pub(crate) qt: Vec<L>,
    /// The sine/cosine constants for the AVX2 kernel.
    #[cfg(target_arch = "x86_64")]
    pub(crate) sin_cos_k: Box<crate::simd::fk::SinCosK<LANES>>,
    /// Per end-effector: its segment and, unless the identity, its tool.
    pub(crate) ees: Vec<(usize, Option<Frame>)>,
    /// Per end-effector: its poses for the current chunk.
    pub(crate) ee_poses: Vec<PoseLanes>,
    pub(crate) base: PoseLanes,
    /// Values per joint vector the kernels read: the robot's variables, or with a joint map
    /// to expand, one per moving segment.
    pub(crate) dof: usize,
    /// The robot's number of joint variables.
    robot_dof: usize,
    /// With flipped or mimic joints: per kernel value, `(variable, scale)`, and the expanded
    /// joint vectors of the current call (`value = scale · q[variable]`, the product the
    /// scalar FK computes, so both give the same bits).
    expand: Option<Expansion>,
    n_segments: usize,
    /// The kernels chosen at construction (or by [`BatchFk::set_kernel`]).
    kernels: Kernels,
    /// The AVX-512 kernel's scratch space: present exactly when `kernels` has AVX-512, and
    /// chunk visits then run that kernel on eight joint vectors at a time.
    #[cfg(target_arch = "x86_64")]
    pub(crate) wide: Option<Box<crate::simd::fk::Wide>>,
}

/// Per kernel value `(variable, scale)`, and the buffer of expanded joint vectors.
type Expansion = (Vec<(usize, f64)>, Vec<f64>);

/// Which implementation of the chunk kernel a [`BatchFk`] runs. Both perform the same
/// IEEE-754 operations in the same order, so they give the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchKernel {
    /// The widest vector instructions this CPU has (detected at run time, capped by the
    /// environment variable `SWARMIK_CPU`, see [`crate::simd`]): AVX-512 for
    /// [`BatchFk::eval_lanes`]'s chunks of more than [`LANES`] joint vectors, which it
    /// evaluates eight at a time, AVX2 for the rest and for [`BatchFk::eval`], else the
    /// portable kernel. The default.
    Auto,
    /// AVX2 where available, never AVX-512.
    Avx2,
    /// The portable kernel: the baseline instructions of the target (SSE2 on x86-64).
    Portable,
}

impl BatchFk {
    /// Scratch space for `robot`, with the kernels of [`BatchKernel::Auto`].
    pub fn new(robot: &Robot) -> BatchFk {
        Self::with_kernels(robot, Kernels::detect())
    }

    /// Scratch space for `robot` running `kernels`.
    pub(crate) fn with_kernels(robot: &Robot, kernels: Kernels) -> BatchFk {
        let base = PoseLanes::splat(robot.base());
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
        let steps = segs
            .iter()
            .enumerate()
            .map(|(i, s)| Step {
                from: match s.parent {
                    Some(p) if i > 0 && p + 1 == i => From::Running,
                    Some(p) => From::Stored(p),
                    None => From::Base,
                },
                pre: LinkOp::of(&s.pre),
                with_d: matches!(s.motion, Motion::Prismatic(_)) || s.d != 0.0,
                post: LinkOp::of(&s.post),
                keep: keep[i],
            })
            .collect();
        let joints = segs
            .iter()
            .map(|s| {
                let (c0, s0) = s.cs0();
                JointLanes {
                    c: [c0; LANES],
                    s: [s0; LANES],
                    d: [s.d; LANES],
                }
            })
            .collect();
        let ees: Vec<(usize, Option<Frame>)> = robot
            .end_effectors()
            .iter()
            .map(|e| (e.segment, (e.tool != Frame::IDENTITY).then_some(e.tool)))
            .collect();
        // Expand the joint vectors only if some segment scales its variable or shares it
        // with another segment (a flipped or mimic joint); otherwise the kernels read the
        // variables in place.
        let needs_expand = segs.iter().any(|s| s.scale() != 1.0)
            || (0..robot.dof()).any(|j| robot.segments_of_joint(j).len() > 1);
        let mut revolute = Vec::new();
        let mut prismatic = Vec::new();
        let mut columns = Vec::new();
        for (i, s) in segs.iter().enumerate() {
            let Some(j) = s.motion.joint() else {
                continue;
            };
            let slot = if needs_expand {
                columns.push((j, s.scale()));
                columns.len() - 1
            } else {
                j
            };
            match s.motion {
                Motion::Revolute(_) => revolute.push((i, slot, s.theta())),
                Motion::Prismatic(_) => prismatic.push((i, slot, s.d)),
                Motion::Fixed => {}
            }
        }
        let dof = if needs_expand {
            columns.len()
        } else {
            robot.dof()
        };
        let expand = needs_expand.then(|| (columns, Vec::new()));
        let mut fk = BatchFk {
            frames: vec![base; n],
            steps,
            revolute,
            prismatic,
            joints,
            qt: vec![[0.0; LANES]; dof],
            #[cfg(target_arch = "x86_64")]
            sin_cos_k: Box::new(crate::simd::fk::constants()),
            ee_poses: vec![base; ees.len()],
            ees,
            base,
            dof,
            robot_dof: robot.dof(),
            expand,
            n_segments: n,
            kernels: Kernels::portable(),
            #[cfg(target_arch = "x86_64")]
            wide: None,
        };
        fk.use_kernels(kernels);
        fk
    }

    /// Chooses the chunk kernel (default [`BatchKernel::Auto`]); the results are the same
    /// bits either way, so this matters only for speed comparisons.
    pub fn set_kernel(&mut self, kernel: BatchKernel) {
        let k = Kernels::detect();
        self.use_kernels(match kernel {
            BatchKernel::Auto => k,
            BatchKernel::Avx2 => k.at_most(CpuLevel::Avx2),
            BatchKernel::Portable => Kernels::portable(),
        });
    }

    /// Runs `kernels` from now on.
    fn use_kernels(&mut self, kernels: Kernels) {
        self.kernels = kernels;
        #[cfg(target_arch = "x86_64")]
        {
            let wide = kernels.avx512().is_some();
            self.wide = wide.then(|| Box::new(crate::simd::fk::Wide::new(self)));
        }
    }

    /// The name of the widest chunk kernel in use: `"avx512"`, `"avx2"` or `"portable"`.
    pub fn kernel_name(&self) -> &'static str {
        self.kernels.level().name()
    }

    /// Evaluates `qs.len() / dof` joint vectors stored one after another (particle-major),
    /// writing `n_ee` frames per joint vector into `out` (joint vector `i`'s end-effector `k`
    /// at `out[i·n_ee + k]`). Panics if `out` is too short or `robot` is not the robot this
    /// `BatchFk` was made for (programming errors, not user ones).
    pub fn eval(&mut self, robot: &Robot, qs: &[f64], out: &mut [Frame]) {
        let ne = self.ees.len();
        let n = qs.len() / self.robot_dof.max(1);
        assert!(out.len() >= n * ne, "BatchFk::eval: output too short");
        self.check_robot(robot);
        let Some((columns, mut buf)) = self.expand.take() else {
            return self.eval_expanded(qs, out);
        };
        expand_into(&columns, self.robot_dof, qs, &mut buf);
        self.eval_expanded(&buf, out);
        self.expand = Some((columns, buf));
    }

    fn eval_expanded(&mut self, qs: &[f64], out: &mut [Frame]) {
        let ne = self.ees.len();
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = self.kernels.avx2() {
            return crate::simd::fk::eval(avx2, self, qs, out);
        }
        self.chunks(qs, &mut Unpack { out, ne }, Self::chunk);
    }

    /// Evaluates `qs.len() / dof` joint vectors (particle-major) [`LANES`] at a time and,
    /// after each chunk, calls `visit(start, m, poses)`: joint vectors `start..start + m`
    /// (`m ≤ LANES`) are done, `poses.get(k)` holds end-effector `k`'s poses in lanes `0..m`
    /// (the other lanes hold unspecified finite values). A batch objective reads the lanes
    /// directly, without unpacking them into [`Frame`]s. Panics if `robot` is not the robot
    /// this `BatchFk` was made for.
    pub fn eval_lanes<F>(&mut self, robot: &Robot, qs: &[f64], mut visit: F)
    where
        F: FnMut(usize, usize, &ChunkPoses<'_>),
    {
        self.run(robot, qs, &mut visit);
    }

    /// [`BatchFk::eval_lanes`] for visitors that take two chunks at once: where the CPU
    /// evaluates eight joint vectors together (AVX-512), `visit(start, m, lo, Some(hi))` gets
    /// joint vectors `start..start + m` (`LANES < m ≤ 2·LANES`) with lanes 0–3 in `lo` and
    /// the rest in `hi`; every other chunk comes as `visit(start, m, poses, None)` with
    /// `m ≤ LANES`, as in [`BatchFk::eval_lanes`].
    pub fn eval_lane_pairs<F>(&mut self, robot: &Robot, qs: &[f64], visit: F)
    where
        F: FnMut(usize, usize, &ChunkPoses<'_>, Option<&ChunkPoses<'_>>),
    {
        self.run(robot, qs, &mut Pairs(visit));
    }

    /// Panics if `robot` is not the robot this `BatchFk` was made for.
    fn check_robot(&self, robot: &Robot) {
        assert!(
            robot.dof() == self.robot_dof && robot.segments().len() == self.n_segments,
            "BatchFk: a different robot than the one given to BatchFk::new"
        );
    }

    /// Checks the robot, then evaluates the chunks with the kernels chosen at construction
    /// (`crate::simd::fk` for AVX2 and AVX-512). All perform the same IEEE-754 operations in
    /// the same order (fused multiply-adds exactly where the portable code calls `mul_add`;
    /// Rust fuses nothing on its own), so they give the same bits; only the register width
    /// and the instruction encoding differ.
    fn run<V: ChunkVisitor>(&mut self, robot: &Robot, qs: &[f64], visit: &mut V) {
        self.check_robot(robot);
        let Some((columns, mut buf)) = self.expand.take() else {
            return self.run_expanded(qs, visit);
        };
        expand_into(&columns, self.robot_dof, qs, &mut buf);
        self.run_expanded(&buf, visit);
        self.expand = Some((columns, buf));
    }

    fn run_expanded<V: ChunkVisitor>(&mut self, qs: &[f64], visit: &mut V) {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx512) = self.kernels.avx512() {
            return crate::simd::fk::chunks_wide(avx512, self, qs, visit);
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = self.kernels.avx2() {
            return crate::simd::fk::chunks(avx2, self, qs, visit);
        }
        self.chunks(qs, visit, Self::chunk);
    }

    /// Every chunk of `qs`: `kernel` (the portable [`BatchFk::chunk`] or the AVX2 one), then
    /// `visit`.
    #[inline(always)]
    pub(crate) fn chunks<V: ChunkVisitor>(
        &mut self,
        qs: &[f64],
        visit: &mut V,
        mut kernel: impl FnMut(&mut BatchFk, &[f64], usize),
    ) {
        let dof = self.dof;
        let n = qs.len() / dof.max(1);
        let mut start = 0;
        while start < n {
            let m = (n - start).min(LANES);
            kernel(self, &qs[start * dof..(start + m) * dof], m);
            let poses = ChunkPoses {
                frames: &self.frames,
                tooled: &self.ee_poses,
                ees: &self.ees,
            };
            visit.visit(start, m, &poses);
            start += m;
        }
    }

    /// Phases 1 and 2, and the tools, for the `m` joint vectors of `chunk`.
    #[inline(always)]
    fn chunk(&mut self, chunk: &[f64], m: usize) {
        transpose(chunk, self.dof, m, &mut self.qt);
        joint_lanes(&self.revolute, &self.prismatic, &self.qt, &mut self.joints);
        chain(&self.steps, &self.joints, &self.base, &mut self.frames);
        self.apply_tools();
    }

    /// The poses of the end-effectors with a tool.
    #[inline(always)]
    pub(crate) fn apply_tools(&mut self) {
        for ((seg, tool), pose) in self.ees.iter().zip(self.ee_poses.iter_mut()) {
            if let Some(t) = tool {
                *pose = self.frames[*seg].compose(t);
            }
        }
    }
}

/// What [`BatchFk`] does with each chunk's poses: a closure of [`BatchFk::eval_lanes`], or
/// the unpacking of [`BatchFk::eval`] (a type of its own so that it is inlined into the
/// chunk loop).
pub(crate) trait ChunkVisitor {
    /// Joint vectors `start..start + m` (`m ≤ LANES`) are done, their poses in `poses`.
    fn visit(&mut self, start: usize, m: usize, poses: &ChunkPoses<'_>);
    /// Joint vectors `start..start + m` (`LANES < m ≤ 2·LANES`), lanes 0–3 in `lo` and the
    /// rest in `hi`: by default two visits.
    #[inline(always)]
    fn visit_pair(&mut self, start: usize, m: usize, lo: &ChunkPoses<'_>, hi: &ChunkPoses<'_>) {
        self.visit(start, LANES, lo);
        self.visit(start + LANES, m - LANES, hi);
    }
}

/// [`BatchFk::eval_lane_pairs`]'s visitor.
struct Pairs<F>(F);

impl<F> ChunkVisitor for Pairs<F>
where
    F: FnMut(usize, usize, &ChunkPoses<'_>, Option<&ChunkPoses<'_>>),
{
    #[inline(always)]
    fn visit(&mut self, start: usize, m: usize, poses: &ChunkPoses<'_>) {
        (self.0)(start, m, poses, None)
    }

    #[inline(always)]
    fn visit_pair(&mut self, start: usize, m: usize, lo: &ChunkPoses<'_>, hi: &ChunkPoses<'_>) {
        (self.0)(start, m, lo, Some(hi))
    }
}

impl<F: FnMut(usize, usize, &ChunkPoses<'_>)> ChunkVisitor for F {
    #[inline(always)]
    fn visit(&mut self, start: usize, m: usize, poses: &ChunkPoses<'_>) {
        self(start, m, poses)
    }
}

/// [`BatchFk::eval`]'s visitor: one [`Frame`] per joint vector and end-effector.
pub(crate) struct Unpack<'a> {
    pub(crate) out: &'a mut [Frame],
    pub(crate) ne: usize,
}

impl ChunkVisitor for Unpack<'_> {
    #[inline(always)]
    fn visit(&mut self, start: usize, m: usize, poses: &ChunkPoses<'_>) {
        let ne = self.ne;
        let o = &mut self.out[start * ne..(start + m) * ne];
        for k in 0..ne {
            let pose = poses.get(k);
            for l in 0..m {
                o[l * ne + k] = pose.lane(l);
            }
        }
    }
}

/// The end-effector poses of one chunk of [`BatchFk::eval_lanes`].
#[derive(Debug, Clone, Copy)]
pub struct ChunkPoses<'a> {
    pub(crate) frames: &'a [PoseLanes],
    pub(crate) tooled: &'a [PoseLanes],
    pub(crate) ees: &'a [(usize, Option<Frame>)],
}

impl ChunkPoses<'_> {
    /// Number of end-effectors.
    pub fn len(&self) -> usize {
        self.ees.len()
    }

    /// Whether the robot has no end-effector (never, for a valid robot).
    pub fn is_empty(&self) -> bool {
        self.ees.is_empty()
    }

    /// End-effector `k`'s poses (tool included). Panics if `k ≥ len()`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> &PoseLanes {
        let (seg, tool) = &self.ees[k];
        match tool {
            None => &self.frames[*seg],
            Some(_) => &self.tooled[k],
        }
    }
}

/// The kernels' values of every joint vector of `qs` (`dof` variables each): per column
/// `(variable, scale)`, `scale · q[variable]`.
fn expand_into(columns: &[(usize, f64)], dof: usize, qs: &[f64], buf: &mut Vec<f64>) {
    let n = qs.len() / dof.max(1);
    buf.clear();
    buf.reserve(n * columns.len());
    for q in qs.chunks_exact(dof.max(1)).take(n) {
        buf.extend(columns.iter().map(|&(j, s)| s * q[j]));
    }
}

/// The chunk's joint values joint-major: `qt[j][l]` is joint `j` of lane `l` (lanes `m..`
/// repeat lane 0, so stay finite).
#[inline(always)]
pub(crate) fn transpose(chunk: &[f64], dof: usize, m: usize, qt: &mut [L]) {
    let row = |l: usize| {
        if l < m {
            &chunk[l * dof..][..dof]
        } else {
            &chunk[..dof]
        }
    };
    let rows = [row(0), row(1), row(2), row(3)];
    for ((((t, &a), &b), &c), &d) in qt
        .iter_mut()
        .zip(rows[0])
        .zip(rows[1])
        .zip(rows[2])
        .zip(rows[3])
    {
        *t = [a, b, c, d];
    }
}

/// Phase 1 of a chunk: `cos θ`, `sin θ` of every revolute joint and `d` of every prismatic
/// joint, from the joint-major values `qt`. These are independent of each other and of the
/// frames, so they pipeline well.
#[inline(always)]
fn joint_lanes(
    revolute: &[(usize, usize, f64)],
    prismatic: &[(usize, usize, f64)],
    qt: &[L],
    joints: &mut [JointLanes],
) {
    let lanes = |j: usize, offset: f64| qt[j].map(|q| q + offset);
    for &(seg, j, theta) in revolute {
        let (s, c) = sin_cos_lanes(&lanes(j, theta));
        let jl = &mut joints[seg];
        jl.s = s;
        jl.c = c;
    }
    for &(seg, j, d) in prismatic {
        joints[seg].d = lanes(j, d);
    }
}

/// Lanes the chain carries at once (with all three rows). All four measured faster overall
/// than two (fewer loads and stores per pose, though some values spill); see
/// `docs/performance.md`.
const CHAIN_LANES: usize = 4;

/// Phase 2 of a chunk: the chain, parents first, [`CHAIN_LANES`] lanes and all three frame
/// rows at a time.
#[inline(always)]
fn chain(steps: &[Step], joints: &[JointLanes], base: &PoseLanes, frames: &mut [PoseLanes]) {
    for h in 0..LANES / CHAIN_LANES {
        let o = h * CHAIN_LANES;
        let mut cur = base.rows::<CHAIN_LANES>(o);
        for ((i, st), jl) in steps.iter().enumerate().zip(joints) {
            match st.from {
                From::Running => {}
                From::Base => cur = base.rows(o),
                From::Stored(p) => cur = frames[p].rows(o),
            }
            apply(&mut cur, &st.pre);
            joint_and_post(&mut cur, &jl.part(o), st.with_d, &st.post);
            if st.keep {
                frames[i].set_rows(o, &cur);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model;

    /// The kernels `kernels` give the bits of the portable path ([`BatchFk::chunk`]) through
    /// [`BatchFk::eval`] and [`BatchFk::eval_lanes`], on every built-in robot and the shipped
    /// URDF arms, for batch sizes that are and are not multiples of [`LANES`] and of eight.
    fn agrees_with_portable(kernels: Kernels) {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/");
        let mut all: Vec<(String, Robot)> = model::builtin_names()
            .into_iter()
            .map(|n| (n.to_string(), model::builtin(n).expect("built-in robot")))
            .collect();
        for (file, tip) in [("ur5.urdf", "tool0"), ("panda7.urdf", "flange")] {
            let robot = crate::model::urdf::from_file(format!("{dir}{file}"), "base_link", &[tip])
                .expect("shipped URDF");
            all.push((file.to_string(), robot));
        }
        let level = kernels.level();
        for (name, robot) in &all {
            let dof = robot.dof();
            let ne = robot.end_effectors().len();
            for n in [1usize, 3, 4, 5, 8, 9, 13, 16] {
                // Angles across several turns, quadrant boundaries and signed zeros.
                let qs: Vec<f64> = (0..n * dof)
                    .map(|i| match i % 7 {
                        0 => -0.0,
                        1 => std::f64::consts::FRAC_PI_2 * (i % 5) as f64,
                        _ => ((i * 7919) % 1000) as f64 / 1000.0 * 40.0 - 20.0,
                    })
                    .collect();
                let bits = |f: &Frame| [f.x, f.y, f.z, f.p].map(|v| v.map(f64::to_bits));
                let mut portable = vec![Frame::IDENTITY; n * ne];
                let mut reference = BatchFk::with_kernels(robot, Kernels::portable());
                let mut unpack = Unpack {
                    out: &mut portable,
                    ne,
                };
                reference.chunks(&qs, &mut unpack, BatchFk::chunk);
                let mut batch = BatchFk::with_kernels(robot, kernels);
                assert_eq!(batch.kernel_name(), level.name());
                let mut fast = vec![Frame::IDENTITY; n * ne];
                batch.eval(robot, &qs, &mut fast);
                let mut lanes = vec![Frame::IDENTITY; n * ne];
                batch.eval_lanes(robot, &qs, |start, m, poses| {
                    for k in 0..ne {
                        for l in 0..m {
                            lanes[(start + l) * ne + k] = poses.get(k).lane(l);
                        }
                    }
                });
                for ((a, b), c) in fast.iter().zip(&lanes).zip(&portable) {
                    assert_eq!(bits(a), bits(c), "{name}, n = {n}, {level}: eval");
                    assert_eq!(bits(b), bits(c), "{name}, n = {n}, {level}: eval_lanes");
                }
            }
        }
    }

    #[test]
    fn portable_kernel_is_the_reference() {
        agrees_with_portable(Kernels::portable());
    }

    #[test]
    #[cfg_attr(not(swarmik_cpu_avx2), ignore = "this CPU has no AVX2 and FMA")]
    fn avx2_kernel_agrees_bit_for_bit() {
        let k = Kernels::exactly(CpuLevel::Avx2).expect("the CPU has AVX2 (build.rs)");
        agrees_with_portable(k);
    }

    #[test]
    #[cfg_attr(not(swarmik_cpu_avx512), ignore = "this CPU has no AVX-512")]
    fn avx512_kernel_agrees_bit_for_bit() {
        let k = Kernels::exactly(CpuLevel::Avx512).expect("the CPU has AVX-512 (build.rs)");
        agrees_with_portable(k);
    }

    /// [`BatchKernel`] picks the process level, at most AVX2, or the portable kernel.
    #[test]
    fn batch_kernel_choices_follow_the_process_level() {
        let robot = model::builtin("articulated6_big").expect("built-in robot");
        let mut batch = BatchFk::new(&robot);
        assert_eq!(batch.kernel_name(), crate::simd::level().name());
        batch.set_kernel(BatchKernel::Avx2);
        assert_eq!(
            batch.kernel_name(),
            crate::simd::level().min(CpuLevel::Avx2).name()
        );
        batch.set_kernel(BatchKernel::Portable);
        assert_eq!(batch.kernel_name(), "portable");
        batch.set_kernel(BatchKernel::Auto);
        assert_eq!(batch.kernel_name(), crate::simd::level().name());
    }
}
