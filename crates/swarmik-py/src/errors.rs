//! Python exceptions: every one a `ValueError` subclass carrying the Rust message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    swarmik,
    SwarmikError,
    PyValueError,
    "Base class of every swarmik error (a ValueError)."
);
create_exception!(
    swarmik,
    InvalidRobotError,
    SwarmikError,
    "An unknown robot name, an unreadable or malformed robot file or URDF, an inconsistent model."
);
create_exception!(
    swarmik,
    InvalidJointsError,
    SwarmikError,
    "A joint vector of the wrong length, with NaN or infinite values, or outside the limits."
);
create_exception!(
    swarmik,
    InvalidTargetError,
    SwarmikError,
    "A malformed target: wrong shape, NaN, a rotation that is not orthonormal, a bad quaternion."
);
create_exception!(
    swarmik,
    InvalidConfigError,
    SwarmikError,
    "A solver setting that is unknown or out of range."
);

/// The Python exception of a library error.
pub fn to_py(e: swarmik::Error) -> PyErr {
    use swarmik::Error as E;
    let msg = e.to_string();
    match e {
        E::UnknownRobot { .. }
        | E::Io { .. }
        | E::RobotFile { .. }
        | E::InvalidRobot(_)
        | E::Urdf(_) => InvalidRobotError::new_err(msg),
        E::JointCount { .. } | E::NonFiniteJoint { .. } | E::OutsideLimits { .. } => {
            InvalidJointsError::new_err(msg)
        }
        E::InvalidTarget(_) => InvalidTargetError::new_err(msg),
        E::InvalidConfig(_) | E::InvalidObjective(_) => InvalidConfigError::new_err(msg),
        // The library's error enum may grow; anything new is still a swarmik error.
        #[allow(unreachable_patterns)]
        _ => SwarmikError::new_err(msg),
    }
}

/// `InvalidTargetError(msg)`.
pub fn bad_target(msg: impl Into<String>) -> PyErr {
    InvalidTargetError::new_err(msg.into())
}

/// `InvalidJointsError(msg)`.
pub fn bad_joints(msg: impl Into<String>) -> PyErr {
    InvalidJointsError::new_err(msg.into())
}

/// `InvalidConfigError(msg)`.
pub fn bad_config(msg: impl Into<String>) -> PyErr {
    InvalidConfigError::new_err(msg.into())
}
