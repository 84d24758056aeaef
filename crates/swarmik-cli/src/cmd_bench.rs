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
    /// What to benchmark: `ik` (success and time on random targets) or `budget` (how well each
    /// algorithm keeps its time budget; see docs/robustness.md).
    what: String,
    /// Robots (comma-separated built-in names, robot files, URDF or MJCF files with --base
    /// and --tip; default: the six paper robots).
    #[arg(long)]
    pub(crate) robots: Option<String>,
    /// Also a URDF robot (with --base and --tip).
    #[arg(long)]
    pub(crate) urdf: Option<String>,
    /// URDF base link.
    #[arg(long)]
    pub(crate) base: Option<String>,
    /// URDF tip link(s) (MJCF: bodies or `site:NAME`).
    #[arg(long)]
    pub(crate) tip: Option<String>,
    /// Hold joints at values on every robot: `NAME=VALUE[,NAME=VALUE...]` (radians / robot
    /// length unit).
    #[arg(long, value_name = "NAME=VALUE,...", allow_hyphen_values = true)]
    pub(crate) lock: Option<String>,
    /// Random targets per robot (TRAC-IK: 10000).
    #[arg(long, default_value_t = 10_000)]
    pub(crate) samples: usize,
    /// Tolerances to run (metres for position and radians for orientation alike).
    #[arg(long, default_value = "1e-5,1e-6")]
    pub(crate) tolerances: String,
    /// Time cap per solve in milliseconds.
    #[arg(long, default_value_t = 5.0)]
    pub(crate) cap_ms: f64,
    /// Algorithm to benchmark (default hybrid).
    #[arg(long, default_value = "hybrid")]
    pub(crate) algorithm: String,
    /// Master seed of the targets.
    #[arg(long, default_value_t = 0)]
    pub(crate) seed: u64,
    /// Override a solver constant, e.g. `--set refine.max_iterations=50` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) set: Vec<String>,
    /// Write the targets as JSON lines (metres) for bench/peers and exit (`-`: standard output).
    #[arg(long)]
    pub(crate) write_targets: Option<PathBuf>,
    /// Collision options: with --scene, targets are FK of collision-free joints and answers
    /// must keep the clearance (see docs/collision.md).
    #[command(flatten)]
    pub(crate) collision: crate::collision_args::CollisionArgs,
    /// With --scene: also solve the cases on every core at once and report solves per second.
    #[arg(long)]
    pub(crate) batch: bool,
    /// With --scene: also solve the cases a second time on one thread, timed by that thread's
    /// CPU time (not inflated by the load of other processes), and print the mean.
    #[arg(long)]
    pub(crate) cpu_time: bool,
    /// With --scene: write every returned joint vector (JSON lines) for bench/peers.
    #[arg(long)]
    pub(crate) write_answers: Option<PathBuf>,
    /// `bench budget`: the algorithms (comma-separated).
    #[arg(long, default_value = crate::cmd_bench_budget::DEFAULT_ALGORITHMS)]
    pub(crate) algorithms: String,
    /// `bench budget`: the budgets in milliseconds (comma-separated).
    #[arg(long, default_value = crate::cmd_bench_budget::DEFAULT_BUDGETS_MS)]
    pub(crate) budgets_ms: String,
    /// `bench budget`: solves per algorithm and budget.
    #[arg(long, default_value_t = 20)]
    pub(crate) repeats: usize,
}

/// Runs the benchmark and prints a Markdown table.
pub fn run(a: BenchArgs) -> Result<ExitCode> {
    if a.what == "budget" {
        return run_budget(&a);
    }
    if a.what != "ik" {
        bail!("unknown benchmark `{}` (known: ik, budget)", a.what);
    }
    if !(a.cap_ms.is_finite() && a.cap_ms > 0.0) {
        bail!("--cap-ms must be positive and finite, got {}", a.cap_ms);
    }
    if a.samples == 0 {
        bail!("--samples must be at least 1");
    }
    // A cap beyond what a Duration holds is no cap, in effect.
    let time_cap = swarmik::pso::config::duration_from_ms(a.cap_ms).unwrap_or(Duration::MAX);
    let tols = parse_list(&a.tolerances, "--tolerances")?;
    if let Some(t) = tols.iter().find(|t| **t <= 0.0) {
        bail!("--tolerances must be positive, got {t}");
    }
    let is_xml = |n: &str| {
        std::path::Path::new(n).is_file()
            && std::fs::read_to_string(n)
                .ok()
                .and_then(|t| swarmik::model::file_kind(&t, n).ok())
                .is_some_and(|k| k != swarmik::model::FileKind::Toml)
    };
    let any_xml = a
        .robots
        .as_deref()
        .is_some_and(|r| r.split(',').map(str::trim).any(is_xml));
    if a.write_targets.is_none()
        && a.urdf.is_none()
        && !any_xml
        && (a.base.is_some() || a.tip.is_some())
    {
        bail!("--base and --tip apply only with --urdf or a URDF/MJCF file in --robots");
    }
    if a.collision.scene.is_some() {
        return crate::cmd_bench_scene::run(&a);
    }
    let mut robots = Vec::new();
    let names = a
        .robots
        .clone()
        .unwrap_or_else(|| swarmik::model::builtin_names().join(","));
    let args = |robot: &str| RobotArgs {
        robot: robot.to_string(),
        base: a.base.clone(),
        tip: a.tip.clone(),
        lock: a.lock.clone(),
    };
    for n in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let r = if is_xml(n) {
            load_robot_with(&args(n))?
        } else {
            let r = crate::args::load_robot(n)?;
            match &a.lock {
                Some(l) => r.lock(&crate::args::parse_lock(l)?)?,
                None => r,
            }
        };
        robots.push(r);
    }
    if let Some(u) = &a.urdf {
        robots.push(load_robot_with(&args(u))?);
    }
    if let Some(path) = &a.write_targets {
        if path.as_os_str() == "-" {
            for r in &robots {
                let mut buf = Vec::new();
                write_cases_jsonl(r, &make_cases(r, a.samples, a.seed), &mut buf)?;
                std::io::Write::write_all(&mut std::io::stdout().lock(), &buf)
                    .map_err(|e| anyhow::Error::new(crate::output::OutputError(e)))?;
            }
            return Ok(ExitCode::SUCCESS);
        }
        let mut f = std::fs::File::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        for r in &robots {
            write_cases_jsonl(r, &make_cases(r, a.samples, a.seed), &mut f)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        std::io::Write::flush(&mut f)
            .with_context(|| format!("cannot write {}", path.display()))?;
        crate::outln!(
            "wrote {} targets per robot to {}",
            a.samples,
            path.display()
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    // Every option is checked, and every solver built, before the first line is printed.
    let mut runs = Vec::with_capacity(tols.len());
    for &tol in &tols {
        let cfg = BenchIkConfig {
            samples: a.samples,
            seed: a.seed,
            position_tolerance: tol,
            orientation_tolerance: tol,
            time_cap,
        };
        cfg.check()?;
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
        runs.push((cfg, Solver::new(sc)?));
    }
    crate::outln!("{}", BenchIkReport::table_header())?;
    for r in &robots {
        let cases = make_cases(r, a.samples, a.seed);
        for (cfg, solver) in &runs {
            let mut i = 0u64;
            let rep = run_cases(
                r,
                &cases,
                cfg,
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
            crate::outln!("{}", rep.table_row())?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `bench budget`: the robots of `--robots` (default `articulated6_big`), `--lock` applied.
fn run_budget(a: &BenchArgs) -> Result<ExitCode> {
    if a.collision.scene.is_some() || a.write_targets.is_some() || a.urdf.is_some() || a.batch {
        bail!("bench budget takes --robots, --lock, --algorithms, --budgets-ms, --repeats and --seed only");
    }
    let budgets = parse_list(&a.budgets_ms, "--budgets-ms")?;
    let names = a
        .robots
        .clone()
        .unwrap_or_else(|| "articulated6_big".into());
    let mut robots = Vec::new();
    for n in names.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        robots.push(load_robot_with(&RobotArgs {
            robot: n.to_string(),
            base: a.base.clone(),
            tip: a.tip.clone(),
            lock: a.lock.clone(),
        })?);
    }
    if robots.is_empty() {
        bail!("--robots is empty");
    }
    crate::cmd_bench_budget::run(&robots, &a.algorithms, &budgets, a.repeats, a.seed)
}
