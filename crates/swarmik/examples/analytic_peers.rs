//! Writes the closed-form benchmark's inputs and swarmik's own answers and times, for the peer
//! comparison `bench/peers/analytic_peers.py` (which runs this first, so both sides are
//! measured in one run):
//!
//! ```text
//! cargo run --release -p swarmik --example analytic_peers -- OUT_DIR [SAMPLES] [SEED] [ROBOTS]
//! ```
//!
//! For each robot (`ur5,articulated6_big,articulated6_small` by default, loaded from
//! `robots/urdf/NAME.urdf`), `OUT_DIR/NAME.json` holds the product-of-exponentials form in the
//! IK-Geo convention (`H`: joint axes, `P`: `p₀₁, p₁₂, …, p₆T` at `q = 0`, base frame), the
//! tool rotation at `q = 0`, the limits, and per target the pose, the joints that made it and
//! every solution swarmik's closed form returns. Timing per target (median over `REPEAT`
//! calls, one core): all branches (`AnalyticIk::solve`, each branch lifted once), all branches
//! with every lift inside the limits, one solution (`AnalyticIk::nearest`),
//! and the full `Solver` path (`--algorithm analytic`; the closed form is built once per robot).

use rand::{Rng, SeedableRng};
use serde_json::json;
use std::time::Instant;
use swarmik::analytic::{AnalyticIk, AnalyticOptions, Lifts};
use swarmik::goal::Goal;
use swarmik::{Algorithm, Solver};

const REPEAT: usize = 5;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_us(mut f: impl FnMut()) -> f64 {
    let mut t = [0.0; REPEAT];
    for x in &mut t {
        let s = Instant::now();
        f();
        *x = s.elapsed().as_secs_f64() * 1e6;
    }
    median(&mut t)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(
        args.get(1)
            .ok_or("usage: OUT_DIR [SAMPLES] [SEED] [ROBOTS]")?,
    );
    let samples: usize = args.get(2).map_or(Ok(1000), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let robots = args
        .get(4)
        .cloned()
        .unwrap_or_else(|| "ur5,articulated6_big,articulated6_small".into());
    std::fs::create_dir_all(&out)?;
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf");
    for name in robots.split(',') {
        let tip = if name == "ur5" { "tool0" } else { "tool" };
        let path = format!("{root}/{name}.urdf");
        let robot = swarmik::model::urdf::from_file(&path, "base_link", &[tip])?;
        let ik = AnalyticIk::new(&robot).map_err(|e| format!("{name}: {e}"))?;
        let chain = ik.chain();
        let mut p = vec![chain.p[0]];
        for i in 1..6 {
            p.push(chain.p[i] - chain.p[i - 1]);
        }
        p.push(chain.p_tool - chain.p[5]);
        let v3 = |v: &nalgebra::Vector3<f64>| vec![v[0], v[1], v[2]];
        let m3 = |m: &nalgebra::Matrix3<f64>| {
            (0..3)
                .map(|r| (0..3).map(|c| m[(r, c)]).collect::<Vec<_>>())
                .collect::<Vec<_>>()
        };
        let solver = Solver::with_algorithm(Algorithm::Analytic);
        let opts = AnalyticOptions::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (mut t_all, mut t_one, mut t_api) = (Vec::new(), Vec::new(), Vec::new());
        let mut t_branches = Vec::new();
        let once = AnalyticOptions {
            lifts: Lifts::Nearest,
            ..AnalyticOptions::default()
        };
        let mut targets = Vec::new();
        let middle = robot.middle();
        for _ in 0..samples {
            let q: Vec<f64> = robot
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            let pose = robot.fk(&q)?[0];
            let set = ik.solve(&pose, &opts);
            t_all.push(time_us(|| {
                std::hint::black_box(ik.solve(std::hint::black_box(&pose), &opts));
            }));
            t_branches.push(time_us(|| {
                std::hint::black_box(ik.solve(std::hint::black_box(&pose), &once));
            }));
            t_one.push(time_us(|| {
                std::hint::black_box(ik.nearest(std::hint::black_box(&pose), &middle));
            }));
            let goal = Goal::full_pose(vec![pose]);
            t_api.push(time_us(|| {
                std::hint::black_box(solver.solve(&robot, &goal).ok());
            }));
            targets.push(json!({
                "pose": pose.to_rows(),
                "q_true": q,
                "ours": set.solutions.iter().map(|s| s.q.clone()).collect::<Vec<_>>(),
                "continuum": set.continuum,
            }));
        }
        let doc = json!({
            "robot": name,
            "urdf": path,
            "tip": tip,
            "unit": robot.unit().symbol(),
            "family": ik.detected().label(),
            "H": chain.h.iter().map(v3).collect::<Vec<_>>(),
            "P": p.iter().map(v3).collect::<Vec<_>>(),
            "R_tool": m3(&chain.r_tool),
            "lower": robot.lower(),
            "upper": robot.upper(),
            "median_us": {
                "all_branches": median(&mut t_branches),
                "all_lifts": median(&mut t_all),
                "single": median(&mut t_one),
                "solver_api_single": median(&mut t_api),
            },
            "targets": targets,
        });
        std::fs::write(
            out.join(format!("{name}.json")),
            serde_json::to_string(&doc)?,
        )?;
        eprintln!("{name}: {samples} targets written");
    }
    Ok(())
}
