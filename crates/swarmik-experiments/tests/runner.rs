//! The runner, records, resume, shards and merge, with a fake deterministic executor.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use swarmik::seed::mix as splitmix64;
use swarmik_experiments::{
    load, merge, report, run_experiment, Error, ExperimentConfig, ExperimentKind, NoProgress,
    Progress, ReportOptions, RunOptions, RunOutcome, RunRecord, RunSpec, Shard, TargetChoice,
};

/// A deterministic stand-in for the swarm: everything follows from the seed.
fn fake(spec: &RunSpec<'_>) -> Result<RunOutcome, String> {
    let h = splitmix64(spec.seed);
    let success = !h.is_multiple_of(4);
    let fitness = if success {
        1e-9 * (1.0 + (h >> 40) as f64 / (1u64 << 24) as f64)
    } else {
        2.0 * ((h >> 8) % 3 + 1) as f64
    };
    let dof = if spec.cell.robot == "scara4" { 4 } else { 3 };
    let target: Vec<f64> = (0..dof).map(|j| 0.1 * j as f64).collect();
    let joints: Vec<f64> = target.iter().map(|t| t + fitness * 1e-3).collect();
    let last = (h >> 16) as usize % spec.iterations;
    Ok(RunOutcome {
        final_fitness: fitness,
        success,
        position_error: vec![fitness],
        orientation_error: vec![fitness * 1e-3],
        iterations: spec.iterations,
        last_improvement: last,
        goal_iteration: success.then_some(last),
        evaluations: (spec.iterations * spec.swarm) as u64,
        time_us: 0,
        stop: if success {
            swarmik::StopReason::GoalReached
        } else {
            swarmik::StopReason::MaxIterations
        },
        joints,
        prismatic: (0..dof).map(|j| dof == 4 && j == 0).collect(),
        target_joints: Some(match spec.target {
            TargetChoice::Ideal => target,
            TargetChoice::Random { seed } => vec![(seed % 100) as f64 / 100.0; dof],
        }),
        escaped_but_failed: !success && h % 8 == 4,
        curve_stride: 1,
        curve: spec.record_curve.then(|| {
            (0..spec.iterations)
                .map(|t| fitness + 10.0 / (1.0 + t as f64))
                .collect()
        }),
    })
}

fn small() -> ExperimentConfig {
    ExperimentConfig {
        experiments: vec![ExperimentKind::Mutation, ExperimentKind::Identify],
        robots: vec!["articulated3".into(), "scara4".into()],
        runs: 5,
        iterations: 40,
        swarm: 8,
        ..Default::default()
    }
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("experiments")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn opts() -> RunOptions {
    RunOptions::default()
}

fn sorted_records(dir: &Path) -> Vec<RunRecord> {
    load(dir).expect("load").records
}

fn assert_same(a: &[RunRecord], b: &[RunRecord]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!(x.same_result(y), "{} run {} differs", x.cell_key, x.run);
    }
}

fn lines(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("records.jsonl"))
        .expect("records")
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn full_run_records_every_run_once() {
    let cfg = small();
    let dir = tmp("full");
    let s = run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("run");
    let total = cfg.cells().len() * cfg.runs;
    assert_eq!(s.total, total);
    assert_eq!(s.executed, total);
    assert_eq!(s.remaining, 0);
    assert_eq!(lines(&dir).len(), total);
    let recs = sorted_records(&dir);
    assert_eq!(recs.len(), total);
    // seeds are the configuration's, not the scheduler's
    for r in &recs {
        assert_eq!(r.seed, cfg.run_seed(&r.cell, r.run));
    }
    // a second call has nothing to do
    let again = run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("rerun");
    assert_eq!(again.executed, 0);
    assert_eq!(again.already_done, total);
    assert_eq!(lines(&dir).len(), total);
}

#[test]
fn resume_after_interruption_equals_uninterrupted_run() {
    let cfg = small();
    let whole = tmp("resume-whole");
    run_experiment(&cfg, &whole, &fake, &NoProgress, opts()).expect("run");
    let part = tmp("resume-part");
    let first = run_experiment(
        &cfg,
        &part,
        &fake,
        &NoProgress,
        RunOptions {
            max_new_runs: Some(13),
            ..opts()
        },
    )
    .expect("first part");
    assert_eq!(first.executed, 13);
    assert!(first.remaining > 0);
    let rest = run_experiment(&cfg, &part, &fake, &NoProgress, opts()).expect("rest");
    assert_eq!(rest.already_done, 13);
    assert_eq!(rest.executed + 13, rest.total);
    assert_eq!(lines(&part).len(), rest.total, "no duplicates");
    assert_same(&sorted_records(&part), &sorted_records(&whole));
}

#[test]
fn thread_count_does_not_change_results() {
    let cfg = small();
    let one = tmp("threads-1");
    let two = tmp("threads-2");
    for (dir, t) in [(&one, 1), (&two, 2)] {
        run_experiment(
            &cfg,
            dir,
            &fake,
            &NoProgress,
            RunOptions {
                threads: Some(t),
                ..opts()
            },
        )
        .expect("run");
    }
    assert_same(&sorted_records(&one), &sorted_records(&two));
}

#[test]
fn torn_last_line_is_dropped_and_rerun() {
    let cfg = small();
    let dir = tmp("torn");
    run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("run");
    let mut ls = lines(&dir);
    let last = ls.pop().expect("a line");
    let mut text = ls.join("\n");
    text.push('\n');
    text.push_str(&last[..last.len() / 2]);
    std::fs::write(dir.join("records.jsonl"), text).expect("write");

    let loaded = load(&dir).expect("load");
    assert_eq!(loaded.records.len(), ls.len());
    assert!(
        loaded.warnings.iter().any(|w| w.contains("torn")),
        "{:?}",
        loaded.warnings
    );

    let s = run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("resume");
    assert_eq!(s.executed, 1);
    assert!(s.warnings.iter().any(|w| w.contains("torn")));
    let after = lines(&dir);
    assert_eq!(after.len(), s.total);
    let raw = std::fs::read_to_string(dir.join("records.jsonl")).expect("read");
    assert!(raw.ends_with('\n'));
    let clean = load(&dir).expect("load");
    assert!(clean.warnings.is_empty(), "{:?}", clean.warnings);
    assert_eq!(clean.records.len(), s.total);
}

#[test]
fn corrupt_middle_line_is_reported_and_others_kept() {
    let cfg = small();
    let dir = tmp("corrupt");
    run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("run");
    let mut ls = lines(&dir);
    let total = ls.len();
    ls[2] = "{\"fingerprint\": garbage".into();
    std::fs::write(dir.join("records.jsonl"), ls.join("\n") + "\n").expect("write");

    let loaded = load(&dir).expect("load");
    assert_eq!(loaded.records.len(), total - 1);
    assert!(
        loaded.warnings.iter().any(|w| w.contains("line 3")),
        "{:?}",
        loaded.warnings
    );
    // resuming reruns the lost run only
    let s = run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("resume");
    assert_eq!(s.executed, 1);
    assert_eq!(load(&dir).expect("load").records.len(), total);
}

#[test]
fn a_different_config_is_refused() {
    let cfg = small();
    let dir = tmp("mismatch");
    run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("run");
    let other = ExperimentConfig { runs: 6, ..small() };
    let err = run_experiment(&other, &dir, &fake, &NoProgress, opts()).expect_err("refused");
    assert!(matches!(err, Error::ConfigMismatch { .. }), "{err}");
    assert!(err.to_string().contains("runs"), "{err}");
    // the records are untouched
    assert_eq!(lines(&dir).len(), cfg.cells().len() * cfg.runs);
    // and a different shard is refused as well
    let err = run_experiment(
        &cfg,
        &dir,
        &fake,
        &NoProgress,
        RunOptions {
            shard: Some(Shard::new(0, 2).expect("shard")),
            ..opts()
        },
    )
    .expect_err("refused");
    assert!(matches!(err, Error::ShardMismatch { .. }), "{err}");
}

#[test]
fn shards_merged_equal_an_unsharded_run() {
    let cfg = ExperimentConfig {
        random_targets: true,
        ..small()
    };
    let whole = tmp("shard-whole");
    run_experiment(&cfg, &whole, &fake, &NoProgress, opts()).expect("run");
    let mut dirs = Vec::new();
    let mut sum = 0;
    for i in 0..3 {
        let d = tmp(&format!("shard-{i}"));
        let s = run_experiment(
            &cfg,
            &d,
            &fake,
            &NoProgress,
            RunOptions {
                shard: Some(Shard::parse(&format!("{i}/3")).expect("shard")),
                ..opts()
            },
        )
        .expect("shard run");
        sum += s.total;
        dirs.push(d);
    }
    assert_eq!(
        sum,
        cfg.cells().len() * cfg.runs,
        "shards partition the runs"
    );
    // a partial duplicate input: shard 0 twice
    dirs.push(dirs[0].clone());
    let out = tmp("shard-merged");
    let m = merge(&dirs, &out).expect("merge");
    assert_eq!(m.records, sum);
    assert_eq!(m.missing, 0);
    assert!(m.duplicates > 0);
    assert_same(&sorted_records(&out), &sorted_records(&whole));
    // the report of the merge is the report of the unsharded run
    let ro = ReportOptions {
        svg: false,
        png: false,
        ..Default::default()
    };
    let a = report(&whole, &ro).expect("report");
    let b = report(&out, &ro).expect("report");
    let read = |p: &Path| std::fs::read_to_string(p).expect("read");
    assert_eq!(read(&a.markdown), read(&b.markdown));
    assert_eq!(read(&whole.join("cells.csv")), read(&out.join("cells.csv")));
    // merging into a folder that holds an experiment is refused
    assert!(merge(&dirs[..1], &out).is_err());
}

#[test]
fn merge_refuses_mixed_configs_and_conflicts() {
    let a = tmp("merge-a");
    let b = tmp("merge-b");
    run_experiment(&small(), &a, &fake, &NoProgress, opts()).expect("run");
    let other = ExperimentConfig {
        master_seed: 7,
        ..small()
    };
    run_experiment(&other, &b, &fake, &NoProgress, opts()).expect("run");
    let err = merge(&[a.clone(), b.clone()], &tmp("merge-out1")).expect_err("mixed");
    assert!(err.to_string().contains("master_seed"), "{err}");

    // same config, one record tampered with: a conflict
    let c = tmp("merge-c");
    run_experiment(&small(), &c, &fake, &NoProgress, opts()).expect("run");
    let mut ls = lines(&c);
    let mut rec: RunRecord = serde_json::from_str(&ls[0]).expect("parse");
    rec.outcome.final_fitness += 1.0;
    ls[0] = serde_json::to_string(&rec).expect("encode");
    std::fs::write(c.join("records.jsonl"), ls.join("\n") + "\n").expect("write");
    let err = merge(&[a, c], &tmp("merge-out2")).expect_err("conflict");
    assert!(matches!(err, Error::MergeConflict { .. }), "{err}");
}

#[test]
fn executor_failure_stops_and_keeps_finished_runs() {
    let cfg = small();
    let dir = tmp("failing");
    let count = AtomicUsize::new(0);
    let failing = |spec: &RunSpec<'_>| {
        if count.fetch_add(1, Ordering::SeqCst) >= 7 {
            Err("solver exploded".to_string())
        } else {
            fake(spec)
        }
    };
    let err = run_experiment(
        &cfg,
        &dir,
        &failing,
        &NoProgress,
        RunOptions {
            threads: Some(1),
            ..opts()
        },
    )
    .expect_err("fails");
    assert!(err.to_string().contains("solver exploded"), "{err}");
    assert_eq!(lines(&dir).len(), 7);
    let s = run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("resume");
    assert_eq!(s.already_done, 7);
}

#[test]
fn progress_sees_every_run() {
    struct Count(AtomicUsize, AtomicUsize);
    impl Progress for Count {
        fn start(&self, total: usize, _done: usize) {
            self.0.store(total, Ordering::SeqCst);
        }
        fn advance(&self, done: usize, total: usize, label: &str) {
            assert!(done <= total && !label.is_empty());
            self.1.fetch_add(1, Ordering::SeqCst);
        }
    }
    let p = Count(AtomicUsize::new(0), AtomicUsize::new(0));
    let cfg = small();
    run_experiment(&cfg, &tmp("progress"), &fake, &p, opts()).expect("run");
    let total = cfg.cells().len() * cfg.runs;
    assert_eq!(p.0.load(Ordering::SeqCst), total);
    assert_eq!(p.1.load(Ordering::SeqCst), total);
}

#[test]
fn unwritable_output_is_a_clear_error() {
    let base = tmp("unwritable");
    std::fs::create_dir_all(&base).expect("mkdir");
    let file = base.join("a-file");
    std::fs::write(&file, "x").expect("write");
    let err = run_experiment(&small(), &file.join("sub"), &fake, &NoProgress, opts())
        .expect_err("cannot create");
    assert!(matches!(err, Error::Io { .. }), "{err}");
    assert!(err.to_string().contains("cannot create folder"), "{err}");
}

#[test]
fn invalid_config_and_shard_are_refused() {
    let bad = ExperimentConfig { runs: 0, ..small() };
    assert!(matches!(
        run_experiment(&bad, &tmp("bad"), &fake, &NoProgress, opts()),
        Err(Error::InvalidConfig(_))
    ));
    assert!(Shard::parse("3/3").is_err());
    assert!(Shard::parse("x").is_err());
    assert!(Shard::parse("0/0").is_err());
    assert_eq!(
        Shard::parse("2/5").expect("ok"),
        Shard::new(2, 5).expect("ok")
    );
}

#[test]
fn non_finite_outcomes_survive_the_round_trip() {
    let cfg = small();
    let dir = tmp("nonfinite");
    let inf = |spec: &RunSpec<'_>| {
        let mut o = fake(spec)?;
        if spec.run == 0 {
            o.final_fitness = f64::INFINITY;
            o.curve = Some(vec![f64::NAN, f64::INFINITY]);
        }
        Ok(o)
    };
    run_experiment(&cfg, &dir, &inf, &NoProgress, opts()).expect("run");
    let l = load(&dir).expect("load");
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let r0: Vec<&RunRecord> = l.records.iter().filter(|r| r.run == 0).collect();
    assert!(!r0.is_empty());
    assert!(r0.iter().all(|r| r.outcome.final_fitness == f64::INFINITY));
    assert!(r0
        .iter()
        .all(|r| r.outcome.curve.as_ref().is_some_and(|c| c[0].is_nan())));
}

#[test]
fn curves_are_thinned_and_only_kept_where_plotted() {
    let cfg = ExperimentConfig {
        experiments: vec![ExperimentKind::SweepW, ExperimentKind::Mutation],
        sweep_w_c: vec![2.0],
        sweep_w_values: vec![0.6, 1.2],
        runs: 2,
        iterations: 40,
        curve_points: 10,
        ..small()
    };
    assert_eq!(cfg.curve_stride(), 4);
    let dir = tmp("curves");
    run_experiment(&cfg, &dir, &fake, &NoProgress, opts()).expect("run");
    let recs = sorted_records(&dir);
    let (with, without): (Vec<&RunRecord>, Vec<&RunRecord>) =
        recs.iter().partition(|r| r.cell.algorithm != "pso");
    assert!(!with.is_empty() && !without.is_empty());
    for r in without {
        assert!(r.outcome.curve.is_none(), "sweep cells record no curve");
    }
    for r in with {
        let c = r.outcome.curve.as_ref().expect("curve");
        assert_eq!(c.len(), 10);
        assert_eq!(r.outcome.curve_stride, 4);
        // value i is iteration 4i of the executor's curve
        assert_eq!(c[3], r.outcome.final_fitness + 10.0 / 13.0);
    }
}
