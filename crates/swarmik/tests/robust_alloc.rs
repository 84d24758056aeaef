//! The robust swarm and IPOP-CMA-ES do not allocate per iteration: all buffers are sized for
//! the largest population when a run starts, so a run of 2 000 and one of 60 000 evaluations
//! (many more iterations and restarts) make the same number of heap allocations.
//!
//! Own test binary (a counting global allocator); a single test, minimum over a few tries.

use std::alloc::System;

use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use swarmik::pso::{Cmaes, CmaesConfig, FnObjective, RobustConfig, RobustSwarm};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

fn count(f: &dyn Fn() -> u64) -> (usize, u64) {
    (0..3)
        .map(|_| {
            let region = Region::new(GLOBAL);
            let evals = f();
            let s = region.change();
            (s.allocations + s.reallocations, evals)
        })
        .min()
        .expect("three tries")
}

#[test]
fn iterations_and_restarts_do_not_allocate() {
    // Rastrigin in 6-D: many local minima, so both run through several restarts.
    let obj = FnObjective::new(vec![-5.12; 6], vec![5.12; 6], |x: &[f64]| {
        x.iter()
            .map(|v| v * v - 10.0 * (std::f64::consts::TAU * v).cos() + 10.0)
            .sum()
    });
    let obj = &obj;
    let budget_pair = (2_000u64, 60_000u64);
    {
        let robust = |b: u64| {
            let s = RobustSwarm::new(RobustConfig {
                max_evaluations: b,
                ..RobustConfig::default()
            })
            .expect("valid");
            move || s.run(obj, 5).expect("run").evaluations
        };
        let cma = |b: u64| {
            let s = Cmaes::new(CmaesConfig {
                max_evaluations: b,
                ..CmaesConfig::default()
            })
            .expect("valid");
            move || s.run(obj, 5).expect("run").evaluations
        };
        let (a_small, e_small) = count(&robust(budget_pair.0));
        let (a_big, e_big) = count(&robust(budget_pair.1));
        assert!(e_big > 10 * e_small, "{e_big} vs {e_small} evaluations");
        assert_eq!(a_small, a_big, "robust swarm allocations");
        let (c_small, f_small) = count(&cma(budget_pair.0));
        let (c_big, f_big) = count(&cma(budget_pair.1));
        assert!(f_big > 10 * f_small, "{f_big} vs {f_small} evaluations");
        assert_eq!(c_small, c_big, "CMA-ES allocations");
    }
}
