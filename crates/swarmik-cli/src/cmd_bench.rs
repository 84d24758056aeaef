//! `swarmik bench ik`: the TRAC-IK protocol on the paper robots and URDF robots.

use crate::args::{load_robot_with, parse_list, RobotArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use swarmik::bench_ik::{make_cases, run_cases, write_cases_jsonl, BenchIkConfig, BenchIkReport};
use swarmik::goal::Goal;
use swarmik::ik::solve::{Solver, SolverConfig};

/// Arguments of `swarmik bench ik`.
#[derive(Args)]
pub struct BenchArgs {
    /// What to benchmark: `ik`.
    what: String,
    /// Robots (comma-separated built-in names or robot files; default: the six paper robots).
    #[arg(long)]
    robots: Option<String>,
    /// Also a URDF robot (with --base and --tip).
    #[arg(long)]
    urdf: Option<String>,
    /// URDF base link.
    #[arg(long)]
    base: Option<String>,
    /// URDF tip link(s).
    #[arg(long)]
    tip: Option<String>,
    /// Random targets per robot (TRAC-IK: 10000).
    #[arg(long, default_value_t = 10_000)]
    samples: usize,
    /// Tolerances to run (metres for position and radians for orientation alike).
    #[arg(long, default_value = "1e-5,1e-6")]
    tolerances: String,
    /// Time cap per solve in milliseconds.
    #[arg(long, default_value_t = 5.0)]
    cap_ms: f64,
    /// Algorithm to benchmark (default hybrid).
    #[arg(long, default_value = "hybrid")]
    algorithm: String,
    /// Master seed of the targets.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Override a solver constant, e.g. `--set refine.max_iterations=50` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Write the targets as JSON lines (metres) for bench/peers and exit.
    #[arg(long)]
    write_targets: Option<PathBuf>,
}

/// Runs the benchmark and prints a Markdown table.
pub fn run(a: BenchArgs) -> Result<ExitCode> {
    if a.what != "ik" {
        bail!("unknown benchmark `{}` (known: ik)", a.what);
    }
    if !(a.cap_ms.is_finite() && a.cap_ms > 0.0) {
        bail!("--cap-ms must be positive");
    }
    let mut robots = Vec::new();
    let names = a
        .robots
        .clone()
        .unwrap_or_else(|| swarmik::model::builtin_names().join(","));
    for n in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        robots.push(crate::args::load_robot(n)?);
    }
    if let Some(u) = &a.urdf {
        robots.push(load_robot_with(&RobotArgs {
            robot: u.clone(),
            base: a.base.clone(),
            tip: a.tip.clone(),
        })?);
    }
    if let Some(path) = &a.write_targets {
        let mut f = std::fs::File::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        for r in &robots {
            write_cases_jsonl(r, &make_cases(r, a.samples, a.seed), &mut f)?;
        }
        println!(
            "wrote {} targets per robot to {}",
            a.samples,
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let tols = parse_list(&a.tolerances, "--tolerances")?;
    println!("{}", BenchIkReport::table_header());
    for r in &robots {
        let cases = make_cases(r, a.samples, a.seed);
        for &tol in &tols {
            let cfg = BenchIkConfig {
                samples: a.samples,
                seed: a.seed,
                position_tolerance: tol,
                orientation_tolerance: tol,
                time_cap: Duration::from_secs_f64(a.cap_ms * 1e-3),
            };
            let mut overrides = toml::Table::new();
            swarmik::ik::solve::set_path(
                &mut overrides,
                "algorithm",
                toml::Value::String(a.algorithm.clone()),
            )?;
            for kv in &a.set {
                let (k, v) = crate::cmd_solve::split_setting(kv)?;
                swarmik::ik::solve::set_path(&mut overrides, k, v)?;
            }
            let mut sc = SolverConfig::from_overrides(overrides)?;
            sc.tolerances.position_m = tol;
            sc.tolerances.orientation_rad = tol;
            sc.timeout_ms = Some(a.cap_ms);
            let solver = Solver::new(sc)?;
            let mut i = 0u64;
            let rep = run_cases(
                r,
                &cases,
                &cfg,
                &format!("swarmik {}", a.algorithm),
                |robot, targets, _q0, _cap| {
                    i += 1;
                    let goal = Goal::full_pose(targets.to_vec());
                    match solver.solve_seeded(robot, &goal, swarmik::seed::derive(a.seed, i)) {
                        Ok(rep) => rep.joints,
                        Err(_) => robot.middle(),
                    }
                },
            )?;
            println!("{}", rep.table_row());
        }
    }
    Ok(ExitCode::SUCCESS)
}
