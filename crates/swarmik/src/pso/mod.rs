//! Particle swarm optimisation: the swarm loop, parameter schedules, mutation, observers.
//!
//! The engine is generic over [`Objective`]; the algorithm, with the paper and literature
//! references of every formula, is described in `docs/swarm.md`.
//!
//! ```
//! use swarmik::pso::{Objective, Swarm, SwarmConfig, NoObserver, NoPolish};
//!
//! /// The sphere function on [-5, 5]^3.
//! struct Sphere { lo: [f64; 3], hi: [f64; 3] }
//! impl Objective for Sphere {
//!     type Workspace = ();
//!     fn dim(&self) -> usize { 3 }
//!     fn lower(&self) -> &[f64] { &self.lo }
//!     fn upper(&self) -> &[f64] { &self.hi }
//!     fn workspace(&self) {}
//!     fn evaluate(&self, _: &mut (), xs: &[f64], out: &mut [f64]) {
//!         for (x, f) in xs.chunks_exact(3).zip(out) {
//!             *f = x.iter().map(|v| v * v).sum();
//!         }
//!     }
//! }
//!
//! let obj = Sphere { lo: [-5.0; 3], hi: [5.0; 3] };
//! let config = SwarmConfig { iterations: 500, ..Default::default() }.with_preset("spso")?;
//! let swarm = Swarm::new(config.check()?);
//! let outcome = swarm.run(&obj, 42, &mut NoObserver, &mut NoPolish)?;
//! assert!(outcome.best_fitness < 1e-10);
//! # Ok::<(), swarmik::Error>(())
//! ```

pub mod config;
pub mod mutation;
pub mod objective;
pub mod observer;
pub mod polish;
pub mod schedule;
pub mod swarm;

pub use config::{BoundaryMode, SwarmConfig, ValidSwarmConfig};
pub use mutation::{MutationConfig, StagnationDetector};
pub use objective::Objective;
pub use observer::{CurveRecorder, IterationState, NoObserver, Observer};
pub use polish::{NoPolish, Polish};
pub use schedule::{
    constriction_factor, preset, preset_names, preset_with_range, CoefficientLaw, InertiaLaw,
    MldiwVariant, Preset, Schedule,
};
pub use swarm::{check_box, run_simple, StopReason, Swarm, SwarmOutcome};
