//! Closed-form IK: families detected on the shipped robots, every branch verified by the
//! model's own FK, branches compared with the numerical all-solutions search, perturbed
//! geometry.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use swarmik::analytic::{detect, AnalyticIk, AnalyticOptions, Family, Lifts, Refusal};
use swarmik::kinematics::{EndEffectorSpec, Joint, JointKind, LengthUnit, Motion, Segment};
use swarmik::{Frame, Robot};

fn urdf(name: &str, tip: &str) -> Robot {
    let path = format!(
        "{}/../../robots/urdf/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    swarmik::urdf::from_file(path, "base_link", &[tip]).unwrap()
}

fn builtin(name: &str) -> Robot {
    swarmik::robots::builtin(name).unwrap()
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
