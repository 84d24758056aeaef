//! `swarmik.Solver`, `swarmik.ik`, and their results.

use crate::arrays::{bools_to_numpy, joints, poses, to_numpy, F64Array};
use crate::errors::{bad_config, to_py};
use crate::robot::PyRobot;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rayon::prelude::*;
use std::sync::{Arc, OnceLock};
use swarmik::goal::Goal;
use swarmik::{SolveReport, Solver, SolverConfig};

/// The result of one solve.
#[pyclass(name = "Solution", module = "swarmik", frozen)]
pub struct PySolution {
    rep: SolveReport,
}

#[pymethods]
impl PySolution {
    /// The joint vector found, shape (dof,) (the best effort when ``success`` is False).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy(py, &[self.rep.joints.len()], self.rep.joints.clone())
    }
    /// Every end-effector within the tolerances and every joint inside its limits (by FK).
    #[getter]
    fn success(&self) -> bool {
        self.rep.success
    }
    /// Position error per end-effector, shape (n_ee,), in the robot's unit.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.rep.position_error.clone();
        to_numpy(py, &[v.len()], v)
    }
    /// Orientation error per end-effector, shape (n_ee,), in radians.
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.rep.orientation_error.clone();
        to_numpy(py, &[v.len()], v)
    }
    /// Wall time of the solve in microseconds (measured in Rust).
    #[getter]
    fn time_us(&self) -> f64 {
        self.rep.time_us
    }
    /// Swarm iterations (summed over rounds).
    #[getter]
    fn iterations(&self) -> usize {
        self.rep.iterations
    }
    /// Levenberg–Marquardt iterations (summed).
    #[getter]
    fn refine_iterations(&self) -> usize {
        self.rep.refine_iterations
    }
    /// Fitness, FK and Jacobian evaluations.
    #[getter]
    fn evaluations(&self) -> u64 {
        self.rep.evaluations
    }
    /// Why the solve stopped (``goal_reached``, ``timeout``, ``max_iterations``, ...).
    #[getter]
    fn stop(&self) -> String {
        self.rep.stop.to_string()
    }
    /// The algorithm that ran.
    #[getter]
    fn algorithm(&self) -> String {
        self.rep.algorithm.to_string()
    }
    /// The seed of this solve.
    #[getter]
    fn seed(&self) -> u64 {
        self.rep.seed
    }
    fn __repr__(&self) -> String {
        format!(
            "Solution(success={}, q={:?}, position_error={:?}, orientation_error={:?}, time_us={:.1}, stop='{}')",
            if self.rep.success { "True" } else { "False" },
            self.rep.joints,
            self.rep.position_error,
            self.rep.orientation_error,
            self.rep.time_us,
            self.rep.stop
        )
    }
}

/// The results of ``Solver.solve_batch``: one row per target.
#[pyclass(name = "BatchResult", module = "swarmik", frozen)]
pub struct PyBatch {
    /// Joint vectors, shape (N, dof).
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Solved, shape (N,), bool.
    #[pyo3(get)]
    success: Py<PyAny>,
    /// Position errors, shape (N, n_ee), robot unit.
    #[pyo3(get)]
    position_error: Py<PyAny>,
    /// Orientation errors, shape (N, n_ee), rad.
    #[pyo3(get)]
    orientation_error: Py<PyAny>,
    /// Solve times, shape (N,), µs.
    #[pyo3(get)]
    time_us: Py<PyAny>,
    /// The seed of each target, shape (N,), uint64.
    #[pyo3(get)]
    seeds: Py<PyAny>,
    /// Stop reason of each target.
    #[pyo3(get)]
    stop: Py<PyAny>,
    n: usize,
}

#[pymethods]
impl PyBatch {
    fn __len__(&self) -> usize {
        self.n
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let ok: usize = self.success.bind(py).call_method0("sum")?.extract()?;
        Ok(format!("BatchResult(n={}, solved={ok})", self.n))
    }
}

/// The trajectory found by ``Solver.track``.
#[pyclass(name = "Track", module = "swarmik", frozen)]
pub struct PyTrack {
    /// Joint vectors, shape (N, dof).
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Converged per pose, shape (N,).
    #[pyo3(get)]
    success: Py<PyAny>,
    /// Continuous per pose (converged and the joint step at most ``max_step``), shape (N,).
    #[pyo3(get)]
    continuous: Py<PyAny>,
    /// Largest joint step from the previous pose, shape (N,).
    #[pyo3(get)]
    step: Py<PyAny>,
    /// Position errors, shape (N, n_ee), robot unit.
    #[pyo3(get)]
    position_error: Py<PyAny>,
    /// Orientation errors, shape (N, n_ee), rad.
    #[pyo3(get)]
    orientation_error: Py<PyAny>,
    /// Indices of the poses that are not continuous.
    #[pyo3(get)]
    discontinuities: Vec<usize>,
}

/// An IK solver: an algorithm with its settings, checked once; reusable for any robot and from
/// many threads. Pickles (its whole configuration).
#[pyclass(name = "Solver", module = "swarmik", frozen)]
pub struct PySolver {
    inner: Arc<Solver>,
}

/// A Python value as a TOML value (numbers, booleans, strings, lists, dicts).
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| bad_config(format!("`{key}`: keys must be strings")))?;
            let sub = format!("{key}.{k}");
            t.insert(k, to_toml(&x, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        let items = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if let Ok(l) = items.cast::<PyList>() {
            return l
                .iter()
                .map(|x| to_toml(&x, key))
                .collect::<PyResult<Vec<_>>>()
                .map(toml::Value::Array);
        }
        if let Ok(l) = items.cast::<PyTuple>() {
            return l
                .iter()
                .map(|x| to_toml(&x, key))
                .collect::<PyResult<Vec<_>>>()
                .map(toml::Value::Array);
        }
        return to_toml(&items, key);
    }
    Err(bad_config(format!(
        "`{key}`: unsupported value {} (numbers, booleans, strings, lists and dicts only)",
        v.repr()?
    )))
}

fn set(t: &mut toml::Table, key: &str, v: toml::Value) -> PyResult<()> {
    swarmik::ik::solve::set_path(t, key, v).map_err(to_py)
}

/// The default solver of ``swarmik.ik`` (built once).
fn default_solver() -> PyResult<Arc<Solver>> {
    static DEFAULT: OnceLock<Arc<Solver>> = OnceLock::new();
    if let Some(s) = DEFAULT.get() {
        return Ok(s.clone());
    }
    let s = Arc::new(
        SolverConfig::from_overrides(toml::Table::new())
            .and_then(Solver::new)
            .map_err(to_py)?,
    );
    Ok(DEFAULT.get_or_init(|| s).clone())
}

fn solve_one(
    py: Python<'_>,
    solver: &Solver,
    robot: &PyRobot,
    pose: &Bound<'_, PyAny>,
    seed: u64,
    position_only: bool,
) -> PyResult<PySolution> {
    let r = &robot.inner;
    let p = poses(r, pose, false)?;
    let goal = crate::arrays::goal(r, p, position_only)?;
    let rep = py
        .detach(|| solver.solve_seeded(r, &goal, seed))
        .map_err(to_py)?;
    Ok(PySolution { rep })
}

/// Items solved between two checks for Ctrl-C and two progress calls.
const CHUNK: usize = 2048;

fn solve_all(
    solver: &Solver,
    robot: &swarmik::Robot,
    goals: &[Goal],
    seed: u64,
    first: u64,
) -> Vec<swarmik::Result<SolveReport>> {
    goals
        .par_iter()
        .enumerate()
        .map(|(i, g)| {
            solver.solve_seeded(robot, g, swarmik::seed::batch_item(seed, first + i as u64))
        })
        .collect()
}

fn track_config(solver: &Solver) -> PyResult<swarmik::lm::ValidRefineConfig> {
    let cfg = solver.config();
    cfg.refine
        .check()
        .and_then(|rc| rc.with_tolerances(cfg.tolerances))
        .map_err(to_py)
}

#[pymethods]
impl PySolver {
    /// A solver. ``algorithm``: ``"hybrid"`` (default: swarm + Levenberg–Marquardt), ``"lm"``,
    /// or a swarm preset of the paper (``"spso"``, ``"pso1"``..``"pso13"``, ``"mupso"``, ...;
    /// see ``swarmik.algorithms()``). ``timeout_ms``: wall-time budget per solve.
    /// ``tolerances``: (position in metres, orientation in radians), default (1e-6, 1e-6).
    /// ``swarm_size``, ``iterations``: the swarm's size and iteration budget. ``near``: prefer
    /// the solution closest to these joints. ``config``: any other setting as a nested dict, the
    /// keys of the TOML configuration file (docs/solve.md), e.g.
    /// ``{"swarm": {"velocity_clamp": 0.1}}``; the named arguments win over it.
    #[new]
    #[pyo3(signature = (algorithm=None, *, timeout_ms=None, tolerances=None, swarm_size=None, iterations=None, near=None, config=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        algorithm: Option<String>,
        timeout_ms: Option<f64>,
        tolerances: Option<(f64, f64)>,
        swarm_size: Option<usize>,
        iterations: Option<usize>,
        near: Option<Vec<f64>>,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PySolver> {
        let mut t = match config {
            Some(d) => match to_toml(d.as_any(), "config")? {
                toml::Value::Table(t) => t,
                _ => toml::Table::new(),
            },
            None => toml::Table::new(),
        };
        if let Some(a) = algorithm {
            set(&mut t, "algorithm", toml::Value::String(a))?;
        }
        if let Some(n) = swarm_size {
            set(&mut t, "swarm.swarm_size", toml::Value::Integer(n as i64))?;
        }
        if let Some(n) = iterations {
            set(&mut t, "swarm.iterations", toml::Value::Integer(n as i64))?;
        }
        if let Some((p, o)) = tolerances {
            set(&mut t, "tolerances.position_m", toml::Value::Float(p))?;
            set(&mut t, "tolerances.orientation_rad", toml::Value::Float(o))?;
        }
        if let Some(ms) = timeout_ms {
            set(&mut t, "timeout_ms", toml::Value::Float(ms))?;
        }
        if let Some(q) = near {
            set(
                &mut t,
                "near",
                toml::Value::Array(q.into_iter().map(toml::Value::Float).collect()),
            )?;
        }
        let cfg = SolverConfig::from_overrides(t).map_err(to_py)?;
        PySolver::from_config(cfg)
    }

    /// A solver from the text of a TOML configuration file (docs/solve.md).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<PySolver> {
        let t: toml::Table = toml::from_str(text)
            .map_err(|e| bad_config(format!("malformed configuration: {e}")))?;
        PySolver::from_config(SolverConfig::from_overrides(t).map_err(to_py)?)
    }

    /// The whole configuration as TOML text (what ``from_toml`` reads back).
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(self.inner.config())
            .map_err(|e| bad_config(format!("cannot write the configuration: {e}")))
    }

    /// The algorithm's name.
    #[getter]
    fn algorithm(&self) -> String {
        self.inner.config().algorithm.to_string()
    }

    /// (position tolerance in metres, orientation tolerance in radians).
    #[getter]
    fn tolerances(&self) -> (f64, f64) {
        let t = self.inner.config().tolerances;
        (t.position_m, t.orientation_rad)
    }

    /// The time budget per solve in milliseconds, or None.
    #[getter]
    fn timeout_ms(&self) -> Option<f64> {
        self.inner.config().timeout_ms
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = slf.get_type().getattr("from_toml")?;
        let text = slf.get().to_toml()?;
        PyTuple::new(py, [ctor, PyTuple::new(py, [text])?.into_any()])
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PySolver>() {
            Ok(o) => self.inner.config() == o.get().inner.config(),
            Err(_) => false,
        }
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Solver(algorithm='{}', timeout_ms={}, tolerances=({:e}, {:e}))",
            c.algorithm,
            c.timeout_ms.map_or("None".to_string(), |t| t.to_string()),
            c.tolerances.position_m,
            c.tolerances.orientation_rad
        )
    }

    /// Solves one target: a 4×4 pose (or (n_ee, 4, 4)), or a tuple (position, quaternion
    /// x-y-z-w), lengths in the robot's unit. ``position_only`` ignores the rotations.
    #[pyo3(signature = (robot, pose, *, seed=1, position_only=false))]
    fn solve(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyRobot>,
        pose: &Bound<'_, PyAny>,
        seed: u64,
        position_only: bool,
    ) -> PyResult<PySolution> {
        solve_one(py, &self.inner, robot.get(), pose, seed, position_only)
    }

    /// Solves N targets on all cores (or ``threads``) without the GIL: poses of shape
    /// (N, 4, 4) / (N, n_ee, 4, 4), or a tuple (positions (N, 3), quaternions (N, 4)).
    /// Target i is solved from seed ``swarmik.batch_seed(seed, first_index + i)``, the seed the
    /// CLI's ``solve --targets`` gives line ``first_index + i + 1``: the same answers, bit for
    /// bit, for any thread count and any split of the batch. ``progress(done, total)`` is
    /// called every few thousand targets.
    #[pyo3(signature = (robot, poses, *, seed=1, position_only=false, first_index=0, threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve_batch(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyRobot>,
        poses: &Bound<'_, PyAny>,
        seed: u64,
        position_only: bool,
        first_index: u64,
        threads: Option<usize>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyBatch> {
        let rb = robot.get();
        let r: &swarmik::Robot = &rb.inner;
        let p = crate::arrays::poses(r, poses, true)?;
        let pool = match threads {
            None => None,
            Some(0) => return Err(bad_config("threads must be at least 1")),
            Some(k) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(k)
                    .build()
                    .map_err(|e| bad_config(format!("cannot start {k} threads: {e}")))?,
            ),
        };
        let gs = crate::arrays::batch_goals(py, r, p, position_only, pool.as_ref())?;
        let n = gs.len();
        let solver = &self.inner;
        let mut reps: Vec<SolveReport> = Vec::with_capacity(n);
        for (c, chunk) in gs.chunks(CHUNK).enumerate() {
            let first = first_index + (c * CHUNK) as u64;
            let out = py.detach(|| match &pool {
                Some(pool) => pool.install(|| solve_all(solver, r, chunk, seed, first)),
                None => solve_all(solver, r, chunk, seed, first),
            });
            for (k, rep) in out.into_iter().enumerate() {
                reps.push(rep.map_err(|e| {
                    crate::errors::bad_target(format!("target {}: {e}", c * CHUNK + k))
                })?);
            }
            py.check_signals()?;
            if let Some(cb) = progress {
                cb.call1((reps.len(), n))?;
            }
        }
        let (dof, ne) = (r.dof(), r.end_effectors().len());
        let mut q = Vec::with_capacity(n * dof);
        let mut pe = Vec::with_capacity(n * ne);
        let mut oe = Vec::with_capacity(n * ne);
        let mut t = Vec::with_capacity(n);
        let mut ok = Vec::with_capacity(n);
        let mut seeds = Vec::with_capacity(n);
        let mut stop = Vec::with_capacity(n);
        let mut names: Vec<(swarmik::StopReason, Bound<'_, PyString>)> = Vec::new();
        for rep in reps {
            q.extend_from_slice(&rep.joints);
            pe.extend_from_slice(&rep.position_error);
            oe.extend_from_slice(&rep.orientation_error);
            t.push(rep.time_us);
            ok.push(rep.success);
            seeds.push(rep.seed);
            // One Python string per distinct reason, shared by the list's items.
            let name = match names.iter().find(|(r, _)| *r == rep.stop) {
                Some((_, name)) => name.clone(),
                None => {
                    let name = PyString::new(py, &rep.stop.to_string());
                    names.push((rep.stop, name.clone()));
                    name
                }
            };
            stop.push(name);
        }
        use numpy::IntoPyArray;
        Ok(PyBatch {
            q: to_numpy(py, &[n, dof], q)?.unbind(),
            success: bools_to_numpy(py, ok).unbind(),
            position_error: to_numpy(py, &[n, ne], pe)?.unbind(),
            orientation_error: to_numpy(py, &[n, ne], oe)?.unbind(),
            time_us: to_numpy(py, &[n], t)?.unbind(),
            seeds: seeds.into_pyarray(py).into_any().unbind(),
            stop: PyList::new(py, stop)?.into_any().unbind(),
            n,
        })
    }

    /// Distinct solutions of one target, shape (K, dof), sorted as docs/solve.md describes:
    /// ``k`` a number, or ``"all"`` for every one found within the time budget.
    #[pyo3(signature = (robot, pose, k=None, *, seed=1, position_only=false))]
    fn solutions<'py>(
        &self,
        py: Python<'py>,
        robot: &Bound<'py, PyRobot>,
        pose: &Bound<'py, PyAny>,
        k: Option<&Bound<'py, PyAny>>,
        seed: u64,
        position_only: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let want: usize = match k {
            None => 0,
            Some(v) => {
                if let Ok(s) = v.extract::<String>() {
                    if s != "all" {
                        return Err(bad_config(format!(
                            "k = `{s}`: expected a number or \"all\""
                        )));
                    }
                    0
                } else {
                    let n: i64 = v
                        .extract()
                        .map_err(|_| bad_config("k: expected a number or \"all\""))?;
                    if n < 1 {
                        return Err(bad_config(format!(
                            "k must be at least 1 (or \"all\"), got {n}"
                        )));
                    }
                    n as usize
                }
            }
        };
        let mut cfg = self.inner.config().clone();
        cfg.solutions = want;
        let solver = Solver::new(cfg).map_err(to_py)?;
        let rb = robot.get();
        let r = &rb.inner;
        let dof = r.dof();
        let sol = solve_one(py, &solver, rb, pose, seed, position_only)?;
        let mut list: Vec<Vec<f64>> = sol.rep.solutions.iter().map(|s| s.joints.clone()).collect();
        if list.is_empty() && sol.rep.success {
            list.push(sol.rep.joints.clone());
        }
        let n = list.len();
        to_numpy(py, &[n, dof], list.concat())
    }

    /// Follows a trajectory of N poses (same forms as ``solve_batch``) with warm starts and
    /// branch continuity: pose i starts from the solution of pose i - 1 (the first from
    /// ``start`` or the middle of the limits). ``max_step``: the largest joint step (rad /
    /// robot unit) between consecutive poses that counts as continuous.
    #[pyo3(signature = (robot, poses, *, start=None, max_step=0.2, seed=1, position_only=false))]
    #[allow(clippy::too_many_arguments)]
    fn track(
        &self,
        py: Python<'_>,
        robot: &Bound<'_, PyRobot>,
        poses: &Bound<'_, PyAny>,
        start: Option<F64Array<'_>>,
        max_step: f64,
        seed: u64,
        position_only: bool,
    ) -> PyResult<PyTrack> {
        let rb = robot.get();
        let r: &swarmik::Robot = &rb.inner;
        let p = crate::arrays::poses(r, poses, true)?;
        let gs = crate::arrays::batch_goals(py, r, p, position_only, None)?;
        let q0 = start.map(|s| joints(r, &s)).transpose()?;
        let rc = track_config(&self.inner)?;
        let tc = swarmik::ik::TrackConfig {
            max_step,
            seed,
            ..Default::default()
        };
        let rep = py
            .detach(|| swarmik::ik::track(r, &gs, &rc, &tc, q0.as_deref()))
            .map_err(to_py)?;
        let (n, dof, ne) = (rep.poses.len(), r.dof(), r.end_effectors().len());
        let q: Vec<f64> = rep.poses.iter().flat_map(|p| p.q.iter().copied()).collect();
        let pe: Vec<f64> = rep
            .poses
            .iter()
            .flat_map(|p| p.position_error.iter().copied())
            .collect();
        let oe: Vec<f64> = rep
            .poses
            .iter()
            .flat_map(|p| p.orientation_error.iter().copied())
            .collect();
        Ok(PyTrack {
            q: to_numpy(py, &[n, dof], q)?.unbind(),
            success: bools_to_numpy(py, rep.poses.iter().map(|p| p.converged).collect()).unbind(),
            continuous: bools_to_numpy(py, rep.poses.iter().map(|p| p.continuous).collect())
                .unbind(),
            step: to_numpy(py, &[n], rep.poses.iter().map(|p| p.step).collect())?.unbind(),
            position_error: to_numpy(py, &[n, ne], pe)?.unbind(),
            orientation_error: to_numpy(py, &[n, ne], oe)?.unbind(),
            discontinuities: rep.discontinuities,
        })
    }
}

impl PySolver {
    fn from_config(cfg: SolverConfig) -> PyResult<PySolver> {
        Ok(PySolver {
            inner: Arc::new(Solver::new(cfg).map_err(to_py)?),
        })
    }
}

/// Solves one target with the default solver (hybrid, tolerances 1e-6 m and 1e-6 rad):
/// ``pose`` a 4×4 matrix (or (n_ee, 4, 4)), or a tuple (position, quaternion x-y-z-w),
/// lengths in the robot's unit. The same seed gives the same answer, bit for bit.
#[pyfunction]
#[pyo3(signature = (robot, pose, *, seed=1, position_only=false))]
pub fn ik(
    py: Python<'_>,
    robot: &Bound<'_, PyRobot>,
    pose: &Bound<'_, PyAny>,
    seed: u64,
    position_only: bool,
) -> PyResult<PySolution> {
    let s = default_solver()?;
    solve_one(py, &s, robot.get(), pose, seed, position_only)
}

/// The seed ``solve_batch`` gives item ``index`` of a batch under ``seed`` (and the CLI's
/// ``solve --targets`` line ``index + 1``).
#[pyfunction]
pub fn batch_seed(seed: u64, index: u64) -> u64 {
    swarmik::seed::batch_item(seed, index)
}

/// Every valid ``algorithm`` name.
#[pyfunction]
pub fn algorithms() -> Vec<String> {
    swarmik::Algorithm::names()
}
