//! Tables (Markdown and CSV) and plots, built only from an experiment folder's records.
//!
//! Layout follows the paper: robots × parameter values with the rows *Average (Std)*,
//! *Minimum*, *Iteration* (Tables 7–9, 11–13), success rates where the paper's Tables 10 and 14
//! have a figure our copy does not define, Minimum/Average/Std/Iteration for Tables 15 and 17,
//! a documented ranking for Table 16 and the identified joints for Table 18. *Iteration* is the
//! mean iteration of the last improvement of the global best.

mod cell_stats;
mod cells;
mod figures;
mod format;
mod index;
mod tables;

pub use cell_stats::{cell_stats, counted_fitness, CellStats};
pub use format::fmt_num;
pub use tables::{rank_variants, RobotRanking};

use std::path::{Path, PathBuf};

use crate::config::{ExperimentKind, MUTATION_PAIRS};
use crate::error::{Error, Result};
use crate::paper::paper_tables;
use crate::runner::load;

use cells::cells_csv;
use figures::draw_plots;
use index::Index;
use tables::*;

/// The paper's value for runs that "escape stagnation yet fail to reach the global minimum".
pub const PAPER_ESCAPED_VALUE: f64 = 5.5;

/// How to report.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// The paper's averaging rule: a failed run the executor flagged `escaped_but_failed` counts
    /// with this fitness ([`PAPER_ESCAPED_VALUE`] in the paper). `None` (default): off.
    pub escaped_value: Option<f64>,
    /// Draw SVG plots.
    pub svg: bool,
    /// Draw PNG plots.
    pub png: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            escaped_value: None,
            svg: true,
            png: true,
        }
    }
}

/// The files a report wrote.
#[derive(Clone, Debug, Default)]
pub struct ReportPaths {
    /// `tables.md`: every table.
    pub markdown: PathBuf,
    /// The CSV files (one per table, plus `cells.csv` with every statistic of every cell).
    pub csv: Vec<PathBuf>,
    /// The plot files (SVG and/or PNG).
    pub plots: Vec<PathBuf>,
    /// Problems met while reading the records.
    pub warnings: Vec<String>,
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io("cannot write", path, e))
}

/// Writes `tables.md`, the CSV files and the plots (in `plots/`) into `dir`, from its records.
pub fn report(dir: &Path, opts: &ReportOptions) -> Result<ReportPaths> {
    let loaded = load(dir)?;
    let ix = Index::new(&loaded, opts);
    let cfg = ix.config;
    let mut tables = Vec::new();
    for kind in &cfg.experiments {
        match kind {
            ExperimentKind::SweepC | ExperimentKind::SweepW => {
                tables.extend(sweep_tables(&ix, *kind));
                tables.push(success_table(&ix, *kind));
            }
            ExperimentKind::Adaptive => {
                let algs: Vec<String> = (1..=13).map(|i| format!("pso{i}")).collect();
                let algs: Vec<&str> = algs.iter().map(String::as_str).collect();
                tables.push(algorithm_table(
                    &ix,
                    *kind,
                    &algs,
                    &format!(
                        "Table 15 — PSO1–PSO13, w from {} to {}",
                        cfg.adaptive_w_start, cfg.adaptive_w_end
                    ),
                    "adaptive",
                ));
                tables.push(ranking_table(&ix));
            }
            ExperimentKind::Mutation => {
                let algs: Vec<&str> = MUTATION_PAIRS.iter().flat_map(|(a, b)| [*a, *b]).collect();
                tables.push(algorithm_table(
                    &ix,
                    *kind,
                    &algs,
                    "Table 17 — mutation against its base algorithm",
                    "mutation",
                ));
                tables.push(comparison_table(&ix));
            }
            ExperimentKind::Identify => tables.push(identify_table(&ix)),
        }
    }
    if let Some(t) = paper_comparison(&ix, &paper_tables()?) {
        tables.push(t);
    }
    let mut paths = ReportPaths {
        warnings: loaded.warnings.clone(),
        ..Default::default()
    };
    let present = loaded.records.len();
    let total = loaded.manifest.total_runs;
    let mut md = format!(
        "# Experiment report\n\n\
         Configuration fingerprint `{}`; {} robots; {} runs per cell; T = {}; swarm {}; \
         master seed {}; targets: {}.\n\n\
         Runs present: {present} of {total}{}.\n\n\
         Fitness statistics use the final best fitness of each run{}. *Iteration* is the mean \
         iteration of the last improvement of the global best. `[n=k]` marks a cell with fewer \
         runs than configured.\n\n",
        loaded.manifest.fingerprint,
        cfg.robots.len(),
        cfg.runs,
        cfg.iterations,
        cfg.swarm,
        cfg.master_seed,
        if cfg.random_targets {
            "a fresh reachable target per run (identify: ideal)"
        } else {
            "ideal (FK of the ideal joints)"
        },
        if present < total { " — incomplete" } else { "" },
        match opts.escaped_value {
            Some(v) => format!(
                "; the paper's rule is ON: failed runs flagged as having escaped stagnation count as {v}"
            ),
            None => String::new(),
        },
    );
    for t in &tables {
        md.push_str(&t.markdown);
        let p = dir.join(format!("{}.csv", t.name));
        write(&p, &t.csv)?;
        paths.csv.push(p);
    }
    let p = dir.join("cells.csv");
    write(&p, &cells_csv(&ix))?;
    paths.csv.push(p);
    paths.markdown = dir.join("tables.md");
    write(&paths.markdown, &md)?;
    paths.plots = draw_plots(&ix, &dir.join("plots"), opts)?;
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::format::*;
    use super::*;

    #[test]
    fn numbers_format_like_the_paper() {
        assert_eq!(fmt_num(1.19993), "1.1999");
        assert_eq!(fmt_num(74.8), "74.8");
        assert_eq!(fmt_num(3000.0), "3000");
        assert_eq!(fmt_num(6.1e-9), "6.10e-9");
        assert_eq!(fmt_num(0.015589), "0.015589");
        assert_eq!(fmt_num(f64::INFINITY), "inf");
        assert_eq!(fmt_num(0.0), "0");
    }

    #[test]
    fn ranking_rule_by_hand() {
        // A: 1, 2   B: 3, 4   C: 2, 5  → pooled ranks A 1, 2.5; B 4, 5; C 2.5, 6
        // mean ranks A 1.75, B 4.5, C 4.25 → places A 1, C 2, B 3
        let r = rank_variants(&[vec![1.0, 2.0], vec![3.0, 4.0], vec![2.0, 5.0]]);
        assert_eq!(r.mean_rank, vec![1.75, 4.5, 4.25]);
        assert_eq!(r.place, vec![1.0, 3.0, 2.0]);
        // ties: equal samples share the place
        let r = rank_variants(&[vec![1.0], vec![1.0], vec![0.5], vec![]]);
        assert_eq!(r.place[..3], [2.5, 2.5, 1.0]);
        assert!(r.place[3].is_nan());
    }

    #[test]
    fn csv_fields_are_quoted() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("x\"y"), "\"x\"\"y\"");
        assert_eq!(csv_field("plain"), "plain");
    }
}
