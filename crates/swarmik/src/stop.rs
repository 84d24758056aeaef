//! Why a solve or a swarm run stopped: one enum, one spelling (snake_case) in every report,
//! record and table.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a solve (or one swarm run) stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum StopReason {
    /// The goal was reached (verified by FK: every end-effector within its tolerances and every
    /// joint inside its limits).
    #[serde(alias = "GoalReached")]
    GoalReached,
    /// The best fitness fell to the swarm's `target_fitness`.
    #[serde(alias = "TargetFitness")]
    TargetFitness,
    /// The swarm ran its `T` iterations.
    #[serde(alias = "MaxIterations")]
    MaxIterations,
    /// Another swarm iteration would have exceeded `max_evaluations`.
    #[serde(alias = "MaxEvaluations")]
    MaxEvaluations,
    /// The time budget elapsed.
    #[serde(alias = "Timeout")]
    Timeout,
    /// Every attempt of a restarting solver (LM restarts, hybrid rounds) was used.
    #[serde(alias = "AttemptsExhausted")]
    AttemptsExhausted,
}

impl StopReason {
    /// The snake_case name used in every output (`goal_reached`, `max_iterations`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::GoalReached => "goal_reached",
            StopReason::TargetFitness => "target_fitness",
            StopReason::MaxIterations => "max_iterations",
            StopReason::MaxEvaluations => "max_evaluations",
            StopReason::Timeout => "timeout",
            StopReason::AttemptsExhausted => "attempts_exhausted",
        }
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_spelling_and_old_records_still_read() -> serde_json::Result<()> {
        for s in [
            StopReason::GoalReached,
            StopReason::TargetFitness,
            StopReason::MaxIterations,
            StopReason::MaxEvaluations,
            StopReason::Timeout,
            StopReason::AttemptsExhausted,
        ] {
            assert_eq!(serde_json::to_string(&s)?, format!("\"{}\"", s.as_str()));
        }
        let old: StopReason = serde_json::from_str("\"MaxIterations\"")?;
        assert_eq!(old, StopReason::MaxIterations);
        Ok(())
    }
}
