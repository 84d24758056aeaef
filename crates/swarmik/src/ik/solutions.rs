//! Several distinct IK solutions of one goal, and the solution nearest a given joint vector.
//!
//! [`find_solutions`] runs [`crate::lm::refine`] from many seeded starts (the first at `near`, or
//! at the middle of the limits; then uniform random joint vectors), keeps the converged ones
//! (inside the limits, within tolerance by FK) and drops duplicates: two solutions are the same
//! when `max_j |Δq_j| ≤ distinct_threshold` (rad for revolute joints, robot length unit for
//! prismatic ones). For a revolute joint whose range is wider than 2π, `q` and `q ± 2π` put
//! every link in the same place, so `Δq_j` is taken modulo 2π (the smallest of `|Δ|`,
//! `|Δ ± 2π|`, ...); for narrower ranges (all the paper robots) the plain difference is used,
//! since two values 2π apart cannot both lie inside the range.
//!
//! Solutions are sorted by their normalised distance to the reference joint vector (`near` if
//! given, else the middle of the limits): `√(Σ_j (Δq_j / range_j)²)`, so revolute and
//! prismatic joints weigh alike. The search stops when `max_solutions` are found, after
//! `max_attempts` starts, after `patience` consecutive starts that found nothing new, or at the
//! time limit.

use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::lm::{random_joints, refine_unchecked, RefineWorkspace, ValidRefineConfig};
use crate::model::{JointKind, Robot};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;
use std::time::{Duration, Instant};

/// Settings of [`find_solutions`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolutionsConfig {
    /// Stop once this many distinct solutions are found; `None` = search for all of them
    /// (until `patience` or `max_attempts`).
    pub max_solutions: Option<usize>,
    /// Largest number of starts.
    pub max_attempts: usize,
    /// Stop after this many consecutive starts without a new solution.
    pub patience: usize,
    /// Two solutions closer than this in every joint (rad or robot length unit) are one.
    pub distinct_threshold: f64,
    /// Optional wall-clock limit (results then depend on the machine's speed).
    pub time_limit: Option<Duration>,
}

impl Default for SolutionsConfig {
    fn default() -> Self {
        SolutionsConfig {
            max_solutions: None,
            max_attempts: 2000,
            patience: 300,
            distinct_threshold: 1e-3,
            time_limit: None,
        }
    }
}

impl SolutionsConfig {
    /// Checks the values.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidConfig(format!("solutions: {m}")));
        if self.max_solutions == Some(0) {
            return bad("max_solutions must be at least 1 (or unset for all)".into());
        }
        if self.max_attempts == 0 || self.patience == 0 {
            return bad("max_attempts and patience must be at least 1".into());
        }
        let t = self.distinct_threshold;
        if !(t.is_finite() && t > 0.0) {
            return bad(format!("distinct_threshold must be positive, got {t}"));
        }
        Ok(())
    }
}

/// One verified solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The joint vector (inside the limits).
    pub q: Vec<f64>,
    /// Position error per end-effector (robot unit), by FK.
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad), by FK.
    pub orientation_error: Vec<f64>,
    /// Normalised distance to the reference (the sort key).
    pub distance: f64,
}

/// Why [`find_solutions`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolutionsStop {
    /// `max_solutions` were found.
    Enough,
    /// `patience` consecutive starts found nothing new.
    NoNewSolution,
    /// `max_attempts` starts were used.
    AttemptsExhausted,
    /// The time limit passed.
    TimeLimit,
}

/// The result of [`find_solutions`].
#[derive(Debug, Clone, PartialEq)]
pub struct SolutionSet {
    /// Distinct solutions, nearest to `reference` first.
    pub solutions: Vec<Solution>,
    /// The joint vector distances are measured from.
    pub reference: Vec<f64>,
    /// Starts used.
    pub attempts: usize,
    /// Why the search stopped.
    pub stop: SolutionsStop,
    /// Wall time.
    pub elapsed: Duration,
}

/// `|a − b|` for joint `j`, modulo 2π for revolute joints with a range wider than 2π.
fn joint_gap(robot: &Robot, j: usize, a: f64, b: f64) -> f64 {
    let joint = &robot.joints()[j];
    let d = (a - b).abs();
    if joint.kind == JointKind::Revolute && joint.upper - joint.lower > TAU {
        let r = d % TAU;
        r.min(TAU - r)
    } else {
        d
    }
}

/// Whether two joint vectors are the same solution (see the module documentation).
pub fn same_solution(robot: &Robot, a: &[f64], b: &[f64], threshold: f64) -> bool {
    (0..a.len()).all(|j| joint_gap(robot, j, a[j], b[j]) <= threshold)
}

/// Normalised joint-space distance `√(Σ (Δq_j / range_j)²)` (plain `Δq_j` for zero ranges).
pub fn normalised_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    robot
        .joints()
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let range = joint.upper - joint.lower;
            let d = joint_gap(robot, j, a[j], b[j]);
            let d = if range > 0.0 { d / range } else { d };
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Up to `max_solutions` distinct solutions of `goal` (see the module documentation).
/// Deterministic given `seed` unless the time limit is hit.
pub fn find_solutions(
    robot: &Robot,
    goal: &Goal,
    near: Option<&[f64]>,
    cfg: &ValidRefineConfig,
    scfg: &SolutionsConfig,
    seed: u64,
) -> Result<SolutionSet> {
    let start = Instant::now();
    goal.check(robot)?;
    scfg.check()?;
    if let Some(q) = near {
        robot.check_joints_ignoring_limits(q)?;
    }
    let deadline = scfg.time_limit.and_then(|t| start.checked_add(t));
    let mut reference = near.map_or_else(|| robot.middle(), <[f64]>::to_vec);
    robot.clamp_to_limits(&mut reference);
    let (lower, upper) = (robot.lower(), robot.upper());
    let mut ws = RefineWorkspace::new(robot);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q = reference.clone();
    let mut solutions: Vec<Solution> = Vec::new();
    let mut attempts = 0;
    let mut since_new = 0;
    let stop = loop {
        if scfg.max_solutions.is_some_and(|k| solutions.len() >= k) {
            break SolutionsStop::Enough;
        }
        if since_new >= scfg.patience {
            break SolutionsStop::NoNewSolution;
        }
        if attempts >= scfg.max_attempts {
            break SolutionsStop::AttemptsExhausted;
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break SolutionsStop::TimeLimit;
        }
        if attempts > 0 {
            random_joints(&lower, &upper, &mut rng, &mut q);
        }
        attempts += 1;
        since_new += 1;
        let out = refine_unchecked(robot, goal, &mut q, cfg, &mut ws, deadline)?;
        if !out.converged || !robot.within_limits(&q) {
            continue;
        }
        if solutions
            .iter()
            .any(|s| same_solution(robot, &s.q, &q, scfg.distinct_threshold))
        {
            continue;
        }
        since_new = 0;
        solutions.push(Solution {
            distance: normalised_distance(robot, &q, &reference),
            q: q.clone(),
            position_error: out.position_error,
            orientation_error: out.orientation_error,
        });
    };
    solutions.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    Ok(SolutionSet {
        solutions,
        reference,
        attempts,
        stop,
        elapsed: start.elapsed(),
    })
}

/// The solution nearest `q0`: [`find_solutions`] with `near = q0` (the first start is `q0`
/// itself), then the closest by normalised distance; `None` if no start converged.
pub fn solve_near(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    cfg: &ValidRefineConfig,
    scfg: &SolutionsConfig,
    seed: u64,
) -> Result<Option<Solution>> {
    let set = find_solutions(robot, goal, Some(q0), cfg, scfg, seed)?;
    Ok(set.solutions.into_iter().next())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{EndEffectorSpec, Frame};
    use crate::model::{Joint, LengthUnit, Motion, Segment};

    fn wide_robot() -> Result<Robot> {
        let joints = vec![
            Joint {
                name: "wide".into(),
                kind: JointKind::Revolute,
                lower: -2.0 * TAU,
                upper: 2.0 * TAU,
            },
            Joint {
                name: "narrow".into(),
                kind: JointKind::Revolute,
                lower: -3.0,
                upper: 3.0,
            },
        ];
        let segs = vec![
            Segment::dh_standard("s0", None, 1.0, 0.0, 0.0, 0.0, Motion::Revolute(0)),
            Segment::dh_standard("s1", Some(0), 1.0, 0.0, 0.0, 0.0, Motion::Revolute(1)),
        ];
        let ee = vec![EndEffectorSpec {
            name: "tool".into(),
            segment: 1,
            tool: Frame::IDENTITY,
        }];
        Robot::try_new("wide", LengthUnit::Metre, joints, segs, ee, Frame::IDENTITY)
    }

    #[test]
    fn wrap_aware_only_beyond_two_pi() -> Result<()> {
        let r = wide_robot()?;
        assert!(same_solution(&r, &[0.1, 0.2], &[0.1 + TAU, 0.2], 1e-3));
        assert!(same_solution(&r, &[-TAU + 1e-4, 0.2], &[TAU, 0.2], 1e-3));
        assert!(!same_solution(&r, &[0.1, 0.2], &[0.1, 0.2 + 0.01], 1e-3));
        // Joint 1 spans 6 rad < 2π: no wrapping.
        assert!(!same_solution(&r, &[0.0, -3.0], &[0.0, 3.0], 1e-3));
        assert!(normalised_distance(&r, &[0.1, 0.2], &[0.1 + TAU, 0.2]) < 1e-12);
        Ok(())
    }

    #[test]
    fn config_check_both_sides() {
        assert!(SolutionsConfig::default().check().is_ok());
        for c in [
            SolutionsConfig {
                max_solutions: Some(0),
                ..Default::default()
            },
            SolutionsConfig {
                patience: 0,
                ..Default::default()
            },
            SolutionsConfig {
                distinct_threshold: 0.0,
                ..Default::default()
            },
        ] {
            assert!(matches!(c.check(), Err(Error::InvalidConfig(_))));
        }
    }
}
