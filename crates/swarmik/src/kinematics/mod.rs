//! Kinematics: joints, DH and general segments arranged in a tree, forward kinematics
//! (single and batch), the geometric Jacobian and the pose error.
//!
//! Conventions are in `docs/kinematics.md`.

pub mod atan2;
pub mod fk;
pub mod frame;
pub mod joint;
pub mod joint_map;
pub mod pose_error;
pub mod robot;
pub mod sincos;

pub use fk::{BatchFk, BatchKernel, ChunkPoses, FkWorkspace, Lanes, PoseLanes, LANES};
pub use frame::Frame;
pub use joint::{Joint, JointKind};
pub use joint_map::{JointMap, JointRole, Mimic, ModelJoint};
pub use pose_error::{orientation_error, pose_errors, rotation_error_vector};
pub use robot::{EndEffector, EndEffectorSpec, FixedTransform, LengthUnit, Motion, Robot, Segment};
