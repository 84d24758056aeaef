//! The swarm loop does not allocate: a run of T = 10 and a run of T = 1000 make exactly the
//! same number of heap allocations (all buffers are allocated before the first iteration).
//!
//! Own test binary, because it installs a counting global allocator; a single test, so no
//! other test thread allocates while it counts (the harness itself may, hence the minimum
//! over a few tries).

use std::alloc::System;

use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use swarmik::pso::{
    BoundaryMode, FnObjective, MutationConfig, NoObserver, NoPolish, Objective, Polish, Swarm,
    SwarmConfig,
};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

struct Nudge;

impl<O: Objective> Polish<O> for Nudge {
    fn every(&self) -> Option<usize> {
        Some(7)
    }
    fn polish(&mut self, _obj: &O, _ws: &mut O::Workspace, x: &mut [f64]) -> f64 {
        for v in x.iter_mut() {
            *v = 0.9 * *v + 0.03;
        }
        x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()
    }
}

fn allocations<O: Objective>(config: &SwarmConfig, obj: &O, polish: bool) -> (usize, usize) {
    let swarm = Swarm::new(config.check().expect("valid"));
    let region = Region::new(GLOBAL);
    let outcome = if polish {
        swarm.run(obj, 3, &mut NoObserver, &mut Nudge)
    } else {
        swarm.run(obj, 3, &mut NoObserver, &mut NoPolish)
    }
    .expect("run");
    let stats = region.change();
    drop(outcome);
    (stats.allocations, stats.reallocations)
}

#[test]
fn iterations_do_not_allocate() {
    let obj = FnObjective::new(vec![-5.0; 8], vec![5.0; 8], |x: &[f64]| {
        x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()
    });
    let configs = [
        SwarmConfig::default(),
        SwarmConfig {
            boundary: BoundaryMode::penalty(),
            ..SwarmConfig::default()
        },
        SwarmConfig {
            boundary: BoundaryMode::Resample,
            ..SwarmConfig::default()
        },
        SwarmConfig {
            // Mutation fires often: every 5 stalled iterations.
            mutation: Some(MutationConfig {
                stall_iterations: 5,
                ..Default::default()
            }),
            ..SwarmConfig::default()
        },
        SwarmConfig {
            max_time_ms: Some(60_000),
            max_evaluations: Some(1 << 40),
            ..SwarmConfig::default().with_preset("pso13").expect("preset")
        },
    ];
    for (k, base) in configs.iter().enumerate() {
        for polish in [false, true] {
            let short = SwarmConfig {
                iterations: 10,
                stop_on_goal: false,
                ..base.clone()
            };
            let long = SwarmConfig {
                iterations: 1000,
                ..short.clone()
            };
            // The test harness's own threads may allocate while we count (e.g. its first
            // output); that can only add, so the minimum over a few tries is the run's own
            // count. A loop that allocated would add ~1000 allocations to every long run.
            let a = (0..3).map(|_| allocations(&short, &obj, polish)).min();
            let b = (0..3).map(|_| allocations(&long, &obj, polish)).min();
            let (Some(a), Some(b)) = (a, b) else {
                unreachable!("three tries")
            };
            assert!(a.0 > 0, "the counter counts");
            assert_eq!(a, b, "config {k}, polish {polish}: T=10 vs T=1000");
        }
    }

    // The IK objective (batch FK + pose-error fitness + goal check) on a serial arm and the
    // tree, with MuPSO: the same holds.
    for name in ["articulated6_big", "dual_arm17"] {
        let robot = swarmik::model::builtin(name).expect("built-in");
        let goal = swarmik::goal::Goal::from_fk(&robot, robot.ideal_joints().expect("ideal"))
            .expect("goal");
        let obj = swarmik::ik::objective::PoseObjective::new(&robot, goal, 0.1, Default::default())
            .expect("objective");
        let short = SwarmConfig {
            iterations: 10,
            stop_on_goal: false,
            ..SwarmConfig::default().with_preset("mupso").expect("preset")
        };
        let long = SwarmConfig {
            iterations: 1000,
            ..short.clone()
        };
        let a = (0..3).map(|_| allocations(&short, &obj, false)).min();
        let b = (0..3).map(|_| allocations(&long, &obj, false)).min();
        assert_eq!(a, b, "{name}: T=10 vs T=1000");
    }
}
