//! `swarmik experiment robust`: the robust swarm beside IPOP-CMA-ES, MuPSO, SPSO and the best
//! of PSO1–PSO13 on the paper protocol, on random reachable targets, and the hybrid on targets
//! just outside the workspace. Writes `robust.md` (Markdown tables) into the output folder.
//!
//! Every run is seeded from the master seed and its identity (robot, algorithm, run), so the
//! tables do not depend on the thread count.

use crate::stats::{mann_whitney, quantile, wilson, Z95};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;
use swarmik::ik::objective::DEFAULT_LAMBDA_M_PER_RAD;
use swarmik::ik::PoseObjective;
use swarmik::lm::{refine, RefineConfig, RefineWorkspace};
use swarmik::pso::{
    Cmaes, CmaesConfig, NoObserver, NoPolish, Objective, RobustConfig, RobustSwarm, Swarm,
    SwarmConfig, SwarmOutcome,
};
use swarmik::seed::derive_named as derive_seed;
use swarmik::{Algorithm, Solver, SolverConfig};
use swarmik::{Frame, Robot};
use swarmik::{Goal, Tolerances};

/// What `experiment robust` runs.
#[derive(Debug, Clone)]
pub struct RobustOptions {
    /// Runs per robot and algorithm on the ideal target (paper: 30).
    pub runs: usize,
    /// Iterations T of the paper's swarms (paper: 3000).
    pub iterations: usize,
    /// Particles of the paper's swarms (paper: 40); the budget of the robust swarm and CMA-ES
    /// is `swarm × iterations` evaluations.
    pub swarm: usize,
    /// Random reachable targets per robot (0 = skip that part).
    pub random_targets: usize,
    /// Targets just outside the workspace per paper robot (0 = skip).
    pub outside_targets: usize,
    /// Seeded LM restarts that set the reference error of an outside target.
    pub lm_restarts: usize,
    /// The paper robots (names of built-in robots).
    pub robots: Vec<String>,
    /// Further robots for the random targets: (label, robot).
    pub extra: Vec<(String, Robot)>,
    /// Master seed.
    pub seed: u64,
    /// Which parts to run (see [`RobustParts`]).
    pub parts: RobustParts,
    /// Run MuPSO, SPSO and PSO1–PSO13 in the paper-protocol part (false: only the robust
    /// swarm and CMA-ES, the cheap way to measure those two).
    pub paper_swarms: bool,
    /// The robust swarm's settings (its `max_evaluations` is replaced by the budget
    /// `swarm × iterations`; the goal switch by each part's own).
    pub robust: RobustConfig,
}

/// The parts of `experiment robust` (each can be switched off, to measure one goal cheaply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RobustParts {
    /// The paper protocol: each robot's ideal target, `runs` seeded runs per algorithm.
    pub ideal: bool,
    /// Random reachable targets (also needs `random_targets > 0`).
    pub random: bool,
    /// Cost per evaluation against MuPSO.
    pub cost: bool,
    /// The hybrid on targets just outside the workspace (also needs `outside_targets > 0`).
    pub outside: bool,
}

impl RobustParts {
    /// Every part.
    pub const ALL: RobustParts = RobustParts {
        ideal: true,
        random: true,
        cost: true,
        outside: true,
    };

    /// Parses a comma-separated list of `ideal`, `random`, `cost`, `outside` (or `all`).
    pub fn parse(list: &str) -> Result<RobustParts, String> {
        let mut p = RobustParts {
            ideal: false,
            random: false,
            cost: false,
            outside: false,
        };
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "ideal" => p.ideal = true,
                "random" => p.random = true,
                "cost" => p.cost = true,
                "outside" => p.outside = true,
                "all" => p = RobustParts::ALL,
                other => {
                    return Err(format!(
                        "unknown part `{other}` (expected ideal, random, cost, outside or all)"
                    ))
                }
            }
        }
        if p == (RobustParts {
            ideal: false,
            random: false,
            cost: false,
            outside: false,
        }) {
            return Err(
                "--parts names no part (expected ideal, random, cost, outside or all)".into(),
            );
        }
        Ok(p)
    }
}

/// One run's result.
#[derive(Debug, Clone, Copy)]
struct Run {
    success: bool,
    evaluations: u64,
    fitness: f64,
}

fn objective<'a>(robot: &'a Robot, goal: Goal) -> swarmik::Result<PoseObjective<'a>> {
    PoseObjective::new(robot, goal, DEFAULT_LAMBDA_M_PER_RAD, Tolerances::default())
}

/// Runs `alg` once on `obj`.
fn run_one(
    obj: &PoseObjective<'_>,
    alg: &str,
    o: &RobustOptions,
    seed: u64,
) -> Result<Run, String> {
    let budget = (o.swarm * o.iterations) as u64;
    let out: SwarmOutcome = match alg {
        "robust-swarm" => RobustSwarm::new(RobustConfig {
            max_evaluations: budget,
            stop_on_goal: true,
            ..o.robust.clone()
        })
        .and_then(|s| s.run(obj, seed)),
        "cma-es" => Cmaes::new(CmaesConfig {
            max_evaluations: budget,
            ..CmaesConfig::default()
        })
        .and_then(|s| s.run(obj, seed)),
        preset => SwarmConfig {
            swarm_size: o.swarm,
            iterations: o.iterations,
            stop_on_goal: true,
            ..SwarmConfig::default()
        }
        .with_preset(preset)
        .and_then(|c| c.check())
        .and_then(|c| Swarm::new(c).run(obj, seed, &mut NoObserver, &mut NoPolish)),
    }
    .map_err(|e| e.to_string())?;
    let mut ws = obj.workspace();
    let rep = obj.report(&mut ws, &out.best);
    Ok(Run {
        success: rep.success,
        evaluations: out.evaluations,
        fitness: out.best_fitness,
    })
}

fn median_u(v: &[u64]) -> f64 {
    let x: Vec<f64> = v.iter().map(|&e| e as f64).collect();
    if x.is_empty() {
        f64::NAN
    } else {
        quantile(&x, 0.5)
    }
}

fn evals_to_success(runs: &[Run]) -> Vec<u64> {
    runs.iter()
        .filter(|r| r.success)
        .map(|r| r.evaluations)
        .collect()
}

/// Evaluations to success with failures ranked last (for the rank test).
fn ranked_evals(runs: &[Run]) -> Vec<f64> {
    runs.iter()
        .map(|r| {
            if r.success {
                r.evaluations as f64
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

fn fmt_q(v: &[u64]) -> String {
    if v.is_empty() {
        return "—".into();
    }
    let x: Vec<f64> = v.iter().map(|&e| e as f64).collect();
    format!(
        "{:.0} ({:.0}–{:.0}, max {:.0})",
        quantile(&x, 0.5),
        quantile(&x, 0.25),
        quantile(&x, 0.75),
        x.iter().copied().fold(0.0, f64::max)
    )
}

const PSO: [&str; 13] = [
    "pso1", "pso2", "pso3", "pso4", "pso5", "pso6", "pso7", "pso8", "pso9", "pso10", "pso11",
    "pso12", "pso13",
];

fn ideal_runs(robot: &Robot, name: &str, alg: &str, o: &RobustOptions) -> Result<Vec<Run>, String> {
    let q = robot
        .ideal_joints()
        .ok_or_else(|| format!("robot `{name}` has no ideal joints"))?
        .to_vec();
    let goal = Goal::from_fk(robot, &q).map_err(|e| e.to_string())?;
    let obj = objective(robot, goal).map_err(|e| e.to_string())?;
    (0..o.runs)
        .into_par_iter()
        .map(|i| {
            let seed = derive_seed(o.seed, &format!("robust/ideal/{name}/{alg}/{i}"));
            run_one(&obj, alg, o, seed)
        })
        .collect()
}

fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> Vec<f64> {
    robot
        .lower()
        .iter()
        .zip(robot.upper())
        .map(|(&lo, hi)| (lo + rng.random::<f64>() * (hi - lo)).clamp(lo, hi))
        .collect()
}

fn random_runs(
    robot: &Robot,
    label: &str,
    alg: &str,
    o: &RobustOptions,
) -> Result<Vec<Run>, String> {
    (0..o.random_targets)
        .into_par_iter()
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(
                o.seed,
                &format!("robust/target/{label}/{i}"),
            ));
            let q = random_q(robot, &mut rng);
            let goal = Goal::from_fk(robot, &q).map_err(|e| e.to_string())?;
            let obj = objective(robot, goal).map_err(|e| e.to_string())?;
            let seed = derive_seed(o.seed, &format!("robust/random/{label}/{alg}/{i}"));
            run_one(&obj, alg, o, seed)
        })
        .collect()
}

/// One outside target: the hybrid's reported fitness and the best of `lm_restarts` LM runs.
fn outside_one(
    robot: &Robot,
    name: &str,
    i: usize,
    o: &RobustOptions,
) -> Result<(f64, f64, bool, bool), String> {
    let e = |x: swarmik::Error| x.to_string();
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(o.seed, &format!("robust/outside/{name}")));
    // The reach: the farthest end-effector position over 1000 random postures.
    let mut reach: f64 = 0.0;
    for _ in 0..1000 {
        let q = random_q(robot, &mut rng);
        for f in robot.fk(&q).map_err(e)? {
            reach = reach.max(norm(&f.p));
        }
    }
    let mut rng =
        ChaCha8Rng::seed_from_u64(derive_seed(o.seed, &format!("robust/outside/{name}/{i}")));
    // The farthest of 200 random postures, so that moving it outward leaves the workspace.
    let mut q = random_q(robot, &mut rng);
    let mut far = 0.0;
    for _ in 0..200 {
        let c = random_q(robot, &mut rng);
        let r = robot
            .fk(&c)
            .map_err(e)?
            .iter()
            .map(|f| norm(&f.p))
            .fold(0.0, f64::max);
        if r > far {
            far = r;
            q = c;
        }
    }
    let poses: Vec<Frame> = robot
        .fk(&q)
        .map_err(e)?
        .into_iter()
        .map(|mut f| {
            let n = norm(&f.p).max(1e-12);
            for k in 0..3 {
                f.p[k] += 0.05 * reach * f.p[k] / n;
            }
            f
        })
        .collect();
    let goal = Goal::full_pose(poses);
    let obj = objective(robot, goal.clone()).map_err(e)?;
    let mut ws = obj.workspace();
    let solver = Solver::new(SolverConfig::for_algorithm(Algorithm::Hybrid)).map_err(e)?;
    let seed = derive_seed(o.seed, &format!("robust/outside/{name}/{i}/hybrid"));
    let rep = solver.solve_seeded(robot, &goal, seed).map_err(e)?;
    let mut f = [0.0];
    obj.evaluate(&mut ws, &rep.joints, &mut f);
    let hybrid_f = f[0];
    // Reference: the best of `lm_restarts` seeded LM runs from uniform random starts.
    let rc = RefineConfig::default().check().map_err(e)?;
    let mut rws = RefineWorkspace::new(robot);
    let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(
        o.seed,
        &format!("robust/outside/{name}/{i}/lm"),
    ));
    let mut best = f64::INFINITY;
    let mut reachable = rep.success;
    for _ in 0..o.lm_restarts {
        let mut q = random_q(robot, &mut rng);
        let r = refine(robot, &goal, &mut q, &rc, &mut rws).map_err(e)?;
        reachable |= r.converged;
        obj.evaluate(&mut ws, &q, &mut f);
        best = best.min(f[0]);
    }
    Ok((hybrid_f, best, rep.searched_globally, reachable))
}

fn norm(p: &[f64; 3]) -> f64 {
    (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
}

/// Runs the experiment and writes `robust.md` into `out`; returns the Markdown.
pub fn run_robust(o: &RobustOptions, out: &Path) -> Result<String, String> {
    let mut md = String::new();
    let budget = o.swarm * o.iterations;
    let _ = writeln!(
        md,
        "# The robust swarm beside the paper's swarms and IPOP-CMA-ES\n\n\
         Ideal target of each paper robot, {} runs, paper swarms {} particles × T = {}, robust \
         swarm and CMA-ES at most {} evaluations; success = every end-effector within 1 µm and \
         1e-6 rad (pure optimisers: no gradient, no LM). Evaluations to success: median \
         (quartiles, max) of the successful runs. Master seed {}.\n",
        o.runs, o.swarm, o.iterations, budget, o.seed
    );
    // ---- the paper protocol ----
    let mut rows = String::new();
    let mut tests = String::new();
    let _ = writeln!(
        rows,
        "| robot | algorithm | successes | 95 % Wilson | evaluations to success | median final f |\n|---|---|---|---|---|---|"
    );
    let _ = writeln!(
        tests,
        "| robot | robust swarm against | U | p (evaluations, failures last) | p (final f) |\n|---|---|---|---|---|"
    );
    let ideal_robots: &[String] = if o.parts.ideal { &o.robots } else { &[] };
    for name in ideal_robots {
        let robot = swarmik::model::builtin(name).map_err(|e| e.to_string())?;
        let mut res: Vec<(String, Vec<Run>)> = Vec::new();
        let algs: &[&str] = if o.paper_swarms {
            &["robust-swarm", "cma-es", "mupso", "spso"]
        } else {
            &["robust-swarm", "cma-es"]
        };
        for &alg in algs {
            res.push((alg.to_string(), ideal_runs(&robot, name, alg, o)?));
        }
        // The best of PSO1–PSO13 on this robot: most successes, then the lowest median f.
        let mut best_pso: Option<(String, Vec<Run>)> = None;
        let presets: &[&str] = if o.paper_swarms { &PSO } else { &[] };
        for &alg in presets {
            let runs = ideal_runs(&robot, name, alg, o)?;
            let key = |r: &[Run]| {
                let f: Vec<f64> = r.iter().map(|x| x.fitness).collect();
                (r.iter().filter(|x| x.success).count(), -quantile(&f, 0.5))
            };
            if best_pso.as_ref().is_none_or(|(_, b)| {
                key(&runs).partial_cmp(&key(b)) == Some(std::cmp::Ordering::Greater)
            }) {
                best_pso = Some((alg.to_string(), runs));
            }
        }
        if let Some((a, r)) = best_pso {
            res.push((format!("{a} (best PSO1–13)"), r));
        }
        for (alg, runs) in &res {
            let s = runs.iter().filter(|r| r.success).count();
            let (lo, hi) = wilson(s, runs.len(), Z95);
            let f: Vec<f64> = runs.iter().map(|r| r.fitness).collect();
            let _ = writeln!(
                rows,
                "| {name} | {alg} | {s}/{} | {:.2}–{:.2} | {} | {:.3e} |",
                runs.len(),
                lo,
                hi,
                fmt_q(&evals_to_success(runs)),
                quantile(&f, 0.5)
            );
        }
        let base = &res[0].1;
        for (alg, runs) in &res[1..] {
            let fa: Vec<f64> = base.iter().map(|r| r.fitness).collect();
            let fb: Vec<f64> = runs.iter().map(|r| r.fitness).collect();
            if let (Some(me), Some(mf)) = (
                mann_whitney(&ranked_evals(base), &ranked_evals(runs)),
                mann_whitney(&fa, &fb),
            ) {
                let _ = writeln!(
                    tests,
                    "| {name} | {alg} | {:.1} | {:.3} | {:.3} |",
                    me.u1, me.p, mf.p
                );
            }
        }
    }
    if o.parts.ideal {
        let _ = writeln!(md, "## Paper protocol\n\n{rows}\nMann–Whitney U (two-sided, normal approximation with tie and continuity corrections; `U` of the robust swarm's sample, lower = fewer evaluations):\n\n{tests}");
    }
    // ---- random reachable targets ----
    if o.parts.random && o.random_targets > 0 {
        let _ = writeln!(
            md,
            "## Random reachable targets\n\n{} targets per robot, q ~ U(limits), target FK(q), one seeded run per target and algorithm, at most {budget} evaluations.\n\n| robot | robust swarm | CMA-ES | median evaluations to success, robust | CMA-ES |\n|---|---|---|---|---|",
            o.random_targets
        );
        let mut all: Vec<(String, Robot)> = Vec::new();
        for name in &o.robots {
            all.push((
                name.clone(),
                swarmik::model::builtin(name).map_err(|e| e.to_string())?,
            ));
        }
        all.extend(o.extra.iter().cloned());
        for (label, robot) in &all {
            let r = random_runs(robot, label, "robust-swarm", o)?;
            let c = random_runs(robot, label, "cma-es", o)?;
            let rate = |v: &[Run]| {
                let s = v.iter().filter(|x| x.success).count();
                let (lo, hi) = wilson(s, v.len(), Z95);
                format!(
                    "{s}/{} ({:.1} %, {:.3}–{:.3})",
                    v.len(),
                    100.0 * s as f64 / v.len() as f64,
                    lo,
                    hi
                )
            };
            let _ = writeln!(
                md,
                "| {label} | {} | {} | {:.0} | {:.0} |",
                rate(&r),
                rate(&c),
                median_u(&evals_to_success(&r)),
                median_u(&evals_to_success(&c)),
            );
        }
        md.push('\n');
    }
    // ---- cost per evaluation ----
    if o.parts.cost {
        let _ = writeln!(
            md,
            "## Cost per evaluation\n\nEach paper robot's ideal target with the goal test off (every run spends its whole budget of {budget} evaluations), one thread, the robust swarm and MuPSO ({} particles) alternated 5 times; median wall time per evaluation.\n\n| robot | robust swarm, ns | MuPSO, ns | ratio |\n|---|---|---|---|",
            o.swarm
        );
        for name in &o.robots {
            let robot = swarmik::model::builtin(name).map_err(|e| e.to_string())?;
            let q = robot
                .ideal_joints()
                .map(<[f64]>::to_vec)
                .unwrap_or_else(|| robot.middle());
            let goal = Goal::from_fk(&robot, &q).map_err(|e| e.to_string())?;
            let obj = objective(&robot, goal).map_err(|e| e.to_string())?;
            let rs = RobustSwarm::new(RobustConfig {
                max_evaluations: budget as u64,
                stop_on_goal: false,
                ..o.robust.clone()
            })
            .map_err(|e| e.to_string())?;
            let mu = SwarmConfig {
                swarm_size: o.swarm,
                iterations: o.iterations,
                stop_on_goal: false,
                ..SwarmConfig::default()
            }
            .with_preset("mupso")
            .and_then(|c| c.check())
            .map(Swarm::new)
            .map_err(|e| e.to_string())?;
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for k in 0..5u64 {
                let t = Instant::now();
                let out = rs.run(&obj, k).map_err(|e| e.to_string())?;
                a.push(1e9 * t.elapsed().as_secs_f64() / out.evaluations.max(1) as f64);
                let t = Instant::now();
                let out = mu
                    .run(&obj, k, &mut NoObserver, &mut NoPolish)
                    .map_err(|e| e.to_string())?;
                b.push(1e9 * t.elapsed().as_secs_f64() / out.evaluations.max(1) as f64);
            }
            let (ma, mb) = (quantile(&a, 0.5), quantile(&b, 0.5));
            let _ = writeln!(md, "| {name} | {ma:.1} | {mb:.1} | {:.2} |", ma / mb);
        }
        md.push('\n');
    }
    // ---- outside the workspace ----
    if o.parts.outside && o.outside_targets > 0 {
        let _ = writeln!(
            md,
            "## Targets just outside the workspace\n\n{} targets per paper robot: FK(q) of the farthest-reaching of 200 random postures q, each position moved outward by 5 % of the reach (the farthest end-effector distance from the base over 1000 random postures), orientation kept. The default hybrid's reported fitness against the best of {} seeded LM runs from uniform random starts (fitness f = position error + λ·orientation error, robot unit), over the targets neither reached (a target one of them reached is still inside and counted as reachable).\n\n| robot | reachable after all | worst ratio hybrid / LM best | median ratio | within 1 % | searched globally |\n|---|---|---|---|---|---|",
            o.outside_targets, o.lm_restarts
        );
        for name in &o.robots {
            let robot = swarmik::model::builtin(name).map_err(|e| e.to_string())?;
            let all: Vec<(f64, f64, bool, bool)> = (0..o.outside_targets)
                .into_par_iter()
                .map(|i| outside_one(&robot, name, i, o))
                .collect::<Result<_, _>>()?;
            let v: Vec<_> = all.iter().filter(|x| !x.3).collect();
            let ratios: Vec<f64> = v.iter().map(|(h, b, _, _)| h / b).collect();
            let within = ratios.iter().filter(|&&r| r <= 1.01).count();
            let global = v.iter().filter(|x| x.2).count();
            let _ = writeln!(
                md,
                "| {name} | {} | {:.4} | {:.4} | {within}/{} | {global}/{} |",
                all.len() - v.len(),
                ratios.iter().copied().fold(0.0, f64::max),
                quantile(&ratios, 0.5),
                v.len(),
                v.len()
            );
        }
        md.push('\n');
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let path = out.join("robust.md");
    std::fs::write(&path, &md).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::RobustParts;

    #[test]
    fn parts_parse() {
        assert_eq!(RobustParts::parse("all"), Ok(RobustParts::ALL));
        let p = RobustParts::parse("ideal, cost").unwrap_or(RobustParts::ALL);
        assert!(p.ideal && p.cost && !p.random && !p.outside);
        let e = RobustParts::parse("ideal,idle").unwrap_err();
        assert!(e.contains("unknown part `idle`"), "{e}");
        assert!(RobustParts::parse(" , ").is_err());
    }
}
