//! Closed-form inverse kinematics for the arms that allow it, by subproblem decomposition
//! (Paden 1985; Murray, Li and Sastry 1994, ch. 3; Elias and Wen 2022, "IK-Geo").
//!
//! * [`chain`] — the canonical product-of-exponentials form read from any model's FK;
//! * [`family`] — which axes intersect or are parallel, and the 6R family that makes;
//! * [`subproblems`] — Paden–Kahan subproblems 1–4, every solution;
//! * [`solve6r`] — the closed-form 6R solvers;
//! * [`sample7r`] — 7R arms with one joint sampled.
//!
//! [`AnalyticIk`] ties them together: every branch of a full-pose target, each polished by a
//! few Levenberg–Marquardt steps on the true model to the 1e-13 level, verified, lifted into
//! the joint limits (a revolute joint whose range exceeds 2π gets every in-range lift, or
//! the one nearest the middle of its range with [`Lifts::Nearest`]), duplicates removed.
//!
//! ```
//! use swarmik::analytic::{AnalyticIk, AnalyticOptions, Lifts};
//! let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/ur5.urdf");
//! let robot = swarmik::model::urdf::from_file(root, "base_link", &["tool0"]).unwrap();
//! let ik = AnalyticIk::new(&robot).unwrap();
//! let target = robot.fk(&[0.3, -1.2, 1.0, -0.5, 1.1, 0.2]).unwrap()[0];
//! // The UR5's joints turn ±2π: every in-range lift of the 8 branches (2⁶ each) ...
//! let all = ik.solve(&target, &AnalyticOptions::default());
//! assert_eq!(all.solutions.len(), 8 * 64);
//! // ... or one lift per branch.
//! let one = AnalyticOptions { lifts: Lifts::Nearest, ..Default::default() };
//! assert_eq!(ik.solve(&target, &one).solutions.len(), 8);
//! ```

pub mod chain;
pub mod family;
pub mod sample7r;
pub mod solve6r;
pub mod subproblems;

pub use chain::{Chain, NotSerial};
pub use family::{detect6, Detected, Family};
pub use sample7r::{AnalyticIk7, Sampling, Sweep};

use crate::model::{JointKind, Robot};
use crate::Frame;
use serde::{Deserialize, Serialize};
use solve6r::Solver6;
use std::f64::consts::TAU;
use std::sync::{Arc, OnceLock};

/// A robot's closed-form solver, or why it has none, built once on first use (held by
/// [`Robot`]; see [`Robot::analytic`]). Clones share it; it takes no part in comparisons.
#[derive(Clone, Default)]
pub struct AnalyticCache(Arc<OnceLock<Result<AnalyticIk, Refusal>>>);

impl AnalyticCache {
    /// The value, computed by `init` on the first call.
    pub(crate) fn get_or_init(
        &self,
        init: impl FnOnce() -> Result<AnalyticIk, Refusal>,
    ) -> &Result<AnalyticIk, Refusal> {
        self.0.get_or_init(init)
    }
}

impl std::fmt::Debug for AnalyticCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let state = match self.0.get() {
            None => "not built",
            Some(Ok(_)) => "closed form",
            Some(Err(_)) => "none",
        };
        write!(f, "AnalyticCache({state})")
    }
}

impl PartialEq for AnalyticCache {
    /// Always equal: the cache is a function of the robot's geometry.
    fn eq(&self, _: &AnalyticCache) -> bool {
        true
    }
}

/// Why a robot has no closed-form solver here.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// Not a single serial chain.
    NotSerial(NotSerial),
    /// Not 6 joints.
    Dof(usize),
    /// No family found among the axes.
    NoFamily,
    /// A family was found, but it has no closed form here (it would need subproblem 5 or 6,
    /// or a 1D search), or a joint of the positioning arm is prismatic.
    NotClosedForm(Detected),
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Refusal::NotSerial(e) => write!(f, "not a serial chain: {e}"),
            Refusal::Dof(n) => write!(f, "{n} joints (the closed forms are for 6)"),
            Refusal::NoFamily => write!(
                f,
                "no kinematic family (no intersecting or parallel axes the closed forms need)"
            ),
            Refusal::NotClosedForm(d) => write!(
                f,
                "family {} ({}) has no closed form here",
                d.label(),
                d.family.describe()
            ),
        }
    }
}

/// How joints whose range exceeds 2π are lifted into their limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lifts {
    /// Every value `θ + 2πk` inside the limits: one solution per combination.
    #[default]
    All,
    /// Only the value nearest the middle of the joint's range: one solution per branch.
    Nearest,
}

/// Settings of [`AnalyticIk::solve`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalyticOptions {
    /// Lifting of joints with a range over 2π.
    pub lifts: Lifts,
    /// Largest number of Levenberg–Marquardt polishing steps per branch.
    pub polish_steps: usize,
    /// A branch is kept when its position error is at most this, relative to the arm's length
    /// scale, ...
    pub accept_position: f64,
    /// ... and its rotation error at most this (rad).
    pub accept_orientation: f64,
    /// Two branches are one when every joint differs by at most this (rad, modulo 2π).
    pub distinct: f64,
}

impl Default for AnalyticOptions {
    fn default() -> Self {
        AnalyticOptions {
            lifts: Lifts::All,
            polish_steps: 4,
            accept_position: 1e-9,
            accept_orientation: 1e-9,
            distinct: 1e-6,
        }
    }
}

/// One verified solution.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyticSolution {
    /// Joint vector, inside the limits.
    pub q: Vec<f64>,
    /// Position error by the product-of-exponentials FK (robot unit).
    pub position_error: f64,
    /// Rotation error (rad).
    pub orientation_error: f64,
}

/// The solution of [`AnalyticIk::nearest_to`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnalyticNearest {
    /// The verified solution nearest the reference, if any lies inside the limits.
    pub solution: Option<AnalyticSolution>,
    /// The pose is singular: some joint angle is free over a continuum.
    pub continuum: bool,
    /// Candidate branches the closed form produced.
    pub candidates: usize,
}

/// Every solution of a target.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AnalyticSet {
    /// The solutions (branch order, lifts of a branch adjacent).
    pub solutions: Vec<AnalyticSolution>,
    /// The pose is singular: some joint angle is free over a continuum (one representative of
    /// it is returned per branch).
    pub continuum: bool,
    /// Candidate branches the closed form produced.
    pub candidates: usize,
    /// Verified branches before lifting into the limits.
    pub branches: usize,
}

/// A closed-form solver for one robot.
#[derive(Debug, Clone)]
pub struct AnalyticIk {
    chain: Chain,
    detected: Detected,
    solver: Solver6,
    lower: Vec<f64>,
    upper: Vec<f64>,
    scale: f64,
}

/// The family of a robot (forward or reversed), or why it has none. Works for any DOF: a
/// 6-joint robot is tested directly; other counts report [`Refusal::Dof`].
pub fn detect(robot: &Robot) -> Result<Detected, Refusal> {
    let chain = Chain::from_robot(robot).map_err(Refusal::NotSerial)?;
    if chain.dof() != 6 {
        return Err(Refusal::Dof(chain.dof()));
    }
    detect6(&chain).ok_or(Refusal::NoFamily)
}

impl AnalyticIk {
    /// The closed-form solver of `robot`, or why there is none.
    pub fn new(robot: &Robot) -> Result<AnalyticIk, Refusal> {
        let chain = Chain::from_robot(robot).map_err(Refusal::NotSerial)?;
        Self::from_chain(chain, robot.lower(), robot.upper(), robot)
    }

    fn from_chain(
        chain: Chain,
        lower: Vec<f64>,
        upper: Vec<f64>,
        robot: &Robot,
    ) -> Result<AnalyticIk, Refusal> {
        if chain.dof() != 6 {
            return Err(Refusal::Dof(chain.dof()));
        }
        let detected = detect6(&chain).ok_or(Refusal::NoFamily)?;
        if !detected.family.closed_form()
            || robot.joints().iter().any(|j| j.kind != JointKind::Revolute)
        {
            return Err(Refusal::NotClosedForm(detected));
        }
        let solve_chain = if detected.reversed {
            chain.reversed()
        } else {
            chain.clone()
        };
        let solver =
            Solver6::new(&solve_chain, detected.family).ok_or(Refusal::NotClosedForm(detected))?;
        let scale = family::Geometry::new(&chain).scale();
        Ok(AnalyticIk {
            chain,
            detected,
            solver,
            lower,
            upper,
            scale,
        })
    }

    /// The family the solver uses.
    pub fn detected(&self) -> Detected {
        self.detected
    }

    /// The canonical chain (forward direction).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The candidate branches of `target` in the robot's joint order (not yet polished).
    fn candidates(&self, target: &Frame) -> solve6r::Candidates {
        if self.detected.reversed {
            let inv = target.inverse();
            let mut c = self
                .solver
                .candidates(&(inv.rotation_matrix(), inv.translation()));
            for q in &mut c.q {
                q.reverse();
                for v in q.iter_mut() {
                    *v = -*v;
                }
            }
            c
        } else {
            self.solver
                .candidates(&(target.rotation_matrix(), target.translation()))
        }
    }

    /// Every solution for the end-effector pose `target` (base frame, robot unit).
    pub fn solve(&self, target: &Frame, opts: &AnalyticOptions) -> AnalyticSet {
        let pose = (target.rotation_matrix(), target.translation());
        let cands = self.candidates(target);
        let pos_goal = 1e-13 * self.scale;
        let (pos_ok, ori_ok) = (opts.accept_position * self.scale, opts.accept_orientation);
        let mut set = AnalyticSet {
            continuum: cands.continuum,
            candidates: cands.q.len(),
            ..AnalyticSet::default()
        };
        let mut kept: Vec<([f64; 6], f64, f64)> = Vec::with_capacity(cands.q.len());
        for mut q in cands.q {
            let (pe, oe) = self
                .chain
                .polish6(&mut q, &pose, opts.polish_steps, pos_goal, 1e-13);
            if !(pe <= pos_ok && oe <= ori_ok) {
                continue;
            }
            for v in q.iter_mut() {
                *v = subproblems::wrap(*v);
            }
            let dup = kept.iter().any(|(k, _, _)| {
                k.iter().zip(&q).all(|(a, b)| {
                    let d = (a - b).abs() % TAU;
                    d.min(TAU - d) <= opts.distinct
                })
            });
            if !dup {
                kept.push((q, pe, oe));
            }
        }
        set.branches = kept.len();
        for (q, pe, oe) in kept {
            self.lift(&q, opts.lifts, |q| {
                set.solutions.push(AnalyticSolution {
                    q,
                    position_error: pe,
                    orientation_error: oe,
                })
            });
        }
        set
    }

    /// The solution nearest `reference` (plain Euclidean distance in joint space, each branch
    /// lifted once, nearest the middle of its range), or `None` when the pose has none inside
    /// the limits.
    pub fn nearest(&self, target: &Frame, reference: &[f64]) -> Option<AnalyticSolution> {
        let opts = AnalyticOptions {
            lifts: Lifts::Nearest,
            ..AnalyticOptions::default()
        };
        let dist =
            |q: &[f64]| -> f64 { q.iter().zip(reference).map(|(a, b)| (a - b).powi(2)).sum() };
        self.solve(target, &opts)
            .solutions
            .into_iter()
            .min_by(|a, b| dist(&a.q).total_cmp(&dist(&b.q)))
    }

    /// The solution nearest `reference` by `key` (smallest first; `key` sees full joint
    /// vectors inside the limits), each joint lifted to the in-range value `q + 2πk` nearest
    /// `reference`. Only the candidates needed are polished: in the order of their key before
    /// polishing, the first that verifies (as in [`AnalyticIk::solve`]) and lies inside the
    /// limits is returned.
    pub fn nearest_to<K: PartialOrd>(
        &self,
        target: &Frame,
        reference: &[f64],
        opts: &AnalyticOptions,
        key: impl Fn(&[f64]) -> K,
    ) -> AnalyticNearest {
        let cands = self.candidates(target);
        let mut out = AnalyticNearest {
            solution: None,
            continuum: cands.continuum,
            candidates: cands.q.len(),
        };
        // Each candidate's lift and key before polishing, best first.
        let mut order: Vec<(K, usize)> = cands
            .q
            .iter()
            .enumerate()
            .filter_map(|(i, q)| self.lift_near(q, reference).map(|l| (key(&l), i)))
            .collect();
        order.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
        let pose = (target.rotation_matrix(), target.translation());
        let pos_goal = 1e-13 * self.scale;
        let (pos_ok, ori_ok) = (opts.accept_position * self.scale, opts.accept_orientation);
        for (_, i) in order {
            let mut q = cands.q[i];
            let (pe, oe) = self
                .chain
                .polish6(&mut q, &pose, opts.polish_steps, pos_goal, 1e-13);
            if !(pe <= pos_ok && oe <= ori_ok) {
                continue;
            }
            if let Some(l) = self.lift_near(&q, reference) {
                out.solution = Some(AnalyticSolution {
                    q: l.to_vec(),
                    position_error: pe,
                    orientation_error: oe,
                });
                break;
            }
        }
        out
    }

    /// `q` with each joint at its in-range value `q + 2πk` nearest `reference`, or `None`
    /// when some joint has none.
    fn lift_near(&self, q: &[f64; 6], reference: &[f64]) -> Option<[f64; 6]> {
        let mut out = [0.0; 6];
        for j in 0..6 {
            let (lo, hi) = (self.lower[j], self.upper[j]);
            let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
            let x = subproblems::wrap(q[j]);
            if hi - lo + 2.0 * tol < TAU && x >= lo - tol && x <= hi + tol {
                // A range narrower than 2π holding `x`: `x` is its only lift.
                out[j] = x.clamp(lo, hi);
                continue;
            }
            // The lift nearest the reference, then the nearest inside the range, if any.
            // Rounding by conversion: `round` is a library call on the baseline x86-64 target.
            let t = (reference[j] - x) / TAU;
            let k = if t >= 0.0 {
                (t + 0.5) as i64
            } else {
                -((0.5 - t) as i64)
            };
            let mut v = x + k as f64 * TAU;
            while v < lo - tol {
                v += TAU;
            }
            while v > hi + tol {
                v -= TAU;
            }
            if v < lo - tol {
                return None;
            }
            out[j] = v.clamp(lo, hi);
        }
        Some(out)
    }

    /// Calls `emit` with every lift of `q` (angles in (-π, π]) into the limits.
    fn lift(&self, q: &[f64; 6], mode: Lifts, mut emit: impl FnMut(Vec<f64>)) {
        // Per joint: the first in-range value and how many lifts (0 = none in range).
        let mut first = [0.0; 6];
        let mut count = [0usize; 6];
        for j in 0..6 {
            let (lo, hi) = (self.lower[j], self.upper[j]);
            let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
            let k0 = ((lo - tol - q[j]) / TAU).ceil();
            let v0 = q[j] + k0 * TAU;
            if v0 > hi + tol {
                return;
            }
            let n = (((hi + tol - v0) / TAU).floor() as usize) + 1;
            match mode {
                Lifts::All => {
                    first[j] = v0;
                    count[j] = n;
                }
                Lifts::Nearest => {
                    let mid = 0.5 * (lo + hi);
                    let k = ((mid - v0) / TAU).round().clamp(0.0, (n - 1) as f64);
                    first[j] = v0 + k * TAU;
                    count[j] = 1;
                }
            }
        }
        let mut idx = [0usize; 6];
        loop {
            let q: Vec<f64> = (0..6)
                .map(|j| (first[j] + idx[j] as f64 * TAU).clamp(self.lower[j], self.upper[j]))
                .collect();
            emit(q);
            let mut j = 0;
            loop {
                if j == 6 {
                    return;
                }
                idx[j] += 1;
                if idx[j] < count[j] {
                    break;
                }
                idx[j] = 0;
                j += 1;
            }
        }
    }
}

/// Every solution of a goal by the closed form (joints with a range over 2π lifted as `lifts`
/// says), or why the closed form does not apply (the reason, for the caller's report).
/// Applies to a robot with a closed-form family and a goal with one full-pose target and the
/// solver's norm tolerances.
pub fn solve_goal(
    robot: &Robot,
    goal: &crate::goal::Goal,
    lifts: Lifts,
) -> std::result::Result<(Detected, AnalyticSet), String> {
    let (ik, pose) = applicable(robot, goal)?;
    let opts = AnalyticOptions {
        lifts,
        ..AnalyticOptions::default()
    };
    Ok((ik.detected(), ik.solve(pose, &opts)))
}

/// The robot's closed-form solver (cached in the robot) and the goal's one full-pose target,
/// or why the closed form does not apply to this robot and goal.
pub fn applicable<'a>(
    robot: &'a Robot,
    goal: &'a crate::goal::Goal,
) -> std::result::Result<(&'a AnalyticIk, &'a Frame), String> {
    let ik = robot.analytic().map_err(|r| r.to_string())?;
    Ok((ik, full_pose_target(goal)?))
}

/// The goal's one full-pose target (no per-axis tolerances), or why the closed forms do not
/// apply to it.
pub fn full_pose_target(goal: &crate::goal::Goal) -> std::result::Result<&Frame, String> {
    let [t] = goal.targets.as_slice() else {
        return Err("the goal has several targets".into());
    };
    if t.mode != crate::goal::GoalMode::FullPose {
        return Err("a position-only target (the closed forms need a full pose)".into());
    }
    if t.axis_tolerance.is_some() {
        return Err("per-axis tolerances (the closed forms solve the exact pose)".into());
    }
    Ok(&t.pose)
}
