//! The solve API: one [`Solver`] built from a checked [`SolverConfig`], solving IK goals for any
//! robot with the paper's swarms, Levenberg–Marquardt, or the hybrid of both (the default).
//!
//! * `hybrid` — LM from the start point (the `near` joints, or the middle of the limits) and
//!   seeded random restarts; if none succeeds, the robust swarm searches globally and its best
//!   is polished by LM; an unreachable target gets the closest pose found
//!   ([`SolveReport::searched_globally`]); see `docs/solve.md`.
//! * `lm` — LM with seeded random restarts.
//! * `robust-swarm` — swarmik's own robust swarm ([`crate::pso::robust`]): gradient-free,
//!   restarts with a doubling swarm and a covariance sampling phase.
//! * `cma-es` — IPOP-CMA-ES ([`crate::pso::cmaes`]), the gradient-free peer.
//! * any swarm preset (`spso`, `pso1`..`pso13`, `mupso`, ...) — the paper's algorithms,
//!   unchanged: a pure swarm, no gradient step.
//!
//! Not converging is a status ([`SolveReport::success`]), not an error.

use super::algorithm::Algorithm;
use super::objective::{PoseObjective, PoseWorkspace, DEFAULT_LAMBDA_M_PER_RAD};
use crate::error::{Error, Result};
use crate::goal::{Goal, Tolerances};
use crate::lm::{refine_unchecked, RefineConfig, RefineWorkspace, ValidRefineConfig};
use crate::model::Robot;
use crate::pso::{
    Cmaes, CmaesConfig, NoObserver, NoPolish, Objective, Observer, Polish, RobustConfig,
    RobustSwarm, StopReason, Swarm, SwarmConfig, SwarmOutcome,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of the hybrid algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HybridConfig {
    /// Polish a memetic swarm's global best by LM every this many iterations (the `Polish`
    /// hook; the hybrid's global round polishes the robust swarm's best once, at its end).
    pub polish_every: usize,
    /// Largest number of rounds (each: `lm_attempts` LM restarts; the first `global_rounds`
    /// of them followed by the robust swarm when the restarts fail).
    pub max_attempts: usize,
    /// LM starts per round (the first round's first start is the start point).
    pub lm_attempts: usize,
    /// Rounds whose LM restarts failed that then run the robust swarm (its best polished by
    /// LM); after these the best pose found is reported (`searched_globally`).
    pub global_rounds: usize,
}

impl Default for HybridConfig {
    fn default() -> Self {
        HybridConfig {
            polish_every: 10,
            max_attempts: 100,
            lm_attempts: 200,
            global_rounds: 1,
        }
    }
}

/// Everything that configures a [`Solver`]; every constant can be overridden from a TOML
/// table (see [`SolverConfig::from_overrides`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverConfig {
    /// The algorithm (`hybrid`, `lm` or a swarm preset; see [`Algorithm::names`]).
    pub algorithm: Algorithm,
    /// The swarm (for swarm presets and the hybrid).
    pub swarm: SwarmConfig,
    /// Levenberg–Marquardt constants (for `lm` and the hybrid).
    pub refine: RefineConfig,
    /// The hybrid's constants.
    pub hybrid: HybridConfig,
    /// The robust swarm (for `robust-swarm` and the hybrid's global search).
    #[serde(default)]
    pub robust: RobustConfig,
    /// IPOP-CMA-ES (for `cma-es`).
    #[serde(default)]
    pub cmaes: CmaesConfig,
    /// Random restarts of `lm`.
    pub lm_restarts: usize,
    /// Orientation weight λ of the swarm's fitness, metres per radian.
    pub lambda_m_per_rad: f64,
    /// Success tolerances.
    pub tolerances: Tolerances,
    /// Wall-time budget per solve (milliseconds).
    pub timeout_ms: Option<f64>,
    /// Number of distinct solutions wanted (default 1; 0 = all that can be found). In a TOML
    /// configuration "all" is spelled `solutions = "all"`; `solutions = 0` there is refused as
    /// ambiguous.
    #[serde(with = "solutions_count")]
    pub solutions: usize,
    /// Prefer solutions close to these joints.
    pub near: Option<Vec<f64>>,
    /// 7-joint arms: the closed form sweeps this joint (see `docs/analytic.md`), wherever it
    /// is tried (`analytic`, the hybrid's single solve, all solutions with the hybrid or LM).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<crate::analytic::Sweep>,
}

impl Default for SolverConfig {
    /// The defaults of the hybrid algorithm.
    fn default() -> Self {
        SolverConfig::for_algorithm(Algorithm::Hybrid)
    }
}

impl SolverConfig {
    /// The defaults for `algorithm` (the swarm preset's schedule for swarm algorithms; a
    /// 20-particle SPSO swarm of 30 iterations per round for the hybrid).
    pub fn for_algorithm(algorithm: Algorithm) -> SolverConfig {
        let swarm = match algorithm {
            Algorithm::Hybrid | Algorithm::Analytic => SwarmConfig {
                swarm_size: 20,
                iterations: 30,
                ..SwarmConfig::default()
            },
            Algorithm::Lm | Algorithm::RobustSwarm | Algorithm::CmaEs => SwarmConfig::default(),
            Algorithm::Swarm(p) => SwarmConfig::default().with_swarm_preset(p),
        };
        SolverConfig {
            algorithm,
            swarm,
            refine: RefineConfig::default(),
            hybrid: HybridConfig::default(),
            robust: RobustConfig::default(),
            cmaes: CmaesConfig::default(),
            lm_restarts: 200,
            lambda_m_per_rad: DEFAULT_LAMBDA_M_PER_RAD,
            tolerances: Tolerances::default(),
            timeout_ms: None,
            solutions: 1,
            near: None,
            sweep: None,
        }
    }

    /// The defaults for the table's `algorithm` (default `hybrid`), with every value of the
    /// table laid over them (nested tables merge key by key), e.g.
    /// `{algorithm = "pso7", swarm = {swarm_size = 60}}`.
    pub fn from_overrides(overrides: toml::Table) -> Result<SolverConfig> {
        let algorithm = match overrides.get("algorithm") {
            None => Algorithm::Hybrid,
            Some(toml::Value::String(s)) => s.parse()?,
            Some(v) => {
                return Err(Error::InvalidConfig(format!(
                    "`algorithm` must be a string, got {v}"
                )))
            }
        };
        let base = SolverConfig::for_algorithm(algorithm);
        let mut table = toml::Table::try_from(&base)
            .map_err(|e| Error::InvalidConfig(format!("cannot represent the defaults: {e}")))?;
        merge(&mut table, overrides);
        table
            .try_into()
            .map_err(|e: toml::de::Error| Error::InvalidConfig(e.message().to_string()))
    }
}

/// Lays `over` onto `base`, merging nested tables key by key.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Sets `a.b.c = value` in a TOML table, creating the intermediate tables.
pub fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<()> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or_else(|| Error::InvalidConfig(format!("empty key in `{path}`")))?;
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(x) => x,
            _ => {
                return Err(Error::InvalidConfig(format!(
                    "`{p}` in `{path}` is not a table"
                )))
            }
        };
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// One solution in a [`SolveReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Joint vector.
    pub joints: Vec<f64>,
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad).
    pub orientation_error: Vec<f64>,
}

/// The result of one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolveReport {
    /// Joint vector found (the best effort when `success` is false).
    pub joints: Vec<f64>,
    /// Every end-effector within the tolerances and every joint inside its limits (by FK).
    pub success: bool,
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad; reported for position-only targets too, which
    /// do not constrain it).
    pub orientation_error: Vec<f64>,
    /// Swarm iterations (summed over restarts).
    pub iterations: usize,
    /// Iteration of the last improvement of the swarm's global best (last run).
    pub last_improvement: usize,
    /// LM iterations (summed).
    pub refine_iterations: usize,
    /// Fitness evaluations of the swarm plus FK/Jacobian evaluations of LM.
    pub evaluations: u64,
    /// Wall time in microseconds.
    pub time_us: f64,
    /// Why the solve stopped.
    pub stop: StopReason,
    /// Algorithm used.
    pub algorithm: Algorithm,
    /// The seed.
    pub seed: u64,
    /// How the answer was found: `closed form: FAMILY` (see `docs/analytic.md`), or
    /// `numerical: REASON` when the closed form was asked for (`analytic`, or all solutions)
    /// but does not apply; empty otherwise.
    #[serde(skip_serializing_if = "String::is_empty", default)]
    pub method: String,
    /// The pose reported was searched for globally (the hybrid's robust swarm ran because LM
    /// restarts did not succeed): for an unreachable target, the closest pose found.
    #[serde(default)]
    pub searched_globally: bool,
    /// Distinct solutions when more than one was asked for (sorted; see `docs/solve.md`).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub solutions: Vec<Solution>,
}

/// A checked solver configuration, ready to solve any number of goals (from many threads).
///
/// Build it from its `Default` (the hybrid algorithm) with the builder methods, or from a
/// [`SolverConfig`] with [`Solver::new`]:
///
/// ```
/// use swarmik::{ik::Algorithm, Goal, Robot, Solver};
///
/// let robot = Robot::builtin("articulated6_big")?;
/// let goal = Goal::from_fk(&robot, &[0.3, 0.2, -0.5, 0.4, 0.6, 0.1])?;
/// let solver = Solver::default().timeout_ms(5.0).seed(7);
/// let sol = solver.solve(&robot, &goal)?;
/// assert!(sol.success);
///
/// // A pure swarm of the paper (it may stop short of 1 µm in 50 iterations).
/// let swarm = Solver::with_algorithm("mupso".parse()?).iterations(50);
/// let report = swarm.solve(&robot, &goal)?;
/// assert_eq!(report.algorithm, Algorithm::Swarm("mupso".parse()?));
/// # Ok::<(), swarmik::Error>(())
/// ```
///
/// A builder method given an invalid value (a negative time budget, say) does not panic: the
/// next `solve` returns the [`Error::InvalidConfig`] it caused.
#[derive(Debug, Clone)]
pub struct Solver {
    cfg: SolverConfig,
    refine: ValidRefineConfig,
    seed: u64,
    invalid: Option<String>,
}

impl Default for Solver {
    /// The hybrid algorithm with its defaults, and seed 0.
    fn default() -> Self {
        Solver {
            cfg: SolverConfig::default(),
            refine: ValidRefineConfig::default(),
            seed: 0,
            invalid: None,
        }
    }
}

impl Solver {
    /// Checks the configuration.
    pub fn new(cfg: SolverConfig) -> Result<Solver> {
        cfg.swarm.check()?;
        cfg.robust.check()?;
        cfg.cmaes.check()?;
        if let Some(t) = cfg.timeout_ms {
            if !(t.is_finite() && t > 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "timeout_ms must be positive, got {t}"
                )));
            }
        }
        if cfg.lm_restarts == 0
            || cfg.hybrid.max_attempts == 0
            || cfg.hybrid.polish_every == 0
            || cfg.hybrid.lm_attempts == 0
        {
            return Err(Error::InvalidConfig(
                "lm_restarts, hybrid.max_attempts, hybrid.lm_attempts and hybrid.polish_every must be at least 1".into(),
            ));
        }
        if let Some(sw) = &cfg.sweep {
            if sw.samples == 0 {
                return Err(Error::InvalidConfig(format!(
                    "sweep: samples must be at least 1 (joint `{}`)",
                    sw.joint
                )));
            }
        }
        let refine = cfg.refine.check()?.with_tolerances(cfg.tolerances)?;
        Ok(Solver {
            cfg,
            refine,
            seed: 0,
            invalid: None,
        })
    }

    /// The solver for `algorithm` with its defaults.
    pub fn with_algorithm(algorithm: Algorithm) -> Solver {
        Solver::default().algorithm(algorithm)
    }

    /// Applies `edit` to the configuration and checks it again; an invalid result is kept as
    /// the error the next solve returns.
    fn edited(mut self, edit: impl FnOnce(&mut SolverConfig)) -> Solver {
        edit(&mut self.cfg);
        match Solver::new(self.cfg.clone()) {
            Ok(s) => {
                self.refine = s.refine;
                self.invalid = None;
            }
            Err(e) => self.invalid = Some(e.to_string()),
        }
        self
    }

    /// The algorithm, with that algorithm's default swarm (set `swarm_size` and `iterations`
    /// after this).
    pub fn algorithm(self, algorithm: Algorithm) -> Solver {
        self.edited(|c| {
            c.swarm = SolverConfig::for_algorithm(algorithm).swarm;
            c.algorithm = algorithm;
        })
    }

    /// The wall-time budget of each solve, in milliseconds.
    pub fn timeout_ms(self, ms: f64) -> Solver {
        self.edited(|c| c.timeout_ms = Some(ms))
    }

    /// The success tolerances: position in metres, orientation in radians.
    pub fn tolerances(self, position_m: f64, orientation_rad: f64) -> Solver {
        self.edited(|c| {
            c.tolerances = Tolerances {
                position_m,
                orientation_rad,
            }
        })
    }

    /// The seed [`Solver::solve`] uses (default 0).
    pub fn seed(mut self, seed: u64) -> Solver {
        self.seed = seed;
        self
    }

    /// Prefer solutions close to these joints (and start LM there).
    pub fn near(self, q: Vec<f64>) -> Solver {
        self.edited(|c| c.near = Some(q))
    }

    /// The number of distinct solutions wanted (1 by default; 0 = all that can be found).
    pub fn solutions(self, k: usize) -> Solver {
        self.edited(|c| c.solutions = k)
    }

    /// Particles of the swarm.
    pub fn swarm_size(self, n: usize) -> Solver {
        self.edited(|c| c.swarm.swarm_size = n)
    }

    /// Iterations of the swarm (per round, for the hybrid).
    pub fn iterations(self, t: usize) -> Solver {
        self.edited(|c| c.swarm.iterations = t)
    }

    /// The configuration.
    pub fn config(&self) -> &SolverConfig {
        &self.cfg
    }

    fn refine_for(&self, _robot: &Robot) -> Result<ValidRefineConfig> {
        Ok(self.refine.clone())
    }

    /// The deadline of a solve started at `start`; `None` without a budget or for one too large
    /// for the clock (no budget, in effect).
    fn deadline(&self, start: Instant) -> Option<Instant> {
        self.cfg
            .timeout_ms
            .and_then(crate::pso::config::duration_from_ms)
            .and_then(|d| start.checked_add(d))
    }

    /// Solves `goal` for `robot` with the solver's seed ([`Solver::seed`]).
    pub fn solve(&self, robot: &Robot, goal: &Goal) -> Result<SolveReport> {
        self.solve_observed(robot, goal, self.seed, &mut NoObserver)
    }

    /// Solves `goal` for `robot` from `seed` (batches derive one per item with
    /// [`crate::seed::derive`]).
    pub fn solve_seeded(&self, robot: &Robot, goal: &Goal, seed: u64) -> Result<SolveReport> {
        self.solve_observed(robot, goal, seed, &mut NoObserver)
    }

    /// [`Solver::solve`] with an observer of the swarm iterations (swarm algorithms only).
    pub fn solve_observed<Ob: Observer>(
        &self,
        robot: &Robot,
        goal: &Goal,
        seed: u64,
        observer: &mut Ob,
    ) -> Result<SolveReport> {
        let start = Instant::now();
        let mut rep = self.solve_timed(robot, goal, seed, observer, start)?;
        // Stamped after the objective and the workspaces are dropped: the whole call.
        rep.time_us = start.elapsed().as_secs_f64() * 1e6;
        Ok(rep)
    }

    /// The body of [`Solver::solve_observed`]; `time_us` is set by the caller.
    fn solve_timed<Ob: Observer>(
        &self,
        robot: &Robot,
        goal: &Goal,
        seed: u64,
        observer: &mut Ob,
        start: Instant,
    ) -> Result<SolveReport> {
        if let Some(msg) = &self.invalid {
            return Err(Error::InvalidConfig(msg.clone()));
        }
        goal.check(robot)?;
        if self.cfg.algorithm != crate::ik::Algorithm::Lm {
            crate::pso::config::check_swarm_size(self.cfg.swarm.swarm_size, robot.dof())?;
        }
        if let Some(near) = &self.cfg.near {
            robot.check_joints(near)?;
        }
        let obj = PoseObjective::new(
            robot,
            goal.clone(),
            self.cfg.lambda_m_per_rad,
            self.cfg.tolerances,
        )?;
        // The closed form, where the robot's family allows it: for `analytic`, for all
        // solutions with the hybrid or LM, and as the default single solve's first try.
        let mut method = String::new();
        let alg = self.cfg.algorithm;
        let one = self.cfg.solutions == 1;
        let closed_form_all = !one
            && (alg == Algorithm::Analytic
                || (self.cfg.solutions == 0 && matches!(alg, Algorithm::Hybrid | Algorithm::Lm)));
        if let Some(sw) = &self.cfg.sweep {
            if closed_form_all || (one && matches!(alg, Algorithm::Analytic | Algorithm::Hybrid)) {
                match self.closed_form_swept(&obj, sw, seed)? {
                    Ok(rep) if alg == Algorithm::Analytic || !one || rep.success => {
                        return Ok(rep);
                    }
                    Ok(_) => {}
                    Err(why) => method = why,
                }
            }
        } else if one && matches!(alg, Algorithm::Analytic | Algorithm::Hybrid) {
            match self.closed_form_single(&obj, seed) {
                // The hybrid takes the closed form's answer only when it meets the tolerances.
                Ok(rep) if alg == Algorithm::Analytic || rep.success => {
                    return Ok(rep);
                }
                Ok(_) => {}
                Err(why) if alg == Algorithm::Analytic => method = why,
                Err(_) => {}
            }
        }
        let mut ws = obj.workspace();
        if closed_form_all && self.cfg.sweep.is_none() {
            match crate::analytic::solve_goal(robot, goal, crate::analytic::Lifts::All) {
                Ok((det, set)) if !set.solutions.is_empty() => {
                    return Ok(self.closed_form_report(&obj, &mut ws, det, set, seed));
                }
                Ok((det, _)) => {
                    method = format!(
                        "numerical: the closed form ({}) finds no solution inside the limits",
                        det.label()
                    )
                }
                Err(why) => method = format!("numerical: {why}"),
            }
        }
        let mut rep = match alg {
            Algorithm::Hybrid | Algorithm::Analytic => self.hybrid(&obj, &mut ws, seed, start)?,
            Algorithm::Lm => self.lm(&obj, &mut ws, seed, start)?,
            Algorithm::RobustSwarm | Algorithm::CmaEs => {
                let out = self.global(&obj, &mut ws, seed, start)?;
                let mut rep = self.report_from(&obj, &mut ws, &out.best, seed);
                absorb(&mut rep, &out);
                rep.stop = out.stop;
                rep
            }
            Algorithm::Swarm(_) => {
                let mut sc = self.cfg.swarm.clone();
                if let Some(d) = self.deadline(start) {
                    sc.max_time_ms = Some(remaining_ms(d));
                }
                let swarm = Swarm::new(sc.check()?);
                let out = swarm.run_with_workspace(&obj, &mut ws, seed, observer, &mut NoPolish)?;
                let mut rep = self.report_from(&obj, &mut ws, &out.best, seed);
                absorb(&mut rep, &out);
                rep.stop = out.stop;
                rep
            }
        };
        if self.cfg.solutions != 1 {
            rep.solutions = self.more_solutions(&obj, &mut ws, &rep, seed, start)?;
        }
        rep.method = method;
        Ok(rep)
    }

    fn report_from(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        q: &[f64],
        seed: u64,
    ) -> SolveReport {
        self.report_of(obj.report(ws, q), q.to_vec(), seed)
    }

    /// The report of joint vector `q` with its errors `pr`, nothing counted yet.
    fn report_of(&self, pr: super::objective::PoseReport, q: Vec<f64>, seed: u64) -> SolveReport {
        SolveReport {
            joints: q,
            success: pr.success,
            position_error: pr.position_error,
            orientation_error: pr.orientation_error,
            iterations: 0,
            last_improvement: 0,
            refine_iterations: 0,
            evaluations: 0,
            time_us: 0.0,
            stop: StopReason::AttemptsExhausted,
            algorithm: self.cfg.algorithm,
            seed,
            method: String::new(),
            searched_globally: false,
            solutions: Vec::new(),
        }
    }

    /// The closed form's solution nearest the start point (the `near` joints, or the middle
    /// of the limits): each joint at its lift nearest the start, the branches in the order of
    /// the normalised distance ([`crate::ik::solutions::normalised_distance`], the plain
    /// distance breaking ties), only the nearest polished. `Err` says why the numerical path
    /// is taken (the report's `method`).
    fn closed_form_single(
        &self,
        obj: &PoseObjective<'_>,
        seed: u64,
    ) -> std::result::Result<SolveReport, String> {
        let robot = obj.robot();
        let (ik, pose) = crate::analytic::applicable(robot, obj.goal())
            .map_err(|w| format!("numerical: {w}"))?;
        let reference = self.start_point(robot);
        let near = ik.nearest_to(
            pose,
            &reference,
            &crate::analytic::AnalyticOptions::default(),
            |q| {
                let plain: f64 = q.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum();
                (
                    crate::ik::solutions::normalised_distance(robot, q, &reference),
                    plain,
                )
            },
        );
        let det = ik.detected();
        let Some(sol) = near.solution else {
            return Err(format!(
                "numerical: the closed form ({}) finds no solution inside the limits",
                det.label()
            ));
        };
        let mut single = crate::kinematics::FkWorkspace::new(robot);
        let mut poses = vec![crate::Frame::IDENTITY; robot.end_effectors().len()];
        let pr = obj.report_in(&mut single, &mut poses, &sol.q);
        let mut rep = self.report_of(pr, sol.q, seed);
        rep.stop = if rep.success {
            StopReason::GoalReached
        } else {
            StopReason::AttemptsExhausted
        };
        rep.evaluations = near.candidates as u64;
        rep.method = closed_form_method(det, near.continuum);
        Ok(rep)
    }

    /// The closed form of a 7-joint arm with `sweep`'s joint held at its samples: every
    /// branch of every sample, nearest the start point first ([`Solver::closed_form_report`]).
    /// The inner `Err` says why the numerical path is taken; an unknown joint is an error.
    fn closed_form_swept(
        &self,
        obj: &PoseObjective<'_>,
        sweep: &crate::analytic::Sweep,
        seed: u64,
    ) -> Result<std::result::Result<SolveReport, String>> {
        use crate::analytic::{AnalyticIk7, AnalyticOptions, AnalyticSet, Sampling};
        let robot = obj.robot();
        let Some(j) = robot.joints().iter().position(|x| x.name == sweep.joint) else {
            let names: Vec<&str> = robot.joints().iter().map(|x| x.name.as_str()).collect();
            return Err(Error::InvalidConfig(format!(
                "sweep: no joint `{}` (the joints are: {})",
                sweep.joint,
                names.join(", ")
            )));
        };
        let pose = match crate::analytic::full_pose_target(obj.goal()) {
            Ok(p) => p,
            Err(why) => return Ok(Err(format!("numerical: {why}"))),
        };
        let ik = match AnalyticIk7::new(robot, Some(j)) {
            Ok(ik) => ik,
            Err(why) => return Ok(Err(format!("numerical: sweeping `{}`: {why}", sweep.joint))),
        };
        let det = ik.detected();
        let sets = ik.solve(
            pose,
            &Sampling::Uniform(sweep.samples),
            &AnalyticOptions::default(),
        );
        let mut set = AnalyticSet::default();
        for s in sets {
            set.continuum |= s.continuum;
            set.branches += s.solutions.len();
            set.solutions.extend(s.solutions);
        }
        set.candidates = set.branches;
        let how = format!("`{}` swept over {} samples", sweep.joint, sweep.samples);
        if set.solutions.is_empty() {
            return Ok(Err(format!(
                "numerical: the closed form ({}, {how}) finds no solution inside the limits",
                det.label()
            )));
        }
        let mut ws = obj.workspace();
        let mut rep = self.closed_form_report(obj, &mut ws, det, set, seed);
        rep.method = format!("{}, {how}", rep.method);
        Ok(Ok(rep))
    }

    /// The report of a closed-form solve: every solution, nearest the start point first (by
    /// the normalised distance of [`crate::ik::solutions::normalised_distance`]).
    fn closed_form_report(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        det: crate::analytic::Detected,
        set: crate::analytic::AnalyticSet,
        seed: u64,
    ) -> SolveReport {
        let robot = obj.robot();
        let reference = self.start_point(robot);
        // Lifts of one branch (q ± 2π) tie in the wrap-aware distance; the plain distance
        // then puts the lift nearest the reference first.
        let plain =
            |q: &[f64]| -> f64 { q.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum() };
        let mut sols: Vec<(f64, f64, Vec<f64>)> = set
            .solutions
            .into_iter()
            .map(|s| {
                let d = crate::ik::solutions::normalised_distance(robot, &s.q, &reference);
                (d, plain(&s.q), s.q)
            })
            .collect();
        sols.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut rep = self.report_from(obj, ws, &sols[0].2, seed);
        rep.stop = if rep.success {
            StopReason::GoalReached
        } else {
            StopReason::AttemptsExhausted
        };
        rep.evaluations = set.candidates as u64;
        rep.method = closed_form_method(det, set.continuum);
        if self.cfg.solutions != 1 {
            let k = if self.cfg.solutions == 0 {
                sols.len()
            } else {
                self.cfg.solutions.min(sols.len())
            };
            for (_, _, q) in sols.into_iter().take(k) {
                let pr = obj.report(ws, &q);
                rep.solutions.push(Solution {
                    joints: q,
                    position_error: pr.position_error,
                    orientation_error: pr.orientation_error,
                });
            }
        }
        rep
    }

    /// One run of the robust swarm (`cma-es`: of IPOP-CMA-ES) within the time budget.
    fn global(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        seed: u64,
        start: Instant,
    ) -> Result<SwarmOutcome> {
        let ms = self.deadline(start).map(remaining_ms);
        if self.cfg.algorithm == Algorithm::CmaEs {
            let mut c = self.cfg.cmaes.clone();
            c.max_time_ms = ms.or(c.max_time_ms);
            Cmaes::new(c)?.run_with_workspace(obj, ws, seed)
        } else {
            let mut c = self.cfg.robust.clone();
            c.max_time_ms = ms.or(c.max_time_ms);
            RobustSwarm::new(c)?.run_with_workspace(obj, ws, seed)
        }
    }

    fn start_point(&self, robot: &Robot) -> Vec<f64> {
        self.cfg.near.clone().unwrap_or_else(|| robot.middle())
    }

    fn lm(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        seed: u64,
        start: Instant,
    ) -> Result<SolveReport> {
        let robot = obj.robot();
        let rc = self.refine_for(robot)?;
        let budget = crate::lm::LmBudget {
            max_attempts: self.cfg.lm_restarts,
            time_limit: self
                .deadline(start)
                .map(|d| d.saturating_duration_since(Instant::now())),
        };
        let q0 = self.start_point(robot);
        let r = crate::lm::solve_lm(robot, obj.goal(), Some(&q0), &rc, seed, &budget)?;
        let mut rep = self.report_from(obj, ws, &r.q, seed);
        rep.refine_iterations = r.iterations;
        rep.evaluations = r.iterations as u64;
        rep.stop = match (rep.success, r.stop) {
            (true, _) => StopReason::GoalReached,
            (false, crate::lm::LmStop::TimeLimit) => StopReason::Timeout,
            (false, _) => StopReason::AttemptsExhausted,
        };
        Ok(rep)
    }

    fn hybrid(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        seed: u64,
        start: Instant,
    ) -> Result<SolveReport> {
        let robot = obj.robot();
        let rc = self.refine_for(robot)?;
        let deadline = self.deadline(start);
        let h = &self.cfg.hybrid;
        let mut polish = LmPolish {
            robot,
            goal: obj.goal(),
            cfg: rc.clone(),
            ws: RefineWorkspace::new(robot),
            every: h.polish_every,
            deadline,
            iterations: 0,
        };
        let q0 = self.start_point(robot);
        let mut best: Option<(f64, SolveReport)> = None;
        let (mut iterations, mut evaluations, mut last_improvement) = (0usize, 0u64, 0usize);
        let mut stop = StopReason::AttemptsExhausted;
        let mut searched_globally = false;
        for round in 0..h.max_attempts {
            if deadline.is_some_and(|d| Instant::now() >= d) {
                stop = StopReason::Timeout;
                break;
            }
            // (a) LM from the start point (first round) and from seeded random restarts.
            let budget = crate::lm::LmBudget {
                max_attempts: h.lm_attempts,
                time_limit: deadline.map(|d| d.saturating_duration_since(Instant::now())),
            };
            let start_q = (round == 0).then_some(q0.as_slice());
            let lm_seed = crate::seed::derive(seed, 2 * round as u64);
            let r = crate::lm::solve_lm_with(
                robot,
                obj.goal(),
                start_q,
                &rc,
                lm_seed,
                &budget,
                &mut polish.ws,
            )?;
            polish.iterations += r.iterations;
            let f = fitness(obj, ws, &r.q);
            keep_better(&mut best, f, self.report_from(obj, ws, &r.q, seed));
            if best.as_ref().is_some_and(|(_, b)| b.success) {
                stop = StopReason::GoalReached;
                break;
            }
            // (b) LM restarts failed: the robust swarm searches globally, its best is polished
            // by LM (kept only if that lowers the fitness).
            if round >= h.global_rounds {
                continue;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                stop = StopReason::Timeout;
                break;
            }
            let mut rc2 = self.cfg.robust.clone();
            rc2.max_time_ms = deadline.map(remaining_ms).or(rc2.max_time_ms);
            let out = RobustSwarm::new(rc2)?.run_with_workspace(
                obj,
                ws,
                crate::seed::derive(seed, 2 * round as u64 + 1),
            )?;
            iterations += out.iterations;
            evaluations += out.evaluations;
            last_improvement = out.last_improvement;
            searched_globally = true;
            let mut q = out.best.clone();
            let mut fq = out.best_fitness;
            if polish.run(&mut q).is_ok() {
                let fp = fitness(obj, ws, &q);
                if fp < fq || obj.report(ws, &q).success {
                    fq = fp;
                } else {
                    q.copy_from_slice(&out.best);
                }
            } else {
                q.copy_from_slice(&out.best);
            }
            keep_better(&mut best, fq, self.report_from(obj, ws, &q, seed));
            if best.as_ref().is_some_and(|(_, b)| b.success) {
                stop = StopReason::GoalReached;
                break;
            }
            if deadline.is_some_and(|d| Instant::now() >= d) {
                stop = StopReason::Timeout;
                break;
            }
            if round + 1 >= h.global_rounds {
                break;
            }
        }
        let mut rep = match best {
            Some((_, r)) => r,
            None => self.report_from(obj, ws, &q0, seed),
        };
        if !rep.success && stop == StopReason::GoalReached {
            stop = StopReason::AttemptsExhausted;
        }
        rep.stop = stop;
        rep.iterations = iterations;
        rep.last_improvement = last_improvement;
        rep.refine_iterations = polish.iterations;
        rep.evaluations = evaluations + polish.iterations as u64;
        rep.searched_globally = searched_globally;
        Ok(rep)
    }

    fn more_solutions(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        first: &SolveReport,
        seed: u64,
        start: Instant,
    ) -> Result<Vec<Solution>> {
        let robot = obj.robot();
        let rc = self.refine_for(robot)?;
        let scfg = crate::ik::solutions::SolutionsConfig {
            max_solutions: (self.cfg.solutions > 0).then_some(self.cfg.solutions),
            time_limit: self
                .deadline(start)
                .map(|d| d.saturating_duration_since(Instant::now())),
            ..Default::default()
        };
        let set = crate::ik::solutions::find_solutions(
            robot,
            obj.goal(),
            self.cfg.near.as_deref(),
            &rc,
            &scfg,
            seed,
        )?;
        let mut out: Vec<Solution> = Vec::new();
        for s in set.solutions {
            let pr = obj.report(ws, &s.q);
            if pr.success {
                out.push(Solution {
                    joints: s.q,
                    position_error: pr.position_error,
                    orientation_error: pr.orientation_error,
                });
            }
        }
        // The main answer is always among the solutions (it may come from the swarm).
        if first.success
            && !out.iter().any(|s| {
                crate::ik::solutions::same_solution(
                    robot,
                    &s.joints,
                    &first.joints,
                    scfg.distinct_threshold,
                )
            })
            && self.cfg.solutions != out.len()
        {
            out.push(Solution {
                joints: first.joints.clone(),
                position_error: first.position_error.clone(),
                orientation_error: first.orientation_error.clone(),
            });
        }
        Ok(out)
    }
}

/// The report's `method` for a closed-form answer.
fn closed_form_method(det: crate::analytic::Detected, continuum: bool) -> String {
    format!(
        "closed form: {}{}",
        det.label(),
        if continuum {
            " (singular: a continuum, one representative per branch)"
        } else {
            ""
        }
    )
}

/// The hybrid's rule for its best answer so far: a success beats a failure, otherwise the
/// lower fitness wins.
fn keep_better(best: &mut Option<(f64, SolveReport)>, f: f64, cand: SolveReport) {
    if best
        .as_ref()
        .is_none_or(|(bf, b)| (cand.success && !b.success) || f < *bf)
    {
        *best = Some((f, cand));
    }
}

/// The time left until `d`, in milliseconds (fractions kept: the swarm honours sub-millisecond
/// budgets); at least one nanosecond, so that a spent budget stops the swarm after its
/// initial evaluation.
fn remaining_ms(d: Instant) -> f64 {
    (d.saturating_duration_since(Instant::now()).as_secs_f64() * 1e3).max(1e-6)
}

fn fitness(obj: &PoseObjective<'_>, ws: &mut PoseWorkspace, q: &[f64]) -> f64 {
    let mut f = [0.0];
    obj.evaluate(ws, q, &mut f);
    f[0]
}

fn absorb(rep: &mut SolveReport, out: &SwarmOutcome) {
    rep.iterations += out.iterations;
    rep.last_improvement = out.last_improvement;
    rep.evaluations += out.evaluations;
}

/// The memetic step: LM on the swarm's global best.
struct LmPolish<'a> {
    robot: &'a Robot,
    goal: &'a Goal,
    cfg: ValidRefineConfig,
    ws: RefineWorkspace,
    every: usize,
    deadline: Option<Instant>,
    iterations: usize,
}

impl LmPolish<'_> {
    fn run(&mut self, q: &mut [f64]) -> Result<bool> {
        let out = refine_unchecked(
            self.robot,
            self.goal,
            q,
            &self.cfg,
            &mut self.ws,
            self.deadline,
        )?;
        self.iterations += out.iterations;
        Ok(out.converged)
    }
}

impl<'o> Polish<PoseObjective<'o>> for LmPolish<'_> {
    fn every(&self) -> Option<usize> {
        Some(self.every)
    }

    fn polish(&mut self, obj: &PoseObjective<'o>, ws: &mut PoseWorkspace, x: &mut [f64]) -> f64 {
        match self.run(x) {
            Ok(_) => fitness(obj, ws, x),
            Err(_) => f64::INFINITY,
        }
    }
}

/// `solutions` in a configuration file: a count of at least 1, or `"all"` (0 in memory).
mod solutions_count {
    use serde::{de, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(n: &usize, s: S) -> Result<S::Ok, S::Error> {
        if *n == 0 {
            s.serialize_str("all")
        } else {
            s.serialize_u64(*n as u64)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
        struct Count;
        impl de::Visitor<'_> for Count {
            type Value = usize;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number of solutions of at least 1, or \"all\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<usize, E> {
                match usize::try_from(v) {
                    Ok(0) => Err(E::custom(
                        "solutions = 0 is ambiguous: give a count of at least 1, or \"all\"",
                    )),
                    Ok(n) => Ok(n),
                    Err(_) => Err(E::custom(format!(
                        "solutions must be at least 1 (or \"all\"), got {v}"
                    ))),
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<usize, E> {
                match i64::try_from(v) {
                    Ok(v) => self.visit_i64(v),
                    Err(_) => Err(E::custom(format!("solutions = {v} is too large"))),
                }
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<usize, E> {
                if v == "all" {
                    Ok(0)
                } else {
                    Err(E::custom(format!(
                        "solutions must be a number or \"all\", got \"{v}\""
                    )))
                }
            }
        }
        d.deserialize_any(Count)
    }
}
