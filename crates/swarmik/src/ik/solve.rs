//! The solve API: one [`Solver`] built from a checked [`SolverConfig`], solving IK goals for any
//! robot with the paper's swarms, Levenberg–Marquardt, or the hybrid of both (the default).
//!
//! * `hybrid` — rounds of LM from the start point (the `near` joints, or the middle of the
//!   limits) and seeded random restarts, each round followed by a small swarm whose global best
//!   is polished by LM every few iterations (memetic), until a verified solution, the time
//!   budget or the round budget; see `docs/solve.md` for the measurements behind the split.
//! * `lm` — LM with seeded random restarts.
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
    NoObserver, NoPolish, Objective, Observer, Polish, StopReason, Swarm, SwarmConfig, SwarmOutcome,
};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Settings of the hybrid algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HybridConfig {
    /// Polish the swarm's global best by LM every this many iterations.
    pub polish_every: usize,
    /// Largest number of rounds (each: LM restarts, then a memetic swarm).
    pub max_attempts: usize,
    /// LM starts per round (the first round's first start is the start point).
    pub lm_attempts: usize,
}

impl Default for HybridConfig {
    fn default() -> Self {
        HybridConfig {
            polish_every: 10,
            max_attempts: 100,
            lm_attempts: 200,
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
    /// Random restarts of `lm`.
    pub lm_restarts: usize,
    /// Orientation weight λ of the swarm's fitness, metres per radian.
    pub lambda_m_per_rad: f64,
    /// Success tolerances.
    pub tolerances: Tolerances,
    /// Wall-time budget per solve (milliseconds).
    pub timeout_ms: Option<f64>,
    /// Number of distinct solutions wanted (1; 0 = all that can be found).
    pub solutions: usize,
    /// Prefer solutions close to these joints.
    pub near: Option<Vec<f64>>,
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
            Algorithm::Hybrid => SwarmConfig {
                swarm_size: 20,
                iterations: 30,
                ..SwarmConfig::default()
            },
            Algorithm::Lm => SwarmConfig::default(),
            Algorithm::Swarm(p) => SwarmConfig::default().with_swarm_preset(p),
        };
        SolverConfig {
            algorithm,
            swarm,
            refine: RefineConfig::default(),
            hybrid: HybridConfig::default(),
            lm_restarts: 200,
            lambda_m_per_rad: DEFAULT_LAMBDA_M_PER_RAD,
            tolerances: Tolerances::default(),
            timeout_ms: None,
            solutions: 1,
            near: None,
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
    /// Orientation error per end-effector (rad; 0 for position-only targets).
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

    fn deadline(&self, start: Instant) -> Option<Instant> {
        self.cfg
            .timeout_ms
            .map(|ms| start + Duration::from_secs_f64(ms * 1e-3))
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
        if let Some(msg) = &self.invalid {
            return Err(Error::InvalidConfig(msg.clone()));
        }
        goal.check(robot)?;
        if let Some(near) = &self.cfg.near {
            robot.check_joints(near)?;
        }
        let obj = PoseObjective::new(
            robot,
            goal.clone(),
            self.cfg.lambda_m_per_rad,
            self.cfg.tolerances,
        )?;
        let mut ws = obj.workspace();
        let mut rep = match self.cfg.algorithm {
            Algorithm::Hybrid => self.hybrid(&obj, &mut ws, seed, start)?,
            Algorithm::Lm => self.lm(&obj, &mut ws, seed, start)?,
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
        rep.time_us = start.elapsed().as_secs_f64() * 1e6;
        Ok(rep)
    }

    fn report_from(
        &self,
        obj: &PoseObjective<'_>,
        ws: &mut PoseWorkspace,
        q: &[f64],
        seed: u64,
    ) -> SolveReport {
        let pr = obj.report(ws, q);
        SolveReport {
            joints: q.to_vec(),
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
            solutions: Vec::new(),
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
            let cand = self.report_from(obj, ws, &r.q, seed);
            if best
                .as_ref()
                .is_none_or(|(bf, b)| (cand.success && !b.success) || f < *bf)
            {
                best = Some((f, cand));
            }
            if best.as_ref().is_some_and(|(_, b)| b.success) {
                stop = StopReason::GoalReached;
                break;
            }
            // (b) A short memetic swarm: its global best is polished by LM every few
            // iterations, so LM starts from the swarm's best basin rather than a random point.
            let mut sc = self.cfg.swarm.clone();
            if let Some(d) = deadline {
                sc.max_time_ms = Some(remaining_ms(d));
            }
            let swarm = Swarm::new(sc.check()?);
            let out = swarm.run_with_workspace(
                obj,
                ws,
                crate::seed::derive(seed, 2 * round as u64 + 1),
                &mut NoObserver,
                &mut polish,
            )?;
            iterations += out.iterations;
            evaluations += out.evaluations;
            last_improvement = out.last_improvement;
            let cand = self.report_from(obj, ws, &out.best, seed);
            if best
                .as_ref()
                .is_none_or(|(bf, b)| (cand.success && !b.success) || out.best_fitness < *bf)
            {
                best = Some((out.best_fitness, cand));
            }
            if best.as_ref().is_some_and(|(_, b)| b.success) {
                stop = StopReason::GoalReached;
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

fn remaining_ms(d: Instant) -> u64 {
    (d.saturating_duration_since(Instant::now()).as_millis() as u64).max(1)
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
