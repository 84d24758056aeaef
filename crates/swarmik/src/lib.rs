//! # swarmik
//!
//! Robot inverse kinematics with particle swarms (the family of Umar et al., "Developing a New
//! Robust Swarm-Based Algorithm for Robot Analysis", Mathematics 2020), refined to machine
//! precision.
//!
//! * [`kinematics`] — robot model (DH and general segments in a tree), forward kinematics,
//!   batch FK, the geometric Jacobian, pose error;
//! * [`robots`] — robot files and the six built-in paper robots.
//!
//! ```
//! let robot = swarmik::robots::builtin("articulated3").unwrap();
//! let poses = robot.fk(&[0.1, 0.2, -0.3]).unwrap();
//! assert_eq!(poses.len(), 1);
//! ```

mod aligned;
pub mod bench_ik;
pub mod collision;
#[macro_use]
mod cpu;
pub mod error;
pub mod goal;
pub mod kinematics;
pub mod objective;
pub mod pso;
pub mod refine;
pub mod robots;
pub mod seed;
#[cfg(target_arch = "x86_64")]
mod simd;
pub mod solutions;
pub mod solve;
pub mod track;
pub mod urdf;

pub use error::{Error, Result};
pub use kinematics::{Frame, Robot};
