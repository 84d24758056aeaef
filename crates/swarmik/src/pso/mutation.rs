//! MuPSO: stagnation detection and the mutation step (docs/swarm.md (MuPSO), OURS reconstruction; the rule
//! is in the paper's ref. \[1\], not in our copy).
//!
//! 1. Stagnation: the global best improved by less than `min_relative_improvement` (relative)
//!    for `stall_iterations` iterations, or the swarm diversity (mean distance to the centroid
//!    divided by the box diagonal) fell below `min_diversity`.
//! 2. Then the worst `resample_fraction` of the particles (by personal-best fitness) are
//!    re-sampled uniformly in the box with fresh velocities, and `gbest_trials` Gaussian
//!    mutations of the global best with `σ_j = (sigma_scale·(1 − τ) + sigma_floor)·(hi_j − lo_j)`
//!    are tried, each accepted only if it is better. The best-so-far is never lost.
//! 3. The stagnation counter is reset.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::check::nonneg;
use crate::error::{Error, Result};

/// Every constant of the MuPSO rule (docs/swarm.md, MuPSO).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MutationConfig {
    /// `K`: iterations without a significant gbest improvement that count as stagnation (50).
    pub stall_iterations: usize,
    /// `ε_rel`: an improvement smaller than `ε_rel·|f_best|` is not significant (1e-6).
    pub min_relative_improvement: f64,
    /// Diversity (mean distance to the centroid / box diagonal) below which the swarm counts
    /// as collapsed (1e-3). 0 disables the diversity test.
    pub min_diversity: f64,
    /// Fraction of the particles, the worst by personal best, that are re-sampled (0.5).
    /// At most `swarm_size − 1` particles are re-sampled.
    pub resample_fraction: f64,
    /// Whether a re-sampled particle also forgets its personal best (true; OURS). If false it
    /// keeps being pulled back towards its old personal best.
    pub reset_pbest: bool,
    /// Scale of the Gaussian step that decays with time: `σ = (sigma_scale·(1 − τ) +
    /// sigma_floor)·(hi − lo)` (0.1).
    pub sigma_scale: f64,
    /// Constant part of the Gaussian step (0.01).
    pub sigma_floor: f64,
    /// Number of Gaussian mutations of gbest tried per stagnation event (1); each costs one
    /// fitness evaluation.
    pub gbest_trials: usize,
}

impl Default for MutationConfig {
    fn default() -> Self {
        Self {
            stall_iterations: 50,
            min_relative_improvement: 1e-6,
            min_diversity: 1e-3,
            resample_fraction: 0.5,
            reset_pbest: true,
            sigma_scale: 0.1,
            sigma_floor: 0.01,
            gbest_trials: 1,
        }
    }
}

impl MutationConfig {
    /// Rejects out-of-range constants, naming the field.
    pub fn check(&self) -> Result<()> {
        if self.stall_iterations == 0 {
            return Err(Error::InvalidConfig(
                "mutation.stall_iterations must be >= 1".into(),
            ));
        }
        nonneg(
            "mutation.min_relative_improvement",
            self.min_relative_improvement,
        )?;
        nonneg("mutation.min_diversity", self.min_diversity)?;
        if !(self.resample_fraction.is_finite() && (0.0..=1.0).contains(&self.resample_fraction)) {
            return Err(Error::InvalidConfig(format!(
                "mutation.resample_fraction must lie in [0, 1], got {}",
                self.resample_fraction
            )));
        }
        nonneg("mutation.sigma_scale", self.sigma_scale)?;
        nonneg("mutation.sigma_floor", self.sigma_floor)
    }

    /// Number of particles re-sampled in a swarm of `n`.
    pub fn resample_count(&self, n: usize) -> usize {
        ((n as f64 * self.resample_fraction).floor() as usize).min(n.saturating_sub(1))
    }

    /// The relative step `σ/(hi − lo)` at `τ`.
    #[inline]
    pub fn sigma_factor(&self, tau: f64) -> f64 {
        self.sigma_scale * (1.0 - tau.clamp(0.0, 1.0)) + self.sigma_floor
    }
}

/// The stagnation counter of step 1.
#[derive(Clone, Debug)]
pub struct StagnationDetector {
    reference: f64,
    stalled: usize,
}

impl Default for StagnationDetector {
    fn default() -> Self {
        Self::new()
    }
}

impl StagnationDetector {
    /// A detector that has seen nothing yet.
    pub fn new() -> Self {
        Self {
            reference: f64::INFINITY,
            stalled: 0,
        }
    }

    /// Iterations since the last significant improvement.
    pub fn stalled(&self) -> usize {
        self.stalled
    }

    /// Records the gbest fitness after one iteration; returns whether it improved
    /// significantly (by more than `eps_rel·|reference|`).
    pub fn record(&mut self, best: f64, eps_rel: f64) -> bool {
        let significant = if self.reference.is_finite() {
            best < self.reference && self.reference - best > eps_rel * self.reference.abs()
        } else {
            best < self.reference
        };
        if significant {
            self.reference = best;
            self.stalled = 0;
        } else {
            self.stalled += 1;
        }
        significant
    }

    /// Whether the swarm counts as stagnated (counter ≥ `K`, or diversity below the threshold).
    pub fn stagnated(&self, cfg: &MutationConfig, diversity: Option<f64>) -> bool {
        self.stalled >= cfg.stall_iterations || diversity.is_some_and(|d| d < cfg.min_diversity)
    }

    /// Step 3: resets the counter, taking `best` as the new reference.
    pub fn reset(&mut self, best: f64) {
        self.reference = best;
        self.stalled = 0;
    }
}

/// A standard normal draw (Box–Muller; one of the pair is used so the stream stays simple).
#[inline]
pub fn standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    // u1 in (0, 1] so that ln(u1) is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
