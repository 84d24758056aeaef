//! A whole solve gives the same answer, bit for bit, on the portable kernels and on every
//! vector level this CPU has (`SWARMIK_CPU`, see `docs/performance.md`): the swarm presets
//! and the hybrid solver, on serial and branched arms and a URDF arm.

use std::process::Command;

/// `swarmik solve --json ...` with `SWARMIK_CPU` set to `level` (unset for `None`): the
/// output line without its wall time, and the exit code.
fn solve(level: Option<&str>, args: &[&str]) -> (String, Option<i32>) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_swarmik"));
    cmd.arg("solve").arg("--json").args(args);
    match level {
        Some(l) => cmd.env("SWARMIK_CPU", l),
        None => cmd.env_remove("SWARMIK_CPU"),
    };
    let out = cmd.output().expect("the swarmik binary runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut v: serde_json::Value = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {text} {:?}", out.stderr));
    let time = v
        .as_object_mut()
        .and_then(|m| m.remove("time_us"))
        .expect("a time_us field");
    assert!(time.as_f64().is_some_and(|t| t >= 0.0), "time_us {time}");
    // serde_json prints the shortest text that reads back to the same f64, so equal text is
    // equal bits (the sign of a zero included).
    (v.to_string(), out.status.code())
}

#[test]
fn solves_are_bit_identical_on_every_cpu_level() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/panda7.urdf");
    let cases: [(&str, Vec<&str>); 6] = [
        (
            "hybrid, articulated6_big",
            vec!["--robot", "articulated6_big", "--seed", "4"],
        ),
        (
            "hybrid, dual_arm17",
            vec!["--robot", "dual_arm17", "--seed", "2"],
        ),
        (
            "hybrid, panda7 URDF",
            vec![
                "--robot",
                urdf,
                "--base",
                "base_link",
                "--tip",
                "flange",
                "--target-joints",
                "0.1,-0.4,0.2,-1.8,0.3,1.6,0.5",
                "--seed",
                "5",
            ],
        ),
        (
            "mupso, articulated6_big",
            vec![
                "--robot",
                "articulated6_big",
                "--algorithm",
                "mupso",
                "--iterations",
                "300",
                "--seed",
                "9",
            ],
        ),
        (
            "pso7, scara4 (reflect)",
            vec![
                "--robot",
                "scara4",
                "--algorithm",
                "pso7",
                "--iterations",
                "200",
                "--seed",
                "3",
            ],
        ),
        (
            "spso, dual_arm17, to the iteration limit",
            vec![
                "--robot",
                "dual_arm17",
                "--algorithm",
                "spso",
                "--iterations",
                "150",
                "--position-tolerance",
                "1e-15",
                "--seed",
                "1",
            ],
        ),
    ];
    let levels = swarmik::simd::available_levels();
    eprintln!(
        "levels compared with portable: {:?} and the default",
        &levels[1..]
    );
    for (name, args) in &cases {
        let portable = solve(Some("portable"), args);
        assert!(portable.1.is_some(), "{name}: killed by a signal");
        for level in &levels[1..] {
            let fast = solve(Some(level.name()), args);
            assert_eq!(fast, portable, "{name}: {level} against portable");
        }
        assert_eq!(solve(None, args), portable, "{name}: default level");
    }
}

#[test]
fn an_unknown_cpu_level_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_swarmik"))
        .args([
            "solve",
            "--robot",
            "articulated3",
            "--target-joints",
            "0.1,0.2,0.3",
        ])
        .env("SWARMIK_CPU", "avx3")
        .output()
        .expect("the swarmik binary runs");
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("SWARMIK_CPU") && err.contains("avx3"), "{err}");
}
