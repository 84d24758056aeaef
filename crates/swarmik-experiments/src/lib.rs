//! The paper's experiments (Umar et al. 2020, Tables 7–18): definitions as data, a resumable
//! parallel runner with one JSON line per run, shards and merge, statistics, Markdown/CSV tables
//! and plots.
//!
//! The swarm itself is not here: the caller supplies an [`Executor`] that performs one run.
//!
//! ```no_run
//! use swarmik_experiments::{run_experiment, report, ExperimentConfig, NoProgress, ReportOptions,
//!     RunOptions, RunOutcome, RunSpec};
//! # fn main() -> Result<(), swarmik_experiments::Error> {
//! let config = ExperimentConfig { runs: 3, ..Default::default() };
//! let exec = |spec: &RunSpec<'_>| -> Result<RunOutcome, String> {
//!     // solve spec.cell.robot with spec.cell.algorithm, seeded by spec.seed ...
//!     Ok(RunOutcome::default())
//! };
//! let dir = std::path::Path::new("results/paper");
//! run_experiment(&config, dir, &exec, &NoProgress, RunOptions::default())?;
//! report(dir, &ReportOptions::default())?;
//! # Ok(()) }
//! ```

pub mod config;
pub mod error;
pub mod executor;
pub mod paper;
pub mod plots;
pub mod record;
pub mod report;
pub mod runner;
pub mod shard;
pub mod stats;

pub use config::{
    Cell, ExperimentConfig, ExperimentKind, TargetChoice, TargetMode, ALGORITHMS, PAPER_ROBOTS,
};
pub use error::{Error, Result};
pub use record::{RunOutcome, RunRecord};
pub use report::{report, ReportOptions, ReportPaths};
pub use runner::{
    load, merge, run_experiment, Executor, Loaded, MergeSummary, NoProgress, Progress, RunOptions,
    RunSpec, Shard, Summary,
};
