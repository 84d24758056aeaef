//! Robot files: round trip (parse → `to_toml_string` → parse) and every kind of bad input,
//! each of which must be an `Err` whose message names the problem.
//!
//! Run: `cargo test -p swarmik --test robot_files`

// Tests panic on failure by design.
#![allow(clippy::unwrap_used)]

use swarmik::model::{EndEffectorSpec, Joint, JointKind, LengthUnit, Motion, Segment};
use swarmik::model::{RobotFile, BUILTIN};
use swarmik::{Error, Frame, Robot};

fn parse_build(text: &str) -> swarmik::Result<Robot> {
    RobotFile::parse(text, "<test>")?.build()
}

fn err_message(text: &str) -> String {
    match parse_build(text) {
        Ok(r) => panic!("expected an error, got robot `{}`", r.name()),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(msg: &str, words: &[&str]) {
    for w in words {
        assert!(msg.contains(w), "message {msg:?} does not mention {w:?}");
    }
}

// ---------------------------------------------------------------- round trip

fn round_trip(text: &str, name: &str) {
    let file = RobotFile::parse(text, name).unwrap();
    let written = file.to_toml_string().unwrap();
    let again = RobotFile::parse(&written, "<written>")
        .unwrap_or_else(|e| panic!("{name}: cannot re-read what was written: {e}\n{written}"));
    assert_eq!(file, again, "{name}: file differs after the round trip");
    let (a, b) = (file.build().unwrap(), again.build().unwrap());
    assert_eq!(a, b, "{name}: model differs after the round trip");
    let q = a
        .ideal_joints()
        .map(<[f64]>::to_vec)
        .unwrap_or_else(|| a.middle());
    assert_eq!(a.fk(&q).unwrap(), b.fk(&q).unwrap(), "{name}: FK differs");
}

#[test]
fn every_builtin_round_trips() {
    for (name, text) in BUILTIN {
        round_trip(text, name);
    }
}

const TREE_FILE: &str = r#"
name = "y_tree"
unit = "m"
description = "a torso and two arms, modified DH, degrees, base and tools"
convention = "modified"
angles = "deg"
base = { xyz = [0.1, 0.2, 0.3], rpy = [10.0, 20.0, 30.0] }
ideal_joints = [10.0, 0.2, -30.0, 40.0]

[[chains]]
name = "torso"
[[chains.joints]]
name = "t"
type = "revolute"
d = 0.4
limits = [-170.0, 170.0]
[[chains.joints]]
type = "fixed"
a = 0.05
alpha = 90.0

[[chains]]
name = "left"
parent = "torso"
end_effector = "left_hand"
tool = { xyz = [0.0, 0.0, 0.1] }
[[chains.joints]]
name = "slide"
type = "prismatic"
theta = 15.0
limits = [0.0, 0.5]
[[chains.joints]]
name = "l2"
type = "revolute"
a = 0.3
alpha = -90.0

[[chains]]
name = "right"
parent = "torso"
end_effector = "right_hand"
[[chains.joints]]
name = "r1"
type = "revolute"
a = 0.2
theta = 5.0
"#;

#[test]
fn tree_file_round_trips() {
    round_trip(TREE_FILE, "y_tree");
    let robot = parse_build(TREE_FILE).unwrap();
    assert_eq!(robot.unit(), LengthUnit::Metre);
    assert_eq!(robot.dof(), 4);
    let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["t", "slide", "l2", "r1"]);
    // Revolute limits and ideal joints are converted from degrees; prismatic ones are not.
    assert!((robot.joints()[0].upper - 170f64.to_radians()).abs() < 1e-15);
    assert_eq!(robot.joints()[1].upper, 0.5);
    // A revolute joint without limits gets ±π.
    assert_eq!(robot.joints()[3].lower, -std::f64::consts::PI);
    let ideal = robot.ideal_joints().unwrap();
    assert!((ideal[0] - 10f64.to_radians()).abs() < 1e-15);
    assert_eq!(ideal[1], 0.2);
}

#[test]
fn defaults_apply_when_fields_are_left_out() {
    let robot =
        parse_build("name = \"min\"\nunit = \"mm\"\n[[joints]]\ntype = \"revolute\"\na = 100.0\n")
            .unwrap();
    // Standard DH, rad, end-effector `tool`, identity base and tool, limits ±π, joint `j1`.
    assert_eq!(robot.end_effectors()[0].name, "tool");
    assert_eq!(robot.joints()[0].name, "j1");
    assert_eq!(robot.joints()[0].upper, std::f64::consts::PI);
    assert_eq!(*robot.base(), Frame::IDENTITY);
    let p = robot.fk(&[std::f64::consts::FRAC_PI_2]).unwrap()[0].p;
    assert!(p[0].abs() < 1e-12 && (p[1] - 100.0).abs() < 1e-12 && p[2] == 0.0);
}

// ---------------------------------------------------------------- bad input

#[test]
fn unknown_robot_lists_the_known_ones() {
    for e in [
        swarmik::model::builtin("puma560").unwrap_err(),
        swarmik::model::load("puma560").unwrap_err(),
    ] {
        assert!(matches!(e, Error::UnknownRobot { .. }), "{e:?}");
        let msg = e.to_string();
        assert_mentions(&msg, &["puma560"]);
        assert_mentions(&msg, &swarmik::model::builtin_names());
    }
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let e = swarmik::model::load("no/such/robot.toml").unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert_mentions(&e.to_string(), &["no/such/robot.toml"]);
}

#[test]
fn wrong_joint_count_is_rejected() {
    let robot = swarmik::model::builtin("articulated3").unwrap();
    for q in [vec![], vec![0.0; 2], vec![0.0; 4]] {
        for e in [
            robot.fk(&q).unwrap_err(),
            robot.jacobian(&q).unwrap_err(),
            robot.check_joints(&q).unwrap_err(),
        ] {
            assert!(matches!(e, Error::JointCount { expected: 3, .. }), "{e:?}");
            assert_mentions(&e.to_string(), &["expected 3", &format!("got {}", q.len())]);
        }
    }
}

#[test]
fn non_finite_joints_are_rejected() {
    let robot = swarmik::model::builtin("articulated6_big").unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut q = vec![0.1; 6];
        q[4] = bad;
        for e in [robot.fk(&q).unwrap_err(), robot.jacobian(&q).unwrap_err()] {
            assert!(matches!(e, Error::NonFiniteJoint { index: 4, .. }), "{e:?}");
            assert_mentions(&e.to_string(), &["joint 4", "j5", "not a finite"]);
        }
    }
}

#[test]
fn joints_outside_limits_are_rejected_when_checked() {
    let robot = swarmik::model::builtin("scara4").unwrap();
    let mut q = robot.ideal_joints().unwrap().to_vec();
    robot.check_joints(&q).unwrap();
    q[0] = 301.0;
    let e = robot.check_joints(&q).unwrap_err();
    assert!(matches!(e, Error::OutsideLimits { index: 0, .. }), "{e:?}");
    assert_mentions(&e.to_string(), &["j1", "301", "outside its limits", "300"]);
    assert!(robot.check_joints_ignoring_limits(&q).is_ok());
    assert!(!robot.within_limits(&q));
    q[0] = 300.0;
    q[2] = -1.6;
    let e = robot.check_joints(&q).unwrap_err();
    assert!(matches!(e, Error::OutsideLimits { index: 2, .. }), "{e:?}");
    // Just inside the limits is fine; just outside (beyond round-off) is not.
    q[2] = -std::f64::consts::FRAC_PI_2;
    assert!(robot.check_joints(&q).is_ok());
    q[2] = -std::f64::consts::FRAC_PI_2 - 1e-9;
    assert!(robot.check_joints(&q).is_err());
}

#[test]
fn ideal_joints_outside_limits_or_of_wrong_length_are_rejected() {
    let base =
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"revolute\"\nlimits = [-1.0, 1.0]\n";
    let msg = err_message(&format!("ideal_joints = [2.0]\n{base}"));
    assert_mentions(&msg, &["ideal_joints", "outside its limits"]);
    let msg = err_message(&format!("ideal_joints = [0.0, 0.0]\n{base}"));
    assert_mentions(&msg, &["ideal_joints", "2 values", "1 joints"]);
}

#[test]
fn malformed_toml_reports_line_and_column() {
    let text = "name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = revolute\n";
    let e = parse_build(text).unwrap_err();
    assert!(matches!(e, Error::RobotFile { .. }), "{e:?}");
    let msg = e.to_string();
    assert_mentions(&msg, &["<test>", "line 4", "column"]);
}

#[test]
fn unknown_fields_and_bad_values_are_reported() {
    let msg =
        err_message("name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"revolute\"\nlength = 3\n");
    assert_mentions(&msg, &["length", "line 5"]);
    let msg = err_message("name = \"r\"\nunit = \"inch\"\n[[joints]]\ntype = \"revolute\"\n");
    assert_mentions(&msg, &["inch", "line 2"]);
    let msg = err_message("name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"spherical\"\n");
    assert_mentions(&msg, &["spherical", "line 4"]);
}

#[test]
fn missing_unit_is_reported() {
    let msg = err_message("name = \"r\"\n[[joints]]\ntype = \"revolute\"\n");
    assert_mentions(&msg, &["missing field `unit`"]);
}

#[test]
fn prismatic_joint_without_range_is_reported() {
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\nname = \"slider\"\ntype = \"prismatic\"\n",
    );
    assert_mentions(&msg, &["prismatic", "slider", "range"]);
}

#[test]
fn bad_limits_are_reported() {
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\nlimits = [1.0, -1.0]\n",
    );
    assert_mentions(&msg, &["`j`", "lower limit"]);
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"fixed\"\nlimits = [0.0, 1.0]\n[[joints]]\ntype = \"revolute\"\n",
    );
    assert_mentions(&msg, &["fixed row 1", "limits"]);
}

#[test]
fn empty_chain_is_reported() {
    let msg = err_message("name = \"r\"\nunit = \"mm\"\n");
    assert_mentions(&msg, &["empty"]);
    let msg = err_message("name = \"r\"\nunit = \"mm\"\n[[chains]]\nname = \"c\"\nend_effector = \"e\"\njoints = []\n");
    assert_mentions(&msg, &["chain `c`", "empty"]);
    // Only fixed rows: nothing to solve for.
    let msg = err_message("name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"fixed\"\na = 1.0\n");
    assert_mentions(&msg, &["empty", "no joints"]);
    // Through the model API as well.
    let e = Robot::try_new(
        "r",
        LengthUnit::Metre,
        vec![],
        vec![],
        vec![],
        Frame::IDENTITY,
    )
    .unwrap_err();
    assert_mentions(&e.to_string(), &["empty"]);
}

#[test]
fn tree_with_a_cycle_is_reported() {
    let msg = err_message(
        r#"
name = "loop"
unit = "mm"
[[chains]]
name = "a"
parent = "b"
end_effector = "ea"
joints = [{ type = "revolute" }]
[[chains]]
name = "b"
parent = "a"
joints = [{ type = "revolute" }]
"#,
    );
    assert_mentions(&msg, &["cycle", "\"a\"", "\"b\""]);
    let msg = err_message(
        "name = \"self\"\nunit = \"mm\"\n[[chains]]\nname = \"a\"\nparent = \"a\"\nend_effector = \"e\"\njoints = [{ type = \"revolute\" }]\n",
    );
    assert_mentions(&msg, &["cycle", "\"a\""]);
}

#[test]
fn dangling_parent_is_reported() {
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[chains]]\nname = \"arm\"\nparent = \"torso\"\nend_effector = \"e\"\njoints = [{ type = \"revolute\" }]\n",
    );
    assert_mentions(&msg, &["arm", "dangling parent", "torso"]);
}

#[test]
fn model_api_rejects_bad_parent_indices() {
    let joint = || Joint {
        name: "j".into(),
        kind: JointKind::Revolute,
        lower: -1.0,
        upper: 1.0,
    };
    let ee = |segment| EndEffectorSpec {
        name: "tool".into(),
        segment,
        tool: Frame::IDENTITY,
    };
    // Parent index pointing forward (a cycle or dangling reference).
    let segs = vec![Segment::dh_standard(
        "s0",
        Some(0),
        1.0,
        0.0,
        0.0,
        0.0,
        Motion::Revolute(0),
    )];
    let e = Robot::try_new(
        "r",
        LengthUnit::Metre,
        vec![joint()],
        segs,
        vec![ee(0)],
        Frame::IDENTITY,
    )
    .unwrap_err();
    assert_mentions(&e.to_string(), &["s0", "parent"]);
    // End-effector on a missing segment.
    let segs = vec![Segment::dh_standard(
        "s0",
        None,
        1.0,
        0.0,
        0.0,
        0.0,
        Motion::Revolute(0),
    )];
    let e = Robot::try_new(
        "r",
        LengthUnit::Metre,
        vec![joint()],
        segs,
        vec![ee(3)],
        Frame::IDENTITY,
    )
    .unwrap_err();
    assert_mentions(&e.to_string(), &["tool", "missing segment"]);
    // Non-finite link length.
    let segs = vec![Segment::dh_standard(
        "s0",
        None,
        f64::NAN,
        0.0,
        0.0,
        0.0,
        Motion::Revolute(0),
    )];
    let e = Robot::try_new(
        "r",
        LengthUnit::Metre,
        vec![joint()],
        segs,
        vec![ee(0)],
        Frame::IDENTITY,
    )
    .unwrap_err();
    assert_mentions(&e.to_string(), &["s0", "non-finite"]);
}

#[test]
fn non_finite_file_values_are_reported() {
    let msg =
        err_message("name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"revolute\"\na = nan\n");
    assert_mentions(&msg, &["row 1", "`a`", "not finite"]);
    let msg = err_message("name = \"r\"\nunit = \"mm\"\ntool = { xyz = [inf, 0, 0] }\n[[joints]]\ntype = \"revolute\"\n");
    assert_mentions(&msg, &["tool", "non-finite"]);
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\ntype = \"revolute\"\nlimits = [-inf, 1.0]\n",
    );
    assert_mentions(&msg, &["non-finite limits"]);
}

#[test]
fn duplicate_names_are_reported() {
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\n",
    );
    assert_mentions(&msg, &["duplicate joint name `j`"]);
}

#[test]
fn tree_without_end_effector_is_reported() {
    let msg = err_message(
        "name = \"r\"\nunit = \"mm\"\n[[chains]]\nname = \"a\"\njoints = [{ type = \"revolute\" }]\n",
    );
    assert_mentions(&msg, &["end_effector"]);
}
