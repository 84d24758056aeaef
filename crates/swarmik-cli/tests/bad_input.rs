//! Bad and extreme input, one row per case: the command, the exit code and a fragment of the
//! message. Never a panic, never a silent wrong answer.
//!
//! Exit codes: 0 success, 1 error, 2 usage error, 3 ran but not solved.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// Where a row's fragment must appear.
#[derive(Clone, Copy, Debug)]
enum In {
    Stderr,
    Stdout,
}

/// One case of the table.
struct Case {
    /// Arguments; `{d}` is replaced by the scratch folder of the fixtures.
    args: &'static [&'static str],
    /// Standard input, if any.
    stdin: Option<&'static str>,
    /// The expected exit code.
    code: i32,
    /// A fragment the output must contain.
    needle: &'static str,
    /// Where the fragment must appear.
    stream: In,
    /// A fragment that must not appear on standard error.
    absent: Option<&'static str>,
}

const fn err(args: &'static [&'static str], needle: &'static str) -> Case {
    Case {
        args,
        stdin: None,
        code: 1,
        needle,
        stream: In::Stderr,
        absent: None,
    }
}

const fn ok(args: &'static [&'static str], needle: &'static str) -> Case {
    Case {
        args,
        stdin: None,
        code: 0,
        needle,
        stream: In::Stdout,
        absent: None,
    }
}

const fn code(c: i32, args: &'static [&'static str], needle: &'static str, stream: In) -> Case {
    Case {
        args,
        stdin: None,
        code: c,
        needle,
        stream,
        absent: None,
    }
}

const fn with_stdin(mut c: Case, stdin: &'static str) -> Case {
    c.stdin = Some(stdin);
    c
}

const fn without(mut c: Case, absent: &'static str) -> Case {
    c.absent = Some(absent);
    c
}

const A6: &str = "80,20,-60,-90,50,10";

/// The table. Paths under `{d}` are written by [`fixtures`].
fn cases() -> Vec<Case> {
    vec![
        // Robots and joint vectors.
        err(&["fk", "--robot", "nope", "--joints", "1"], "stanford6"),
        err(
            &["fk", "--robot", "articulated3", "--joints", "1,2"],
            "3 joints",
        ),
        err(
            &["fk", "--robot", "articulated3", "--joints", "1,x,3"],
            "`x`",
        ),
        err(
            &["fk", "--robot", "articulated3", "--joints", "1,NaN,3"],
            "not finite",
        ),
        err(
            &["fk", "--robot", "articulated3", "--joints", "1,inf,3"],
            "not finite",
        ),
        err(
            &["fk", "--robot", "articulated3", "--joints", "0,2,0"],
            "--allow-outside-limits",
        ),
        ok(
            &[
                "fk",
                "--robot",
                "articulated3",
                "--joints",
                "0,2,0",
                "--allow-outside-limits",
            ],
            "end-effector",
        ),
        err(
            &["fk", "--robot", "{d}/bad.toml", "--joints", "0"],
            "line 3",
        ),
        err(
            &["fk", "--robot", "{d}/nounit.toml", "--joints", "0"],
            "unit",
        ),
        err(&["fk", "--robot", "{d}/pri.toml", "--joints", "0"], "range"),
        // Huge numbers (class 5): bounded kinematics, no garbage, no `null` poses.
        err(
            &[
                "fk",
                "--robot",
                "articulated3",
                "--joints",
                "1e16,0,0",
                "--allow-outside-limits",
            ],
            "beyond the kinematics' bound",
        ),
        err(
            &["fk", "--robot", "{d}/long_link.toml", "--joints", "0"],
            "bound",
        ),
        err(
            &["fk", "--robot", "{d}/huge_limits.toml", "--joints", "0"],
            "bound",
        ),
        err(&["solve", "--robot", "{d}/huge_prismatic.toml"], "bound"),
        // A hint names a flag only where the command has it (class 11).
        without(
            err(
                &[
                    "solve",
                    "--robot",
                    "articulated3",
                    "--target-joints",
                    "0,2,0",
                ],
                "outside its limits",
            ),
            "--allow-outside-limits",
        ),
        // --degrees applies to --near (class 11).
        ok(
            &[
                "solve",
                "--robot",
                "articulated6_big",
                "--target-joints",
                A6,
                "--near",
                A6,
                "--degrees",
                "--json",
            ],
            "\"success\":true",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated6_big",
                "--target-joints",
                A6,
                "--near",
                A6,
            ],
            "--near",
        ),
        // Solver options.
        err(
            &["solve", "--robot", "articulated3", "--algorithm", "psoX"],
            "mupso",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--algorithm",
                "spso",
                "--swarm",
                "1",
            ],
            "swarm_size",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--algorithm",
                "spso",
                "--iterations",
                "0",
            ],
            "iterations",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--position-tolerance=-1",
            ],
            "tolerance",
        ),
        err(
            &["solve", "--robot", "articulated3", "--solutions", "0"],
            "at least 1",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--solutions",
                "99999999999999999999",
            ],
            "too large",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--set",
                "swarm.nonsense=3",
            ],
            "nonsense",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--config",
                "{d}/solutions0.toml",
            ],
            "ambiguous",
        ),
        ok(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--config",
                "{d}/solutions_all.toml",
                "--json",
            ],
            "\"solutions\"",
        ),
        // Sizes are checked before allocating (class 8), integers reported as given (class 13).
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--swarm",
                "1000000000000",
            ],
            "limit of 4194304",
        ),
        err(
            &["solve", "--robot", "articulated3", "--swarm", "100000000"],
            "limit of 4194304",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--swarm",
                "18446744073709551615",
            ],
            "18446744073709551615 is too large",
        ),
        err(
            &[
                "experiment",
                "mutation",
                "--swarm",
                "100000000",
                "--robots",
                "articulated3",
                "--out",
                "{d}/big_swarm",
            ],
            "limit",
        ),
        err(
            &[
                "experiment",
                "mutation",
                "--iterations",
                "100000000",
                "--robots",
                "articulated3",
                "--out",
                "{d}/long_curves",
            ],
            "--no-curves",
        ),
        // Budgets too large for the clock are no budget, not a panic (class 6).
        ok(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--timeout-ms",
                "1e300",
                "--json",
            ],
            "\"success\":true",
        ),
        ok(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--config",
                "{d}/timeout_huge.toml",
                "--json",
            ],
            "\"success\":true",
        ),
        ok(
            &[
                "bench",
                "ik",
                "--robots",
                "articulated3",
                "--samples",
                "3",
                "--cap-ms",
                "1e300",
            ],
            "articulated3",
        ),
        err(
            &["solve", "--robot", "articulated3", "--timeout-ms", "inf"],
            "timeout_ms",
        ),
        err(
            &["solve", "--robot", "articulated3", "--timeout-ms", "0"],
            "timeout_ms",
        ),
        // Targets.
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--target",
                "{d}/skew.json",
            ],
            "orthonormal",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--target",
                "{d}/two.json",
            ],
            "end-effector",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--target",
                "{d}/nan.json",
            ],
            "not valid JSON",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--target",
                "{d}/missing.json",
            ],
            "cannot read",
        ),
        err(
            &[
                "solve",
                "--robot",
                "articulated3",
                "--targets",
                "{d}/empty.jsonl",
            ],
            "holds no targets",
        ),
        err(
            &[
                "track",
                "--robot",
                "articulated3",
                "--path",
                "{d}/empty.jsonl",
            ],
            "holds no poses",
        ),
        with_stdin(
            ok(
                &[
                    "solve",
                    "--robot",
                    "articulated3",
                    "--target",
                    "-",
                    "--json",
                ],
                "\"success\":true",
            ),
            "{\"joints\": [0.1, 0.2, -0.3]}",
        ),
        with_stdin(
            ok(
                &["solve", "--robot", "articulated3", "--targets", "-"],
                "\"line\":2",
            ),
            "{\"joints\": [0.1, 0.2, -0.3]}\n{\"joints\": [0.2, 0.1, -0.3]}\n",
        ),
        with_stdin(
            err(
                &["solve", "--robot", "articulated3", "--targets", "-"],
                "standard input holds no targets",
            ),
            "\n\n",
        ),
        with_stdin(
            ok(
                &[
                    "track",
                    "--robot",
                    "articulated3",
                    "--path",
                    "-",
                    "--start",
                    "5.7,11.5,-17.2",
                    "--degrees",
                ],
                "all_converged",
            ),
            "{\"joints\": [0.1, 0.2, -0.3]}\n{\"joints\": [0.11, 0.21, -0.31]}\n",
        ),
        // Not solved is its own exit code (class 10); usage errors keep clap's 2.
        code(
            3,
            &[
                "solve",
                "--robot",
                "articulated6_big",
                "--target",
                "{d}/far.json",
                "--timeout-ms",
                "20",
                "--json",
            ],
            "\"success\":false",
            In::Stdout,
        ),
        code(
            2,
            &["solve", "--robot", "articulated3", "--nonsense"],
            "unexpected argument",
            In::Stderr,
        ),
        code(2, &["solve"], "--robot", In::Stderr),
        code(0, &["--help"], "Exit codes", In::Stdout),
        code(0, &["solve", "--help"], "3 ran, but not every", In::Stdout),
        // bench ik validates before it prints (class 13).
        code(
            1,
            &[
                "bench",
                "ik",
                "--tolerances",
                "x",
                "--robots",
                "articulated3",
            ],
            "`x`",
            In::Stderr,
        ),
        code(
            1,
            &[
                "bench",
                "ik",
                "--tolerances",
                "0",
                "--robots",
                "articulated3",
            ],
            "positive",
            In::Stderr,
        ),
        code(
            1,
            &["bench", "ik", "--samples", "0", "--robots", "articulated3"],
            "samples",
            In::Stderr,
        ),
        code(
            1,
            &["bench", "ik", "--cap-ms", "0", "--robots", "articulated3"],
            "cap-ms",
            In::Stderr,
        ),
        code(
            1,
            &[
                "bench",
                "ik",
                "--set",
                "refine.nope=1",
                "--robots",
                "articulated3",
            ],
            "nope",
            In::Stderr,
        ),
        code(1, &["bench", "nope"], "unknown benchmark", In::Stderr),
        // Experiments (classes 1, 13).
        err(&["experiment", "sweep-q", "--out", "{d}/x"], "sweep-c"),
        err(
            &[
                "experiment",
                "mutation",
                "--robots",
                "r2d2",
                "--out",
                "{d}/x",
            ],
            "r2d2",
        ),
        err(
            &["experiment", "sweep-c", "--w", "", "--out", "{d}/x"],
            "empty",
        ),
        err(
            &[
                "experiment",
                "mutation",
                "--runs",
                "1",
                "--iterations",
                "5",
                "--out",
                "{d}/file",
            ],
            "file",
        ),
        err(
            &[
                "experiment",
                "mutation",
                "--runs",
                "1",
                "--iterations",
                "5",
                "--robots",
                "articulated3",
                "--out",
                "{d}/foreign",
            ],
            "holds no experiment",
        ),
        err(
            &["experiment", "identify", "--w", "1.0", "--out", "{d}/x"],
            "does not use --w",
        ),
        err(
            &["experiment", "sweep-c", "--c", "1.0", "--out", "{d}/x"],
            "does not use --c",
        ),
        err(
            &[
                "experiment",
                "identify",
                "--random-targets",
                "--out",
                "{d}/x",
            ],
            "does not use --random-targets",
        ),
        err(
            &["experiment", "report", "--runs", "3", "--out", "{d}/x"],
            "does not use --runs",
        ),
        err(
            &[
                "experiment",
                "merge",
                "{d}/a",
                "--threads",
                "2",
                "--out",
                "{d}/x",
            ],
            "does not use --threads",
        ),
        err(&["experiment", "merge", "{d}/a"], "needs --out"),
        err(&["experiment", "report"], "--out"),
        err(
            &["experiment", "mutation", "--threads", "0", "--out", "{d}/x"],
            "at least 1",
        ),
        // URDF.
        err(
            &["fk", "--robot", "{urdf}", "--joints", "0,0,0,0,0,0"],
            "--base",
        ),
        err(
            &[
                "fk",
                "--robot",
                "{urdf}",
                "--base",
                "base_link",
                "--tip",
                "nowhere",
                "--joints",
                "0,0,0,0,0,0",
            ],
            "nowhere",
        ),
        // Text output (class 14).
        ok(&["solve", "--robot", "articulated3"], "LM iterations"),
        ok(
            &[
                "solve",
                "--robot",
                "{d}/wide6.toml",
                "--target-joints",
                "0.3,0.2,-0.4,0.5,0.6,0.2",
                "--solutions",
                "3",
            ],
            "revolute joints in degrees",
        ),
    ]
}

/// The fixture files of the table, in a fresh scratch folder.
fn fixtures() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad_input");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("foreign")).expect("scratch folder");
    let w = |name: &str, text: &str| std::fs::write(d.join(name), text).expect("fixture");
    w(
        "bad.toml",
        "name = \"x\"\nunit = \"mm\"\n[[joints]\ntype = \"revolute\"\n",
    );
    w(
        "nounit.toml",
        "name = \"x\"\n[[joints]]\ntype = \"revolute\"\n",
    );
    w(
        "pri.toml",
        "name = \"x\"\nunit = \"m\"\n[[joints]]\ntype = \"prismatic\"\n",
    );
    w(
        "long_link.toml",
        "name = \"x\"\nunit = \"m\"\n[[joints]]\ntype = \"revolute\"\na = 1e308\n",
    );
    w(
        "huge_limits.toml",
        "name = \"x\"\nunit = \"m\"\n[[joints]]\ntype = \"revolute\"\na = 1.0\nlimits = [-1e20, 1e20]\n",
    );
    w(
        "huge_prismatic.toml",
        "name = \"x\"\nunit = \"m\"\n[[joints]]\ntype = \"prismatic\"\nlimits = [-1e20, 1e20]\n",
    );
    w(
        "skew.json",
        r#"{"poses": [[[1,0.01,0,100],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]}"#,
    );
    w(
        "two.json",
        r#"{"poses": [[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]}"#,
    );
    w("nan.json", r#"{"joints": [0, NaN, 0]}"#);
    w(
        "far.json",
        r#"{"poses": [[[1,0,0,5000],[0,1,0,0],[0,0,1,0],[0,0,0,1]]]}"#,
    );
    w("empty.jsonl", "\n  \n");
    w("file", "not a folder");
    w("foreign/tables.md", "someone else's tables\n");
    w("solutions0.toml", "solutions = 0\n");
    w("solutions_all.toml", "solutions = \"all\"\n");
    w("timeout_huge.toml", "timeout_ms = 1e300\n");
    let wide = include_str!("../../../robots/articulated6_big.toml")
        .replace(
            "limits = [-1.5707963267948966, 1.5707963267948966]",
            "limits = [-3.141592653589793, 3.141592653589793]",
        )
        .replace("name = \"articulated6_big\"", "name = \"wide6\"");
    w("wide6.toml", &wide);
    d
}

fn run(args: &[String], stdin: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_swarmik"));
    cmd.args(args)
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().expect("the swarmik binary runs");
    if let Some(text) = stdin {
        let mut pipe = child.stdin.take().expect("stdin pipe");
        pipe.write_all(text.as_bytes()).expect("write stdin");
    }
    child.wait_with_output().expect("swarmik finishes")
}

fn expand(args: &[&str], d: &Path) -> Vec<String> {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/urdf/articulated6_big.urdf"
    );
    args.iter()
        .map(|a| {
            a.replace("{d}", d.to_str().expect("utf-8 path"))
                .replace("{urdf}", urdf)
        })
        .collect()
}

#[test]
fn every_bad_input_gets_its_code_and_message() {
    let d = fixtures();
    let mut failures = Vec::new();
    for c in cases() {
        let args = expand(c.args, &d);
        let o = run(&args, c.stdin);
        let (out, err) = (
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr),
        );
        let text = match c.stream {
            In::Stderr => &err,
            In::Stdout => &out,
        };
        let mut why = Vec::new();
        if o.status.code() != Some(c.code) {
            why.push(format!("exit {:?}, expected {}", o.status.code(), c.code));
        }
        if !text.contains(c.needle) {
            why.push(format!("{:?} lacks `{}`", c.stream, c.needle));
        }
        if let Some(a) = c.absent {
            if err.contains(a) {
                why.push(format!("stderr contains `{a}`"));
            }
        }
        if err.contains("panicked") {
            why.push("panicked".into());
        }
        // An error is one line (its causes printed once), and stdout holds nothing of it.
        if c.code == 1 && err.lines().filter(|l| l.starts_with("error:")).count() != 1 {
            why.push("not exactly one `error:` line".into());
        }
        if c.code == 1 && c.args.first() == Some(&"bench") && !out.is_empty() {
            why.push("bench printed before failing".into());
        }
        if !why.is_empty() {
            failures.push(format!(
                "{:?}: {}\n  stdout: {}\n  stderr: {}",
                c.args,
                why.join("; "),
                out.chars().take(300).collect::<String>(),
                err.chars().take(300).collect::<String>()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn an_os_error_is_printed_once() {
    let d = fixtures();
    let args = expand(
        &[
            "experiment",
            "mutation",
            "--runs",
            "1",
            "--iterations",
            "5",
            "--robots",
            "articulated3",
            "--out",
            "{d}/file/sub",
        ],
        &d,
    );
    let o = run(&args, None);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("Not a directory").count(), 1, "{err}");
}
