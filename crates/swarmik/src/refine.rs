//! Damped least squares (Levenberg–Marquardt) refinement of a joint vector, and LM with seeded
//! random restarts.
//!
//! [`refine`] polishes one joint vector in place: it minimises the weighted residual
//! `F(q) = ½ Σ_i (s_i e_i(q))²`, where `e` stacks, per end-effector, the position difference
//! `p* − p(q)` (robot unit) and the rotation vector `ω` with `R* = exp([ω]×)·R(q)` (rad), and
//! `s_i` are the row weights (position 1, orientation λ in length per rad, per-axis tolerances
//! and position-only goals rescale or zero rows). Each iteration solves
//!
//! ```text
//! (JᵀSJ + μ·D) δ = JᵀS e          J: geometric Jacobian, S = diag(s²), D = Marquardt scaling
//! ```
//!
//! by an in-place Cholesky factorisation (for robots with more joints than residual rows, such
//! as the dual arm, through the equivalent `rows×rows` system `(J W Jᵀ + μI) y = r`,
//! `δ = W Jᵀ y`, `W = D⁻¹`), projects `q + δ` onto the joint box, and adapts `μ`
//! with Nielsen's gain-ratio rule. On such redundant robots the joint weights also grow for
//! joints driven towards a nearby limit, and steps leaving the box are shortened before the
//! projection. Joints sitting on a limit whose step points outwards are
//! removed from the system (active set) so that the other joints still move. Nothing is
//! allocated per iteration: everything lives in a [`RefineWorkspace`].
//!
//! [`solve_lm`] runs [`refine`] from `q0` (or the middle of the limits), then from uniform
//! random joint vectors drawn from a `ChaCha8Rng` seeded with `seed`, until a run converges or
//! the [`LmBudget`] is spent. See `docs/refinement.md` for the details and the reasoning.
//!
//! ```
//! use swarmik::goal::Goal;
//! use swarmik::refine::{refine, solve_lm, LmBudget, RefineConfig, RefineWorkspace};
//!
//! let robot = swarmik::robots::builtin("articulated6_big")?;
//! let goal = Goal::from_fk(&robot, &[0.3, 0.2, -0.5, 0.4, 0.6, 0.1])?;
//! let cfg = RefineConfig::default().check()?;
//!
//! // Polish one joint vector in place (e.g. a swarm particle).
//! let mut ws = RefineWorkspace::new(&robot);
//! let mut q = vec![0.32, 0.18, -0.52, 0.41, 0.58, 0.12];
//! let out = refine(&robot, &goal, &mut q, &cfg, &mut ws)?;
//! assert!(out.converged && out.position_error[0] < 1e-3);
//!
//! // Or solve from scratch with seeded random restarts.
//! let report = solve_lm(&robot, &goal, None, &cfg, 42, &LmBudget::default())?;
//! assert!(report.converged);
//! # Ok::<(), swarmik::Error>(())
//! ```

// The loops below index several parallel arrays by joint or row; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use crate::goal::{Goal, GoalMode};
use crate::kinematics::{pose_errors, rotation_error_vector, FkWorkspace, Frame, Robot};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// The default position tolerance: 1 µm, converted to the robot's unit.
pub const DEFAULT_POSITION_TOLERANCE_METRES: f64 = 1e-6;

/// Settings of [`refine`]. Check them once with [`RefineConfig::check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefineConfig {
    /// Largest number of LM iterations of one run (each evaluates FK and the Jacobian once).
    pub max_iterations: usize,
    /// Position tolerance per end-effector (robot length unit); `None` = 1 µm in the robot's
    /// unit.
    pub position_tolerance: Option<f64>,
    /// Orientation tolerance per end-effector (rad).
    pub orientation_tolerance: f64,
    /// Weight λ of the orientation rows (robot length unit per rad); `None` = a quarter of the
    /// robot's [`Robot::reach`], a lever arm of the robot's size, so that rotation and
    /// translation errors weigh alike while the search is far from a solution (or, for a robot
    /// without lengths, one robot unit per radian).
    pub orientation_weight: Option<f64>,
    /// Initial damping μ₀ (dimensionless: relative to the Marquardt scaling `D`).
    pub initial_damping: f64,
    /// Smallest damping μ (keeps the rank-deficient systems of e.g. `stanford6` regular).
    pub min_damping: f64,
    /// A run stops ([`RefineStop::DampingLimit`]) when μ grows beyond this.
    pub max_damping: f64,
    /// A run stops ([`RefineStop::Stalled`]) when the cost has not fallen below
    /// `stall_ratio` times its value of `stall_iterations` iterations ago; 0 disables this.
    pub stall_iterations: usize,
    /// See `stall_iterations`; in `(0, 1)`.
    pub stall_ratio: f64,
    /// Extra iterations after the tolerances are met, each kept only if it lowers the cost,
    /// to push the error towards machine precision.
    pub polish_steps: usize,
    /// Redundant robots (more joints than residual rows) only: weight κ of the joint-limit
    /// term of the step's joint weights. A joint that the gradient drives towards its nearer
    /// limit has its weight multiplied by `1 + κ·|∂H/∂q|` with Chan and Dubey's
    /// `H = Σ (u−l)² / (4 (u−q)(q−l))`, so the redundancy is spent on keeping joints off their
    /// limits; 0 disables this.
    pub limit_weight: f64,
    /// Redundant robots only: a step that leaves the joint box is first shortened towards the
    /// box, to no less than this fraction of it, then projected; 1 = plain projection.
    pub min_step_fraction: f64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            max_iterations: 100,
            position_tolerance: None,
            orientation_tolerance: 1e-6,
            orientation_weight: None,
            initial_damping: 0.1,
            min_damping: 1e-10,
            max_damping: 1e10,
            stall_iterations: 5,
            stall_ratio: 0.5,
            polish_steps: 2,
            limit_weight: 0.1,
            min_step_fraction: 0.6,
        }
    }
}

impl RefineConfig {
    /// Checks every value and returns the validated configuration.
    pub fn check(&self) -> Result<ValidRefineConfig> {
        let bad = |m: String| Err(Error::InvalidConfig(format!("refine: {m}")));
        if self.max_iterations == 0 {
            return bad("max_iterations must be at least 1".into());
        }
        if let Some(t) = self.position_tolerance {
            if !(t.is_finite() && t > 0.0) {
                return bad(format!("position_tolerance must be positive, got {t}"));
            }
        }
        let ot = self.orientation_tolerance;
        if !(ot.is_finite() && ot > 0.0) {
            return bad(format!("orientation_tolerance must be positive, got {ot}"));
        }
        if let Some(w) = self.orientation_weight {
            if !(w.is_finite() && w >= 0.0) {
                return bad(format!(
                    "orientation_weight must be finite and ≥ 0, got {w}"
                ));
            }
        }
        let (d0, dmin, dmax) = (self.initial_damping, self.min_damping, self.max_damping);
        if !(dmin.is_finite() && dmin > 0.0 && d0.is_finite() && dmax.is_finite()) {
            return bad(format!(
                "damping values must be finite and min_damping positive, got initial {d0}, min {dmin}, max {dmax}"
            ));
        }
        if !(dmin <= d0 && d0 < dmax) {
            return bad(format!(
                "need min_damping ≤ initial_damping < max_damping, got {dmin}, {d0}, {dmax}"
            ));
        }
        let kw = self.limit_weight;
        if !(kw.is_finite() && kw >= 0.0) {
            return bad(format!("limit_weight must be finite and ≥ 0, got {kw}"));
        }
        let sf = self.min_step_fraction;
        if !(sf > 0.0 && sf <= 1.0) {
            return bad(format!("min_step_fraction must lie in (0, 1], got {sf}"));
        }
        let sr = self.stall_ratio;
        if !(sr > 0.0 && sr < 1.0) {
            return bad(format!("stall_ratio must lie in (0, 1), got {sr}"));
        }
        Ok(ValidRefineConfig(self.clone()))
    }
}

/// A [`RefineConfig`] that passed [`RefineConfig::check`] (the default configuration is
/// valid).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ValidRefineConfig(RefineConfig);

impl ValidRefineConfig {
    /// The checked values.
    pub fn config(&self) -> &RefineConfig {
        &self.0
    }

    /// The position tolerance in `robot`'s unit.
    pub fn position_tolerance(&self, robot: &Robot) -> f64 {
        self.0
            .position_tolerance
            .unwrap_or_else(|| robot.unit().from_metres(DEFAULT_POSITION_TOLERANCE_METRES))
    }

    /// The orientation weight λ in `robot`'s length unit per rad.
    pub fn orientation_weight(&self, robot: &Robot) -> f64 {
        self.0.orientation_weight.unwrap_or_else(|| {
            let r = robot.reach();
            if r.is_finite() && r > f64::MIN_POSITIVE {
                0.25 * r
            } else {
                // No lengths at all (a wrist, a gimbal): only the orientation rows carry
                // information, and one robot unit per radian weighs them as the position rows.
                1.0
            }
        })
    }
}

/// Why a [`refine`] run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RefineStop {
    /// Every end-effector is within its tolerances.
    Converged,
    /// `max_iterations` were used.
    MaxIterations,
    /// The cost stopped falling (a local minimum or a limit-bound valley).
    Stalled,
    /// The damping grew beyond `max_damping`: no step lowers the cost.
    DampingLimit,
    /// The projected step is below the resolution of `f64` (a limit or a stationary point).
    Stationary,
    /// The caller's deadline passed.
    Deadline,
}

/// The result of one [`refine`] run. The errors and `converged` come from an independent FK
/// evaluation at the final joint vector.
#[derive(Debug, Clone, PartialEq)]
pub struct RefineOutcome {
    /// Every end-effector within tolerance and the joint vector inside the limits.
    pub converged: bool,
    /// LM iterations used (trial steps, accepted or not).
    pub iterations: usize,
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad); reported but not judged for position-only
    /// targets.
    pub orientation_error: Vec<f64>,
    /// Per end-effector: whether its own tolerances are met.
    pub target_met: Vec<bool>,
    /// The final weighted cost `F` (robot length unit squared).
    pub cost: f64,
    /// Why the run stopped.
    pub stop: RefineStop,
}

/// Preallocated scratch space for [`refine`], sized for one robot (it also fits any robot with
/// the same numbers of joints, segments and end-effectors and the same limits).
#[derive(Debug, Clone)]
pub struct RefineWorkspace {
    dof: usize,
    segments: usize,
    rows: usize,
    fk: FkWorkspace,
    poses: Vec<Frame>,
    poses_trial: Vec<Frame>,
    jac: DMatrix<f64>,
    jac_trial: DMatrix<f64>,
    js: DMatrix<f64>,
    rs: DVector<f64>,
    err: Vec<f64>,
    err_trial: Vec<f64>,
    scale: Vec<f64>,
    a: Vec<f64>,
    m: Vec<f64>,
    /// Solve the `rows×rows` dual system instead of the `dof×dof` normal equations (more joints
    /// than residual rows, e.g. the dual arm: 12 rows, 17 joints).
    dual: bool,
    /// The dual system `J D⁻¹ Jᵀ + μ I` (row-major, `rows×rows`), its solution and `J δ`.
    bm: Vec<f64>,
    /// `J W Jᵀ` over the joints free at the linearisation point (`free0`), and over the
    /// joints still free in the current active-set round.
    b0: Vec<f64>,
    b1: Vec<f64>,
    free0: Vec<bool>,
    /// The dual step's joint weights `D_j` times the joint-limit factor.
    dw: Vec<f64>,
    y: Vec<f64>,
    jd: Vec<f64>,
    g: Vec<f64>,
    diag: Vec<f64>,
    delta: Vec<f64>,
    q_trial: Vec<f64>,
    free: Vec<bool>,
    /// `moves[j·n_ee + k]`: joint `j` moves end-effector `k`.
    moves: Vec<bool>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl RefineWorkspace {
    /// Scratch space for `robot`.
    pub fn new(robot: &Robot) -> RefineWorkspace {
        let dof = robot.dof();
        let n = robot.end_effectors().len();
        let rows = 6 * n;
        RefineWorkspace {
            dof,
            segments: robot.segments().len(),
            rows,
            fk: FkWorkspace::new(robot),
            poses: vec![Frame::IDENTITY; n],
            poses_trial: vec![Frame::IDENTITY; n],
            jac: DMatrix::zeros(rows, dof),
            jac_trial: DMatrix::zeros(rows, dof),
            js: DMatrix::zeros(rows, dof),
            rs: DVector::zeros(rows),
            err: vec![0.0; rows],
            err_trial: vec![0.0; rows],
            scale: vec![0.0; rows],
            a: vec![0.0; dof * dof],
            m: vec![0.0; dof * dof],
            dual: rows < dof,
            bm: vec![0.0; rows * rows],
            b0: vec![0.0; rows * rows],
            b1: vec![0.0; rows * rows],
            free0: vec![true; dof],
            dw: vec![1.0; dof],
            y: vec![0.0; rows],
            jd: vec![0.0; rows],
            g: vec![0.0; dof],
            diag: vec![0.0; dof],
            delta: vec![0.0; dof],
            q_trial: vec![0.0; dof],
            free: vec![true; dof],
            moves: {
                let mut m = vec![false; dof * n];
                for (k, e) in robot.end_effectors().iter().enumerate() {
                    for &j in &e.joints {
                        m[j * n + k] = true;
                    }
                }
                m
            },
            lower: robot.lower(),
            upper: robot.upper(),
        }
    }

    fn fits(&self, robot: &Robot) -> bool {
        self.dof == robot.dof()
            && self.segments == robot.segments().len()
            && self.rows == 6 * robot.end_effectors().len()
            && robot
                .joints()
                .iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(j, (lo, hi))| j.lower == *lo && j.upper == *hi)
            && {
                let ne = robot.end_effectors().len();
                robot.end_effectors().iter().enumerate().all(|(k, e)| {
                    e.joints.iter().all(|&j| self.moves[j * ne + k])
                        && (0..self.dof).filter(|&j| self.moves[j * ne + k]).count()
                            == e.joints.len()
                })
            }
    }
}

/// Tolerances of one problem, resolved against the robot.
#[derive(Debug, Clone, Copy)]
struct Tol {
    pos: f64,
    ori: f64,
}

/// Whether the raw residual `e` (6 rows per end-effector) meets every target's tolerances.
fn within(goal: &Goal, e: &[f64], tol: Tol) -> bool {
    goal.targets.iter().enumerate().all(|(k, t)| {
        let r = &e[6 * k..6 * k + 6];
        let full = t.mode == GoalMode::FullPose;
        match &t.axis_tolerance {
            Some(at) => {
                (0..3).all(|i| r[i].abs() <= at[i])
                    && (!full || (3..6).all(|i| r[i].abs() <= at[i]))
            }
            None => {
                let ep = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                let eo = (r[3] * r[3] + r[4] * r[4] + r[5] * r[5]).sqrt();
                ep <= tol.pos && (!full || eo <= tol.ori)
            }
        }
    })
}

/// Row weights `s_i` (see the module documentation).
fn fill_scale(goal: &Goal, tol: Tol, lambda: f64, scale: &mut [f64]) {
    for (k, t) in goal.targets.iter().enumerate() {
        let s = &mut scale[6 * k..6 * k + 6];
        for i in 0..3 {
            s[i] = 1.0;
            s[3 + i] = if t.mode == GoalMode::FullPose {
                lambda
            } else {
                0.0
            };
        }
        if let Some(at) = &t.axis_tolerance {
            for i in 0..3 {
                s[i] *= tol.pos / at[i];
                s[3 + i] *= tol.ori / at[3 + i];
            }
        }
    }
}

/// FK, Jacobian and raw residual at `q`; returns the weighted cost.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    robot: &Robot,
    goal: &Goal,
    q: &[f64],
    fk: &mut FkWorkspace,
    poses: &mut [Frame],
    jac: &mut DMatrix<f64>,
    err: &mut [f64],
    scale: &[f64],
) -> f64 {
    robot.jacobian_into(q, fk, poses, jac);
    let mut cost = 0.0;
    for (k, (t, pose)) in goal.targets.iter().zip(poses.iter()).enumerate() {
        let e = &mut err[6 * k..6 * k + 6];
        for i in 0..3 {
            e[i] = t.pose.p[i] - pose.p[i];
        }
        if t.mode == GoalMode::FullPose {
            let w = rotation_error_vector(pose, &t.pose);
            e[3..6].copy_from_slice(&w);
        } else {
            e[3..6].fill(0.0);
        }
        for i in 0..6 {
            let r = scale[6 * k + i] * e[i];
            cost += r * r;
        }
    }
    0.5 * cost
}

/// Dot product with four independent accumulators (the short sums here are latency-bound).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// In-place Cholesky factorisation of the symmetric row-major `n×n` matrix `m`
/// (right-looking: each column is eliminated by contiguous row updates). On return the lower
/// triangle holds `L` (and the upper triangle `Lᵀ`); returns false if `m` is not numerically
/// positive definite.
fn cholesky_in_place(m: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let (head, tail) = m.split_at_mut((j + 1) * n);
        let row_j = &mut head[j * n..];
        let d = row_j[j];
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        let inv = 1.0 / d;
        row_j[j] = d;
        // Column j of L (the updated lower triangle, scaled), copied into row j (upper
        // triangle) for contiguous access.
        for (v, row_i) in row_j[j + 1..n].iter_mut().zip(tail.chunks_exact(n)) {
            *v = row_i[j] * inv;
        }
        let row_j = &row_j[..n];
        for (r, row_i) in tail.chunks_exact_mut(n).enumerate() {
            let i = j + 1 + r;
            let lij = row_j[i];
            row_i[j] = lij;
            if lij != 0.0 {
                for (x, l) in row_i[j + 1..=i].iter_mut().zip(&row_j[j + 1..=i]) {
                    *x -= lij * l;
                }
            }
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (`b` becomes `x`), `l` as left by [`cholesky_in_place`].
fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for (i, row) in l.chunks_exact(n).enumerate() {
        let s = b[i] - dot(&row[..i], &b[..i]);
        b[i] = s / row[i];
    }
    for i in (0..n).rev() {
        let row = &l[i * n..(i + 1) * n];
        let s = b[i] - dot(&row[i + 1..], &b[i + 1..]);
        b[i] = s / row[i];
    }
}

/// Solves `M x = b` in place for the symmetric positive definite row-major `n×n` matrix `m`
/// (only its lower triangle is read; it is overwritten by the factor); false if `m` is not
/// numerically positive definite. Sizes 6 and 12 (one or two end-effectors) use fixed-size
/// code the compiler unrolls.
fn spd_solve(m: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    match n {
        6 => spd_solve_fixed::<6, 36>(m, b),
        12 => spd_solve_fixed::<12, 144>(m, b),
        _ => {
            if !cholesky_in_place(m, n) {
                return false;
            }
            cholesky_solve(m, n, b);
            true
        }
    }
}

/// [`spd_solve`] for `N×N` (`NN = N·N`; left-looking Cholesky, then the two triangular
/// solves).
fn spd_solve_fixed<const N: usize, const NN: usize>(m: &mut [f64], b: &mut [f64]) -> bool {
    let (Some(a), Some(b)) = (
        m.get_mut(..NN)
            .and_then(|r| <&mut [f64; NN]>::try_from(r).ok()),
        b.get_mut(..N)
            .and_then(|r| <&mut [f64; N]>::try_from(r).ok()),
    ) else {
        return false;
    };
    if N * N != NN {
        return false;
    }
    for j in 0..N {
        let mut d = a[j * N + j];
        for k in 0..j {
            d -= a[j * N + k] * a[j * N + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * N + j] = d;
        let inv = 1.0 / d;
        for i in j + 1..N {
            let mut v = a[i * N + j];
            for k in 0..j {
                v -= a[i * N + k] * a[j * N + k];
            }
            a[i * N + j] = v * inv;
        }
    }
    for i in 0..N {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * N + k] * b[k];
        }
        b[i] = v / a[i * N + i];
    }
    for i in (0..N).rev() {
        let mut v = b[i];
        for k in i + 1..N {
            v -= a[k * N + i] * b[k];
        }
        b[i] = v / a[i * N + i];
    }
    true
}

/// Normal equations `A = JᵀSJ`, `g = JᵀS e` (`A` row-major, symmetric).
fn normal_equations(ws: &mut RefineWorkspace) {
    let rows = ws.rows;
    for (o, c) in ws
        .js
        .as_mut_slice()
        .chunks_exact_mut(rows)
        .zip(ws.jac.as_slice().chunks_exact(rows))
    {
        for ((o, v), s) in o.iter_mut().zip(c).zip(&ws.scale) {
            *o = v * s;
        }
    }
    for ((r, e), s) in ws.rs.iter_mut().zip(&ws.err).zip(&ws.scale) {
        *r = e * s;
    }
    let n = ws.dof;
    let ne = rows / 6;
    let js = ws.js.as_slice();
    let rs = ws.rs.as_slice();
    // Only the rows of end-effectors that both joints move can be non-zero (trees such as
    // the dual arm have zero blocks).
    let moves = &ws.moves;
    for c in 0..n {
        let col_c = &js[c * rows..(c + 1) * rows];
        let mut gc = 0.0;
        for k in 0..ne {
            if moves[c * ne + k] {
                gc += dot(&col_c[6 * k..6 * k + 6], &rs[6 * k..6 * k + 6]);
            }
        }
        ws.g[c] = gc;
        if ws.dual {
            // The dual solve needs only the diagonal (for the Marquardt scaling).
            ws.a[c * n + c] = dot(col_c, col_c);
            continue;
        }
        for d in 0..=c {
            let col_d = &js[d * rows..(d + 1) * rows];
            let mut v = 0.0;
            for k in 0..ne {
                if moves[c * ne + k] && moves[d * ne + k] {
                    v += dot(&col_c[6 * k..6 * k + 6], &col_d[6 * k..6 * k + 6]);
                }
            }
            ws.a[c * n + d] = v;
            ws.a[d * n + c] = v;
        }
    }
}

/// Solves the damped, active-set-reduced system for `ws.delta`; false if not solvable.
fn damped_step(ws: &mut RefineWorkspace, q: &[f64], mu: f64) -> bool {
    if ws.dual {
        return damped_step_dual(ws, q, mu);
    }
    let n = ws.dof;
    // Joints on a bound that the gradient pushes outwards start fixed (saves re-solves).
    for j in 0..n {
        ws.free[j] =
            !((q[j] <= ws.lower[j] && ws.g[j] < 0.0) || (q[j] >= ws.upper[j] && ws.g[j] > 0.0));
    }
    // At most n rounds: each round fixes at least one more joint or ends.
    for _ in 0..=n {
        ws.m.copy_from_slice(&ws.a);
        for j in 0..n {
            ws.m[j * n + j] += mu * ws.diag[j];
            ws.delta[j] = ws.g[j];
        }
        for j in 0..n {
            if !ws.free[j] {
                for k in 0..n {
                    ws.m[j * n + k] = 0.0;
                    ws.m[k * n + j] = 0.0;
                }
                ws.m[j * n + j] = 1.0;
                ws.delta[j] = 0.0;
            }
        }
        if !cholesky_in_place(&mut ws.m, n) {
            return false;
        }
        cholesky_solve(&ws.m, n, &mut ws.delta);
        let mut changed = false;
        for j in 0..n {
            if ws.free[j]
                && ((q[j] <= ws.lower[j] && ws.delta[j] < 0.0)
                    || (q[j] >= ws.upper[j] && ws.delta[j] > 0.0))
            {
                ws.free[j] = false;
                changed = true;
            }
        }
        if !changed {
            return ws.delta.iter().all(|v| v.is_finite());
        }
    }
    false
}

/// Adds (`sign` = 1) or removes (`sign` = −1) joint `j`'s term `J_j J_jᵀ / D_j` to or from
/// the lower block triangle of the dual matrix `b` (all that the factorisation reads); the
/// blocks of end-effectors that joint `j` does not move are untouched.
fn dual_term(ws: &RefineWorkspace, b: &mut [f64], j: usize, sign: f64) {
    let m = ws.rows;
    let ne = m / 6;
    let w = sign / ws.dw[j];
    let col = &ws.js.as_slice()[j * m..(j + 1) * m];
    for k1 in 0..ne {
        if !ws.moves[j * ne + k1] {
            continue;
        }
        for k2 in 0..=k1 {
            if !ws.moves[j * ne + k2] {
                continue;
            }
            let (Ok(ca), Ok(cb)) = (
                <&[f64; 6]>::try_from(&col[6 * k1..6 * k1 + 6]),
                <&[f64; 6]>::try_from(&col[6 * k2..6 * k2 + 6]),
            ) else {
                continue;
            };
            for (a, &va) in ca.iter().enumerate() {
                let va = w * va;
                let start = (6 * k1 + a) * m + 6 * k2;
                if let Some(row) = b
                    .get_mut(start..start + 6)
                    .and_then(|r| <&mut [f64; 6]>::try_from(r).ok())
                {
                    for l in 0..6 {
                        row[l] += va * cb[l];
                    }
                }
            }
        }
    }
}

/// Prepares the dual step at a new linearisation point: the joints that start fixed (on a
/// bound, gradient pointing outwards) and `J W Jᵀ` over the others, kept while steps from
/// this point are tried with different damping.
fn dual_prepare(ws: &mut RefineWorkspace, q: &[f64]) {
    let mut b0 = std::mem::take(&mut ws.b0);
    b0.fill(0.0);
    for j in 0..ws.dof {
        let fixed =
            (q[j] <= ws.lower[j] && ws.g[j] < 0.0) || (q[j] >= ws.upper[j] && ws.g[j] > 0.0);
        ws.free0[j] = !fixed;
        if !fixed {
            dual_term(ws, &mut b0, j, 1.0);
        }
    }
    ws.b0 = b0;
}

/// [`damped_step`] through the dual system: with `W = D⁻¹` restricted to the free joints,
/// `(JᵀJ + μD) δ = Jᵀr` has the solution `δ = W Jᵀ y` with `(J W Jᵀ + μI) y = r` (the same
/// step, from a `rows×rows` instead of a `dof×dof` factorisation). Needs [`dual_prepare`].
fn damped_step_dual(ws: &mut RefineWorkspace, q: &[f64], mu: f64) -> bool {
    let n = ws.dof;
    let m = ws.rows;
    let ne = m / 6;
    ws.free.copy_from_slice(&ws.free0);
    let mut b1 = std::mem::take(&mut ws.b1);
    b1.copy_from_slice(&ws.b0);
    let mut ok = false;
    for _ in 0..=n {
        ws.bm.copy_from_slice(&b1);
        for i in 0..m {
            ws.bm[i * m + i] += mu;
        }
        ws.y.copy_from_slice(ws.rs.as_slice());
        if !spd_solve(&mut ws.bm, m, &mut ws.y) {
            break;
        }
        let js = ws.js.as_slice();
        let mut changed = false;
        for j in 0..n {
            if !ws.free[j] {
                ws.delta[j] = 0.0;
                continue;
            }
            let col = &js[j * m..(j + 1) * m];
            let mut v = 0.0;
            for k in 0..ne {
                if ws.moves[j * ne + k] {
                    v += dot(&col[6 * k..6 * k + 6], &ws.y[6 * k..6 * k + 6]);
                }
            }
            let d = v / ws.dw[j];
            ws.delta[j] = d;
            if (q[j] <= ws.lower[j] && d < 0.0) || (q[j] >= ws.upper[j] && d > 0.0) {
                ws.free[j] = false;
                changed = true;
            }
        }
        if !changed {
            ok = ws.delta.iter().all(|v| v.is_finite());
            break;
        }
        // Remove the newly fixed joints from the system and solve again.
        for j in 0..n {
            if ws.free0[j] && !ws.free[j] && ws.delta[j] != 0.0 {
                dual_term(ws, &mut b1, j, -1.0);
                ws.delta[j] = 0.0;
            }
        }
    }
    ws.b1 = b1;
    ok
}

/// The decrease `δᵀg − ½ δᵀAδ` predicted by the linear model for the step `ws.delta`.
fn predicted_decrease(ws: &mut RefineWorkspace) -> f64 {
    let n = ws.dof;
    if !ws.dual {
        let mut pred = 0.0;
        for j in 0..n {
            let mut ad = 0.0;
            for k in 0..n {
                ad += ws.a[j * n + k] * ws.delta[k];
            }
            pred += ws.delta[j] * (ws.g[j] - 0.5 * ad);
        }
        return pred;
    }
    // With A = JᵀJ and g = Jᵀr: δᵀg − ½ δᵀAδ = (Jδ)·r − ½ |Jδ|².
    let m = ws.rows;
    let ne = m / 6;
    let js = ws.js.as_slice();
    ws.jd.fill(0.0);
    for j in 0..n {
        let d = ws.delta[j];
        if d == 0.0 {
            continue;
        }
        let col = &js[j * m..(j + 1) * m];
        for k in 0..ne {
            if ws.moves[j * ne + k] {
                for (x, c) in ws.jd[6 * k..6 * k + 6]
                    .iter_mut()
                    .zip(&col[6 * k..6 * k + 6])
                {
                    *x += d * c;
                }
            }
        }
    }
    dot(&ws.jd, ws.rs.as_slice()) - 0.5 * dot(&ws.jd, &ws.jd)
}

/// Everything the damped steps from `q` share: the normal equations (or, for the dual solve,
/// the gradient and the diagonal), the Marquardt scaling (the running maximum of the diagonal,
/// floored) and, for the dual solve, the joint weights (the scaling times the joint-limit
/// factor of weight `kappa`, see [`RefineConfig::limit_weight`]) and the dual system.
fn linearise(ws: &mut RefineWorkspace, q: &[f64], kappa: f64) {
    let n = ws.dof;
    normal_equations(ws);
    let amax = (0..n).map(|j| ws.a[j * n + j]).fold(0.0, f64::max);
    let floor = (amax * 1e-12).max(f64::MIN_POSITIVE);
    for j in 0..n {
        ws.diag[j] = ws.diag[j].max(ws.a[j * n + j]).max(floor);
    }
    if ws.dual {
        for j in 0..n {
            let (l, u) = (ws.lower[j], ws.upper[j]);
            let mid = 0.5 * (l + u);
            let toward = (ws.g[j] > 0.0 && q[j] > mid) || (ws.g[j] < 0.0 && q[j] < mid);
            let r = u - l;
            let f = if toward && kappa > 0.0 && r > 0.0 && r.is_finite() {
                let (a, b) = ((u - q[j]).max(1e-9 * r), (q[j] - l).max(1e-9 * r));
                let h = r * r * (2.0 * q[j] - u - l).abs() / (4.0 * a * a * b * b);
                (1.0 + kappa * h).min(1e8)
            } else {
                1.0
            };
            ws.dw[j] = ws.diag[j] * f;
        }
        dual_prepare(ws, q);
    }
}

/// Refines `q` in place towards `goal` by damped least squares (Levenberg–Marquardt), keeping
/// it inside the joint limits. `q` is first clamped into the limits.
///
/// Errors: a goal that fails [`Goal::check`], a joint vector of the wrong length or with
/// non-finite values, or a workspace built for another robot. Not converging is not an error:
/// see [`RefineOutcome::converged`].
pub fn refine(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    cfg: &ValidRefineConfig,
    ws: &mut RefineWorkspace,
) -> Result<RefineOutcome> {
    goal.check(robot)?;
    refine_checked(robot, goal, q, cfg, ws, None)
}

/// [`refine`] for a goal that has passed [`Goal::check`], stopping at `deadline` if given.
pub(crate) fn refine_checked(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    cfg: &ValidRefineConfig,
    ws: &mut RefineWorkspace,
    deadline: Option<Instant>,
) -> Result<RefineOutcome> {
    robot.check_joints(q, true)?;
    if !ws.fits(robot) {
        return Err(Error::InvalidConfig(format!(
            "refine: the workspace was built for another robot than `{}`",
            robot.name()
        )));
    }
    let c = cfg.config();
    let tol = Tol {
        pos: cfg.position_tolerance(robot),
        ori: c.orientation_tolerance,
    };
    fill_scale(goal, tol, cfg.orientation_weight(robot), &mut ws.scale);
    robot.clamp_to_limits(q);
    let n = ws.dof;

    let mut cost = evaluate(
        robot,
        goal,
        q,
        &mut ws.fk,
        &mut ws.poses,
        &mut ws.jac,
        &mut ws.err,
        &ws.scale,
    );
    let mut converged = within(goal, &ws.err, tol);
    let mut polish_left = c.polish_steps;
    let mut stop = RefineStop::MaxIterations;
    let mut mu = c.initial_damping;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut stall_ref = cost;
    let mut stall_count = 0;
    ws.diag.fill(0.0);
    let mut need_normal = true;

    while iterations < c.max_iterations {
        if converged {
            if polish_left == 0 {
                stop = RefineStop::Converged;
                break;
            }
            polish_left -= 1;
        }
        if let Some(d) = deadline {
            if iterations % 4 == 0 && Instant::now() >= d {
                stop = RefineStop::Deadline;
                break;
            }
        }
        if need_normal {
            linearise(ws, q, c.limit_weight);
            need_normal = false;
        }
        iterations += 1;
        // Polish steps are (nearly) undamped Gauss–Newton steps, kept only if they help.
        let step_mu = if converged { c.min_damping } else { mu };
        let ok = damped_step(ws, q, step_mu);
        let mut accepted = false;
        if ok {
            let mut moved = false;
            let trunc = c.min_step_fraction;
            if ws.dual && trunc < 1.0 {
                // Shorten a step that leaves the box (to no less than `trunc` of it) before
                // projecting it, so that fewer joints are driven onto their limits at once.
                let mut alpha: f64 = 1.0;
                for j in 0..n {
                    let t = q[j] + ws.delta[j];
                    if t > ws.upper[j] && ws.delta[j] > 0.0 {
                        alpha = alpha.min((ws.upper[j] - q[j]) / ws.delta[j]);
                    } else if t < ws.lower[j] && ws.delta[j] < 0.0 {
                        alpha = alpha.min((ws.lower[j] - q[j]) / ws.delta[j]);
                    }
                }
                let alpha = alpha.max(trunc);
                for j in 0..n {
                    ws.delta[j] *= alpha;
                }
            }
            for j in 0..n {
                let t = (q[j] + ws.delta[j]).clamp(ws.lower[j], ws.upper[j]);
                ws.q_trial[j] = t;
                ws.delta[j] = t - q[j];
                if ws.delta[j].abs() > 1e-15 * (1.0 + q[j].abs()) {
                    moved = true;
                }
            }
            if !moved {
                stop = if converged {
                    RefineStop::Converged
                } else {
                    RefineStop::Stationary
                };
                break;
            }
            // Predicted decrease of the linear model for the projected step.
            let pred = predicted_decrease(ws);
            let trial = evaluate(
                robot,
                goal,
                &ws.q_trial,
                &mut ws.fk,
                &mut ws.poses_trial,
                &mut ws.jac_trial,
                &mut ws.err_trial,
                &ws.scale,
            );
            if trial < cost && (!converged || within(goal, &ws.err_trial, tol)) {
                accepted = true;
                let rho = if pred > 0.0 {
                    (cost - trial) / pred
                } else {
                    1.0
                };
                let f = 1.0 - (2.0 * rho - 1.0).powi(3);
                mu = (mu * f.clamp(1.0 / 3.0, 1.0)).max(c.min_damping);
                nu = 2.0;
                q.copy_from_slice(&ws.q_trial);
                std::mem::swap(&mut ws.poses, &mut ws.poses_trial);
                std::mem::swap(&mut ws.jac, &mut ws.jac_trial);
                std::mem::swap(&mut ws.err, &mut ws.err_trial);
                cost = trial;
                need_normal = true;
                if !converged {
                    converged = within(goal, &ws.err, tol);
                }
            }
        }
        if !accepted {
            if converged {
                // A polish step that does not help: done.
                stop = RefineStop::Converged;
                break;
            }
            mu *= nu;
            nu *= 2.0;
            if mu > c.max_damping {
                stop = RefineStop::DampingLimit;
                break;
            }
        }
        if c.stall_iterations > 0 && !converged {
            stall_count += 1;
            if stall_count >= c.stall_iterations {
                if cost > c.stall_ratio * stall_ref {
                    stop = RefineStop::Stalled;
                    break;
                }
                stall_ref = cost;
                stall_count = 0;
            }
        }
    }
    if converged && stop == RefineStop::MaxIterations {
        stop = RefineStop::Converged;
    }
    Ok(outcome(robot, goal, q, tol, ws, iterations, cost, stop))
}

/// The independent FK check of a final joint vector.
#[allow(clippy::too_many_arguments)]
fn outcome(
    robot: &Robot,
    goal: &Goal,
    q: &[f64],
    tol: Tol,
    ws: &mut RefineWorkspace,
    iterations: usize,
    cost: f64,
    stop: RefineStop,
) -> RefineOutcome {
    robot.fk_into(q, &mut ws.fk, &mut ws.poses_trial);
    let n = goal.targets.len();
    let mut position_error = Vec::with_capacity(n);
    let mut orientation_error = Vec::with_capacity(n);
    let mut target_met = Vec::with_capacity(n);
    for (t, pose) in goal.targets.iter().zip(&ws.poses_trial) {
        let (ep, eo) = pose_errors(pose, &t.pose);
        position_error.push(ep);
        orientation_error.push(eo);
        let full = t.mode == GoalMode::FullPose;
        target_met.push(match &t.axis_tolerance {
            None => ep <= tol.pos && (!full || eo <= tol.ori),
            Some(at) => {
                let w = rotation_error_vector(pose, &t.pose);
                (0..3).all(|i| (t.pose.p[i] - pose.p[i]).abs() <= at[i])
                    && (!full || (0..3).all(|i| w[i].abs() <= at[3 + i]))
            }
        });
    }
    let ok = robot.within_limits(q) && target_met.iter().all(|&m| m);
    let stop = if !ok && stop == RefineStop::Converged {
        RefineStop::Stationary
    } else {
        stop
    };
    RefineOutcome {
        converged: ok,
        iterations,
        position_error,
        orientation_error,
        target_met,
        cost,
        stop,
    }
}

/// The budget of [`solve_lm`]: attempts (the first from `q0`, then random restarts) and an
/// optional wall-clock limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LmBudget {
    /// Largest number of [`refine`] runs (≥ 1).
    pub max_attempts: usize,
    /// Wall-clock limit; checked between attempts and every few iterations inside one. When it
    /// is hit the result depends on the machine's speed (otherwise it is deterministic).
    pub time_limit: Option<Duration>,
}

impl Default for LmBudget {
    fn default() -> Self {
        LmBudget {
            max_attempts: 200,
            time_limit: None,
        }
    }
}

impl LmBudget {
    fn check(&self) -> Result<()> {
        if self.max_attempts == 0 {
            return Err(Error::InvalidConfig(
                "LM budget: max_attempts must be at least 1".into(),
            ));
        }
        Ok(())
    }
}

/// Why [`solve_lm`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LmStop {
    /// An attempt converged.
    Converged,
    /// `max_attempts` runs failed.
    AttemptsExhausted,
    /// The time limit passed.
    TimeLimit,
}

/// The result of [`solve_lm`]: the converged joint vector, or the best attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    /// The joint vector (inside the limits).
    pub q: Vec<f64>,
    /// Whether `q` meets every tolerance (checked by FK).
    pub converged: bool,
    /// Runs of [`refine`] started.
    pub attempts: usize,
    /// LM iterations over all attempts.
    pub iterations: usize,
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad).
    pub orientation_error: Vec<f64>,
    /// Why the search stopped.
    pub stop: LmStop,
    /// Wall time.
    pub elapsed: Duration,
    /// The seed of the random restarts.
    pub seed: u64,
}

/// Draws a joint vector uniformly inside the limits.
pub(crate) fn random_joints(lower: &[f64], upper: &[f64], rng: &mut ChaCha8Rng, q: &mut [f64]) {
    for ((v, lo), hi) in q.iter_mut().zip(lower).zip(upper) {
        *v = lo + (hi - lo) * rng.random::<f64>();
    }
}

/// A partial restart of [`solve_lm`] keeps the joints of the end-effectors within this many
/// times their tolerances (1 mm and 1e-3 rad at the default 1 µm and 1e-6 rad).
const PARTIAL_RESTART_SLACK: f64 = 1000.0;

/// Levenberg–Marquardt with seeded random restarts: the first attempt starts at `q0` (clamped
/// into the limits) or, without one, at the middle of the limits; the next ones at uniform
/// random joint vectors from `ChaCha8Rng::seed_from_u64(seed)`. Stops at the first converged
/// attempt. Deterministic given the seed unless the time limit is hit.
pub fn solve_lm(
    robot: &Robot,
    goal: &Goal,
    q0: Option<&[f64]>,
    cfg: &ValidRefineConfig,
    seed: u64,
    budget: &LmBudget,
) -> Result<LmReport> {
    let mut ws = RefineWorkspace::new(robot);
    solve_lm_with(robot, goal, q0, cfg, seed, budget, &mut ws)
}

/// [`solve_lm`] reusing a workspace.
pub fn solve_lm_with(
    robot: &Robot,
    goal: &Goal,
    q0: Option<&[f64]>,
    cfg: &ValidRefineConfig,
    seed: u64,
    budget: &LmBudget,
    ws: &mut RefineWorkspace,
) -> Result<LmReport> {
    let start = Instant::now();
    goal.check(robot)?;
    budget.check()?;
    if let Some(q0) = q0 {
        robot.check_joints(q0, true)?;
    }
    let deadline = budget.time_limit.and_then(|t| start.checked_add(t));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = q0.map_or_else(|| robot.middle(), <[f64]>::to_vec);
    let mut best: Option<(Vec<f64>, RefineOutcome)> = None;
    let mut attempts = 0;
    let mut iterations = 0;
    let mut stop = LmStop::AttemptsExhausted;
    // Partial restart (several end-effectors, some but not all met or nearly met): re-draw
    // only the joints that move no such end-effector, at most twice in a row before a full
    // restart.
    let mut keep = vec![false; robot.dof()];
    let (pos_tol, ori_tol) = (
        cfg.position_tolerance(robot),
        cfg.config().orientation_tolerance,
    );
    let mut partial_streak = 0;
    let mut last_met: Vec<bool> = Vec::new();
    while attempts < budget.max_attempts {
        if let Some(d) = deadline {
            if Instant::now() >= d {
                stop = LmStop::TimeLimit;
                break;
            }
        }
        if attempts > 0 {
            keep.fill(false);
            let partial =
                partial_streak < 2 && last_met.iter().any(|&m| m) && !last_met.iter().all(|&m| m);
            if partial {
                for (e, _) in robot
                    .end_effectors()
                    .iter()
                    .zip(&last_met)
                    .filter(|(_, &m)| m)
                {
                    for &j in &e.joints {
                        keep[j] = true;
                    }
                }
                partial_streak += 1;
            } else {
                partial_streak = 0;
            }
            for (j, v) in q.iter_mut().enumerate() {
                let u = rng.random::<f64>();
                if !keep[j] {
                    *v = ws.lower[j] + (ws.upper[j] - ws.lower[j]) * u;
                }
            }
        }
        attempts += 1;
        let out = refine_checked(robot, goal, &mut q, cfg, ws, deadline)?;
        iterations += out.iterations;
        // For the partial restart, an end-effector within `PARTIAL_RESTART_SLACK` times its
        // tolerances counts as met: the run stalled with it nearly there.
        last_met.clear();
        last_met.extend((0..out.target_met.len()).map(|k| {
            out.target_met[k]
                || (out.position_error[k] < PARTIAL_RESTART_SLACK * pos_tol
                    && out.orientation_error[k] < PARTIAL_RESTART_SLACK * ori_tol)
        }));
        let better = best.as_ref().is_none_or(|(_, b)| {
            (out.converged && !b.converged) || (out.converged == b.converged && out.cost < b.cost)
        });
        let done = out.converged;
        let deadline_hit = out.stop == RefineStop::Deadline;
        if better {
            best = Some((q.clone(), out));
        }
        if done {
            stop = LmStop::Converged;
            break;
        }
        if deadline_hit {
            stop = LmStop::TimeLimit;
            break;
        }
    }
    let (q, out) = match best {
        Some(b) => b,
        // Unreachable in practice (max_attempts ≥ 1 and the deadline is checked after the
        // first attempt starts only if it already passed): fall back to the start point.
        None => {
            let out = outcome_at(robot, goal, &mut q, cfg, ws);
            (q, out)
        }
    };
    Ok(LmReport {
        q,
        converged: out.converged,
        attempts,
        iterations,
        position_error: out.position_error,
        orientation_error: out.orientation_error,
        stop,
        elapsed: start.elapsed(),
        seed,
    })
}

/// Errors and tolerance check at `q` (clamped into the limits) without iterating.
pub(crate) fn outcome_at(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    cfg: &ValidRefineConfig,
    ws: &mut RefineWorkspace,
) -> RefineOutcome {
    robot.clamp_to_limits(q);
    let tol = Tol {
        pos: cfg.position_tolerance(robot),
        ori: cfg.config().orientation_tolerance,
    };
    outcome(
        robot,
        goal,
        q,
        tol,
        ws,
        0,
        f64::INFINITY,
        RefineStop::MaxIterations,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_check_both_sides() {
        assert!(RefineConfig::default().check().is_ok());
        let bad = [
            RefineConfig {
                max_iterations: 0,
                ..Default::default()
            },
            RefineConfig {
                position_tolerance: Some(-1.0),
                ..Default::default()
            },
            RefineConfig {
                orientation_tolerance: f64::NAN,
                ..Default::default()
            },
            RefineConfig {
                orientation_weight: Some(f64::INFINITY),
                ..Default::default()
            },
            RefineConfig {
                min_damping: 0.0,
                ..Default::default()
            },
            RefineConfig {
                initial_damping: 1e20,
                ..Default::default()
            },
            RefineConfig {
                stall_ratio: 1.0,
                ..Default::default()
            },
            RefineConfig {
                limit_weight: -1.0,
                ..Default::default()
            },
            RefineConfig {
                min_step_fraction: 0.0,
                ..Default::default()
            },
            RefineConfig {
                min_step_fraction: 1.5,
                ..Default::default()
            },
        ];
        for c in bad {
            assert!(
                matches!(c.check(), Err(Error::InvalidConfig(_))),
                "{c:?} passed"
            );
        }
        let zero_weight = RefineConfig {
            orientation_weight: Some(0.0),
            ..Default::default()
        };
        assert!(zero_weight.check().is_ok());
    }

    #[test]
    fn config_serde_round_trip() -> std::result::Result<(), Box<dyn std::error::Error>> {
        let c = RefineConfig {
            position_tolerance: Some(1e-4),
            ..Default::default()
        };
        let s = serde_json::to_string(&c)?;
        let back: RefineConfig = serde_json::from_str(&s)?;
        assert_eq!(back, c);
        let partial: RefineConfig = serde_json::from_str(r#"{"max_iterations": 7}"#)?;
        assert_eq!(partial.max_iterations, 7);
        assert!(serde_json::from_str::<RefineConfig>(r#"{"max_iteration": 7}"#).is_err());
        Ok(())
    }

    #[test]
    fn cholesky_solves_spd_and_rejects_indefinite() {
        let mut m = vec![4.0, 2.0, 2.0, 3.0];
        assert!(cholesky_in_place(&mut m, 2));
        let mut b = vec![2.0, 1.0];
        cholesky_solve(&m, 2, &mut b);
        // 4x + 2y = 2, 2x + 3y = 1  →  x = 0.5, y = 0
        assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_in_place(&mut bad, 2));

        // Against nalgebra on a random SPD 7×7 matrix.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 7;
        let b = DMatrix::<f64>::from_fn(n, n, |_, _| rng.random::<f64>() - 0.5);
        let a = &b * b.transpose() + DMatrix::<f64>::identity(n, n) * 0.1;
        let rhs = DVector::<f64>::from_fn(n, |i, _| i as f64 - 2.0);
        let mut m: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
        assert!(cholesky_in_place(&mut m, n));
        let mut x = rhs.as_slice().to_vec();
        cholesky_solve(&m, n, &mut x);
        let expect = a.clone().cholesky().map(|c| c.solve(&rhs));
        assert!(expect.is_some());
        if let Some(e) = expect {
            for i in 0..n {
                assert!(
                    (x[i] - e[i]).abs() < 1e-10 * (1.0 + e[i].abs()),
                    "{x:?} vs {e}"
                );
            }
        }
    }

    #[test]
    fn fixed_size_solves_match_the_generic_cholesky() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in [6, 12] {
            let b = DMatrix::<f64>::from_fn(n, n, |_, _| rng.random::<f64>() - 0.5);
            let a = &b * b.transpose() + DMatrix::<f64>::identity(n, n) * 0.01;
            let mut m1: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
            let mut m2 = m1.clone();
            let rhs: Vec<f64> = (0..n).map(|i| i as f64 - 3.0).collect();
            let (mut x1, mut x2) = (rhs.clone(), rhs.clone());
            assert!(spd_solve(&mut m1, n, &mut x1));
            assert!(cholesky_in_place(&mut m2, n));
            cholesky_solve(&m2, n, &mut x2);
            for i in 0..n {
                assert!(
                    (x1[i] - x2[i]).abs() < 1e-9 * (1.0 + x2[i].abs()),
                    "n {n}: {x1:?} vs {x2:?}"
                );
            }
        }
        let mut not_pd = vec![0.0; 36];
        let mut x = vec![1.0; 6];
        assert!(!spd_solve(&mut not_pd, 6, &mut x));
    }

    /// The dual (`rows×rows`) step equals the primal (`dof×dof`) one, active set included.
    #[test]
    fn dual_step_equals_primal_step_on_the_dual_arm() -> Result<()> {
        let robot = crate::robots::builtin("dual_arm17")?;
        let cfg = RefineConfig::default().check()?;
        let tol = Tol {
            pos: cfg.position_tolerance(&robot),
            ori: 1e-6,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (lo, hi) = (robot.lower(), robot.upper());
        let mut compared = 0;
        for trial in 0..40i32 {
            let mut qt = vec![0.0; robot.dof()];
            random_joints(&lo, &hi, &mut rng, &mut qt);
            let goal = Goal::from_fk(&robot, &qt)?;
            let mut q = vec![0.0; robot.dof()];
            random_joints(&lo, &hi, &mut rng, &mut q);
            // Put a few joints on their bounds so that the active set has work to do.
            for j in 0..robot.dof() {
                if (j + trial as usize).is_multiple_of(4) {
                    q[j] = if rng.random::<bool>() { lo[j] } else { hi[j] };
                }
            }
            let mut steps = Vec::new();
            for dual in [false, true] {
                let mut ws = RefineWorkspace::new(&robot);
                assert!(ws.dual, "the dual arm has fewer rows than joints");
                ws.dual = dual;
                fill_scale(&goal, tol, cfg.orientation_weight(&robot), &mut ws.scale);
                evaluate(
                    &robot,
                    &goal,
                    &q,
                    &mut ws.fk,
                    &mut ws.poses,
                    &mut ws.jac,
                    &mut ws.err,
                    &ws.scale,
                );
                ws.diag.fill(0.0);
                linearise(&mut ws, &q, 0.0);
                let mu = 10f64.powi(trial % 5 - 3);
                let ok = damped_step(&mut ws, &q, mu);
                steps.push((ok, ws.delta.clone(), predicted_decrease(&mut ws)));
            }
            let ((ok_p, dp, pp), (ok_d, dd, pd)) = (&steps[0], &steps[1]);
            assert_eq!(ok_p, ok_d);
            if !ok_p {
                continue;
            }
            compared += 1;
            let scale = dp.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
            for j in 0..robot.dof() {
                assert!(
                    (dp[j] - dd[j]).abs() <= 1e-7 * scale,
                    "trial {trial} joint {j}: primal {} dual {}",
                    dp[j],
                    dd[j]
                );
            }
            assert!(
                (pp - pd).abs() <= 1e-6 * pp.abs().max(1e-12),
                "{pp} vs {pd}"
            );
        }
        assert!(compared >= 30, "only {compared} steps compared");
        Ok(())
    }

    #[test]
    fn default_tolerance_is_one_micrometre_in_robot_units() -> Result<()> {
        let r = crate::robots::builtin("articulated3")?;
        let cfg = RefineConfig::default().check()?;
        assert!((cfg.position_tolerance(&r) - 1e-3).abs() < 1e-15);
        // The default orientation weight: a quarter of the reach (570 mm).
        assert!((cfg.orientation_weight(&r) - 142.5).abs() < 1e-9);
        let fixed = RefineConfig {
            orientation_weight: Some(7.0),
            ..Default::default()
        }
        .check()?;
        assert_eq!(fixed.orientation_weight(&r), 7.0);
        Ok(())
    }
}
