//! The `k` crate's `JacobianIkSolver` as a peer in the TRAC-IK-protocol benchmark
//! (`swarmik::bench_ik`): the same robots (the URDF files in `robots/urdf/`, loaded by k's own
//! URDF loader and by `swarmik::urdf`), the same random targets, the same independent check.
//!
//! ```text
//! cargo run -p swarmik --example bench_ik_k -- [--samples 10000] [--seed 0]
//!     [--pos-tol 1e-5] [--ori-tol 1e-5,1e-6] [--cap-ms 5] [--multiplier 1.0] [--max-try 100]
//!     [--robots articulated6_big,ur5,...] [--q0-offset 0]
//! ```
//!
//! The protocol starts every solve at the middle of the limits, which is a singular
//! configuration for most of these arms (a wrist singularity at q = 0); k's undamped step then
//! fails (`InverseMatrixError`) or does not converge. `--q0-offset x` adds `x` (rad, or m for prismatic
//! joints) to every joint of the start, clamped to the limits, to show k away from that
//! singularity — a departure from the protocol, marked in the solver column.
//!
//! (The dev profile already optimises k and nalgebra, which do all the timed work.)
//!
//! k has no time cap: its answers are timed and a late one counts as a failure (`late`).
//! k solves serial chains only, so the two-tip `dual_arm17` is reported as not applicable.

use k::nalgebra as kna;
use k::InverseKinematicsSolver;
use std::time::Duration;
use swarmik::bench_ik::{
    make_cases, run_cases, BenchIkConfig, BenchIkReport, URDF_ROBOTS as ROBOTS,
};

struct Args {
    samples: usize,
    seed: u64,
    pos_tol: f64,
    ori_tols: Vec<f64>,
    cap: Duration,
    multiplier: f64,
    max_try: usize,
    robots: Vec<String>,
    q0_offset: f64,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        samples: 10_000,
        seed: 0,
        pos_tol: 1e-5,
        ori_tols: vec![1e-5, 1e-6],
        cap: Duration::from_millis(5),
        multiplier: 1.0,
        max_try: 100,
        robots: ROBOTS.iter().map(|(n, _)| n.to_string()).collect(),
        q0_offset: 0.0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().ok_or(format!("{flag} needs a value"))?;
        let num = |v: &str| v.parse::<f64>().map_err(|e| format!("{flag}: {e}"));
        match flag.as_str() {
            "--samples" => a.samples = value.parse().map_err(|e| format!("{flag}: {e}"))?,
            "--seed" => a.seed = value.parse().map_err(|e| format!("{flag}: {e}"))?,
            "--pos-tol" => a.pos_tol = num(&value)?,
            "--ori-tol" => {
                a.ori_tols = value.split(',').map(num).collect::<Result<_, _>>()?;
            }
            "--cap-ms" => a.cap = Duration::from_secs_f64(num(&value)? * 1e-3),
            "--multiplier" => a.multiplier = num(&value)?,
            "--max-try" => a.max_try = value.parse().map_err(|e| format!("{flag}: {e}"))?,
            "--q0-offset" => a.q0_offset = num(&value)?,
            "--robots" => a.robots = value.split(',').map(str::to_string).collect(),
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(a)
}

/// A swarmik frame as an isometry of k's nalgebra version.
fn to_k_isometry(f: &swarmik::Frame) -> kna::Isometry3<f64> {
    let r = kna::Matrix3::new(
        f.x[0], f.y[0], f.z[0], f.x[1], f.y[1], f.z[1], f.x[2], f.y[2], f.z[2],
    );
    let rot = kna::Rotation3::from_matrix_unchecked(r);
    kna::Isometry3::from_parts(
        kna::Translation3::new(f.p[0], f.p[1], f.p[2]),
        kna::UnitQuaternion::from_rotation_matrix(&rot),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf");
    println!(
        "k JacobianIkSolver (multiplier {}, at most {} iterations); base `base_link`",
        args.multiplier, args.max_try
    );
    println!("{}", BenchIkReport::table_header());
    for name in &args.robots {
        let Some((_, tips)) = ROBOTS.iter().find(|(n, _)| n == name) else {
            return Err(format!("unknown robot {name}").into());
        };
        let path = format!("{dir}/{name}.urdf");
        let robot = swarmik::model::urdf::from_file(&path, "base_link", tips)?;
        for &ori in &args.ori_tols {
            let cfg = BenchIkConfig {
                samples: args.samples,
                seed: args.seed,
                position_tolerance: args.pos_tol,
                orientation_tolerance: ori,
                time_cap: args.cap,
            };
            let &[tip] = *tips else {
                println!(
                    "| {name} | k | – | {:.0e} | {ori:.0e} | – | n/a: k solves serial chains only | | | | |",
                    args.pos_tol
                );
                continue;
            };
            let chain = k::Chain::<f64>::from_urdf_file(&path)?;
            let end = chain
                .find_link(tip)
                .ok_or_else(|| format!("k: no link {tip}"))?;
            let arm = k::SerialChain::from_end(end);
            let k_names: Vec<String> = arm.iter_joints().map(|j| j.name.clone()).collect();
            let names: Vec<String> = robot.joints().iter().map(|j| j.name.clone()).collect();
            if k_names != names {
                return Err(
                    format!("joint order differs: k {k_names:?}, swarmik {names:?}").into(),
                );
            }
            let solver = k::JacobianIkSolver::new(args.pos_tol, ori, args.multiplier, args.max_try);
            let cases = make_cases(&robot, cfg.samples, cfg.seed);
            let label = if args.q0_offset == 0.0 {
                "k JacobianIk".to_string()
            } else {
                format!("k JacobianIk, q0 + {}", args.q0_offset)
            };
            let mut start = vec![0.0; robot.dof()];
            let report = run_cases(&robot, &cases, &cfg, &label, |r, targets, q0, _| {
                for (s, &v) in start.iter_mut().zip(q0) {
                    *s = v + args.q0_offset;
                }
                r.clamp_to_limits(&mut start);
                arm.set_joint_positions_clamped(&start);
                // On failure k restores the initial guess; either way, check what it holds.
                let _ = solver.solve(&arm, &to_k_isometry(&targets[0]));
                arm.joint_positions()
            })?;
            println!("{}", report.table_row());
        }
    }
    Ok(())
}
