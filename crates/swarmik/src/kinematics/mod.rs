//! Kinematics of a [`Robot`](crate::model::Robot): forward kinematics (single and batch), the
//! geometric Jacobian, the pose error, and the portable sine/cosine and arctangent they use.
//!
//! Conventions are in `docs/kinematics.md`.

pub mod atan2;
pub mod fk;
pub mod pose_error;
pub mod sincos;

pub use fk::{BatchFk, BatchKernel, ChunkPoses, FkWorkspace, Lanes, PoseLanes, LANES};
pub use pose_error::{orientation_error, pose_errors, rotation_error_vector};
