//! Tables, CSV and plots from records of a fake deterministic executor.

use std::path::{Path, PathBuf};

use swarmik::seed::mix as splitmix64;
use swarmik_experiments::report::{cell_stats, counted_fitness};
use swarmik_experiments::stats;
use swarmik_experiments::{
    load, report, run_experiment, ExperimentConfig, NoProgress, ReportOptions, RunOptions,
    RunOutcome, RunSpec,
};

fn fake(spec: &RunSpec<'_>) -> Result<RunOutcome, String> {
    let h = splitmix64(spec.seed);
    let success = !h.is_multiple_of(3);
    let fitness = if success {
        1e-9 * (1.0 + (h >> 40) as f64 / (1u64 << 24) as f64)
    } else {
        2.0 * ((h >> 8) % 3 + 1) as f64
    };
    let dof = if spec.cell.robot == "scara4" { 4 } else { 3 };
    Ok(RunOutcome {
        final_fitness: fitness,
        success,
        position_error: vec![fitness],
        orientation_error: vec![0.0],
        iterations: spec.iterations,
        last_improvement: (h >> 16) as usize % spec.iterations,
        goal_iteration: None,
        evaluations: 1,
        time_us: 5,
        stop: swarmik::StopReason::MaxIterations,
        joints: (0..dof).map(|j| 0.2 * j as f64 + fitness).collect(),
        prismatic: (0..dof).map(|j| dof == 4 && j == 0).collect(),
        target_joints: Some((0..dof).map(|j| 0.2 * j as f64).collect()),
        escaped_but_failed: !success && h.is_multiple_of(2),
        curve_stride: 1,
        curve: spec.record_curve.then(|| {
            (0..spec.iterations)
                .map(|t| fitness + (h % 7 + 1) as f64 / (1.0 + t as f64))
                .collect()
        }),
    })
}

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("experiments")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn paper_small() -> ExperimentConfig {
    ExperimentConfig {
        robots: vec!["articulated3".into(), "scara4".into()],
        runs: 6,
        iterations: 60,
        swarm: 4,
        ..Default::default()
    }
}

#[test]
fn report_writes_tables_csv_and_plots() {
    let cfg = paper_small();
    let d = dir("report-all");
    run_experiment(&cfg, &d, &fake, &NoProgress, RunOptions::default()).expect("run");
    let paths = report(&d, &ReportOptions::default()).expect("report");
    let md = std::fs::read_to_string(&paths.markdown).expect("tables.md");
    for t in [7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18] {
        assert!(md.contains(&format!("Table {t} ")), "Table {t} missing");
    }
    assert!(md.contains("not in our copy"));
    // Table 7's layout: header with the nine values of c, three rows per robot
    let t7: Vec<&str> = md
        .split("### Table 7 ")
        .nth(1)
        .expect("table 7")
        .split("\n###")
        .next()
        .unwrap_or_default()
        .lines()
        .filter(|l| l.starts_with('|'))
        .collect();
    assert_eq!(t7.len(), 2 + 3 * cfg.robots.len());
    assert_eq!(t7[0].matches("c = ").count(), 9);
    assert!(t7[2].starts_with("| articulated3 | Average (Std) |"));
    assert!(t7[3].starts_with("|  | Minimum |"));
    assert!(t7[4].starts_with("|  | Iteration |"));
    assert_eq!(t7[2].matches('|').count(), 12);
    // Table 16 lists all thirteen variants
    let t16 = md.split("### Table 16").nth(1).expect("table 16");
    let t16 = t16.split("\n###").next().unwrap_or_default();
    for i in 1..=13 {
        assert!(t16.contains(&format!("| PSO{i} |")), "PSO{i}");
    }
    // Table 18 gives the prismatic SCARA joint in mm and the others in degrees
    let t18 = md.split("### Table 18").nth(1).expect("table 18");
    assert!(t18.contains(" mm"));
    assert!(t18.contains("11.459°")); // 0.2 rad
                                      // the side-by-side with the paper's numbers: ours / paper
    let side = md
        .split("## Side by side with the paper")
        .nth(1)
        .expect("side by side");
    assert!(side.contains("reconstructions"));
    assert!(
        side.contains("/ 1.1999 |"),
        "Table 7, 3-DOF, c = 1.5 average"
    );
    assert!(side.contains("### Table 17 (paper)"));
    // CSV files: one per table plus cells.csv, each with a header and data
    assert!(paths.csv.len() >= 12);
    for p in &paths.csv {
        let text = std::fs::read_to_string(p).expect("csv");
        assert!(text.lines().count() >= 2, "{}", p.display());
    }
    // plots: SVG and PNG, non-empty, PNG with its magic number
    assert!(!paths.plots.is_empty());
    assert!(paths
        .plots
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "png")));
    assert!(paths
        .plots
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "svg")));
    for p in &paths.plots {
        let bytes = std::fs::read(p).expect("plot");
        assert!(bytes.len() > 500, "{}", p.display());
        if p.extension().is_some_and(|e| e == "png") {
            assert_eq!(&bytes[1..4], b"PNG");
        } else {
            assert!(String::from_utf8_lossy(&bytes).contains("<svg"));
        }
    }
    for kind in [
        "convergence_mutation",
        "box_adaptive",
        "heatmap_sweep-c_success",
    ] {
        assert!(
            paths
                .plots
                .iter()
                .any(|p| p.to_string_lossy().contains(kind)),
            "{kind}"
        );
    }
}

#[test]
fn cell_statistics_match_the_records() {
    let cfg = ExperimentConfig {
        experiments: vec![swarmik_experiments::ExperimentKind::Mutation],
        ..paper_small()
    };
    let d = dir("report-stats");
    run_experiment(&cfg, &d, &fake, &NoProgress, RunOptions::default()).expect("run");
    let loaded = load(&d).expect("load");
    let cell = &cfg.cells()[0];
    let runs: Vec<_> = loaded
        .records
        .iter()
        .filter(|r| r.cell_key == cell.key())
        .collect();
    assert_eq!(runs.len(), cfg.runs);
    let f: Vec<f64> = runs.iter().map(|r| r.outcome.final_fitness).collect();
    let off = ReportOptions::default();
    let s = cell_stats(&runs, &off);
    assert_eq!(s.n, cfg.runs);
    assert_eq!(s.mean, f.iter().sum::<f64>() / f.len() as f64);
    assert_eq!(s.min, f.iter().copied().fold(f64::INFINITY, f64::min));
    assert_eq!(
        s.successes,
        runs.iter().filter(|r| r.outcome.success).count()
    );
    assert_eq!(s.success_ci, stats::wilson(s.successes, s.n, stats::Z95));

    // the paper's 5.5 rule replaces exactly the flagged failed runs
    let on = ReportOptions {
        escaped_value: Some(5.5),
        ..Default::default()
    };
    let flagged = runs
        .iter()
        .filter(|r| r.outcome.escaped_but_failed && !r.outcome.success)
        .count();
    let counted: Vec<f64> = runs.iter().map(|r| counted_fitness(r, &on)).collect();
    assert_eq!(counted.iter().filter(|&&v| v == 5.5).count(), flagged);
    let s_on = cell_stats(&runs, &on);
    assert_eq!(
        s_on.mean,
        counted.iter().sum::<f64>() / counted.len() as f64
    );

    // the report says the rule is on
    let paths = report(
        &d,
        &ReportOptions {
            svg: false,
            png: false,
            ..on
        },
    )
    .expect("report");
    let md = std::fs::read_to_string(paths.markdown).expect("read");
    assert!(md.contains("rule is ON"));
    assert!(paths.plots.is_empty());
}

#[test]
fn report_of_an_incomplete_folder_says_so() {
    let cfg = ExperimentConfig {
        experiments: vec![swarmik_experiments::ExperimentKind::Adaptive],
        ..paper_small()
    };
    let d = dir("report-partial");
    run_experiment(
        &cfg,
        &d,
        &fake,
        &NoProgress,
        RunOptions {
            max_new_runs: Some(20),
            ..Default::default()
        },
    )
    .expect("run");
    let paths = report(
        &d,
        &ReportOptions {
            png: false,
            ..Default::default()
        },
    )
    .expect("report");
    let md = std::fs::read_to_string(paths.markdown).expect("read");
    assert!(md.contains("incomplete"));
    assert!(md.contains("[n="));
}

#[test]
fn report_of_a_missing_folder_is_an_error() {
    assert!(report(&dir("report-none"), &ReportOptions::default()).is_err());
}
