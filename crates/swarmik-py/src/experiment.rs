//! `swarmik.run_experiment`: the paper's experiment runner (crate `swarmik-experiments`).

use crate::errors::{bad_config, SwarmikError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use swarmik_experiments::executor::SwarmExecutor;
use swarmik_experiments::{
    ExperimentConfig, ExperimentKind, NoProgress, ReportOptions, RunOptions,
};

fn err(e: impl std::fmt::Display) -> PyErr {
    SwarmikError::new_err(e.to_string())
}

/// Runs one of the paper's experiments (``"sweep-c"``, ``"sweep-w"``, ``"adaptive"``,
/// ``"mutation"``, ``"identify"`` or ``"paper"``) into the folder ``out`` (resumable: runs
/// already recorded there are skipped), then writes its tables, CSV files and plots, as
/// ``swarmik experiment NAME --out OUT`` does. Returns a dict: ``total``, ``already_done``,
/// ``executed``, ``remaining``, ``tables`` (path of tables.md), ``warnings``.
#[pyfunction]
#[pyo3(signature = (name, out, *, runs=None, iterations=None, robots=None, seed=None, threads=None, plots=true))]
#[allow(clippy::too_many_arguments)]
pub fn run_experiment<'py>(
    py: Python<'py>,
    name: &str,
    out: PathBuf,
    runs: Option<usize>,
    iterations: Option<usize>,
    robots: Option<Vec<String>>,
    seed: Option<u64>,
    threads: Option<usize>,
    plots: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut cfg = ExperimentConfig {
        experiments: ExperimentKind::parse(name).map_err(|e| bad_config(e.to_string()))?,
        ..ExperimentConfig::default()
    };
    if let Some(r) = runs {
        cfg.runs = r;
    }
    if let Some(t) = iterations {
        cfg.iterations = t;
    }
    if let Some(s) = seed {
        cfg.master_seed = s;
    }
    if let Some(r) = robots {
        cfg.robots = r;
    }
    let executor =
        SwarmExecutor::new(&cfg.robots, cfg.paper_limits).map_err(crate::errors::to_py)?;
    let known: Vec<&str> = cfg.robots.iter().map(String::as_str).collect();
    cfg.check(&known).map_err(|e| bad_config(e.to_string()))?;
    let opts = RunOptions {
        shard: None,
        threads,
        max_new_runs: None,
    };
    let (summary, paths) = py
        .detach(|| {
            let s = swarmik_experiments::run_experiment(&cfg, &out, &executor, &NoProgress, opts)?;
            let r = swarmik_experiments::report(
                &out,
                &ReportOptions {
                    svg: plots,
                    png: plots,
                    ..ReportOptions::default()
                },
            )?;
            Ok::<_, swarmik_experiments::Error>((s, r))
        })
        .map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("total", summary.total)?;
    d.set_item("already_done", summary.already_done)?;
    d.set_item("executed", summary.executed)?;
    d.set_item("remaining", summary.remaining)?;
    d.set_item("tables", paths.markdown)?;
    let mut w = summary.warnings;
    w.extend(paths.warnings);
    d.set_item("warnings", w)?;
    Ok(d)
}
