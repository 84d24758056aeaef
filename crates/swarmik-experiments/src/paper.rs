//! The paper's published numbers (Tables 7–9, 11–13, 15, 17), as data, for side-by-side tables.
//!
//! `assets/paper-tables.json` is a transcription of the tables at the end of our text copy of
//! the paper: per table, per robot, the rows `average`, `std`, `minimum`, `iteration`, one value
//! per column (a swept parameter value, or an algorithm name). Tables 10 and 14 are left out
//! (their quantity is not defined in our copy), and so are 16 and 18 (ranks and joints).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::config::ExperimentKind;
use crate::error::{Error, Result};
use crate::record::real::Real;

static PAPER_TABLES: &str = include_str!("../assets/paper-tables.json");

/// A column of a paper table: a parameter value or an algorithm name.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Column {
    /// The swept parameter's value (`c` in Tables 7–9, `w` in Tables 11–13).
    Value(f64),
    /// An algorithm name (`pso1`, `mupso`, ...).
    Algorithm(String),
}

/// One of the paper's tables.
#[derive(Clone, Debug, Deserialize)]
pub struct PaperTable {
    /// The paper's table number.
    pub table: u32,
    /// The experiment it belongs to.
    pub experiment: ExperimentKind,
    /// The parameter held fixed (`{"w": 0.7}` for Table 7), empty for Tables 15 and 17.
    pub fixed: BTreeMap<String, f64>,
    /// The columns.
    pub columns: Vec<Column>,
    /// Per robot, per row name, one value per column.
    rows: BTreeMap<String, BTreeMap<String, Vec<Real>>>,
}

impl PaperTable {
    /// The value of `row` (`average`, `std`, `minimum`, `iteration`) for `robot`, column `col`.
    pub fn value(&self, robot: &str, row: &str, col: usize) -> Option<f64> {
        self.rows.get(robot)?.get(row)?.get(col).map(|r| r.0)
    }

    /// The robots the table has rows for.
    pub fn robots(&self) -> impl Iterator<Item = &str> {
        self.rows.keys().map(String::as_str)
    }
}

#[derive(Deserialize)]
struct File {
    tables: Vec<PaperTable>,
}

/// The paper's tables.
pub fn paper_tables() -> Result<Vec<PaperTable>> {
    serde_json::from_str::<File>(PAPER_TABLES)
        .map(|f| f.tables)
        .map_err(|e| Error::InvalidConfig(format!("embedded paper tables: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transcription_has_the_expected_shape() {
        let t = paper_tables().expect("embedded data parses");
        let numbers: Vec<u32> = t.iter().map(|t| t.table).collect();
        assert_eq!(numbers, vec![7, 8, 9, 11, 12, 13, 15, 17]);
        for table in &t {
            assert_eq!(table.robots().count(), 6, "table {}", table.table);
            for robot in table.robots() {
                for row in ["average", "std", "minimum", "iteration"] {
                    for c in 0..table.columns.len() {
                        assert!(
                            table.value(robot, row, c).is_some(),
                            "{} {robot} {row}",
                            table.table
                        );
                    }
                }
            }
        }
        // spot checks against the paper's text
        assert_eq!(t[0].value("articulated3", "average", 0), Some(1.1999));
        assert_eq!(t[0].value("articulated3", "std", 0), Some(0.996));
        assert_eq!(t[0].fixed.get("w"), Some(&0.7));
        assert_eq!(t[7].value("dual_arm17", "average", 5), Some(f64::INFINITY));
        assert_eq!(t[6].value("stanford6", "minimum", 4), Some(0.00503));
        assert_eq!(t[6].columns[12], Column::Algorithm("pso13".into()));
    }
}
