//! The records of one experiment folder, indexed by cell.

use std::collections::BTreeMap;

use crate::config::{Cell, ExperimentConfig, ExperimentKind};
use crate::record::RunRecord;
use crate::runner::Loaded;

use super::cell_stats::*;
use super::ReportOptions;

/// The records of one folder, by cell key.
pub(super) struct Index<'a> {
    pub(super) config: &'a ExperimentConfig,
    pub(super) by_cell: BTreeMap<&'a str, Vec<&'a RunRecord>>,
    pub(super) opts: &'a ReportOptions,
}

impl<'a> Index<'a> {
    pub(super) fn new(loaded: &'a Loaded, opts: &'a ReportOptions) -> Self {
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

    pub(super) fn runs(&self, cell: &Cell) -> &[&'a RunRecord] {
        self.by_cell
            .get(cell.key().as_str())
            .map(|v| v.as_slice())
            .unwrap_or(&[])
    }

    pub(super) fn stats(&self, cell: &Cell) -> Option<CellStats> {
        let runs = self.runs(cell);
        (!runs.is_empty()).then(|| cell_stats(runs, self.opts))
    }

    pub(super) fn fitness(&self, cell: &Cell) -> Vec<f64> {
        self.runs(cell)
            .iter()
            .map(|r| counted_fitness(r, self.opts))
            .collect()
    }

    pub(super) fn find(
        &self,
        kind: ExperimentKind,
        robot: &str,
        f: impl Fn(&Cell) -> bool,
    ) -> Option<Cell> {
        self.config
            .cells_of(kind)
            .into_iter()
            .find(|c| c.robot == robot && f(c))
    }
}
