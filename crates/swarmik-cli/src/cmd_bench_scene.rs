//! `swarmik bench ik --scene`: the TRAC-IK protocol with obstacles and self-collision.

use crate::args::{load_robot_with, parse_list, RobotArgs};
use crate::cmd_bench::BenchArgs;
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use std::io::Write;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use swarmik::bench_ik::{write_cases_jsonl, BenchIkConfig};
use swarmik::collision::bench::{
    make_collision_free_cases, run_collision_cases, CollisionBenchReport,
};
use swarmik::collision::solve_collision_free;
use swarmik::goal::Goal;
use swarmik::ik::solve::SolverConfig;

/// Runs the collision benchmark on the one URDF robot of `a`.
pub fn run(a: &BenchArgs) -> Result<ExitCode> {
    if a.robots.is_some() {
        bail!("bench ik --scene runs one robot: give it with --urdf FILE --base LINK --tip LINK");
    }
    let Some(urdf) = &a.urdf else {
        bail!("bench ik --scene needs --urdf FILE --base LINK --tip LINK (a robot with collision geometry)");
    };
    let ra = RobotArgs {
        robot: urdf.clone(),
        base: a.base.clone(),
        tip: a.tip.clone(),
        lock: a.lock.clone(),
    };
    let robot = load_robot_with(&ra)?;
    let Some(model) = a.collision.model(&ra, &robot)? else {
        bail!("no collision model");
    };
    let cases = make_collision_free_cases(&robot, &model, a.samples, a.seed)?;
    if let Some(path) = &a.write_targets {
        let mut f = std::fs::File::create(path)
            .with_context(|| format!("cannot write {}", path.display()))?;
        write_cases_jsonl(&robot, &cases, &mut f)?;
        crate::outln!(
            "wrote {} collision-free targets to {}",
            cases.len(),
            path.display()
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    let ccfg = a.collision.solve_config();
    let label = format!("swarmik collision-{}", a.collision.collision_algorithm);
    crate::outln!("{}", CollisionBenchReport::table_header())?;
    for tol in parse_list(&a.tolerances, "--tolerances")? {
        let cfg = BenchIkConfig {
            samples: a.samples,
            seed: a.seed,
            position_tolerance: tol,
            orientation_tolerance: tol,
            time_cap: Duration::from_secs_f64(a.cap_ms * 1e-3),
        };
        let mut overrides = toml::Table::new();
        for kv in &a.set {
            let (k, v) = crate::cmd_solve::split_setting(kv)?;
            swarmik::ik::solve::set_path(&mut overrides, k, v)?;
        }
        let mut sc = SolverConfig::from_overrides(overrides)?;
        sc.tolerances.position_m = tol;
        sc.tolerances.orientation_rad = tol;
        sc.timeout_ms = Some(a.cap_ms);
        let solve = |i: usize, targets: &[swarmik::Frame]| {
            let goal = Goal::full_pose(targets.to_vec());
            let seed = swarmik::seed::derive(a.seed, i as u64 + 1);
            match solve_collision_free(&robot, &goal, &model, &sc, &ccfg, seed) {
                Ok(r) => (r.solve.joints, r.solve.success),
                Err(_) => (robot.middle(), false),
            }
        };
        let mut i = 0usize;
        let rep = run_collision_cases(&robot, &model, &cases, &cfg, &label, |_, t, _, _| {
            i += 1;
            solve(i - 1, t)
        })?;
        crate::outln!("{}", rep.table_row(model.clearance()))?;
        if a.cpu_time {
            // A second pass timed by this thread's CPU time, which other processes on the
            // machine do not inflate (wall times under load do). The kernel updates it at
            // scheduler ticks, so only the mean over the pass is meaningful.
            let t0 = thread_cpu_ns();
            let ok: usize = cases
                .iter()
                .enumerate()
                .map(|(k, c)| solve(k, &c.targets).1 as usize)
                .sum();
            let (Some(t0), Some(t1)) = (t0, thread_cpu_ns()) else {
                bail!("--cpu-time: this system does not report a thread's CPU time");
            };
            crate::outln!(
                "cpu time on one thread (second pass): mean {:.1} µs per solve ({ok} claimed successes)",
                t1.saturating_sub(t0) as f64 * 1e-3 / cases.len().max(1) as f64
            )?;
        }
        if let Some(path) = &a.write_answers {
            let mut f = std::fs::File::create(path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            for (k, q) in rep.joints.iter().enumerate() {
                writeln!(
                    f,
                    "{}",
                    serde_json::json!({"index": k, "joints": q, "claimed": rep.pose.results[k].success})
                )?;
            }
        }
        if a.batch {
            let start = Instant::now();
            let ok: usize = cases
                .par_iter()
                .enumerate()
                .map(|(k, c)| solve(k, &c.targets).1 as usize)
                .sum();
            let wall = start.elapsed().as_secs_f64();
            crate::outln!(
                "batch on {} threads: {} cases in {:.3} s = {:.0} solves/s ({} claimed successes)",
                rayon::current_num_threads(),
                cases.len(),
                wall,
                cases.len() as f64 / wall,
                ok
            )?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// This thread's CPU time in nanoseconds (Linux: `/proc/thread-self/schedstat`), or `None`.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}
