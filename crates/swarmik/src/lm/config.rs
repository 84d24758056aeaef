//! Settings of [`refine`](super::refine())(super::refine) and their checked form.

use crate::error::{Error, Result};
use crate::goal::{ResolvedTolerances, Tolerances};
use crate::model::Robot;
use serde::{Deserialize, Serialize};

/// Settings of [`refine`](super::refine()). Check them once with [`RefineConfig::check`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefineConfig {
    /// Largest number of LM iterations of one run (each evaluates FK and the Jacobian once).
    pub max_iterations: usize,
    /// Weight λ of the orientation rows (robot length unit per rad); `None` = a quarter of the
    /// robot's [`Robot::reach`], a lever arm of the robot's size, so that rotation and
    /// translation errors weigh alike while the search is far from a solution (or, for a robot
    /// without lengths, one robot unit per radian).
    pub orientation_weight: Option<f64>,
    /// Initial damping μ₀ (dimensionless: relative to the Marquardt scaling `D`).
    pub initial_damping: f64,
    /// Smallest damping μ (keeps the rank-deficient systems of e.g. `stanford6` regular).
    pub min_damping: f64,
    /// A run stops ([`RefineStop::DampingLimit`](super::RefineStop::DampingLimit)) when μ grows beyond this.
    pub max_damping: f64,
    /// A run stops ([`RefineStop::Stalled`](super::RefineStop::Stalled)) when the cost has not fallen below
    /// `stall_ratio` times its value of `stall_iterations` iterations ago; 0 disables this.
    pub stall_iterations: usize,
    /// See `stall_iterations`; in `(0, 1)`.
    pub stall_ratio: f64,
    /// Extra iterations after the tolerances are met, each kept only if it lowers the cost,
    /// to push the error towards machine precision.
    pub polish_steps: usize,
    /// Redundant robots (more joints than residual rows) only: weight κ of the joint-limit
    /// term of the step's joint weights. A joint that the gradient drives towards its nearer
    /// limit has its weight multiplied by `1 + κ·|∂H/∂q|` with Chan and Dubey's
    /// `H = Σ (u−l)² / (4 (u−q)(q−l))`, so the redundancy is spent on keeping joints off their
    /// limits; 0 disables this.
    pub limit_weight: f64,
    /// Redundant robots only: a step that leaves the joint box is first shortened towards the
    /// box, to no less than this fraction of it, then projected; 1 = plain projection.
    pub min_step_fraction: f64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        RefineConfig {
            max_iterations: 100,
            orientation_weight: None,
            initial_damping: 0.1,
            min_damping: 1e-10,
            max_damping: 1e10,
            stall_iterations: 5,
            stall_ratio: 0.5,
            polish_steps: 2,
            limit_weight: 0.1,
            min_step_fraction: 0.6,
        }
    }
}

impl RefineConfig {
    /// Checks every value and returns the validated configuration.
    pub fn check(&self) -> Result<ValidRefineConfig> {
        let bad = |m: String| Err(Error::InvalidConfig(format!("refine: {m}")));
        if self.max_iterations == 0 {
            return bad("max_iterations must be at least 1".into());
        }
        if let Some(w) = self.orientation_weight {
            if !(w.is_finite() && w >= 0.0) {
                return bad(format!(
                    "orientation_weight must be finite and ≥ 0, got {w}"
                ));
            }
        }
        let (d0, dmin, dmax) = (self.initial_damping, self.min_damping, self.max_damping);
        if !(dmin.is_finite() && dmin > 0.0 && d0.is_finite() && dmax.is_finite()) {
            return bad(format!(
                "damping values must be finite and min_damping positive, got initial {d0}, min {dmin}, max {dmax}"
            ));
        }
        if !(dmin <= d0 && d0 < dmax) {
            return bad(format!(
                "need min_damping ≤ initial_damping < max_damping, got {dmin}, {d0}, {dmax}"
            ));
        }
        let kw = self.limit_weight;
        if !(kw.is_finite() && kw >= 0.0) {
            return bad(format!("limit_weight must be finite and ≥ 0, got {kw}"));
        }
        let sf = self.min_step_fraction;
        if !(sf > 0.0 && sf <= 1.0) {
            return bad(format!("min_step_fraction must lie in (0, 1], got {sf}"));
        }
        let sr = self.stall_ratio;
        if !(sr > 0.0 && sr < 1.0) {
            return bad(format!("stall_ratio must lie in (0, 1), got {sr}"));
        }
        Ok(ValidRefineConfig {
            cfg: self.clone(),
            tolerances: Tolerances::default(),
        })
    }
}

/// A [`RefineConfig`] that passed [`RefineConfig::check`], with the success [`Tolerances`]
/// it refines to (the defaults, 1 µm and 1 µrad, unless set by
/// [`ValidRefineConfig::with_tolerances`]). The default configuration is valid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ValidRefineConfig {
    cfg: RefineConfig,
    tolerances: Tolerances,
}

impl ValidRefineConfig {
    /// The checked values.
    pub fn config(&self) -> &RefineConfig {
        &self.cfg
    }

    /// The same configuration refining to `tolerances` (checked: positive and finite).
    pub fn with_tolerances(mut self, tolerances: Tolerances) -> Result<ValidRefineConfig> {
        tolerances.check()?;
        self.tolerances = tolerances;
        Ok(self)
    }

    /// The success tolerances.
    pub fn tolerances(&self) -> Tolerances {
        self.tolerances
    }

    /// The success tolerances in `robot`'s units.
    pub fn resolved_tolerances(&self, robot: &Robot) -> ResolvedTolerances {
        self.tolerances.resolve(robot.unit())
    }

    /// The position tolerance in `robot`'s unit.
    pub fn position_tolerance(&self, robot: &Robot) -> f64 {
        self.tolerances.position_in(robot.unit())
    }

    /// The orientation weight λ in `robot`'s length unit per rad.
    pub fn orientation_weight(&self, robot: &Robot) -> f64 {
        self.cfg.orientation_weight.unwrap_or_else(|| {
            let r = robot.reach();
            if r.is_finite() && r > f64::MIN_POSITIVE {
                0.25 * r
            } else {
                // No lengths at all (a wrist, a gimbal): only the orientation rows carry
                // information, and one robot unit per radian weighs them as the position rows.
                1.0
            }
        })
    }
}
