//! The library's error type.

use thiserror::Error;

/// Everything that can go wrong when building a robot, reading a file or configuring a solver.
///
/// Not converging is **not** an error: solvers return a report with a stop reason.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// A robot name that is neither a built-in robot nor a readable file.
    #[error("unknown robot `{name}`; built-in robots are: {known}")]
    UnknownRobot {
        /// The name asked for.
        name: String,
        /// Comma-separated list of the built-in names.
        known: String,
    },
    /// A robot file that could not be read from disk.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The path.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A robot file that is not valid TOML or does not match the format.
    #[error("malformed robot file `{file}`: {message}")]
    RobotFile {
        /// File name (or `<builtin>` / `<string>`).
        file: String,
        /// What is wrong, with line and column where the parser gives them.
        message: String,
    },
    /// A robot model that is inconsistent (bad limits, empty chain, cycle, ...).
    #[error("invalid robot model: {0}")]
    InvalidRobot(String),
    /// A URDF file that cannot be turned into a model.
    #[error("URDF: {0}")]
    Urdf(String),
    /// An MJCF (MuJoCo XML) file that cannot be turned into a model.
    #[error("MJCF: {0}")]
    Mjcf(String),
    /// A joint vector with the wrong number of values.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// The robot's DOF.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A joint value that is NaN or infinite.
    #[error("joint {index} (`{name}`) is not a finite number: {value}")]
    NonFiniteJoint {
        /// Position in the flat joint vector.
        index: usize,
        /// Joint name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A joint value outside the joint's limits.
    #[error("joint {index} (`{name}`) = {value} is outside its limits [{lower}, {upper}]")]
    OutsideLimits {
        /// Position in the flat joint vector.
        index: usize,
        /// Joint name.
        name: String,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A joint value beyond what the kinematics accept (see
    /// [`crate::model::robot::MAX_ANGLE_RAD`] and [`crate::model::robot::MAX_REACH`]),
    /// whatever the limits.
    #[error("joint {index} (`{name}`) = {value:e} is beyond the kinematics' bound ±{bound:e}")]
    BeyondBound {
        /// Position in the flat joint vector.
        index: usize,
        /// Joint name.
        name: String,
        /// The value.
        value: f64,
        /// The bound (rad for revolute joints, robot unit for prismatic ones).
        bound: f64,
    },
    /// A computed result (a pose, an error) that is not finite.
    #[error("the result is not finite: {0}")]
    NonFiniteResult(String),
    /// A size (particles × joints, iterations, solutions) too large to allocate.
    #[error("too large: {0}")]
    TooLarge(String),
    /// A target that is malformed (wrong number of poses, NaN, non-orthonormal rotation...).
    #[error("invalid target: {0}")]
    InvalidTarget(String),
    /// A solver or experiment configuration value that is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// Collision geometry, a scene or an allowed-collision file that cannot be used (a bad
    /// shape, size, mesh or link name); the message names the item.
    #[error("collision: {0}")]
    Collision(String),
    /// An objective whose box cannot be searched (zero dimension, bad or missing bounds).
    #[error("invalid objective: {0}")]
    InvalidObjective(String),
}

/// Shorthand for `Result<T, swarmik::Error>`.
pub type Result<T> = std::result::Result<T, Error>;
