//! Success rate and timing of Levenberg–Marquardt with random restarts on the paper robots.
//!
//! For each built-in robot: `N` (default 1000) joint vectors drawn uniformly inside the limits
//! (seeded), target = their FK (full pose, every end-effector), start at the middle of the
//! limits, restarts under a 5 ms cap. Success = 1 µm and 1e-6 rad on every end-effector and
//! inside the limits, checked by FK. Each solve is repeated `LM_RATE_REPEATS` times (default 3)
//! with the same seed and the fastest run is kept, to filter out preemption on a shared
//! machine; `LM_RATE_ATTEMPTS=k` replaces the time cap by a cap of `k` attempts.
//!
//! ```text
//! cargo run --release -p swarmik --example lm_rate [N] [robot...]
//! ```

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};
use swarmik::goal::Goal;
use swarmik::lm::{solve_lm_with, LmBudget, RefineConfig, RefineWorkspace};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = match args.first() {
        Some(a) => a.parse()?,
        None => 1000,
    };
    let names: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        swarmik::model::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let cfg = RefineConfig::default().check()?;
    // LM_RATE_ATTEMPTS=k replaces the 5 ms cap by an attempt cap (deterministic, immune to a
    // loaded machine).
    let budget = match std::env::var("LM_RATE_ATTEMPTS") {
        Ok(k) => LmBudget {
            max_attempts: k.parse()?,
            time_limit: None,
        },
        Err(_) => LmBudget {
            max_attempts: usize::MAX,
            time_limit: Some(Duration::from_millis(5)),
        },
    };
    let repeats: usize = match std::env::var("LM_RATE_REPEATS") {
        Ok(r) => r.parse()?,
        Err(_) => 3,
    };
    println!(
        "{:<20} {:>8} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9}",
        "robot", "success", "mean ms", "median ms", "p99 ms", "max ms", "attempts", "iters"
    );
    for name in names {
        let robot = swarmik::model::builtin(&name)?;
        let (lo, hi) = (robot.lower(), robot.upper());
        let tol_p = cfg.position_tolerance(&robot);
        let mut rng = ChaCha8Rng::seed_from_u64(2020);
        let mut ws = RefineWorkspace::new(&robot);
        let mut times = Vec::with_capacity(n);
        let mut ok = 0;
        let mut attempts = 0;
        let mut iters = 0;
        let mut q = vec![0.0; robot.dof()];
        for i in 0..n {
            for j in 0..q.len() {
                q[j] = lo[j] + (hi[j] - lo[j]) * rng.random::<f64>();
            }
            let goal = Goal::from_fk(&robot, &q)?;
            // Best of `repeats` identical runs: the same seed gives the same work, so the
            // fastest run is the one least disturbed by other processes.
            let mut best: Option<(f64, swarmik::lm::LmReport)> = None;
            for _ in 0..repeats {
                let t = Instant::now();
                let rep = solve_lm_with(&robot, &goal, None, &cfg, i as u64, &budget, &mut ws)?;
                let ms = t.elapsed().as_secs_f64() * 1e3;
                if best.as_ref().is_none_or(|(b, _)| ms < *b) {
                    best = Some((ms, rep));
                }
            }
            let Some((ms, rep)) = best else {
                return Err("LM_RATE_REPEATS must be at least 1".into());
            };
            times.push(ms);
            // Independent check.
            let poses = robot.fk(&rep.q)?;
            let good = robot.within_limits(&rep.q)
                && poses.iter().zip(&goal.targets).all(|(p, t)| {
                    let (ep, eo) = swarmik::kinematics::pose_errors(p, &t.pose);
                    ep <= tol_p && eo <= 1e-6
                });
            if good != rep.converged {
                eprintln!(
                    "{name}: sample {i}: report says {} but FK says {good}",
                    rep.converged
                );
            }
            if !good && std::env::var_os("LM_RATE_VERBOSE").is_some() {
                eprintln!(
                    "{name}: sample {i} failed: {:?} after {} attempts, {:?}, errors {:?} {:?}",
                    rep.stop, rep.attempts, rep.elapsed, rep.position_error, rep.orientation_error
                );
            }
            ok += good as usize;
            attempts += rep.attempts;
            iters += rep.iterations;
        }
        times.sort_by(f64::total_cmp);
        let mean = times.iter().sum::<f64>() / n as f64;
        let pct = |p: f64| times[((n as f64 - 1.0) * p).round() as usize];
        println!(
            "{:<20} {:>7.1}% {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>9.2} {:>9.1}",
            name,
            100.0 * ok as f64 / n as f64,
            mean,
            pct(0.5),
            pct(0.99),
            times[n - 1],
            attempts as f64 / n as f64,
            iters as f64 / n as f64
        );
    }
    Ok(())
}
