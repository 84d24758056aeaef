//! Inverse kinematics: the pose-error objective, the [`Solver`] and its
//! algorithms, several distinct solutions, and trajectories.
//!
//! The common case is one call, [`crate::ik()`]; everything else is a [`Solver`] built from
//! its `Default` with builder methods.

mod algorithm;
pub mod objective;
pub mod solutions;
pub mod solve;
pub mod track;

pub use algorithm::Algorithm;
pub use objective::{PoseObjective, PoseWorkspace};
pub use solve::{HybridConfig, Solution, SolveReport, Solver, SolverConfig};
pub use track::{track, TrackConfig, TrackReport};
