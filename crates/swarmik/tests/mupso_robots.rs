//! MuPSO, a pure swarm (no gradient step), on each paper robot's ideal target: 30 seeded runs
//! (`seed::derive(2020, i)`), T = 3000, 40 particles, the `mupso` preset, success = the default
//! tolerances (1 µm, 1e-6 rad) judged by `PoseObjective::report`.
//!
//! The success criterion is never loosened. Robots that reach it in at least 27 of 30 seeds
//! assert 27; the others assert a floor a little below what they measure and, where no run
//! succeeds, a bound on the median final fitness. docs/swarm.md ("MuPSO on the paper robots")
//! gives the measured figures, the shortfall and what it would take.

use rayon::prelude::*;
use swarmik::goal::Goal;
use swarmik::ik::objective::{PoseObjective, DEFAULT_LAMBDA_M_PER_RAD};
use swarmik::pso::{NoObserver, NoPolish, Objective, Swarm, SwarmConfig};
use swarmik::Tolerances;

const SEEDS: u64 = 30;
const MASTER: u64 = 2020;

/// One run's result: success, final fitness (its bits, for the determinism check), iterations.
#[derive(Clone, Debug, PartialEq)]
struct Run {
    success: bool,
    fitness_bits: u64,
    iterations: usize,
}

/// The 30 runs on `name`'s ideal target, in seed order.
fn runs(name: &str) -> Vec<Run> {
    let robot = swarmik::model::builtin(name).expect("built-in robot");
    let q = robot
        .ideal_joints()
        .expect("built-in robots have ideal joints")
        .to_vec();
    let goal = Goal::from_fk(&robot, &q).expect("ideal joints are valid");
    let obj = PoseObjective::new(
        &robot,
        goal,
        DEFAULT_LAMBDA_M_PER_RAD,
        Tolerances::default(),
    )
    .expect("valid objective");
    let config = SwarmConfig {
        swarm_size: 40,
        iterations: 3000,
        stop_on_goal: true,
        ..SwarmConfig::default()
    }
    .with_preset("mupso")
    .expect("mupso preset");
    let swarm = Swarm::new(config.check().expect("valid config"));
    (0..SEEDS)
        .into_par_iter()
        .map(|i| {
            let seed = swarmik::seed::derive(MASTER, i);
            let out = swarm
                .run(&obj, seed, &mut NoObserver, &mut NoPolish)
                .expect("valid objective");
            let mut ws = obj.workspace();
            Run {
                success: obj.report(&mut ws, &out.best).success,
                fitness_bits: out.best_fitness.to_bits(),
                iterations: out.iterations,
            }
        })
        .collect()
}

fn successes(r: &[Run]) -> usize {
    r.iter().filter(|r| r.success).count()
}

fn median_fitness(r: &[Run]) -> f64 {
    let mut f: Vec<f64> = r.iter().map(|r| f64::from_bits(r.fitness_bits)).collect();
    f.sort_by(f64::total_cmp);
    0.5 * (f[f.len() / 2 - 1] + f[f.len() / 2])
}

fn summary(name: &str, r: &[Run]) -> String {
    format!(
        "{name}: {}/{SEEDS} successes, median final fitness {:.3e}",
        successes(r),
        median_fitness(r)
    )
}

/// Asserts at least `floor` successes out of 30.
fn assert_successes(name: &str, floor: usize) -> Vec<Run> {
    let r = runs(name);
    eprintln!("{}", summary(name, &r));
    let hits = successes(&r);
    assert!(hits >= floor, "{} (floor {floor})", summary(name, &r));
    r
}

#[test]
fn scara4_reaches_the_tolerances_in_27_of_30_seeds() {
    assert_successes("scara4", 27);
}

#[test]
fn articulated3_reaches_the_tolerances_in_27_of_30_seeds() {
    assert_successes("articulated3", 27);
}

#[test]
fn articulated6_big_falls_short_of_27_of_30() {
    // Measured: 27/30 on these seeds (the failures end in other basins, fitness ~79, 83 and
    // 174), but 24.5 of 30 on average over 180 seeds: it falls short of 27 on most seed sets
    // (docs/swarm.md), so the floor is what it reaches on all of them.
    assert_successes("articulated6_big", 21);
}

#[test]
fn articulated6_small_falls_short_of_27_of_30() {
    // Measured: 23/30; 27/30 takes a swarm of 200 (docs/swarm.md).
    assert_successes("articulated6_small", 19);
}

#[test]
fn stanford6_gets_close_but_never_meets_the_tolerances() {
    // Measured: 0/30, median final fitness 1.95 (mm + 100 mm/rad · rad).
    let r = runs("stanford6");
    let m = median_fitness(&r);
    eprintln!("{}", summary("stanford6", &r));
    assert!(m < 2.5, "{}", summary("stanford6", &r));
}

#[test]
fn dual_arm17_gets_close_but_never_meets_the_tolerances() {
    // Measured: 0/30, median final fitness 32.8 (two end-effectors; 25-28 over 480 seeds).
    let r = runs("dual_arm17");
    let m = median_fitness(&r);
    eprintln!("{}", summary("dual_arm17", &r));
    assert!(m < 33.0, "{}", summary("dual_arm17", &r));
}

#[test]
fn the_runs_do_not_depend_on_the_thread_count() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .expect("thread pool");
    let a = one.install(|| runs("articulated6_small"));
    let b = three.install(|| runs("articulated6_small"));
    assert_eq!(a, b);
}
