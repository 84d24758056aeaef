//! `cells.csv`: one line of statistics per cell.

use super::format::*;
use super::index::Index;

/// `cells.csv`: every statistic of every cell.
pub(super) fn cells_csv(ix: &Index<'_>) -> String {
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
