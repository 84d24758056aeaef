//! URDF mapping against an independent reference: each joint composed as
//! `origin · motion(axis, q)` with nalgebra isometries, on random chains with arbitrary axes
//! and origins; the joint order of trees; folding of fixed joints.

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use swarmik::model::urdf;
use swarmik::model::Motion;

#[derive(Debug, Clone)]
struct J {
    kind: &'static str,
    xyz: [f64; 3],
    rpy: [f64; 3],
    axis: [f64; 3],
}

fn joint_strategy() -> impl Strategy<Value = J> {
    let kind = prop_oneof![
        Just("revolute"),
        Just("continuous"),
        Just("prismatic"),
        Just("fixed")
    ];
    let axis = prop_oneof![
        Just([0.0, 0.0, 1.0]),
        Just([0.0, 0.0, -1.0]),
        Just([1.0, 0.0, 0.0]),
        Just([0.0, -2.0, 0.0]),
        Just([1e-9, 0.0, -1.0]),
        prop::array::uniform3(-1.0f64..1.0).prop_filter("non-zero", |a| {
            (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) > 1e-4
        }),
    ];
    (
        kind,
        prop::array::uniform3(-0.5f64..0.5),
        prop::array::uniform3(-3.2f64..3.2),
        axis,
    )
        .prop_map(|(kind, xyz, rpy, axis)| J {
            kind,
            xyz,
            rpy,
            axis,
        })
}

fn to_urdf(js: &[J]) -> String {
    let mut s = String::from(r#"<robot name="random"><link name="l0"/>"#);
    for (i, j) in js.iter().enumerate() {
        let limit = if j.kind == "prismatic" {
            r#"<limit lower="-0.3" upper="0.4" effort="1" velocity="1"/>"#
        } else {
            r#"<limit lower="-2" upper="2.5" effort="1" velocity="1"/>"#
        };
        s += &format!(
            r#"<link name="l{c}"/><joint name="j{i}" type="{k}"><parent link="l{i}"/><child link="l{c}"/><origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/>{limit}</joint>"#,
            j.xyz[0],
            j.xyz[1],
            j.xyz[2],
            j.rpy[0],
            j.rpy[1],
            j.rpy[2],
            j.axis[0],
            j.axis[1],
            j.axis[2],
            c = i + 1,
            k = j.kind,
        );
    }
    s + "</robot>"
}

/// The reference FK: Π origin_i · motion_i(q_i), with q consumed by the moving joints.
fn reference(js: &[J], q: &[f64]) -> Isometry3<f64> {
    let mut t = Isometry3::identity();
    let mut k = 0;
    for j in js {
        let origin = Isometry3::from_parts(
            Translation3::new(j.xyz[0], j.xyz[1], j.xyz[2]),
            UnitQuaternion::from_euler_angles(j.rpy[0], j.rpy[1], j.rpy[2]),
        );
        let axis = Unit::new_normalize(Vector3::from(j.axis));
        let motion = match j.kind {
            "fixed" => Isometry3::identity(),
            "prismatic" => {
                k += 1;
                Isometry3::from_parts(
                    Translation3::from(axis.into_inner() * q[k - 1]),
                    UnitQuaternion::identity(),
                )
            }
            _ => {
                k += 1;
                Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_axis_angle(&axis, q[k - 1]),
                )
            }
        };
        t = t * origin * motion;
    }
    t
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_chains_match_the_reference(
        js in prop::collection::vec(joint_strategy(), 1..8),
        t in prop::collection::vec(0.0f64..=1.0, 8),
    ) {
        let moving = js.iter().filter(|j| j.kind != "fixed").count();
        prop_assume!(moving > 0);
        let text = to_urdf(&js);
        let tip = format!("l{}", js.len());
        let robot = urdf::from_str(&text, "l0", &[&tip]).expect("valid URDF");
        prop_assert_eq!(robot.dof(), moving);
        // Fixed joints are folded: one segment per moving joint.
        prop_assert_eq!(robot.segments().len(), moving);
        let q: Vec<f64> = robot
            .joints()
            .iter()
            .zip(&t)
            .map(|(j, &t)| j.lower + t * (j.upper - j.lower))
            .collect();
        let pose = robot.fk(&q).expect("fk")[0];
        let want = reference(&js, &q);
        let dp = (pose.translation() - want.translation.vector).abs().max();
        let dr = (pose.rotation_matrix() - want.rotation.to_rotation_matrix().matrix()).abs().max();
        prop_assert!(dp < 1e-12 && dr < 1e-12, "position {:e}, rotation {:e}", dp, dr);

        // Jacobian against central differences of the reference.
        let jac = robot.jacobian(&q).expect("jacobian");
        let h = 1e-6;
        for c in 0..robot.dof() {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[c] += h;
            qm[c] -= h;
            let (tp, tm) = (reference(&js, &qp), reference(&js, &qm));
            let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
            let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
            for r in 0..3 {
                prop_assert!((jac[(r, c)] - v[r]).abs() < 1e-6, "linear J[{},{}]", r, c);
                prop_assert!((jac[(r + 3, c)] - w[r]).abs() < 1e-6, "angular J[{},{}]", r, c);
            }
        }
    }
}

/// A Y-shaped tree: b -s-> trunk, then two branches of two joints each, with fixed tips.
fn y_tree() -> String {
    let lim = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let j = |n: &str, p: &str, c: &str, x: f64| {
        format!(
            r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="{x} 0 0.1" rpy="0.3 0 0"/><axis xyz="0 1 0"/>{lim}</joint>"#
        )
    };
    let f = |n: &str, p: &str, c: &str| {
        format!(
            r#"<joint name="{n}" type="fixed"><parent link="{p}"/><child link="{c}"/><origin xyz="0 0 0.2" rpy="0 0.5 0"/></joint>"#
        )
    };
    let links = [
        "b", "trunk", "a1", "a2", "b1", "b2", "tip_a", "tip_b", "mount",
    ];
    let mut s = String::from(r#"<robot name="y">"#);
    for l in links {
        s += &format!(r#"<link name="{l}"/>"#);
    }
    s += &j("s", "b", "trunk", 0.0);
    s += &f("m", "trunk", "mount");
    s += &j("qa1", "mount", "a1", 0.1);
    s += &j("qa2", "a1", "a2", 0.2);
    s += &j("qb1", "mount", "b1", -0.1);
    s += &j("qb2", "b1", "b2", -0.2);
    s += &f("fa", "a2", "tip_a");
    s += &f("fb", "b2", "tip_b");
    s + "</robot>"
}

#[test]
fn tree_joint_order_follows_the_tips() {
    let names = |tips: &[&str]| -> Vec<String> {
        urdf::from_str(&y_tree(), "b", tips)
            .expect("valid")
            .joints()
            .iter()
            .map(|j| j.name.clone())
            .collect()
    };
    assert_eq!(
        names(&["tip_a", "tip_b"]),
        ["s", "qa1", "qa2", "qb1", "qb2"]
    );
    assert_eq!(
        names(&["tip_b", "tip_a"]),
        ["s", "qb1", "qb2", "qa1", "qa2"]
    );
    assert_eq!(names(&["tip_b"]), ["s", "qb1", "qb2"]);
    // A tip inside another tip's path.
    assert_eq!(names(&["tip_a", "a1"]), ["s", "qa1", "qa2"]);
    // From a link other than the root.
    assert_eq!(names(&["tip_a"])[0], "s");
    let sub = urdf::from_str(&y_tree(), "mount", &["tip_b"]).expect("valid");
    assert_eq!(sub.dof(), 2);
}

#[test]
fn tree_end_effectors_and_shared_joints() {
    let r = urdf::from_str(&y_tree(), "b", &["tip_b", "tip_a"]).expect("valid");
    let ees: Vec<&str> = r.end_effectors().iter().map(|e| e.name.as_str()).collect();
    assert_eq!(ees, ["tip_b", "tip_a"]);
    // Joint 0 (the shared trunk) moves both end-effectors; each arm only its own.
    assert_eq!(r.end_effectors()[0].joints, [0, 1, 2]);
    assert_eq!(r.end_effectors()[1].joints, [0, 3, 4]);
    // Moving only arm a's joints leaves tip_b where it was.
    let q0 = vec![0.2, -0.3, 0.4, 0.5, -0.6];
    let mut q1 = q0.clone();
    q1[3] = -0.9;
    q1[4] = 0.8;
    let (f0, f1) = (r.fk(&q0).expect("fk"), r.fk(&q1).expect("fk"));
    assert_eq!(f0[0], f1[0]);
    assert!((f0[1].translation() - f1[1].translation()).norm() > 1e-3);
    // Single-tip imports agree with the tree import.
    let a = urdf::from_str(&y_tree(), "b", &["tip_a"]).expect("valid");
    let fa = a.fk(&[q1[0], q1[3], q1[4]]).expect("fk")[0];
    assert!((fa.translation() - f1[1].translation()).norm() < 1e-14);
}

#[test]
fn a_tip_reached_through_fixed_joints_only() {
    let r = urdf::from_str(&y_tree(), "trunk", &["mount", "tip_a"]).expect("valid");
    assert_eq!(r.dof(), 2);
    let e = &r.end_effectors()[0];
    assert_eq!(r.segments()[e.segment].motion, Motion::Fixed);
    let pose = r.fk(&[0.3, 0.1]).expect("fk")[0];
    // mount is 0.2 along z of trunk, rotated by 0.5 about y.
    assert!((pose.translation() - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-15);
    assert!((pose.x[2] + 0.5f64.sin()).abs() < 1e-15);
}
