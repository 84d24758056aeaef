//! The collision-free solver: the pose to machine precision by Levenberg–Marquardt, the
//! clearance as a constraint that every answer is verified against, and a swarm on a penalised
//! objective to find the basins where both hold.
//!
//! One solve:
//!
//! 1. **LM from the start point** (`near`, or the middle of the limits), then the exact
//!    clearance check. A pose reached in collision by a redundant robot is **repaired**: steps
//!    along the clearance gradient projected into the null space of the task Jacobian (they
//!    leave the pose unchanged to first order), each followed by an LM re-polish, until the
//!    clearance holds or the projected gradient vanishes.
//! 2. Then restarts until a verified answer or the time budget. `hybrid`: LM from seeded random
//!    starts drawn until the start is itself clear (free-space starts, up to `start_draws`
//!    draws), and after every `swarm_every` failed restarts a short swarm on the pose fitness
//!    plus `penalty_weight · max(0, clearance + margin − d_min)`, whose global best is polished
//!    (LM, repair) every `polish_every` iterations and which stops as soon as a polished point
//!    passes the exact check. `lm`: LM from seeded uniform random starts only (each repaired
//!    and verified the same way) — the baseline.
//!
//! Success is the pose within the tolerances, the joints inside the limits and every checked
//! pair at least `clearance` apart, all measured on the returned joints.

use super::check::{ClearanceReport, CollisionModel, CollisionWorkspace};
use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::ik::{PoseObjective, PoseWorkspace, SolveReport, SolverConfig};
use crate::lm::{refine_unchecked, RefineWorkspace, ValidRefineConfig};
use crate::model::Robot;
use crate::pso::{NoObserver, Objective, Polish, Swarm};
use crate::stop::StopReason;
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// How the collision-free solver searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CollisionAlgorithm {
    /// LM from the start, then free-space LM restarts and rounds of a penalised memetic swarm.
    Hybrid,
    /// LM from the start, then LM from seeded random starts only.
    Lm,
    /// The closed-form branches first (a 6R arm with a closed-form family: every branch; a 7R
    /// arm: every branch at samples of one joint), nearest the start first, each checked; then
    /// what `lm` does. On a robot without closed-form branches (or a goal they do not fit) it
    /// is `lm`. The default: it measured best on the shipped scenes (`docs/collision.md`).
    #[default]
    Branches,
}

/// The closed-form branch generator of a robot, when it has one.
#[derive(Debug, Clone)]
pub(crate) enum ClosedForm {
    /// A 6R arm in closed form.
    Six(Box<crate::analytic::AnalyticIk>),
    /// A 7R arm with one joint sampled.
    Seven(Box<crate::analytic::AnalyticIk7>),
}

impl ClosedForm {
    /// The generator of `robot` (one end effector, 6 or 7 revolute joints, a closed-form
    /// family), or `None`.
    pub(crate) fn of(robot: &Robot) -> Option<ClosedForm> {
        if robot.end_effectors().len() != 1 {
            return None;
        }
        match robot.dof() {
            6 => crate::analytic::AnalyticIk::new(robot)
                .ok()
                .map(|ik| ClosedForm::Six(Box::new(ik))),
            7 => crate::analytic::AnalyticIk7::new(robot, None)
                .ok()
                .map(|ik| ClosedForm::Seven(Box::new(ik))),
            _ => None,
        }
    }
}

/// The `k`-th point (`k ≥ 1`) of the base-2 van der Corput sequence in `(0, 1)`: 1/2, 1/4,
/// 3/4, 1/8, ... — every prefix spreads evenly over the interval.
fn van_der_corput(mut k: u64) -> f64 {
    let (mut x, mut f) = (0.0, 0.5);
    while k > 0 {
        if k & 1 == 1 {
            x += f;
        }
        k >>= 1;
        f *= 0.5;
    }
    x
}

/// Constants of the collision-free solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollisionSolveConfig {
    /// The search.
    pub algorithm: CollisionAlgorithm,
    /// Extra clearance the search aims for beyond the required one, as a fraction of the
    /// robot's reach (so that LM's last steps do not fall back below the requirement).
    pub margin_fraction: f64,
    /// Weight of the clearance violation in the swarm's fitness (per robot unit).
    pub penalty_weight: f64,
    /// Null-space repair steps per LM answer (redundant robots).
    pub repair_steps: usize,
    /// Swarm particles per round.
    pub swarm_size: usize,
    /// Swarm iterations per round.
    pub swarm_iterations: usize,
    /// LM polish of the swarm's best every this many iterations.
    pub polish_every: usize,
    /// Largest number of restarts (and swarm rounds) after the first LM, whatever the time
    /// budget.
    pub max_rounds: usize,
    /// `hybrid`: draws per restart to find a start that is itself clear (free-space starts).
    pub start_draws: usize,
    /// `hybrid`: a swarm round after every this many failed restarts.
    pub swarm_every: usize,
    /// `branches` on a 7R arm: values of the sampled joint tried (the start's value first,
    /// then a van der Corput sequence over its range) before the LM restarts.
    pub branch_samples: usize,
}

impl Default for CollisionSolveConfig {
    fn default() -> Self {
        CollisionSolveConfig {
            algorithm: CollisionAlgorithm::Branches,
            margin_fraction: 0.002,
            penalty_weight: 1.0,
            repair_steps: 8,
            swarm_size: 20,
            swarm_iterations: 20,
            polish_every: 10,
            max_rounds: 2000,
            start_draws: 32,
            swarm_every: 16,
            branch_samples: 64,
        }
    }
}

/// The result of one collision-free solve: the pose solve's report (its `success` now also
/// requiring the clearance) and the clearance of the returned joints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollisionSolveReport {
    /// Joints, errors, success, counters.
    #[serde(flatten)]
    pub solve: SolveReport,
    /// The exact clearance of `solve.joints`.
    #[serde(flatten)]
    pub clearance: ClearanceReport,
    /// With several solutions asked for: the exact clearance of each of `solve.solutions`, in
    /// their order (every one is collision-free).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub solution_clearances: Vec<ClearanceReport>,
}

struct Ctx<'a> {
    robot: &'a Robot,
    goal: &'a Goal,
    model: &'a CollisionModel,
    refine: ValidRefineConfig,
    cfg: &'a CollisionSolveConfig,
    target: f64,
    deadline: Option<Instant>,
}

struct Work {
    refine: RefineWorkspace,
    coll: CollisionWorkspace,
    lm_iterations: usize,
}

impl Ctx<'_> {
    /// LM on the pose from `q` (in place); true when the pose is reached.
    fn polish(&self, w: &mut Work, q: &mut [f64]) -> Result<bool> {
        let out = refine_unchecked(
            self.robot,
            self.goal,
            q,
            &self.refine,
            &mut w.refine,
            self.deadline,
        )?;
        w.lm_iterations += out.iterations;
        Ok(out.converged)
    }

    /// Whether `q` keeps the required clearance (parry3d distance queries; the answer is
    /// verified exactly at the end).
    fn clear(&self, w: &mut Work, q: &[f64]) -> bool {
        self.model.pose(self.robot, q, &mut w.coll);
        !self.model.collides(&mut w.coll, self.model.clearance())
    }

    fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Null-space repair of a reached pose in collision (redundant robots); true when `q`
    /// ends reached and clear.
    fn repair(&self, w: &mut Work, q: &mut [f64]) -> Result<bool> {
        let n = self.robot.dof();
        let rows = 6 * self.robot.end_effectors().len();
        if n <= rows {
            return Ok(false);
        }
        let mut g = vec![0.0; n];
        for _ in 0..self.cfg.repair_steps {
            if self.expired() {
                return Ok(false);
            }
            self.model.pose(self.robot, q, &mut w.coll);
            let Some(c) = self.model.closest(&mut w.coll, self.target) else {
                return Ok(true);
            };
            g.fill(0.0);
            self.model
                .add_gradient(self.robot, &w.coll, &c, 1.0, &mut g);
            let jac = self.robot.jacobian(q)?;
            let pinv = match jac.clone().pseudo_inverse(1e-9) {
                Ok(p) => p,
                Err(_) => return Ok(false),
            };
            let gv = DVector::from_column_slice(&g);
            let gn = &gv - &pinv * (&jac * &gv);
            let gain = gv.dot(&gn);
            if gain.is_nan() || gain <= 1e-12 {
                return Ok(false);
            }
            // First order: d grows by gain · s for the step s · gn.
            let need = self.target - c.distance + 0.25 * self.target.max(1e-9);
            let mut step = gn * (need / gain);
            let norm = step.norm();
            if norm > 0.5 {
                step *= 0.5 / norm;
            }
            for (v, s) in q.iter_mut().zip(step.iter()) {
                *v += s;
            }
            self.robot.clamp_to_limits(q);
            if !self.polish(w, q)? {
                return Ok(false);
            }
        }
        Ok(self.clear(w, q))
    }

    /// Tries the closed-form branches of `cf` for the goal's one full-pose target, nearest
    /// `start` first (joints with a range over 2π lifted nearest `start`); true with `q` set
    /// to the first one LM confirms and the clearance check passes, and the number of the
    /// sample of the 7R arm's sampled joint it came from (0 for a 6R arm).
    fn branches(
        &self,
        w: &mut Work,
        cf: &ClosedForm,
        start: &[f64],
        q: &mut [f64],
    ) -> Result<Option<usize>> {
        use crate::analytic::{AnalyticOptions, Lifts};
        let [t] = self.goal.targets.as_slice() else {
            return Ok(None);
        };
        if t.mode != crate::goal::GoalMode::FullPose || t.axis_tolerance.is_some() {
            return Ok(None);
        }
        let opts = AnalyticOptions {
            lifts: Lifts::Nearest,
            ..AnalyticOptions::default()
        };
        let (lo, hi) = (self.robot.lower(), self.robot.upper());
        let mut cands: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut try_set = |w: &mut Work,
                           sols: Vec<crate::analytic::AnalyticSolution>,
                           q: &mut [f64]|
         -> Result<bool> {
            cands.clear();
            for s in sols {
                let mut c = s.q;
                // Lift nearest the start where the range allows.
                for j in 0..c.len() {
                    let tau = std::f64::consts::TAU;
                    let k = ((start[j] - c[j]) / tau).round();
                    let v = c[j] + k * tau;
                    if v >= lo[j] && v <= hi[j] {
                        c[j] = v;
                    }
                }
                let d: f64 = c.iter().zip(start).map(|(a, b)| (a - b).powi(2)).sum();
                cands.push((d, c));
            }
            cands.sort_by(|a, b| a.0.total_cmp(&b.0));
            for (_, c) in &cands {
                if self.expired() {
                    return Ok(false);
                }
                if !self.clear(w, c) {
                    continue;
                }
                q.copy_from_slice(c);
                if self.polish(w, q)? && self.clear(w, q) {
                    return Ok(true);
                }
            }
            Ok(false)
        };
        match cf {
            ClosedForm::Six(ik) => {
                let set = ik.solve(&t.pose, &opts);
                Ok(try_set(w, set.solutions, q)?.then_some(0))
            }
            ClosedForm::Seven(ik) => {
                let j = ik.lock();
                let span = hi[j] - lo[j];
                for k in 0..self.cfg.branch_samples as u64 {
                    if self.expired() {
                        return Ok(None);
                    }
                    let v = if k == 0 {
                        start[j]
                    } else {
                        lo[j] + span * van_der_corput(k)
                    };
                    let set = ik.solve_at(&t.pose, v, &opts);
                    if try_set(w, set.solutions, q)? {
                        return Ok(Some(k as usize));
                    }
                }
                Ok(None)
            }
        }
    }

    /// LM from `q`, then the clearance check and, if needed, the repair; true when `q` is an
    /// answer.
    fn attempt(&self, w: &mut Work, q: &mut [f64]) -> Result<bool> {
        if !self.polish(w, q)? {
            return Ok(false);
        }
        if self.clear(w, q) {
            return Ok(true);
        }
        self.repair(w, q)
    }
}

/// The swarm's objective: the pose fitness plus the weighted clearance violation.
struct PenaltyObjective<'a, 'b> {
    pose: &'b PoseObjective<'a>,
    ctx: &'b Ctx<'a>,
}

struct PenaltyWorkspace {
    pose: PoseWorkspace,
    coll: CollisionWorkspace,
}

impl PenaltyObjective<'_, '_> {
    fn penalty(&self, ws: &mut CollisionWorkspace, x: &[f64]) -> f64 {
        let m = self.ctx.model;
        m.pose(self.ctx.robot, x, ws);
        match m.closest(ws, self.ctx.target) {
            None => 0.0,
            Some(c) => self.ctx.cfg.penalty_weight * (self.ctx.target - c.distance).min(1e6),
        }
    }
}

impl Objective for PenaltyObjective<'_, '_> {
    type Workspace = PenaltyWorkspace;

    fn dim(&self) -> usize {
        self.pose.dim()
    }
    fn lower(&self) -> &[f64] {
        self.pose.lower()
    }
    fn upper(&self) -> &[f64] {
        self.pose.upper()
    }
    fn workspace(&self) -> PenaltyWorkspace {
        PenaltyWorkspace {
            pose: self.pose.workspace(),
            coll: self.ctx.model.workspace(self.ctx.robot),
        }
    }
    fn evaluate(&self, ws: &mut PenaltyWorkspace, xs: &[f64], out: &mut [f64]) {
        self.pose.evaluate(&mut ws.pose, xs, out);
        let d = self.dim();
        for (x, o) in xs.chunks_exact(d).zip(out.iter_mut()) {
            *o += self.penalty(&mut ws.coll, x);
        }
    }
    fn goal_reached(&self, ws: &mut PenaltyWorkspace, x: &[f64], _f: f64) -> bool {
        self.pose.report(&mut ws.pose, x).success && {
            let m = self.ctx.model;
            m.pose(self.ctx.robot, x, &mut ws.coll);
            m.closest(&mut ws.coll, m.clearance()).is_none()
        }
    }
}

/// The memetic step: LM on the swarm's best, repaired when it lands in collision.
struct RepairPolish<'a, 'b> {
    ctx: &'b Ctx<'a>,
    work: &'b mut Work,
}

impl<'a, 'b> Polish<PenaltyObjective<'a, 'b>> for RepairPolish<'a, '_> {
    fn every(&self) -> Option<usize> {
        Some(self.ctx.cfg.polish_every)
    }
    fn polish(
        &mut self,
        obj: &PenaltyObjective<'a, 'b>,
        ws: &mut PenaltyWorkspace,
        x: &mut [f64],
    ) -> f64 {
        if self.ctx.attempt(self.work, x).is_err() {
            return f64::INFINITY;
        }
        let mut f = [0.0];
        obj.evaluate(ws, x, &mut f);
        f[0]
    }
}

/// Solves `goal` for `robot` keeping the clearance of `model`, with the tolerances, time
/// budget, start point (`near`) and LM constants of `solver`, from `seed`.
pub fn solve_collision_free(
    robot: &Robot,
    goal: &Goal,
    model: &CollisionModel,
    solver: &SolverConfig,
    cfg: &CollisionSolveConfig,
    seed: u64,
) -> Result<CollisionSolveReport> {
    let start = Instant::now();
    goal.check(robot)?;
    if let Some(near) = &solver.near {
        robot.check_joints(near)?;
    }
    let finite_ok = cfg.margin_fraction.is_finite()
        && cfg.margin_fraction >= 0.0
        && cfg.penalty_weight.is_finite()
        && cfg.penalty_weight > 0.0;
    if !finite_ok || cfg.swarm_size == 0 || cfg.polish_every == 0 || cfg.max_rounds == 0 {
        return Err(Error::InvalidConfig(
            "collision solver: margin_fraction ≥ 0, penalty_weight > 0, swarm_size, polish_every and max_rounds ≥ 1".into(),
        ));
    }
    let refine = solver.refine.check()?.with_tolerances(solver.tolerances)?;
    let deadline = solver
        .timeout_ms
        .map(|ms| start + Duration::from_secs_f64(ms * 1e-3));
    let ctx = Ctx {
        robot,
        goal,
        model,
        refine,
        cfg,
        target: model.clearance() + cfg.margin_fraction * robot.reach(),
        deadline,
    };
    let mut work = Work {
        refine: RefineWorkspace::new(robot),
        coll: model.workspace(robot),
        lm_iterations: 0,
    };
    let pose_obj = PoseObjective::new(
        robot,
        goal.clone(),
        solver.lambda_m_per_rad,
        solver.tolerances,
    )?;
    let mut q = solver.near.clone().unwrap_or_else(|| robot.middle());
    let start_q = q.clone();
    let mut found = false;
    let mut method = String::new();
    if cfg.algorithm == CollisionAlgorithm::Branches {
        if let Some(cf) = model.closed_form() {
            match ctx.branches(&mut work, cf, &start_q, &mut q)? {
                Some(k) => {
                    found = true;
                    method = match cf {
                        ClosedForm::Six(_) => "closed-form branch".into(),
                        ClosedForm::Seven(_) => format!("closed-form branch at sample {k}"),
                    };
                }
                None => q.copy_from_slice(&start_q),
            }
        }
    }
    if !found {
        found = ctx.attempt(&mut work, &mut q)?;
        if found {
            method = "lm from the start".into();
        }
    }
    let (mut iterations, mut evaluations, mut rounds) = (0usize, 0u64, 0usize);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = (robot.lower(), robot.upper());
    let mut best_q = q.clone();
    let hybrid = cfg.algorithm == CollisionAlgorithm::Hybrid;
    let mut swarm_rounds = 0usize;
    while !found && rounds < cfg.max_rounds && !ctx.expired() {
        rounds += 1;
        if hybrid && cfg.swarm_every > 0 && rounds % cfg.swarm_every == 0 {
            swarm_rounds += 1;
            let sc = crate::pso::SwarmConfig {
                swarm_size: cfg.swarm_size,
                iterations: cfg.swarm_iterations,
                max_time_ms: deadline.map(|d| {
                    (d.saturating_duration_since(Instant::now()).as_secs_f64() * 1e3).max(1e-3)
                }),
                ..solver.swarm.clone()
            };
            let obj = PenaltyObjective {
                pose: &pose_obj,
                ctx: &ctx,
            };
            let mut polish = RepairPolish {
                ctx: &ctx,
                work: &mut work,
            };
            let out = Swarm::new(sc.check()?).run(
                &obj,
                crate::seed::derive(seed, swarm_rounds as u64),
                &mut NoObserver,
                &mut polish,
            )?;
            iterations += out.iterations;
            evaluations += out.evaluations;
            q.copy_from_slice(&out.best);
            let mut pw = obj.workspace();
            if obj.goal_reached(&mut pw, &q, out.best_fitness) {
                found = true;
                method = format!("swarm round {swarm_rounds}");
                break;
            }
            continue;
        }
        // A seeded random start; the hybrid draws until the start itself is clear, so LM
        // begins in free space, near a collision-free branch.
        for draw in 0..if hybrid { cfg.start_draws.max(1) } else { 1 } {
            for (j, v) in q.iter_mut().enumerate() {
                *v = if hi[j] > lo[j] {
                    rng.random_range(lo[j]..=hi[j])
                } else {
                    lo[j]
                };
            }
            if !hybrid || draw + 1 == cfg.start_draws || ctx.clear(&mut work, &q) {
                break;
            }
        }
        found = ctx.attempt(&mut work, &mut q)?;
        if found {
            method = format!("lm restart {rounds}");
        } else {
            best_q.copy_from_slice(&q);
        }
    }
    if !found && rounds > 0 {
        q.copy_from_slice(&best_q);
    }
    let mut pws = pose_obj.workspace();
    let pr = pose_obj.report(&mut pws, &q);
    let clearance = model.check(robot, &q, &mut work.coll)?;
    let success = pr.success && clearance.collision_free;
    let stop = if success {
        StopReason::GoalReached
    } else if ctx.expired() {
        StopReason::Timeout
    } else {
        StopReason::AttemptsExhausted
    };
    let solve = SolveReport {
        joints: q,
        success,
        position_error: pr.position_error,
        orientation_error: pr.orientation_error,
        iterations,
        last_improvement: 0,
        refine_iterations: work.lm_iterations,
        evaluations: evaluations + work.lm_iterations as u64,
        time_us: start.elapsed().as_secs_f64() * 1e6,
        stop,
        algorithm: match cfg.algorithm {
            CollisionAlgorithm::Hybrid => crate::ik::Algorithm::Hybrid,
            CollisionAlgorithm::Lm => crate::ik::Algorithm::Lm,
            CollisionAlgorithm::Branches => crate::ik::Algorithm::Analytic,
        },
        seed,
        solutions: Vec::new(),
        method: if success { method } else { String::new() },
        searched_globally: false,
    };
    let mut rep = CollisionSolveReport {
        solve,
        clearance,
        solution_clearances: Vec::new(),
    };
    if solver.solutions != 1 {
        more_solutions(&ctx, &mut work, &pose_obj, solver, &start_q, seed, &mut rep)?;
    }
    Ok(rep)
}

/// Distinct collision-free solutions (`solver.solutions`, 0 = all that can be found), nearest
/// the start first by [`crate::ik::solutions::normalised_distance`]: a 6R arm in closed form
/// gets every branch (every lift into the limits when all are asked for, as without a
/// scene), each kept if it passes the exact clearance check; otherwise LM (with the clearance check and repair) from
/// the start and seeded random starts, kept when clear and distinct, until enough are found,
/// 300 starts in a row add nothing, 2000 starts or the time budget (the main answer first
/// among the candidates).
fn more_solutions(
    ctx: &Ctx<'_>,
    w: &mut Work,
    pose_obj: &PoseObjective<'_>,
    solver: &SolverConfig,
    start_q: &[f64],
    seed: u64,
    rep: &mut CollisionSolveReport,
) -> Result<()> {
    use crate::ik::solutions::{normalised_distance, same_solution, SolutionsConfig};
    let robot = ctx.robot;
    let scfg = SolutionsConfig::default();
    let want = (solver.solutions > 0).then_some(solver.solutions);
    let enough = |n: usize| want.is_some_and(|k| n >= k);
    let mut found: Vec<Vec<f64>> = Vec::new();
    let fits = matches!(ctx.goal.targets.as_slice(), [t]
        if t.mode == crate::goal::GoalMode::FullPose && t.axis_tolerance.is_none());
    match ctx.model.closed_form() {
        Some(ClosedForm::Six(ik)) if fits => {
            let lifts = if want.is_none() {
                crate::analytic::Lifts::All
            } else {
                crate::analytic::Lifts::Nearest
            };
            let opts = crate::analytic::AnalyticOptions {
                lifts,
                ..Default::default()
            };
            // Every clear branch (with every lift, as without a scene); the main answer is
            // one of them.
            let set = ik.solve(&ctx.goal.targets[0].pose, &opts);
            for s in set.solutions {
                if ctx.clear(w, &s.q) {
                    found.push(s.q);
                }
            }
        }
        _ => {
            if rep.solve.success {
                found.push(rep.solve.joints.clone());
            }
            let mut rng = ChaCha8Rng::seed_from_u64(crate::seed::derive(seed, u64::MAX));
            let (lo, hi) = (robot.lower(), robot.upper());
            let mut q = start_q.to_vec();
            let (mut attempts, mut since_new) = (0usize, 0usize);
            while !enough(found.len())
                && since_new < scfg.patience
                && attempts < scfg.max_attempts
                && !ctx.expired()
            {
                if attempts > 0 {
                    crate::lm::random_joints(&lo, &hi, &mut rng, &mut q);
                }
                attempts += 1;
                since_new += 1;
                if !ctx.attempt(w, &mut q)? || !robot.within_limits(&q) {
                    continue;
                }
                if found
                    .iter()
                    .any(|f| same_solution(robot, f, &q, scfg.distinct_threshold))
                {
                    continue;
                }
                since_new = 0;
                found.push(q.clone());
            }
        }
    }
    let mut pws = pose_obj.workspace();
    let mut kept: Vec<(f64, crate::ik::Solution, ClearanceReport)> = Vec::new();
    for q in found {
        let pr = pose_obj.report(&mut pws, &q);
        let c = ctx.model.check(robot, &q, &mut w.coll)?;
        // Verified exactly: only solutions reaching the pose and clear are returned.
        if pr.success && c.collision_free {
            kept.push((
                normalised_distance(robot, &q, start_q),
                crate::ik::Solution {
                    joints: q,
                    position_error: pr.position_error,
                    orientation_error: pr.orientation_error,
                },
                c,
            ));
        }
    }
    kept.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(k) = want {
        kept.truncate(k);
    }
    for (_, s, c) in kept {
        rep.solve.solutions.push(s);
        rep.solution_clearances.push(c);
    }
    Ok(())
}

/// One pose of [`track_collision_free`].
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionTrackPose {
    /// The pose's answer; `converged` means the pose reached **and** the clearance kept.
    pub pose: crate::ik::track::TrackPose,
    /// The exact clearance of `pose.q`.
    pub clearance: ClearanceReport,
}

/// Solves `goals` in order keeping the clearance of `model`: pose `i` is a collision-free solve
/// started at (`near`) the answer of pose `i − 1` (or `q_start`, or the middle of the limits),
/// with the budget of `solver` and a seed derived from `seed` per pose, so the branch nearest
/// the previous answer is preferred. A pose is continuous when it succeeded with a largest
/// joint step at most `max_step`; a failed pose keeps the previous answer as the next start.
#[allow(clippy::too_many_arguments)]
pub fn track_collision_free(
    robot: &Robot,
    goals: &[Goal],
    model: &CollisionModel,
    solver: &SolverConfig,
    cfg: &CollisionSolveConfig,
    max_step: f64,
    q_start: Option<&[f64]>,
    seed: u64,
) -> Result<Vec<CollisionTrackPose>> {
    if !(max_step.is_finite() && max_step > 0.0) {
        return Err(Error::InvalidConfig(format!(
            "track: max_step must be a finite number > 0, got {max_step}"
        )));
    }
    let mut prev: Option<Vec<f64>> = match q_start {
        Some(q) => {
            robot.check_joints_ignoring_limits(q)?;
            let mut q = q.to_vec();
            robot.clamp_to_limits(&mut q);
            Some(q)
        }
        None => None,
    };
    let mut out = Vec::with_capacity(goals.len());
    for (i, goal) in goals.iter().enumerate() {
        let sc = SolverConfig {
            near: prev.clone(),
            solutions: 1,
            ..solver.clone()
        };
        let seed = crate::seed::derive(seed, i as u64);
        let r = solve_collision_free(robot, goal, model, &sc, cfg, seed)?;
        let step = prev.as_ref().map_or(0.0, |p| {
            p.iter()
                .zip(&r.solve.joints)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        });
        let ok = r.solve.success;
        if ok {
            prev = Some(r.solve.joints.clone());
        }
        out.push(CollisionTrackPose {
            pose: crate::ik::track::TrackPose {
                q: r.solve.joints,
                converged: ok,
                position_error: r.solve.position_error,
                orientation_error: r.solve.orientation_error,
                step,
                continuous: ok && step <= max_step,
            },
            clearance: r.clearance,
        });
    }
    Ok(out)
}
