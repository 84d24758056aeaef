//! The geometric Jacobian against central finite differences of FK, on every built-in robot.
//!
//! Position columns: `(p(q + h·e_j) − p(q − h·e_j)) / 2h`. Angular columns from the rotation
//! difference: `S = (R(q + h·e_j) − R(q − h·e_j)) / 2h · R(q)ᵀ ≈ [ω_j]×`, and
//! `ω_j = vee((S − Sᵀ)/2)`. Both are O(h²) accurate.
//!
//! Run: `cargo test -p swarmik --test kinematics_jacobian`

// Tests panic on failure by design.
#![allow(clippy::unwrap_used)]

mod kinematics_common;

use kinematics_common::random_joints;
use nalgebra::{DMatrix, Matrix3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use swarmik::kinematics::FkWorkspace;
use swarmik::model;
use swarmik::model::JointKind;
use swarmik::{Frame, Robot};

/// Central-difference Jacobian, same layout as `Robot::jacobian`.
fn fd_jacobian(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let ne = robot.end_effectors().len();
    let mut jac = DMatrix::zeros(6 * ne, robot.dof());
    let here = robot.fk(q).unwrap();
    for j in 0..robot.dof() {
        // Step: 1e-6 rad for revolute joints, 1e-6 of the robot's length scale for prismatic.
        let h = match robot.joints()[j].kind {
            JointKind::Revolute => 1e-6,
            JointKind::Prismatic => 1e-6 * robot.reach(),
        };
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[j] += h;
        qm[j] -= h;
        let fp = robot.fk(&qp).unwrap();
        let fm = robot.fk(&qm).unwrap();
        for k in 0..ne {
            let dp = (fp[k].translation() - fm[k].translation()) / (2.0 * h);
            let dr: Matrix3<f64> = (fp[k].rotation_matrix() - fm[k].rotation_matrix()) / (2.0 * h);
            let s = dr * here[k].rotation_matrix().transpose();
            let w = [
                0.5 * (s[(2, 1)] - s[(1, 2)]),
                0.5 * (s[(0, 2)] - s[(2, 0)]),
                0.5 * (s[(1, 0)] - s[(0, 1)]),
            ];
            for i in 0..3 {
                jac[(6 * k + i, j)] = dp[i];
                jac[(6 * k + 3 + i, j)] = w[i];
            }
        }
    }
    jac
}

fn check_robot(name: &str, samples: usize, seed: u64) {
    let robot = model::builtin(name).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut qs = vec![robot.ideal_joints().unwrap().to_vec(), robot.middle()];
    for _ in 0..samples {
        qs.push(random_joints(&robot, &mut rng));
    }
    let ne = robot.end_effectors().len();
    // Finite differences: truncation ~h²·reach, round-off ~eps·reach/h ≈ 2e-10·reach.
    let tol_lin = 1e-7 * robot.reach();
    let tol_ang = 1e-7;
    for q in &qs {
        let jac = robot.jacobian(q).unwrap();
        assert_eq!(jac.shape(), (6 * ne, robot.dof()), "{name}");
        let fd = fd_jacobian(&robot, q);
        for k in 0..ne {
            for j in 0..robot.dof() {
                for i in 0..6 {
                    let (a, b) = (jac[(6 * k + i, j)], fd[(6 * k + i, j)]);
                    let tol = if i < 3 { tol_lin } else { tol_ang };
                    assert!(
                        (a - b).abs() <= tol,
                        "{name}: J[{},{j}] = {a} but finite differences give {b} at {q:?}",
                        6 * k + i
                    );
                }
            }
        }
        // The columns of joints that do not move an end-effector are exactly zero.
        for (k, e) in robot.end_effectors().iter().enumerate() {
            for j in (0..robot.dof()).filter(|j| !e.joints.contains(j)) {
                for i in 0..6 {
                    assert_eq!(jac[(6 * k + i, j)], 0.0, "{name}: J[{},{j}]", 6 * k + i);
                }
            }
        }
    }
}

#[test]
fn jacobian_scara4() {
    check_robot("scara4", 30, 1);
}

#[test]
fn jacobian_articulated3() {
    check_robot("articulated3", 30, 2);
}

#[test]
fn jacobian_articulated6_small() {
    check_robot("articulated6_small", 30, 3);
}

#[test]
fn jacobian_articulated6_big() {
    check_robot("articulated6_big", 30, 4);
}

#[test]
fn jacobian_stanford6() {
    check_robot("stanford6", 30, 5);
}

#[test]
fn jacobian_dual_arm17() {
    check_robot("dual_arm17", 30, 6);
}

#[test]
fn jacobian_into_reuses_buffers_and_writes_poses() {
    let robot = model::builtin("dual_arm17").unwrap();
    let mut ws = FkWorkspace::new(&robot);
    let mut poses = vec![Frame::IDENTITY; 2];
    let mut jac = DMatrix::from_element(12, 17, f64::NAN);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..10 {
        let q = random_joints(&robot, &mut rng);
        robot.jacobian_into(&q, &mut ws, &mut poses, &mut jac);
        assert_eq!(jac, robot.jacobian(&q).unwrap());
        assert_eq!(poses, robot.fk(&q).unwrap());
    }
}

#[test]
fn stanford6_jacobian_is_rank_5() {
    // The paper's Table 5 (docs/kinematics.md): the Stanford arm as printed is degenerate everywhere.
    let robot = model::builtin("stanford6").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..50 {
        let q = random_joints(&robot, &mut rng);
        // Scale the linear rows so both halves are O(1) before taking singular values.
        let mut jac = robot.jacobian(&q).unwrap();
        for i in 0..3 {
            for j in 0..6 {
                jac[(i, j)] /= robot.reach();
            }
        }
        let sv = jac.singular_values();
        let (min, max) = (sv.min(), sv.max());
        assert!(
            min <= 1e-14 * max,
            "smallest singular value {min:e} (largest {max:e})"
        );
        let second = {
            let mut v: Vec<f64> = sv.iter().copied().collect();
            v.sort_by(f64::total_cmp);
            v[1]
        };
        assert!(second > 1e-6 * max, "rank below 5: {sv:?}");
    }
}
