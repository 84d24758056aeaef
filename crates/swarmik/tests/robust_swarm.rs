//! The robust swarm and IPOP-CMA-ES: convergence, goals, budgets, determinism, bad configs,
//! and the hybrid's global search on an unreachable target.

#![allow(clippy::unwrap_used)]

use rayon::prelude::*;
use swarmik::ik::objective::DEFAULT_LAMBDA_M_PER_RAD;
use swarmik::ik::PoseObjective;
use swarmik::pso::{Cmaes, CmaesConfig, FnObjective, Objective, RobustConfig, RobustSwarm};
use swarmik::{Algorithm, Solver, SolverConfig};
use swarmik::{Goal, Tolerances};

fn sphere(d: usize) -> FnObjective<impl Fn(&[f64]) -> f64 + Sync> {
    FnObjective::new(vec![-5.0; d], vec![5.0; d], |x: &[f64]| {
        x.iter().map(|v| (v - 1.0) * (v - 1.0)).sum()
    })
}

#[test]
fn both_converge_on_the_shifted_sphere_within_the_budget() {
    let obj = sphere(10);
    for seed in 0..4 {
        let r = RobustSwarm::new(RobustConfig {
            max_evaluations: 30_000,
            ..RobustConfig::default()
        })
        .unwrap()
        .run(&obj, seed)
        .unwrap();
        assert!(
            r.best_fitness < 1e-10,
            "robust seed {seed}: {}",
            r.best_fitness
        );
        assert!(r.evaluations <= 30_000);
        let c = Cmaes::new(CmaesConfig {
            max_evaluations: 30_000,
            ..CmaesConfig::default()
        })
        .unwrap()
        .run(&obj, seed)
        .unwrap();
        assert!(
            c.best_fitness < 1e-10,
            "cma seed {seed}: {}",
            c.best_fitness
        );
        assert!(c.evaluations <= 30_000);
    }
}

#[test]
fn the_budget_is_never_exceeded_and_points_stay_in_the_box() {
    let obj = FnObjective::new(vec![-1.0, 0.0, 2.0], vec![1.0, 0.5, 9.0], |x: &[f64]| {
        assert!((-1.0..=1.0).contains(&x[0]) && (0.0..=0.5).contains(&x[1]));
        assert!((2.0..=9.0).contains(&x[2]));
        // Optimum outside the box: the edges are pulled at.
        (x[0] - 3.0).powi(2) + (x[1] + 1.0).powi(2) + (x[2] - 5.0).sin()
    });
    for budget in [17u64, 100, 1234, 9999] {
        let r = RobustSwarm::new(RobustConfig {
            max_evaluations: budget,
            ..RobustConfig::default()
        })
        .unwrap()
        .run(&obj, 1)
        .unwrap();
        assert!(r.evaluations <= budget, "{} > {budget}", r.evaluations);
        let c = Cmaes::new(CmaesConfig {
            max_evaluations: budget,
            ..CmaesConfig::default()
        })
        .unwrap()
        .run(&obj, 1)
        .unwrap();
        assert!(c.evaluations <= budget, "{} > {budget}", c.evaluations);
    }
}

fn ideal_objective(robot: &swarmik::Robot) -> PoseObjective<'_> {
    let q = robot.ideal_joints().unwrap().to_vec();
    let goal = Goal::from_fk(robot, &q).unwrap();
    PoseObjective::new(robot, goal, DEFAULT_LAMBDA_M_PER_RAD, Tolerances::default()).unwrap()
}

#[test]
fn the_robust_swarm_reaches_the_ideal_targets_and_repeats_bit_for_bit() {
    for name in ["articulated6_small", "stanford6"] {
        let robot = swarmik::model::builtin(name).unwrap();
        let obj = ideal_objective(&robot);
        let swarm = RobustSwarm::new(RobustConfig::default()).unwrap();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                (0..6u64)
                    .into_par_iter()
                    .map(|s| swarm.run(&obj, swarmik::seed::derive(7, s)).unwrap())
                    .collect::<Vec<_>>()
            })
        };
        let one = run(1);
        let two = run(2);
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.best, b.best);
            assert_eq!(a.best_fitness.to_bits(), b.best_fitness.to_bits());
            assert_eq!(a.evaluations, b.evaluations);
        }
        let mut ws = obj.workspace();
        for (i, o) in one.iter().enumerate() {
            assert!(o.evaluations <= 120_000);
            assert!(
                obj.report(&mut ws, &o.best).success,
                "{name} seed {i}: f {}",
                o.best_fitness
            );
        }
    }
}

#[test]
fn bad_configs_are_clear_errors() {
    let bad_robust = [
        RobustConfig {
            swarm_size: 1,
            ..RobustConfig::default()
        },
        RobustConfig {
            max_swarm_size: 0,
            ..RobustConfig::default()
        },
        RobustConfig {
            max_evaluations: 0,
            ..RobustConfig::default()
        },
        RobustConfig {
            w: f64::NAN,
            ..RobustConfig::default()
        },
        RobustConfig {
            c: -1.0,
            ..RobustConfig::default()
        },
        RobustConfig {
            velocity_clamp: 0.0,
            ..RobustConfig::default()
        },
        RobustConfig {
            swarm_stall: 0,
            ..RobustConfig::default()
        },
        RobustConfig {
            tol_x: f64::INFINITY,
            ..RobustConfig::default()
        },
        RobustConfig {
            max_time_ms: Some(0.0),
            ..RobustConfig::default()
        },
    ];
    for c in bad_robust {
        let e = RobustSwarm::new(c.clone()).unwrap_err().to_string();
        assert!(e.contains("robust swarm"), "{c:?}: {e}");
    }
    let bad_cma = [
        CmaesConfig {
            population: 1,
            ..CmaesConfig::default()
        },
        CmaesConfig {
            sigma0: f64::NAN,
            ..CmaesConfig::default()
        },
        CmaesConfig {
            sigma0: -0.1,
            ..CmaesConfig::default()
        },
        CmaesConfig {
            max_evaluations: 0,
            ..CmaesConfig::default()
        },
        CmaesConfig {
            tol_stagnation: f64::NAN,
            ..CmaesConfig::default()
        },
    ];
    for c in bad_cma {
        let e = Cmaes::new(c.clone()).unwrap_err().to_string();
        assert!(e.contains("CMA-ES"), "{c:?}: {e}");
    }
    // Through the solver's configuration too.
    let mut cfg = SolverConfig::for_algorithm(Algorithm::RobustSwarm);
    cfg.robust.max_evaluations = 0;
    assert!(Solver::new(cfg).is_err());
}

#[test]
fn an_unreachable_target_gets_the_globally_searched_closest_pose() {
    let robot = swarmik::model::builtin("articulated3").unwrap();
    let q = robot.ideal_joints().unwrap().to_vec();
    let mut poses = robot.fk(&q).unwrap();
    for p in poses[0].p.iter_mut() {
        *p *= 3.0; // far outside the reach
    }
    let goal = Goal::full_pose(poses);
    let solver = Solver::new(SolverConfig::for_algorithm(Algorithm::Hybrid)).unwrap();
    let a = solver.solve_seeded(&robot, &goal, 11).unwrap();
    assert!(!a.success);
    assert!(a.searched_globally);
    assert!(a.evaluations > 0);
    let b = solver.solve_seeded(&robot, &goal, 11).unwrap();
    assert_eq!(a.joints, b.joints);
    // The closest pose beats every one of 200 random postures.
    let obj = PoseObjective::new(
        &robot,
        goal,
        DEFAULT_LAMBDA_M_PER_RAD,
        Tolerances::default(),
    )
    .unwrap();
    let mut ws = obj.workspace();
    let mut f = [0.0];
    obj.evaluate(&mut ws, &a.joints, &mut f);
    let found = f[0];
    let (lo, hi) = (robot.lower(), robot.upper());
    for k in 0..200 {
        let t = (k as f64 + 0.5) / 200.0;
        let qk: Vec<f64> = lo
            .iter()
            .zip(&hi)
            .enumerate()
            .map(|(j, (l, h))| l + (h - l) * ((t * (j as f64 + 1.7) * 7.3).fract()))
            .collect();
        obj.evaluate(&mut ws, &qk, &mut f);
        assert!(found <= f[0] + 1e-9, "posture {k}: {} < {found}", f[0]);
    }
}
