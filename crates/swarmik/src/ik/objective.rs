//! The IK objective: the pose-error fitness a swarm minimises (docs/kinematics.md, pose error).
//!
//! `f(q) = Σ_ee [ e_p(q) + λ·e_R(q) ]`, with `e_p` the position distance (robot unit) and
//! `e_R` the rotation angle (rad) of each end-effector (orientation is skipped for
//! position-only targets). λ is a length per radian: its default, 100 mm/rad, weighs an
//! orientation error as the displacement it causes at a point 100 mm from the wrist — the
//! scale of a typical tool — so neither term swamps the other on arm-sized robots.
//! Success is judged separately by [`Tolerances`], never by `f`.

use crate::error::{Error, Result};
use crate::goal::{Goal, GoalMode, ResolvedTolerances, Tolerances};
use crate::kinematics::atan2::atan2;
use crate::kinematics::pose_error::{dot, norm};
use crate::kinematics::{pose_errors, BatchFk, ChunkPoses, FkWorkspace, Lanes, PoseLanes, LANES};
use crate::model::{Frame, Robot};
use crate::pso::Objective;
#[cfg(target_arch = "x86_64")]
use crate::simd::fitness;
use crate::simd::fitness::FitnessTerms;
use crate::simd::Kernels;
use serde::{Deserialize, Serialize};

/// Default orientation weight λ: 0.1 m per radian.
pub const DEFAULT_LAMBDA_M_PER_RAD: f64 = 0.1;

/// Per-end-effector errors of a joint vector, and whether they meet the tolerances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseReport {
    /// Position error per end-effector (robot unit).
    pub position_error: Vec<f64>,
    /// Orientation error per end-effector (rad; reported for position-only targets too, which
    /// do not constrain it).
    pub orientation_error: Vec<f64>,
    /// Every end-effector within tolerance and every joint inside its limits.
    pub success: bool,
}

/// The IK fitness over a robot's joint box.
#[derive(Debug, Clone)]
pub struct PoseObjective<'a> {
    robot: &'a Robot,
    goal: Goal,
    lambda: f64,
    tol: ResolvedTolerances,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// 1.0 where the orientation term counts, 0.0 for position-only targets.
    orientation_on: Vec<f64>,
    /// The fitness kernels, chosen at construction (`simd/fitness.rs`).
    kernels: Kernels,
    /// A fitness above this cannot meet the tolerances (see [`goal_fitness_bound`]).
    goal_bound: f64,
}

/// Scratch space of a [`PoseObjective`].
#[derive(Debug, Clone)]
pub struct PoseWorkspace {
    batch: BatchFk,
    single: FkWorkspace,
    poses: Vec<Frame>,
}

impl<'a> PoseObjective<'a> {
    /// The objective for `goal` (checked here) with orientation weight `lambda_m_per_rad`
    /// (metres per radian; converted to the robot's unit) and success `tolerances`.
    pub fn new(
        robot: &'a Robot,
        goal: Goal,
        lambda_m_per_rad: f64,
        tolerances: Tolerances,
    ) -> Result<Self> {
        goal.check(robot)?;
        tolerances.check()?;
        if !(lambda_m_per_rad.is_finite() && lambda_m_per_rad >= 0.0) {
            return Err(Error::InvalidConfig(format!(
                "orientation weight λ must be finite and ≥ 0, got {lambda_m_per_rad}"
            )));
        }
        let orientation_on = goal
            .targets
            .iter()
            .map(|t| {
                if t.mode == GoalMode::FullPose {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let position_tolerance = tolerances.position_in(robot.unit());
        let lambda = robot.unit().from_metres(lambda_m_per_rad);
        let goal_bound = goal_fitness_bound(
            &goal,
            position_tolerance,
            lambda * tolerances.orientation_rad,
        );
        Ok(PoseObjective {
            robot,
            goal_bound,
            lambda,
            tol: tolerances.resolve(robot.unit()),
            lower: robot.lower(),
            upper: robot.upper(),
            orientation_on,
            goal,
            kernels: Kernels::detect(),
        })
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        self.robot
    }

    /// The goal.
    pub fn goal(&self) -> &Goal {
        &self.goal
    }

    /// λ in the robot's length unit per radian.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Position tolerance in the robot's unit.
    pub fn position_tolerance(&self) -> f64 {
        self.tol.position
    }

    /// Orientation tolerance (rad).
    pub fn orientation_tolerance(&self) -> f64 {
        self.tol.orientation
    }

    /// The fitness from unpacked poses: the reference the batch path is tested against.
    #[cfg(test)]
    fn fitness_of(&self, poses: &[Frame]) -> f64 {
        let mut f = 0.0;
        for ((pose, t), on) in poses
            .iter()
            .zip(&self.goal.targets)
            .zip(&self.orientation_on)
        {
            let dp = [
                pose.p[0] - t.pose.p[0],
                pose.p[1] - t.pose.p[1],
                pose.p[2] - t.pose.p[2],
            ];
            f += norm(&dp);
            if *on != 0.0 {
                f += self.lambda * crate::kinematics::orientation_error(pose, &t.pose);
            }
        }
        f
    }

    /// The fitness of each lane of one batch-FK chunk, `Σ_ee e_p + λ·e_R`, over every lane
    /// (the padding lanes of a short chunk too): with AVX2 in `simd/fitness.rs`, else here;
    /// both give the same bits.
    #[inline(always)]
    fn chunk_fitness(&self, poses: &ChunkPoses<'_>) -> Lanes {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = self.kernels.avx2() {
            return fitness::chunk(avx2, &self.terms(), poses);
        }
        self.chunk_fitness_lanes(poses)
    }

    /// What the fitness sums, for the kernels.
    #[inline(always)]
    fn terms(&self) -> FitnessTerms<'_> {
        FitnessTerms {
            targets: &self.goal.targets,
            orientation_on: &self.orientation_on,
            lambda: self.lambda,
        }
    }

    /// The fitness of two chunks, lanes 0–3 from `lo` and 4–7 from `hi`: with AVX-512 in
    /// `simd/fitness.rs`, else two [`PoseObjective::chunk_fitness`]; the same bits.
    #[inline(always)]
    fn pair_fitness(&self, lo: &ChunkPoses<'_>, hi: &ChunkPoses<'_>) -> [f64; 2 * LANES] {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx512) = self.kernels.avx512() {
            return fitness::pair(avx512, &self.terms(), lo, hi);
        }
        let (a, b) = (self.chunk_fitness(lo), self.chunk_fitness(hi));
        std::array::from_fn(|l| if l < LANES { a[l] } else { b[l - LANES] })
    }

    /// The portable chunk fitness (which the compiler leaves mostly scalar: `atan2`'s octant
    /// choice stays as branches).
    // Lane loops index several arrays in step, which is what the vectoriser needs to see.
    #[allow(clippy::needless_range_loop)]
    #[inline]
    fn chunk_fitness_lanes(&self, poses: &ChunkPoses<'_>) -> Lanes {
        let mut f = [0.0; LANES];
        for (k, (t, on)) in self
            .goal
            .targets
            .iter()
            .zip(&self.orientation_on)
            .enumerate()
        {
            let pose = poses.get(k);
            let t = &t.pose;
            for l in 0..LANES {
                let dp = [
                    pose.p[0][l] - t.p[0],
                    pose.p[1][l] - t.p[1],
                    pose.p[2][l] - t.p[2],
                ];
                f[l] += norm(&dp);
            }
            if *on != 0.0 {
                let (sin, cos) = rotation_sin_cos(pose, t);
                for l in 0..LANES {
                    f[l] += self.lambda * atan2(sin[l], cos[l]);
                }
            }
        }
        f
    }

    /// Errors and success of joint vector `q` (checked independently by single FK).
    pub fn report(&self, ws: &mut PoseWorkspace, q: &[f64]) -> PoseReport {
        self.report_in(&mut ws.single, &mut ws.poses, q)
    }

    /// [`PoseObjective::report`] with only the scratch space it needs: an FK workspace of the
    /// robot and one frame per end-effector.
    pub fn report_in(
        &self,
        single: &mut FkWorkspace,
        poses: &mut [Frame],
        q: &[f64],
    ) -> PoseReport {
        let ne = self.robot.end_effectors().len();
        let poses = &mut poses[..ne];
        self.robot.fk_into(q, single, poses);
        let mut pe = Vec::with_capacity(ne);
        let mut oe = Vec::with_capacity(ne);
        let mut ok = self.robot.within_limits(q);
        for (pose, t) in poses.iter().zip(&self.goal.targets) {
            // The true orientation error even for position-only targets; `is_met` judges
            // success on the constrained axes only.
            let (ep, er) = pose_errors(pose, &t.pose);
            ok &= t.is_met(ep, er, self.tol, || t.error_components(pose));
            pe.push(ep);
            oe.push(er);
        }
        PoseReport {
            position_error: pe,
            orientation_error: oe,
            success: ok,
        }
    }
}

/// `sin` and `cos` of the rotation angle between each lane's pose and `target`, with the
/// operations of [`crate::kinematics::orientation_error`] (whose `atan2` of them is the angle).
#[inline(always)]
fn rotation_sin_cos(pose: &PoseLanes, target: &Frame) -> (Lanes, Lanes) {
    let t = [target.x, target.y, target.z];
    let mut sin = [0.0; LANES];
    let mut cos = [0.0; LANES];
    for l in 0..LANES {
        // M_ij = t_i · r_j  (M = R*ᵀ R), r_j = column j of the lane's rotation.
        let m = |i: usize, j: usize| {
            let r = &pose.r[j];
            dot(&t[i], &[r[0][l], r[1][l], r[2][l]])
        };
        let tr = m(0, 0) + m(1, 1) + m(2, 2);
        let v = [m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)];
        sin[l] = 0.5 * norm(&v);
        cos[l] = 0.5 * (tr - 1.0);
    }
    (sin, cos)
}

/// An upper bound on the fitness of any joint vector that meets the tolerances, so that
/// [`Objective::goal_reached`] can skip its FK for a fitness above it: with every
/// end-effector within `e_p ≤ ptol` and `e_R ≤ otol`, the fitness `Σ e_p + λ·e_R` (the same
/// `e_p`, `e_R` bits as the tolerance check's) is at most `Σ (ptol + λ·otol)` up to the
/// rounding of the sums, which the factor covers many times over. Per-axis tolerances are
/// checked on other quantities (components, the rotation vector), so then there is no
/// bound: `+∞`.
fn goal_fitness_bound(goal: &Goal, ptol: f64, lambda_otol: f64) -> f64 {
    if goal.targets.iter().any(|t| t.axis_tolerance.is_some()) {
        return f64::INFINITY;
    }
    let sum: f64 = goal
        .targets
        .iter()
        .map(|t| match t.mode {
            GoalMode::FullPose => ptol + lambda_otol,
            GoalMode::PositionOnly => ptol,
        })
        .sum();
    sum * (1.0 + 1e-9)
}

impl Objective for PoseObjective<'_> {
    type Workspace = PoseWorkspace;

    fn dim(&self) -> usize {
        self.robot.dof()
    }

    fn lower(&self) -> &[f64] {
        &self.lower
    }

    fn upper(&self) -> &[f64] {
        &self.upper
    }

    fn workspace(&self) -> PoseWorkspace {
        PoseWorkspace {
            batch: BatchFk::new(self.robot),
            single: FkWorkspace::new(self.robot),
            poses: vec![Frame::IDENTITY; self.robot.end_effectors().len()],
        }
    }

    fn evaluate(&self, ws: &mut PoseWorkspace, xs: &[f64], out: &mut [f64]) {
        // The fitness of `fitness_of`, computed on the batch FK's lanes directly (the same
        // operations in the same order, so the same bits, without unpacking into frames).
        ws.batch
            .eval_lane_pairs(self.robot, xs, |start, m, lo, hi| match hi {
                Some(hi) => {
                    let f = self.pair_fitness(lo, hi);
                    out[start..start + m].copy_from_slice(&f[..m]);
                }
                None => {
                    let f = self.chunk_fitness(lo);
                    out[start..start + m].copy_from_slice(&f[..m]);
                }
            });
    }

    fn goal_reached(&self, ws: &mut PoseWorkspace, x: &[f64], f: f64) -> bool {
        // Allocation-free: called inside the swarm loop whenever the global best improves.
        // Most improvements are far from the goal, and their fitness says so without FK.
        if f.is_nan() || f > self.goal_bound {
            return false;
        }
        let ne = self.robot.end_effectors().len();
        let poses = &mut ws.poses[..ne];
        self.robot.fk_into(x, &mut ws.single, poses);
        self.robot.within_limits(x)
            && poses
                .iter()
                .zip(&self.goal.targets)
                .zip(&self.orientation_on)
                .all(|((pose, t), on)| {
                    let (ep, er) = pose_errors(pose, &t.pose);
                    let er = if *on != 0.0 { er } else { 0.0 };
                    t.is_met(ep, er, self.tol, || t.error_components(pose))
                })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The fitness bound of `goal_reached` never changes its answer: near the goal, at
    /// distances on both sides of the tolerances, `goal_reached(x, f(x))` is the full
    /// tolerance check of `report`, for full-pose and position-only targets; and the
    /// bound is no looser than the tolerances' own fitness.
    #[test]
    fn goal_bound_keeps_the_tolerance_check() -> Result<()> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for name in ["articulated6_big", "dual_arm17", "scara4"] {
            let robot = crate::model::builtin(name)?;
            let q0 = robot.middle();
            let mut goal = Goal::from_fk(&robot, &q0)?;
            for position_only in [false, true] {
                if position_only {
                    for t in &mut goal.targets {
                        t.mode = GoalMode::PositionOnly;
                    }
                }
                let obj = PoseObjective::new(&robot, goal.clone(), 0.1, Tolerances::default())?;
                assert!(obj.goal_bound.is_finite());
                let mut ws = obj.workspace();
                let (mut met, mut missed) = (0, 0);
                for i in 0..3000 {
                    let scale = 10f64.powf(-9.0 + 4.0 * (i % 100) as f64 / 100.0);
                    let q: Vec<f64> = q0
                        .iter()
                        .map(|q| q + scale * (2.0 * rng.random::<f64>() - 1.0))
                        .collect();
                    let mut f = [0.0];
                    obj.evaluate(&mut ws, &q, &mut f);
                    let full = obj.report(&mut ws, &q).success;
                    assert_eq!(obj.goal_reached(&mut ws, &q, f[0]), full, "{name}, {q:?}");
                    if full {
                        met += 1;
                    } else {
                        missed += 1;
                    }
                }
                assert!(
                    met > 100 && missed > 100,
                    "{name}: {met} met, {missed} missed"
                );
            }
            // The bound is the tolerances' fitness, so only fitness values that close to the
            // goal run the FK.
            let full_pose = Goal::from_fk(&robot, &q0)?;
            let obj = PoseObjective::new(&robot, full_pose, 0.1, Tolerances::default())?;
            let per_ee = obj.tol.position + obj.lambda * obj.tol.orientation;
            let ne = robot.end_effectors().len() as f64;
            assert!(obj.goal_bound >= ne * per_ee && obj.goal_bound < 1.001 * ne * per_ee);
        }
        Ok(())
    }

    /// The batch fitness (lanes, no frames) equals the fitness of single-FK poses bit for
    /// bit on `kernels`, for full-pose and position-only targets and batch sizes around the
    /// lane count and the eight lanes of an AVX-512 chunk.
    fn batch_fitness_equals_frame_fitness(kernels: Kernels) -> Result<()> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for name in ["articulated6_big", "dual_arm17", "scara4"] {
            let robot = crate::model::builtin(name)?;
            let mut goal = Goal::from_fk(&robot, &robot.middle())?;
            for position_only in [false, true] {
                if position_only {
                    for t in &mut goal.targets {
                        t.mode = GoalMode::PositionOnly;
                    }
                }
                let mut obj = PoseObjective::new(&robot, goal.clone(), 0.1, Tolerances::default())?;
                obj.kernels = kernels;
                let mut ws = obj.workspace();
                ws.batch = BatchFk::with_kernels(&robot, kernels);
                for n in [1, 3, 4, 5, 8, 13, 16] {
                    let xs: Vec<f64> = (0..n * robot.dof())
                        .map(|i| {
                            let j = i % robot.dof();
                            rng.random_range(obj.lower()[j]..=obj.upper()[j])
                        })
                        .collect();
                    let mut f = vec![f64::NAN; n];
                    obj.evaluate(&mut ws, &xs, &mut f);
                    let mut single = FkWorkspace::new(&robot);
                    let mut poses = vec![Frame::IDENTITY; robot.end_effectors().len()];
                    for (i, q) in xs.chunks_exact(robot.dof()).enumerate() {
                        robot.fk_into(q, &mut single, &mut poses);
                        let reference = obj.fitness_of(&poses);
                        assert!(reference > 0.0);
                        assert_eq!(
                            f[i].to_bits(),
                            reference.to_bits(),
                            "{name}, n = {n}, i = {i}"
                        );
                    }
                }
            }
        }
        Ok(())
    }

    #[test]
    fn portable_batch_fitness_equals_frame_fitness() -> Result<()> {
        batch_fitness_equals_frame_fitness(Kernels::portable())
    }

    #[test]
    #[cfg_attr(not(swarmik_cpu_avx2), ignore = "this CPU has no AVX2 and FMA")]
    fn avx2_batch_fitness_equals_frame_fitness() -> Result<()> {
        let level = crate::simd::CpuLevel::Avx2;
        batch_fitness_equals_frame_fitness(Kernels::exactly(level).expect("AVX2 (build.rs)"))
    }

    #[test]
    #[cfg_attr(not(swarmik_cpu_avx512), ignore = "this CPU has no AVX-512")]
    fn avx512_batch_fitness_equals_frame_fitness() -> Result<()> {
        let level = crate::simd::CpuLevel::Avx512;
        batch_fitness_equals_frame_fitness(Kernels::exactly(level).expect("AVX-512 (build.rs)"))
    }
}
