//! Times the closed form of a 7-joint arm with one joint swept (`docs/analytic.md`):
//!
//! ```text
//! cargo run --release -p swarmik --example analytic7 -- [TARGETS] [SAMPLES]
//! ```
//!
//! On `robots/urdf/panda7.urdf` (base_link → flange), for `TARGETS` random targets (FK of
//! random joints inside the limits, seed 0), the median time per target of every branch at
//! each of `SAMPLES` values of the swept joint (`AnalyticIk7::solve`, median of 5 calls, one
//! core), divided by `SAMPLES`: the time of all branches per sample. Also the mean number of
//! solutions per sample.

use rand::{Rng, SeedableRng};
use std::time::Instant;
use swarmik::analytic::{AnalyticIk7, AnalyticOptions, Sampling};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let targets: usize = args.get(1).map_or(Ok(300), |s| s.parse())?;
    let samples: usize = args.get(2).map_or(Ok(16), |s| s.parse())?;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/panda7.urdf");
    let robot = swarmik::model::urdf::from_file(path, "base_link", &["flange"])?;
    let ik = AnalyticIk7::new(&robot, None).map_err(|e| e.to_string())?;
    let opts = AnalyticOptions::default();
    let sampling = Sampling::Uniform(samples);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut per_sample = Vec::with_capacity(targets);
    let mut found = 0usize;
    for _ in 0..targets {
        let q: Vec<f64> = robot
            .joints()
            .iter()
            .map(|j| rng.random_range(j.lower..=j.upper))
            .collect();
        let pose = robot.fk(&q)?[0];
        let mut t = [0.0; 5];
        for x in &mut t {
            let s = Instant::now();
            std::hint::black_box(ik.solve(std::hint::black_box(&pose), &sampling, &opts));
            *x = s.elapsed().as_secs_f64() * 1e6;
        }
        found += ik
            .solve(&pose, &sampling, &opts)
            .iter()
            .map(|s| s.solutions.len())
            .sum::<usize>();
        t.sort_by(f64::total_cmp);
        per_sample.push(t[2] / samples as f64);
    }
    per_sample.sort_by(f64::total_cmp);
    println!(
        "panda7, joint `{}` swept over {samples} samples, {targets} targets: all branches per sample {:.2} µs median (p90 {:.2} µs), {:.2} solutions per sample",
        robot.joints()[ik.lock()].name,
        per_sample[targets / 2],
        per_sample[targets * 9 / 10],
        found as f64 / (targets * samples) as f64
    );
    Ok(())
}
