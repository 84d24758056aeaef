//! Extreme and malformed input at the library level: typed errors, never a panic, never a
//! silent wrong answer.

use proptest::prelude::*;
use swarmik::model::RobotFile;
use swarmik::{EeTarget, Error, Goal, GoalMode, Robot, Solver, SolverConfig, StopReason};

fn robot(text: &str) -> Robot {
    RobotFile::parse(text, "<test>")
        .and_then(|f| f.build())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn config(algorithm: &str) -> SolverConfig {
    SolverConfig::for_algorithm(algorithm.parse().expect("a known algorithm"))
}

fn solver(algorithm: &str) -> Solver {
    Solver::new(config(algorithm)).expect("a valid configuration")
}

const WRIST1: &str = "name = \"wrist1\"\nunit = \"m\"\n[[joints]]\ntype = \"revolute\"\n";
const WRIST3: &str = "name = \"wrist3\"\nunit = \"mm\"\n\
[[joints]]\ntype = \"revolute\"\nalpha = 1.5707963267948966\n\
[[joints]]\ntype = \"revolute\"\nalpha = -1.5707963267948966\n\
[[joints]]\ntype = \"revolute\"\n";

#[test]
fn lm_solves_robots_without_lengths() {
    for (text, q) in [(WRIST1, vec![0.5]), (WRIST3, vec![0.5, 0.3, -0.2])] {
        let r = robot(text);
        assert_eq!(r.reach(), f64::MIN_POSITIVE, "no lengths at all");
        let goal = Goal::from_fk(&r, &q).unwrap();
        for algorithm in ["lm", "hybrid"] {
            let rep = solver(algorithm).solve_seeded(&r, &goal, 7).unwrap();
            assert!(rep.success, "{}/{algorithm}: {rep:?}", r.name());
            assert!(rep.orientation_error[0] <= 1e-6, "{rep:?}");
        }
    }
}

#[test]
fn position_only_targets_report_the_true_orientation_error() {
    let r = swarmik::model::builtin("articulated3").unwrap();
    let q = [0.3, 0.2, -0.4];
    let pose = r.fk(&q).unwrap()[0];
    // The target's rotation is a quarter turn off any reachable one at this position.
    let turned = swarmik::Frame {
        p: pose.p,
        ..swarmik::Frame::IDENTITY
    };
    let goal = Goal {
        targets: vec![EeTarget {
            pose: turned,
            mode: GoalMode::PositionOnly,
            axis_tolerance: None,
        }],
    };
    let rep = solver("hybrid").solve_seeded(&r, &goal, 1).unwrap();
    assert!(rep.success, "{rep:?}");
    let reached = r.fk(&rep.joints).unwrap()[0];
    let truth = swarmik::kinematics::orientation_error(&reached, &turned);
    assert!(
        truth > 0.01,
        "the test needs an orientation mismatch, got {truth}"
    );
    assert_eq!(rep.orientation_error[0], truth);
}

#[test]
fn the_kinematics_refuse_what_they_cannot_compute() {
    let r = swarmik::model::builtin("articulated3").unwrap();
    assert!(matches!(
        r.fk(&[1e16, 0.0, 0.0]),
        Err(Error::BeyondBound { index: 0, .. })
    ));
    assert!(r.check_joints_ignoring_limits(&[1e6, 0.0, 0.0]).is_err());
    assert!(r.fk(&[1e4, 0.0, 0.0]).is_ok(), "a value inside the bound");
    for (text, what) in [
        ("[[joints]]\ntype = \"revolute\"\na = 1e308\n", "lengths"),
        (
            "[[joints]]\ntype = \"revolute\"\na = 1.0\nlimits = [-1e20, 1e20]\n",
            "limits",
        ),
        (
            "[[joints]]\ntype = \"prismatic\"\nlimits = [-1e20, 1e20]\n",
            "limits",
        ),
    ] {
        let text = format!("name = \"x\"\nunit = \"m\"\n{text}");
        let e = RobotFile::parse(&text, "<test>")
            .and_then(|f| f.build())
            .unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
        assert!(e.to_string().contains("bound"), "{e}");
    }
}

#[test]
fn oversized_swarms_are_refused_before_allocating() {
    let r = swarmik::model::builtin("dual_arm17").unwrap();
    let goal = Goal::from_fk(&r, &r.middle()).unwrap();
    for n in [100_000_000usize, 1_000_000_000_000, usize::MAX] {
        let mut cfg = config("spso");
        cfg.swarm.swarm_size = n;
        let e = Solver::new(cfg)
            .unwrap()
            .solve_seeded(&r, &goal, 1)
            .unwrap_err();
        assert!(matches!(e, Error::TooLarge(_)), "{e}");
        assert!(e.to_string().contains("4194304"), "{e}");
    }
}

#[test]
fn budgets_too_large_for_the_clock_mean_no_budget() {
    let r = swarmik::model::builtin("articulated3").unwrap();
    let goal = Goal::from_fk(&r, &[0.1, 0.2, 0.3]).unwrap();
    for algorithm in ["hybrid", "lm", "mupso"] {
        let mut cfg = config(algorithm);
        cfg.timeout_ms = Some(1e300);
        cfg.swarm.max_time_ms = Some(f64::MAX);
        let rep = Solver::new(cfg)
            .unwrap()
            .solve_seeded(&r, &goal, 1)
            .unwrap();
        assert_ne!(rep.stop, StopReason::Timeout, "{algorithm}");
    }
}

/// Sub-millisecond budgets are not rounded to whole milliseconds: a 0.1 ms budget is 100 µs
/// of the clock, and every algorithm stops on it with a timeout. How closely each keeps it is
/// measured by `swarmik bench budget` (docs/robustness.md), not by a timed test.
#[test]
fn a_tenth_of_a_millisecond_budget_is_a_timeout_stop() {
    use std::time::Duration;
    let ms = swarmik::pso::config::duration_from_ms;
    assert_eq!(ms(0.1), Some(Duration::from_micros(100)));
    assert_eq!(ms(4.5), Some(Duration::from_micros(4500)));
    assert_eq!(ms(0.05), Some(Duration::from_micros(50)));
    let r = swarmik::model::builtin("dual_arm17").unwrap();
    let far = Goal::full_pose(
        r.fk(&r.middle())
            .unwrap()
            .into_iter()
            .map(|mut f| {
                f.p[0] += 1e5;
                f
            })
            .collect(),
    );
    for algorithm in ["spso", "mupso", "hybrid", "lm"] {
        let mut cfg = config(algorithm);
        cfg.timeout_ms = Some(0.1);
        cfg.lm_restarts = 1 << 30;
        cfg.hybrid.max_attempts = 1 << 30;
        cfg.swarm.iterations = 1 << 30;
        let s = Solver::new(cfg).unwrap();
        for k in 0..3 {
            let rep = s.solve_seeded(&r, &far, k).unwrap();
            assert_eq!(rep.stop, StopReason::Timeout, "{algorithm}: {rep:?}");
            assert!(!rep.success);
        }
    }
}

#[test]
fn solutions_zero_in_a_config_is_ambiguous() {
    let t: toml::Table = toml::from_str("solutions = 0").unwrap();
    let e = SolverConfig::from_overrides(t).unwrap_err();
    assert!(e.to_string().contains("ambiguous"), "{e}");
    let t: toml::Table = toml::from_str("solutions = \"all\"").unwrap();
    assert_eq!(SolverConfig::from_overrides(t).unwrap().solutions, 0);
    let t: toml::Table = toml::from_str("solutions = 3").unwrap();
    assert_eq!(SolverConfig::from_overrides(t).unwrap().solutions, 3);
}

/// A chain of `n` revolute links as URDF text.
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"/>\n<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            i - 1
        ));
    }
    s.push_str("</robot>\n");
    s
}

#[test]
fn a_deep_urdf_chain_imports() {
    // 20 000 links: a walk quadratic in the depth would take minutes here.
    let n = 20_000;
    let r = swarmik::model::urdf::from_str(&chain_urdf(n), "l0", &["l20000"]).unwrap();
    assert_eq!(r.dof(), n);
    let e = r.check_joints(&[0.0]).unwrap_err();
    assert!(e.to_string().len() < 200, "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_as_a_robot_file_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = RobotFile::parse(&text, "<fuzz>").and_then(|f| f.build());
    }

    #[test]
    fn random_robot_like_text_never_panics(
        lines in proptest::collection::vec(
            prop_oneof![
                Just("[[joints]]".to_string()),
                Just("type = \"revolute\"".to_string()),
                Just("type = \"prismatic\"".to_string()),
                Just("unit = \"mm\"".to_string()),
                Just("name = \"r\"".to_string()),
                "[a-z]{1,6} = -?[0-9]{1,3}(\\.[0-9]{1,3})?(e[0-9]{1,3})?",
                "limits = \\[-?[0-9e.]{1,6}, -?[0-9e.]{1,6}\\]",
                "range = \\[-?[0-9e.]{1,6}, -?[0-9e.]{1,6}\\]",
            ],
            0..14,
        )
    ) {
        let _ = RobotFile::parse(&lines.join("\n"), "<fuzz>").and_then(|f| f.build());
    }

    #[test]
    fn random_bytes_as_a_urdf_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = swarmik::model::urdf::from_str(&text, "l0", &["l1"]);
        let wrapped = format!("<robot name=\"x\"><link name=\"l0\"/><link name=\"l1\"/>{text}</robot>");
        let _ = swarmik::model::urdf::from_str(&wrapped, "l0", &["l1"]);
    }

    #[test]
    fn random_bytes_as_a_config_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(t) = toml::from_str::<toml::Table>(&text) {
            if let Ok(c) = SolverConfig::from_overrides(t) {
                let _ = Solver::new(c);
            }
        }
    }

    #[test]
    fn random_config_values_never_panic(
        key in prop_oneof![
            Just("timeout_ms"), Just("solutions"), Just("swarm.swarm_size"),
            Just("swarm.iterations"), Just("swarm.max_time_ms"), Just("refine.max_iterations"),
            Just("tolerances.position_m"), Just("lambda_m_per_rad"), Just("near"),
        ],
        value in prop_oneof![
            Just("0".to_string()), Just("-1".to_string()), Just("1e300".to_string()),
            Just("nan".to_string()), Just("inf".to_string()), Just("\"all\"".to_string()),
            Just("9223372036854775807".to_string()), Just("[1e308, -1e308, 0]".to_string()),
            any::<f64>().prop_map(|v| format!("{v:?}")),
        ],
    ) {
        let text = format!("{key} = {value}");
        if let Ok(t) = toml::from_str::<toml::Table>(&text) {
            if let Ok(c) = SolverConfig::from_overrides(t) {
                if let Ok(s) = Solver::new(c) {
                    let r = swarmik::model::builtin("articulated3").unwrap();
                    let goal = Goal::from_fk(&r, &[0.1, 0.2, 0.3]).unwrap();
                    let mut quick = s.config().clone();
                    quick.timeout_ms = Some(5.0);
                    if let Ok(s) = Solver::new(quick) {
                        let _ = s.solve_seeded(&r, &goal, 1);
                    }
                }
            }
        }
    }
}

/// Any JSON value: numbers of every size (huge, tiny, negative zero), strings, booleans,
/// null, and nested lists and objects.
fn any_json() -> impl Strategy<Value = serde_json::Value> {
    use serde_json::{json, Value};
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(|v| json!(v)),
        any::<u64>().prop_map(|v| json!(v)),
        any::<f64>().prop_map(|v| json!(v)), // non-finite values become null
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(1.0),
            Just(-1.0),
            Just(0.5),
            Just(1e308),
            Just(-1e308),
            Just(5e-324),
            Just(1e15),
            Just(3.0),
        ]
        .prop_map(|v| json!(v)),
        "[a-z_]{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            proptest::collection::vec(("[a-z_]{1,8}", inner), 0..4)
                .prop_map(|kv| Value::Object(kv.into_iter().collect())),
        ]
    })
}

/// A `poses`-like value: lists of rows of numbers, mostly of the right shape.
fn pose_like() -> impl Strategy<Value = serde_json::Value> {
    let number = prop_oneof![
        -2.0..2.0f64,
        Just(0.0),
        Just(1.0),
        Just(1e300),
        Just(-1e300),
        Just(5e-324),
    ];
    let row = proptest::collection::vec(number, 0..6);
    let matrix = proptest::collection::vec(row, 0..6);
    proptest::collection::vec(matrix, 0..4).prop_map(|ms| serde_json::json!(ms))
}

/// Reads `v` as a target and builds its goal for a 3-joint, a two-arm and a locked robot.
fn target_never_panics(v: &serde_json::Value) {
    let robots = [
        swarmik::model::builtin("articulated3").expect("a built-in robot"),
        swarmik::model::builtin("dual_arm17").expect("a built-in robot"),
        swarmik::model::builtin("articulated6_big")
            .and_then(|r| r.lock(&[("j3".to_string(), 0.2)]))
            .expect("a locked built-in robot"),
    ];
    if let Ok(t) = swarmik::Target::from_json(v) {
        for r in &robots {
            let _ = t.to_goal(r);
            // The value the target serialises to reads back as the same target.
            let back = serde_json::Value::from(t.clone());
            assert_eq!(
                swarmik::Target::from_json(&back).ok().as_ref(),
                Some(&t),
                "{v}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_as_a_target_file_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = text.parse::<swarmik::Target>();
        for line in text.lines() {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(line) {
                target_never_panics(&v);
            }
        }
    }

    #[test]
    fn random_json_as_a_target_never_panics(v in any_json()) {
        target_never_panics(&v);
    }

    #[test]
    fn random_target_like_objects_never_panic(
        fields in proptest::collection::vec(
            (
                prop_oneof![
                    Just("poses"), Just("joints"), Just("position_only"), Just("axis_tolerance"),
                    Just("id"), Just("lock"), Just("poze"),
                ],
                prop_oneof![
                    3 => pose_like(),
                    2 => proptest::collection::vec(-4.0..4.0f64, 0..8).prop_map(|q| serde_json::json!(q)),
                    1 => proptest::collection::vec(
                        (prop_oneof![Just("j1"), Just("j2"), Just("j3"), Just("nope"), Just("")], -4.0..4.0f64),
                        0..4,
                    ).prop_map(|kv| serde_json::Value::Object(
                        kv.into_iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect(),
                    )),
                    2 => any_json(),
                ],
            ),
            0..5,
        )
    ) {
        let v = serde_json::Value::Object(
            fields.into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
        );
        target_never_panics(&v);
    }

    #[test]
    fn random_urdf_like_text_never_panics(
        elements in proptest::collection::vec(
            prop_oneof![
                Just("<link name=\"l0\"/>".to_string()),
                Just("<link name=\"l1\"/>".to_string()),
                Just("<link name=\"l2\"/>".to_string()),
                "<joint name=\"j[0-3]\" type=\"(revolute|prismatic|continuous|fixed|floating|planar|x)\">".prop_map(|s| s),
                Just("</joint>".to_string()),
                "<parent link=\"l[0-3]\"/>".prop_map(|s| s),
                "<child link=\"l[0-3]\"/>".prop_map(|s| s),
                "<origin xyz=\"-?[0-9e.]{1,5} -?[0-9e.]{1,5} -?[0-9e.]{1,5}\" rpy=\"-?[0-9e.]{1,5} 0 -?[0-9e.]{1,5}\"/>".prop_map(|s| s),
                "<axis xyz=\"-?[0-9e.]{1,4} -?[0-9e.]{1,4} -?[0-9e.]{1,4}\"/>".prop_map(|s| s),
                "<limit lower=\"-?[0-9e.]{1,5}\" upper=\"-?[0-9e.]{1,5}\" effort=\"1\" velocity=\"1\"/>".prop_map(|s| s),
                "<mimic joint=\"j[0-3]\" multiplier=\"-?[0-9e.]{1,4}\" offset=\"-?[0-9e.]{1,4}\"/>".prop_map(|s| s),
            ],
            0..16,
        )
    ) {
        let text = format!("<robot name=\"r\">{}</robot>", elements.join(""));
        for tip in ["l1", "l2", "l3"] {
            if let Ok(r) = swarmik::model::urdf::from_str(&text, "l0", &[tip]) {
                let _ = r.fk(&r.middle());
            }
        }
    }

    #[test]
    fn random_mjcf_like_text_never_panics(
        elements in proptest::collection::vec(
            prop_oneof![
                "<body name=\"b[0-3]\"( pos=\"-?[0-9e.]{1,4} 0 -?[0-9e.]{1,4}\")?( euler=\"0 -?[0-9e.]{1,4} 0\")?( quat=\"-?[0-9.]{1,3} 0 -?[0-9.]{1,3} 0\")?>".prop_map(|s| s),
                Just("</body>".to_string()),
                "<joint name=\"j[0-3]\"( type=\"(hinge|slide|ball|free)\")?( axis=\"-?[0-9.]{1,3} 0 -?[0-9.]{1,3}\")?( range=\"-?[0-9e.]{1,4} -?[0-9e.]{1,4}\")?( class=\"c\")?/>".prop_map(|s| s),
                "<site name=\"s[0-2]\"( pos=\"0 0 -?[0-9.]{1,3}\")?/>".prop_map(|s| s),
                "<default( class=\"c\")?><joint( axis=\"0 1 0\")?( range=\"-1 1\")?/></default>".prop_map(|s| s),
                "<compiler angle=\"(degree|radian|x)\"( eulerseq=\"(xyz|ZYX|abc)\")?/>".prop_map(|s| s),
                Just("<worldbody>".to_string()),
                Just("</worldbody>".to_string()),
            ],
            0..16,
        )
    ) {
        let text = format!("<mujoco model=\"m\">{}</mujoco>", elements.join(""));
        for tip in ["b1", "b2", "site:s0", "site:s1"] {
            if let Ok(r) = swarmik::model::mjcf::from_str(&text, None, &[tip]) {
                let _ = r.fk(&r.middle());
            }
        }
    }

    #[test]
    fn random_bytes_as_mjcf_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = swarmik::model::mjcf::from_str(&text, None, &["b1"]);
        let wrapped = format!("<mujoco><worldbody><body name=\"b1\">{text}</body></worldbody></mujoco>");
        let _ = swarmik::model::mjcf::from_str(&wrapped, None, &["b1"]);
    }
}
