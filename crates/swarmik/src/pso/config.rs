//! Swarm configuration: plain data, checked once into a [`ValidSwarmConfig`] (docs/swarm.md).

use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::check::nonneg;
use super::mutation::MutationConfig;
use super::preset::SwarmPreset;
use super::schedule::Schedule;
use crate::error::{Error, Result};

fn default_penalty() -> f64 {
    2.0
}

fn default_widen() -> f64 {
    0.5
}

/// What happens to a particle that leaves the search box.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum BoundaryMode {
    /// Clamp the coordinate to the box and multiply that velocity component by −0.5
    /// (SPSO-2011 style; the default).
    #[default]
    Clamp,
    /// Mirror the coordinate at the violated bound and reverse that velocity component
    /// (then clamp, should the mirror image still be outside).
    Reflect,
    /// Re-sample the coordinate uniformly in the box, with a fresh velocity component.
    Resample,
    /// The paper mode (OURS, inferred from Tables 7–15): particles may leave the objective's
    /// box inside a box widened by `widen·(hi − lo)` on each side (clamped there as in
    /// [`BoundaryMode::Clamp`]); the fitness gets `+penalty` per coordinate outside
    /// `[lower, upper]`, and a point outside the box never counts as reaching the goal.
    /// The objective must accept points outside its own box.
    Penalty {
        /// Added per out-of-range coordinate (2).
        #[serde(default = "default_penalty")]
        penalty: f64,
        /// Widening per side as a fraction of the range (0.5: ±π/2 joints search ±π).
        #[serde(default = "default_widen")]
        widen: f64,
    },
}

impl BoundaryMode {
    /// The paper mode with its default constants.
    pub fn penalty() -> Self {
        Self::Penalty {
            penalty: default_penalty(),
            widen: default_widen(),
        }
    }
}

/// Everything that configures one swarm run. Build with `SwarmConfig { .., ..Default::default() }`
/// or deserialise it, then [`SwarmConfig::check`] it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwarmConfig {
    /// Number of particles (40, OURS).
    pub swarm_size: usize,
    /// `T`, the maximal number of iterations (3000, PAPER).
    pub iterations: usize,
    /// `k` in `v_max = k·(hi − lo)` (0.2); the clamp is always on.
    pub velocity_clamp: f64,
    /// Boundary handling.
    pub boundary: BoundaryMode,
    /// `(w, c1, c2)` over time (SPSO by default).
    pub schedule: Schedule,
    /// MuPSO mutation; `None` for plain PSO.
    pub mutation: Option<MutationConfig>,
    /// Stop as soon as `Objective::goal_reached` holds (true). If false, the run goes on to the
    /// other stop criteria and only records `goal_iteration`.
    pub stop_on_goal: bool,
    /// Budget of fitness evaluations; the run never exceeds it (≥ `swarm_size`).
    pub max_evaluations: Option<u64>,
    /// Wall-time budget in milliseconds (> 0), checked once per iteration.
    pub max_time_ms: Option<u64>,
    /// Stop once the best fitness is `<=` this value.
    pub target_fitness: Option<f64>,
}

impl Default for SwarmConfig {
    fn default() -> Self {
        Self {
            swarm_size: 40,
            iterations: 3000,
            velocity_clamp: 0.2,
            boundary: BoundaryMode::Clamp,
            schedule: Schedule::spso(),
            mutation: None,
            stop_on_goal: true,
            max_evaluations: None,
            max_time_ms: None,
            target_fitness: None,
        }
    }
}

impl SwarmConfig {
    /// This configuration with the schedule and mutation of the preset `name`
    /// (see [`super::preset_names`]).
    pub fn with_preset(self, name: &str) -> Result<Self> {
        Ok(self.with_swarm_preset(name.parse()?))
    }

    /// This configuration with the schedule and mutation of `preset`.
    pub fn with_swarm_preset(mut self, preset: SwarmPreset) -> Self {
        let p = preset.preset();
        self.schedule = p.schedule;
        self.mutation = p.mutation;
        self
    }

    /// The wall-time budget as a `Duration`.
    pub fn max_time(&self) -> Option<Duration> {
        self.max_time_ms.map(Duration::from_millis)
    }

    /// Checks every field; errors name the field.
    pub fn check(&self) -> Result<ValidSwarmConfig> {
        if self.swarm_size < 2 {
            return Err(Error::InvalidConfig(format!(
                "swarm_size must be >= 2, got {}",
                self.swarm_size
            )));
        }
        if self.iterations == 0 {
            return Err(Error::InvalidConfig("iterations must be >= 1".into()));
        }
        if !(self.velocity_clamp.is_finite() && self.velocity_clamp > 0.0) {
            return Err(Error::InvalidConfig(format!(
                "velocity_clamp must be finite and > 0, got {}",
                self.velocity_clamp
            )));
        }
        if let BoundaryMode::Penalty { penalty, widen } = self.boundary {
            nonneg("boundary.penalty", penalty)?;
            nonneg("boundary.widen", widen)?;
        }
        self.schedule.check()?;
        if let Some(m) = &self.mutation {
            m.check()?;
        }
        if let Some(e) = self.max_evaluations {
            if e < self.swarm_size as u64 {
                return Err(Error::InvalidConfig(format!(
                    "max_evaluations must be >= swarm_size ({}), got {e}",
                    self.swarm_size
                )));
            }
        }
        if self.max_time_ms == Some(0) {
            return Err(Error::InvalidConfig("max_time_ms must be > 0".into()));
        }
        if let Some(t) = self.target_fitness {
            if !t.is_finite() {
                return Err(Error::InvalidConfig(format!(
                    "target_fitness must be finite, got {t}"
                )));
            }
        }
        Ok(ValidSwarmConfig(self.clone()))
    }
}

/// A [`SwarmConfig`] that passed [`SwarmConfig::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct ValidSwarmConfig(SwarmConfig);

impl ValidSwarmConfig {
    /// The checked configuration.
    pub fn get(&self) -> &SwarmConfig {
        &self.0
    }

    /// Unwraps the checked configuration.
    pub fn into_inner(self) -> SwarmConfig {
        self.0
    }
}

impl std::ops::Deref for ValidSwarmConfig {
    type Target = SwarmConfig;
    fn deref(&self) -> &SwarmConfig {
        &self.0
    }
}
