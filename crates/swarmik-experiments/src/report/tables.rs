//! The tables of the report, each built as Markdown and CSV: Tables 7–18 in the paper's
//! layout, the ranking, the comparisons and the side by side with the paper.

use std::fmt::Write as _;

use crate::config::{display_algorithm, Cell, ExperimentConfig, ExperimentKind, MUTATION_PAIRS};
use crate::paper::{Column as PaperColumn, PaperTable};
use crate::record::RunRecord;
use crate::stats::{self, mann_whitney};

use super::cell_stats::*;
use super::format::*;
use super::index::Index;
use super::*;

/// A table both as Markdown and as CSV.
pub(super) struct Table {
    pub(super) name: String,
    pub(super) markdown: String,
    pub(super) csv: String,
}

pub(super) const DASH: &str = "–";

pub(super) fn n_note(s: &CellStats, runs: usize) -> String {
    if s.n < runs {
        format!(" [n={}]", s.n)
    } else {
        String::new()
    }
}

/// Tables 7–9 / 11–13: for each fixed value a robots × swept-values table.
pub(super) fn sweep_tables(ix: &Index<'_>, kind: ExperimentKind) -> Vec<Table> {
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
pub(super) fn success_table(ix: &Index<'_>, kind: ExperimentKind) -> Table {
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
pub(super) fn algorithm_table(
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

pub(super) fn ranking_table(ix: &Index<'_>) -> Table {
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
pub(super) fn comparison_table(ix: &Index<'_>) -> Table {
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

pub(super) fn joint_text(v: f64, prismatic: bool) -> String {
    if prismatic {
        format!("{v:.3} mm")
    } else {
        format!("{:.3}°", v.to_degrees())
    }
}

pub(super) fn best_run<'a>(runs: &[&'a RunRecord], opts: &ReportOptions) -> Option<&'a RunRecord> {
    runs.iter().copied().min_by(|a, b| {
        let fa = counted_fitness(a, opts);
        let fb = counted_fitness(b, opts);
        let key = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
        key(fa).total_cmp(&key(fb)).then(a.run.cmp(&b.run))
    })
}

/// Table 18: the joints of the best run (smallest final fitness) of MuPSO and of SPSO.
pub(super) fn identify_table(ix: &Index<'_>) -> Table {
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
pub(super) const PROTOCOL_NOTE: &str =
    "Our copy of the paper has no equations, so several parts of the \
protocol are reconstructions (spec, marked OURS): the fitness `e_p + λ·e_R`, the swarm size, \
the joint-limit handling (hard box by default; the paper's out-of-range penalty is inferred), \
the MLDIW knots, the exponents of Eqs. 15–17, the mutation rule, which MLDIW/NLDIW and which \
`w` range Table 17 uses, and the dual arm's ideal joints. Success is judged by separate \
tolerances, and *Iteration* is read as the iteration of the last improvement of the global \
best. Compare orders of magnitude and trends, not digits.";

pub(super) fn paper_column_cell(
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
pub(super) fn paper_comparison(ix: &Index<'_>, tables: &[PaperTable]) -> Option<Table> {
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

/// Statistics of one table row of a w × c sweep: the cells at fixed value `fv` (w for
/// sweep-c, c for sweep-w) and each swept value, `None` where no cell was run.
pub(super) fn sweep_row_stats(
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
