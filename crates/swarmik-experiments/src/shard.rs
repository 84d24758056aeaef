//! Shards: splitting an experiment's runs over several processes or machines.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A deterministic slice of the runs: run number `k` (in canonical order: cells sorted by key,
/// then run index) belongs to shard `k mod count`. Indices are 0-based, as Slurm's
/// `--array=0-(N-1)` gives them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Checks `index < count`, `count ≥ 1`.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if count == 0 || index >= count {
            return Err(Error::InvalidConfig(format!(
                "shard {index}/{count}: need 0 <= index < count (shards are numbered from 0)"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Parses `I/N`.
    pub fn parse(text: &str) -> Result<Shard> {
        let bad = || Error::InvalidConfig(format!("shard `{text}` is not of the form I/N"));
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n)
    }

    /// Whether run number `k` of the canonical order is this shard's.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
