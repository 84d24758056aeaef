//! `swarmik.Robot`: a robot model, its forward kinematics and Jacobian.

use crate::arrays::{frames_to_vec, joint_rows, joints, to_numpy, F64Array};
use crate::errors::to_py;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;
use std::sync::Arc;
use swarmik::kinematics::FkWorkspace;
use swarmik::Frame;

/// Where a robot came from: enough to rebuild it in another process (pickling).
#[derive(Clone, Debug)]
pub enum Source {
    /// A built-in robot.
    Builtin(String),
    /// The text of a robot file (TOML) and the name it was read under.
    RobotFile { text: String, file: String },
    /// The text of a URDF with its base link and tips.
    Urdf {
        text: String,
        base: String,
        tips: Vec<String>,
    },
}

impl Source {
    fn build(&self) -> swarmik::Result<swarmik::Robot> {
        match self {
            Source::Builtin(n) => swarmik::model::builtin(n),
            Source::RobotFile { text, file } => {
                swarmik::model::RobotFile::parse(text, file)?.build()
            }
            Source::Urdf { text, base, tips } => {
                let t: Vec<&str> = tips.iter().map(String::as_str).collect();
                swarmik::model::urdf::from_str(text, base, &t)
            }
        }
    }

    fn to_state(&self) -> (String, String, String, Vec<String>) {
        match self {
            Source::Builtin(n) => ("builtin".into(), n.clone(), String::new(), vec![]),
            Source::RobotFile { text, file } => ("file".into(), text.clone(), file.clone(), vec![]),
            Source::Urdf { text, base, tips } => {
                ("urdf".into(), text.clone(), base.clone(), tips.clone())
            }
        }
    }
}

/// A robot: joints with limits, one or more end-effectors, a length unit.
///
/// Immutable and shareable between threads; pickles (by its source text).
#[pyclass(name = "Robot", module = "swarmik", frozen)]
pub struct PyRobot {
    /// The model.
    pub inner: Arc<swarmik::Robot>,
    source: Source,
}

fn read(path: &str) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|source| {
        to_py(swarmik::Error::Io {
            path: path.to_string(),
            source,
        })
    })
}

impl PyRobot {
    fn from_source(source: Source) -> PyResult<PyRobot> {
        let inner = Arc::new(source.build().map_err(to_py)?);
        Ok(PyRobot { inner, source })
    }
}

#[pymethods]
impl PyRobot {
    /// A built-in robot: ``scara4``, ``articulated3``, ``articulated6_small``,
    /// ``articulated6_big``, ``stanford6``, ``dual_arm17`` (see ``swarmik.builtin_robots()``).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<PyRobot> {
        PyRobot::from_source(Source::Builtin(name.to_string()))
    }

    /// A robot file (TOML; see docs/robot-files.md).
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<PyRobot> {
        let p = path.display().to_string();
        let text = read(&p)?;
        PyRobot::from_source(Source::RobotFile { text, file: p })
    }

    /// A robot from the text of a robot file (TOML).
    #[staticmethod]
    fn from_toml(text: String) -> PyResult<PyRobot> {
        PyRobot::from_source(Source::RobotFile {
            text,
            file: "<string>".into(),
        })
    }

    /// A URDF robot: the chain from ``base`` (a link name) to ``tips`` (one link name, or
    /// several for a tree). Lengths in metres.
    #[staticmethod]
    #[pyo3(signature = (path, base, tips))]
    fn from_urdf(
        path: std::path::PathBuf,
        base: String,
        tips: &Bound<'_, PyAny>,
    ) -> PyResult<PyRobot> {
        let text = read(&path.display().to_string())?;
        PyRobot::from_urdf_string(text, base, tips)
    }

    /// A URDF robot from the URDF text (see ``from_urdf``).
    #[staticmethod]
    #[pyo3(signature = (text, base, tips))]
    fn from_urdf_string(text: String, base: String, tips: &Bound<'_, PyAny>) -> PyResult<PyRobot> {
        let tips: Vec<String> = match tips.extract::<String>() {
            Ok(s) => vec![s],
            Err(_) => tips.extract()?,
        };
        PyRobot::from_source(Source::Urdf { text, base, tips })
    }

    /// Rebuilds a pickled robot.
    #[staticmethod]
    #[pyo3(name = "_from_state")]
    fn from_state(kind: &str, a: String, b: String, tips: Vec<String>) -> PyResult<PyRobot> {
        let source = match kind {
            "builtin" => Source::Builtin(a),
            "file" => Source::RobotFile { text: a, file: b },
            "urdf" => Source::Urdf {
                text: a,
                base: b,
                tips,
            },
            _ => {
                return Err(crate::errors::InvalidRobotError::new_err(format!(
                    "unknown robot source `{kind}`"
                )))
            }
        };
        PyRobot::from_source(source)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = slf.get_type().getattr("_from_state")?;
        let (k, a, b, t) = slf.get().source.to_state();
        PyTuple::new(py, [ctor, (k, a, b, t).into_pyobject(py)?.into_any()])
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyRobot>() {
            Ok(o) => *self.inner == *o.get().inner,
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "Robot('{}', dof={}, end_effectors={:?}, unit='{}')",
            r.name(),
            r.dof(),
            r.end_effectors()
                .iter()
                .map(|e| e.name.as_str())
                .collect::<Vec<_>>(),
            r.unit().symbol()
        )
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// A one-line description (may be empty).
    #[getter]
    fn description(&self) -> String {
        self.inner.description().to_string()
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Joint names, in the flat joint order every joint vector uses.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// ``"revolute"`` or ``"prismatic"`` per joint.
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.inner
            .joints()
            .iter()
            .map(|j| j.kind.as_str())
            .collect()
    }

    /// Joint limits, shape (dof, 2): [lower, upper] per joint (rad, or the robot's unit).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> = self
            .inner
            .joints()
            .iter()
            .flat_map(|j| [j.lower, j.upper])
            .collect();
        to_numpy(py, &[self.inner.dof(), 2], v)
    }

    /// The middle of the limits, shape (dof,).
    #[getter]
    fn middle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy(py, &[self.inner.dof()], self.inner.middle())
    }

    /// The length unit of every length (positions, prismatic joints): ``"mm"`` or ``"m"``.
    #[getter]
    fn unit(&self) -> &'static str {
        self.inner.unit().symbol()
    }

    /// End-effector names (the order of poses for trees).
    #[getter]
    fn end_effectors(&self) -> Vec<String> {
        self.inner
            .end_effectors()
            .iter()
            .map(|e| e.name.clone())
            .collect()
    }

    /// Number of end-effectors.
    #[getter]
    fn n_ee(&self) -> usize {
        self.inner.end_effectors().len()
    }

    /// Whether ``q`` (shape (dof,)) lies inside the joint limits.
    fn within_limits(&self, q: F64Array<'_>) -> PyResult<bool> {
        let q = joints(&self.inner, &q)?;
        Ok(self.inner.within_limits(&q))
    }

    /// Forward kinematics of ``q`` (shape (dof,)): the 4×4 pose of the end-effector, or
    /// (n_ee, 4, 4) for robots with several. Positions in the robot's unit.
    fn fk<'py>(&self, py: Python<'py>, q: F64Array<'py>) -> PyResult<Bound<'py, PyAny>> {
        let q = joints(&self.inner, &q)?;
        let frames = self.inner.fk(&q).map_err(to_py)?;
        let n = frames.len();
        let shape: &[usize] = if n == 1 { &[4, 4] } else { &[n, 4, 4] };
        to_numpy(py, shape, frames_to_vec(&frames))
    }

    /// Forward kinematics of many joint vectors, ``Q`` of shape (N, dof): (N, 4, 4), or
    /// (N, n_ee, 4, 4) for robots with several end-effectors. Runs on all cores without the
    /// GIL; the values are those of ``fk``, bit for bit.
    fn fk_batch<'py>(&self, py: Python<'py>, q: F64Array<'py>) -> PyResult<Bound<'py, PyAny>> {
        let robot = &self.inner;
        let (qs, n) = joint_rows(robot, &q)?;
        let (dof, ne) = (robot.dof(), robot.end_effectors().len());
        let qs: &[f64] = &qs;
        let out: Vec<f64> = py.detach(|| {
            let mut frames = vec![Frame::IDENTITY; n * ne];
            const CHUNK: usize = 256;
            frames
                .par_chunks_mut(CHUNK * ne)
                .enumerate()
                .for_each(|(c, out)| {
                    let mut ws = FkWorkspace::new(robot);
                    for (k, o) in out.chunks_mut(ne).enumerate() {
                        let i = c * CHUNK + k;
                        robot.fk_into(&qs[i * dof..(i + 1) * dof], &mut ws, o);
                    }
                });
            frames_to_vec(&frames)
        });
        let shape: Vec<usize> = if ne == 1 {
            vec![n, 4, 4]
        } else {
            vec![n, ne, 4, 4]
        };
        to_numpy(py, &shape, out)
    }

    /// The geometric Jacobian at ``q``, shape (6·n_ee, dof): rows 6k..6k+3 are end-effector
    /// k's linear velocity (robot unit per joint unit), rows 6k+3..6k+6 its angular velocity
    /// (rad per joint unit), both in the base frame.
    fn jacobian<'py>(&self, py: Python<'py>, q: F64Array<'py>) -> PyResult<Bound<'py, PyAny>> {
        let q = joints(&self.inner, &q)?;
        let j = self.inner.jacobian(&q).map_err(to_py)?;
        let (r, c) = (j.nrows(), j.ncols());
        let mut v = Vec::with_capacity(r * c);
        for i in 0..r {
            for k in 0..c {
                v.push(j[(i, k)]);
            }
        }
        to_numpy(py, &[r, c], v)
    }

    /// The robot file (TOML) or URDF text this robot was built from (empty for built-ins).
    #[getter]
    fn source_text(&self) -> String {
        match &self.source {
            Source::Builtin(_) => String::new(),
            Source::RobotFile { text, .. } | Source::Urdf { text, .. } => text.clone(),
        }
    }
}
