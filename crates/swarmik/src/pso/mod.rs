//! Particle swarm optimisation: the swarm loop, parameter schedules, mutation, observers.

pub mod objective;

pub use objective::Objective;
