//! Swarm throughput on the IK objective, against argmin's `ParticleSwarm` on the same objective
//! and budget, and MuPSO's solve time on the paper robots.
//!
//! `cargo bench -p swarmik --bench ik_swarm`; on a shared machine,
//! `SWARMIK_BENCH_CPU=1 cargo bench -p swarmik --bench ik_swarm` measures the benchmark
//! thread's on-CPU time instead of wall time.
//!
//! After criterion's groups it prints a paired comparison: blocks of swarmik runs and of
//! argmin runs (about 20 ms each, wall clock), alternated, and the median over the pairs of
//! each pair's ratio of evaluations per second. A change of machine speed between
//! criterion's two measurements moves criterion's ratio; it moves both blocks of a pair
//! alike. `SWARMIK_BENCH_PAIRS=N` sets the number of pairs (default 41, 0 to skip).

use argmin::core::{CostFunction, Executor};
use argmin::solver::particleswarm::ParticleSwarm;
mod common;

use common::{on_cpu_requested, OnCpu};
use criterion::measurement::Measurement;
use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use rand08::SeedableRng;
use std::cell::RefCell;
use std::hint::black_box;
use swarmik::goal::Goal;
use swarmik::ik::objective::{PoseObjective, PoseWorkspace, DEFAULT_LAMBDA_M_PER_RAD};
use swarmik::pso::{NoObserver, NoPolish, Objective, Swarm, SwarmConfig};
use swarmik::Tolerances;

const PARTICLES: usize = 40;
const ITERATIONS: usize = 100;

fn objective(robot: &swarmik::Robot) -> PoseObjective<'_> {
    let q = robot
        .ideal_joints()
        .map(<[f64]>::to_vec)
        .unwrap_or_else(|| robot.middle());
    let goal = Goal::from_fk(robot, &q).expect("ideal joints are valid");
    PoseObjective::new(robot, goal, DEFAULT_LAMBDA_M_PER_RAD, Tolerances::default())
        .expect("valid objective")
}

/// The same fitness for argmin, one point per call.
struct ArgminCost<'a> {
    obj: &'a PoseObjective<'a>,
    ws: RefCell<PoseWorkspace>,
}

impl CostFunction for ArgminCost<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let mut f = [0.0];
        self.obj.evaluate(&mut self.ws.borrow_mut(), p, &mut f);
        Ok(f[0])
    }
}

/// The swarm configuration both optimisers run: `PARTICLES` particles, `ITERATIONS`
/// iterations, no early stop.
fn swarm() -> Swarm {
    let cfg = SwarmConfig {
        swarm_size: PARTICLES,
        iterations: ITERATIONS,
        stop_on_goal: false,
        ..SwarmConfig::default()
    }
    .check()
    .expect("valid config");
    Swarm::new(cfg)
}

/// One swarmik run; its best fitness.
fn run_swarmik(swarm: &Swarm, obj: &PoseObjective<'_>, ws: &mut PoseWorkspace) -> f64 {
    swarm
        .run_with_workspace(obj, ws, 7, &mut NoObserver, &mut NoPolish)
        .expect("run")
        .best_fitness
}

/// One argmin `ParticleSwarm` run on the same objective and budget; its best cost.
fn run_argmin(robot: &swarmik::Robot, obj: &PoseObjective<'_>) -> f64 {
    let cost = ArgminCost {
        obj,
        ws: RefCell::new(obj.workspace()),
    };
    let solver = ParticleSwarm::new((robot.lower(), robot.upper()), PARTICLES)
        .with_rng_generator(rand08::rngs::StdRng::seed_from_u64(7));
    let res = Executor::new(cost, solver)
        .configure(|s| s.max_iters(ITERATIONS as u64))
        .run()
        .expect("argmin run");
    res.state.best_cost
}

fn evals_per_second<M: Measurement>(c: &mut Criterion<M>, on_cpu: bool) {
    let mut g = c.benchmark_group("swarm_evaluations");
    g.sample_size(20);
    if on_cpu {
        // The on-CPU clock advances in scheduler ticks (~4 ms): few, long, equal samples.
        g.sampling_mode(SamplingMode::Flat)
            .measurement_time(std::time::Duration::from_secs(6));
    }
    for name in ["articulated6_big", "dual_arm17"] {
        let robot = swarmik::model::builtin(name).expect("built-in robot");
        let obj = objective(&robot);
        // Both spend PARTICLES · (ITERATIONS + 1) evaluations.
        g.throughput(Throughput::Elements((PARTICLES * (ITERATIONS + 1)) as u64));
        let swarm = swarm();
        let mut ws = obj.workspace();
        g.bench_function(BenchmarkId::new("swarmik", name), |b| {
            b.iter(|| black_box(run_swarmik(&swarm, &obj, &mut ws)))
        });
        g.bench_function(BenchmarkId::new("argmin", name), |b| {
            b.iter(|| black_box(run_argmin(&robot, &obj)))
        });
    }
    g.finish();
}

/// The paired comparison (see the file's documentation): per robot, the median, quartiles
/// and range of the per-pair ratios, and the median time per evaluation of each side.
fn paired_ratio() {
    let pairs: usize = std::env::var("SWARMIK_BENCH_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(41);
    if pairs == 0 {
        return;
    }
    let evals = (PARTICLES * (ITERATIONS + 1)) as f64;
    println!("paired comparison: {pairs} alternated pairs of ~20 ms blocks (wall clock)");
    for name in ["articulated6_big", "dual_arm17"] {
        let robot = swarmik::model::builtin(name).expect("built-in robot");
        let obj = objective(&robot);
        let swarm = swarm();
        let mut ws = obj.workspace();
        // Block sizes of about 20 ms each, from a first timing of one run.
        let time = |f: &mut dyn FnMut() -> f64, reps: usize| {
            let t = std::time::Instant::now();
            for _ in 0..reps {
                black_box(f());
            }
            t.elapsed().as_secs_f64() / reps as f64
        };
        let mut ours = || run_swarmik(&swarm, &obj, &mut ws);
        let mut theirs = || run_argmin(&robot, &obj);
        let reps = |t: f64| ((0.02 / t).ceil() as usize).max(1);
        let (rs, ra) = (reps(time(&mut ours, 3)), reps(time(&mut theirs, 3)));
        let (mut ratios, mut ns_ours, mut ns_theirs) = (vec![], vec![], vec![]);
        for i in 0..pairs {
            let (ts, ta) = if i % 2 == 0 {
                let ts = time(&mut ours, rs);
                (ts, time(&mut theirs, ra))
            } else {
                let ta = time(&mut theirs, ra);
                (time(&mut ours, rs), ta)
            };
            ratios.push(ta / ts);
            ns_ours.push(ts / evals * 1e9);
            ns_theirs.push(ta / evals * 1e9);
        }
        for v in [&mut ratios, &mut ns_ours, &mut ns_theirs] {
            v.sort_by(f64::total_cmp);
        }
        let q = |v: &[f64], f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        println!(
            "{name}: argmin time / swarmik time, median {:.2}× (quartiles {:.2}–{:.2}×, \
             range {:.2}–{:.2}×); per evaluation, median: swarmik {:.1} ns, argmin {:.1} ns",
            q(&ratios, 0.5),
            q(&ratios, 0.25),
            q(&ratios, 0.75),
            ratios[0],
            ratios[ratios.len() - 1],
            q(&ns_ours, 0.5),
            q(&ns_theirs, 0.5),
        );
    }
}

fn mupso_solve_time<M: Measurement>(c: &mut Criterion<M>) {
    let mut g = c.benchmark_group("mupso_solve");
    g.sample_size(10);
    for name in [
        "scara4",
        "articulated3",
        "articulated6_small",
        "articulated6_big",
        "stanford6",
        "dual_arm17",
    ] {
        let robot = swarmik::model::builtin(name).expect("built-in robot");
        let obj = objective(&robot);
        let swarm = Swarm::new(
            SwarmConfig::default()
                .with_preset("mupso")
                .and_then(|c| c.check())
                .expect("mupso"),
        );
        let mut ws = obj.workspace();
        let mut seed = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                seed += 1;
                let out = swarm
                    .run_with_workspace(&obj, &mut ws, seed, &mut NoObserver, &mut NoPolish)
                    .expect("run");
                black_box(out.iterations)
            })
        });
    }
    g.finish();
}

fn main() {
    if on_cpu_requested() {
        let mut c = Criterion::default()
            .with_measurement(OnCpu)
            .configure_from_args();
        evals_per_second(&mut c, true);
        mupso_solve_time(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        evals_per_second(&mut c, false);
        mupso_solve_time(&mut c);
        c.final_summary();
    }
    paired_ratio();
}
