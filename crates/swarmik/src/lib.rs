//! # swarmik
//!
//! Robot inverse kinematics (IK) with particle swarms and Levenberg–Marquardt, for any serial
//! or branched manipulator (DH tables, general segments, URDF) with revolute and prismatic
//! joints and hard limits. It implements Umar et al., "Developing a New Robust Swarm-Based
//! Algorithm for Robot Analysis" (Mathematics 2020), and refines solutions to machine
//! precision.
//!
//! ## Forward and inverse kinematics in a few lines
//!
//! ```
//! use swarmik::{Goal, Robot};
//!
//! let robot = Robot::builtin("articulated6_big")?; // the paper's big 6-DOF arm, in mm
//! let q = [0.3, 0.2, -0.5, 0.4, 0.6, 0.1];         // radians
//! let pose = robot.fk(&q)?[0];                     // one end-effector: one frame
//!
//! let sol = swarmik::ik(&robot, &Goal::pose(pose))?; // the default solver
//! assert!(sol.success);                              // within 1 µm and 1 µrad, by FK
//! println!("joints {:?}, error {:.1e} mm", sol.joints, sol.position_error[0]);
//! # Ok::<(), swarmik::Error>(())
//! ```
//!
//! Anything else is a [`Solver`] built from its `Default` ([`Solver::timeout_ms`],
//! [`Solver::algorithm`] with an [`Algorithm`], [`Solver::tolerances`], ...). Targets as the
//! CLI reads them are [`Target`]s (serde); robots come from [`Robot::builtin`],
//! [`Robot::from_file`] (TOML) or [`model::urdf`].
//!
//! ## Where things are
//!
//! * [`model`] — the robot: joints, frames, segments in a tree, robot files, built-ins, URDF;
//! * [`kinematics`] — FK (single and batch), the Jacobian, the pose error;
//! * [`goal`] — goals, targets, tolerances and the one "target met" rule;
//! * [`pso`] — the swarm engine, the paper's schedules (PSO1–PSO13), mutation (MuPSO);
//! * [`lm`] — Levenberg–Marquardt refinement and restarts;
//! * [`ik`](mod@ik) — the pose objective, the [`Solver`] and its algorithms, several solutions,
//!   trajectories;
//! * [`seed`] — the one seed derivation; [`stop`] — the one stop-reason enum;
//! * [`bench_ik`] — the TRAC-IK benchmark protocol.
//!
//! * [`simd`] — the AVX2/AVX-512 kernels behind the batch FK, the swarm's fitness, move and
//!   random words, each with a portable twin, and the CPU dispatch (`SWARMIK_CPU`).

pub mod analytic;
pub mod bench_ik;
pub mod collision;
#[macro_use]
pub mod simd;
pub mod error;
pub mod goal;
pub mod ik;
pub mod kinematics;
pub mod lm;
pub mod model;
pub mod pso;
pub mod seed;
pub mod stop;

pub use error::{Error, Result};
pub use goal::{EeTarget, Goal, GoalMode, Target, Tolerances};
pub use ik::{Algorithm, SolveReport, Solver, SolverConfig};
pub use model::{Frame, LengthUnit, Robot};
pub use stop::StopReason;

/// Solves `goal` for `robot` with the default solver (the hybrid, seed 0, tolerances 1 µm and
/// 1 µrad). Not reaching the goal is not an error: see [`SolveReport::success`].
///
/// ```
/// let robot = swarmik::Robot::builtin("articulated6_big")?;
/// let goal = swarmik::Goal::from_fk(&robot, &[0.3, 0.2, -0.5, 0.4, 0.6, 0.1])?;
/// let sol = swarmik::ik(&robot, &goal)?;
/// assert!(sol.success && sol.position_error[0] < 1e-3); // mm robot: 1e-3 mm = 1 µm
/// # Ok::<(), swarmik::Error>(())
/// ```
pub fn ik(robot: &Robot, goal: &Goal) -> Result<SolveReport> {
    Solver::default().solve(robot, goal)
}
