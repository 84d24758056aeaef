//! `swarmik solve`.

use crate::args::{listed_joints, parse_joints, RobotArgs};
use crate::targets::TargetRobots;
use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::{json, Value};
use std::io::{BufRead, Read};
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
    /// A JSON target file: {"poses": [4×4, ...]} or {"joints": [...]}; `-` reads standard input.
    #[arg(long, group = "target_src")]
    pub(crate) target: Option<PathBuf>,
    /// A JSON-lines file of targets (`-`: standard input), read and solved in batches; one JSON
    /// result line per target, in input order.
    #[arg(long, group = "target_src")]
    pub(crate) targets: Option<PathBuf>,
    /// --target-joints and --near are in degrees (revolute joints).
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
    /// Algorithm: hybrid (default: swarm + Levenberg–Marquardt), lm, analytic (closed form
    /// where the robot's family allows it, else hybrid), spso, pso1..pso13, mupso, mu-mldiw,
    /// mu-nldiw, ldiw, nldiw, mldiw (append -lit for w 0.9→0.4).
    #[arg(long)]
    pub algorithm: Option<String>,
    /// Swarm size.
    #[arg(long)]
    pub swarm: Option<u64>,
    /// Maximum swarm iterations T.
    #[arg(long)]
    pub iterations: Option<u64>,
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
    /// Return up to K distinct solutions (a number of at least 1, or `all`).
    #[arg(long)]
    pub solutions: Option<String>,
    /// Prefer the solution closest to these joints (flat order, radians, or degrees with
    /// --degrees, / robot unit).
    #[arg(long, allow_hyphen_values = true)]
    pub near: Option<String>,
    /// 7-joint arms: the closed form holds this joint at --sweep-samples values evenly spaced
    /// over its range and solves the 6-joint arm left at each (see docs/analytic.md).
    #[arg(long, value_name = "NAME")]
    pub sweep_joint: Option<String>,
    /// Number of values of --sweep-joint (default 16).
    #[arg(long, value_name = "K", requires = "sweep_joint")]
    pub sweep_samples: Option<u64>,
}

impl SolverArgs {
    /// Builds the solver configuration: defaults, then the config file, then `--set`, then flags
    /// (`degrees`: `--near` is in degrees for revolute joints).
    pub fn config(&self, robot: &swarmik::Robot, degrees: bool) -> Result<SolverConfig> {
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
                self.swarm.map(|n| integer("--swarm", n)).transpose()?,
            ),
            (
                "swarm.iterations",
                self.iterations
                    .map(|n| integer("--iterations", n))
                    .transpose()?,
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
            let v = if s == "all" {
                toml::Value::String("all".into())
            } else {
                let k: i128 = s
                    .parse()
                    .with_context(|| format!("--solutions `{s}`: expected a number or `all`"))?;
                if k < 1 {
                    bail!("--solutions must be at least 1 (or `all`), got {k}");
                }
                let k = i64::try_from(k)
                    .map_err(|_| anyhow::anyhow!("--solutions {k} is too large"))?;
                toml::Value::Integer(k)
            };
            flag(&mut overrides, "solutions", v)?;
        }
        if let Some(j) = &self.sweep_joint {
            flag(
                &mut overrides,
                "sweep.joint",
                toml::Value::String(j.clone()),
            )?;
            let k = integer("--sweep-samples", self.sweep_samples.unwrap_or(16))?;
            flag(&mut overrides, "sweep.samples", k)?;
        }
        if let Some(n) = &self.near {
            let q = parse_joints(robot, n, degrees, None).context("--near")?;
            flag(
                &mut overrides,
                "near",
                toml::Value::Array(q.into_iter().map(toml::Value::Float).collect()),
            )?;
        }
        Ok(SolverConfig::from_overrides(overrides)?)
    }
}

/// A count flag as a TOML integer, refusing what TOML cannot hold (above 2⁶³ − 1).
fn integer(flag: &str, n: u64) -> Result<toml::Value> {
    i64::try_from(n)
        .map(toml::Value::Integer)
        .map_err(|_| anyhow::anyhow!("{flag} {n} is too large"))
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
        let map = robot.joint_map();
        if map.has_locked() {
            // Every joint is listed, the locked ones at their values.
            let names: Vec<&str> = map
                .listed()
                .into_iter()
                .map(|i| map.joints()[i].joint.name.as_str())
                .collect();
            m.insert("joint_names".into(), json!(names));
            m.insert("joints".into(), json!(listed_joints(robot, &r.joints)));
            if let Some(Value::Array(sols)) = m.get_mut("solutions") {
                for (s, sol) in sols.iter_mut().zip(&r.solutions) {
                    if let Value::Object(s) = s {
                        s.insert("joints".into(), json!(listed_joints(robot, &sol.joints)));
                    }
                }
            }
        }
    }
    v
}

/// Opens `path` for reading; `-` is standard input.
pub fn open_input(path: &std::path::Path) -> Result<Box<dyn BufRead>> {
    if path.as_os_str() == "-" {
        return Ok(Box::new(std::io::stdin().lock()));
    }
    let f = std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(Box::new(std::io::BufReader::new(f)))
}

/// The name of an input in messages (`standard input` for `-`).
pub fn input_name(path: &std::path::Path) -> String {
    if path.as_os_str() == "-" {
        "standard input".into()
    } else {
        path.display().to_string()
    }
}

/// Solves one target or a file of targets.
pub fn run(a: SolveArgs) -> Result<ExitCode> {
    let robots = TargetRobots::load(&a.robot)?;
    let robot = robots.robot();
    let cfg = a.solver.config(robot, a.degrees)?;
    let model = a.collision.model(&a.robot, robot)?;
    let solver = Solver::new(cfg)?;
    if let Some(model) = &model {
        return crate::cmd_solve_collision::run(&a, robot, &solver, model);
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
        return crate::batch::solve_file(&robots, &solver, path, a.solver.seed);
    }
    let mut robot = std::borrow::Cow::Borrowed(robot);
    let goal: Goal = if let Some(j) = &a.target_joints {
        let q = parse_joints(&robot, j, a.degrees, None).context("--target-joints")?;
        Goal::from_fk(&robot, &q)?
    } else if let Some(p) = &a.target {
        let mut text = String::new();
        open_input(p)?
            .read_to_string(&mut text)
            .with_context(|| format!("cannot read {}", input_name(p)))?;
        let v: Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not valid JSON", input_name(p)))?;
        let (r, goal) = robots
            .goal(&v)
            .with_context(|| format!("target in {}", input_name(p)))?;
        robot = r;
        goal
    } else {
        match robot.ideal_joints() {
            Some(q) => Goal::from_fk(&robot, q)?,
            None => {
                bail!("give a target: --target-joints, --target FILE.json or --targets FILE.jsonl")
            }
        }
    };
    let r = robots
        .solver_for(&solver, &robot)
        .solve_seeded(&robot, &goal, a.solver.seed)?;
    if a.json {
        crate::outln!("{}", serde_json::to_string(&report_json(&robot, &r))?)?;
    } else {
        print_human(&robot, &r)?;
    }
    Ok(crate::output::exit(if r.success {
        crate::output::EXIT_OK
    } else {
        crate::output::EXIT_NOT_SOLVED
    }))
}

/// A duration in µs, ms or s, whichever reads best.
pub fn format_time_us(us: f64) -> String {
    if us < 1e3 {
        format!("{us:.1} µs")
    } else if us < 1e6 {
        format!("{:.2} ms", us * 1e-3)
    } else {
        format!("{:.2} s", us * 1e-6)
    }
}

/// A joint vector with units: degrees for revolute joints, the robot's unit for prismatic ones.
/// Every listed joint (locked ones at their values, mimic followers left out).
pub(crate) fn joints_text(robot: &swarmik::Robot, q: &[f64]) -> String {
    let map = robot.joint_map();
    listed_joints(robot, q)
        .iter()
        .zip(map.listed().into_iter().map(|i| &map.joints()[i].joint))
        .map(|(v, j)| match j.kind {
            swarmik::model::JointKind::Revolute => {
                format!("{}={:.6}°", j.name, v.to_degrees())
            }
            swarmik::model::JointKind::Prismatic => {
                format!("{}={:.6}{}", j.name, v, robot.unit())
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn print_human(robot: &swarmik::Robot, r: &SolveReport) -> Result<()> {
    crate::outln!(
        "robot {} ({} DOF, lengths in {}), algorithm {}",
        robot.name(),
        robot.dof(),
        robot.unit(),
        r.algorithm
    )?;
    if !r.method.is_empty() {
        crate::outln!("method: {}", r.method)?;
    }
    crate::outln!("success: {}   stop: {}", r.success, r.stop)?;
    crate::outln!("joints: {}", joints_text(robot, &r.joints))?;
    for (k, e) in robot.end_effectors().iter().enumerate() {
        crate::outln!(
            "  {}: position error {:.3e} {}, orientation error {:.3e} rad",
            e.name,
            r.position_error[k],
            robot.unit(),
            r.orientation_error[k]
        )?;
    }
    crate::outln!(
        "swarm iterations {} (last improvement {}), LM iterations {}, evaluations {}, time {}",
        r.iterations,
        r.last_improvement,
        r.refine_iterations,
        r.evaluations,
        format_time_us(r.time_us)
    )?;
    if r.solutions.len() > 1 {
        crate::outln!(
            "{} distinct solutions (revolute joints in degrees, prismatic in {}):",
            r.solutions.len(),
            robot.unit()
        )?;
        for s in &r.solutions {
            crate::outln!("  {}", joints_text(robot, &s.joints))?;
        }
    }
    Ok(())
}
