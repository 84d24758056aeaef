//! Every command's standard output against a closed pipe (the command ends quietly, exit 0) and
//! a full device (one `error:` line, exit 1) — never a panic.

use std::path::PathBuf;
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swarmik"))
}

/// Every command with each of its output forms; `{d}` is a scratch folder.
fn commands(d: &str) -> Vec<Vec<String>> {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/urdf/articulated6_big.urdf"
    );
    let rows: Vec<Vec<&str>> = vec![
        vec!["robots"],
        vec!["robots", "--json"],
        vec!["fk", "--robot", "articulated3", "--joints", "0.1,0.2,0.3"],
        vec![
            "fk",
            "--robot",
            "articulated3",
            "--joints",
            "0.1,0.2,0.3",
            "--json",
        ],
        vec![
            "fk",
            "--robot",
            urdf,
            "--base",
            "base_link",
            "--tip",
            "tool",
            "--joints",
            "0,0,0,0,0,0",
        ],
        vec!["solve", "--robot", "articulated3"],
        vec!["solve", "--robot", "articulated3", "--json"],
        vec![
            "solve",
            "--robot",
            "articulated3",
            "--targets",
            "{d}/t.jsonl",
        ],
        vec!["track", "--robot", "articulated3", "--path", "{d}/t.jsonl"],
        vec!["bench", "ik", "--robots", "articulated3", "--samples", "3"],
        vec![
            "bench",
            "ik",
            "--robots",
            "articulated3",
            "--samples",
            "500",
            "--write-targets",
            "-",
        ],
        vec![
            "bench",
            "ik",
            "--robots",
            "articulated3",
            "--samples",
            "3",
            "--write-targets",
            "{d}/w.jsonl",
        ],
        vec![
            "experiment",
            "identify",
            "--runs",
            "1",
            "--iterations",
            "5",
            "--robots",
            "articulated3",
            "--no-plots",
            "--out",
            "{d}/exp",
        ],
        vec!["experiment", "report", "--no-plots", "--out", "{d}/exp"],
        vec![
            "experiment",
            "merge",
            "{d}/exp",
            "--no-plots",
            "--out",
            "{d}/merged",
        ],
    ];
    rows.into_iter()
        .map(|r| r.iter().map(|a| a.replace("{d}", d)).collect())
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    let mut t = String::new();
    for k in 0..300 {
        let x = 0.001 * k as f64;
        t.push_str(&format!("{{\"joints\": [{}, 0.2, -0.3]}}\n", 0.1 + x));
    }
    std::fs::write(d.join("t.jsonl"), t).expect("targets");
    d
}

#[test]
fn a_closed_pipe_ends_every_command_quietly() {
    let d = scratch("closed_pipe");
    for args in commands(d.to_str().expect("utf-8")) {
        if args.get(1).is_some_and(|a| a == "merge") {
            let _ = std::fs::remove_dir_all(d.join("merged"));
        }
        let mut child = bin()
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the swarmik binary runs");
        // Close the reading end before the command writes anything.
        drop(child.stdout.take());
        let o = child.wait_with_output().expect("swarmik finishes");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("error:"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_full_device_is_one_error_line() {
    if !std::path::Path::new("/dev/full").exists() {
        return; // Not every system has one; Linux does (and CI runs there).
    }
    let d = scratch("full_device");
    for args in commands(d.to_str().expect("utf-8")) {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full opens");
        let o = bin()
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::from(full))
            .stderr(Stdio::piped())
            .output()
            .expect("the swarmik binary runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(lines[0].contains("No space left"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
