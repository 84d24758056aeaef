//! What MuPSO (a pure swarm, no gradient step) needs to reach the tolerances (1 µm, 1e-6 rad) on
//! the paper robots' ideal targets.
//!
//! For each robot and budget variant: 30 seeds (`swarmik::seed::derive(2020, i)`), target =
//! FK(ideal joints), the `mupso` preset with the variant's changes, `stop_on_goal`. Prints the
//! number of successes (judged by `PoseObjective::report`), the median and worst final fitness
//! (with the worst run's largest position error, robot unit, and orientation error, rad) and the
//! median number of iterations, and the distribution of one run's solve time (10th, 50th and
//! 90th percentile and the maximum over the 30 seeds, ms; each run is timed on its own thread,
//! runs going in parallel). With `MUPSO_BUDGET_VERBOSE=1` set, the final joints of every
//! failed run are printed too. The runs of a cell go in parallel (rayon); the figures
//! do not depend on the thread count.
//!
//! A variant is `default` (swarm 40, T = 3000, the preset's mutation constants) or tokens joined
//! by `+`: `sN` (swarm of N), `tN` (T = N), `kN` (aggressive mutation: stall_iterations N,
//! resample_fraction 0.8, sigma_scale 0.3). Variants are separated by commas, e.g.
//! `default,s100,t10000,k20,k100,s100+t10000`.
//!
//! ```text
//! cargo run --release -p swarmik --example mupso_budget [variant,variant,...] [robot...]
//! ```

use rayon::prelude::*;
use std::time::Instant;
use swarmik::goal::Goal;
use swarmik::ik::objective::{PoseObjective, DEFAULT_LAMBDA_M_PER_RAD};
use swarmik::pso::{NoObserver, NoPolish, Objective, Swarm, SwarmConfig};
use swarmik::Tolerances;

const SEEDS: u64 = 30;

fn config(variant: &str) -> Result<SwarmConfig, Box<dyn std::error::Error>> {
    let mut c = SwarmConfig {
        swarm_size: 40,
        iterations: 3000,
        stop_on_goal: true,
        ..SwarmConfig::default()
    }
    .with_preset("mupso")?;
    let aggressive = |c: &mut SwarmConfig, k: usize| {
        if let Some(m) = c.mutation.as_mut() {
            m.stall_iterations = k;
            m.resample_fraction = 0.8;
            m.sigma_scale = 0.3;
        }
    };
    if variant == "default" {
        return Ok(c);
    }
    for token in variant.split('+') {
        let (key, value) = token.split_at(1.min(token.len()));
        let n: usize = value
            .parse()
            .map_err(|_| format!("bad variant token `{token}` (expected sN, tN or kN)"))?;
        match key {
            "s" => c.swarm_size = n,
            "t" => c.iterations = n,
            "k" => aggressive(&mut c, n),
            _ => return Err(format!("bad variant token `{token}` (expected sN, tN or kN)").into()),
        }
    }
    Ok(c)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let variants: Vec<String> = match args.first() {
        Some(a) => a.split(',').map(str::to_string).collect(),
        None => vec!["default".into()],
    };
    let names: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        swarmik::model::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let verbose = std::env::var_os("MUPSO_BUDGET_VERBOSE").is_some();
    println!(
        "{:<18} {:<16} {:>7} {:>10} {:>10} {:>11} {:>10} {:>10} {:>27} {:>7}",
        "robot",
        "variant",
        "success",
        "median f",
        "worst f",
        "(pos unit,",
        "rad)",
        "median it",
        "solve ms p10/p50/p90/max",
        "wall s"
    );
    for name in &names {
        let robot = swarmik::model::builtin(name)?;
        let q = robot
            .ideal_joints()
            .ok_or_else(|| format!("robot `{name}` has no ideal joints"))?
            .to_vec();
        let goal = Goal::from_fk(&robot, &q)?;
        let obj = PoseObjective::new(
            &robot,
            goal,
            DEFAULT_LAMBDA_M_PER_RAD,
            Tolerances::default(),
        )?;
        for variant in &variants {
            let swarm = Swarm::new(config(variant)?.check()?);
            let t0 = Instant::now();
            type RunRow = (bool, f64, usize, f64, f64, Vec<f64>, f64);
            let runs: Vec<RunRow> = (0..SEEDS)
                .into_par_iter()
                .map(|i| {
                    let seed = swarmik::seed::derive(2020, i);
                    let out = swarm.run(&obj, seed, &mut NoObserver, &mut NoPolish)?;
                    let mut ws = obj.workspace();
                    let rep = obj.report(&mut ws, &out.best);
                    let ep = rep.position_error.iter().copied().fold(0.0, f64::max);
                    let er = rep.orientation_error.iter().copied().fold(0.0, f64::max);
                    Ok((
                        rep.success,
                        out.best_fitness,
                        out.iterations,
                        ep,
                        er,
                        out.best,
                        out.elapsed.as_secs_f64() * 1e3,
                    ))
                })
                .collect::<Result<_, swarmik::Error>>()?;
            let hits = runs.iter().filter(|r| r.0).count();
            let mut f: Vec<f64> = runs.iter().map(|r| r.1).collect();
            let worst = runs
                .iter()
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map_or((0.0, 0.0, 0.0), |r| (r.1, r.3, r.4));
            let mut it: Vec<f64> = runs.iter().map(|r| r.2 as f64).collect();
            let mut ms: Vec<f64> = runs.iter().map(|r| r.6).collect();
            ms.sort_by(f64::total_cmp);
            let pct = |p: f64| ms[((ms.len() - 1) as f64 * p).round() as usize];
            let times = format!(
                "{:.1}/{:.1}/{:.1}/{:.1}",
                pct(0.1),
                pct(0.5),
                pct(0.9),
                pct(1.0)
            );
            println!(
                "{:<18} {:<16} {:>4}/{SEEDS} {:>10.3e} {:>10.3e} {:>11.3e} {:>10.3e} {:>10.0} {:>27} {:>7.1}",
                name,
                variant,
                hits,
                median(&mut f),
                worst.0,
                worst.1,
                worst.2,
                median(&mut it),
                times,
                t0.elapsed().as_secs_f64()
            );
            if verbose {
                for (i, r) in runs.iter().enumerate().filter(|(_, r)| !r.0) {
                    let joints: Vec<String> = r.5.iter().map(|v| format!("{v:.4}")).collect();
                    println!(
                        "    seed {i}: f {:.3e}, joints [{}]",
                        r.1,
                        joints.join(", ")
                    );
                }
            }
        }
    }
    Ok(())
}
