//! Run records (`records.jsonl`) and the folder manifest (`experiment.json`).
//!
//! One run is one JSON line, written whole and flushed at once, so an interruption loses at most
//! the line being written. On reading, a last line without its newline is *torn*: it is dropped
//! (and truncated away before anything is appended); a line in the middle that does not parse is
//! reported with its line number and skipped, and every good record is kept.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use swarmik::StopReason;

use crate::config::{Cell, ExperimentConfig, TargetChoice};
use crate::error::{Error, Result};
use crate::shard::Shard;

/// Name of the records file inside an experiment folder.
pub const RECORDS_FILE: &str = "records.jsonl";
/// Name of the manifest inside an experiment folder.
pub const MANIFEST_FILE: &str = "experiment.json";
/// Version of the folder layout.
pub const FORMAT_VERSION: u32 = 1;

/// Serde helpers: `f64` values that may be `inf` or `NaN` (JSON has no such numbers), written as
/// the strings `"inf"`, `"-inf"` and `"nan"`.
pub(crate) mod real {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Clone, Copy, Debug)]
    pub struct Real(pub f64);

    impl Serialize for Real {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let v = self.0;
            if v.is_finite() {
                s.serialize_f64(v)
            } else if v.is_nan() {
                s.serialize_str("nan")
            } else if v > 0.0 {
                s.serialize_str("inf")
            } else {
                s.serialize_str("-inf")
            }
        }
    }

    impl<'de> Deserialize<'de> for Real {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            #[derive(Deserialize)]
            #[serde(untagged)]
            enum Repr {
                Num(f64),
                Text(String),
            }
            match Repr::deserialize(d)? {
                Repr::Num(v) => Ok(Real(v)),
                Repr::Text(t) => match t.as_str() {
                    "inf" => Ok(Real(f64::INFINITY)),
                    "-inf" => Ok(Real(f64::NEG_INFINITY)),
                    "nan" => Ok(Real(f64::NAN)),
                    other => Err(serde::de::Error::custom(format!(
                        "expected a number, \"inf\", \"-inf\" or \"nan\", got \"{other}\""
                    ))),
                },
            }
        }
    }

    pub mod one {
        use super::*;
        pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
            Real(*v).serialize(s)
        }
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            Real::deserialize(d).map(|r| r.0)
        }
    }

    pub mod vec {
        use super::*;
        pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
            s.collect_seq(v.iter().map(|x| Real(*x)))
        }
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
            Vec::<Real>::deserialize(d).map(|v| v.into_iter().map(|r| r.0).collect())
        }
    }

    pub mod opt_vec {
        use super::*;
        pub fn serialize<S: Serializer>(v: &Option<Vec<f64>>, s: S) -> Result<S::Ok, S::Error> {
            match v {
                Some(v) => s.serialize_some(&v.iter().map(|x| Real(*x)).collect::<Vec<_>>()),
                None => s.serialize_none(),
            }
        }
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<f64>>, D::Error> {
            Option::<Vec<Real>>::deserialize(d)
                .map(|o| o.map(|v| v.into_iter().map(|r| r.0).collect()))
        }
    }
}

fn one() -> usize {
    1
}

/// What the executor reports about one run. Plain data; non-finite numbers are allowed.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunOutcome {
    /// Best fitness at the end of the run.
    #[serde(with = "real::one")]
    pub final_fitness: f64,
    /// Whether every end-effector met both tolerances.
    pub success: bool,
    /// Position error per end-effector (mm).
    #[serde(with = "real::vec")]
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad).
    #[serde(with = "real::vec")]
    pub orientation_error: Vec<f64>,
    /// Iterations performed.
    pub iterations: usize,
    /// Iteration of the last improvement of the global best (the paper's "Iteration" rows).
    pub last_improvement: usize,
    /// Iteration at which the tolerances were first met.
    pub goal_iteration: Option<usize>,
    /// Fitness evaluations.
    pub evaluations: u64,
    /// Wall time of the run (µs). Not compared when checking two records for equality.
    pub time_us: u64,
    /// Why the run stopped (records written before the stop reasons were unified spell it
    /// `MaxIterations`; both spellings read).
    pub stop: StopReason,
    /// The best joints found (rad for revolute, mm for prismatic joints).
    #[serde(with = "real::vec")]
    pub joints: Vec<f64>,
    /// Which joints are prismatic (for Table 18's units); empty means all revolute.
    #[serde(default)]
    pub prismatic: Vec<bool>,
    /// The joints the target was made from (`q*` or the random joints), if known.
    #[serde(default, with = "real::opt_vec")]
    pub target_joints: Option<Vec<f64>>,
    /// The paper's "escaped stagnation yet failed to reach the global minimum" flag, as the
    /// executor judges it; only used by the optional 5.5 averaging rule.
    #[serde(default)]
    pub escaped_but_failed: bool,
    /// Best fitness after each iteration, if curves were asked for. The executor returns every
    /// iteration; the runner stores every `curve_stride`-th value (iterations `0, s, 2s, …`).
    #[serde(default, with = "real::opt_vec")]
    pub curve: Option<Vec<f64>>,
    /// Iterations between two stored curve values (set by the runner; 1 = every iteration).
    #[serde(default = "one")]
    pub curve_stride: usize,
}

impl Default for RunOutcome {
    fn default() -> Self {
        RunOutcome {
            final_fitness: f64::NAN,
            success: false,
            position_error: Vec::new(),
            orientation_error: Vec::new(),
            iterations: 0,
            last_improvement: 0,
            goal_iteration: None,
            evaluations: 0,
            time_us: 0,
            stop: StopReason::MaxIterations,
            joints: Vec::new(),
            prismatic: Vec::new(),
            target_joints: None,
            escaped_but_failed: false,
            curve: None,
            curve_stride: 1,
        }
    }
}

impl RunOutcome {
    /// Keeps every `stride`-th value of the curve (iterations `0, s, 2s, …`).
    pub fn thin_curve(&mut self, stride: usize) {
        let stride = stride.max(1);
        if let Some(c) = self.curve.take() {
            self.curve = Some(c.into_iter().step_by(stride).collect());
            self.curve_stride = stride;
        }
    }

    /// Whether two outcomes are the same result (everything but the wall time equal, bit for
    /// bit, `NaN` equal to `NaN`).
    pub fn same_result(&self, other: &RunOutcome) -> bool {
        let strip = |o: &RunOutcome| {
            let mut o = o.clone();
            o.time_us = 0;
            serde_json::to_value(&o).ok()
        };
        let (a, b) = (strip(self), strip(other));
        a.is_some() && a == b
    }
}

/// One line of `records.jsonl`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    /// Fingerprint of the configuration the run belongs to.
    pub fingerprint: String,
    /// [`Cell::key`] of the run's cell.
    pub cell_key: String,
    /// The cell.
    pub cell: Cell,
    /// Run index within the cell, `0..runs`.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// The run's target.
    pub target: TargetChoice,
    /// What the executor reported.
    pub outcome: RunOutcome,
}

impl RunRecord {
    /// Whether two records describe the same result of the same run.
    pub fn same_result(&self, other: &RunRecord) -> bool {
        self.cell_key == other.cell_key
            && self.run == other.run
            && self.seed == other.seed
            && self.target == other.target
            && self.outcome.same_result(&other.outcome)
    }
}

/// `experiment.json`: what a folder holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    /// Folder layout version ([`FORMAT_VERSION`]).
    pub format: u32,
    /// [`ExperimentConfig::fingerprint`] of `config`.
    pub fingerprint: String,
    /// The shard this folder was started as (`None`: all runs, or a merge).
    pub shard: Option<Shard>,
    /// Number of distinct cells.
    pub cells: usize,
    /// Runs of the whole configuration (all shards).
    pub total_runs: usize,
    /// The configuration.
    pub config: ExperimentConfig,
}

impl Manifest {
    /// The manifest of `config` (and `shard`).
    pub fn new(config: &ExperimentConfig, shard: Option<Shard>) -> Self {
        let cells = config.cells().len();
        Manifest {
            format: FORMAT_VERSION,
            fingerprint: config.fingerprint(),
            shard,
            cells,
            total_runs: cells * config.runs,
            config: config.clone(),
        }
    }
}

/// Reads `DIR/experiment.json`; `Ok(None)` if the folder has none.
pub fn read_manifest(dir: &Path) -> Result<Option<Manifest>> {
    let path = dir.join(MANIFEST_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io("cannot read", path, e)),
    };
    let m: Manifest = serde_json::from_str(&text).map_err(|e| Error::Manifest {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if m.format != FORMAT_VERSION {
        return Err(Error::Manifest {
            path,
            message: format!("format {} (this build reads {FORMAT_VERSION})", m.format),
        });
    }
    if m.fingerprint != m.config.fingerprint() {
        return Err(Error::Manifest {
            path,
            message: "fingerprint does not match the stored configuration (edited by hand?)".into(),
        });
    }
    Ok(Some(m))
}

/// Writes `DIR/experiment.json` (via a temporary file and a rename).
pub fn write_manifest(dir: &Path, manifest: &Manifest) -> Result<()> {
    let path = dir.join(MANIFEST_FILE);
    let tmp = dir.join(format!("{MANIFEST_FILE}.tmp"));
    let text = serde_json::to_string_pretty(manifest)?;
    std::fs::write(&tmp, text + "\n").map_err(|e| Error::io("cannot write", &tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| Error::io("cannot write", &path, e))?;
    Ok(())
}

/// The top-level fields of two configurations that differ (for error messages).
pub fn config_differences(a: &ExperimentConfig, b: &ExperimentConfig) -> String {
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) =
        (serde_json::to_value(a), serde_json::to_value(b))
    else {
        return "?".into();
    };
    let diffs: Vec<String> = a
        .iter()
        .filter(|(k, v)| b.get(*k) != Some(v))
        .map(|(k, v)| {
            let other = b.get(k).map(|o| o.to_string()).unwrap_or_default();
            format!("{k}: {v} vs {other}")
        })
        .collect();
    if diffs.is_empty() {
        "nothing visible".into()
    } else {
        diffs.join("; ")
    }
}

/// A line of `records.jsonl` that was skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecordProblem {
    /// 1-based line number.
    pub line: usize,
    /// Why it was skipped.
    pub message: String,
}

impl std::fmt::Display for RecordProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

/// The content of a records file.
#[derive(Clone, Debug, Default)]
pub struct RecordsRead {
    /// The good records, first occurrence of each (cell, run), in file order.
    pub records: Vec<RunRecord>,
    /// Lines that were skipped, with the reason.
    pub problems: Vec<RecordProblem>,
    /// Whether the last line was torn (no final newline) and dropped.
    pub torn_tail: bool,
    /// Byte length of the file up to the end of its last complete line.
    pub good_len: u64,
    /// Identical repeated records that were dropped.
    pub duplicates: usize,
}

/// Reads a records file (missing file: no records). `fingerprint`, if given, must match every
/// record; others are reported as problems.
pub fn read_records(path: &Path, fingerprint: Option<&str>) -> Result<RecordsRead> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(RecordsRead::default()),
        Err(e) => return Err(Error::io("cannot read", path, e)),
    };
    let mut out = RecordsRead::default();
    let complete_len = match bytes.iter().rposition(|&b| b == b'\n') {
        Some(i) => i + 1,
        None => 0,
    };
    out.torn_tail = complete_len < bytes.len();
    out.good_len = complete_len as u64;
    let mut seen: BTreeMap<(String, usize), usize> = BTreeMap::new();
    for (i, line) in bytes[..complete_len].split(|&b| b == b'\n').enumerate() {
        let lineno = i + 1;
        let Ok(text) = std::str::from_utf8(line) else {
            out.problems.push(RecordProblem {
                line: lineno,
                message: "not UTF-8".into(),
            });
            continue;
        };
        if text.trim().is_empty() {
            continue;
        }
        let rec: RunRecord = match serde_json::from_str(text) {
            Ok(r) => r,
            Err(e) => {
                out.problems.push(RecordProblem {
                    line: lineno,
                    message: format!("not a run record ({e})"),
                });
                continue;
            }
        };
        if let Some(fp) = fingerprint {
            if rec.fingerprint != fp {
                out.problems.push(RecordProblem {
                    line: lineno,
                    message: format!(
                        "record of another configuration (fingerprint {} instead of {fp})",
                        rec.fingerprint
                    ),
                });
                continue;
            }
        }
        if rec.cell_key != rec.cell.key() {
            out.problems.push(RecordProblem {
                line: lineno,
                message: "cell key does not match the cell".into(),
            });
            continue;
        }
        let id = (rec.cell_key.clone(), rec.run);
        if let Some(&first) = seen.get(&id) {
            if out.records[first].same_result(&rec) {
                out.duplicates += 1;
            } else {
                out.problems.push(RecordProblem {
                    line: lineno,
                    message: format!(
                        "run {} of `{}` recorded again with a different result; the first is kept",
                        rec.run, rec.cell_key
                    ),
                });
            }
            continue;
        }
        seen.insert(id, out.records.len());
        out.records.push(rec);
    }
    Ok(out)
}

/// How often the records file is forced to disk (besides the per-line flush).
const SYNC_EVERY_LINES: usize = 64;
const SYNC_EVERY: Duration = Duration::from_secs(5);

/// Appends records, one whole line per write, flushed per line, synced periodically.
pub(crate) struct RecordWriter {
    path: PathBuf,
    file: File,
    unsynced: usize,
    last_sync: Instant,
}

impl RecordWriter {
    /// Opens `path` for appending, first cutting it to `truncate_to` bytes if given.
    pub(crate) fn open(path: &Path, truncate_to: Option<u64>) -> Result<Self> {
        if let Some(len) = truncate_to {
            let f = OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io("cannot open", path, e))?;
            f.set_len(len)
                .map_err(|e| Error::io("cannot truncate the torn last line of", path, e))?;
            f.sync_all()
                .map_err(|e| Error::io("cannot sync", path, e))?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| Error::io("cannot open for appending", path, e))?;
        Ok(RecordWriter {
            path: path.to_path_buf(),
            file,
            unsynced: 0,
            last_sync: Instant::now(),
        })
    }

    /// Appends one record as one line.
    pub(crate) fn append(&mut self, rec: &RunRecord) -> Result<()> {
        let mut line = serde_json::to_string(rec)?;
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|e| Error::io("cannot append to", &self.path, e))?;
        self.unsynced += 1;
        if self.unsynced >= SYNC_EVERY_LINES || self.last_sync.elapsed() >= SYNC_EVERY {
            self.sync()?;
        }
        Ok(())
    }

    /// Forces everything written so far to disk.
    pub(crate) fn sync(&mut self) -> Result<()> {
        self.file
            .sync_data()
            .map_err(|e| Error::io("cannot sync", &self.path, e))?;
        self.unsynced = 0;
        self.last_sync = Instant::now();
        Ok(())
    }
}
