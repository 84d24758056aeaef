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

/// Sub-millisecond budgets are kept: a 0.1 ms budget used to run a whole millisecond. The
/// fastest of several tries is compared, so a preempted run cannot fail the test; a budget
/// rounded up to 1 ms would fail every try.
#[test]
fn a_tenth_of_a_millisecond_budget_is_not_a_millisecond() {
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
    for algorithm in ["spso", "mupso", "hybrid"] {
        let mut cfg = config(algorithm);
        cfg.timeout_ms = Some(0.1);
        let s = Solver::new(cfg).unwrap();
        let fastest = (0..5)
            .map(|k| s.solve_seeded(&r, &far, k).unwrap())
            .inspect(|rep| assert_eq!(rep.stop, StopReason::Timeout, "{algorithm}: {rep:?}"))
            .map(|rep| rep.time_us)
            .fold(f64::INFINITY, f64::min);
        assert!(
            fastest < 500.0,
            "{algorithm}: {fastest} µs for a 100 µs budget"
        );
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
