//! 7R arms: one joint held at sampled values, the remaining 6R chain solved in closed form at
//! each sample (as EAIK and ssik do for redundant arms).
//!
//! The locked joint is the user's choice, or the first joint (from the tool end: 7, then 1, 6,
//! 2, ...) whose locking leaves a closed-form 6R family whatever its value. The samples are the
//! user's values, or `n` values evenly spaced over the joint's range, both ends included
//! ([`Sampling::Uniform`]). Every branch of every sample is polished, verified and lifted into
//! the limits exactly as for a 6R arm.

use super::chain::Chain;
use super::family::{detect6, Detected};
use super::solve6r::Solver6;
use super::subproblems::wrap;
use super::{AnalyticOptions, AnalyticSolution, Refusal};
use crate::model::{JointKind, Robot};
use crate::Frame;
use serde::{Deserialize, Serialize};

/// A joint of a 7-joint arm swept by the closed form: held at `samples` values evenly spaced
/// over its range ([`Sampling::Uniform`]), the 6R arm left solved in closed form at each
/// (`sweep = {joint = "NAME", samples = K}` in a solver configuration; `--sweep-joint NAME
/// --sweep-samples K` in the CLI).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// The joint's name.
    pub joint: String,
    /// Number of values (at least 1; one value = the middle of the range).
    pub samples: usize,
}

/// Which values the locked joint takes.
#[derive(Debug, Clone, PartialEq)]
pub enum Sampling {
    /// These values (rad).
    Values(Vec<f64>),
    /// `n` values evenly spaced over the joint's range, both limits included (`n ≥ 1`; one
    /// value = the middle of the range).
    Uniform(usize),
}

/// The solutions at one sample of the locked joint.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSet {
    /// The locked joint's value (rad).
    pub value: f64,
    /// Verified solutions (full 7-joint vectors, inside the limits).
    pub solutions: Vec<AnalyticSolution>,
    /// A continuum was met at this sample.
    pub continuum: bool,
}

/// A closed-form solver of a 7R arm with one joint sampled.
#[derive(Debug, Clone)]
pub struct AnalyticIk7 {
    chain: Chain,
    lock: usize,
    detected: Detected,
    lower: Vec<f64>,
    upper: Vec<f64>,
    scale: f64,
}

/// The order in which joints are tried for locking: 7, 1, 6, 2, 5, 3, 4 (1-based).
const LOCK_ORDER: [usize; 7] = [6, 0, 5, 1, 4, 2, 3];

impl AnalyticIk7 {
    /// The solver of a 7-joint revolute `robot` with joint `lock` (0-based) sampled, or the
    /// first joint in the order 7, 1, 6, 2, 5, 3, 4 that leaves a closed-form family.
    pub fn new(robot: &Robot, lock: Option<usize>) -> Result<AnalyticIk7, Refusal> {
        let chain = Chain::from_robot(robot).map_err(Refusal::NotSerial)?;
        if chain.dof() != 7 {
            return Err(Refusal::Dof(chain.dof()));
        }
        if robot.joints().iter().any(|j| j.kind != JointKind::Revolute) {
            return Err(Refusal::NoFamily);
        }
        let candidates: Vec<usize> = match lock {
            Some(j) if j < 7 => vec![j],
            Some(_) => return Err(Refusal::Dof(7)),
            None => LOCK_ORDER.to_vec(),
        };
        for j in candidates {
            // The family must hold whatever the locked value: test three values.
            let fams: Vec<Option<Detected>> = [0.0, 1.1, -2.3]
                .iter()
                .map(|&v| detect6(&chain.locked(j, v)))
                .collect();
            if let Some(Some(d)) = fams.first() {
                if d.family.closed_form() && fams.iter().all(|f| *f == Some(*d)) {
                    let scale = super::family::Geometry::new(&chain).scale();
                    return Ok(AnalyticIk7 {
                        chain,
                        lock: j,
                        detected: *d,
                        lower: robot.lower(),
                        upper: robot.upper(),
                        scale,
                    });
                }
            }
        }
        Err(Refusal::NoFamily)
    }

    /// The locked joint (0-based).
    pub fn lock(&self) -> usize {
        self.lock
    }

    /// The family of the 6R chain left.
    pub fn detected(&self) -> Detected {
        self.detected
    }

    /// The values a sampling gives for the locked joint.
    pub fn sample_values(&self, sampling: &Sampling) -> Vec<f64> {
        let (lo, hi) = (self.lower[self.lock], self.upper[self.lock]);
        match sampling {
            Sampling::Values(v) => v.clone(),
            Sampling::Uniform(0) => Vec::new(),
            Sampling::Uniform(1) => vec![0.5 * (lo + hi)],
            Sampling::Uniform(n) => (0..*n)
                .map(|k| lo + (hi - lo) * k as f64 / (*n - 1) as f64)
                .collect(),
        }
    }

    /// Every branch at one value of the locked joint.
    pub fn solve_at(&self, target: &Frame, value: f64, opts: &AnalyticOptions) -> SampleSet {
        let mut out = SampleSet {
            value,
            solutions: Vec::new(),
            continuum: false,
        };
        let j = self.lock;
        if !(value >= self.lower[j] && value <= self.upper[j]) {
            return out;
        }
        let sub = self.chain.locked(j, value);
        let solve_chain = if self.detected.reversed {
            sub.reversed()
        } else {
            sub.clone()
        };
        let Some(solver) = Solver6::new(&solve_chain, self.detected.family) else {
            return out;
        };
        let pose = (target.rotation_matrix(), target.translation());
        let mut cands = if self.detected.reversed {
            let inv = target.inverse();
            let mut c = solver.candidates(&(inv.rotation_matrix(), inv.translation()));
            for q in &mut c.q {
                q.reverse();
                for v in q.iter_mut() {
                    *v = -*v;
                }
            }
            c
        } else {
            solver.candidates(&pose)
        };
        out.continuum = cands.continuum;
        let (pos_ok, ori_ok) = (opts.accept_position * self.scale, opts.accept_orientation);
        let mut kept: Vec<[f64; 6]> = Vec::new();
        for q in cands.q.iter_mut() {
            let (pe, oe) = sub.polish6(q, &pose, opts.polish_steps, 1e-13 * self.scale, 1e-13);
            if !(pe <= pos_ok && oe <= ori_ok) {
                continue;
            }
            for v in q.iter_mut() {
                *v = wrap(*v);
            }
            if kept.iter().any(|k| {
                k.iter().zip(q.iter()).all(|(a, b)| {
                    let d = (a - b).abs() % std::f64::consts::TAU;
                    d.min(std::f64::consts::TAU - d) <= opts.distinct
                })
            }) {
                continue;
            }
            kept.push(*q);
            // Lift each joint once, nearest the middle of its range (7R ranges are below 2π
            // on the arms shipped; a wider range gets its nearest lift).
            let mut full = Vec::with_capacity(7);
            let mut ok = true;
            let mut k = 0;
            for jj in 0..7 {
                let v = if jj == j {
                    value
                } else {
                    let x = q[k];
                    k += 1;
                    let (lo, hi) = (self.lower[jj], self.upper[jj]);
                    let mid = 0.5 * (lo + hi);
                    let lifted =
                        x + ((mid - x) / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                    let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
                    if lifted < lo - tol || lifted > hi + tol {
                        ok = false;
                    }
                    lifted.clamp(lo, hi)
                };
                full.push(v);
            }
            if ok {
                out.solutions.push(AnalyticSolution {
                    q: full,
                    position_error: pe,
                    orientation_error: oe,
                });
            }
        }
        out
    }

    /// Every branch at every sample of the locked joint.
    pub fn solve(
        &self,
        target: &Frame,
        sampling: &Sampling,
        opts: &AnalyticOptions,
    ) -> Vec<SampleSet> {
        self.sample_values(sampling)
            .into_iter()
            .map(|v| self.solve_at(target, v, opts))
            .collect()
    }
}
