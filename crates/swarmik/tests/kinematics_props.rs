//! Property tests over random joint vectors inside the limits, on every paper robot:
//! FK equals the 4×4 matrix-chain reference, rotations stay orthonormal, batch FK equals
//! single FK bit for bit for batch sizes that are not multiples of the lane count.
//!
//! Run: `cargo test -p swarmik --test kinematics_props`

// Tests panic on failure by design.
#![allow(clippy::unwrap_used)]

mod kinematics_common;

use kinematics_common::*;
use proptest::prelude::*;
use swarmik::kinematics::{BatchFk, FkWorkspace, LANES};
use swarmik::model;
use swarmik::Frame;

/// Maps unit-interval draws onto the joint box of robot `r`.
fn scale(robot: &swarmik::Robot, u: &[f64]) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .zip(u)
        .map(|(j, &t)| j.lower + t * (j.upper - j.lower))
        .collect()
}

/// Index of a paper robot and enough unit draws for the largest (17 joints).
fn robot_and_unit() -> impl Strategy<Value = (usize, Vec<f64>)> {
    (0..6usize, prop::collection::vec(0.0..=1.0f64, 17))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn fk_equals_matrix_chain((ri, u) in robot_and_unit()) {
        let r = &paper_robots()[ri];
        let robot = model::builtin(r.name).unwrap();
        let q = scale(&robot, &u[..robot.dof()]);
        let poses = robot.fk(&q).unwrap();
        for (name, m) in r.fk(&q) {
            let k = robot.end_effector_index(name).unwrap();
            let (dp, dr) = frame_vs_matrix(&poses[k], &m);
            prop_assert!(dp <= 1e-9 && dr <= 1e-13, "{} {}: dp {:e} dr {:e}", r.name, name, dp, dr);
        }
    }

    #[test]
    fn rotations_stay_orthonormal((ri, u) in robot_and_unit()) {
        let robot = model::builtin(paper_robots()[ri].name).unwrap();
        let q = scale(&robot, &u[..robot.dof()]);
        for f in robot.fk(&q).unwrap() {
            let r = f.rotation_matrix();
            let err = (r.transpose() * r - nalgebra::Matrix3::identity()).abs().max();
            prop_assert!(err < 1e-14, "RᵀR − I = {:e}", err);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn batch_fk_equals_single_fk(
        ri in 0..6usize,
        n in (1..=41usize).prop_filter("not a multiple of the lane count", |n| n % LANES != 0),
        seed in any::<u64>(),
    ) {
        use rand::SeedableRng;
        let robot = model::builtin(paper_robots()[ri].name).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let dof = robot.dof();
        let ne = robot.end_effectors().len();
        let qs: Vec<f64> = (0..n).flat_map(|_| random_joints(&robot, &mut rng)).collect();
        let mut batch = BatchFk::new(&robot);
        // Pre-fill with garbage: every slot must be overwritten.
        let mut out = vec![Frame { p: [f64::NAN; 3], ..Frame::IDENTITY }; n * ne];
        batch.eval(&robot, &qs, &mut out);
        let mut ws = FkWorkspace::new(&robot);
        let mut single = vec![Frame::IDENTITY; ne];
        for i in 0..n {
            robot.fk_into(&qs[i * dof..(i + 1) * dof], &mut ws, &mut single);
            for k in 0..ne {
                let (b, s) = (&out[i * ne + k], &single[k]);
                let diff = (b.translation() - s.translation()).abs().max()
                    .max((b.rotation_matrix() - s.rotation_matrix()).abs().max());
                prop_assert!(diff <= 1e-12, "{}: vector {} of {}, ee {}: {:e}", robot.name(), i, n, k, diff);
                prop_assert_eq!(b, s, "{}: vector {} of {}, ee {} not bit-identical", robot.name(), i, n, k);
            }
        }
    }
}

#[test]
fn batch_fk_reuse_across_sizes_and_robots_does_not_leak_state() {
    // One BatchFk evaluated on n = 5 then n = 2: the second result must not depend on the first.
    let robot = model::builtin("articulated6_big").unwrap();
    let mut batch = BatchFk::new(&robot);
    let q5: Vec<f64> = (0..30).map(|i| 0.05 * i as f64 - 0.7).collect();
    let mut out5 = vec![Frame::IDENTITY; 5];
    batch.eval(&robot, &q5, &mut out5);
    let mut out2 = vec![Frame::IDENTITY; 2];
    batch.eval(&robot, &q5[..12], &mut out2);
    assert_eq!(out2[..], out5[..2]);
    let mut fresh = vec![Frame::IDENTITY; 2];
    BatchFk::new(&robot).eval(&robot, &q5[..12], &mut fresh);
    assert_eq!(fresh, out2);
}
