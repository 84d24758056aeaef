//! Distinct solutions and the nearest solution.

use swarmik::goal::Goal;
use swarmik::ik::solutions::{
    find_solutions, normalised_distance, same_solution, solve_near, SolutionSet, SolutionsConfig,
    SolutionsStop,
};
use swarmik::kinematics::pose_errors;
use swarmik::lm::RefineConfig;
use swarmik::model::{builtin, RobotFile, BUILTIN};
use swarmik::Robot;

type R = Result<(), Box<dyn std::error::Error>>;

/// articulated6_big with every revolute range widened to ±π (all eight branches of its
/// spherical wrist arm fit).
fn wide_articulated6_big() -> Result<Robot, Box<dyn std::error::Error>> {
    let text = BUILTIN
        .iter()
        .find(|(n, _)| *n == "articulated6_big")
        .ok_or("no articulated6_big")?
        .1;
    let wide = text.replace(
        "limits = [-1.5707963267948966, 1.5707963267948966]",
        "limits = [-3.141592653589793, 3.141592653589793]",
    );
    assert_ne!(wide, text);
    Ok(RobotFile::parse(&wide, "<wide>")?.build()?)
}

fn check_set(robot: &Robot, goal: &Goal, set: &SolutionSet, threshold: f64) -> R {
    for (i, s) in set.solutions.iter().enumerate() {
        assert!(robot.within_limits(&s.q));
        let pose = robot.fk(&s.q)?[0];
        let (ep, eo) = pose_errors(&pose, &goal.targets[0].pose);
        assert!(ep <= 1e-3 && eo <= 1e-6, "{ep:e} {eo:e}");
        for o in &set.solutions[..i] {
            assert!(!same_solution(robot, &s.q, &o.q, threshold));
        }
        if i > 0 {
            assert!(set.solutions[i - 1].distance <= s.distance);
        }
        assert!((normalised_distance(robot, &s.q, &set.reference) - s.distance).abs() < 1e-12);
    }
    Ok(())
}

#[test]
fn all_eight_branches_then_the_ones_inside_the_paper_limits() -> R {
    let cfg = RefineConfig::default().check()?;
    let scfg = SolutionsConfig::default();
    // A pose close enough to the base that the shoulder-flip branches reach it too.
    let q_star = [0.3, -0.3, 1.2, 0.4, 0.6, 0.1];

    let wide = wide_articulated6_big()?;
    let goal = Goal::from_fk(&wide, &q_star)?;
    let all = find_solutions(&wide, &goal, None, &cfg, &scfg, 1)?;
    check_set(&wide, &goal, &all, scfg.distinct_threshold)?;
    assert_eq!(all.solutions.len(), 8, "{:?}", all.solutions);
    assert_eq!(all.stop, SolutionsStop::NoNewSolution);

    // The same branches filtered by the paper's ±π/2 limits must be exactly what a search
    // on the paper robot finds.
    let paper = builtin("articulated6_big")?;
    let inside: Vec<&[f64]> = all
        .solutions
        .iter()
        .map(|s| s.q.as_slice())
        .filter(|q| paper.within_limits(q))
        .collect();
    assert!(!inside.is_empty());
    let found = find_solutions(&paper, &goal, None, &cfg, &scfg, 2)?;
    check_set(&paper, &goal, &found, scfg.distinct_threshold)?;
    assert_eq!(found.solutions.len(), inside.len());
    for q in inside {
        assert!(found
            .solutions
            .iter()
            .any(|s| same_solution(&paper, &s.q, q, 1e-5)));
    }
    Ok(())
}

#[test]
fn k_solutions_and_the_nearest_one() -> R {
    let cfg = RefineConfig::default().check()?;
    let wide = wide_articulated6_big()?;
    let q_star = [0.3, 0.2, -0.5, 0.4, 0.6, 0.1];
    let goal = Goal::from_fk(&wide, &q_star)?;
    let three = SolutionsConfig {
        max_solutions: Some(3),
        ..Default::default()
    };
    let set = find_solutions(&wide, &goal, None, &cfg, &three, 5)?;
    assert_eq!(set.solutions.len(), 3);
    assert_eq!(set.stop, SolutionsStop::Enough);
    check_set(&wide, &goal, &set, three.distinct_threshold)?;

    // Near a point close to q*, the nearest solution is q* itself.
    let near: Vec<f64> = q_star.iter().map(|v| v + 0.05).collect();
    let best = solve_near(&wide, &goal, &near, &cfg, &SolutionsConfig::default(), 6)?
        .ok_or("no solution")?;
    assert!(same_solution(&wide, &best.q, &q_star, 1e-6), "{:?}", best.q);
    Ok(())
}

#[test]
fn deterministic_given_the_seed() -> R {
    let cfg = RefineConfig::default().check()?;
    let robot = builtin("articulated6_small")?;
    let goal = Goal::from_fk(&robot, &[0.2, 0.4, -0.3, 0.1, 0.5, -0.2])?;
    let scfg = SolutionsConfig {
        max_attempts: 200,
        ..Default::default()
    };
    let a = find_solutions(&robot, &goal, None, &cfg, &scfg, 3)?;
    let b = find_solutions(&robot, &goal, None, &cfg, &scfg, 3)?;
    assert_eq!(a.solutions, b.solutions);
    assert_eq!(a.attempts, b.attempts);
    Ok(())
}
