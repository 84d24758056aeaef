//! The whole `paper` experiment with a fake, instant executor: shows the folder layout and
//! measures the size of the records and the time of the report.
//!
//! ```bash
//! cargo run -p swarmik-experiments --example fake_paper -- results/fake-paper
//! ```

use std::time::Instant;

use swarmik::seed::mix as splitmix64;
use swarmik_experiments::{
    report, run_experiment, ExperimentConfig, NoProgress, ReportOptions, RunOptions, RunOutcome,
    RunSpec,
};

fn fake(spec: &RunSpec<'_>) -> Result<RunOutcome, String> {
    let h = splitmix64(spec.seed);
    let success = !h.is_multiple_of(3);
    let fitness = if success {
        5e-9
    } else {
        2.0 * ((h >> 8) % 3 + 1) as f64
    };
    Ok(RunOutcome {
        final_fitness: fitness,
        success,
        iterations: spec.iterations,
        last_improvement: (h >> 16) as usize % spec.iterations,
        joints: vec![0.1; 6],
        curve: spec.record_curve.then(|| {
            (0..spec.iterations)
                .map(|t| fitness + 10.0 / (1.0 + t as f64))
                .collect()
        }),
        ..Default::default()
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "results/fake-paper".to_string());
    let dir = std::path::Path::new(&dir);
    let config = ExperimentConfig::default();
    let t = Instant::now();
    let s = run_experiment(&config, dir, &fake, &NoProgress, RunOptions::default())?;
    println!(
        "runs: {} executed, {} already done, in {:.1} s",
        s.executed,
        s.already_done,
        t.elapsed().as_secs_f64()
    );
    let size = std::fs::metadata(dir.join("records.jsonl"))?.len();
    println!("records.jsonl: {:.1} MB", size as f64 / 1e6);
    let t = Instant::now();
    let paths = report(dir, &ReportOptions::default())?;
    println!(
        "report: {} CSV files, {} plots, {} in {:.1} s",
        paths.csv.len(),
        paths.plots.len(),
        paths.markdown.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
