//! Tables (Markdown and CSV) and plots, built only from an experiment folder's records.
//!
//! Layout follows the paper: robots × parameter values with the rows *Average (Std)*,
//! *Minimum*, *Iteration* (Tables 7–9, 11–13), success rates where the paper's Tables 10 and 14
//! have a figure our copy does not define, Minimum/Average/Std/Iteration for Tables 15 and 17,
//! a documented ranking for Table 16 and the identified joints for Table 18. *Iteration* is the
//! mean iteration of the last improvement of the global best.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::config::{display_algorithm, Cell, ExperimentConfig, ExperimentKind, MUTATION_PAIRS};
use crate::error::{Error, Result};
use crate::paper::{paper_tables, Column as PaperColumn, PaperTable};
use crate::plots;
use crate::record::RunRecord;
use crate::runner::{load, Loaded};
use crate::stats::{self, mann_whitney, wilson, Quartiles, Z95};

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

/// A number for a Markdown table: 5 significant digits, scientific outside [1e-3, 1e5).
pub fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (4 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.2e}")
    }
}

/// A p-value: three decimals, scientific below 0.001.
fn fmt_p(p: f64) -> String {
    if p >= 1e-3 {
        format!("{p:.3}")
    } else {
        format!("{p:.2e}")
    }
}

/// A number for a CSV file: the shortest text that reads back to the same `f64`.
fn csv_num(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x}")
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_line(out: &mut String, fields: &[String]) {
    let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
    out.push_str(&line.join(","));
    out.push('\n');
}

fn md_row(out: &mut String, fields: &[String]) {
    let _ = writeln!(out, "| {} |", fields.join(" | "));
}

fn md_header(out: &mut String, fields: &[String]) {
    md_row(out, fields);
    md_row(out, &vec!["---".to_string(); fields.len()]);
}

/// The records of one folder, by cell key.
struct Index<'a> {
    config: &'a ExperimentConfig,
    by_cell: BTreeMap<&'a str, Vec<&'a RunRecord>>,
    opts: &'a ReportOptions,
}

impl<'a> Index<'a> {
    fn new(loaded: &'a Loaded, opts: &'a ReportOptions) -> Self {
        let mut by_cell: BTreeMap<&str, Vec<&RunRecord>> = BTreeMap::new();
        for r in &loaded.records {
            by_cell.entry(r.cell_key.as_str()).or_default().push(r);
        }
        Index {
            config: &loaded.manifest.config,
            by_cell,
            opts,
        }
    }

    fn runs(&self, cell: &Cell) -> &[&'a RunRecord] {
        self.by_cell
            .get(cell.key().as_str())
            .map(|v| v.as_slice())
            .unwrap_or(&[])
    }

    fn stats(&self, cell: &Cell) -> Option<CellStats> {
        let runs = self.runs(cell);
        (!runs.is_empty()).then(|| cell_stats(runs, self.opts))
    }

    fn fitness(&self, cell: &Cell) -> Vec<f64> {
        self.runs(cell)
            .iter()
            .map(|r| counted_fitness(r, self.opts))
            .collect()
    }

    fn find(&self, kind: ExperimentKind, robot: &str, f: impl Fn(&Cell) -> bool) -> Option<Cell> {
        self.config
            .cells_of(kind)
            .into_iter()
            .find(|c| c.robot == robot && f(c))
    }
}

/// A table both as Markdown and as CSV.
struct Table {
    name: String,
    markdown: String,
    csv: String,
}

const DASH: &str = "–";

fn n_note(s: &CellStats, runs: usize) -> String {
    if s.n < runs {
        format!(" [n={}]", s.n)
    } else {
        String::new()
    }
}

/// Tables 7–9 / 11–13: for each fixed value a robots × swept-values table.
fn sweep_tables(ix: &Index<'_>, kind: ExperimentKind) -> Vec<Table> {
    let cfg = ix.config;
    let (fixed, swept, fixed_name, swept_name, first_table, paper_fixed) = match kind {
        ExperimentKind::SweepC => (
            &cfg.sweep_c_w,
            &cfg.sweep_c_values,
            "w",
            "c",
            7,
            ExperimentConfig::default().sweep_c_w,
        ),
        _ => (
            &cfg.sweep_w_c,
            &cfg.sweep_w_values,
            "c",
            "w",
            11,
            ExperimentConfig::default().sweep_w_c,
        ),
    };
    let mut out = Vec::new();
    for (i, &fv) in fixed.iter().enumerate() {
        let number = (*fixed == paper_fixed).then_some(first_table + i);
        let mut md = String::new();
        let _ = writeln!(
            md,
            "### {}{} = {:?} (c1 = c2 = c), {} swept\n",
            number.map_or(String::new(), |n| format!("Table {n} — ")),
            fixed_name,
            fv,
            swept_name
        );
        let mut header = vec!["Robot".to_string(), String::new()];
        header.extend(swept.iter().map(|v| format!("{swept_name} = {v:?}")));
        md_header(&mut md, &header);
        let mut csv = String::new();
        let mut ch = vec!["robot".to_string(), "row".to_string()];
        ch.extend(swept.iter().map(|v| format!("{swept_name}={v:?}")));
        csv_line(&mut csv, &ch);
        for robot in &cfg.robots {
            let stats = sweep_row_stats(ix, kind, robot, fv, swept);
            type RowFn = fn(&CellStats, usize) -> String;
            let rows: [(&str, RowFn); 3] = [
                ("Average (Std)", |s, n| {
                    format!("{} ({}){}", fmt_num(s.mean), fmt_num(s.std), n_note(s, n))
                }),
                ("Minimum", |s, _| fmt_num(s.min)),
                ("Iteration", |s, _| fmt_num(s.iteration)),
            ];
            for (j, (name, f)) in rows.iter().enumerate() {
                let mut r = vec![
                    if j == 0 { robot.clone() } else { String::new() },
                    name.to_string(),
                ];
                r.extend(
                    stats
                        .iter()
                        .map(|s| s.as_ref().map_or(DASH.to_string(), |s| f(s, cfg.runs))),
                );
                md_row(&mut md, &r);
            }
            type CsvFn = fn(&CellStats) -> f64;
            let crow: [(&str, CsvFn); 5] = [
                ("average", |s| s.mean),
                ("std", |s| s.std),
                ("minimum", |s| s.min),
                ("iteration", |s| s.iteration),
                ("runs", |s| s.n as f64),
            ];
            for (name, f) in crow {
                let mut r = vec![robot.clone(), name.to_string()];
                r.extend(
                    stats
                        .iter()
                        .map(|s| s.as_ref().map_or(String::new(), |s| csv_num(f(s)))),
                );
                csv_line(&mut csv, &r);
            }
        }
        md.push('\n');
        out.push(Table {
            name: format!("{}_{fixed_name}{fv:?}", kind.name()),
            markdown: md,
            csv,
        });
    }
    out
}

/// Tables 10 / 14: success rate per cell, robots × fixed values as rows.
fn success_table(ix: &Index<'_>, kind: ExperimentKind) -> Table {
    let cfg = ix.config;
    let (fixed, swept, fixed_name, swept_name, number) = match kind {
        ExperimentKind::SweepC => (&cfg.sweep_c_w, &cfg.sweep_c_values, "w", "c", 10),
        _ => (&cfg.sweep_w_c, &cfg.sweep_w_values, "c", "w", 14),
    };
    let mut md = String::new();
    let _ = writeln!(
        md,
        "### Table {number} — success rate per cell (not the paper's quantity)\n\n\
         The paper's Table {number} holds a per-cell figure in [0, 1] whose definition is not in \
         our copy of the paper, so these are **not** the paper's quantity: each entry is our \
         success rate (fraction of runs meeting both tolerances for every end-effector) with its \
         95 % Wilson interval.\n"
    );
    let mut header = vec!["Robot".to_string(), fixed_name.to_string()];
    header.extend(swept.iter().map(|v| format!("{swept_name} = {v:?}")));
    md_header(&mut md, &header);
    let mut csv = String::new();
    let mut ch = vec![
        "robot".to_string(),
        fixed_name.to_string(),
        "quantity".to_string(),
    ];
    ch.extend(swept.iter().map(|v| format!("{swept_name}={v:?}")));
    csv_line(&mut csv, &ch);
    for robot in &cfg.robots {
        for (i, &fv) in fixed.iter().enumerate() {
            let stats = sweep_row_stats(ix, kind, robot, fv, swept);
            let mut r = vec![
                if i == 0 { robot.clone() } else { String::new() },
                format!("{fixed_name} = {fv:?}"),
            ];
            r.extend(stats.iter().map(|s| {
                s.as_ref().map_or(DASH.to_string(), |s| {
                    format!(
                        "{:.2} [{:.2}, {:.2}]",
                        s.success_rate(),
                        s.success_ci.0,
                        s.success_ci.1
                    )
                })
            }));
            md_row(&mut md, &r);
            type CsvFn = fn(&CellStats) -> f64;
            let rows: [(&str, CsvFn); 3] = [
                ("success_rate", |s| s.success_rate()),
                ("wilson_low", |s| s.success_ci.0),
                ("wilson_high", |s| s.success_ci.1),
            ];
            for (name, f) in rows {
                let mut r = vec![robot.clone(), csv_num(fv), name.to_string()];
                r.extend(
                    stats
                        .iter()
                        .map(|s| s.as_ref().map_or(String::new(), |s| csv_num(f(s)))),
                );
                csv_line(&mut csv, &r);
            }
        }
    }
    md.push('\n');
    Table {
        name: format!("{}_success", kind.name()),
        markdown: md,
        csv,
    }
}

/// Minimum / Average / Std / Iteration for a list of algorithms (Tables 15 and 17).
fn algorithm_table(
    ix: &Index<'_>,
    kind: ExperimentKind,
    algorithms: &[&str],
    title: &str,
    name: &str,
) -> Table {
    let cfg = ix.config;
    let mut md = format!("### {title}\n\n");
    let mut header = vec!["Robot".to_string(), String::new()];
    header.extend(algorithms.iter().map(|a| display_algorithm(a)));
    md_header(&mut md, &header);
    let mut csv = String::new();
    let mut ch = vec!["robot".to_string(), "row".to_string()];
    ch.extend(algorithms.iter().map(|a| a.to_string()));
    csv_line(&mut csv, &ch);
    for robot in &cfg.robots {
        let stats: Vec<Option<CellStats>> = algorithms
            .iter()
            .map(|a| {
                ix.find(kind, robot, |c| c.algorithm == *a)
                    .and_then(|c| ix.stats(&c))
            })
            .collect();
        type RowFn = fn(&CellStats) -> f64;
        let rows: [(&str, RowFn); 6] = [
            ("Minimum", |s| s.min),
            ("Average", |s| s.mean),
            ("Std", |s| s.std),
            ("Iteration", |s| s.iteration),
            ("Median", |s| s.quartiles.median),
            ("Success", |s| s.success_rate()),
        ];
        for (j, (row, f)) in rows.iter().enumerate() {
            let mut r = vec![
                if j == 0 { robot.clone() } else { String::new() },
                row.to_string(),
            ];
            r.extend(stats.iter().map(|s| {
                s.as_ref().map_or(DASH.to_string(), |s| {
                    if *row == "Success" {
                        format!("{}/{}", s.successes, s.n)
                    } else {
                        fmt_num(f(s))
                    }
                })
            }));
            md_row(&mut md, &r);
            let mut c = vec![robot.clone(), row.to_lowercase()];
            c.extend(
                stats
                    .iter()
                    .map(|s| s.as_ref().map_or(String::new(), |s| csv_num(f(s)))),
            );
            csv_line(&mut csv, &c);
        }
    }
    md.push_str("\n*Median* and *Success* rows are ours, not the paper's.\n\n");
    Table {
        name: name.to_string(),
        markdown: md,
        csv,
    }
}

/// One robot's ranking of the adaptive variants.
#[derive(Clone, Debug)]
pub struct RobotRanking {
    /// Mean rank of each variant's runs among all runs of all variants (pooled, ties averaged).
    pub mean_rank: Vec<f64>,
    /// Place of each variant by mean rank (1 = best, ties averaged).
    pub place: Vec<f64>,
}

/// The ranking rule of Table 16 (ours; the paper's rule is not in our copy): for each robot,
/// pool the final fitness of every run of every variant, rank the pooled values (smallest = 1,
/// ties averaged), take each variant's mean rank, and turn the mean ranks into places 1…k (ties
/// averaged). A variant's score is the sum of its places over the robots; smaller is better.
/// Variants without runs for a robot get no place there (`NaN`).
pub fn rank_variants(fitness: &[Vec<f64>]) -> RobotRanking {
    let pooled: Vec<f64> = fitness.iter().flatten().copied().collect();
    let r = stats::ranks(&pooled);
    let mut mean_rank = Vec::with_capacity(fitness.len());
    let mut at = 0;
    for f in fitness {
        let slice = &r[at..at + f.len()];
        at += f.len();
        mean_rank.push(if f.is_empty() {
            f64::NAN
        } else {
            stats::mean(slice)
        });
    }
    let present: Vec<usize> = (0..fitness.len())
        .filter(|&i| !mean_rank[i].is_nan())
        .collect();
    let places = stats::ranks(&present.iter().map(|&i| mean_rank[i]).collect::<Vec<_>>());
    let mut place = vec![f64::NAN; fitness.len()];
    for (k, &i) in present.iter().enumerate() {
        place[i] = places[k];
    }
    RobotRanking { mean_rank, place }
}

fn ranking_table(ix: &Index<'_>) -> Table {
    let cfg = ix.config;
    let variants: Vec<String> = (1..=13).map(|i| format!("pso{i}")).collect();
    let per_robot: Vec<RobotRanking> = cfg
        .robots
        .iter()
        .map(|robot| {
            let fit: Vec<Vec<f64>> = variants
                .iter()
                .map(|v| {
                    ix.find(ExperimentKind::Adaptive, robot, |c| &c.algorithm == v)
                        .map(|c| ix.fitness(&c))
                        .unwrap_or_default()
                })
                .collect();
            rank_variants(&fit)
        })
        .collect();
    let sums: Vec<f64> = (0..variants.len())
        .map(|i| {
            per_robot
                .iter()
                .map(|r| r.place[i])
                .filter(|p| !p.is_nan())
                .sum()
        })
        .collect();
    let mut order: Vec<usize> = (0..variants.len()).collect();
    order.sort_by(|&a, &b| sums[a].total_cmp(&sums[b]).then(a.cmp(&b)));
    let mut md = String::from(
        "### Table 16 — ranking of PSO1–PSO13\n\n\
         Ranking rule (ours; the paper's is not in our copy): per robot, all runs of the 13 \
         variants are pooled and ranked by final fitness (smallest = 1, ties averaged); each \
         variant's mean rank is turned into a place 1–13 (ties averaged); the places are summed \
         over the robots. Smaller is better. Mean ranks are in brackets.\n\n",
    );
    let mut header = vec!["Variant".to_string()];
    header.extend(cfg.robots.iter().cloned());
    header.push("Sum of places".into());
    md_header(&mut md, &header);
    let mut csv = String::new();
    let mut ch = vec!["variant".to_string()];
    for r in &cfg.robots {
        ch.push(format!("{r}_place"));
        ch.push(format!("{r}_mean_rank"));
    }
    ch.push("sum_of_places".into());
    csv_line(&mut csv, &ch);
    for &i in &order {
        let mut r = vec![display_algorithm(&variants[i])];
        let mut c = vec![variants[i].clone()];
        for pr in &per_robot {
            r.push(if pr.place[i].is_nan() {
                DASH.into()
            } else {
                format!("{} ({:.1})", fmt_num(pr.place[i]), pr.mean_rank[i])
            });
            c.push(csv_num(pr.place[i]));
            c.push(csv_num(pr.mean_rank[i]));
        }
        r.push(fmt_num(sums[i]));
        c.push(csv_num(sums[i]));
        md_row(&mut md, &r);
        csv_line(&mut csv, &c);
    }
    md.push('\n');
    Table {
        name: "adaptive_ranking".into(),
        markdown: md,
        csv,
    }
}

/// Table 17 companion: success rates, medians and a Mann–Whitney U test per pair.
fn comparison_table(ix: &Index<'_>) -> Table {
    let cfg = ix.config;
    let mut md = String::from(
        "### Table 17 companion — mutation against its base algorithm\n\n\
         Success with 95 % Wilson interval; medians of the final fitness; two-sided \
         Mann–Whitney U test of the final fitness (normal approximation, tie and continuity \
         corrections). U is the count of pairs where the mutated run is worse.\n\n",
    );
    md_header(
        &mut md,
        &[
            "Robot",
            "Pair",
            "Success (mutated)",
            "Success (base)",
            "Median (mutated)",
            "Median (base)",
            "U",
            "p",
        ]
        .map(String::from),
    );
    let mut csv = String::new();
    csv_line(
        &mut csv,
        &[
            "robot",
            "mutated",
            "base",
            "n_mutated",
            "n_base",
            "success_mutated",
            "success_base",
            "wilson_low_mutated",
            "wilson_high_mutated",
            "wilson_low_base",
            "wilson_high_base",
            "median_mutated",
            "median_base",
            "u",
            "z",
            "p",
        ]
        .map(String::from),
    );
    for robot in &cfg.robots {
        for (mu, base) in MUTATION_PAIRS {
            let cell = |a: &str| ix.find(ExperimentKind::Mutation, robot, |c| c.algorithm == a);
            let (Some(cm), Some(cb)) = (cell(mu), cell(base)) else {
                continue;
            };
            let (Some(sm), Some(sb)) = (ix.stats(&cm), ix.stats(&cb)) else {
                continue;
            };
            let t = mann_whitney(&ix.fitness(&cm), &ix.fitness(&cb));
            let succ = |s: &CellStats| {
                format!(
                    "{}/{} [{:.2}, {:.2}]",
                    s.successes, s.n, s.success_ci.0, s.success_ci.1
                )
            };
            md_row(
                &mut md,
                &[
                    robot.clone(),
                    format!("{} vs {}", display_algorithm(mu), display_algorithm(base)),
                    succ(&sm),
                    succ(&sb),
                    fmt_num(sm.quartiles.median),
                    fmt_num(sb.quartiles.median),
                    t.map_or(DASH.into(), |t| fmt_num(t.u1)),
                    t.map_or(DASH.into(), |t| fmt_p(t.p)),
                ],
            );
            csv_line(
                &mut csv,
                &[
                    robot.clone(),
                    mu.to_string(),
                    base.to_string(),
                    sm.n.to_string(),
                    sb.n.to_string(),
                    sm.successes.to_string(),
                    sb.successes.to_string(),
                    csv_num(sm.success_ci.0),
                    csv_num(sm.success_ci.1),
                    csv_num(sb.success_ci.0),
                    csv_num(sb.success_ci.1),
                    csv_num(sm.quartiles.median),
                    csv_num(sb.quartiles.median),
                    t.map_or(String::new(), |t| csv_num(t.u1)),
                    t.map_or(String::new(), |t| csv_num(t.z)),
                    t.map_or(String::new(), |t| csv_num(t.p)),
                ],
            );
        }
    }
    md.push('\n');
    Table {
        name: "mutation_tests".into(),
        markdown: md,
        csv,
    }
}

fn joint_text(v: f64, prismatic: bool) -> String {
    if prismatic {
        format!("{v:.3} mm")
    } else {
        format!("{:.3}°", v.to_degrees())
    }
}

fn best_run<'a>(runs: &[&'a RunRecord], opts: &ReportOptions) -> Option<&'a RunRecord> {
    runs.iter().copied().min_by(|a, b| {
        let fa = counted_fitness(a, opts);
        let fb = counted_fitness(b, opts);
        let key = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
        key(fa).total_cmp(&key(fb)).then(a.run.cmp(&b.run))
    })
}

/// Table 18: the joints of the best run (smallest final fitness) of MuPSO and of SPSO.
fn identify_table(ix: &Index<'_>) -> Table {
    let cfg = ix.config;
    let mut md = String::from(
        "### Table 18 — joints identified for the ideal targets, MuPSO (PSO)\n\n\
         Each entry is the joint of the best run (smallest final fitness) of MuPSO, with \
         SPSO's in brackets; revolute joints in degrees, prismatic joints in mm. \
         The *ideal* row is the joints the target was made from.\n\n",
    );
    let best: Vec<(String, Option<&RunRecord>, Option<&RunRecord>)> = cfg
        .robots
        .iter()
        .map(|robot| {
            let pick = |a: &str| {
                ix.find(ExperimentKind::Identify, robot, |c| c.algorithm == a)
                    .and_then(|c| best_run(ix.runs(&c), ix.opts))
            };
            (robot.clone(), pick("mupso"), pick("spso"))
        })
        .collect();
    let dof = best
        .iter()
        .flat_map(|(_, a, b)| [a, b])
        .flatten()
        .map(|r| r.outcome.joints.len())
        .max()
        .unwrap_or(0);
    let mut header = vec!["Robot".to_string(), String::new()];
    header.extend((1..=dof).map(|j| format!("Joint {j}")));
    header.push("Fitness".into());
    md_header(&mut md, &header);
    let mut csv = String::new();
    csv_line(
        &mut csv,
        &["robot", "row", "joint", "value", "unit"].map(String::from),
    );
    for (robot, mu, sp) in &best {
        let Some(any) = mu.or(*sp) else {
            continue;
        };
        let prismatic = |j: usize| any.outcome.prismatic.get(j).copied().unwrap_or(false);
        let unit = |j: usize| if prismatic(j) { "mm" } else { "rad" };
        let cell =
            |r: Option<&RunRecord>, j: usize| r.and_then(|r| r.outcome.joints.get(j).copied());
        if let Some(t) = &any.outcome.target_joints {
            let mut row = vec![robot.clone(), "ideal".into()];
            for j in 0..dof {
                row.push(
                    t.get(j)
                        .map_or("NA".into(), |v| joint_text(*v, prismatic(j))),
                );
                if let Some(v) = t.get(j) {
                    csv_line(
                        &mut csv,
                        &[
                            robot.clone(),
                            "ideal".into(),
                            (j + 1).to_string(),
                            csv_num(*v),
                            unit(j).into(),
                        ],
                    );
                }
            }
            row.push(String::new());
            md_row(&mut md, &row);
        }
        let mut row = vec![
            if any.outcome.target_joints.is_some() {
                String::new()
            } else {
                robot.clone()
            },
            "MuPSO (PSO)".into(),
        ];
        for j in 0..dof {
            let a = cell(*mu, j);
            let b = cell(*sp, j);
            row.push(match (a, b) {
                (None, None) => "NA".into(),
                _ => format!(
                    "{} ({})",
                    a.map_or("NA".into(), |v| joint_text(v, prismatic(j))),
                    b.map_or("NA".into(), |v| joint_text(v, prismatic(j)))
                ),
            });
        }
        row.push(format!(
            "{} ({})",
            mu.map_or(DASH.into(), |r| fmt_num(r.outcome.final_fitness)),
            sp.map_or(DASH.into(), |r| fmt_num(r.outcome.final_fitness))
        ));
        md_row(&mut md, &row);
        for (name, r) in [("mupso", mu), ("spso", sp)] {
            if let Some(r) = r {
                for (j, v) in r.outcome.joints.iter().enumerate() {
                    csv_line(
                        &mut csv,
                        &[
                            robot.clone(),
                            name.into(),
                            (j + 1).to_string(),
                            csv_num(*v),
                            unit(j).into(),
                        ],
                    );
                }
            }
        }
    }
    md.push('\n');
    Table {
        name: "identify_joints".into(),
        markdown: md,
        csv,
    }
}

/// What differs between the paper's protocol and ours (printed above the side-by-side tables).
const PROTOCOL_NOTE: &str = "Our copy of the paper has no equations, so several parts of the \
protocol are reconstructions (spec, marked OURS): the fitness `e_p + λ·e_R`, the swarm size, \
the joint-limit handling (hard box by default; the paper's out-of-range penalty is inferred), \
the MLDIW knots, the exponents of Eqs. 15–17, the mutation rule, which MLDIW/NLDIW and which \
`w` range Table 17 uses, and the dual arm's ideal joints. Success is judged by separate \
tolerances, and *Iteration* is read as the iteration of the last improvement of the global \
best. Compare orders of magnitude and trends, not digits.";

fn paper_column_cell(
    ix: &Index<'_>,
    t: &PaperTable,
    robot: &str,
    col: &PaperColumn,
) -> Option<Cell> {
    match (t.experiment, col) {
        (ExperimentKind::SweepC, PaperColumn::Value(c)) => {
            let w = *t.fixed.get("w")?;
            ix.find(t.experiment, robot, |cell| {
                cell.param("w") == Some(w) && cell.param("c1") == Some(*c)
            })
        }
        (ExperimentKind::SweepW, PaperColumn::Value(w)) => {
            let c = *t.fixed.get("c")?;
            ix.find(t.experiment, robot, |cell| {
                cell.param("w") == Some(*w) && cell.param("c1") == Some(c)
            })
        }
        (_, PaperColumn::Algorithm(a)) => ix.find(t.experiment, robot, |cell| &cell.algorithm == a),
        _ => None,
    }
}

/// Side by side with the paper's numbers: `ours / paper` for Average, Minimum and Iteration.
fn paper_comparison(ix: &Index<'_>, tables: &[PaperTable]) -> Option<Table> {
    let cfg = ix.config;
    let chosen: Vec<&PaperTable> = tables
        .iter()
        .filter(|t| cfg.experiments.contains(&t.experiment))
        .collect();
    if chosen.is_empty() {
        return None;
    }
    let mut md = format!(
        "## Side by side with the paper\n\nEach entry is `ours / paper`. {PROTOCOL_NOTE} \
         This run: {} runs per cell, T = {}, swarm {}, {} targets.\n\n",
        cfg.runs,
        cfg.iterations,
        cfg.swarm,
        if cfg.random_targets {
            "random"
        } else {
            "ideal"
        }
    );
    let mut csv = String::new();
    csv_line(
        &mut csv,
        &["table", "robot", "column", "quantity", "ours", "paper"].map(String::from),
    );
    for t in chosen {
        let col_name = |c: &PaperColumn| match c {
            PaperColumn::Value(v) => format!(
                "{} = {v:?}",
                if t.experiment == ExperimentKind::SweepC {
                    "c"
                } else {
                    "w"
                }
            ),
            PaperColumn::Algorithm(a) => display_algorithm(a),
        };
        let fixed: Vec<String> = t
            .fixed
            .iter()
            .map(|(k, v)| format!("{k} = {v:?}"))
            .collect();
        let _ = writeln!(
            md,
            "### Table {} (paper){}\n",
            t.table,
            if fixed.is_empty() {
                String::new()
            } else {
                format!(" — {}", fixed.join(", "))
            }
        );
        let mut header = vec!["Robot".to_string(), String::new()];
        header.extend(t.columns.iter().map(col_name));
        md_header(&mut md, &header);
        for robot in &cfg.robots {
            if !t.robots().any(|r| r == robot) {
                continue;
            }
            let stats: Vec<Option<CellStats>> = t
                .columns
                .iter()
                .map(|c| paper_column_cell(ix, t, robot, c).and_then(|cell| ix.stats(&cell)))
                .collect();
            type RowFn = fn(&CellStats) -> f64;
            let rows: [(&str, &str, RowFn); 4] = [
                ("Average", "average", |s| s.mean),
                ("Std", "std", |s| s.std),
                ("Minimum", "minimum", |s| s.min),
                ("Iteration", "iteration", |s| s.iteration),
            ];
            for (j, (label, key, f)) in rows.iter().enumerate() {
                let mut r = vec![
                    if j == 0 { robot.clone() } else { String::new() },
                    label.to_string(),
                ];
                for (c, s) in stats.iter().enumerate() {
                    let paper = t.value(robot, key, c);
                    let ours = s.as_ref().map(f);
                    r.push(format!(
                        "{} / {}",
                        ours.map_or(DASH.into(), fmt_num),
                        paper.map_or(DASH.into(), fmt_num)
                    ));
                    csv_line(
                        &mut csv,
                        &[
                            t.table.to_string(),
                            robot.clone(),
                            col_name(&t.columns[c]),
                            key.to_string(),
                            ours.map_or(String::new(), csv_num),
                            paper.map_or(String::new(), csv_num),
                        ],
                    );
                }
                md_row(&mut md, &r);
            }
        }
        md.push('\n');
    }
    Some(Table {
        name: "paper_comparison".into(),
        markdown: md,
        csv,
    })
}

/// `cells.csv`: every statistic of every cell.
fn cells_csv(ix: &Index<'_>) -> String {
    let mut csv = String::new();
    csv_line(
        &mut csv,
        &[
            "robot",
            "algorithm",
            "params",
            "target",
            "runs",
            "mean",
            "std",
            "min",
            "q1",
            "median",
            "q3",
            "max",
            "iteration",
            "successes",
            "success_rate",
            "wilson_low",
            "wilson_high",
            "goal_iteration",
            "evaluations",
            "time_ms",
        ]
        .map(String::from),
    );
    for cell in ix.config.cells() {
        let Some(s) = ix.stats(&cell) else {
            continue;
        };
        let params: Vec<String> = cell
            .params
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        csv_line(
            &mut csv,
            &[
                cell.robot.clone(),
                cell.algorithm.clone(),
                params.join(";"),
                format!("{:?}", cell.target).to_lowercase(),
                s.n.to_string(),
                csv_num(s.mean),
                csv_num(s.std),
                csv_num(s.min),
                csv_num(s.quartiles.q1),
                csv_num(s.quartiles.median),
                csv_num(s.quartiles.q3),
                csv_num(s.max),
                csv_num(s.iteration),
                s.successes.to_string(),
                csv_num(s.success_rate()),
                csv_num(s.success_ci.0),
                csv_num(s.success_ci.1),
                s.goal_iteration.map_or(String::new(), csv_num),
                csv_num(s.evaluations),
                csv_num(s.time_ms),
            ],
        );
    }
    csv
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io("cannot write", path, e))
}

/// Statistics of one table row of a w × c sweep: the cells at fixed value `fv` (w for
/// sweep-c, c for sweep-w) and each swept value, `None` where no cell was run.
fn sweep_row_stats(
    ix: &Index<'_>,
    kind: ExperimentKind,
    robot: &str,
    fv: f64,
    swept: &[f64],
) -> Vec<Option<CellStats>> {
    swept
        .iter()
        .map(|&sv| {
            let (w, c) = if kind == ExperimentKind::SweepC {
                (fv, sv)
            } else {
                (sv, fv)
            };
            ix.find(kind, robot, |cell| {
                cell.param("w") == Some(w) && cell.param("c1") == Some(c)
            })
            .and_then(|cell| ix.stats(&cell))
        })
        .collect()
}

/// Curves of a cell's runs (those that recorded one), with their stride.
fn curves(ix: &Index<'_>, cell: &Cell) -> (usize, Vec<Vec<f64>>) {
    let runs = ix.runs(cell);
    let stride = runs.first().map_or(1, |r| r.outcome.curve_stride.max(1));
    let curves = runs
        .iter()
        .filter(|r| r.outcome.curve_stride.max(1) == stride)
        .filter_map(|r| r.outcome.curve.clone())
        .filter(|c| !c.is_empty())
        .collect();
    (stride, curves)
}

fn draw_plots(ix: &Index<'_>, dir: &Path, opts: &ReportOptions) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    if !opts.svg && !opts.png {
        return Ok(out);
    }
    let formats = plots::Formats {
        svg: opts.svg,
        png: opts.png,
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io("cannot create folder", dir, e))?;
    let cfg = ix.config;
    for robot in &cfg.robots {
        let groups: Vec<(ExperimentKind, Vec<String>)> = vec![
            (
                ExperimentKind::Adaptive,
                (1..=13).map(|i| format!("pso{i}")).collect(),
            ),
            (
                ExperimentKind::Mutation,
                MUTATION_PAIRS
                    .iter()
                    .flat_map(|(a, b)| [a.to_string(), b.to_string()])
                    .collect(),
            ),
        ];
        for (kind, algs) in groups {
            if !cfg.experiments.contains(&kind) {
                continue;
            }
            let cells: Vec<(String, Cell)> = algs
                .iter()
                .filter_map(|a| {
                    ix.find(kind, robot, |c| &c.algorithm == a)
                        .map(|c| (display_algorithm(a), c))
                })
                .collect();
            let mut stride = 1;
            let series: Vec<(String, Vec<Vec<f64>>)> = cells
                .iter()
                .map(|(n, c)| {
                    let (s, cv) = curves(ix, c);
                    if !cv.is_empty() {
                        stride = s;
                    }
                    (n.clone(), cv)
                })
                .filter(|(_, c)| !c.is_empty())
                .collect();
            if !series.is_empty() {
                out.extend(plots::convergence(
                    &dir.join(format!("convergence_{}_{robot}", kind.name())),
                    &format!("{robot}: best fitness per iteration (median, IQR)"),
                    &series,
                    stride,
                    formats,
                )?);
            }
            let boxes: Vec<(String, Vec<f64>)> = cells
                .iter()
                .map(|(n, c)| (n.clone(), ix.fitness(c)))
                .filter(|(_, f)| !f.is_empty())
                .collect();
            if !boxes.is_empty() {
                out.extend(plots::boxplot(
                    &dir.join(format!("box_{}_{robot}", kind.name())),
                    &format!("{robot}: final fitness"),
                    &boxes,
                    formats,
                )?);
            }
        }
        for kind in [ExperimentKind::SweepC, ExperimentKind::SweepW] {
            if !cfg.experiments.contains(&kind) {
                continue;
            }
            let (ws, cs) = if kind == ExperimentKind::SweepC {
                (&cfg.sweep_c_w, &cfg.sweep_c_values)
            } else {
                (&cfg.sweep_w_values, &cfg.sweep_w_c)
            };
            let grid = |f: &dyn Fn(&CellStats) -> f64| -> Vec<Vec<Option<f64>>> {
                ws.iter()
                    .map(|&w| {
                        cs.iter()
                            .map(|&c| {
                                ix.find(kind, robot, |cell| {
                                    cell.param("w") == Some(w) && cell.param("c1") == Some(c)
                                })
                                .and_then(|cell| ix.stats(&cell))
                                .map(|s| f(&s))
                            })
                            .collect()
                    })
                    .collect()
            };
            let wl: Vec<String> = ws.iter().map(|w| format!("{w:?}")).collect();
            let cl: Vec<String> = cs.iter().map(|c| format!("{c:?}")).collect();
            let success = grid(&|s| s.success_rate());
            if success.iter().flatten().any(Option::is_some) {
                out.extend(plots::heatmap(
                    &dir.join(format!("heatmap_{}_success_{robot}", kind.name())),
                    &format!("{robot}: success rate"),
                    &cl,
                    &wl,
                    &success,
                    "c",
                    "w",
                    false,
                    formats,
                )?);
                let median = grid(&|s| s.quartiles.median);
                out.extend(plots::heatmap(
                    &dir.join(format!("heatmap_{}_median_{robot}", kind.name())),
                    &format!("{robot}: log10 median final fitness"),
                    &cl,
                    &wl,
                    &median,
                    "c",
                    "w",
                    true,
                    formats,
                )?);
            }
        }
    }
    Ok(out)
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
