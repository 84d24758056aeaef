//! Cost of the swarm engine itself: runs on a cheap objective (6-D sphere), so the figures are
//! the loop's own overhead per iteration (random draws, update, bests, mutation bookkeeping).
//!
//! `cargo bench -p swarmik --bench pso`

use criterion::{black_box, Criterion};
use swarmik::pso::{FnObjective, MutationConfig, NoObserver, NoPolish, Swarm, SwarmConfig};

fn bench(c: &mut Criterion) {
    // The 6-D sphere on [-5, 5]^6.
    let sphere = FnObjective::new(vec![-5.0; 6], vec![5.0; 6], |x: &[f64]| {
        x.iter().map(|v| v * v).sum()
    });
    let mut group = c.benchmark_group("swarm_40x6_1000_iterations");
    let plain = SwarmConfig {
        iterations: 1000,
        stop_on_goal: false,
        ..Default::default()
    };
    let mutating = SwarmConfig {
        mutation: Some(MutationConfig::default()),
        ..plain.clone()
    };
    for (name, config) in [("spso", plain), ("mupso", mutating)] {
        let Ok(valid) = config.check() else {
            return;
        };
        let swarm = Swarm::new(valid);
        let mut seed = 0u64;
        group.bench_function(name, |b| {
            b.iter(|| {
                seed += 1;
                black_box(swarm.run(&sphere, seed, &mut NoObserver, &mut NoPolish))
            })
        });
    }
    group.finish();
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
