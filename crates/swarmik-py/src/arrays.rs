//! NumPy in and out: joint vectors, 4×4 poses, (position, quaternion) pairs.

use crate::errors::{bad_joints, bad_target};
use numpy::ndarray::{Array, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::borrow::Cow;
use swarmik::goal::{EeTarget, Goal, GoalMode};
use swarmik::{Frame, Robot};

/// Any array-like of numbers, as float64 (no copy when it already is a float64 array).
pub type F64Array<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;

/// The values in C order: borrowed when the array is contiguous, copied otherwise.
pub fn flat<'a>(a: &'a F64Array<'_>) -> Cow<'a, [f64]> {
    match a.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
    }
}

/// A float64 array of `shape` owning `data` (moved, not copied).
pub fn to_numpy<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A bool array of `shape` owning `data`.
pub fn bools_to_numpy<'py>(py: Python<'py>, data: Vec<bool>) -> Bound<'py, PyAny> {
    data.into_pyarray(py).into_any()
}

/// Shape as text, `(4, 4)`.
pub fn shape_text(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// One joint vector of the robot's length (finite values; limits are not checked here).
pub fn joints(robot: &Robot, q: &F64Array<'_>) -> PyResult<Vec<f64>> {
    if q.shape().len() != 1 || q.shape()[0] != robot.dof() {
        return Err(bad_joints(format!(
            "robot `{}` has {} joints, so q must have shape ({},), got {}",
            robot.name(),
            robot.dof(),
            robot.dof(),
            shape_text(q.shape())
        )));
    }
    Ok(flat(q).into_owned())
}

/// `N` joint vectors, shape `(N, dof)`, flattened; returns `(values, N)`.
pub fn joint_rows<'a>(robot: &Robot, q: &'a F64Array<'_>) -> PyResult<(Cow<'a, [f64]>, usize)> {
    let s = q.shape();
    if s.len() != 2 || s[1] != robot.dof() {
        return Err(bad_joints(format!(
            "robot `{}` has {} joints, so Q must have shape (N, {}), got {}",
            robot.name(),
            robot.dof(),
            robot.dof(),
            shape_text(s)
        )));
    }
    let n = s[0];
    let v = flat(q);
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(bad_joints(format!(
            "Q[{}, {}] is not a finite number: {}",
            i / robot.dof(),
            i % robot.dof(),
            v[i]
        )));
    }
    Ok((v, n))
}

/// Frames as `(…, 4, 4)` values, row-major.
pub fn frames_to_vec(frames: &[Frame]) -> Vec<f64> {
    let mut out = Vec::with_capacity(16 * frames.len());
    for f in frames {
        for r in f.to_rows() {
            out.extend_from_slice(&r);
        }
    }
    out
}

/// The rotation matrix of the unit quaternion `(x, y, z, w)` (SciPy's order), as a frame at `p`.
/// `what` names the item in an error message (built only on error).
pub fn frame_from_quaternion(
    p: [f64; 3],
    q: [f64; 4],
    what: impl Fn() -> String,
) -> PyResult<Frame> {
    let [x, y, z, w] = q;
    let n2 = x * x + y * y + z * z + w * w;
    if !n2.is_finite() || !p.iter().all(|v| v.is_finite()) {
        return Err(bad_target(format!(
            "{}: position and quaternion must be finite",
            what()
        )));
    }
    let n = n2.sqrt();
    if (n - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(bad_target(format!(
            "{}: the quaternion (x, y, z, w) = ({x}, {y}, {z}, {w}) has norm {n}, not 1 \
             (normalise it; tolerance {QUATERNION_NORM_TOLERANCE:e})",
            what()
        )));
    }
    let (x, y, z, w) = (x / n, y / n, z / n, w / n);
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    Ok(Frame::from_rows(&[
        [r[0][0], r[0][1], r[0][2], p[0]],
        [r[1][0], r[1][1], r[1][2], p[1]],
        [r[2][0], r[2][1], r[2][2], p[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]))
}

/// Largest accepted deviation of a quaternion's norm from 1.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

/// A 4×4 row-major matrix (16 values) as a frame; the last row must be `[0, 0, 0, 1]`.
fn frame_from_matrix(m: &[f64], what: impl Fn() -> String) -> PyResult<Frame> {
    if m[12..16] != [0.0, 0.0, 0.0, 1.0] {
        return Err(bad_target(format!(
            "{}: the last row of a 4×4 pose must be [0, 0, 0, 1], got {:?}",
            what(),
            &m[12..16]
        )));
    }
    let mut rows = [[0.0; 4]; 4];
    for (i, r) in rows.iter_mut().enumerate() {
        r.copy_from_slice(&m[4 * i..4 * i + 4]);
    }
    Ok(Frame::from_rows(&rows))
}

/// Targets read from Python: `count` goals of `n_ee` frames each.
pub struct Poses {
    /// `count · n_ee` frames, goal-major.
    pub frames: Vec<Frame>,
    /// Number of goals.
    pub count: usize,
}

/// Reads poses for `robot`: a `(…, 4, 4)` array or a tuple `(position (…, 3), quaternion
/// (…, 4))`. `batch` = a leading `N` axis. For robots with one end-effector the end-effector
/// axis may be left out.
pub fn poses(robot: &Robot, obj: &Bound<'_, PyAny>, batch: bool) -> PyResult<Poses> {
    let n_ee = robot.end_effectors().len();
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() == 2 {
            let p: F64Array = t.get_item(0)?.extract().map_err(|_| {
                bad_target("a (position, quaternion) pair needs two arrays of numbers")
            })?;
            let q: F64Array = t.get_item(1)?.extract().map_err(|_| {
                bad_target("a (position, quaternion) pair needs two arrays of numbers")
            })?;
            let count = lead_count(robot, p.shape(), 3, batch, "position")?;
            let count_q = lead_count(robot, q.shape(), 4, batch, "quaternion")?;
            if count != count_q {
                return Err(bad_target(format!(
                    "{count} positions but {count_q} quaternions"
                )));
            }
            let (pv, qv) = (flat(&p), flat(&q));
            let mut frames = Vec::with_capacity(count * n_ee);
            for i in 0..count * n_ee {
                let pi = [pv[3 * i], pv[3 * i + 1], pv[3 * i + 2]];
                let qi = [qv[4 * i], qv[4 * i + 1], qv[4 * i + 2], qv[4 * i + 3]];
                frames.push(frame_from_quaternion(pi, qi, || item_name(i, n_ee, batch))?);
            }
            return Ok(Poses { frames, count });
        }
    }
    let m: F64Array = obj.extract().map_err(|_| {
        bad_target(
            "a pose must be a 4×4 array (or (n_ee, 4, 4) for several end-effectors), \
             or a tuple (position, quaternion x-y-z-w)",
        )
    })?;
    let s = m.shape();
    if s.len() < 2 || s[s.len() - 2..] != [4, 4] {
        return Err(bad_target(format!(
            "poses must end in (4, 4) (homogeneous matrices), got shape {}",
            shape_text(s)
        )));
    }
    let count = lead_count(robot, &s[..s.len() - 1], 4, batch, "pose")?;
    let v = flat(&m);
    let frames = (0..count * n_ee)
        .map(|i| frame_from_matrix(&v[16 * i..16 * i + 16], || item_name(i, n_ee, batch)))
        .collect::<PyResult<Vec<Frame>>>()?;
    Ok(Poses { frames, count })
}

fn item_name(i: usize, n_ee: usize, batch: bool) -> String {
    match (batch, n_ee) {
        (true, 1) => format!("target {i}"),
        (true, _) => format!("target {}, end-effector {}", i / n_ee, i % n_ee),
        (false, 1) => "target".to_string(),
        (false, _) => format!("end-effector {i}"),
    }
}

/// Checks a shape `(N?, n_ee?, last)` and returns N (1 without a batch axis).
fn lead_count(
    robot: &Robot,
    shape: &[usize],
    last: usize,
    batch: bool,
    what: &str,
) -> PyResult<usize> {
    let n_ee = robot.end_effectors().len();
    let mut want: Vec<String> = Vec::new();
    let b = usize::from(batch);
    let ok = shape.last() == Some(&last)
        && if n_ee == 1 {
            shape.len() == 1 + b || (shape.len() == 2 + b && shape[b] == 1)
        } else {
            shape.len() == 2 + b && shape[b] == n_ee
        };
    if !ok {
        let tail = if last == 4 && what == "pose" {
            "4, 4"
        } else if last == 3 {
            "3"
        } else {
            "4"
        };
        let n = if batch { "N, " } else { "" };
        if n_ee == 1 {
            want.push(format!("({n}{tail})"));
        }
        want.push(format!("({n}{n_ee}, {tail})"));
        let full = if what == "pose" {
            let mut s = shape.to_vec();
            s.push(4);
            s
        } else {
            shape.to_vec()
        };
        return Err(bad_target(format!(
            "robot `{}` has {n_ee} end-effector(s): {what}s must have shape {}, got {}",
            robot.name(),
            want.join(" or "),
            shape_text(&full)
        )));
    }
    Ok(if batch { shape[0] } else { 1 })
}

/// The goals of `poses`, unchecked.
fn unchecked_goals(robot: &Robot, p: Poses, position_only: bool) -> Vec<Goal> {
    let n_ee = robot.end_effectors().len();
    let mode = if position_only {
        GoalMode::PositionOnly
    } else {
        GoalMode::FullPose
    };
    let mut out = Vec::with_capacity(p.count);
    let mut it = p.frames.into_iter();
    for _ in 0..p.count {
        out.push(Goal {
            targets: it
                .by_ref()
                .take(n_ee)
                .map(|pose| EeTarget {
                    pose,
                    mode,
                    axis_tolerance: None,
                })
                .collect(),
        });
    }
    out
}

/// The goal of one pose, checked against the robot (`Goal::check`).
pub fn goal(robot: &Robot, p: Poses, position_only: bool) -> PyResult<Goal> {
    let goal = unchecked_goals(robot, p, position_only)
        .pop()
        .ok_or_else(|| bad_target("no target given"))?;
    goal.check(robot).map_err(crate::errors::to_py)?;
    Ok(goal)
}

/// The goals of a batch of poses, checked against the robot (`Goal::check`) without the GIL,
/// on `pool` (or the global pool); an error names the first bad target.
pub fn batch_goals(
    py: Python<'_>,
    robot: &Robot,
    p: Poses,
    position_only: bool,
    pool: Option<&rayon::ThreadPool>,
) -> PyResult<Vec<Goal>> {
    use rayon::prelude::*;
    let goals = unchecked_goals(robot, p, position_only);
    let check = || {
        goals
            .par_iter()
            .enumerate()
            .filter_map(|(i, g)| g.check(robot).err().map(|e| (i, e.to_string())))
            .min_by_key(|(i, _)| *i)
    };
    let first_bad = py.detach(|| match pool {
        Some(pool) => pool.install(check),
        None => check(),
    });
    match first_bad {
        Some((i, e)) => Err(bad_target(format!("target {i}: {e}"))),
        None => Ok(goals),
    }
}
