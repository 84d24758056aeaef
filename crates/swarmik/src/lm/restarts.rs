//! Levenberg–Marquardt with seeded random restarts ([`solve_lm`]), and partial restarts for
//! robots with several end-effectors.

// The loops below index several parallel arrays by joint; iterators would hide that.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::model::Robot;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

use super::config::ValidRefineConfig;
use super::refine::{outcome_at, refine_unchecked, RefineOutcome, RefineStop, RefineWorkspace};

/// The budget of [`solve_lm`]: attempts (the first from `q0`, then random restarts) and an
/// optional wall-clock limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LmBudget {
    /// Largest number of [`refine`](super::refine()) runs (≥ 1).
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
    /// Runs of [`refine`](super::refine()) started.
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
        robot.check_joints_ignoring_limits(q0)?;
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
    let tol = cfg.resolved_tolerances(robot);
    let (pos_tol, ori_tol) = (tol.position, tol.orientation);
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
        let out = refine_unchecked(robot, goal, &mut q, cfg, ws, deadline)?;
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
