//! `swarmik solve --scene`: collision-free solves.

use crate::args::parse_joints;
use crate::cmd_solve::SolveArgs;
use crate::targets::goal_from_json;
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use std::process::ExitCode;
use swarmik::collision::{solve_collision_free, CollisionModel, CollisionSolveReport};
use swarmik::goal::Goal;
use swarmik::ik::solve::Solver;
use swarmik::Robot;

fn report_json(robot: &Robot, r: &CollisionSolveReport) -> Value {
    let mut v = serde_json::to_value(r).unwrap_or(Value::Null);
    if let Value::Object(m) = &mut v {
        m.insert("robot".into(), json!(robot.name()));
        m.insert("unit".into(), json!(robot.unit().symbol()));
        // Each solution carries its own clearance.
        if let Some(Value::Array(cs)) = m.remove("solution_clearances") {
            if let Some(Value::Array(sols)) = m.get_mut("solutions") {
                for (s, c) in sols.iter_mut().zip(cs) {
                    if let (Value::Object(s), Value::Object(c)) = (s, c) {
                        s.extend(c);
                    }
                }
            }
        }
    }
    v
}

/// Solves the target(s) of `a` keeping the clearance of `model`.
pub fn run(
    a: &SolveArgs,
    robot: &Robot,
    solver: &Solver,
    model: &CollisionModel,
) -> Result<ExitCode> {
    let cfg = a.collision.solve_config();
    if let Some(path) = &a.targets {
        let file =
            std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
        let mut lines = Vec::new();
        for (i, l) in std::io::BufReader::new(file).lines().enumerate() {
            let l = l.with_context(|| format!("{}: cannot read line {}", path.display(), i + 1))?;
            if !l.trim().is_empty() {
                lines.push((i + 1, l));
            }
        }
        let results: Vec<(usize, std::result::Result<CollisionSolveReport, String>)> = lines
            .par_iter()
            .map(|(n, l)| {
                let r = (|| -> Result<CollisionSolveReport> {
                    let v: Value = serde_json::from_str(l).context("malformed JSON")?;
                    let goal = goal_from_json(robot, &v)?;
                    let seed = swarmik::seed::derive(a.solver.seed, *n as u64);
                    Ok(solve_collision_free(
                        robot,
                        &goal,
                        model,
                        solver.config(),
                        &cfg,
                        seed,
                    )?)
                })();
                (*n, r.map_err(|e| format!("{e:#}")))
            })
            .collect();
        let stdout = std::io::stdout();
        let mut out = stdout.lock();
        let (mut all_ok, mut errors) = (true, 0usize);
        for (n, r) in &results {
            match r {
                Ok(r) => {
                    all_ok &= r.solve.success;
                    let mut v = report_json(robot, r);
                    if let Value::Object(m) = &mut v {
                        m.insert("line".into(), json!(n));
                    }
                    writeln!(out, "{}", serde_json::to_string(&v)?)?;
                }
                Err(e) => {
                    errors += 1;
                    eprintln!("error: {}: line {n}: {e}", path.display());
                    writeln!(out, "{}", json!({"line": n, "error": e}))?;
                }
            }
        }
        out.flush()?;
        return Ok(if errors > 0 {
            crate::output::exit(crate::output::EXIT_ERROR)
        } else if all_ok {
            ExitCode::SUCCESS
        } else {
            crate::output::exit(crate::output::EXIT_NOT_SOLVED)
        });
    }
    let goal: Goal = if let Some(j) = &a.target_joints {
        let q = parse_joints(robot, j, a.degrees, None).context("--target-joints")?;
        Goal::from_fk(robot, &q)?
    } else if let Some(p) = &a.target {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        let v: Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not valid JSON", p.display()))?;
        goal_from_json(robot, &v).with_context(|| format!("target in {}", p.display()))?
    } else {
        match robot.ideal_joints() {
            Some(q) => Goal::from_fk(robot, q)?,
            None => {
                bail!("give a target: --target-joints, --target FILE.json or --targets FILE.jsonl")
            }
        }
    };
    let r = solve_collision_free(robot, &goal, model, solver.config(), &cfg, a.solver.seed)?;
    if a.json {
        crate::outln!("{}", serde_json::to_string(&report_json(robot, &r))?)?;
    } else {
        print_human(robot, model, &r)?;
    }
    Ok(if r.solve.success {
        ExitCode::SUCCESS
    } else {
        crate::output::exit(crate::output::EXIT_NOT_SOLVED)
    })
}

fn print_human(robot: &Robot, model: &CollisionModel, r: &CollisionSolveReport) -> Result<()> {
    let s = &r.solve;
    crate::outln!(
        "robot {} ({} DOF, lengths in {}), algorithm {}",
        robot.name(),
        robot.dof(),
        robot.unit(),
        s.algorithm
    )?;
    crate::outln!("success: {}   stop: {}", s.success, s.stop)?;
    let js: Vec<String> = s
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
    crate::outln!("joints: {}", js.join(" "))?;
    for (k, e) in robot.end_effectors().iter().enumerate() {
        crate::outln!(
            "  {}: position error {:.3e} {}, orientation error {:.3e} rad",
            e.name,
            s.position_error[k],
            robot.unit(),
            s.orientation_error[k]
        )?;
    }
    match (&r.clearance.min_clearance, &r.clearance.closest_pair) {
        (Some(d), Some([a, b])) => crate::outln!(
            "collision free: {} (clearance {} {} required); min clearance {:.6} {} between `{a}` and `{b}`",
            r.clearance.collision_free,
            model.clearance(),
            robot.unit(),
            d,
            robot.unit()
        )?,
        _ => crate::outln!("collision free: {} (no pair checked)", r.clearance.collision_free)?,
    }
    crate::outln!(
        "LM iterations {}, swarm iterations {}, time {:.1} µs",
        s.refine_iterations,
        s.iterations,
        s.time_us
    )?;
    if !s.solutions.is_empty() {
        crate::outln!(
            "{} distinct collision-free solutions (revolute joints in degrees, prismatic in {}; min clearance):",
            s.solutions.len(),
            robot.unit()
        )?;
        for (sol, c) in s.solutions.iter().zip(&r.solution_clearances) {
            crate::outln!(
                "  {}  ({})",
                crate::cmd_solve::joints_text(robot, &sol.joints),
                c.min_clearance
                    .map_or_else(|| "no pair checked".to_string(), |d| format!("{d:.6}"))
            )?;
        }
    }
    Ok(())
}
