//! Success tolerances — physical, in SI units — and the one rule that decides whether an
//! end-effector has met its target ([`EeTarget::is_met`]), used by the objective, LM and every
//! report.

use super::{EeTarget, GoalMode};
use crate::error::{Error, Result};
use crate::kinematics::rotation_error_vector;
use crate::model::{Frame, LengthUnit};
use serde::{Deserialize, Serialize};

/// Physical success tolerances, in SI units (converted through the robot's unit when used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Position tolerance in metres (default 1e-6 m = 1 µm).
    pub position_m: f64,
    /// Orientation tolerance in radians (default 1e-6 rad).
    pub orientation_rad: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            position_m: 1e-6,
            orientation_rad: 1e-6,
        }
    }
}

impl Tolerances {
    /// Checks that both tolerances are positive and finite.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [
            ("position tolerance", self.position_m),
            ("orientation tolerance", self.orientation_rad),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidConfig(format!(
                    "{name} must be positive and finite, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// The position tolerance in `unit`.
    pub fn position_in(&self, unit: LengthUnit) -> f64 {
        unit.from_metres(self.position_m)
    }
}

/// [`Tolerances`] in a robot's units: position in its length unit, orientation in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedTolerances {
    /// Position tolerance (robot length unit).
    pub position: f64,
    /// Orientation tolerance (rad).
    pub orientation: f64,
}

impl Tolerances {
    /// These tolerances in a robot of length unit `unit`.
    pub fn resolve(&self, unit: LengthUnit) -> ResolvedTolerances {
        ResolvedTolerances {
            position: self.position_in(unit),
            orientation: self.orientation_rad,
        }
    }
}

impl EeTarget {
    /// The position difference `p* − p` and the rotation vector `ω` with `R* = exp([ω]×)·R`
    /// (base frame) from a reached `pose` to this target.
    pub fn error_components(&self, pose: &Frame) -> ([f64; 3], [f64; 3]) {
        let dp = [
            self.pose.p[0] - pose.p[0],
            self.pose.p[1] - pose.p[1],
            self.pose.p[2] - pose.p[2],
        ];
        (dp, rotation_error_vector(pose, &self.pose))
    }

    /// Whether a reached pose meets this target: `ep` is the position distance and `er` the
    /// rotation angle to the target; `components` returns the position difference
    /// `p* − p` and the rotation vector `ω` with `R* = exp([ω]×)·R` (base frame), and is only
    /// called when the target has per-axis tolerances. Without them the norms are bounded by
    /// `tol`; with them each component by its own bound. Orientation is ignored for
    /// position-only targets.
    #[inline]
    pub fn is_met(
        &self,
        ep: f64,
        er: f64,
        tol: ResolvedTolerances,
        components: impl FnOnce() -> ([f64; 3], [f64; 3]),
    ) -> bool {
        let full = self.mode == GoalMode::FullPose;
        match &self.axis_tolerance {
            None => ep <= tol.position && (!full || er <= tol.orientation),
            Some(at) => {
                let (dp, w) = components();
                (0..3).all(|i| dp[i].abs() <= at[i])
                    && (!full || (0..3).all(|i| w[i].abs() <= at[3 + i]))
            }
        }
    }
}
