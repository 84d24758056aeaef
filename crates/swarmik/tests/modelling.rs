//! Flipped DH joints, mimic and locked joints, frames as matrices or quaternions, and MJCF
//! import: forward kinematics against independent references (the Robotics Toolbox, a NumPy
//! walk of the URDF, MuJoCo; fixtures written by `tools/reference/`), the batch FK against
//! the scalar FK, the Jacobian against finite differences, IK on random targets, and the
//! errors of bad input.

use serde_json::Value;
use std::time::Duration;
use swarmik::bench_ik::{bench_ik, BenchIkConfig};
use swarmik::kinematics::BatchFk;
use swarmik::model::JointRole;
use swarmik::{Frame, Goal, Robot, Solver};

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn repo(path: &str) -> String {
    format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))
}

fn json(name: &str) -> Value {
    let text = std::fs::read_to_string(data(name)).expect("fixture exists");
    serde_json::from_str(&text).expect("fixture is JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Largest difference between a frame and a reference position and row-major rotation.
fn frame_error(f: &Frame, p: &[f64], r: &[f64]) -> f64 {
    let m = f.to_rows();
    let mut e: f64 = 0.0;
    for i in 0..3 {
        e = e.max((m[i][3] - p[i]).abs());
        for j in 0..3 {
            e = e.max((m[i][j] - r[3 * i + j]).abs());
        }
    }
    e
}

fn matrix_error(f: &Frame, m: &Value) -> f64 {
    let rows: Vec<Vec<f64>> = m.as_array().expect("rows").iter().map(floats).collect();
    let p = [rows[0][3], rows[1][3], rows[2][3]];
    let r: Vec<f64> = (0..3).flat_map(|i| rows[i][..3].to_vec()).collect();
    frame_error(f, &p, &r)
}

fn flip_robot(name: &str) -> Robot {
    swarmik::model::load(&data(name)).expect("robot file loads")
}

fn mimic_robot(tips: &[&str]) -> Robot {
    swarmik::model::urdf::from_file(data("mimic_arm.urdf"), "base", tips).expect("URDF loads")
}

fn mjcf(path: &str, tips: &[&str]) -> Robot {
    swarmik::model::mjcf::from_file(repo(path), None, tips).expect("MJCF loads")
}

// ------------------------------------------------------------ independent references

#[test]
fn flipped_dh_joints_match_the_robotics_toolbox() {
    let reference = json("dh_flip_reference.json");
    for r in reference["robots"].as_array().expect("robots") {
        let file = r["file"].as_str().expect("file");
        let robot = flip_robot(file);
        assert_eq!(robot.segments()[0].scale(), -1.0, "{file}: joint 1 flipped");
        let mut unflipped = swarmik::model::RobotFile::parse(
            &std::fs::read_to_string(data(file)).expect("read"),
            file,
        )
        .expect("parse");
        unflipped.joints[0].flip = false;
        let unflipped = unflipped.build().expect("build");
        let (mut worst, mut worst_unflipped) = (0.0f64, 0.0f64);
        for c in reference_cases(r) {
            let q = floats(&c["q"]);
            let f = robot.fk(&q).expect("fk")[0];
            worst = worst.max(matrix_error(&f, &c["pose"]));
            let g = unflipped.fk(&q).expect("fk")[0];
            worst_unflipped = worst_unflipped.max(matrix_error(&g, &c["pose"]));
        }
        assert!(worst < 1e-12, "{file}: FK off the toolbox by {worst:e}");
        assert!(
            worst_unflipped > 0.05,
            "{file}: without flip the FK should be far off, is {worst_unflipped:e}"
        );
    }
}

fn reference_cases(v: &Value) -> &Vec<Value> {
    v["cases"].as_array().expect("cases")
}

#[test]
fn mimic_joints_match_a_numpy_walk_of_the_urdf() {
    let reference = json("mimic_reference.json");
    let tips: Vec<&str> = reference["tips"]
        .as_array()
        .expect("tips")
        .iter()
        .map(|t| t.as_str().expect("tip"))
        .collect();
    let robot = mimic_robot(&tips);
    let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
    let expected: Vec<&str> = reference["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|t| t.as_str().expect("name"))
        .collect();
    assert_eq!(names, expected, "the variables are the independent joints");
    // The leaders' ranges narrowed by their followers' limits, as the reference computes.
    for (j, (lo, hi)) in robot.joints().iter().zip(
        floats(&reference["lower"])
            .into_iter()
            .zip(floats(&reference["upper"])),
    ) {
        assert!(
            (j.lower - lo).abs() < 1e-15 && (j.upper - hi).abs() < 1e-15,
            "{}",
            j.name
        );
    }
    let roles: Vec<_> = robot.joint_map().joints().iter().map(|m| m.role).collect();
    assert!(matches!(
        roles[2],
        JointRole::Mimic { leader: 1, multiplier, offset } if multiplier == -1.0 && offset == 0.2
    ));
    let mut worst: f64 = 0.0;
    for c in reference_cases(&reference) {
        let q = floats(&c["q"]);
        let poses = robot.fk(&q).expect("fk");
        for (f, m) in poses.iter().zip(c["poses"].as_array().expect("poses")) {
            worst = worst.max(matrix_error(f, m));
        }
        // The follower values are within their own limits.
        let full = robot.model_joints(&q);
        for (m, v) in robot.joint_map().joints().iter().zip(&full) {
            assert!(m.joint.contains(*v), "{} = {v}", m.joint.name);
        }
    }
    assert!(worst < 1e-12, "FK off the NumPy walk by {worst:e}");
}

#[test]
fn mjcf_models_match_mujoco() {
    let reference = json("mjcf_fk_reference.json");
    for m in reference["models"].as_array().expect("models") {
        let file = m["file"].as_str().expect("file");
        let tips: Vec<&str> = m["tips"]
            .as_array()
            .expect("tips")
            .iter()
            .map(|t| t.as_str().expect("tip"))
            .collect();
        let robot = mjcf(file, &tips);
        let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
        let expected: Vec<&str> = m["joints"]
            .as_array()
            .expect("joints")
            .iter()
            .map(|t| t.as_str().expect("name"))
            .collect();
        assert_eq!(names, expected, "{file}: MuJoCo's joint order");
        for (j, (lo, hi)) in robot
            .joints()
            .iter()
            .zip(floats(&m["lower"]).into_iter().zip(floats(&m["upper"])))
        {
            assert!(
                (j.lower - lo).abs() < 1e-12 && (j.upper - hi).abs() < 1e-12,
                "{file}: limits of {}",
                j.name
            );
        }
        let mut worst: f64 = 0.0;
        for c in reference_cases(m) {
            let q = floats(&c["q"]);
            let poses = robot.fk(&q).expect("fk");
            for (f, p) in poses.iter().zip(c["poses"].as_array().expect("poses")) {
                worst = worst.max(frame_error(f, &floats(&p["p"]), &floats(&p["r"])));
            }
        }
        // MuJoCo composes in quaternions, swarmik in matrices: agreement to round-off.
        assert!(worst < 1e-12, "{file}: FK off MuJoCo by {worst:e}");
    }
}

// ------------------------------------------------------------ batch FK and Jacobian

fn test_robots() -> Vec<Robot> {
    let panda = mjcf("robots/mjcf/panda_like.xml", &["site:tcp", "left_finger"]);
    vec![
        flip_robot("jaco_flip.toml"),
        flip_robot("mico_flip.toml"),
        mimic_robot(&["finger_a", "finger_b"]),
        mimic_robot(&["finger_a", "finger_b"])
            .lock(&[("j2".into(), 0.4), ("fa".into(), 0.01)])
            .expect("lock"),
        mjcf("robots/mjcf/ur5e_like.xml", &["site:attachment_site"]),
        mjcf(
            "crates/swarmik/tests/data/mjcf_features.xml",
            &["site:tip", "l3"],
        ),
        panda.lock(&[("joint3".into(), 0.3)]).expect("lock"),
        panda,
    ]
}

fn random_q(robot: &Robot, k: usize) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let u = ((k * 7919 + i * 104_729) % 1000) as f64 / 1000.0;
            j.lower + (j.upper - j.lower) * u
        })
        .collect()
}

#[test]
fn batch_fk_gives_the_scalar_fk_bits_on_every_feature() {
    for robot in test_robots() {
        let n = 13; // not a multiple of the lane count
        let qs: Vec<f64> = (0..n).flat_map(|k| random_q(&robot, k)).collect();
        let ne = robot.end_effectors().len();
        let mut out = vec![Frame::IDENTITY; n * ne];
        let mut batch = BatchFk::new(&robot);
        batch.eval(&robot, &qs, &mut out);
        let mut lanes = vec![Frame::IDENTITY; n * ne];
        batch.eval_lanes(&robot, &qs, |start, m, poses| {
            for l in 0..m {
                for k in 0..ne {
                    lanes[(start + l) * ne + k] = poses.get(k).lane(l);
                }
            }
        });
        for k in 0..n {
            let scalar = robot.fk(&qs[k * robot.dof()..][..robot.dof()]).expect("fk");
            for e in 0..ne {
                assert_eq!(
                    out[k * ne + e],
                    scalar[e],
                    "{} eval, vector {k}",
                    robot.name()
                );
                assert_eq!(
                    lanes[k * ne + e],
                    scalar[e],
                    "{} lanes, vector {k}",
                    robot.name()
                );
            }
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_on_every_feature() {
    for robot in test_robots() {
        for k in 0..5 {
            let q = random_q(&robot, k);
            let jac = robot.jacobian(&q).expect("jacobian");
            let poses = robot.fk(&q).expect("fk");
            let h = 1e-6;
            for j in 0..robot.dof() {
                let mut qp = q.clone();
                qp[j] += h;
                let mut qm = q.clone();
                qm[j] -= h;
                let (fp, fm) = (robot.fk(&qp).expect("fk"), robot.fk(&qm).expect("fk"));
                for e in 0..poses.len() {
                    for i in 0..3 {
                        let d = (fp[e].p[i] - fm[e].p[i]) / (2.0 * h);
                        let got = jac[(6 * e + i, j)];
                        assert!(
                            (d - got).abs() < 1e-6,
                            "{} q{j} ee{e} row {i}: {got} vs {d}",
                            robot.name()
                        );
                    }
                    // Angular velocity: the skew part of dR/dq · Rᵀ.
                    let r = poses[e].rotation_matrix();
                    let dr = (fp[e].rotation_matrix() - fm[e].rotation_matrix()) / (2.0 * h);
                    let w = dr * r.transpose();
                    let omega = [w[(2, 1)], w[(0, 2)], w[(1, 0)]];
                    for i in 0..3 {
                        let got = jac[(6 * e + 3 + i, j)];
                        assert!(
                            (omega[i] - got).abs() < 1e-6,
                            "{} q{j} ee{e} angular {i}: {got} vs {}",
                            robot.name(),
                            omega[i]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn a_locked_robot_is_the_full_robot_at_the_locked_values() {
    let full = mjcf("robots/mjcf/panda_like.xml", &["site:tcp"]);
    let locked = full
        .lock(&[("joint4".into(), -1.2), ("joint2".into(), 0.3)])
        .expect("lock");
    assert_eq!(locked.dof(), full.dof() - 2);
    let names: Vec<&str> = locked.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["joint1", "joint3", "joint5", "joint6", "joint7"]);
    for k in 0..10 {
        let q = random_q(&locked, k);
        let mut qf = q.clone();
        qf.insert(1, 0.3);
        qf.insert(3, -1.2);
        assert_eq!(locked.model_joints(&q), qf);
        let a = locked.fk(&q).expect("fk")[0];
        let b = full.fk(&qf).expect("fk")[0];
        assert!(
            frame_error(
                &a,
                &b.p,
                &b.to_rows()
                    .iter()
                    .take(3)
                    .flat_map(|r| r[..3].to_vec())
                    .collect::<Vec<_>>()
            ) < 1e-15
        );
        let ja = locked.jacobian(&q).expect("jac");
        let jb = full.jacobian(&qf).expect("jac");
        for (ca, cb) in [0, 2, 4, 5, 6].into_iter().enumerate() {
            assert!(jb.column(cb).norm() > 0.0);
            for row in 0..6 {
                assert!((ja[(row, ca)] - jb[(row, cb)]).abs() < 1e-15);
            }
        }
    }
    // Listed joints: everything but mimic followers, the locked ones at their values.
    let q = random_q(&locked, 3);
    let listed = locked.joint_map().listed_values(&q);
    assert_eq!(listed.len(), 7);
    assert_eq!(
        locked
            .joint_map()
            .variables_from_listed(&listed)
            .expect("ok"),
        q
    );
    let mut wrong = listed.clone();
    wrong[1] = 0.2;
    let e = locked
        .joint_map()
        .variables_from_listed(&wrong)
        .unwrap_err();
    assert!(e.to_string().contains("`joint2` is locked at 0.3"), "{e}");
}

#[test]
fn locking_a_mimic_leader_holds_its_followers() {
    let r = mimic_robot(&["finger_a", "finger_b"]);
    let locked = r.lock(&[("j2".into(), 0.5)]).expect("lock");
    let roles: Vec<_> = locked.joint_map().joints().iter().map(|m| m.role).collect();
    assert_eq!(roles[1], JointRole::Locked(0.5));
    assert_eq!(roles[2], JointRole::Locked(-0.5 + 0.2));
    let q = random_q(&locked, 1);
    let mut qf = q.clone();
    qf.insert(1, 0.5);
    let (a, b) = (locked.fk(&q).expect("fk"), r.fk(&qf).expect("fk"));
    for (a, b) in a.iter().zip(&b) {
        for i in 0..3 {
            assert!((a.p[i] - b.p[i]).abs() < 1e-15);
        }
    }
}

#[test]
fn a_targets_own_lock_merges_over_the_given_locks() {
    let r = mimic_robot(&["finger_a", "finger_b"]);
    let given = [("j1".to_string(), 0.1), ("j2".to_string(), -0.4)];
    // The target holds j2 at 0.5 (over the given -0.4) and j4 at 0.3; j1 stays at 0.1.
    let t: swarmik::Target =
        r#"{"joints": [0.1, 0.5, -0.3, 0.3, -0.05, -0.7, 0.01], "lock": {"j2": 0.5, "j4": 0.3}}"#
            .parse()
            .expect("target");
    let locked = t.locked_robot(&r, &given).expect("lock");
    let names: Vec<&str> = locked.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["j6", "fa"]);
    let roles: Vec<_> = locked.joint_map().joints().iter().map(|m| m.role).collect();
    assert_eq!(roles[0], JointRole::Locked(0.1));
    assert_eq!(roles[1], JointRole::Locked(0.5));
    assert_eq!(roles[3], JointRole::Locked(0.3));
    // `joints` lists every joint but the free followers (j3 and j5 follow the held j2 and
    // j1, so they are held and listed): the target is the full robot's FK there.
    let map = locked.joint_map();
    let listed_names: Vec<&str> = map
        .listed()
        .into_iter()
        .map(|i| map.joints()[i].joint.name.as_str())
        .collect();
    let goal = t
        .to_goal(&locked)
        .unwrap_or_else(|e| panic!("{e} (listed: {listed_names:?})"));
    let full = r.fk(&[0.1, 0.5, 0.3, -0.7, 0.01]).expect("fk");
    for (a, b) in goal.targets.iter().zip(&full) {
        for i in 0..3 {
            assert!(
                (a.pose.p[i] - b.p[i]).abs() < 1e-12,
                "{:?} vs {:?}",
                a.pose.p,
                b.p
            );
        }
    }
    let rep = Solver::default()
        .solve_seeded(&locked, &goal, 3)
        .expect("solves");
    assert!(rep.success, "{rep:?}");
    let listed = locked.joint_map().listed_values(&rep.joints);
    assert_eq!(listed.len(), 7);
    assert_eq!((listed[0], listed[1], listed[3]), (0.1, 0.5, 0.3));
    // Errors name the joint.
    for (lock, words) in [
        (
            r#"{"j3": 0.1}"#,
            vec!["`lock`", "`j3` mimics `j2`", "lock `j2` instead"],
        ),
        (r#"{"nope": 0.1}"#, vec!["`lock`", "cannot lock `nope`"]),
        (
            r#"{"j4": 2.5}"#,
            vec!["`lock`", "`j4`", "outside its limits"],
        ),
    ] {
        let t: swarmik::Target = format!(r#"{{"joints": [0], "lock": {lock}}}"#)
            .parse()
            .expect("target");
        mentions(&t.locked_robot(&r, &given).unwrap_err().to_string(), &words);
    }
}

// ------------------------------------------------------------ frames

#[test]
fn base_and_tool_as_matrix_or_quaternion_equal_rpy() {
    let rows = |base: &str, tool: &str| {
        format!(
            "name = \"r\"\nunit = \"m\"\nbase = {base}\ntool = {tool}\n[[joints]]\ntype = \"revolute\"\na = 0.3\nalpha = 0.5\n[[joints]]\ntype = \"prismatic\"\nd = 0.1\nlimits = [0, 0.5]\n"
        )
    };
    let build = |t: String| {
        swarmik::model::RobotFile::parse(&t, "test")
            .expect("parse")
            .build()
            .expect("build")
    };
    let rpy = build(rows(
        "{ xyz = [0.1, 0.2, 0.3], rpy = [0.3, 1.5707963267948966, -0.2] }",
        "{ xyz = [0, 0, 0.05], rpy = [0.0, 0.0, 0.7853981633974483] }",
    ));
    let f = Frame::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, std::f64::consts::FRAC_PI_2, -0.2]);
    let m = f.to_rows();
    let mat = |m: [[f64; 4]; 4]| {
        format!(
            "{{ matrix = [{}] }}",
            m.iter()
                .map(|r| format!("[{}, {}, {}, {}]", r[0], r[1], r[2], r[3]))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let (s, c) = (
        std::f64::consts::FRAC_PI_8.sin(),
        std::f64::consts::FRAC_PI_8.cos(),
    );
    let matrix = build(rows(
        &mat(m),
        &format!("{{ xyz = [0, 0, 0.05], quat = [{c}, 0, 0, {s}] }}"),
    ));
    for k in 0..5 {
        let q = random_q(&rpy, k);
        let (a, b) = (rpy.fk(&q).expect("fk")[0], matrix.fk(&q).expect("fk")[0]);
        for i in 0..3 {
            assert!((a.p[i] - b.p[i]).abs() < 1e-15);
            assert!((a.x[i] - b.x[i]).abs() < 1e-15 && (a.z[i] - b.z[i]).abs() < 1e-15);
        }
    }
}

// ------------------------------------------------------------ IK on every feature

fn ik_success_rate(robot: &Robot, samples: usize) -> (usize, usize) {
    let solver = Solver::default();
    let cfg = BenchIkConfig {
        samples,
        seed: 17,
        position_tolerance: 1e-6,
        orientation_tolerance: 1e-6,
        // Not a timing test: the cap only stops a runaway solve.
        time_cap: Duration::from_secs(10),
    };
    let mut i = 0;
    let rep = bench_ik(robot, &cfg, "hybrid", |r, targets, _, _| {
        i += 1;
        let goal = Goal::full_pose(targets.to_vec());
        match solver.solve_seeded(r, &goal, i) {
            Ok(rep) => rep.joints,
            Err(_) => r.middle(),
        }
    })
    .expect("bench runs");
    (rep.successes, rep.samples)
}

#[test]
fn ik_reaches_random_targets_on_every_feature() {
    // `bench_ik` checks each answer by FK (pose within 1e-6 m and 1e-6 rad, joints within
    // their limits, the mimic leaders' ranges narrowed for their followers).
    let robots = [
        flip_robot("jaco_flip.toml"),
        mimic_robot(&["finger_a"]),
        mjcf("robots/mjcf/ur5e_like.xml", &["site:attachment_site"]),
        mjcf("robots/mjcf/panda_like.xml", &["site:tcp"])
            .lock(&[("joint3".into(), 0.3)])
            .expect("lock"),
    ];
    for r in &robots {
        let (ok, n) = ik_success_rate(r, 1000);
        eprintln!("{}: {ok}/{n} reached at 1e-6", r.name());
        assert!(
            ok * 1000 >= 999 * n,
            "{}: {ok}/{n} random targets reached at 1e-6",
            r.name()
        );
    }
}

// ------------------------------------------------------------ bad input

fn file_error(text: &str) -> String {
    match swarmik::model::RobotFile::parse(text, "test").and_then(|f| f.build()) {
        Ok(r) => panic!("expected an error, got robot `{}`", r.name()),
        Err(e) => e.to_string(),
    }
}

fn mentions(msg: &str, words: &[&str]) {
    for w in words {
        assert!(msg.contains(w), "message {msg:?} does not mention {w:?}");
    }
}

#[test]
fn bad_flip_and_frames_are_clear_errors() {
    let head = "name = \"r\"\nunit = \"m\"\n";
    let row = "[[joints]]\ntype = \"revolute\"\na = 0.2\n";
    mentions(
        &file_error(&format!(
            "{head}{row}[[joints]]\ntype = \"fixed\"\nflip = true\n"
        )),
        &["fixed row 2", "`flip`"],
    );
    mentions(
        &file_error(&format!("{head}{row}flip = 1\n")),
        &["flip", "bool"],
    );
    let bad_frames = [
        (
            "base = { matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]] }",
            vec!["base", "last row"],
        ),
        (
            "base = { matrix = [[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }",
            vec!["base", "not orthonormal"],
        ),
        (
            "tool = { xyz = [1, 0, 0], matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }",
            vec!["tool", "either `matrix`"],
        ),
        ("tool = { quat = [1, 0, 0, 0.5] }", vec!["tool", "unit quaternion"]),
        (
            "tool = { quat = [1, 0, 0, 0], rpy = [0, 0, 1] }",
            vec!["tool", "either `rpy` or `quat`"],
        ),
        ("tool = { quat = [1, 0, 0] }", vec!["quat"]),
        ("base = { matrix = [[1, 0, 0]] }", vec!["matrix"]),
    ];
    for (line, words) in bad_frames {
        mentions(&file_error(&format!("{head}{line}\n{row}")), &words);
    }
}

#[test]
fn bad_locks_are_clear_errors() {
    let r = mimic_robot(&["finger_a", "finger_b"]);
    let err = |locks: &[(&str, f64)]| {
        let l: Vec<(String, f64)> = locks.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        match r.lock(&l) {
            Ok(_) => panic!("expected an error for {locks:?}"),
            Err(e) => e.to_string(),
        }
    };
    mentions(&err(&[("nope", 0.0)]), &["cannot lock `nope`", "j1, j2"]);
    mentions(
        &err(&[("j3", 0.0)]),
        &["`j3` mimics `j2`", "lock `j2` instead"],
    );
    mentions(&err(&[("j1", 9.0)]), &["`j1`", "outside its limits"]);
    mentions(&err(&[("j1", f64::NAN)]), &["`j1`", "not finite"]);
    mentions(&err(&[("j1", 0.1), ("j1", 0.2)]), &["`j1` is locked twice"]);
    let all: Vec<(&str, f64)> = ["j1", "j2", "j4", "j6", "fa"]
        .into_iter()
        .map(|n| (n, 0.01))
        .collect();
    mentions(&err(&all), &["every joint is locked"]);
    let once = r.lock(&[("j1".into(), 0.1)]).expect("lock");
    mentions(
        &once.lock(&[("j1".into(), 0.1)]).unwrap_err().to_string(),
        &["`j1` is already locked"],
    );
}

fn mjcf_error(body: &str) -> String {
    let text = format!("<mujoco model=\"m\"><compiler angle=\"radian\"/>{body}</mujoco>");
    match swarmik::model::mjcf::from_str(&text, None, &[]) {
        Ok(r) => panic!("expected an error, got robot `{}`", r.name()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_mjcf_is_a_clear_error_naming_the_body_or_joint() {
    let wb = |inner: &str| format!("<worldbody>{inner}</worldbody>");
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            wb(r#"<body name="b"><joint name="q" type="ball"/></body>"#),
            vec!["joint `q`", "body `b`", "ball", "hinge and slide"],
        ),
        (
            wb(r#"<body name="b"><freejoint/></body>"#),
            vec!["body `b`", "free joint"],
        ),
        (
            wb(r#"<body name="b"><joint name="q" type="slide"/></body>"#),
            vec!["joint `q`", "unlimited slide", "range"],
        ),
        (
            wb(r#"<body name="b"><joint name="q" range="1 -1"/></body>"#),
            vec!["joint `q`", "lower end"],
        ),
        (
            wb(r#"<body name="b"><joint name="q" axis="0 0 0"/></body>"#),
            vec!["joint `q`", "zero axis"],
        ),
        (
            wb(r#"<body name="b" pos="1 2"><joint name="q"/></body>"#),
            vec!["body `b`", "`pos`", "3 numbers"],
        ),
        (
            wb(r#"<body name="b" quat="1 0 0 0" euler="0 0 1"><joint name="q"/></body>"#),
            vec!["body `b`", "one orientation"],
        ),
        (
            wb(r#"<body name="b" class="nope"><joint name="q"/></body>"#),
            vec!["body `b`", "unknown class `nope`"],
        ),
        (
            wb(r#"<body name="b"><joint name="q" limited="maybe" range="0 1"/></body>"#),
            vec!["joint `q`", "limited"],
        ),
        (
            format!("<include file=\"x.xml\"/>{}", wb("")),
            vec!["<include>"],
        ),
        (
            "<worldbody><body name=\"b\">".to_string(),
            vec!["malformed XML"],
        ),
        (String::new(), vec!["no <worldbody>"]),
    ];
    for (body, words) in cases {
        mentions(&mjcf_error(&body), &words);
    }
    let text =
        "<mujoco><worldbody><body name=\"b\"><joint name=\"q\"/></body></worldbody></mujoco>";
    mentions(
        &swarmik::model::mjcf::from_str(text, None, &["site:nope"])
            .unwrap_err()
            .to_string(),
        &["site `nope`"],
    );
    mentions(
        &swarmik::model::mjcf::from_str(text, Some("zz"), &["b"])
            .unwrap_err()
            .to_string(),
        &["base body `zz`"],
    );
    mentions(
        &swarmik::model::mjcf::from_str("<robot name=\"x\"/>", None, &[])
            .unwrap_err()
            .to_string(),
        &["not <mujoco>"],
    );
}

#[test]
fn files_are_told_apart_by_content() {
    use swarmik::model::{file_kind, FileKind};
    let urdf = std::fs::read_to_string(data("mimic_arm.urdf")).expect("read");
    assert_eq!(file_kind(&urdf, "a.xml").expect("kind"), FileKind::Urdf);
    let mj = std::fs::read_to_string(repo("robots/mjcf/ur5e_like.xml")).expect("read");
    assert_eq!(file_kind(&mj, "a.urdf").expect("kind"), FileKind::Mjcf);
    assert_eq!(
        file_kind("name = \"r\"\nunit = \"m\"\n", "r.toml").expect("kind"),
        FileKind::Toml
    );
    let xacro = "<?xml version=\"1.0\"?>\n<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\" name=\"r\"><xacro:arm/></robot>";
    mentions(
        &file_kind(xacro, "r.urdf.xacro").unwrap_err().to_string(),
        &["xacro file", "expand it with `xacro"],
    );
    mentions(
        &file_kind("<svg/>", "x.xml").unwrap_err().to_string(),
        &["<svg>", "<robot> (URDF) or <mujoco> (MJCF)"],
    );
    // A URDF saved as .xml loads like a .urdf, with the root link and leaves as defaults.
    let dir = std::env::temp_dir().join(format!("swarmik-modelling-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let xml = dir.join("arm.xml");
    std::fs::write(&xml, &urdf).expect("write");
    let r = swarmik::model::load_with(xml.to_str().expect("utf-8"), None, &[]).expect("loads");
    let ees: Vec<&str> = r.end_effectors().iter().map(|e| e.name.as_str()).collect();
    assert_eq!(ees, ["finger_a", "finger_b"]);
    assert_eq!(r.dof(), 5);
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
