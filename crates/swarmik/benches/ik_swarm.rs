//! Swarm throughput on the IK objective, against argmin's `ParticleSwarm` on the same objective
//! and budget, and MuPSO's solve time on the paper robots.
//!
//! `cargo bench -p swarmik --bench ik_swarm`; on a shared machine,
//! `SWARMIK_BENCH_CPU=1 cargo bench -p swarmik --bench ik_swarm` measures the benchmark
//! thread's on-CPU time instead of wall time.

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
use swarmik::objective::{PoseObjective, PoseWorkspace, Tolerances, DEFAULT_LAMBDA_M_PER_RAD};
use swarmik::pso::{NoObserver, NoPolish, Objective, Swarm, SwarmConfig};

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

fn evals_per_second<M: Measurement>(c: &mut Criterion<M>, on_cpu: bool) {
    let mut g = c.benchmark_group("swarm_evaluations");
    g.sample_size(20);
    if on_cpu {
        // The on-CPU clock advances in scheduler ticks (~4 ms): few, long, equal samples.
        g.sampling_mode(SamplingMode::Flat)
            .measurement_time(std::time::Duration::from_secs(6));
    }
    for name in ["articulated6_big", "dual_arm17"] {
        let robot = swarmik::robots::builtin(name).expect("built-in robot");
        let obj = objective(&robot);
        // Both spend PARTICLES · (ITERATIONS + 1) evaluations.
        g.throughput(Throughput::Elements((PARTICLES * (ITERATIONS + 1)) as u64));
        let cfg = SwarmConfig {
            swarm_size: PARTICLES,
            iterations: ITERATIONS,
            stop_on_goal: false,
            ..SwarmConfig::default()
        }
        .check()
        .expect("valid config");
        let swarm = Swarm::new(cfg);
        let mut ws = obj.workspace();
        g.bench_function(BenchmarkId::new("swarmik", name), |b| {
            b.iter(|| {
                let out = swarm
                    .run_with_workspace(&obj, &mut ws, 7, &mut NoObserver, &mut NoPolish)
                    .expect("run");
                black_box(out.best_fitness)
            })
        });
        g.bench_function(BenchmarkId::new("argmin", name), |b| {
            b.iter(|| {
                let cost = ArgminCost {
                    obj: &obj,
                    ws: RefCell::new(obj.workspace()),
                };
                let solver = ParticleSwarm::new((robot.lower(), robot.upper()), PARTICLES)
                    .with_rng_generator(rand08::rngs::StdRng::seed_from_u64(7));
                let res = Executor::new(cost, solver)
                    .configure(|s| s.max_iters(ITERATIONS as u64))
                    .run()
                    .expect("argmin run");
                black_box(res.state.best_cost)
            })
        });
    }
    g.finish();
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
        let robot = swarmik::robots::builtin(name).expect("built-in robot");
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
}
