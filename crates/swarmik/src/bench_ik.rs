//! A benchmark harness for IK solvers, following the TRAC-IK protocol (Beeson & Ames 2015):
//! draw `N` random joint vectors inside the limits, take their forward kinematics as targets,
//! start every solve from the middle of the limits, solve for the full pose under a time cap,
//! and report the success rate and solve times.
//!
//! The solver is any closure `FnMut(&Robot, &[Frame], &[f64], Duration) -> Vec<f64>`: robot,
//! one target per end-effector (in [`Robot::end_effectors`] order), the initial guess and the
//! time cap in, joint values out. Success is judged **here**, independently of what the solver
//! believes: the returned joints must be inside the limits, and forward kinematics must put
//! every end-effector within the position tolerance (Euclidean distance) and the orientation
//! tolerance (rotation angle) of its target; the solve must also have returned within the cap.
//! A solve that reaches the target late is counted in [`BenchIkReport::late`] and as a failure.
//!
//! ```
//! use swarmik::bench_ik::{bench_ik, BenchIkConfig};
//! let robot = swarmik::model::builtin("articulated3").unwrap();
//! let cfg = BenchIkConfig { samples: 20, ..BenchIkConfig::default() };
//! // A "solver" that returns the initial guess: it succeeds only by luck.
//! let report = bench_ik(&robot, &cfg, "initial guess", |_, _, q0, _| q0.to_vec()).unwrap();
//! assert_eq!(report.samples, 20);
//! assert!(report.success_rate() < 0.5);
//! ```
//!
//! [`write_cases_jsonl`] writes the same targets for the Python peers in `bench/peers/`.

use crate::error::{Error, Result};
use crate::kinematics::{pose_errors, FkWorkspace};
use crate::model::{Frame, JointKind, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::time::{Duration, Instant};

/// The URDF robots shipped under `robots/urdf/` (file `<name>.urdf`, base link `base_link`)
/// with their tip links: the paper robots written as URDF, UR5 and Panda.
pub const URDF_ROBOTS: &[(&str, &[&str])] = &[
    ("articulated3", &["tool"]),
    ("scara4", &["tool"]),
    ("articulated6_small", &["tool"]),
    ("articulated6_big", &["tool"]),
    ("stanford6", &["tool"]),
    ("dual_arm17", &["arm_a", "arm_b"]),
    ("ur5", &["tool0"]),
    ("panda7", &["flange"]),
];

/// Settings of one benchmark run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchIkConfig {
    /// Number of random targets (TRAC-IK: 10 000).
    pub samples: usize,
    /// Master seed; sample `i` uses ChaCha8 stream `i` of this seed.
    pub seed: u64,
    /// Position tolerance in **metres** (converted to the robot's unit), per end-effector.
    pub position_tolerance: f64,
    /// Orientation tolerance in radians (rotation angle), per end-effector.
    pub orientation_tolerance: f64,
    /// Time cap handed to the solver; a later answer counts as a failure (TRAC-IK: 5 ms).
    pub time_cap: Duration,
}

impl Default for BenchIkConfig {
    fn default() -> Self {
        BenchIkConfig {
            samples: 10_000,
            seed: 0,
            position_tolerance: 1e-5,
            orientation_tolerance: 1e-5,
            time_cap: Duration::from_millis(5),
        }
    }
}

impl BenchIkConfig {
    /// Checks that every value is usable.
    pub fn check(&self) -> Result<()> {
        let bad = |m: &str| Err(Error::InvalidConfig(format!("bench ik: {m}")));
        if self.samples == 0 {
            return bad("samples must be at least 1");
        }
        if !(self.position_tolerance.is_finite() && self.position_tolerance > 0.0) {
            return bad("position_tolerance must be a positive number of metres");
        }
        if !(self.orientation_tolerance.is_finite() && self.orientation_tolerance > 0.0) {
            return bad("orientation_tolerance must be a positive number of radians");
        }
        if self.time_cap.is_zero() {
            return bad("time_cap must be positive");
        }
        Ok(())
    }
}

/// One benchmark problem: the joints that produced the targets, the targets, the start.
#[derive(Debug, Clone, PartialEq)]
pub struct IkCase {
    /// The random joint vector (robot units).
    pub q_true: Vec<f64>,
    /// `FK(q_true)`, one pose per end-effector (robot units).
    pub targets: Vec<Frame>,
    /// The initial guess: the middle of the limits.
    pub q0: Vec<f64>,
}

/// Draws `samples` cases: `q_true ~ U(lower, upper)` per joint (sample `i` from ChaCha8 stream
/// `i` of `seed`, so any subset can be regenerated alone), targets `FK(q_true)`,
/// `q0` = the middle of the limits.
pub fn make_cases(robot: &Robot, samples: usize, seed: u64) -> Vec<IkCase> {
    let lower = robot.lower();
    let upper = robot.upper();
    let q0 = robot.middle();
    let mut ws = FkWorkspace::new(robot);
    (0..samples)
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(i as u64);
            let q_true: Vec<f64> = lower
                .iter()
                .zip(&upper)
                .map(|(&lo, &hi)| (lo + rng.random::<f64>() * (hi - lo)).clamp(lo, hi))
                .collect();
            let mut targets = vec![Frame::IDENTITY; robot.end_effectors().len()];
            robot.fk_into(&q_true, &mut ws, &mut targets);
            IkCase {
                q_true,
                targets,
                q0: q0.clone(),
            }
        })
        .collect()
}

/// The independent check of one answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    /// All end-effectors within tolerance and the joints inside the limits.
    pub reached: bool,
    /// The answer has the right length, is finite and lies inside the limits.
    pub within_limits: bool,
    /// Largest position error over the end-effectors, metres (∞ for a malformed answer).
    pub position_error: f64,
    /// Largest orientation error over the end-effectors, radians (∞ for a malformed answer).
    pub orientation_error: f64,
}

/// Checks an answer `q` against `targets` by forward kinematics.
pub fn verify(robot: &Robot, targets: &[Frame], q: &[f64], cfg: &BenchIkConfig) -> Verdict {
    let malformed = Verdict {
        reached: false,
        within_limits: false,
        position_error: f64::INFINITY,
        orientation_error: f64::INFINITY,
    };
    if robot.check_joints_ignoring_limits(q).is_err()
        || targets.len() != robot.end_effectors().len()
    {
        return malformed;
    }
    let within_limits = robot.within_limits(q);
    let Ok(poses) = robot.fk(q) else {
        return malformed;
    };
    let metres = robot.unit().metres();
    let (mut ep, mut er) = (0.0f64, 0.0f64);
    for (p, t) in poses.iter().zip(targets) {
        let (a, b) = pose_errors(p, t);
        ep = ep.max(a * metres);
        er = er.max(b);
    }
    Verdict {
        reached: within_limits && ep <= cfg.position_tolerance && er <= cfg.orientation_tolerance,
        within_limits,
        position_error: ep,
        orientation_error: er,
    }
}

/// What happened on one case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleResult {
    /// Wall time of the solver call.
    pub time: Duration,
    /// The independent check.
    pub verdict: Verdict,
    /// Reached, within the cap: counts as a success.
    pub success: bool,
}

/// The outcome of a benchmark run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchIkReport {
    /// Robot name.
    pub robot: String,
    /// Solver label.
    pub solver: String,
    /// The settings.
    pub config: BenchIkConfig,
    /// Number of cases run.
    pub samples: usize,
    /// Cases reached within the cap.
    pub successes: usize,
    /// Cases reached, but after the cap (not counted as successes).
    pub late: usize,
    /// Cases whose answer left the joint limits (or was malformed).
    pub outside_limits: usize,
    /// Mean solve time over all cases, failures included.
    pub mean_time: Duration,
    /// Median solve time over all cases.
    pub median_time: Duration,
    /// 99th percentile (nearest rank) of the solve time over all cases.
    pub p99_time: Duration,
    /// Per-case results, in case order.
    pub results: Vec<SampleResult>,
}

impl BenchIkReport {
    /// `successes / samples`.
    pub fn success_rate(&self) -> f64 {
        self.successes as f64 / self.samples.max(1) as f64
    }

    /// The header of [`BenchIkReport::table_row`] (Markdown).
    pub fn table_header() -> String {
        "| robot | solver | samples | pos tol (m) | ori tol (rad) | cap (ms) | success | mean (µs) | median (µs) | p99 (µs) | late |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            .to_string()
    }

    /// One Markdown table row with the figures of this run.
    pub fn table_row(&self) -> String {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        format!(
            "| {} | {} | {} | {:.0e} | {:.0e} | {} | {:.2} % | {:.1} | {:.1} | {:.1} | {} |",
            self.robot,
            self.solver,
            self.samples,
            self.config.position_tolerance,
            self.config.orientation_tolerance,
            self.config.time_cap.as_secs_f64() * 1e3,
            100.0 * self.success_rate(),
            us(self.mean_time),
            us(self.median_time),
            us(self.p99_time),
            self.late
        )
    }
}

/// Runs `solver` on prepared `cases` (see [`make_cases`]) and checks every answer.
pub fn run_cases<F>(
    robot: &Robot,
    cases: &[IkCase],
    cfg: &BenchIkConfig,
    solver_name: &str,
    mut solver: F,
) -> Result<BenchIkReport>
where
    F: FnMut(&Robot, &[Frame], &[f64], Duration) -> Vec<f64>,
{
    cfg.check()?;
    if cases.is_empty() {
        return Err(Error::InvalidConfig("bench ik: no cases".into()));
    }
    let mut results = Vec::with_capacity(cases.len());
    for (i, c) in cases.iter().enumerate() {
        if c.q0.len() != robot.dof() || c.targets.len() != robot.end_effectors().len() {
            return Err(Error::InvalidTarget(format!(
                "case {i} does not fit robot `{}` ({} joints, {} end-effectors)",
                robot.name(),
                robot.dof(),
                robot.end_effectors().len()
            )));
        }
        let start = Instant::now();
        let q = solver(robot, &c.targets, &c.q0, cfg.time_cap);
        let time = start.elapsed();
        let verdict = verify(robot, &c.targets, &q, cfg);
        results.push(SampleResult {
            time,
            verdict,
            success: verdict.reached && time <= cfg.time_cap,
        });
    }
    let mut times: Vec<Duration> = results.iter().map(|r| r.time).collect();
    times.sort_unstable();
    let n = times.len();
    let total: Duration = times.iter().sum();
    let rank = |p: f64| times[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
    Ok(BenchIkReport {
        robot: robot.name().to_string(),
        solver: solver_name.to_string(),
        config: cfg.clone(),
        samples: n,
        successes: results.iter().filter(|r| r.success).count(),
        late: results
            .iter()
            .filter(|r| r.verdict.reached && !r.success)
            .count(),
        outside_limits: results.iter().filter(|r| !r.verdict.within_limits).count(),
        mean_time: total / n as u32,
        median_time: if n % 2 == 1 {
            times[n / 2]
        } else {
            (times[n / 2 - 1] + times[n / 2]) / 2
        },
        p99_time: rank(0.99),
        results,
    })
}

/// Draws `cfg.samples` cases from `cfg.seed` and runs `solver` on them.
pub fn bench_ik<F>(
    robot: &Robot,
    cfg: &BenchIkConfig,
    solver_name: &str,
    solver: F,
) -> Result<BenchIkReport>
where
    F: FnMut(&Robot, &[Frame], &[f64], Duration) -> Vec<f64>,
{
    cfg.check()?;
    let cases = make_cases(robot, cfg.samples, cfg.seed);
    run_cases(robot, &cases, cfg, solver_name, solver)
}

/// One line of the targets file read by `bench/peers/peers.py`. **All lengths are metres**
/// (prismatic joint values and positions are converted from the robot's unit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// Robot name (the peers look for `robots/urdf/<robot>.urdf`).
    pub robot: String,
    /// Case index.
    pub index: usize,
    /// Joint names, in the joint order.
    pub joint_names: Vec<String>,
    /// `revolute` or `prismatic` per joint.
    pub joint_kinds: Vec<JointKind>,
    /// Lower limits (rad or m).
    pub lower: Vec<f64>,
    /// Upper limits (rad or m).
    pub upper: Vec<f64>,
    /// End-effector names (the URDF tip links).
    pub end_effectors: Vec<String>,
    /// The joints that produced the targets.
    pub q_true: Vec<f64>,
    /// The initial guess.
    pub q0: Vec<f64>,
    /// One row-major homogeneous 4×4 matrix per end-effector, translation in metres.
    pub targets: Vec<[[f64; 4]; 4]>,
}

fn joints_to_metres(robot: &Robot, q: &[f64], factor: f64) -> Vec<f64> {
    q.iter()
        .zip(robot.joints())
        .map(|(&v, j)| match j.kind {
            JointKind::Prismatic => v * factor,
            JointKind::Revolute => v,
        })
        .collect()
}

/// The record of one case (lengths converted to metres).
pub fn case_record(robot: &Robot, index: usize, case: &IkCase) -> CaseRecord {
    let m = robot.unit().metres();
    CaseRecord {
        robot: robot.name().to_string(),
        index,
        joint_names: robot.joints().iter().map(|j| j.name.clone()).collect(),
        joint_kinds: robot.joints().iter().map(|j| j.kind).collect(),
        lower: joints_to_metres(robot, &robot.lower(), m),
        upper: joints_to_metres(robot, &robot.upper(), m),
        end_effectors: robot
            .end_effectors()
            .iter()
            .map(|e| e.name.clone())
            .collect(),
        q_true: joints_to_metres(robot, &case.q_true, m),
        q0: joints_to_metres(robot, &case.q0, m),
        targets: case
            .targets
            .iter()
            .map(|t| {
                let mut rows = t.to_rows();
                for row in rows.iter_mut().take(3) {
                    row[3] *= m;
                }
                rows
            })
            .collect(),
    }
}

/// Writes the cases as JSON Lines, one [`CaseRecord`] per line.
pub fn write_cases_jsonl<W: Write>(robot: &Robot, cases: &[IkCase], mut out: W) -> Result<()> {
    let io = |source: std::io::Error| Error::Io {
        path: "<targets file>".into(),
        source,
    };
    for (i, c) in cases.iter().enumerate() {
        let line = serde_json::to_string(&case_record(robot, i, c))
            .map_err(|e| Error::InvalidTarget(format!("case {i}: {e}")))?;
        writeln!(out, "{line}").map_err(io)?;
    }
    out.flush().map_err(io)
}

/// Reads cases written by [`write_cases_jsonl`] back for `robot` (converting metres to the
/// robot's unit); every line must match the robot's joints and end-effectors.
pub fn read_cases_jsonl(robot: &Robot, text: &str) -> Result<Vec<IkCase>> {
    let to_unit = 1.0 / robot.unit().metres();
    let mut cases = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |m: String| Error::InvalidTarget(format!("targets line {}: {m}", n + 1));
        let r: CaseRecord = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        let names: Vec<&str> = robot.joints().iter().map(|j| j.name.as_str()).collect();
        if r.joint_names != names {
            return Err(bad(format!(
                "joints {:?} do not match robot `{}` ({names:?})",
                r.joint_names,
                robot.name()
            )));
        }
        if r.targets.len() != robot.end_effectors().len()
            || r.q_true.len() != robot.dof()
            || r.q0.len() != robot.dof()
        {
            return Err(bad("wrong number of targets or joint values".into()));
        }
        let targets = r
            .targets
            .iter()
            .map(|m| {
                let mut f = Frame::from_rows(m);
                for v in f.p.iter_mut() {
                    *v *= to_unit;
                }
                f
            })
            .collect();
        cases.push(IkCase {
            q_true: joints_to_metres(robot, &r.q_true, to_unit),
            targets,
            q0: joints_to_metres(robot, &r.q0, to_unit),
        });
    }
    Ok(cases)
}
