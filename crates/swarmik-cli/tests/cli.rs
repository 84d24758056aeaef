//! End-to-end tests of the `swarmik` command: outputs, exit codes and bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

fn swarmik(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swarmik"))
        .args(args)
        .output()
        .expect("the swarmik binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh scratch folder under the target directory.
fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}

#[test]
fn fk_json_has_the_documented_shape() {
    let o = swarmik(&[
        "fk",
        "--robot",
        "dual_arm17",
        "--joints",
        "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(stdout(&o).trim());
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["robot", "unit", "end_effectors"]);
    assert_eq!(v["unit"], "mm");
    let ees = v["end_effectors"].as_array().unwrap();
    assert_eq!(ees.len(), 2);
    assert_eq!(ees[0]["name"], "arm_a");
    assert_eq!(ees[1]["name"], "arm_b");
    let m = ees[0]["matrix"].as_array().unwrap();
    assert_eq!(m.len(), 4);
    assert_eq!(m[3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
}

#[test]
fn fk_matches_between_radians_and_degrees() {
    let a = swarmik(&[
        "fk",
        "--robot",
        "articulated3",
        "--joints",
        "90,0,-45",
        "--degrees",
        "--json",
    ]);
    let b = swarmik(&[
        "fk",
        "--robot",
        "articulated3",
        "--joints",
        "1.5707963267948966,0,-0.7853981633974483",
        "--json",
    ]);
    let (a, b) = (json(&stdout(&a)), json(&stdout(&b)));
    let (ma, mb) = (
        &a["end_effectors"][0]["matrix"],
        &b["end_effectors"][0]["matrix"],
    );
    for i in 0..3 {
        for j in 0..4 {
            let d = ma[i][j].as_f64().unwrap() - mb[i][j].as_f64().unwrap();
            assert!(d.abs() < 1e-9, "entry ({i},{j}) differs by {d}");
        }
    }
}

#[test]
fn robots_lists_all_six() {
    let o = swarmik(&["robots", "--json"]);
    assert!(o.status.success());
    let v = json(&stdout(&o));
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "scara4",
            "articulated3",
            "articulated6_small",
            "articulated6_big",
            "stanford6",
            "dual_arm17"
        ]
    );
    assert_eq!(v[5]["dof"], 17);
    assert_eq!(v[0]["joints"][0]["type"], "prismatic");
}

#[test]
fn a_robot_file_with_one_joint_works() {
    let d = scratch("robot_files");
    let good = d.join("good.toml");
    std::fs::write(
        &good,
        "name = \"x\"\nunit = \"m\"\n[[joints]]\ntype = \"revolute\"\na = 1.0\n",
    )
    .unwrap();
    let o = swarmik(&[
        "fk",
        "--robot",
        good.to_str().unwrap(),
        "--joints",
        "0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(json(&stdout(&o))["end_effectors"][0]["matrix"][0][3], 1.0);
}

#[test]
fn solve_succeeds_on_every_paper_robot() {
    for r in [
        "scara4",
        "articulated3",
        "articulated6_small",
        "articulated6_big",
        "stanford6",
        "dual_arm17",
    ] {
        let o = swarmik(&["solve", "--robot", r, "--json", "--seed", "3"]);
        assert_eq!(o.status.code(), Some(0), "{r}: {}", stderr(&o));
        let v = json(&stdout(&o));
        assert_eq!(v["success"], true, "{r}");
        for e in v["position_error"].as_array().unwrap() {
            assert!(e.as_f64().unwrap() <= 1e-3, "{r}: {e}");
        }
        for e in v["orientation_error"].as_array().unwrap() {
            assert!(e.as_f64().unwrap() <= 1e-6, "{r}: {e}");
        }
    }
}

#[test]
fn solve_is_deterministic_for_a_seed() {
    let args = [
        "solve",
        "--robot",
        "articulated6_big",
        "--algorithm",
        "mupso",
        "--iterations",
        "200",
        "--json",
        "--seed",
        "9",
    ];
    let (a, b) = (swarmik(&args), swarmik(&args));
    let (a, b) = (json(&stdout(&a)), json(&stdout(&b)));
    assert_eq!(a["joints"], b["joints"]);
    assert_eq!(a["evaluations"], b["evaluations"]);
}

#[test]
fn unreachable_target_gives_best_effort_and_exit_3() {
    let d = scratch("unreachable");
    let t = d.join("far.json");
    std::fs::write(
        &t,
        r#"{"poses": [[[1,0,0,5000],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]}"#,
    )
    .unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        "articulated6_big",
        "--target",
        t.to_str().unwrap(),
        "--timeout-ms",
        "200",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = json(&stdout(&o));
    assert_eq!(v["success"], false);
    let ep = v["position_error"][0].as_f64().unwrap();
    // The arm reaches about 1.8 m: the best effort is stretched out towards the target.
    assert!(ep > 1000.0 && ep < 4000.0, "{ep}");
}

/// A budget stop is reported as a `timeout` stop, with the time spent. How closely budgets
/// are kept is measured by `swarmik bench budget` (docs/robustness.md), not here: a test
/// cannot time a shared machine.
#[test]
fn a_budget_stop_is_reported_as_a_timeout() {
    let d = scratch("timeout");
    let t = d.join("far.json");
    std::fs::write(
        &t,
        r#"{"poses": [[[1,0,0,5000],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]}"#,
    )
    .unwrap();
    for algorithm in ["hybrid", "lm", "spso"] {
        let o = swarmik(&[
            "solve",
            "--robot",
            "articulated6_big",
            "--target",
            t.to_str().unwrap(),
            "--algorithm",
            algorithm,
            "--timeout-ms",
            "5",
            "--set",
            "hybrid.max_attempts=1000000",
            "--set",
            "hybrid.global_rounds=1000000",
            "--set",
            "lm_restarts=1000000",
            "--set",
            "swarm.iterations=100000000",
            "--json",
        ]);
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let v = json(&stdout(&o));
        assert_eq!(v["stop"], "timeout", "{algorithm}: {v}");
        assert_eq!(v["success"], false, "{algorithm}: {v}");
        assert!(v["time_us"].as_f64().is_some_and(|t| t > 0.0), "{v}");
    }
}

#[test]
fn bench_budget_reports_every_algorithm_and_budget() {
    let o = swarmik(&[
        "bench",
        "budget",
        "--robots",
        "articulated3",
        "--algorithms",
        "spso,lm",
        "--budgets-ms",
        "0.5,2",
        "--repeats",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let rows: Vec<&str> = out.lines().skip(2).collect();
    assert_eq!(rows.len(), 4, "{out}");
    for (row, (alg, budget)) in rows.iter().zip([
        ("spso", "500.0 µs"),
        ("spso", "2.00 ms"),
        ("lm", "500.0 µs"),
        ("lm", "2.00 ms"),
    ]) {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(
            &cells[1..6],
            ["articulated3", alg, budget, "2", "2"],
            "{row}"
        );
    }
    for bad in [
        vec!["--budgets-ms", "0"],
        vec!["--repeats", "0"],
        vec!["--algorithms", "nope"],
    ] {
        let mut args = vec!["bench", "budget", "--robots", "articulated3"];
        args.extend(bad.iter().copied());
        let o = swarmik(&args);
        assert_eq!(o.status.code(), Some(1), "{bad:?}");
        assert!(
            stdout(&o).is_empty(),
            "{bad:?}: nothing printed before the check"
        );
    }
}

#[test]
fn targets_file_keeps_order_and_survives_a_bad_line() {
    let d = scratch("targets");
    let t = d.join("t.jsonl");
    std::fs::write(
        &t,
        "{\"joints\": [0.1, 0.2, -0.3]}\n{\"joints\": [0.1, oops]}\n\n{\"joints\": [-0.5, 0.4, 0.3]}\n",
    )
    .unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        "articulated3",
        "--targets",
        t.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "a malformed line is an error");
    assert!(stderr(&o).contains("line 2"), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = stdout(&o).lines().map(json).collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0]["line"], 1);
    assert_eq!(lines[0]["success"], true);
    assert!(lines[1]["error"].is_string());
    assert_eq!(lines[2]["line"], 4);
    assert_eq!(lines[2]["success"], true);
    let q = lines[2]["joints"].as_array().unwrap();
    assert!((q[0].as_f64().unwrap() + 0.5).abs() < 1e-6, "{q:?}");
}

#[test]
fn several_solutions_are_distinct_and_verified() {
    // The paper's ±π/2 limits admit one branch for most poses; with ±π the spherical wrist and
    // the elbow give up to 8.
    let d = scratch("solutions");
    let wide = include_str!("../../../robots/articulated6_big.toml")
        .replace(
            "limits = [-1.5707963267948966, 1.5707963267948966]",
            "limits = [-3.141592653589793, 3.141592653589793]",
        )
        .replace("name = \"articulated6_big\"", "name = \"wide6\"");
    let f = d.join("wide6.toml");
    std::fs::write(&f, wide).unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        f.to_str().unwrap(),
        "--target-joints",
        "0.3,0.2,-0.4,0.5,0.6,0.2",
        "--solutions",
        "all",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&stdout(&o));
    let sols = v["solutions"].as_array().unwrap();
    assert!(sols.len() >= 4, "{}", sols.len());
    for (i, a) in sols.iter().enumerate() {
        let qa: Vec<f64> = a["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        for x in &qa {
            assert!(x.abs() <= std::f64::consts::PI + 1e-12);
        }
        assert!(a["position_error"][0].as_f64().unwrap() <= 1e-3);
        for b in &sols[i + 1..] {
            let qb: Vec<f64> = b["joints"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let gap = qa
                .iter()
                .zip(&qb)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(gap > 1e-3, "solutions {i} and another coincide");
        }
    }
}

#[test]
fn track_reports_steps() {
    let d = scratch("track");
    let p = d.join("path.jsonl");
    let mut text = String::new();
    for k in 0..20 {
        let t = k as f64 * 0.01;
        text.push_str(&format!(
            "{{\"joints\": [{}, {}, {}, 0.1, 0.2, 0.3]}}\n",
            0.2 + t,
            0.1 + t,
            -0.3 + t
        ));
    }
    std::fs::write(&p, text).unwrap();
    let o = swarmik(&[
        "track",
        "--robot",
        "articulated6_big",
        "--path",
        p.to_str().unwrap(),
        "--start",
        "0.2,0.1,-0.3,0.1,0.2,0.3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let last = json(stdout(&o).lines().last().unwrap());
    assert_eq!(last["all_converged"], true);
    assert!(last["max_step"].as_f64().unwrap() < 0.05, "{last}");
}

#[test]
fn experiment_quick_run_resumes_and_reports_from_records() {
    let d = scratch("experiment");
    let out = d.join("exp");
    let args = [
        "experiment",
        "mutation",
        "--runs",
        "2",
        "--iterations",
        "60",
        "--robots",
        "articulated3,scara4",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ];
    let o = swarmik(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let records = std::fs::read_to_string(out.join("records.jsonl")).unwrap();
    assert_eq!(records.lines().count(), 2 * 2 * 6);
    // Tear the last line, as a crash would, and rerun: one run is redone, none duplicated.
    let torn = &records[..records.len() - 20];
    std::fs::write(out.join("records.jsonl"), torn).unwrap();
    let o = swarmik(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("1 run now"), "{}", stdout(&o));
    let again = std::fs::read_to_string(out.join("records.jsonl")).unwrap();
    assert_eq!(again.lines().count(), 24);
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap();
    assert!(tables.contains("Table 17"), "{tables}");
    // The table's MuPSO minimum for articulated3 is the minimum over the records.
    let min = again
        .lines()
        .map(json)
        .filter(|r| r["cell"]["robot"] == "articulated3" && r["cell"]["algorithm"] == "mupso")
        .map(|r| r["outcome"]["final_fitness"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    let cells = std::fs::read_to_string(out.join("cells.csv")).unwrap();
    let row = cells
        .lines()
        .find(|l| l.contains("articulated3") && l.contains("mupso"))
        .unwrap();
    let shown = format!("{min:e}");
    let mantissa = &shown[..4.min(shown.len())];
    assert!(
        row.contains(&mantissa[..3]) || row.contains(&format!("{min}")),
        "{row} vs {min}"
    );
    // A different configuration refuses to mix into the folder.
    let mut other = args.to_vec();
    other[5] = "61";
    let o = swarmik(&other);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("iterations"), "{}", stderr(&o));
}

/// Records of a folder, keyed by (cell, run), without the wall time.
fn records_without_time(
    dir: &std::path::Path,
) -> std::collections::BTreeMap<String, serde_json::Value> {
    std::fs::read_to_string(dir.join("records.jsonl"))
        .expect("records.jsonl exists")
        .lines()
        .map(|l| {
            let mut v = json(l);
            v["outcome"]["time_us"] = serde_json::Value::Null;
            (format!("{}#{}", v["cell_key"], v["run"]), v)
        })
        .collect()
}

#[test]
fn shards_merge_to_the_unsharded_result() {
    let d = scratch("shards");
    let base = [
        "experiment",
        "identify",
        "--runs",
        "3",
        "--iterations",
        "40",
        "--robots",
        "articulated3,scara4",
        "--no-plots",
    ];
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(&["--out", out.to_str().unwrap()]);
        a.extend_from_slice(extra);
        let o = swarmik(&a);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (full, s0, s1, merged) = (d.join("full"), d.join("s0"), d.join("s1"), d.join("merged"));
    run(&full, &[]);
    run(&s0, &["--shard", "0/2", "--threads", "1"]);
    run(&s1, &["--shard", "1/2", "--threads", "2"]);
    let o = swarmik(&[
        "experiment",
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (a, b) = (records_without_time(&full), records_without_time(&merged));
    assert_eq!(a.len(), 2 * 2 * 3);
    assert_eq!(a, b);
}

#[test]
fn urdf_robot_matches_its_dh_model_and_solves() {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/urdf/articulated6_big.urdf"
    );
    let q = "0.3,-0.2,0.5,0.1,-0.4,0.6";
    let a = swarmik(&[
        "fk",
        "--robot",
        urdf,
        "--base",
        "base_link",
        "--tip",
        "tool",
        "--joints",
        q,
        "--json",
    ]);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = swarmik(&["fk", "--robot", "articulated6_big", "--joints", q, "--json"]);
    let (a, b) = (json(&stdout(&a)), json(&stdout(&b)));
    assert_eq!(a["unit"], "m");
    for i in 0..3 {
        let (pa, pb) = (
            a["end_effectors"][0]["matrix"][i][3].as_f64().unwrap(),
            b["end_effectors"][0]["matrix"][i][3].as_f64().unwrap(),
        );
        assert!(
            (pa * 1000.0 - pb).abs() < 1e-9,
            "row {i}: {pa} m vs {pb} mm"
        );
    }
    let s = swarmik(&[
        "solve",
        "--robot",
        urdf,
        "--base",
        "base_link",
        "--tip",
        "tool",
        "--target-joints",
        q,
        "--json",
    ]);
    assert_eq!(s.status.code(), Some(0), "{}", stderr(&s));
}

#[test]
fn near_prefers_the_closest_solution_and_position_only_goals_work() {
    // With ±π limits the arm has several branches; --near a branch returns that branch.
    let d = scratch("near");
    let wide = include_str!("../../../robots/articulated6_big.toml").replace(
        "limits = [-1.5707963267948966, 1.5707963267948966]",
        "limits = [-3.141592653589793, 3.141592653589793]",
    );
    let f = d.join("wide.toml");
    std::fs::write(&f, wide).unwrap();
    let f = f.to_str().unwrap();
    let all = json(&stdout(&swarmik(&[
        "solve",
        "--robot",
        f,
        "--target-joints",
        "0.3,0.2,-0.4,0.5,0.6,0.2",
        "--solutions",
        "all",
        "--json",
    ])));
    let sols = all["solutions"].as_array().unwrap();
    let pick = sols.last().unwrap()["joints"].as_array().unwrap();
    let near: Vec<String> = pick
        .iter()
        .map(|v| format!("{:.4}", v.as_f64().unwrap()))
        .collect();
    let o = swarmik(&[
        "solve",
        "--robot",
        f,
        "--target-joints",
        "0.3,0.2,-0.4,0.5,0.6,0.2",
        "--near",
        &near.join(","),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let got = json(&stdout(&o))["joints"].clone();
    let gap = got
        .as_array()
        .unwrap()
        .iter()
        .zip(pick)
        .map(|(a, b)| (a.as_f64().unwrap() - b.as_f64().unwrap()).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-3, "--near returned another branch (gap {gap})");
    // Position only: any orientation, the position is reached.
    let t = d.join("pos.json");
    std::fs::write(&t, r#"{"joints": [0.3, 0.2, -0.4], "position_only": true}"#).unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        "articulated3",
        "--target",
        t.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&stdout(&o));
    assert!(v["position_error"][0].as_f64().unwrap() < 1e-3);
}

#[test]
fn analytic_says_which_path_answered() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/ur5.urdf");
    let o = swarmik(&[
        "solve",
        "--robot",
        root,
        "--base",
        "base_link",
        "--tip",
        "tool0",
        "--target-joints",
        "0.3,-1.2,1.0,-0.5,1.1,0.2",
        "--solutions",
        "all",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(stdout(&o).trim());
    assert_eq!(v["method"], "closed form: three_parallel_two_intersecting");
    // 8 branches, each lifted into UR5's ±2π ranges.
    assert!(v["solutions"].as_array().unwrap().len() >= 8);
    let o = swarmik(&[
        "solve",
        "--robot",
        "stanford6",
        "--algorithm",
        "analytic",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(stdout(&o).trim());
    assert!(v["method"]
        .as_str()
        .unwrap()
        .starts_with("numerical: family spherical"));
}

#[test]
fn seven_joint_arm_swept_in_closed_form() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/panda7.urdf");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "solve",
            "--robot",
            root,
            "--base",
            "base_link",
            "--tip",
            "flange",
            "--target-joints",
            "0.3,-0.4,0.2,-2.0,0.1,1.8,0.5",
            "--json",
        ];
        a.extend_from_slice(extra);
        swarmik(&a)
    };
    let o = args(&[
        "--solutions",
        "all",
        "--sweep-joint",
        "joint7",
        "--sweep-samples",
        "5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(stdout(&o).trim());
    let m = v["method"].as_str().unwrap();
    assert!(
        m.starts_with("closed form: ") && m.contains("`joint7` swept over 5 samples"),
        "{m}"
    );
    assert!(!v["solutions"].as_array().unwrap().is_empty());
    // A joint the robot does not have: an error, not a silent numerical answer.
    let o = args(&["--algorithm", "analytic", "--sweep-joint", "joint9"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no joint `joint9`"), "{}", stderr(&o));
}

/// Per-target `lock`: merged over `--lock` (the target's value wins), every joint listed, the
/// errors naming the line and the joint, the targets without a lock solved as before.
#[test]
fn targets_carry_their_own_locks() {
    let d = scratch("target_lock");
    let t = d.join("t.jsonl");
    let lines = [
        r#"{"joints": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]}"#,
        r#"{"joints": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], "lock": {"j3": 0.3}}"#,
        r#"{"joints": [0.1, 0.2, 0.3, 0.4, 0.7, 0.6], "lock": {"j5": 0.7, "j1": 0.1}}"#,
        r#"{"joints": [0.1], "lock": {"elbow": 0.3}}"#,
        r#"{"joints": [0.1], "lock": {"j2": 9}}"#,
        r#"{"joints": [0.1], "lock": {"j2": "x"}}"#,
        r#"{"joints": [0.1], "lock": {"j1": 0, "j2": 0, "j3": 0, "j4": 0, "j6": 0}}"#,
    ];
    std::fs::write(&t, lines.join("\n")).unwrap();
    let run = |file: &std::path::Path| {
        swarmik(&[
            "solve",
            "--robot",
            "articulated6_big",
            "--targets",
            file.to_str().unwrap(),
            "--lock",
            "j5=0.5",
            "--threads",
            "1",
        ])
    };
    let o = run(&t);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let out: Vec<serde_json::Value> = stdout(&o).lines().map(json).collect();
    assert_eq!(out.len(), 7);
    let names = ["j1", "j2", "j3", "j4", "j5", "j6"];
    for (k, held) in [
        (0, vec![(4, 0.5)]),
        (1, vec![(2, 0.3), (4, 0.5)]),
        (2, vec![(0, 0.1), (4, 0.7)]),
    ] {
        let v = &out[k];
        assert_eq!(v["success"], true, "line {}: {v}", k + 1);
        assert_eq!(v["joint_names"], serde_json::json!(names), "{v}");
        let q: Vec<f64> = v["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(q.len(), 6, "every joint is listed: {v}");
        for (i, x) in held {
            assert_eq!(q[i], x, "line {}: joint {} held: {v}", k + 1, names[i]);
        }
    }
    let err = stderr(&o);
    for (line, fragment) in [
        (4, "cannot lock `elbow`"),
        (5, "`j2`: the locked value 9 is outside its limits"),
        (6, "the value of joint `j2` is not a number"),
        (7, "every joint is locked"),
    ] {
        let e = out[line - 1]["error"].as_str().unwrap_or_default();
        assert!(
            e.contains(fragment) && e.contains("`lock`"),
            "line {line}: {e}"
        );
        assert!(
            err.contains(&format!("line {line}: ")) && err.contains(fragment),
            "{err}"
        );
    }
    assert!(!err.contains("panicked"), "{err}");
    // A target without a lock is solved exactly as in a file without target locks.
    let only = d.join("only.jsonl");
    std::fs::write(&only, format!("{}\n", lines[0])).unwrap();
    let o = run(&only);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut alone = json(stdout(&o).trim());
    let mut first = out[0].clone();
    for v in [&mut alone, &mut first] {
        v["time_us"] = serde_json::Value::Null;
    }
    assert_eq!(alone, first);

    // One --target file, with --near (moved to the target's remaining joints).
    let one = d.join("one.json");
    std::fs::write(
        &one,
        r#"{"joints": [0.1, 0.2, 0.4, 0.3], "lock": {"j2": 0.2, "j4": 0.4}}"#,
    )
    .unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        "articulated6_big",
        "--target",
        one.to_str().unwrap(),
        "--near",
        "0,0,0,0,0,0",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v = json(&stdout(&o));
    assert_eq!(v["joints"][1], 0.2);
    assert_eq!(v["joints"][3], 0.4);
    assert_eq!(v["joints"].as_array().unwrap().len(), 6);

    // A mimic follower is named, with its leader.
    let urdf = format!(
        "{}/../swarmik/tests/data/mimic_arm.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::write(&one, r#"{"joints": [0], "lock": {"j3": 0.1}}"#).unwrap();
    let o = swarmik(&[
        "solve",
        "--robot",
        &urdf,
        "--base",
        "base",
        "--tip",
        "finger_a",
        "--target",
        one.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("`j3` mimics `j2`") && e.contains("one.json"),
        "{e}"
    );

    // `track` solves every pose on one robot: a per-target lock is refused there.
    let path = d.join("path.jsonl");
    std::fs::write(&path, format!("{}\n", lines[1])).unwrap();
    let o = swarmik(&[
        "track",
        "--robot",
        "articulated6_big",
        "--path",
        path.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("line 1") && e.contains("--lock"), "{e}");
}

#[test]
fn bench_ik_takes_an_mjcf_file_in_robots_like_solve() {
    let mjcf = format!(
        "{}/../../robots/mjcf/ur5e_like.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    let o = swarmik(&[
        "bench",
        "ik",
        "--robots",
        &mjcf,
        "--tip",
        "site:attachment_site",
        "--samples",
        "5",
        "--tolerances",
        "1e-6",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(
        out.lines().filter(|l| l.contains("| ur5e_like |")).count(),
        1,
        "{out}"
    );
    // Without any URDF/MJCF file, --tip is still refused.
    let o = swarmik(&["bench", "ik", "--robots", "articulated3", "--tip", "x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--base and --tip apply only"),
        "{}",
        stderr(&o)
    );
}
