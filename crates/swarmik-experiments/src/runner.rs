//! The parallel runner, shards, resume and merge.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use crate::config::{Cell, ExperimentConfig, TargetChoice};
use crate::error::{Error, Result};
use crate::record::{
    config_differences, read_manifest, read_records, write_manifest, Manifest, RecordWriter,
    RunOutcome, RunRecord, MANIFEST_FILE, RECORDS_FILE,
};
pub use crate::shard::Shard;

/// Everything the executor needs to perform one run.
#[derive(Clone, Debug)]
pub struct RunSpec<'a> {
    /// The cell (robot, algorithm, parameters).
    pub cell: &'a Cell,
    /// Run index within the cell.
    pub run: usize,
    /// The run's seed (derived from the master seed and the run's identity).
    pub seed: u64,
    /// The run's target.
    pub target: TargetChoice,
    /// Iterations `T`.
    pub iterations: usize,
    /// Swarm size.
    pub swarm: usize,
    /// Whether to return the best-fitness curve.
    pub record_curve: bool,
}

/// Performs one run. Must be deterministic in `spec` (the same spec gives the same outcome, up
/// to the wall time) and safe to call from several threads at once.
pub trait Executor: Sync {
    /// Runs `spec`; an `Err` stops the experiment (finished runs are kept for a resume).
    fn execute(&self, spec: &RunSpec<'_>) -> std::result::Result<RunOutcome, String>;
}

impl<F> Executor for F
where
    F: Fn(&RunSpec<'_>) -> std::result::Result<RunOutcome, String> + Sync,
{
    fn execute(&self, spec: &RunSpec<'_>) -> std::result::Result<RunOutcome, String> {
        self(spec)
    }
}

/// Observer of the runner's progress (the CLI draws a progress bar with it).
pub trait Progress: Sync {
    /// Called once: `total` runs in this shard, `done` of them already recorded.
    fn start(&self, total: usize, done: usize) {
        let _ = (total, done);
    }
    /// Called after each finished run, with the count so far and that run's cell label.
    fn advance(&self, done: usize, total: usize, label: &str) {
        let _ = (done, total, label);
    }
    /// Called once at the end (also after an error).
    fn finish(&self) {}
}

/// A progress observer that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// How to run (not part of the configuration's fingerprint).
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Only this slice of the runs.
    pub shard: Option<Shard>,
    /// Worker threads (`None`: rayon's global pool, i.e. all cores).
    pub threads: Option<usize>,
    /// Stop after this many new runs (for tests and quick looks; `None`: all).
    pub max_new_runs: Option<usize>,
}

/// What [`run_experiment`] did.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Runs of the configuration in this shard.
    pub total: usize,
    /// Runs already recorded before this call (skipped).
    pub already_done: usize,
    /// Runs performed by this call.
    pub executed: usize,
    /// Runs of this shard still missing afterwards.
    pub remaining: usize,
    /// Problems found while reading existing records (torn line, corrupt lines, ...).
    pub warnings: Vec<String>,
}

fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io("cannot create folder", dir, e))?;
    let probe = dir.join(".swarmik-write-test");
    std::fs::write(&probe, b"").map_err(|e| Error::io("cannot write into folder", dir, e))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// The runs of `config` in canonical order: (cell index into `config.cells()`, run index).
fn canonical_runs(cells: &[Cell], runs: usize) -> Vec<(usize, usize)> {
    (0..cells.len())
        .flat_map(|c| (0..runs).map(move |r| (c, r)))
        .collect()
}

/// Runs (or resumes) an experiment into `out_dir`.
///
/// Creates `out_dir`, writes `experiment.json` on first use, and refuses a folder that holds
/// another configuration or another shard. Runs already in `records.jsonl` are skipped; the
/// others run in parallel and are appended as they finish, so the file's order depends on
/// scheduling but its content does not. The caller checks robot names with
/// [`ExperimentConfig::check`] first; everything else is checked here.
pub fn run_experiment(
    config: &ExperimentConfig,
    out_dir: &Path,
    executor: &dyn Executor,
    progress: &dyn Progress,
    options: RunOptions,
) -> Result<Summary> {
    let robots: Vec<&str> = config.robots.iter().map(String::as_str).collect();
    config.check(&robots)?;
    ensure_dir(out_dir)?;
    let fingerprint = config.fingerprint();
    match read_manifest(out_dir)? {
        Some(m) => {
            if m.fingerprint != fingerprint {
                return Err(Error::ConfigMismatch {
                    dir: out_dir.to_path_buf(),
                    differences: config_differences(&m.config, config),
                });
            }
            if m.shard != options.shard {
                let show = |s: Option<Shard>| s.map_or("all".to_string(), |s| s.to_string());
                return Err(Error::ShardMismatch {
                    dir: out_dir.to_path_buf(),
                    existing: show(m.shard),
                    requested: show(options.shard),
                });
            }
        }
        None => write_manifest(out_dir, &Manifest::new(config, options.shard))?,
    }

    let records_path = out_dir.join(RECORDS_FILE);
    let existing = read_records(&records_path, Some(&fingerprint))?;
    let mut summary = Summary::default();
    if existing.torn_tail {
        summary.warnings.push(format!(
            "{}: the last line was torn (interrupted write); it is dropped and will be rerun",
            records_path.display()
        ));
    }
    for p in &existing.problems {
        summary
            .warnings
            .push(format!("{}: {p} (skipped)", records_path.display()));
    }
    let done: BTreeSet<(String, usize)> = existing
        .records
        .iter()
        .map(|r| (r.cell_key.clone(), r.run))
        .collect();

    let cells = config.cells();
    let mine: Vec<(usize, usize)> = canonical_runs(&cells, config.runs)
        .into_iter()
        .enumerate()
        .filter(|(k, _)| options.shard.is_none_or(|s| s.owns(*k)))
        .map(|(_, id)| id)
        .collect();
    summary.total = mine.len();
    let mut pending: Vec<(usize, usize)> = mine
        .iter()
        .copied()
        .filter(|(c, r)| !done.contains(&(cells[*c].key(), *r)))
        .collect();
    summary.already_done = summary.total - pending.len();
    if let Some(max) = options.max_new_runs {
        pending.truncate(max);
    }

    let writer = Mutex::new(RecordWriter::open(
        &records_path,
        existing.torn_tail.then_some(existing.good_len),
    )?);
    let counter = AtomicUsize::new(summary.already_done);
    let curve_cells = config.curve_cells();
    let stride = config.curve_stride();
    progress.start(summary.total, summary.already_done);

    let work = |&(c, run): &(usize, usize)| -> Result<()> {
        let cell = &cells[c];
        let spec = RunSpec {
            cell,
            run,
            seed: config.run_seed(cell, run),
            target: config.target_of(cell, run),
            iterations: config.iterations,
            swarm: config.swarm,
            record_curve: curve_cells.contains(&cell.key()),
        };
        let mut outcome = executor.execute(&spec).map_err(|message| Error::Executor {
            cell: cell.label.clone(),
            run,
            message,
        })?;
        if spec.record_curve {
            outcome.thin_curve(stride);
        } else {
            outcome.curve = None;
        }
        let rec = RunRecord {
            fingerprint: fingerprint.clone(),
            cell_key: cell.key(),
            cell: cell.clone(),
            run,
            seed: spec.seed,
            target: spec.target,
            outcome,
        };
        writer
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .append(&rec)?;
        let n = counter.fetch_add(1, Ordering::Relaxed) + 1;
        progress.advance(n, summary.total, &cell.label);
        Ok(())
    };
    let result = match options.threads {
        None => pending.par_iter().try_for_each(work),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(|e| Error::InvalidConfig(format!("cannot start {t} threads: {e}")))?
            .install(|| pending.par_iter().try_for_each(work)),
    };
    let sync = writer
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .sync();
    progress.finish();
    result?;
    sync?;
    summary.executed = counter.load(Ordering::Relaxed) - summary.already_done;
    summary.remaining = summary.total - summary.already_done - summary.executed;
    Ok(summary)
}

/// The content of an experiment folder: its manifest and its good records.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The folder.
    pub dir: PathBuf,
    /// `experiment.json`.
    pub manifest: Manifest,
    /// The good records, sorted by (cell key, run).
    pub records: Vec<RunRecord>,
    /// Problems found while reading (torn tail, corrupt lines, ...).
    pub warnings: Vec<String>,
}

/// Reads an experiment folder (manifest and records, tolerating a torn or corrupt line).
pub fn load(dir: &Path) -> Result<Loaded> {
    let manifest = read_manifest(dir)?.ok_or_else(|| Error::Manifest {
        path: dir.join(MANIFEST_FILE),
        message: "missing: not an experiment folder".into(),
    })?;
    let path = dir.join(RECORDS_FILE);
    let read = read_records(&path, Some(&manifest.fingerprint))?;
    let mut warnings = Vec::new();
    if read.torn_tail {
        warnings.push(format!("{}: torn last line dropped", path.display()));
    }
    for p in &read.problems {
        warnings.push(format!("{}: {p} (skipped)", path.display()));
    }
    let mut records = read.records;
    records.sort_by(|a, b| (&a.cell_key, a.run).cmp(&(&b.cell_key, b.run)));
    Ok(Loaded {
        dir: dir.to_path_buf(),
        manifest,
        records,
        warnings,
    })
}

/// What [`merge`] did.
#[derive(Clone, Debug, Default)]
pub struct MergeSummary {
    /// Distinct runs written to the output.
    pub records: usize,
    /// Identical records found in more than one input (kept once).
    pub duplicates: usize,
    /// Runs of the configuration that no input holds.
    pub missing: usize,
    /// Problems found while reading the inputs.
    pub warnings: Vec<String>,
}

/// Merges experiment folders (shards, or partial runs) of one configuration into `out`.
///
/// Refuses inputs of different configurations, and an `out` that already holds records. The
/// same run in two inputs must be the same result (wall time aside), else it is a conflict.
/// The merged folder has the unsharded manifest and its records sorted canonically, so it
/// reports exactly as an unsharded run would.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeSummary> {
    let first = inputs
        .first()
        .ok_or_else(|| Error::InvalidConfig("merge needs at least one input folder".into()))?;
    let mut loaded = Vec::new();
    for dir in inputs {
        loaded.push(load(dir)?);
    }
    let config = loaded[0].manifest.config.clone();
    for l in &loaded[1..] {
        if l.manifest.fingerprint != loaded[0].manifest.fingerprint {
            return Err(Error::ConfigMismatch {
                dir: l.dir.clone(),
                differences: format!(
                    "against `{}`: {}",
                    first.display(),
                    config_differences(&config, &l.manifest.config)
                ),
            });
        }
    }
    ensure_dir(out)?;
    let out_records = out.join(RECORDS_FILE);
    let has_records = std::fs::metadata(&out_records).is_ok_and(|m| m.len() > 0);
    if has_records || out.join(MANIFEST_FILE).exists() {
        return Err(Error::InvalidConfig(format!(
            "merge output `{}` already holds an experiment; merge into an empty folder",
            out.display()
        )));
    }
    let mut summary = MergeSummary::default();
    let mut all: BTreeMap<(String, usize), (RunRecord, PathBuf)> = BTreeMap::new();
    for l in loaded {
        summary.warnings.extend(l.warnings);
        for rec in l.records {
            let id = (rec.cell_key.clone(), rec.run);
            match all.get(&id) {
                Some((kept, from)) => {
                    if !kept.same_result(&rec) {
                        return Err(Error::MergeConflict {
                            cell: rec.cell_key,
                            run: rec.run,
                            first: from.clone(),
                            second: l.dir.clone(),
                        });
                    }
                    summary.duplicates += 1;
                }
                None => {
                    all.insert(id, (rec, l.dir.clone()));
                }
            }
        }
    }
    let mut text = String::new();
    for (rec, _) in all.values() {
        text.push_str(&serde_json::to_string(rec)?);
        text.push('\n');
    }
    let tmp = out.join(format!("{RECORDS_FILE}.tmp"));
    std::fs::write(&tmp, text).map_err(|e| Error::io("cannot write", &tmp, e))?;
    std::fs::rename(&tmp, &out_records).map_err(|e| Error::io("cannot write", &out_records, e))?;
    let manifest = Manifest::new(&config, None);
    summary.records = all.len();
    summary.missing = manifest.total_runs.saturating_sub(all.len());
    write_manifest(out, &manifest)?;
    Ok(summary)
}
