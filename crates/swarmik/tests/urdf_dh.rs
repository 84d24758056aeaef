//! The URDF versions of the DH robots (robots/urdf/, written by tools/dh_to_urdf.py) give the
//! same forward kinematics and Jacobian as the DH models, converted from mm to m.

use nalgebra::DMatrix;
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;
use swarmik::model::urdf;
use swarmik::model::{
    EndEffectorSpec, FixedTransform, Frame, Joint, JointKind, LengthUnit, Motion, Robot, Segment,
};

const MM: f64 = 1e-3;

fn urdf_path(name: &str) -> String {
    format!(
        "{}/../../robots/urdf/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The URDF robot for a built-in DH robot, with tips = the DH end-effector names.
fn pair(name: &str) -> (Robot, Robot) {
    let dh = swarmik::model::builtin(name).expect("built-in robot");
    let tips: Vec<String> = dh.end_effectors().iter().map(|e| e.name.clone()).collect();
    let tips: Vec<&str> = tips.iter().map(String::as_str).collect();
    let u = urdf::from_file(urdf_path(name), "base_link", &tips).expect("URDF loads");
    (dh, u)
}

/// Joint vector `t ∈ [0,1]^n` mapped into the limits of `robot`.
fn inside(robot: &Robot, t: &[f64]) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .zip(t)
        .map(|(j, &t)| j.lower + t * (j.upper - j.lower))
        .collect()
}

fn dh_to_metres(dh: &Robot, q: &[f64]) -> Vec<f64> {
    q.iter()
        .zip(dh.joints())
        .map(|(&v, j)| match j.kind {
            JointKind::Prismatic => v * MM,
            JointKind::Revolute => v,
        })
        .collect()
}

fn frames_close(a: &Frame, b: &Frame, scale_a: f64, tol: f64) -> Result<(), String> {
    let ra = a.rotation_matrix();
    let rb = b.rotation_matrix();
    let dr = (ra - rb).abs().max();
    let dp = (a.translation() * scale_a - b.translation()).abs().max();
    if dr <= tol && dp <= tol {
        Ok(())
    } else {
        Err(format!("rotation differs by {dr:e}, position by {dp:e} m"))
    }
}

fn check_robot(name: &str, t: &[f64]) -> Result<(), TestCaseError> {
    let (dh, u) = pair(name);
    prop_assert_eq!(dh.dof(), u.dof());
    let q_dh = inside(&dh, &t[..dh.dof()]);
    let q_u = dh_to_metres(&dh, &q_dh);
    prop_assert!(u.within_limits(&q_u), "{:?} outside URDF limits", q_u);
    let f_dh = dh.fk(&q_dh).expect("fk");
    let f_u = u.fk(&q_u).expect("fk");
    prop_assert_eq!(f_dh.len(), f_u.len());
    for (a, b) in f_dh.iter().zip(&f_u) {
        if let Err(m) = frames_close(a, b, MM, 1e-12) {
            return Err(TestCaseError::fail(format!("{name} q={q_dh:?}: {m}")));
        }
    }
    // Jacobian: linear rows scale by 1e-3 for revolute columns; prismatic columns are
    // dimensionless in the linear rows and zero in the angular rows.
    let j_dh = dh.jacobian(&q_dh).expect("jacobian");
    let j_u = u.jacobian(&q_u).expect("jacobian");
    let mut expect = j_dh.clone();
    for (c, joint) in dh.joints().iter().enumerate() {
        if joint.kind == JointKind::Revolute {
            for k in 0..dh.end_effectors().len() {
                for r in 0..3 {
                    expect[(6 * k + r, c)] *= MM;
                }
            }
        }
    }
    let diff: DMatrix<f64> = &expect - &j_u;
    prop_assert!(
        diff.abs().max() < 1e-12,
        "{} Jacobian differs by {:e}",
        name,
        diff.abs().max()
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn paper_robots_match_their_dh_models(t in prop::collection::vec(0.0f64..=1.0, 17)) {
        for name in swarmik::model::builtin_names() {
            check_robot(name, &t)?;
        }
    }

    #[test]
    fn ur5_and_panda_match_their_published_dh_tables(t in prop::collection::vec(0.0f64..=1.0, 7)) {
        for (name, tip, dh) in [("ur5", "tool0", ur5_dh()), ("panda7", "flange", panda_dh())] {
            let u = urdf::from_file(urdf_path(name), "base_link", &[tip]).expect("loads");
            prop_assert_eq!(u.dof(), dh.dof());
            let q = inside(&dh, &t[..dh.dof()]);
            let (a, b) = (&dh.fk(&q).expect("fk")[0], &u.fk(&q).expect("fk")[0]);
            if let Err(m) = frames_close(a, b, 1.0, 1e-12) {
                return Err(TestCaseError::fail(format!("{name}: {m}")));
            }
            let d = (dh.jacobian(&q).expect("j") - u.jacobian(&q).expect("j")).abs().max();
            prop_assert!(d < 1e-12, "{} Jacobian differs by {:e}", name, d);
        }
    }
}

fn revolute(name: String, lower: f64, upper: f64) -> Joint {
    Joint {
        name,
        kind: JointKind::Revolute,
        lower,
        upper,
    }
}

/// UR5, standard DH (Universal Robots' published table), built directly from DH segments.
fn ur5_dh() -> Robot {
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let tau = 2.0 * std::f64::consts::PI;
    let joints = (0..6)
        .map(|i| revolute(format!("q{i}"), -tau, tau))
        .collect();
    let segments = (0..6usize)
        .map(|i| {
            Segment::dh_standard(
                format!("s{i}"),
                i.checked_sub(1),
                a[i],
                alpha[i],
                d[i],
                0.0,
                Motion::Revolute(i),
            )
        })
        .collect();
    let ee = EndEffectorSpec {
        name: "tool0".into(),
        segment: 5,
        tool: Frame::IDENTITY,
    };
    Robot::try_new(
        "ur5_dh",
        LengthUnit::Metre,
        joints,
        segments,
        vec![ee],
        Frame::IDENTITY,
    )
    .expect("valid")
}

/// Panda, modified DH (Franka's published table) plus the flange, from DH segments.
fn panda_dh() -> Robot {
    let rows = [
        (0.0, 0.333, 0.0, -2.8973, 2.8973),
        (0.0, 0.0, -FRAC_PI_2, -1.7628, 1.7628),
        (0.0, 0.316, FRAC_PI_2, -2.8973, 2.8973),
        (0.0825, 0.0, FRAC_PI_2, -3.0718, -0.0698),
        (-0.0825, 0.384, -FRAC_PI_2, -2.8973, 2.8973),
        (0.0, 0.0, FRAC_PI_2, -0.0175, 3.7525),
        (0.088, 0.0, FRAC_PI_2, -2.8973, 2.8973),
    ];
    let joints = rows
        .iter()
        .enumerate()
        .map(|(i, r)| revolute(format!("q{i}"), r.3, r.4))
        .collect();
    let mut segments: Vec<Segment> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| {
            Segment::dh_modified(
                format!("s{i}"),
                i.checked_sub(1),
                r.0,
                r.2,
                r.1,
                0.0,
                Motion::Revolute(i),
            )
        })
        .collect();
    segments.push(Segment::new(
        "flange",
        Some(6),
        FixedTransform::Identity,
        0.0,
        0.107,
        Motion::Fixed,
        FixedTransform::Identity,
    ));
    let ee = EndEffectorSpec {
        name: "flange".into(),
        segment: 7,
        tool: Frame::IDENTITY,
    };
    Robot::try_new(
        "panda_dh",
        LengthUnit::Metre,
        joints,
        segments,
        vec![ee],
        Frame::IDENTITY,
    )
    .expect("valid")
}

#[test]
fn urdf_models_report_metres_names_and_limits() {
    let (dh, u) = pair("dual_arm17");
    assert_eq!(u.unit(), LengthUnit::Metre);
    assert_eq!(u.name(), "dual_arm17");
    let names: Vec<&str> = u.end_effectors().iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["arm_a", "arm_b"]);
    // Joint order: the torso, then arm a, then arm b, as in the DH model.
    let dh_names: Vec<&str> = dh.joints().iter().map(|j| j.name.as_str()).collect();
    let u_names: Vec<&str> = u.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(dh_names, u_names);
    for (a, b) in dh.joints().iter().zip(u.joints()) {
        assert_eq!(a.lower, b.lower);
        assert_eq!(a.upper, b.upper);
    }
    let (dh, u) = pair("scara4");
    assert_eq!(u.joints()[0].kind, JointKind::Prismatic);
    assert!((u.joints()[0].upper - dh.joints()[0].upper * MM).abs() < 1e-15);
}
