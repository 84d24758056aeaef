//! `swarmik solve`.

use crate::args::{load_robot_with, parse_joints, RobotArgs};
use crate::targets::goal_from_json;
use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::ExitCode;
use swarmik::goal::Goal;
use swarmik::ik::solve::{SolveReport, Solver, SolverConfig};

/// Arguments of `swarmik solve`.
#[derive(Args)]
pub struct SolveArgs {
    #[command(flatten)]
    pub(crate) robot: RobotArgs,
    /// Target = FK of these joints (flat order; radians, or degrees with --degrees).
    #[arg(long, allow_hyphen_values = true, group = "target_src")]
    pub(crate) target_joints: Option<String>,
    /// A JSON target file: {"poses": [4×4, ...]} or {"joints": [...]}.
    #[arg(long, group = "target_src")]
    pub(crate) target: Option<PathBuf>,
    /// A JSON-lines file of targets; one JSON result line per target, in input order.
    #[arg(long, group = "target_src")]
    pub(crate) targets: Option<PathBuf>,
    /// --target-joints are in degrees (revolute joints).
    #[arg(long)]
    pub(crate) degrees: bool,
    #[command(flatten)]
    pub(crate) solver: SolverArgs,
    #[command(flatten)]
    pub(crate) collision: crate::collision_args::CollisionArgs,
    /// Print JSON (always on with --targets).
    #[arg(long)]
    pub(crate) json: bool,
    /// Worker threads for --targets (default: all cores); the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

/// Solver options shared by `solve` and `track`.
#[derive(Args, Clone)]
pub struct SolverArgs {
    /// Algorithm: hybrid (default: swarm + Levenberg–Marquardt), lm, spso, pso1..pso13,
    /// mupso, mu-mldiw, mu-nldiw, ldiw, nldiw, mldiw (append -lit for w 0.9→0.4).
    #[arg(long)]
    pub algorithm: Option<String>,
    /// Swarm size.
    #[arg(long)]
    pub swarm: Option<usize>,
    /// Maximum swarm iterations T.
    #[arg(long)]
    pub iterations: Option<usize>,
    /// Random seed (results are bit-identical for the same seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// A TOML configuration file overriding any solver constant (see docs/solve.md).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override one constant, e.g. `--set swarm.velocity_clamp=0.1` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Position tolerance in metres (default 1e-6 = 1 µm).
    #[arg(long)]
    pub position_tolerance: Option<f64>,
    /// Orientation tolerance in radians (default 1e-6).
    #[arg(long)]
    pub orientation_tolerance: Option<f64>,
    /// Wall-time budget per solve, in milliseconds.
    #[arg(long)]
    pub timeout_ms: Option<f64>,
    /// Return up to K distinct solutions (a number, or `all`).
    #[arg(long)]
    pub solutions: Option<String>,
    /// Prefer the solution closest to these joints (flat order, radians / robot unit).
    #[arg(long, allow_hyphen_values = true)]
    pub near: Option<String>,
}

impl SolverArgs {
    /// Builds the solver configuration: defaults, then the config file, then `--set`, then flags.
    pub fn config(&self, robot: &swarmik::Robot) -> Result<SolverConfig> {
        let mut overrides = toml::Table::new();
        if let Some(path) = &self.config {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            overrides = toml::from_str(&text)
                .with_context(|| format!("malformed config file {}", path.display()))?;
        }
        for kv in &self.set {
            let (k, value) = split_setting(kv)?;
            swarmik::ik::solve::set_path(&mut overrides, k, value)?;
        }
        // The shorthand flags, each the same as one `--set` key.
        let flags = [
            ("algorithm", self.algorithm.clone().map(toml::Value::String)),
            (
                "swarm.swarm_size",
                self.swarm.map(|n| toml::Value::Integer(n as i64)),
            ),
            (
                "swarm.iterations",
                self.iterations.map(|n| toml::Value::Integer(n as i64)),
            ),
            (
                "tolerances.position_m",
                self.position_tolerance.map(toml::Value::Float),
            ),
            (
                "tolerances.orientation_rad",
                self.orientation_tolerance.map(toml::Value::Float),
            ),
            ("timeout_ms", self.timeout_ms.map(toml::Value::Float)),
        ];
        for (key, value) in flags {
            if let Some(v) = value {
                swarmik::ik::solve::set_path(&mut overrides, key, v)?;
            }
        }
        let flag =
            |t: &mut toml::Table, k: &str, v: toml::Value| swarmik::ik::solve::set_path(t, k, v);
        if let Some(s) = &self.solutions {
            let k: i64 = if s == "all" {
                0
            } else {
                let k: i64 = s
                    .parse()
                    .with_context(|| format!("--solutions `{s}`: expected a number or `all`"))?;
                if k < 1 {
                    bail!("--solutions must be at least 1 (or `all`), got {k}");
                }
                k
            };
            flag(&mut overrides, "solutions", toml::Value::Integer(k))?;
        }
        if let Some(n) = &self.near {
            let q = parse_joints(robot, n, false, false).context("--near")?;
            flag(
                &mut overrides,
                "near",
                toml::Value::Array(q.into_iter().map(toml::Value::Float).collect()),
            )?;
        }
        Ok(SolverConfig::from_overrides(overrides)?)
    }
}

/// Splits `KEY=VALUE`; the value is read as a TOML value (number, boolean, array, ...) or,
/// failing that, as a string.
pub fn split_setting(kv: &str) -> Result<(&str, toml::Value)> {
    let (k, v) = kv
        .split_once('=')
        .with_context(|| format!("--set `{kv}`: expected KEY=VALUE"))?;
    let value: toml::Value = toml::from_str::<toml::Table>(&format!("x = {v}"))
        .ok()
        .and_then(|mut t| t.remove("x"))
        .unwrap_or_else(|| toml::Value::String(v.to_string()));
    Ok((k.trim(), value))
}

/// One result as a JSON line.
pub fn report_json(robot: &swarmik::Robot, r: &SolveReport) -> Value {
    let mut v = serde_json::to_value(r).unwrap_or(Value::Null);
    if let Value::Object(m) = &mut v {
        m.insert("robot".into(), json!(robot.name()));
        m.insert("unit".into(), json!(robot.unit().symbol()));
    }
    v
}

/// Solves one target or a file of targets.
pub fn run(a: SolveArgs) -> Result<ExitCode> {
    let robot = load_robot_with(&a.robot)?;
    let cfg = a.solver.config(&robot)?;
    let model = a.collision.model(&a.robot, &robot)?;
    let solver = Solver::new(cfg)?;
    if let Some(model) = &model {
        return crate::cmd_solve_collision::run(&a, &robot, &solver, model);
    }
    if let Some(path) = &a.targets {
        if let Some(n) = a.threads {
            if n == 0 {
                bail!("--threads must be at least 1");
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()
                .context("cannot start the worker threads")?;
        }
        return crate::batch::solve_file(&robot, &solver, path, a.solver.seed);
    }
    let goal: Goal = if let Some(j) = &a.target_joints {
        let q = parse_joints(&robot, j, a.degrees, false).context("--target-joints")?;
        Goal::from_fk(&robot, &q)?
    } else if let Some(p) = &a.target {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let v: Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not valid JSON", p.display()))?;
        goal_from_json(&robot, &v).with_context(|| format!("target in {}", p.display()))?
    } else {
        match robot.ideal_joints() {
            Some(q) => Goal::from_fk(&robot, q)?,
            None => {
                bail!("give a target: --target-joints, --target FILE.json or --targets FILE.jsonl")
            }
        }
    };
    let r = solver.solve_seeded(&robot, &goal, a.solver.seed)?;
    if a.json {
        println!("{}", serde_json::to_string(&report_json(&robot, &r))?);
    } else {
        print_human(&robot, &r);
    }
    Ok(if r.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    })
}

fn print_human(robot: &swarmik::Robot, r: &SolveReport) {
    println!(
        "robot {} ({} DOF, lengths in {}), algorithm {}",
        robot.name(),
        robot.dof(),
        robot.unit(),
        r.algorithm
    );
    println!("success: {}   stop: {}", r.success, r.stop);
    let js: Vec<String> = r
        .joints
        .iter()
        .zip(robot.joints())
        .map(|(v, j)| match j.kind {
            swarmik::model::JointKind::Revolute => {
                format!("{}={:.6}°", j.name, v.to_degrees())
            }
            swarmik::model::JointKind::Prismatic => {
                format!("{}={:.6}{}", j.name, v, robot.unit())
            }
        })
        .collect();
    println!("joints: {}", js.join(" "));
    for (k, e) in robot.end_effectors().iter().enumerate() {
        println!(
            "  {}: position error {:.3e} {}, orientation error {:.3e} rad",
            e.name,
            r.position_error[k],
            robot.unit(),
            r.orientation_error[k]
        );
    }
    println!(
        "iterations {} (last improvement {}), evaluations {}, time {:.1} µs",
        r.iterations, r.last_improvement, r.evaluations, r.time_us
    );
    if r.solutions.len() > 1 {
        println!("{} distinct solutions:", r.solutions.len());
        for s in &r.solutions {
            println!(
                "  {:?}",
                s.joints
                    .iter()
                    .map(|v| (v * 1e6).round() / 1e6)
                    .collect::<Vec<_>>()
            );
        }
    }
}
