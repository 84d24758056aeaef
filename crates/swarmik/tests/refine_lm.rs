//! Levenberg–Marquardt refinement and LM with restarts on the paper robots.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;
use swarmik::goal::{EeTarget, Goal};
use swarmik::kinematics::pose_errors;
use swarmik::lm::{refine, solve_lm, LmBudget, LmStop, RefineConfig, RefineStop, RefineWorkspace};
use swarmik::model::builtin;
use swarmik::{Error, Robot};

type R = Result<(), Box<dyn std::error::Error>>;

fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .map(|j| j.lower + (j.upper - j.lower) * rng.random::<f64>())
        .collect()
}

/// Independent check by FK: largest position and orientation error over end-effectors.
fn fk_errors(robot: &Robot, goal: &Goal, q: &[f64]) -> Result<(f64, f64), Error> {
    let poses = robot.fk(q)?;
    let mut worst = (0.0f64, 0.0f64);
    for (p, t) in poses.iter().zip(&goal.targets) {
        let (ep, eo) = pose_errors(p, &t.pose);
        worst = (worst.0.max(ep), worst.1.max(eo));
    }
    Ok(worst)
}

#[test]
fn converges_from_near_a_solution_in_few_iterations() -> R {
    let robot = builtin("articulated6_big")?;
    // 1e-10 mm (the robot's unit) = 1e-13 m.
    let cfg = RefineConfig {
        polish_steps: 0,
        ..Default::default()
    }
    .check()?
    .with_tolerances(swarmik::Tolerances {
        position_m: 1e-13,
        orientation_rad: 1e-12,
    })?;
    let mut ws = RefineWorkspace::new(&robot);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut total_iterations = 0;
    let n = 50;
    for _ in 0..n {
        let qs = random_q(&robot, &mut rng);
        let goal = Goal::from_fk(&robot, &qs)?;
        // Start within ±0.02 rad of the solution.
        let mut q: Vec<f64> = qs
            .iter()
            .map(|v| v + 0.04 * (rng.random::<f64>() - 0.5))
            .collect();
        let out = refine(&robot, &goal, &mut q, &cfg, &mut ws)?;
        assert!(out.converged, "{out:?}");
        assert!(out.iterations <= 15, "{} iterations", out.iterations);
        total_iterations += out.iterations;
        let (ep, eo) = fk_errors(&robot, &goal, &q)?;
        assert!(ep <= 1e-10 && eo <= 1e-12, "{ep:e} mm, {eo:e} rad");
        assert!(robot.within_limits(&q));
    }
    let mean = total_iterations as f64 / n as f64;
    assert!(mean <= 10.0, "mean {mean} iterations");
    Ok(())
}

#[test]
fn default_polish_reaches_near_machine_precision() -> R {
    let robot = builtin("articulated6_small")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut tiny = 0;
    for i in 0..20 {
        let goal = Goal::from_fk(&robot, &random_q(&robot, &mut rng))?;
        let rep = solve_lm(&robot, &goal, None, &cfg, i, &LmBudget::default())?;
        assert!(rep.converged);
        let (ep, eo) = fk_errors(&robot, &goal, &rep.q)?;
        assert!(ep <= 1e-3 && eo <= 1e-6);
        tiny += (ep < 1e-10 && eo < 1e-13) as usize;
    }
    // Two polish steps after 1 µm reach ~1e-13 mm except near singular configurations, where
    // convergence is only linear.
    assert!(tiny >= 17, "{tiny}/20 below 1e-10 mm");
    Ok(())
}

#[test]
fn stanford6_converges_despite_its_rank_five_jacobian() -> R {
    let robot = builtin("stanford6")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut ws = RefineWorkspace::new(&robot);
    let n = 100;
    let (mut near_ok, mut lm_ok) = (0, 0);
    for i in 0..n {
        let qs = random_q(&robot, &mut rng);
        let goal = Goal::from_fk(&robot, &qs)?;
        let mut q: Vec<f64> = qs
            .iter()
            .zip(robot.joints())
            .map(|(v, j)| v + 0.02 * (j.upper - j.lower) * (rng.random::<f64>() - 0.5))
            .collect();
        near_ok += refine(&robot, &goal, &mut q, &cfg, &mut ws)?.converged as usize;
        let rep = solve_lm(&robot, &goal, None, &cfg, i, &LmBudget::default())?;
        if rep.converged {
            let (ep, eo) = fk_errors(&robot, &goal, &rep.q)?;
            assert!(ep <= 1e-3 && eo <= 1e-6);
            lm_ok += 1;
        }
    }
    assert!(near_ok >= 95, "{near_ok}/{n} from near the solution");
    assert!(lm_ok >= 99, "{lm_ok}/{n} with restarts");
    Ok(())
}

#[test]
fn dual_arm_solves_both_arms_as_one_problem() -> R {
    let robot = builtin("dual_arm17")?;
    assert_eq!(robot.end_effectors().len(), 2);
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let n = 30;
    let mut ok = 0;
    for i in 0..n {
        let goal = Goal::from_fk(&robot, &random_q(&robot, &mut rng))?;
        let rep = solve_lm(&robot, &goal, None, &cfg, i, &LmBudget::default())?;
        assert_eq!(rep.position_error.len(), 2);
        if rep.converged {
            let (ep, eo) = fk_errors(&robot, &goal, &rep.q)?;
            assert!(ep <= 1e-3 && eo <= 1e-6, "{ep:e} {eo:e}");
            assert!(robot.within_limits(&rep.q));
            ok += 1;
        }
    }
    assert!(ok >= 29, "{ok}/{n}");
    Ok(())
}

#[test]
fn position_only_goal_on_articulated3() -> R {
    let robot = builtin("articulated3")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for i in 0..30 {
        let p = robot.fk(&random_q(&robot, &mut rng))?[0].p;
        let goal = Goal::position_only(vec![p]);
        let rep = solve_lm(&robot, &goal, None, &cfg, i, &LmBudget::default())?;
        assert!(rep.converged);
        let reached = robot.fk(&rep.q)?[0].p;
        let d = (0..3)
            .map(|k| (reached[k] - p[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(d <= 1e-3, "{d:e} mm");
    }
    Ok(())
}

#[test]
fn position_only_goal_on_a_redundant_problem() -> R {
    // 6 joints, 3 constraints: the orientation rows carry no weight.
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut ws = RefineWorkspace::new(&robot);
    let mut ok = 0;
    for _ in 0..30 {
        let p = robot.fk(&random_q(&robot, &mut rng))?[0].p;
        let goal = Goal::position_only(vec![p]);
        let mut q = robot.middle();
        ok += refine(&robot, &goal, &mut q, &cfg, &mut ws)?.converged as usize;
    }
    assert!(ok >= 25, "{ok}/30 from the middle, single run");
    Ok(())
}

#[test]
fn a_free_axis_is_not_judged() -> R {
    // Position target with z far out of reach, but z freed by its per-axis tolerance.
    let robot = builtin("articulated3")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for i in 0..10 {
        let mut p = robot.fk(&random_q(&robot, &mut rng))?[0].p;
        p[2] += 1e5;
        let strict = Goal::position_only(vec![p]);
        let free = Goal {
            targets: vec![EeTarget::position_only(p).with_axis_tolerance([
                1e-3,
                1e-3,
                f64::INFINITY,
                1.0,
                1.0,
                1.0,
            ])],
        };
        let budget = LmBudget {
            max_attempts: 20,
            time_limit: None,
        };
        let rep = solve_lm(&robot, &free, None, &cfg, i, &budget)?;
        assert!(rep.converged);
        let reached = robot.fk(&rep.q)?[0].p;
        assert!((reached[0] - p[0]).abs() <= 1e-3 && (reached[1] - p[1]).abs() <= 1e-3);
        assert!(!solve_lm(&robot, &strict, None, &cfg, i, &budget)?.converged);
    }
    Ok(())
}

#[test]
fn unreachable_target_gives_best_effort_inside_limits() -> R {
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let mut goal = Goal::from_fk(&robot, &robot.middle())?;
    goal.targets[0].pose.p[0] += 1e4;
    let start_error = fk_errors(&robot, &goal, &robot.middle())?.0;
    let budget = LmBudget {
        max_attempts: 10,
        time_limit: None,
    };
    let rep = solve_lm(&robot, &goal, None, &cfg, 9, &budget)?;
    assert!(!rep.converged);
    assert_eq!(rep.stop, LmStop::AttemptsExhausted);
    assert_eq!(rep.attempts, 10);
    assert!(robot.within_limits(&rep.q));
    let err = fk_errors(&robot, &goal, &rep.q)?.0;
    assert!(
        err.is_finite() && err < start_error,
        "{err} vs {start_error}"
    );
    assert!((rep.position_error[0] - err).abs() < 1e-9);

    let mut ws = RefineWorkspace::new(&robot);
    let mut q = robot.middle();
    let out = refine(&robot, &goal, &mut q, &cfg, &mut ws)?;
    assert!(!out.converged);
    assert_ne!(out.stop, RefineStop::Converged);
    Ok(())
}

#[test]
fn limits_are_always_respected() -> R {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let cfg = RefineConfig::default().check()?;
    for name in swarmik::model::builtin_names() {
        let robot = builtin(name)?;
        let mut ws = RefineWorkspace::new(&robot);
        for _ in 0..20 {
            // Targets from joint vectors up to twice the range (often outside the limits) and
            // starts outside the limits too.
            let wide: Vec<f64> = robot
                .joints()
                .iter()
                .map(|j| j.middle() + (j.upper - j.lower) * (2.0 * rng.random::<f64>() - 1.0))
                .collect();
            let goal = Goal::from_fk(&robot, &wide)?;
            let mut q: Vec<f64> = robot
                .joints()
                .iter()
                .map(|j| j.middle() + (j.upper - j.lower) * (2.0 * rng.random::<f64>() - 1.0))
                .collect();
            let out = refine(&robot, &goal, &mut q, &cfg, &mut ws)?;
            assert!(robot.within_limits(&q), "{name}: {q:?}");
            if out.converged {
                let (ep, eo) = fk_errors(&robot, &goal, &q)?;
                assert!(ep <= 1e-3 && eo <= 1e-6);
            }
        }
    }
    Ok(())
}

#[test]
fn time_limit_is_honoured() -> R {
    let robot = builtin("dual_arm17")?;
    let cfg = RefineConfig::default().check()?;
    let mut goal = Goal::from_fk(&robot, &robot.middle())?;
    goal.targets[1].pose.p[2] += 1e4;
    let budget = LmBudget {
        max_attempts: usize::MAX,
        time_limit: Some(Duration::from_millis(20)),
    };
    let rep = solve_lm(&robot, &goal, None, &cfg, 1, &budget)?;
    assert_eq!(rep.stop, LmStop::TimeLimit);
    assert!(!rep.converged);
    assert!(rep.attempts >= 1);
    // Without the limit this would never stop: that it returns is the check (how closely
    // budgets are kept is measured by `swarmik bench budget`, not timed here).
    Ok(())
}

#[test]
fn same_seed_same_bits() -> R {
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let goal = Goal::from_fk(&robot, &random_q(&robot, &mut rng))?;
    let budget = LmBudget::default();
    let a = solve_lm(&robot, &goal, None, &cfg, 77, &budget)?;
    let b = solve_lm(&robot, &goal, None, &cfg, 77, &budget)?;
    assert_eq!(a.q, b.q);
    assert_eq!((a.attempts, a.iterations), (b.attempts, b.iterations));
    Ok(())
}

#[test]
fn bad_inputs_are_typed_errors() -> R {
    let robot = builtin("articulated6_big")?;
    let cfg = RefineConfig::default().check()?;
    let goal = Goal::from_fk(&robot, &robot.middle())?;
    let mut ws = RefineWorkspace::new(&robot);
    let mut short = vec![0.0; 5];
    assert!(matches!(
        refine(&robot, &goal, &mut short, &cfg, &mut ws),
        Err(Error::JointCount { .. })
    ));
    let mut nan = robot.middle();
    nan[2] = f64::NAN;
    assert!(matches!(
        refine(&robot, &goal, &mut nan, &cfg, &mut ws),
        Err(Error::NonFiniteJoint { .. })
    ));
    let two = Goal::from_fk(&builtin("dual_arm17")?, &builtin("dual_arm17")?.middle())?;
    assert!(matches!(
        refine(&robot, &two, &mut robot.middle(), &cfg, &mut ws),
        Err(Error::InvalidTarget(_))
    ));
    let other = builtin("articulated3")?;
    let mut q = other.middle();
    let g2 = Goal::from_fk(&other, &q)?;
    assert!(matches!(
        refine(&other, &g2, &mut q, &cfg, &mut ws),
        Err(Error::InvalidConfig(_))
    ));
    let zero = LmBudget {
        max_attempts: 0,
        time_limit: None,
    };
    assert!(matches!(
        solve_lm(&robot, &goal, None, &cfg, 0, &zero),
        Err(Error::InvalidConfig(_))
    ));
    Ok(())
}
