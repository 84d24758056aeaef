//! The IK benchmark harness on URDF robots: case generation, the independent check, the
//! counting of late and out-of-limit answers, and the targets file.

use std::cell::Cell;
use std::f64::consts::PI;
use std::time::Duration;
use swarmik::bench_ik::{
    bench_ik, make_cases, read_cases_jsonl, run_cases, verify, write_cases_jsonl, BenchIkConfig,
    BenchIkReport,
};
use swarmik::Robot;

fn urdf_robot(name: &str, tips: &[&str]) -> Robot {
    let path = format!(
        "{}/../../robots/urdf/{name}.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    swarmik::model::urdf::from_file(path, "base_link", tips).expect("URDF loads")
}

fn cfg(samples: usize) -> BenchIkConfig {
    BenchIkConfig {
        samples,
        seed: 7,
        time_cap: Duration::from_secs(5),
        ..BenchIkConfig::default()
    }
}

#[test]
fn cases_are_seeded_inside_the_limits_and_start_at_the_middle() {
    let r = urdf_robot("panda7", &["flange"]);
    let a = make_cases(&r, 50, 3);
    let b = make_cases(&r, 80, 3);
    let c = make_cases(&r, 50, 4);
    assert_eq!(
        a[..],
        b[..50],
        "case i does not depend on the number of samples"
    );
    assert_ne!(a, c, "another seed gives other cases");
    for case in &a {
        assert!(r.within_limits(&case.q_true));
        assert_eq!(case.q0, r.middle());
        assert_eq!(case.targets, r.fk(&case.q_true).expect("fk"));
    }
    // The draws spread over the ranges, not one corner.
    let j0: Vec<f64> = a.iter().map(|c| c.q_true[0]).collect();
    let spread =
        j0.iter().cloned().fold(f64::MIN, f64::max) - j0.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.5 * (r.joints()[0].upper - r.joints()[0].lower));
}

#[test]
fn an_oracle_succeeds_everywhere_and_the_initial_guess_almost_nowhere() {
    let r = urdf_robot("dual_arm17", &["arm_a", "arm_b"]);
    let c = cfg(100);
    let cases = make_cases(&r, c.samples, c.seed);
    let next = Cell::new(0usize);
    let oracle = run_cases(&r, &cases, &c, "oracle", |_, _, _, _| {
        let i = next.get();
        next.set(i + 1);
        cases[i].q_true.clone()
    })
    .expect("runs");
    assert_eq!(oracle.successes, 100);
    assert_eq!(oracle.success_rate(), 1.0);
    assert_eq!((oracle.late, oracle.outside_limits), (0, 0));
    assert!(oracle.median_time <= oracle.p99_time);
    let guess = bench_ik(&r, &c, "q0", |_, _, q0, _| q0.to_vec()).expect("runs");
    assert!(
        guess.successes <= 2,
        "{} successes from the initial guess",
        guess.successes
    );
    assert!(guess.table_row().contains("| dual_arm17 | q0 | 100 |"));
    assert!(BenchIkReport::table_header().lines().count() == 2);
}

#[test]
fn the_check_is_independent_of_the_solver() {
    let r = urdf_robot("ur5", &["tool0"]);
    let c = BenchIkConfig {
        position_tolerance: 1e-5,
        orientation_tolerance: 1e-6,
        ..cfg(1)
    };
    let case = &make_cases(&r, 1, 11)[0];
    assert!(verify(&r, &case.targets, &case.q_true, &c).reached);
    // Same pose, but joint 0 wrapped outside its [-2π, 2π] range.
    let mut wrapped = case.q_true.clone();
    wrapped[0] += if wrapped[0] > 0.0 {
        -4.0 * PI
    } else {
        4.0 * PI
    };
    let v = verify(&r, &case.targets, &wrapped, &c);
    assert!(v.position_error < 1e-9, "same pose");
    assert!(!v.within_limits && !v.reached);
    // A small joint offset: the position error crosses the tolerance.
    let mut off = case.q_true.clone();
    off[5] += 1e-5;
    let v = verify(&r, &case.targets, &off, &c);
    assert!(!v.reached && v.orientation_error > 1e-6);
    // Malformed answers fail without a panic.
    for bad in [vec![], vec![0.0; 5], vec![f64::NAN; 6]] {
        let v = verify(&r, &case.targets, &bad, &c);
        assert!(!v.reached && v.position_error.is_infinite());
    }
}

#[test]
fn position_tolerance_is_in_metres_for_mm_robots() {
    let dh = swarmik::model::builtin("articulated6_big").expect("builtin");
    let case = &make_cases(&dh, 1, 5)[0];
    let mut target = case.targets[0];
    target.p[0] += 0.005; // 0.005 mm = 5 µm
    let c = cfg(1);
    let v = verify(&dh, &[target], &case.q_true, &c);
    assert!(
        (v.position_error - 5e-6).abs() < 1e-12,
        "{}",
        v.position_error
    );
    assert!(v.reached, "5 µm is inside 10 µm");
    target.p[0] += 0.010;
    assert!(!verify(&dh, &[target], &case.q_true, &c).reached);
}

#[test]
fn late_answers_are_not_successes() {
    let r = urdf_robot("articulated3", &["tool"]);
    let c = BenchIkConfig {
        time_cap: Duration::from_micros(200),
        ..cfg(3)
    };
    let cases = make_cases(&r, 3, 1);
    let next = Cell::new(0usize);
    let rep = run_cases(&r, &cases, &c, "slow oracle", |_, _, _, _| {
        std::thread::sleep(Duration::from_millis(2));
        let i = next.get();
        next.set(i + 1);
        cases[i].q_true.clone()
    })
    .expect("runs");
    assert_eq!((rep.successes, rep.late), (0, 3));
    assert!(rep.mean_time >= Duration::from_millis(2));
}

#[test]
fn bad_configurations_are_errors() {
    let r = urdf_robot("articulated3", &["tool"]);
    let solver = |_: &Robot, _: &[swarmik::Frame], q0: &[f64], _: Duration| q0.to_vec();
    for c in [
        BenchIkConfig {
            samples: 0,
            ..cfg(1)
        },
        BenchIkConfig {
            position_tolerance: 0.0,
            ..cfg(1)
        },
        BenchIkConfig {
            orientation_tolerance: f64::NAN,
            ..cfg(1)
        },
        BenchIkConfig {
            time_cap: Duration::ZERO,
            ..cfg(1)
        },
    ] {
        assert!(bench_ik(&r, &c, "x", solver).is_err());
    }
    // Cases of another robot are rejected.
    let other = make_cases(&urdf_robot("ur5", &["tool0"]), 2, 0);
    assert!(run_cases(&r, &other, &cfg(2), "x", solver).is_err());
}

#[test]
fn targets_file_round_trips() {
    let r = urdf_robot("dual_arm17", &["arm_a", "arm_b"]);
    let cases = make_cases(&r, 20, 9);
    let mut buf = Vec::new();
    write_cases_jsonl(&r, &cases, &mut buf).expect("writes");
    let text = String::from_utf8(buf).expect("utf8");
    assert_eq!(text.lines().count(), 20);
    let first: serde_json::Value =
        serde_json::from_str(text.lines().next().expect("line")).expect("json");
    assert_eq!(first["robot"], "dual_arm17");
    assert_eq!(first["end_effectors"][1], "arm_b");
    assert_eq!(first["targets"].as_array().expect("array").len(), 2);
    assert_eq!(first["targets"][0][3][3], 1.0);
    // JSON numbers come back within an ulp or so (serde_json's default float parsing).
    let back = read_cases_jsonl(&r, &text).expect("reads");
    assert_eq!(back.len(), cases.len());
    for (a, b) in back.iter().zip(&cases) {
        let close = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(u, v)| (u - v).abs() <= 1e-15);
        assert!(close(&a.q_true, &b.q_true) && close(&a.q0, &b.q0));
        for (s, t) in a.targets.iter().zip(&b.targets) {
            let (fs, ft) = (s.to_rows().concat(), t.to_rows().concat());
            assert!(close(&fs, &ft));
        }
    }
    // Another robot's file is refused.
    assert!(read_cases_jsonl(&urdf_robot("ur5", &["tool0"]), &text).is_err());
    assert!(read_cases_jsonl(&r, "{not json").is_err());

    // A mm robot is written in metres.
    let dh = swarmik::model::builtin("scara4").expect("builtin");
    let cases = make_cases(&dh, 3, 2);
    let mut buf = Vec::new();
    write_cases_jsonl(&dh, &cases, &mut buf).expect("writes");
    let text = String::from_utf8(buf).expect("utf8");
    let first: serde_json::Value =
        serde_json::from_str(text.lines().next().expect("line")).expect("json");
    let x = first["targets"][0][0][3].as_f64().expect("number");
    assert!((x - cases[0].targets[0].p[0] * 1e-3).abs() < 1e-15);
    assert!((first["upper"][0].as_f64().expect("number") - 0.3).abs() < 1e-15);
    let back = read_cases_jsonl(&dh, &text).expect("reads");
    assert!((back[0].targets[0].p[0] - cases[0].targets[0].p[0]).abs() < 1e-9);
}
