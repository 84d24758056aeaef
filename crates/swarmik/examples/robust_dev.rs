//! The robust swarm and IPOP-CMA-ES on the paper robots' ideal targets, for trying constants:
//! per robot and algorithm, the successes over N seeds (`swarmik::seed::derive(2020, i)`), the
//! median and worst evaluations to success, and the failing runs' final fitness and restarts.
//!
//! ```text
//! ROBUST_SET="swarm_stall=10,archive_fraction=0.25" ALGS=robust,cmaes \
//!     cargo run --release -p swarmik --example robust_dev [N] [robot...]
//! ```
//!
//! `ROBUST_SET` overrides `RobustConfig` fields (comma-separated `key=value`, TOML values).
use rayon::prelude::*;
use swarmik::ik::objective::DEFAULT_LAMBDA_M_PER_RAD;
use swarmik::ik::PoseObjective;
use swarmik::pso::{Cmaes, CmaesConfig, Objective, RobustConfig, RobustSwarm};
use swarmik::{Goal, Tolerances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seeds: u64 = args.first().map_or(Ok(30), |s| s.parse())?;
    let names: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        swarmik::model::builtin_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    let set = std::env::var("ROBUST_SET").unwrap_or_default();
    let rc: RobustConfig = toml::from_str(&set.replace(',', "\n"))?;
    let algs: Vec<String> = std::env::var("ALGS")
        .unwrap_or("robust,cmaes".into())
        .split(',')
        .map(String::from)
        .collect();
    for name in &names {
        let robot = swarmik::model::builtin(name)?;
        let q = robot.ideal_joints().ok_or("no ideal")?.to_vec();
        let goal = Goal::from_fk(&robot, &q)?;
        let obj = PoseObjective::new(
            &robot,
            goal,
            DEFAULT_LAMBDA_M_PER_RAD,
            Tolerances::default(),
        )?;
        for alg in algs.iter().map(|s| s.as_str()) {
            let t0 = std::time::Instant::now();
            let runs: Vec<(bool, u64, f64, usize)> = (0..seeds)
                .into_par_iter()
                .map(|i| {
                    let seed = swarmik::seed::derive(2020, i);
                    let out = if alg == "robust" {
                        RobustSwarm::new(rc.clone())?.run(&obj, seed)?
                    } else {
                        Cmaes::new(CmaesConfig::default())?.run(&obj, seed)?
                    };
                    let mut ws = obj.workspace();
                    let rep = obj.report(&mut ws, &out.best);
                    Ok((
                        rep.success,
                        out.evaluations,
                        out.best_fitness,
                        out.mutations,
                    ))
                })
                .collect::<Result<_, swarmik::Error>>()?;
            let hits = runs.iter().filter(|r| r.0).count();
            let mut ev: Vec<u64> = runs.iter().filter(|r| r.0).map(|r| r.1).collect();
            ev.sort();
            let med = ev.get(ev.len() / 2).copied().unwrap_or(0);
            let worst = ev.last().copied().unwrap_or(0);
            let fails: Vec<String> = runs
                .iter()
                .filter(|r| !r.0)
                .map(|r| format!("{:.3e} r{}", r.2, r.3))
                .collect();
            println!(
                "{name:<18} {alg:<7} {hits:>3}/{seeds} median evals {med:>7} worst {worst:>7} {:.1}s fails {:?}",
                t0.elapsed().as_secs_f64(),
                fails
            );
        }
    }
    Ok(())
}
