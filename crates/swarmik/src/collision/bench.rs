//! `bench ik --scene`: the TRAC-IK protocol with obstacles. Targets are FK of seeded random
//! joint vectors that keep the model's clearance (so a collision-free answer exists); the start
//! is the middle of the limits; an answer counts when the pose is within the tolerances, the
//! joints inside the limits and every checked pair at least the clearance apart — all
//! re-measured on the returned joints — within the time cap.

use super::check::CollisionModel;
use crate::bench_ik::{run_cases, BenchIkConfig, BenchIkReport, IkCase};
use crate::error::{Error, Result};
use crate::kinematics::FkWorkspace;
use crate::model::{Frame, Robot};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Duration;

/// Largest number of draws per case before the scene is declared too crowded.
pub const MAX_DRAWS: usize = 100_000;

/// Draws `samples` cases: sample `i` takes draws from ChaCha8 stream `i` of `seed` until one
/// is inside the limits and clear by the model's clearance; targets are its FK.
pub fn make_collision_free_cases(
    robot: &Robot,
    model: &CollisionModel,
    samples: usize,
    seed: u64,
) -> Result<Vec<IkCase>> {
    let (lower, upper) = (robot.lower(), robot.upper());
    let q0 = robot.middle();
    let mut fk = FkWorkspace::new(robot);
    let mut ws = model.workspace(robot);
    let mut out = Vec::with_capacity(samples);
    for i in 0..samples {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(i as u64);
        let mut found = None;
        for _ in 0..MAX_DRAWS {
            let q: Vec<f64> = lower
                .iter()
                .zip(&upper)
                .map(|(&lo, &hi)| (lo + rng.random::<f64>() * (hi - lo)).clamp(lo, hi))
                .collect();
            model.pose(robot, &q, &mut ws);
            if model.closest(&mut ws, model.clearance()).is_none() {
                found = Some(q);
                break;
            }
        }
        let q_true = found.ok_or_else(|| {
            Error::Collision(format!(
                "no collision-free joint vector in {MAX_DRAWS} draws for case {i}: the scene leaves the robot no room"
            ))
        })?;
        let mut targets = vec![Frame::IDENTITY; robot.end_effectors().len()];
        robot.fk_into(&q_true, &mut fk, &mut targets);
        out.push(IkCase {
            q_true,
            targets,
            q0: q0.clone(),
        });
    }
    Ok(out)
}

/// The outcome of a collision benchmark: the pose benchmark's report with successes counted
/// only when the answer is also clear.
#[derive(Debug, Clone)]
pub struct CollisionBenchReport {
    /// The pose benchmark (its `successes` are pose-only).
    pub pose: BenchIkReport,
    /// Answers reached within the cap and clear by the clearance.
    pub successes: usize,
    /// Answers the solver called a success that the re-check rejects (must be 0).
    pub false_successes: usize,
    /// Answers whose pose was reached but that collide (or are closer than the clearance).
    pub reached_in_collision: usize,
    /// The returned joint vectors, in case order.
    pub joints: Vec<Vec<f64>>,
    /// Whether the solver called each answer a success, in case order.
    pub claims: Vec<bool>,
}

impl CollisionBenchReport {
    /// `successes / samples`.
    pub fn success_rate(&self) -> f64 {
        self.successes as f64 / self.pose.samples.max(1) as f64
    }

    /// The Markdown header of [`CollisionBenchReport::table_row`].
    pub fn table_header() -> String {
        "| robot | solver | samples | clearance | tol | cap (ms) | success | mean (µs) | median (µs) | p99 (µs) | in collision | false success |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
            .to_string()
    }

    /// One Markdown row.
    pub fn table_row(&self, clearance: f64) -> String {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        let p = &self.pose;
        format!(
            "| {} | {} | {} | {} | {:.0e} | {} | {:.2} % | {:.1} | {:.1} | {:.1} | {} | {} |",
            p.robot,
            p.solver,
            p.samples,
            clearance,
            p.config.position_tolerance,
            p.config.time_cap.as_secs_f64() * 1e3,
            100.0 * self.success_rate(),
            us(p.mean_time),
            us(p.median_time),
            us(p.p99_time),
            self.reached_in_collision,
            self.false_successes
        )
    }
}

/// Runs `solver` (returning the joints and whether it claims success) on `cases` and
/// re-checks every answer: pose and limits by [`run_cases`], clearance by `model`.
pub fn run_collision_cases<F>(
    robot: &Robot,
    model: &CollisionModel,
    cases: &[IkCase],
    cfg: &BenchIkConfig,
    solver_name: &str,
    mut solver: F,
) -> Result<CollisionBenchReport>
where
    F: FnMut(&Robot, &[Frame], &[f64], Duration) -> (Vec<f64>, bool),
{
    let mut claims = Vec::with_capacity(cases.len());
    let mut joints = Vec::with_capacity(cases.len());
    let pose = run_cases(robot, cases, cfg, solver_name, |r, t, q0, cap| {
        let (q, claim) = solver(r, t, q0, cap);
        claims.push(claim);
        joints.push(q.clone());
        q
    })?;
    let mut ws = model.workspace(robot);
    let (mut successes, mut false_successes, mut in_collision) = (0, 0, 0);
    for ((res, q), claim) in pose.results.iter().zip(&joints).zip(&claims) {
        let clear = q.len() == robot.dof()
            && q.iter().all(|v| v.is_finite())
            && model.check(robot, q, &mut ws)?.collision_free;
        let ok = res.success && clear;
        successes += ok as usize;
        false_successes += (*claim && !(res.verdict.reached && clear)) as usize;
        in_collision += (res.verdict.reached && !clear) as usize;
    }
    Ok(CollisionBenchReport {
        pose,
        successes,
        false_successes,
        reached_in_collision: in_collision,
        joints,
        claims,
    })
}
