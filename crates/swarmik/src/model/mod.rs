//! The robot model: joints, rigid frames, DH and general segments arranged in a tree, and the
//! ways to build one — the TOML robot files, the six built-in paper robots and URDF import.
//!
//! A [`Robot`] is immutable data (parents as indices); the kinematics that evaluate it live in
//! [`crate::kinematics`]. Conventions are in `docs/kinematics.md`, the file formats in
//! `docs/robot-files.md` and `docs/urdf.md`.

mod builtin;
pub mod file;
pub mod frame;
pub mod joint;
pub mod robot;
pub mod urdf;

pub use builtin::{builtin, builtin_names, from_file, load, BUILTIN};
pub use file::{AngleUnit, ChainSpec, Convention, RobotFile, RowSpec, RowType, TransformSpec};
pub use frame::Frame;
pub use joint::{Joint, JointKind};
pub use robot::{EndEffector, EndEffectorSpec, FixedTransform, LengthUnit, Motion, Robot, Segment};
