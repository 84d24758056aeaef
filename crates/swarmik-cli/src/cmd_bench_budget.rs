//! `swarmik bench budget`: how well each algorithm keeps its time budget.
//!
//! Each algorithm solves an unreachable target (the FK of the middle of the limits moved ten
//! reaches along x) with every budget, its own stopping rules lifted (iterations, restarts,
//! rounds, evaluations), so only the budget can stop it. The wall time around each solve is
//! compared with the budget: a budget is kept when the solve returns within 10 % of it or
//! 50 µs, whichever is larger (issue 18's contract). Timings depend on the machine's load: this
//! is a benchmark, not a test.

use anyhow::{bail, Context, Result};
use std::process::ExitCode;
use std::time::Instant;
use swarmik::ik::solve::{Solver, SolverConfig};
use swarmik::{Goal, Robot, StopReason};

/// The default algorithms: the pure swarms' two kinds, the hybrid, LM and the gradient-free
/// peers.
pub const DEFAULT_ALGORITHMS: &str = "spso,mupso,hybrid,lm,robust-swarm,cma-es";

/// The default budgets, in milliseconds.
pub const DEFAULT_BUDGETS_MS: &str = "0.1,1,5,20";

/// The slack a kept budget allows: 10 % of the budget or 50 µs, whichever is larger.
pub fn slack_us(budget_us: f64) -> f64 {
    (0.1 * budget_us).max(50.0)
}

/// `algorithm`'s configuration with `budget_ms` as the only stop that can end a solve of an
/// unreachable target.
pub fn budget_config(algorithm: &str, budget_ms: f64) -> Result<SolverConfig> {
    let mut c = SolverConfig::for_algorithm(
        algorithm
            .parse()
            .with_context(|| format!("--algorithms: `{algorithm}`"))?,
    );
    c.timeout_ms = Some(budget_ms);
    c.swarm.iterations = 1 << 40;
    c.lm_restarts = 1 << 40;
    c.hybrid.max_attempts = 1 << 40;
    c.hybrid.global_rounds = 1 << 40;
    c.robust.max_evaluations = 1 << 60;
    c.cmaes.max_evaluations = 1 << 60;
    Ok(c)
}

/// An unreachable goal for `robot`: the middle pose moved ten reaches along x.
pub fn far_goal(robot: &Robot) -> Result<Goal> {
    let mut poses = robot.fk(&robot.middle())?;
    for p in &mut poses {
        p.p[0] += 10.0 * robot.reach().max(1.0);
    }
    Ok(Goal::full_pose(poses))
}

/// The value at quantile `q` (nearest rank) of sorted `v`.
fn quantile(v: &[f64], q: f64) -> f64 {
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[k - 1]
}

/// Runs `bench budget`: one table row per robot, algorithm and budget.
pub fn run(
    robots: &[Robot],
    algorithms: &str,
    budgets: &[f64],
    repeats: usize,
    seed: u64,
) -> Result<ExitCode> {
    if repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let algorithms: Vec<&str> = algorithms
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if algorithms.is_empty() {
        bail!("--algorithms is empty");
    }
    // Every option is checked, and every solver built, before the first line is printed.
    let mut solvers = Vec::new();
    for alg in &algorithms {
        for &b in budgets {
            if !(b.is_finite() && b > 0.0) {
                bail!("--budgets-ms must be positive, got {b}");
            }
            solvers.push((*alg, b, Solver::new(budget_config(alg, b)?)?));
        }
    }
    crate::outln!("| robot | algorithm | budget | runs | timeout stops | median | p90 | max | kept (±max(10 %, 50 µs)) |")?;
    crate::outln!("|---|---|---|---|---|---|---|---|---|")?;
    for robot in robots {
        let goal = far_goal(robot)?;
        for (alg, budget_ms, solver) in &solvers {
            let budget_us = budget_ms * 1e3;
            let mut times = Vec::with_capacity(repeats);
            let mut timeouts = 0usize;
            for k in 0..repeats {
                let t0 = Instant::now();
                let rep =
                    solver.solve_seeded(robot, &goal, swarmik::seed::derive(seed, k as u64))?;
                times.push(t0.elapsed().as_secs_f64() * 1e6);
                timeouts += usize::from(rep.stop == StopReason::Timeout);
            }
            times.sort_by(f64::total_cmp);
            let kept = times
                .iter()
                .filter(|&&t| (t - budget_us).abs() <= slack_us(budget_us))
                .count();
            crate::outln!(
                "| {} | {alg} | {} | {repeats} | {timeouts} | {} | {} | {} | {kept}/{repeats} |",
                robot.name(),
                crate::cmd_solve::format_time_us(budget_us),
                crate::cmd_solve::format_time_us(quantile(&times, 0.5)),
                crate::cmd_solve::format_time_us(quantile(&times, 0.9)),
                crate::cmd_solve::format_time_us(quantile(&times, 1.0)),
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
