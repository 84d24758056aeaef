//! One Levenberg–Marquardt run ([`refine`]): the weighted residual, the damped step (primal or
//! dual, with the active set), the gain-ratio damping rule and the final FK check.

// The loops below index several parallel arrays by joint or row; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use crate::goal::{Goal, GoalMode, ResolvedTolerances};
use crate::kinematics::{pose_errors, rotation_error_vector, FkWorkspace};
use crate::model::{Frame, Robot};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::time::Instant;

use super::config::ValidRefineConfig;
use super::linalg::{cholesky_in_place, cholesky_solve, dot, spd_solve};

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
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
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

/// Whether the raw residual `e` (6 rows per end-effector) meets every target's tolerances.
fn within(goal: &Goal, e: &[f64], tol: ResolvedTolerances) -> bool {
    goal.targets.iter().enumerate().all(|(k, t)| {
        let r = &e[6 * k..6 * k + 6];
        let ep = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
        let eo = (r[3] * r[3] + r[4] * r[4] + r[5] * r[5]).sqrt();
        t.is_met(ep, eo, tol, || ([r[0], r[1], r[2]], [r[3], r[4], r[5]]))
    })
}

/// Row weights `s_i` (see the module documentation).
fn fill_scale(goal: &Goal, tol: ResolvedTolerances, lambda: f64, scale: &mut [f64]) {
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
                s[i] *= tol.position / at[i];
                s[3 + i] *= tol.orientation / at[3 + i];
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
    refine_unchecked(robot, goal, q, cfg, ws, None)
}

/// [`refine`] without the goal check (the caller has run [`Goal::check`]), stopping at
/// `deadline` if given.
pub(crate) fn refine_unchecked(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    cfg: &ValidRefineConfig,
    ws: &mut RefineWorkspace,
    deadline: Option<Instant>,
) -> Result<RefineOutcome> {
    robot.check_joints_ignoring_limits(q)?;
    if !ws.fits(robot) {
        return Err(Error::InvalidConfig(format!(
            "refine: the workspace was built for another robot than `{}`",
            robot.name()
        )));
    }
    let c = cfg.config();
    let tol = cfg.resolved_tolerances(robot);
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
    tol: ResolvedTolerances,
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
        target_met.push(t.is_met(ep, eo, tol, || t.error_components(pose)));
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

/// Errors and tolerance check at `q` (clamped into the limits) without iterating.
pub(crate) fn outcome_at(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    cfg: &ValidRefineConfig,
    ws: &mut RefineWorkspace,
) -> RefineOutcome {
    robot.clamp_to_limits(q);
    let tol = cfg.resolved_tolerances(robot);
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
    use super::super::restarts::random_joints;
    use super::super::RefineConfig;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn config_check_both_sides() {
        assert!(RefineConfig::default().check().is_ok());
        let bad = [
            RefineConfig {
                max_iterations: 0,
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
            stall_ratio: 0.25,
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
        let robot = crate::model::builtin("dual_arm17")?;
        let cfg = RefineConfig::default().check()?;
        let tol = cfg.resolved_tolerances(&robot);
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
        let r = crate::model::builtin("articulated3")?;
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
