//! Forward kinematics against independent references: hand-derived closed forms
//! (articulated3, scara4), a plain 4×4 product chain for every paper robot, modified DH,
//! base and tool transforms, rotation orthonormality.
//!
//! Run: `cargo test -p swarmik --test kinematics_fk`

// Tests panic on failure by design.
#![allow(clippy::unwrap_used)]

mod kinematics_common;

use kinematics_common::*;
use nalgebra::{Matrix3, Matrix4, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use swarmik::model::RobotFile;
use swarmik::model::{
    EndEffectorSpec, FixedTransform, Joint, JointKind, LengthUnit, Motion, Segment,
};
use swarmik::{Frame, Robot};

/// Position tolerance (mm) for robots whose links are ≲ 1 m: ~1e4 ulp of the reach.
const TOL_P: f64 = 1e-9;
/// Rotation-entry tolerance.
const TOL_R: f64 = 1e-13;

fn assert_frame_eq(f: &Frame, m: &Matrix4<f64>, what: &str) {
    let (dp, dr) = frame_vs_matrix(f, m);
    assert!(
        dp <= TOL_P && dr <= TOL_R,
        "{what}: position differs by {dp:e}, rotation by {dr:e}\nswarmik {:?}\nreference {m}",
        f
    );
}

/// articulated3 (Table 2): rows (a, d, α) = (70, 200, −π/2), (150, 0, 0), (150, 0, 0).
///
/// With c1 = cos q1, s23 = sin(q2+q3), … the hand-derived pose is
///   p = ( c1·(70 + 150 c2 + 150 c23),  s1·(70 + 150 c2 + 150 c23),  200 − 150 s2 − 150 s23 )
///   x = ( c1 c23,  s1 c23,  −s23 )
///   y = ( −c1 s23, −s1 s23, −c23 )
///   z = ( −s1,  c1,  0 )
/// (frame 1 after Rz(q1)·Tz(200)·Tx(70)·Rx(−π/2) has x1 = (c1, s1, 0), y1 = (0, 0, −1),
/// z1 = (−s1, c1, 0); joints 2 and 3 form a planar 2R arm in the x1–y1 plane.)
fn articulated3_closed_form(q: &[f64]) -> Matrix4<f64> {
    let (s1, c1) = q[0].sin_cos();
    let (s2, c2) = q[1].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let r = 70.0 + 150.0 * c2 + 150.0 * c23;
    Matrix4::new(
        c1 * c23,
        -c1 * s23,
        -s1,
        c1 * r,
        s1 * c23,
        -s1 * s23,
        c1,
        s1 * r,
        -s23,
        -c23,
        0.0,
        200.0 - 150.0 * s2 - 150.0 * s23,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// scara4 (Table 1): Tz(q1) · Rz(q2)Tx(350) · Rz(q3)Tx(350) · Rz(q4)Tz(200); every α = 0, so
///   p = ( 350 c2 + 350 c23,  350 s2 + 350 s23,  q1 + 200 ),   R = Rz(q2 + q3 + q4).
fn scara4_closed_form(q: &[f64]) -> Matrix4<f64> {
    let (s2, c2) = q[1].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let (s, c) = (q[1] + q[2] + q[3]).sin_cos();
    Matrix4::new(
        c,
        -s,
        0.0,
        350.0 * (c2 + c23),
        s,
        c,
        0.0,
        350.0 * (s2 + s23),
        0.0,
        0.0,
        1.0,
        q[0] + 200.0,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn check_closed_form(name: &str, closed: fn(&[f64]) -> Matrix4<f64>) {
    let robot = swarmik::model::builtin(name).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0001);
    let mut qs = vec![robot.ideal_joints().unwrap().to_vec(), robot.middle()];
    qs.push(robot.lower());
    qs.push(robot.upper());
    for _ in 0..200 {
        qs.push(random_joints(&robot, &mut rng));
    }
    for q in &qs {
        let poses = robot.fk(q).unwrap();
        assert_eq!(poses.len(), 1);
        assert_frame_eq(&poses[0], &closed(q), &format!("{name} at {q:?}"));
    }
}

#[test]
fn articulated3_matches_closed_form() {
    check_closed_form("articulated3", articulated3_closed_form);
}

#[test]
fn scara4_matches_closed_form() {
    check_closed_form("scara4", scara4_closed_form);
}

#[test]
fn articulated3_known_pose_at_zero() {
    // q = 0: the arm is stretched along x at height 200: p = (370, 0, 200).
    let robot = swarmik::model::builtin("articulated3").unwrap();
    let p = robot.fk(&[0.0, 0.0, 0.0]).unwrap()[0].p;
    assert!((p[0] - 370.0).abs() < 1e-12 && p[1].abs() < 1e-12 && (p[2] - 200.0).abs() < 1e-12);
}

#[test]
fn builtin_ideal_joints_match_table_18() {
    for r in paper_robots() {
        let robot = swarmik::model::builtin(r.name).unwrap();
        let ideal = robot
            .ideal_joints()
            .expect("every paper robot has ideal joints");
        let want = r.ideal();
        assert_eq!(ideal.len(), want.len(), "{}", r.name);
        for (i, (a, b)) in ideal.iter().zip(&want).enumerate() {
            assert!((a - b).abs() < 1e-14, "{} joint {i}: {a} vs {b}", r.name);
        }
    }
}

#[test]
fn builtin_models_match_paper_tables() {
    for r in paper_robots() {
        let robot = swarmik::model::builtin(r.name).unwrap();
        assert_eq!(robot.dof(), r.dof(), "{}", r.name);
        assert_eq!(robot.unit(), LengthUnit::Millimetre, "{}", r.name);
        for (j, (joint, row)) in robot.joints().iter().zip(r.rows()).enumerate() {
            let kind = match row.var {
                Var::Theta => JointKind::Revolute,
                Var::D => JointKind::Prismatic,
            };
            assert_eq!(joint.kind, kind, "{} joint {j}", r.name);
            assert_eq!(
                (joint.lower, joint.upper),
                (row.lower, row.upper),
                "{} joint {j}",
                r.name
            );
        }
    }
}

#[test]
fn every_paper_robot_at_ideal_joints_matches_matrix_chain() {
    for r in paper_robots() {
        let robot = swarmik::model::builtin(r.name).unwrap();
        let q = r.ideal();
        let poses = robot.fk(&q).unwrap();
        let reference = r.fk(&q);
        assert_eq!(poses.len(), reference.len(), "{}", r.name);
        for (name, m) in &reference {
            let k = robot
                .end_effector_index(name)
                .unwrap_or_else(|| panic!("{}: no end-effector `{name}`", r.name));
            assert_frame_eq(
                &poses[k],
                m,
                &format!("{} / {name} at ideal joints", r.name),
            );
        }
    }
}

#[test]
fn dual_arm_has_two_distinct_end_effectors() {
    let robot = swarmik::model::builtin("dual_arm17").unwrap();
    let names: Vec<&str> = robot
        .end_effectors()
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(names, ["arm_a", "arm_b"]);
    let poses = robot.fk(robot.ideal_joints().unwrap()).unwrap();
    let gap = (poses[0].translation() - poses[1].translation()).norm();
    assert!(gap > 100.0, "the two hands are {gap} mm apart");
    // arm_a is moved by the torso and a1..a8 only.
    let a = &robot.end_effectors()[0].joints;
    assert_eq!(a, &(0..9).collect::<Vec<_>>());
    let b = &robot.end_effectors()[1].joints;
    assert_eq!(b, &std::iter::once(0).chain(9..17).collect::<Vec<_>>());
}

#[test]
fn every_paper_robot_random_joints_match_matrix_chain() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0002);
    for r in paper_robots() {
        let robot = swarmik::model::builtin(r.name).unwrap();
        for _ in 0..100 {
            let q = random_joints(&robot, &mut rng);
            let poses = robot.fk(&q).unwrap();
            for (name, m) in r.fk(&q) {
                let k = robot.end_effector_index(name).unwrap();
                assert_frame_eq(&poses[k], &m, &format!("{} / {name} at {q:?}", r.name));
            }
        }
    }
}

fn det3(r: &Matrix3<f64>) -> f64 {
    r.determinant()
}

#[test]
fn rotations_are_orthonormal_and_proper() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0003);
    for name in swarmik::model::builtin_names() {
        let robot = swarmik::model::builtin(name).unwrap();
        for _ in 0..200 {
            let q = random_joints(&robot, &mut rng);
            for f in robot.fk(&q).unwrap() {
                let r = f.rotation_matrix();
                let err = (r.transpose() * r - Matrix3::identity()).abs().max();
                assert!(err < 1e-14, "{name}: RᵀR − I = {err:e} at {q:?}");
                assert!(
                    (det3(&r) - 1.0).abs() < 1e-14,
                    "{name}: det R = {}",
                    det3(&r)
                );
                assert!(f.orthonormality_error() < 1e-14);
            }
        }
    }
}

/// A random modified-DH table: `(a, α, d, θ, prismatic?)`.
fn random_modified_rows(rng: &mut impl rand::Rng, n: usize) -> Vec<(f64, f64, f64, f64, bool)> {
    (0..n)
        .map(|i| {
            (
                rng.random_range(-500.0..500.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-300.0..300.0),
                rng.random_range(-3.0..3.0),
                i % 3 == 2,
            )
        })
        .collect()
}

fn modified_robot(rows: &[(f64, f64, f64, f64, bool)]) -> Robot {
    let mut joints = Vec::new();
    let mut segs = Vec::new();
    for (i, &(a, alpha, d, theta, prismatic)) in rows.iter().enumerate() {
        let (kind, motion, lo, hi) = if prismatic {
            (JointKind::Prismatic, Motion::Prismatic(i), -100.0, 100.0)
        } else {
            (JointKind::Revolute, Motion::Revolute(i), -3.0, 3.0)
        };
        joints.push(Joint {
            name: format!("j{i}"),
            kind,
            lower: lo,
            upper: hi,
        });
        let parent = i.checked_sub(1);
        segs.push(Segment::dh_modified(
            format!("s{i}"),
            parent,
            a,
            alpha,
            d,
            theta,
            motion,
        ));
    }
    let ee = EndEffectorSpec {
        name: "tool".into(),
        segment: rows.len() - 1,
        tool: Frame::IDENTITY,
    };
    Robot::try_new(
        "craig",
        LengthUnit::Millimetre,
        joints,
        segs,
        vec![ee],
        Frame::IDENTITY,
    )
    .unwrap()
}

#[test]
fn modified_dh_matches_craig_matrix_chain() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0004);
    for n in [1, 3, 6, 7] {
        for _ in 0..20 {
            let rows = random_modified_rows(&mut rng, n);
            let robot = modified_robot(&rows);
            let q = random_joints(&robot, &mut rng);
            let mut m = Matrix4::identity();
            for (i, &(a, alpha, d, theta, prismatic)) in rows.iter().enumerate() {
                let (d, theta) = if prismatic {
                    (d + q[i], theta)
                } else {
                    (d, theta + q[i])
                };
                m *= dh_modified(a, alpha, d, theta);
            }
            assert_frame_eq(
                &robot.fk(&q).unwrap()[0],
                &m,
                &format!("Craig chain {rows:?}"),
            );
        }
    }
}

/// A standard chain `A1…An` equals the modified chain with (a, α) shifted down one row,
/// followed by the tool `Tx(a_n)·Rx(α_n)`. Checked through robot files, in degrees.
#[test]
fn modified_file_with_shifted_rows_equals_standard_robot() {
    let standard = swarmik::model::builtin("articulated6_big").unwrap();
    let r = &paper_robots()[3];
    assert_eq!(r.name, "articulated6_big");
    let rows: Vec<Row> = r.rows().copied().collect();
    let mut text = String::from(
        "name = \"big_craig\"\nunit = \"mm\"\nconvention = \"modified\"\nangles = \"deg\"\n",
    );
    let last = rows[rows.len() - 1];
    text += &format!(
        "tool = {{ xyz = [{}, 0, 0], rpy = [{}, 0, 0] }}\n",
        last.a,
        last.alpha.to_degrees()
    );
    for (i, row) in rows.iter().enumerate() {
        let (a, alpha) = if i == 0 {
            (0.0, 0.0)
        } else {
            (rows[i - 1].a, rows[i - 1].alpha.to_degrees())
        };
        text += &format!(
            "[[joints]]\ntype = \"revolute\"\na = {a:?}\nalpha = {alpha:?}\nd = {:?}\nlimits = [-90, 90]\n",
            row.d
        );
    }
    let craig = RobotFile::parse(&text, "<test>").unwrap().build().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0005);
    for _ in 0..100 {
        let q = random_joints(&standard, &mut rng);
        let a = standard.fk(&q).unwrap()[0];
        let b = craig.fk(&q).unwrap()[0];
        assert_frame_eq(&b, &a.to_matrix4(), "modified vs standard");
    }
}

#[test]
fn base_and_tool_transforms_compose_on_both_sides() {
    // T = Base · A1 A2 A3 · Tool.
    let text = r#"
name = "a3_mounted"
unit = "mm"
angles = "deg"
base = { xyz = [10.0, -20.0, 30.0], rpy = [5.0, -10.0, 15.0] }
tool = { xyz = [0.0, 0.0, 50.0], rpy = [0.0, 90.0, 0.0] }
[[joints]]
type = "revolute"
a = 70.0
alpha = -90.0
d = 200.0
limits = [-90, 90]
[[joints]]
type = "revolute"
a = 150.0
limits = [-90, 90]
[[joints]]
type = "revolute"
a = 150.0
limits = [-90, 90]
"#;
    let robot = RobotFile::parse(text, "<test>").unwrap().build().unwrap();
    let rpy = |r: f64, p: f64, y: f64| {
        // R = Rz(yaw)·Ry(pitch)·Rx(roll), built from axis rotations.
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), p.to_radians())
            .to_homogeneous();
        rz(y.to_radians()) * ry * rx(r.to_radians())
    };
    let base =
        nalgebra::Translation3::new(10.0, -20.0, 30.0).to_homogeneous() * rpy(5.0, -10.0, 15.0);
    let tool = tz(50.0) * rpy(0.0, 90.0, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0006);
    for _ in 0..50 {
        let q = random_joints(&robot, &mut rng);
        let want = base * articulated3_closed_form(&q) * tool;
        assert_frame_eq(&robot.fk(&q).unwrap()[0], &want, "base·chain·tool");
    }
}

#[test]
fn general_fixed_transforms_match_matrix_product() {
    // A URDF-like segment: Pre = General, Post = General, revolute about the aligned z.
    let pre = Frame::from_xyz_rpy([1.0, 2.0, 3.0], [0.3, -0.2, 0.1]);
    let post = Frame::from_xyz_rpy([-4.0, 0.5, 2.0], [-0.7, 0.4, 1.1]);
    let seg = Segment::new(
        "s",
        None,
        FixedTransform::General(pre),
        0.25,
        1.5,
        Motion::Revolute(0),
        FixedTransform::General(post),
    );
    let joint = Joint {
        name: "j".into(),
        kind: JointKind::Revolute,
        lower: -3.0,
        upper: 3.0,
    };
    let ee = EndEffectorSpec {
        name: "tool".into(),
        segment: 0,
        tool: Frame::IDENTITY,
    };
    let robot = Robot::try_new(
        "g",
        LengthUnit::Metre,
        vec![joint],
        vec![seg],
        vec![ee],
        Frame::IDENTITY,
    )
    .unwrap();
    for q in [-2.0, -0.3, 0.0, 1.0, 2.9] {
        let want = pre.to_matrix4() * rz(0.25 + q) * tz(1.5) * post.to_matrix4();
        assert_frame_eq(&robot.fk(&[q]).unwrap()[0], &want, "Pre·Rz·Tz·Post");
    }
}

#[test]
fn quarter_turn_twists_are_exact_and_others_are_not_rounded() {
    let robot = swarmik::model::builtin("articulated3").unwrap();
    match robot.segments()[0].post {
        FixedTransform::TransXRotX { a, ca, sa } => assert_eq!((a, ca, sa), (70.0, 0.0, -1.0)),
        other => panic!("unexpected link {other:?}"),
    }
    for (alpha, ca, sa) in [
        (std::f64::consts::PI, -1.0, 0.0),
        (-std::f64::consts::PI, -1.0, 0.0),
        (3.0 * std::f64::consts::FRAC_PI_2, 0.0, -1.0),
        (0.0, 1.0, 0.0),
    ] {
        assert_eq!(
            FixedTransform::dh_link(1.0, alpha),
            FixedTransform::TransXRotX { a: 1.0, ca, sa },
            "alpha = {alpha}"
        );
    }
    // Angles that are not quarter turns keep their sine and cosine (to the 2 ulp of
    // `sin_cos`).
    for alpha in [1.5, std::f64::consts::FRAC_PI_2 + 1e-12, -0.3] {
        match FixedTransform::dh_link(1.0, alpha) {
            FixedTransform::TransXRotX { ca, sa, .. } => {
                let eps = 2.0 * f64::EPSILON;
                assert!((ca - alpha.cos()).abs() <= eps && (sa - alpha.sin()).abs() <= eps);
                assert!(ca != 0.0, "alpha = {alpha} was rounded to a quarter turn");
            }
            other => panic!("unexpected link {other:?}"),
        }
    }
    // At q = 0 the first joint frame's z axis points exactly along y (no 6e-17 residue).
    let f = robot.fk(&[0.0, 0.0, 0.0]).unwrap()[0];
    assert_eq!(f.z, [0.0, 1.0, 0.0]);
}

/// Batch FK against single FK, bit for bit, through both `eval` and `eval_lanes`.
fn assert_batch_matches_single(robot: &Robot, rng: &mut ChaCha8Rng, n: usize) {
    use swarmik::kinematics::{BatchFk, FkWorkspace};
    let dof = robot.dof();
    let ne = robot.end_effectors().len();
    let qs: Vec<f64> = (0..n).flat_map(|_| random_joints(robot, rng)).collect();
    let mut batch = BatchFk::new(robot);
    let mut out = vec![Frame::IDENTITY; n * ne];
    batch.eval(robot, &qs, &mut out);
    let mut lanes = vec![Frame::IDENTITY; n * ne];
    let mut visited = 0;
    batch.eval_lanes(robot, &qs, |start, m, poses| {
        assert_eq!(start, visited, "{}: chunks in order", robot.name());
        assert_eq!(poses.len(), ne);
        for k in 0..ne {
            for l in 0..m {
                lanes[(start + l) * ne + k] = poses.get(k).lane(l);
            }
        }
        visited += m;
    });
    assert_eq!(visited, n);
    let mut ws = FkWorkspace::new(robot);
    let mut single = vec![Frame::IDENTITY; ne];
    for i in 0..n {
        robot.fk_into(&qs[i * dof..(i + 1) * dof], &mut ws, &mut single);
        for k in 0..ne {
            assert_eq!(
                out[i * ne + k],
                single[k],
                "{}: eval, vector {i}",
                robot.name()
            );
            assert_eq!(
                lanes[i * ne + k],
                single[k],
                "{}: lanes, vector {i}",
                robot.name()
            );
        }
    }
}

#[test]
fn batch_fk_matches_single_fk_on_general_links_base_and_tool() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_0005);
    // Modified DH (the link transform comes before the joint), with a base and a tool.
    for n in [1, 4, 7] {
        let rows = random_modified_rows(&mut rng, n);
        let plain = modified_robot(&rows);
        let tool = Frame::from_xyz_rpy([10.0, -20.0, 35.0], [0.3, -0.2, 0.5]);
        let base = Frame::from_xyz_rpy([100.0, 0.0, -50.0], [-0.1, 0.4, 1.2]);
        let ee = EndEffectorSpec {
            name: "tool".into(),
            segment: rows.len() - 1,
            tool,
        };
        let robot = Robot::try_new(
            "craig_tool",
            LengthUnit::Millimetre,
            plain.joints().to_vec(),
            plain.segments().to_vec(),
            vec![ee],
            base,
        )
        .unwrap();
        for m in [1, 3, 4, 9] {
            assert_batch_matches_single(&robot, &mut rng, m);
        }
    }
    // URDF robots: general origins, arbitrary axes, fixed joints.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/");
    for (file, tip) in [("ur5.urdf", "tool0"), ("panda7.urdf", "flange")] {
        let robot =
            swarmik::model::urdf::from_file(format!("{dir}{file}"), "base_link", &[tip]).unwrap();
        assert_batch_matches_single(&robot, &mut rng, 11);
    }
    // The paper robots (trees and prismatic joints included).
    for name in swarmik::model::builtin_names() {
        let robot = swarmik::model::builtin(name).unwrap();
        assert_batch_matches_single(&robot, &mut rng, 6);
    }
}
