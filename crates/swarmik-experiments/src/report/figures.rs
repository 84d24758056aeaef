//! The report's plots (convergence curves, box plots, heat maps), drawn with `crate::plots`.

use std::path::{Path, PathBuf};

use crate::config::{display_algorithm, Cell, ExperimentKind, MUTATION_PAIRS};
use crate::error::{Error, Result};
use crate::plots;

use super::cell_stats::*;
use super::index::Index;
use super::ReportOptions;

/// Curves of a cell's runs (those that recorded one), with their stride.
pub(super) fn curves(ix: &Index<'_>, cell: &Cell) -> (usize, Vec<Vec<f64>>) {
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

pub(super) fn draw_plots(ix: &Index<'_>, dir: &Path, opts: &ReportOptions) -> Result<Vec<PathBuf>> {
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
