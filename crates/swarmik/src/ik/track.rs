//! Solving a sequence of goals (a trajectory) with warm starts and branch continuity.
//!
//! Pose `i` is refined from the solution of pose `i − 1`. A pose is **continuous** when its
//! solution converged and its largest joint step `max_j |q_i,j − q_i−1,j|` is at most
//! [`TrackConfig::max_step`]. When the warm start fails or jumps further, up to
//! [`TrackConfig::local_restarts`] starts drawn near the previous solution (uniform in
//! `±local_radius·range` per joint, clamped) are tried and the converged one with the smallest
//! step wins. If none is continuous the pose is flagged; if none even converged, LM with global
//! random restarts ([`crate::lm::solve_lm`]) is tried so the trajectory can carry on. The
//! first pose is solved from `q_start` (or the middle of the limits) the same way.

use crate::error::{Error, Result};
use crate::goal::Goal;
use crate::lm::{refine_unchecked, solve_lm_with, LmBudget, RefineWorkspace, ValidRefineConfig};
use crate::Robot;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Settings of [`track`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackConfig {
    /// Largest joint step (rad or robot length unit) between consecutive poses that still
    /// counts as continuous.
    pub max_step: f64,
    /// Starts near the previous solution tried when the warm start fails or jumps.
    pub local_restarts: usize,
    /// Half-width of the local restart box, as a fraction of each joint's range.
    pub local_radius: f64,
    /// Budget of the global fallback when no local start converges.
    pub fallback: LmBudget,
    /// Seed of every random draw (per pose `i`, the stream is seeded with `seed + i`).
    pub seed: u64,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig {
            max_step: 0.2,
            local_restarts: 20,
            local_radius: 0.05,
            fallback: LmBudget::default(),
            seed: 0,
        }
    }
}

impl TrackConfig {
    /// Checks the values.
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidConfig(format!("track: {m}")));
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad(format!("max_step must be positive, got {}", self.max_step));
        }
        if !(self.local_radius.is_finite() && self.local_radius > 0.0) {
            return bad(format!(
                "local_radius must be positive, got {}",
                self.local_radius
            ));
        }
        if self.fallback.max_attempts == 0 {
            return bad("fallback.max_attempts must be at least 1".into());
        }
        Ok(())
    }
}

/// The solution of one pose of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackPose {
    /// The joint vector (inside the limits).
    pub q: Vec<f64>,
    /// Every tolerance met (by FK).
    pub converged: bool,
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad).
    pub orientation_error: Vec<f64>,
    /// Largest joint step from the previous pose (from `q_start` for the first one; 0 when
    /// there is no `q_start`).
    pub step: f64,
    /// Converged with `step ≤ max_step`.
    pub continuous: bool,
}

/// The result of [`track`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrackReport {
    /// One entry per goal.
    pub poses: Vec<TrackPose>,
    /// Largest `step` over the trajectory.
    pub max_step: f64,
    /// Indices of the poses that are not continuous (failed or jumped).
    pub discontinuities: Vec<usize>,
    /// Whether every pose converged.
    pub all_converged: bool,
}

fn max_step(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Solves `goals` in order with warm starts (see the module documentation).
pub fn track(
    robot: &Robot,
    goals: &[Goal],
    cfg: &ValidRefineConfig,
    tcfg: &TrackConfig,
    q_start: Option<&[f64]>,
) -> Result<TrackReport> {
    tcfg.check()?;
    for g in goals {
        g.check(robot)?;
    }
    if let Some(q) = q_start {
        robot.check_joints_ignoring_limits(q)?;
    }
    let (lower, upper) = (robot.lower(), robot.upper());
    let mut ws = RefineWorkspace::new(robot);
    let mut prev: Option<Vec<f64>> = q_start.map(|q| {
        let mut q = q.to_vec();
        robot.clamp_to_limits(&mut q);
        q
    });
    let mut poses = Vec::with_capacity(goals.len());
    for (i, goal) in goals.iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(tcfg.seed.wrapping_add(i as u64));
        let base = prev.clone().unwrap_or_else(|| robot.middle());
        let step_of = |q: &[f64]| prev.as_ref().map_or(0.0, |p| max_step(q, p));

        let mut q = base.clone();
        let out = refine_unchecked(robot, goal, &mut q, cfg, &mut ws, None)?;
        let mut best = out.converged.then(|| (step_of(&q), q.clone(), out.clone()));
        let mut last = (q, out);
        let good = |b: &Option<(f64, Vec<f64>, _)>| {
            b.as_ref().is_some_and(|(s, _, _)| *s <= tcfg.max_step)
        };
        let mut r = 0;
        while !good(&best) && r < tcfg.local_restarts {
            r += 1;
            let mut q = base.clone();
            for (j, v) in q.iter_mut().enumerate() {
                let half = tcfg.local_radius * (upper[j] - lower[j]);
                *v = (*v + half * (2.0 * rng.random::<f64>() - 1.0)).clamp(lower[j], upper[j]);
            }
            let out = refine_unchecked(robot, goal, &mut q, cfg, &mut ws, None)?;
            if out.converged {
                let s = step_of(&q);
                if best.as_ref().is_none_or(|(bs, _, _)| s < *bs) {
                    best = Some((s, q.clone(), out.clone()));
                }
            }
            last = (q, out);
        }
        if best.is_none() {
            let rep = solve_lm_with(
                robot,
                goal,
                Some(&base),
                cfg,
                rng.random(),
                &tcfg.fallback,
                &mut ws,
            )?;
            if rep.converged {
                let s = step_of(&rep.q);
                poses.push(TrackPose {
                    step: s,
                    continuous: s <= tcfg.max_step,
                    q: rep.q.clone(),
                    converged: true,
                    position_error: rep.position_error,
                    orientation_error: rep.orientation_error,
                });
                prev = Some(rep.q);
                continue;
            }
        }
        let pose = match best {
            Some((s, q, out)) => TrackPose {
                step: s,
                continuous: s <= tcfg.max_step,
                q,
                converged: true,
                position_error: out.position_error,
                orientation_error: out.orientation_error,
            },
            None => {
                // Nothing converged: report the last attempt and keep the previous solution
                // as the warm start of the next pose.
                let (q, out) = last;
                TrackPose {
                    step: step_of(&q),
                    continuous: false,
                    q,
                    converged: false,
                    position_error: out.position_error,
                    orientation_error: out.orientation_error,
                }
            }
        };
        if pose.converged {
            prev = Some(pose.q.clone());
        }
        poses.push(pose);
    }
    let discontinuities = poses
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.continuous)
        .map(|(i, _)| i)
        .collect();
    Ok(TrackReport {
        max_step: poses.iter().map(|p| p.step).fold(0.0, f64::max),
        all_converged: poses.iter().all(|p| p.converged),
        discontinuities,
        poses,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_check_both_sides() {
        assert!(TrackConfig::default().check().is_ok());
        for c in [
            TrackConfig {
                max_step: 0.0,
                ..Default::default()
            },
            TrackConfig {
                local_radius: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(matches!(c.check(), Err(Error::InvalidConfig(_))));
        }
    }
}
