//! IK goals: one target per end-effector, full pose or position only, with optional per-axis
//! tolerances.
//!
//! A [`Goal`] is plain data; [`Goal::check`] validates it against a robot once (finite values,
//! an orthonormal right-handed rotation, exactly one target per end-effector) and returns
//! [`Error::InvalidTarget`] otherwise. Solvers assume a checked goal.

pub mod target;
mod tolerance;

pub use target::{Target, TargetPoses};
pub use tolerance::{ResolvedTolerances, Tolerances};

use crate::error::{Error, Result};
use crate::model::{Frame, Robot};
use serde::{Deserialize, Serialize};

/// Largest accepted deviation of a target rotation's `RᵀR` from the identity.
pub const ORTHONORMALITY_TOLERANCE: f64 = 1e-6;

/// What part of a target pose must be reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalMode {
    /// Position and orientation.
    #[default]
    FullPose,
    /// Position only: the target's rotation is ignored.
    PositionOnly,
}

/// The target of one end-effector.
#[derive(Debug, Clone, PartialEq)]
pub struct EeTarget {
    /// The desired pose in the base frame (its rotation is ignored in
    /// [`GoalMode::PositionOnly`]).
    pub pose: Frame,
    /// Full pose or position only.
    pub mode: GoalMode,
    /// Optional per-axis tolerances `[x, y, z, rx, ry, rz]`: the first three bound the
    /// components of the position difference (robot length unit), the last three the components
    /// of the rotation vector from the reached to the target orientation (rad), all in the base
    /// frame. `f64::INFINITY` frees an axis. When `None`, the solver's norm tolerances apply
    /// (position distance and rotation angle).
    pub axis_tolerance: Option<[f64; 6]>,
}

impl EeTarget {
    /// A full-pose target with the solver's norm tolerances.
    pub fn full_pose(pose: Frame) -> EeTarget {
        EeTarget {
            pose,
            mode: GoalMode::FullPose,
            axis_tolerance: None,
        }
    }

    /// A position-only target at `p`.
    pub fn position_only(p: [f64; 3]) -> EeTarget {
        EeTarget {
            pose: Frame {
                p,
                ..Frame::IDENTITY
            },
            mode: GoalMode::PositionOnly,
            axis_tolerance: None,
        }
    }

    /// The same target with per-axis tolerances (see [`EeTarget::axis_tolerance`]).
    pub fn with_axis_tolerance(mut self, tol: [f64; 6]) -> EeTarget {
        self.axis_tolerance = Some(tol);
        self
    }
}

/// An IK goal: exactly one target per end-effector, in [`Robot::end_effectors`] order. Several
/// end-effectors (e.g. both arms of `dual_arm17`) are solved as one problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// One target per end-effector.
    pub targets: Vec<EeTarget>,
}

impl Goal {
    /// Full-pose targets, one frame per end-effector.
    pub fn full_pose(poses: Vec<Frame>) -> Goal {
        Goal {
            targets: poses.into_iter().map(EeTarget::full_pose).collect(),
        }
    }

    /// Position-only targets, one point per end-effector.
    pub fn position_only(points: Vec<[f64; 3]>) -> Goal {
        Goal {
            targets: points.into_iter().map(EeTarget::position_only).collect(),
        }
    }

    /// A full-pose goal for a robot with one end-effector.
    pub fn pose(pose: Frame) -> Goal {
        Goal::full_pose(vec![pose])
    }

    /// The full poses reached at joint vector `q` (a reachable goal by construction).
    pub fn from_fk(robot: &Robot, q: &[f64]) -> Result<Goal> {
        Ok(Goal::full_pose(robot.fk(q)?))
    }

    /// Checks the goal against `robot`: one target per end-effector, finite values, a rotation
    /// orthonormal within [`ORTHONORMALITY_TOLERANCE`] with determinant +1 (for full-pose
    /// targets), and per-axis tolerances that are positive (infinite allowed) and not NaN.
    pub fn check(&self, robot: &Robot) -> Result<()> {
        let n = robot.end_effectors().len();
        if self.targets.len() != n {
            return Err(Error::InvalidTarget(format!(
                "robot `{}` has {n} end-effector(s) but the goal has {} target(s)",
                robot.name(),
                self.targets.len()
            )));
        }
        for (t, ee) in self.targets.iter().zip(robot.end_effectors()) {
            let name = &ee.name;
            if !t.pose.p.iter().all(|v| v.is_finite()) {
                return Err(Error::InvalidTarget(format!(
                    "target of `{name}` has a non-finite position"
                )));
            }
            if t.mode == GoalMode::FullPose {
                if !t.pose.is_finite() {
                    return Err(Error::InvalidTarget(format!(
                        "target of `{name}` has a non-finite rotation"
                    )));
                }
                let err = t.pose.orthonormality_error();
                if err.is_nan() || err > ORTHONORMALITY_TOLERANCE {
                    return Err(Error::InvalidTarget(format!(
                        "target rotation of `{name}` is not orthonormal (|RᵀR − I| = {err:e} > {ORTHONORMALITY_TOLERANCE:e})"
                    )));
                }
                if t.pose.rotation_matrix().determinant() <= 0.0 {
                    return Err(Error::InvalidTarget(format!(
                        "target rotation of `{name}` is a reflection (determinant ≤ 0)"
                    )));
                }
            }
            if let Some(tol) = &t.axis_tolerance {
                if let Some(v) = tol.iter().find(|v| v.is_nan() || **v <= 0.0) {
                    return Err(Error::InvalidTarget(format!(
                        "per-axis tolerance of `{name}` must be positive (or infinite), got {v}"
                    )));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::builtin;

    #[test]
    fn accepts_fk_targets_and_rejects_malformed_ones() -> Result<()> {
        let r = builtin("articulated6_big")?;
        let g = Goal::from_fk(&r, &r.middle())?;
        g.check(&r)?;

        let mut wrong_count = g.clone();
        wrong_count.targets.push(wrong_count.targets[0].clone());
        assert!(matches!(
            wrong_count.check(&r),
            Err(Error::InvalidTarget(_))
        ));

        let mut nan = g.clone();
        nan.targets[0].pose.p[1] = f64::NAN;
        assert!(matches!(nan.check(&r), Err(Error::InvalidTarget(_))));

        let mut skew = g.clone();
        skew.targets[0].pose.x[0] += 1e-3;
        assert!(matches!(skew.check(&r), Err(Error::InvalidTarget(_))));

        let mut tiny_skew = g.clone();
        tiny_skew.targets[0].pose.x[0] += 1e-9;
        tiny_skew.check(&r)?;

        let mut mirror = g.clone();
        mirror.targets[0].pose.z = mirror.targets[0].pose.z.map(|v| -v);
        assert!(matches!(mirror.check(&r), Err(Error::InvalidTarget(_))));

        let mut bad_tol = g.clone();
        bad_tol.targets[0].axis_tolerance = Some([1.0, 1.0, 0.0, 1.0, 1.0, 1.0]);
        assert!(matches!(bad_tol.check(&r), Err(Error::InvalidTarget(_))));
        let mut free_axis = g;
        free_axis.targets[0].axis_tolerance = Some([1.0, 1.0, 1.0, 1.0, 1.0, f64::INFINITY]);
        free_axis.check(&r)?;
        Ok(())
    }

    #[test]
    fn position_only_ignores_rotation() -> Result<()> {
        let r = builtin("articulated3")?;
        let mut g = Goal::position_only(vec![[100.0, 0.0, 50.0]]);
        g.targets[0].pose.x = [f64::NAN; 3];
        g.check(&r)?;
        Ok(())
    }
}
