//! Closed-form IK: families detected on the shipped robots, every branch verified by the
//! model's own FK, branches compared with the numerical all-solutions search, perturbed
//! geometry.

#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarmik::analytic::{detect, AnalyticIk, AnalyticOptions, Family, Lifts, Refusal};
use swarmik::model::{EndEffectorSpec, Joint, JointKind, LengthUnit, Motion, Segment};
use swarmik::{Frame, Robot};

fn urdf(name: &str, tip: &str) -> Robot {
    let path = format!(
        "{}/../../robots/urdf/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    swarmik::model::urdf::from_file(path, "base_link", &[tip]).unwrap()
}

fn builtin(name: &str) -> Robot {
    swarmik::model::builtin(name).unwrap()
}

fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect()
}

/// Position error (robot unit) and rotation angle between two frames.
fn frame_error(a: &Frame, b: &Frame) -> (f64, f64) {
    let pe = (a.translation() - b.translation()).norm();
    let m = a.rotation_matrix().transpose() * b.rotation_matrix();
    let v = nalgebra::Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    (pe, (0.5 * v.norm()).atan2(0.5 * (m.trace() - 1.0)))
}

/// Solves `n` random reachable targets; every solution must verify by the model's FK (to
/// 1e-12 of the reach and 1e-12 rad) and lie inside the limits, and the joints that made
/// the target must be among the solutions. Returns the mean number of solutions.
fn check_all_branches(robot: &Robot, n: usize, seed: u64) -> f64 {
    let ik = AnalyticIk::new(robot).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let opts = AnalyticOptions::default();
    let mut total = 0;
    for _ in 0..n {
        let q = random_q(robot, &mut rng);
        let target = robot.fk(&q).unwrap()[0];
        let set = ik.solve(&target, &opts);
        assert!(
            !set.solutions.is_empty(),
            "{}: no solution for {q:?}",
            robot.name()
        );
        for s in &set.solutions {
            assert!(
                robot.within_limits(&s.q),
                "{}: {:?} outside the limits",
                robot.name(),
                s.q
            );
            let f = robot.fk(&s.q).unwrap()[0];
            let (pe, oe) = frame_error(&f, &target);
            assert!(
                pe <= 1e-12 * robot.reach(),
                "{}: position error {pe}",
                robot.name()
            );
            assert!(oe <= 1e-12, "{}: rotation error {oe}", robot.name());
        }
        let found = set
            .solutions
            .iter()
            .any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-6));
        assert!(
            found,
            "{}: the generating joints {q:?} are not among {:?}",
            robot.name(),
            set.solutions
                .iter()
                .map(|s| s.q.clone())
                .collect::<Vec<_>>()
        );
        total += set.solutions.len();
    }
    total as f64 / n as f64
}

#[test]
fn families_of_the_shipped_robots() {
    let ur5 = detect(&urdf("ur5", "tool0")).unwrap();
    assert_eq!(ur5.family, Family::ThreeParallelTwoIntersecting);
    assert!(!ur5.reversed);
    for name in ["articulated6_big", "articulated6_small"] {
        let d = detect(&builtin(name)).unwrap();
        assert!(
            matches!(
                d.family,
                Family::SphericalTwoParallel | Family::SphericalTwoIntersecting
            ),
            "{name}: {d:?}"
        );
    }
    // Stanford arm: spherical wrist, prismatic joint 3: family found, no closed form here.
    let st = detect(&builtin("stanford6")).unwrap();
    assert_eq!(st.family, Family::Spherical);
    assert!(matches!(
        AnalyticIk::new(&builtin("stanford6")),
        Err(Refusal::NotClosedForm(_))
    ));
    // Seven joints and trees are refused for the 6R solver.
    assert_eq!(detect(&urdf("panda7", "flange")), Err(Refusal::Dof(7)));
    assert!(matches!(
        detect(&builtin("dual_arm17")),
        Err(Refusal::NotSerial(_))
    ));
    assert_eq!(detect(&builtin("scara4")), Err(Refusal::Dof(4)));
}

#[test]
fn ur5_every_branch_verified() {
    let mean = check_all_branches(&urdf("ur5", "tool0"), 300, 1);
    // UR5's joints span ±2π: each of the 8 branches has 2 lifts per joint.
    assert!(mean > 8.0, "mean {mean}");
}

#[test]
fn spherical_wrist_arms_every_branch_verified() {
    for name in ["articulated6_big", "articulated6_small"] {
        check_all_branches(&builtin(name), 300, 2);
        check_all_branches(&urdf(name, "tool"), 100, 3);
    }
}

#[test]
fn nearest_lift_gives_one_per_branch() {
    let robot = urdf("ur5", "tool0");
    let ik = AnalyticIk::new(&robot).unwrap();
    let target = robot.fk(&[0.3, -1.2, 1.0, -0.5, 1.1, 0.2]).unwrap()[0];
    let all = ik.solve(&target, &AnalyticOptions::default());
    let one = ik.solve(
        &target,
        &AnalyticOptions {
            lifts: Lifts::Nearest,
            ..AnalyticOptions::default()
        },
    );
    assert_eq!(one.solutions.len(), 8);
    assert_eq!(one.branches, 8);
    // ±2π ranges: 2 lifts for each of the 6 joints (a value exactly at ±π aside).
    assert_eq!(all.solutions.len(), 8 * 64);
}

/// A 6R arm from standard DH rows `(a, α, d)`, metres, joint limits ±π.
fn dh_arm(rows: &[(f64, f64, f64); 6]) -> Robot {
    let joints = (0..6)
        .map(|i| Joint {
            name: format!("j{i}"),
            kind: JointKind::Revolute,
            lower: -std::f64::consts::PI,
            upper: std::f64::consts::PI,
        })
        .collect();
    let segs = rows
        .iter()
        .enumerate()
        .map(|(i, &(a, al, d))| {
            Segment::dh_standard(
                format!("s{i}"),
                i.checked_sub(1),
                a,
                al,
                d,
                0.0,
                Motion::Revolute(i),
            )
        })
        .collect();
    let ee = vec![EndEffectorSpec {
        name: "tool".into(),
        segment: 5,
        tool: Frame::from_xyz_rpy([0.01, 0.02, 0.05], [0.1, -0.2, 0.3]),
    }];
    Robot::try_new("dh", LengthUnit::Metre, joints, segs, ee, Frame::IDENTITY).unwrap()
}

const H: f64 = std::f64::consts::FRAC_PI_2;
/// UR5's standard DH table.
const UR5: [(f64, f64, f64); 6] = [
    (0.0, H, 0.089159),
    (-0.425, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, H, 0.10915),
    (0.0, -H, 0.09465),
    (0.0, 0.0, 0.0823),
];
/// A spherical-wrist arm with a shoulder offset (ABB IRB140-like, metres).
const IRB: [(f64, f64, f64); 6] = [
    (0.07, -H, 0.352),
    (0.36, 0.0, 0.0),
    (0.0, -H, 0.0),
    (0.0, H, 0.38),
    (0.0, -H, 0.0),
    (0.0, 0.0, 0.065),
];
/// A PUMA-like arm (axes 1, 2 intersect, spherical wrist).
const PUMA: [(f64, f64, f64); 6] = [
    (0.0, H, 0.0),
    (0.4318, 0.0, 0.0),
    (0.0203, -H, 0.15),
    (0.0, H, 0.4318),
    (0.0, -H, 0.0),
    (0.0, 0.0, 0.0),
];

#[test]
fn dh_families_every_branch_verified() {
    for (rows, fam) in [
        (UR5, Family::ThreeParallelTwoIntersecting),
        (IRB, Family::SphericalTwoParallel),
        (PUMA, Family::SphericalTwoIntersecting),
    ] {
        let r = dh_arm(&rows);
        assert_eq!(detect(&r).unwrap().family, fam);
        let mean = check_all_branches(&r, 200, 4);
        assert!(mean >= 2.0, "{fam:?}: mean {mean}");
    }
}

#[test]
fn generic_arm_has_no_family() {
    let r = dh_arm(&[
        (0.1, 0.7, 0.3),
        (0.4, -0.4, 0.05),
        (0.3, 1.1, 0.02),
        (0.05, 0.9, 0.3),
        (0.02, -1.2, 0.04),
        (0.01, 0.5, 0.1),
    ]);
    assert_eq!(detect(&r), Err(Refusal::NoFamily));
    assert!(AnalyticIk::new(&r).is_err());
}

/// Every solution the dense numerical search (`find_solutions`: LM from 2000 random starts)
/// finds is among the closed form's.
#[test]
fn no_branch_missing_that_the_numerical_search_finds() {
    use swarmik::ik::solutions::{find_solutions, same_solution, SolutionsConfig};
    use swarmik::lm::RefineConfig;
    for robot in [urdf("articulated6_big", "tool"), dh_arm(&UR5)] {
        let ik = AnalyticIk::new(&robot).unwrap();
        let cfg = RefineConfig::default().check().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..3 {
            let q = random_q(&robot, &mut rng);
            let target = robot.fk(&q).unwrap()[0];
            let goal = swarmik::goal::Goal::full_pose(vec![target]);
            let numeric =
                find_solutions(&robot, &goal, None, &cfg, &SolutionsConfig::default(), 3).unwrap();
            let closed = ik.solve(&target, &AnalyticOptions::default());
            assert!(!numeric.solutions.is_empty());
            for s in &numeric.solutions {
                assert!(
                    closed
                        .solutions
                        .iter()
                        .any(|c| same_solution(&robot, &c.q, &s.q, 1e-5)),
                    "{}: numerical solution {:?} missing",
                    robot.name(),
                    s.q
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Perturbed geometry: the family is detected (and every answer verifies by FK, the
    /// generating joints among them) or the arm is refused (the numerical path); never a
    /// wrong answer.
    #[test]
    fn perturbed_geometry_never_gives_a_wrong_answer(
        which in 0usize..3,
        exp in -13.0..-3.0f64,
        signs in proptest::collection::vec(-1.0..1.0f64, 18),
        qs in proptest::collection::vec(-3.0..3.0f64, 6),
    ) {
        let base = [UR5, IRB, PUMA][which];
        let eps = 10f64.powf(exp);
        let mut rows = base;
        for (i, r) in rows.iter_mut().enumerate() {
            r.0 += eps * signs[3 * i];
            r.1 += eps * signs[3 * i + 1];
            r.2 += eps * signs[3 * i + 2];
        }
        let robot = dh_arm(&rows);
        match AnalyticIk::new(&robot) {
            Err(_) => prop_assert!(eps > 1e-8, "refused at perturbation {eps}"),
            Ok(ik) => {
                let target = robot.fk(&qs).unwrap()[0];
                let set = ik.solve(&target, &AnalyticOptions::default());
                for s in &set.solutions {
                    let f = robot.fk(&s.q).unwrap()[0];
                    let (pe, oe) = frame_error(&f, &target);
                    prop_assert!(pe <= 1e-9 * robot.reach() && oe <= 1e-9, "{pe} {oe}");
                }
                prop_assert!(
                    set.solutions.iter().any(|s| s.q.iter().zip(&qs).all(|(a, b)| (a - b).abs() < 1e-6)),
                    "generating joints missing at perturbation {eps}"
                );
            }
        }
    }
}

/// Panda: a joint is locked so that a closed-form family remains; at every sample, every
/// branch verifies by FK, and at the generating value of the locked joint the generating
/// joints are among the branches.
#[test]
fn panda_with_one_joint_sampled() {
    use swarmik::analytic::{AnalyticIk7, Sampling};
    let robot = urdf("panda7", "flange");
    let ik = AnalyticIk7::new(&robot, None).unwrap();
    assert!(ik.detected().family.closed_form());
    let lock = ik.lock();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let opts = AnalyticOptions::default();
    for _ in 0..100 {
        let q = random_q(&robot, &mut rng);
        let target = robot.fk(&q).unwrap()[0];
        let mut values = ik.sample_values(&Sampling::Uniform(9));
        values.push(q[lock]);
        let sets = ik.solve(&target, &Sampling::Values(values), &opts);
        for set in &sets {
            for s in &set.solutions {
                assert!(robot.within_limits(&s.q));
                assert_eq!(s.q[lock], set.value);
                let (pe, oe) = frame_error(&robot.fk(&s.q).unwrap()[0], &target);
                assert!(pe <= 1e-12 * robot.reach() && oe <= 1e-12, "{pe} {oe}");
            }
        }
        let at_truth = sets.last().unwrap();
        assert!(
            at_truth.solutions.iter().any(|s| s
                .q
                .iter()
                .zip(&q)
                .all(|(a, b)| (a - b).abs() < 1e-6)),
            "generating joints {q:?} missing"
        );
    }
}

/// `nearest_to` polishes only the candidates it needs; its answer must be the solution of
/// the full set (every lift) nearest the reference, and verify by the model's FK.
#[test]
fn nearest_to_is_the_nearest_of_all_solutions() {
    let robots = [
        urdf("ur5", "tool0"),
        urdf("articulated6_big", "tool"),
        builtin("articulated6_small"),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let opts = AnalyticOptions::default();
    for robot in &robots {
        let ik = robot.analytic().unwrap();
        for _ in 0..200 {
            let q = random_q(robot, &mut rng);
            let reference = random_q(robot, &mut rng);
            let target = robot.fk(&q).unwrap()[0];
            let plain =
                |x: &[f64]| -> f64 { x.iter().zip(&reference).map(|(a, b)| (a - b).powi(2)).sum() };
            let near = ik.nearest_to(&target, &reference, &opts, plain);
            let best = ik
                .solve(&target, &opts)
                .solutions
                .into_iter()
                .min_by(|a, b| plain(&a.q).total_cmp(&plain(&b.q)))
                .unwrap();
            let s = near.solution.unwrap();
            assert!(robot.within_limits(&s.q));
            let (pe, oe) = frame_error(&robot.fk(&s.q).unwrap()[0], &target);
            assert!(pe <= 1e-12 * robot.reach() && oe <= 1e-12, "{pe} {oe}");
            assert!(
                (plain(&s.q) - plain(&best.q)).abs() <= 1e-9,
                "{}: nearest {:?} vs {:?}",
                robot.name(),
                s.q,
                best.q
            );
        }
    }
}

/// The closed-form solver is built once per robot and shared by its clones; robots without a
/// closed form say why.
#[test]
fn robot_keeps_its_closed_form_solver() {
    let robot = urdf("ur5", "tool0");
    let a = robot.analytic().unwrap() as *const AnalyticIk;
    let b = robot.analytic().unwrap() as *const AnalyticIk;
    assert_eq!(a, b);
    let clone = robot.clone();
    assert_eq!(clone.analytic().unwrap() as *const AnalyticIk, a);
    assert_eq!(clone, robot);
    assert!(matches!(builtin("scara4").analytic(), Err(Refusal::Dof(4))));
    assert!(matches!(
        builtin("dual_arm17").analytic(),
        Err(Refusal::NotSerial(_))
    ));
    assert!(matches!(
        builtin("stanford6").analytic(),
        Err(Refusal::NotClosedForm(_))
    ));
}

/// The default single solve (hybrid) takes the closed form first on a robot with a family
/// (its answer verified by FK, the nearest branch to the start point), and the numerical path
/// for goals the closed form does not cover and for robots without a family.
#[test]
fn hybrid_tries_the_closed_form_first() {
    use swarmik::{Goal, Solver};
    let robot = urdf("ur5", "tool0");
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..50 {
        let q = random_q(&robot, &mut rng);
        let goal = Goal::from_fk(&robot, &q).unwrap();
        let rep = Solver::default().solve(&robot, &goal).unwrap();
        assert!(rep.success);
        assert!(
            rep.method.starts_with("closed form: three_parallel"),
            "{}",
            rep.method
        );
        let (pe, oe) = frame_error(&robot.fk(&rep.joints).unwrap()[0], &goal.targets[0].pose);
        assert!(pe <= 1e-9 && oe <= 1e-9);
        // The same answer as the closed form's nearest solution to the middle of the limits.
        let mid = robot.middle();
        let an = Solver::with_algorithm(swarmik::Algorithm::Analytic)
            .solve(&robot, &goal)
            .unwrap();
        assert_eq!(an.joints, rep.joints);
        assert!(robot.within_limits(&rep.joints) && mid.len() == 6);
    }
    // A position-only goal: the numerical path.
    let goal = Goal::position_only(vec![[0.3, 0.2, 0.4]]);
    let rep = Solver::default().solve(&robot, &goal).unwrap();
    assert_eq!(rep.method, "");
    // No family: the hybrid as before.
    let a3 = builtin("articulated3");
    let goal = Goal::from_fk(&a3, &[0.3, 0.2, -0.4]).unwrap();
    let rep = Solver::default().solve(&a3, &goal).unwrap();
    assert!(rep.success && rep.method.is_empty() && rep.refine_iterations > 0);
}

/// A 7-joint arm through the solver: with a swept joint, every branch of every sample is
/// returned, each verified by the model's FK; a joint that is not the robot's is an error, and
/// a sweep on a 6-joint arm takes the numerical path, saying why.
#[test]
fn solver_sweeps_a_joint_of_a_7r_arm() {
    use swarmik::analytic::{AnalyticIk7, Sweep};
    use swarmik::ik::solve::SolverConfig;
    use swarmik::{Algorithm, Goal, Solver};
    let robot = urdf("panda7", "flange");
    let lock = AnalyticIk7::new(&robot, None).unwrap().lock();
    let name = robot.joints()[lock].name.clone();
    let solver = |joint: &str, solutions: usize| {
        let mut cfg = SolverConfig::for_algorithm(Algorithm::Analytic);
        cfg.solutions = solutions;
        cfg.sweep = Some(Sweep {
            joint: joint.into(),
            samples: 8,
        });
        Solver::new(cfg).unwrap()
    };
    let (lo, hi) = (robot.joints()[lock].lower, robot.joints()[lock].upper);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut closed = 0;
    for _ in 0..40 {
        let q = random_q(&robot, &mut rng);
        let goal = Goal::from_fk(&robot, &q).unwrap();
        let rep = solver(&name, 0).solve(&robot, &goal).unwrap();
        assert!(
            rep.method.contains("swept over 8 samples"),
            "{}",
            rep.method
        );
        if !rep.method.starts_with("closed form: ") {
            // No sample of the joint leaves the pose reachable inside the limits.
            assert!(rep.method.contains("finds no solution"), "{}", rep.method);
            continue;
        }
        closed += 1;
        assert!(rep.success && !rep.solutions.is_empty());
        for s in &rep.solutions {
            assert!(robot.within_limits(&s.joints));
            let (pe, oe) = frame_error(&robot.fk(&s.joints).unwrap()[0], &goal.targets[0].pose);
            assert!(pe <= 1e-12 * robot.reach() && oe <= 1e-12, "{pe} {oe}");
            let k = (s.joints[lock] - lo) / (hi - lo) * 7.0;
            assert!(
                (k - k.round()).abs() < 1e-9,
                "not a sample: {}",
                s.joints[lock]
            );
        }
        // One solution: the first of all (the nearest the middle of the limits).
        let one = solver(&name, 1).solve(&robot, &goal).unwrap();
        assert_eq!(one.joints, rep.solutions[0].joints);
    }
    assert!(closed >= 30, "{closed} of 40 targets in closed form");
    let goal = Goal::from_fk(&robot, &robot.middle()).unwrap();
    assert!(solver("no_such_joint", 0).solve(&robot, &goal).is_err());
    let ur5 = urdf("ur5", "tool0");
    let goal = Goal::from_fk(&ur5, &[0.3, -1.2, 1.0, -0.5, 1.1, 0.2]).unwrap();
    let j0 = ur5.joints()[0].name.clone();
    let rep = solver(&j0, 0).solve(&ur5, &goal).unwrap();
    assert!(
        rep.method.starts_with("numerical: sweeping"),
        "{}",
        rep.method
    );
}
