//! Particle swarm optimisation: the swarm loop, parameter schedules, mutation, observers.
//!
//! The engine is generic over [`Objective`]; the algorithm, with the paper and literature
//! references of every formula, is described in `docs/swarm.md`.
//!
//! ```
//! use swarmik::pso::{FnObjective, NoObserver, NoPolish, Swarm, SwarmConfig};
//!
//! // The sphere function on [-5, 5]³ (implement [`Objective`] directly to evaluate a
//! // whole swarm per call, as the IK objective does with its batch FK).
//! let obj = FnObjective::new(vec![-5.0; 3], vec![5.0; 3], |x: &[f64]| {
//!     x.iter().map(|v| v * v).sum()
//! });
//! let config = SwarmConfig { iterations: 500, ..Default::default() }.with_preset("spso")?;
//! let swarm = Swarm::new(config.check()?);
//! let outcome = swarm.run(&obj, 42, &mut NoObserver, &mut NoPolish)?;
//! assert!(outcome.best_fitness < 1e-10);
//! # Ok::<(), swarmik::Error>(())
//! ```

mod check;
pub mod config;
pub mod mutation;
pub mod objective;
pub mod observer;
pub mod polish;
pub mod preset;
pub mod schedule;
pub mod swarm;
mod words;

pub use config::{BoundaryMode, SwarmConfig, ValidSwarmConfig};
pub use mutation::{MutationConfig, StagnationDetector};
pub use objective::{FnObjective, Objective};
pub use observer::{CurveRecorder, IterationState, NoObserver, Observer};
pub use polish::{NoPolish, Polish};
pub use preset::{preset, preset_names, preset_with_range, Preset, RangedPreset, SwarmPreset};
pub use schedule::{constriction_factor, CoefficientLaw, InertiaLaw, MldiwVariant, Schedule};
pub use swarm::{check_box, run_simple, StopReason, Swarm, SwarmOutcome};
