//! `swarmik solve --targets FILE.jsonl`: a streamed, chunked, parallel batch with ordered output.
//!
//! Three stages run at once, so the only serial work is moving bytes:
//!
//! * a reader thread reads the file line by line and hands out chunks of [`CHUNK`] lines;
//! * the rayon pool parses, solves and formats each chunk (the JSON text of every result is
//!   made by the thread that solved it);
//! * a writer thread writes the finished chunks to standard output, in input order.
//!
//! At most a few chunks are in flight (bounded channels), so memory does not grow with the file.
//! Each target's seed comes from the master seed and its line number
//! ([`swarmik::seed::batch_item`]), so the output is the same for any thread count.

use crate::targets::TargetRobots;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::{json, Value};
use std::borrow::Cow;
use std::io::{BufRead, Write};
use std::path::Path;
use std::process::ExitCode;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use swarmik::{Robot, SolveReport, Solver};

/// Lines per chunk: large enough that the end of a chunk (one thread finishing its last
/// target while the other waits) costs little, small enough to keep memory flat.
pub const CHUNK: usize = 2048;

/// Chunks queued between stages.
const IN_FLIGHT: usize = 2;

/// Non-empty lines: (1-based line number, text).
type Lines = Vec<(usize, String)>;

/// The formatted results of one chunk.
struct Done {
    /// One JSON line per target, each ending in `\n`.
    text: String,
    /// Error messages (line number, message) for the standard error.
    errors: Vec<(usize, String)>,
    /// Every target solved.
    all_ok: bool,
}

/// Reads the chunks; returns the number of targets (non-empty lines) read.
fn read_chunks(path: &Path, tx: SyncSender<Lines>) -> Result<usize> {
    let input = crate::cmd_solve::open_input(path)?;
    let name = crate::cmd_solve::input_name(path);
    let mut chunk = Vec::with_capacity(CHUNK);
    let mut count = 0usize;
    for (i, l) in input.lines().enumerate() {
        let l = l.with_context(|| format!("{name}: cannot read line {}", i + 1))?;
        if !l.trim().is_empty() {
            count += 1;
        }
        if !l.trim().is_empty() {
            chunk.push((i + 1, l));
        }
        if chunk.len() == CHUNK {
            if tx.send(std::mem::take(&mut chunk)).is_err() {
                return Ok(count); // the consumer stopped (its error is reported there)
            }
            chunk.reserve(CHUNK);
        }
    }
    if !chunk.is_empty() {
        let _ = tx.send(chunk);
    }
    Ok(count)
}

fn write_chunks(path: &Path, rx: Receiver<Done>) -> Result<()> {
    let name = crate::cmd_solve::input_name(path);
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let failed = |e: std::io::Error| anyhow::Error::new(crate::output::OutputError(e));
    for d in rx {
        out.write_all(d.text.as_bytes()).map_err(failed)?;
        for (n, e) in &d.errors {
            crate::output::warn(format_args!("error: {name}: line {n}: {e}"));
        }
    }
    out.flush().map_err(failed)?;
    Ok(())
}

/// Solves one line: the result and the robot it was solved on (the target's own `lock` held).
fn solve_line<'a>(
    robots: &'a TargetRobots,
    solver: &Solver,
    seed: u64,
    n: usize,
    line: &str,
) -> Result<(SolveReport, Cow<'a, Robot>)> {
    let v: Value = serde_json::from_str(line).context("malformed JSON")?;
    let (robot, goal) = robots.goal(&v)?;
    let r = robots.solver_for(solver, &robot).solve_seeded(
        &robot,
        &goal,
        swarmik::seed::batch_item(seed, n as u64 - 1),
    )?;
    Ok((r, robot))
}

fn solve_chunk(
    robots: &TargetRobots,
    solver: &Solver,
    seed: u64,
    lines: &Lines,
    bar: &ProgressBar,
) -> Done {
    let results: Vec<(String, Option<String>, bool)> = lines
        .par_iter()
        .map(|(n, l)| {
            let r = solve_line(robots, solver, seed, *n, l);
            bar.inc(1);
            let (v, err, ok) = match r {
                Ok((r, robot)) => {
                    let mut v = crate::cmd_solve::report_json(&robot, &r);
                    if let Value::Object(m) = &mut v {
                        m.insert("line".into(), json!(n));
                    }
                    (v, None, r.success)
                }
                Err(e) => {
                    let e = format!("{e:#}");
                    (json!({"line": n, "error": e}), Some(e), false)
                }
            };
            let mut s = serde_json::to_string(&v).unwrap_or_else(|e| {
                json!({"line": n, "error": format!("cannot format the result: {e}")}).to_string()
            });
            s.push('\n');
            (s, err, ok)
        })
        .collect();
    let mut d = Done {
        text: String::with_capacity(results.iter().map(|r| r.0.len()).sum()),
        errors: Vec::new(),
        all_ok: true,
    };
    for ((s, err, ok), (n, _)) in results.into_iter().zip(lines) {
        d.text.push_str(&s);
        d.all_ok &= ok;
        if let Some(e) = err {
            d.errors.push((*n, e));
        }
    }
    d
}

/// Solves every target of the JSON-lines file `path`, one JSON result line per target in input
/// order (`-` reads standard input). Exit code 0 when all are solved, 3 when some are not, 1
/// when some lines are invalid; a file without a target is an error.
pub fn solve_file(
    robots: &TargetRobots,
    solver: &Solver,
    path: &Path,
    seed: u64,
) -> Result<ExitCode> {
    let bar = ProgressBar::no_length();
    bar.set_style(
        ProgressStyle::with_template("{spinner} solving: {pos} targets, {per_sec}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let (lines_tx, lines_rx) = sync_channel::<Lines>(IN_FLIGHT);
    let (done_tx, done_rx) = sync_channel::<Done>(IN_FLIGHT);
    let (mut all_ok, mut errors) = (true, 0usize);
    std::thread::scope(|s| -> Result<()> {
        let reader = s.spawn(move || read_chunks(path, lines_tx));
        let writer = s.spawn(move || write_chunks(path, done_rx));
        for lines in lines_rx {
            let d = solve_chunk(robots, solver, seed, &lines, &bar);
            all_ok &= d.all_ok;
            errors += d.errors.len();
            if done_tx.send(d).is_err() {
                break; // the writer failed; its error is reported below
            }
        }
        drop(done_tx);
        let written = writer
            .join()
            .map_err(|_| anyhow::anyhow!("the writer thread panicked"))?;
        let read = reader
            .join()
            .map_err(|_| anyhow::anyhow!("the reader thread panicked"))?;
        written?;
        let count = read?;
        if count == 0 {
            anyhow::bail!(
                "{} holds no targets (one JSON object per line)",
                crate::cmd_solve::input_name(path)
            );
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(crate::output::exit(if errors > 0 {
        crate::output::EXIT_ERROR
    } else if all_ok {
        crate::output::EXIT_OK
    } else {
        crate::output::EXIT_NOT_SOLVED
    }))
}
