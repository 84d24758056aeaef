//! The `swarmik` Python module (PyO3): robots, forward kinematics, Jacobians and IK solvers
//! over NumPy arrays. The Python-facing documentation is in `python/swarmik/__init__.pyi` and
//! the docstrings; `README.md` of this crate shows how to install it.

mod arrays;
mod errors;
mod experiment;
mod robot;
mod solver;

use pyo3::prelude::*;

/// Names of the built-in robots.
#[pyfunction]
fn builtin_robots() -> Vec<&'static str> {
    swarmik::model::builtin_names()
}

/// The compiled module `swarmik._swarmik`, re-exported by the `swarmik` package.
#[pymodule]
fn _swarmik(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<solver::PySolver>()?;
    m.add_class::<solver::PySolution>()?;
    m.add_class::<solver::PyBatch>()?;
    m.add_class::<solver::PyTrack>()?;
    m.add_function(wrap_pyfunction!(solver::ik, m)?)?;
    m.add_function(wrap_pyfunction!(solver::algorithms, m)?)?;
    m.add_function(wrap_pyfunction!(solver::batch_seed, m)?)?;
    m.add_function(wrap_pyfunction!(builtin_robots, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::run_experiment, m)?)?;
    m.add("SwarmikError", py.get_type::<errors::SwarmikError>())?;
    m.add(
        "InvalidRobotError",
        py.get_type::<errors::InvalidRobotError>(),
    )?;
    m.add(
        "InvalidJointsError",
        py.get_type::<errors::InvalidJointsError>(),
    )?;
    m.add(
        "InvalidTargetError",
        py.get_type::<errors::InvalidTargetError>(),
    )?;
    m.add(
        "InvalidConfigError",
        py.get_type::<errors::InvalidConfigError>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "QUATERNION_NORM_TOLERANCE",
        arrays::QUATERNION_NORM_TOLERANCE,
    )?;
    Ok(())
}
