//! Statistics of a cell's runs, as every table counts them.

use crate::record::RunRecord;
use crate::stats::{self, wilson, Quartiles, Z95};

use super::ReportOptions;

/// Statistics of one cell's runs.
#[derive(Clone, Debug)]
pub struct CellStats {
    /// Runs present.
    pub n: usize,
    /// Mean final fitness (after the optional escaped-run rule).
    pub mean: f64,
    /// Sample standard deviation of the final fitness.
    pub std: f64,
    /// Smallest final fitness.
    pub min: f64,
    /// Largest final fitness.
    pub max: f64,
    /// Quartiles of the final fitness.
    pub quartiles: Quartiles,
    /// Mean iteration of the last improvement of the global best.
    pub iteration: f64,
    /// Runs that met both tolerances.
    pub successes: usize,
    /// 95 % Wilson interval of the success rate.
    pub success_ci: (f64, f64),
    /// Mean iteration at which the tolerances were met, over the successful runs.
    pub goal_iteration: Option<f64>,
    /// Mean fitness evaluations.
    pub evaluations: f64,
    /// Mean wall time (ms).
    pub time_ms: f64,
}

impl CellStats {
    /// Success rate `successes / n`.
    pub fn success_rate(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.successes as f64 / self.n as f64
        }
    }
}

/// The fitness of a run as the tables count it.
pub fn counted_fitness(rec: &RunRecord, opts: &ReportOptions) -> f64 {
    match opts.escaped_value {
        Some(v) if rec.outcome.escaped_but_failed && !rec.outcome.success => v,
        _ => rec.outcome.final_fitness,
    }
}

/// Statistics of a cell's runs.
pub fn cell_stats(runs: &[&RunRecord], opts: &ReportOptions) -> CellStats {
    let f: Vec<f64> = runs.iter().map(|r| counted_fitness(r, opts)).collect();
    let it: Vec<f64> = runs
        .iter()
        .map(|r| r.outcome.last_improvement as f64)
        .collect();
    let successes = runs.iter().filter(|r| r.outcome.success).count();
    let goals: Vec<f64> = runs
        .iter()
        .filter_map(|r| r.outcome.goal_iteration.map(|g| g as f64))
        .collect();
    let ev: Vec<f64> = runs.iter().map(|r| r.outcome.evaluations as f64).collect();
    let tm: Vec<f64> = runs
        .iter()
        .map(|r| r.outcome.time_us as f64 / 1000.0)
        .collect();
    let sorted_min = f
        .iter()
        .copied()
        .map(|x| if x.is_nan() { f64::INFINITY } else { x })
        .fold(f64::INFINITY, f64::min);
    CellStats {
        n: runs.len(),
        mean: stats::mean(&f),
        std: stats::std_dev(&f),
        min: if f.is_empty() { f64::NAN } else { sorted_min },
        max: stats::quantile(&f, 1.0),
        quartiles: Quartiles::of(&f),
        iteration: stats::mean(&it),
        successes,
        success_ci: wilson(successes, runs.len(), Z95),
        goal_iteration: (!goals.is_empty()).then(|| stats::mean(&goals)),
        evaluations: stats::mean(&ev),
        time_ms: stats::mean(&tm),
    }
}
