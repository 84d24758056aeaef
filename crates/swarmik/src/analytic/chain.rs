//! The canonical "product of exponentials" form of a serial arm (Murray, Li and Sastry 1994,
//! §3.2; the `h`, `p` form of Elias and Wen 2022): at the zero joint vector, in the robot's
//! base (world) frame, joint `i` turns about the unit axis `hᵢ` through the point `pᵢ` (or
//! slides along `hᵢ`), and the end-effector sits at pose `M`; then
//!
//! ```text
//! T(q) = exp(ξ₁ q₁) · … · exp(ξₙ qₙ) · M
//! ```
//!
//! It is read off the model's own forward kinematics (joint frames at `q = 0`), so DH tables,
//! URDF and any other segment description give the same form, base and tool transforms
//! included.

// Joint loops index several arrays in step.
#![allow(clippy::needless_range_loop)]

use super::subproblems::rot;
use crate::model::{JointKind, Motion, Robot};
use crate::Frame;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Why a robot has no canonical serial form.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NotSerial {
    /// More than one end-effector.
    SeveralEndEffectors(usize),
    /// A joint that does not move the end-effector (a branch off the chain).
    JointOffChain(String),
}

impl std::fmt::Display for NotSerial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotSerial::SeveralEndEffectors(n) => write!(f, "{n} end-effectors (a tree)"),
            NotSerial::JointOffChain(j) => {
                write!(f, "joint `{j}` does not move the end-effector")
            }
        }
    }
}

/// A serial chain in product-of-exponentials form (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Unit joint axes at `q = 0`, base frame.
    pub h: Vec<Vector3<f64>>,
    /// A point on each joint axis at `q = 0`, base frame.
    pub p: Vec<Vector3<f64>>,
    /// Revolute (`true`) or prismatic.
    pub revolute: Vec<bool>,
    /// End-effector rotation at `q = 0`.
    pub r_tool: Matrix3<f64>,
    /// End-effector position at `q = 0`.
    pub p_tool: Vector3<f64>,
}

/// A pose as rotation and translation.
pub type Pose = (Matrix3<f64>, Vector3<f64>);

impl Chain {
    /// The canonical form of a robot with one end-effector that every joint moves, in the
    /// order of the robot's joint vector.
    pub fn from_robot(robot: &Robot) -> std::result::Result<Chain, NotSerial> {
        let ees = robot.end_effectors();
        if ees.len() != 1 {
            return Err(NotSerial::SeveralEndEffectors(ees.len()));
        }
        let ee = &ees[0];
        for (j, joint) in robot.joints().iter().enumerate() {
            if !ee.joints.contains(&j) {
                return Err(NotSerial::JointOffChain(joint.name.clone()));
            }
        }
        let n = robot.dof();
        let q0 = vec![0.0; n];
        let segs = robot.segments();
        let mut frames: Vec<Frame> = Vec::with_capacity(segs.len());
        let mut h = vec![Vector3::zeros(); n];
        let mut p = vec![Vector3::zeros(); n];
        for s in segs {
            let parent = match s.parent {
                Some(i) => frames[i],
                None => *robot.base(),
            };
            let jf = s.joint_frame(&parent);
            if let Motion::Revolute(j) | Motion::Prismatic(j) = s.motion {
                // The joint acts about/along the z axis of its frame after the constant
                // rotation θ₀ (which turns about that same z axis).
                h[j] = Vector3::from(jf.z).normalize();
                p[j] = Vector3::from(jf.p);
            }
            frames.push(s.after_joint(&jf, &q0));
        }
        let seg = &frames[ee.segment];
        let tool = seg.compose(&ee.tool);
        Ok(Chain {
            h,
            p,
            revolute: robot
                .joints()
                .iter()
                .map(|j| j.kind == JointKind::Revolute)
                .collect(),
            r_tool: tool.rotation_matrix(),
            p_tool: tool.translation(),
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.h.len()
    }

    /// Forward kinematics `T(q)` by the product of exponentials.
    pub fn fk(&self, q: &[f64]) -> Pose {
        let mut r = Matrix3::identity();
        let mut t = Vector3::zeros();
        for i in 0..self.dof() {
            let (ri, ti) = self.joint_motion(i, q[i]);
            t += r * ti;
            r *= ri;
        }
        (r * self.r_tool, r * self.p_tool + t)
    }

    /// `exp(ξᵢ qᵢ)` as rotation and translation.
    #[inline]
    fn joint_motion(&self, i: usize, q: f64) -> Pose {
        if self.revolute[i] {
            let r = rot(&self.h[i], q);
            let t = self.p[i] - r * self.p[i];
            (r, t)
        } else {
            (Matrix3::identity(), self.h[i] * q)
        }
    }

    /// The chain traversed from the tool to the base: joint `n−1−i` of this chain becomes joint
    /// `i`, its variable negated, for the target `T⁻¹`: `T(q)⁻¹ = T'(q')` with
    /// `q'ᵢ = −q_{n−1−i}`. (`T⁻¹ = M⁻¹ exp(−ξₙqₙ)…exp(−ξ₁q₁)` and `M⁻¹ exp(ξ) M = exp(Ad_{M⁻¹} ξ)`.)
    pub fn reversed(&self) -> Chain {
        let rt = self.r_tool.transpose();
        let n = self.dof();
        let mut h = Vec::with_capacity(n);
        let mut p = Vec::with_capacity(n);
        for i in (0..n).rev() {
            h.push(rt * self.h[i]);
            p.push(rt * (self.p[i] - self.p_tool));
        }
        Chain {
            h,
            p,
            revolute: self.revolute.iter().rev().copied().collect(),
            r_tool: rt,
            p_tool: -(rt * self.p_tool),
        }
    }

    /// The chain with joint `j` held at `value`: its motion is folded into the links after it
    /// (the remaining joints keep their order).
    pub fn locked(&self, j: usize, value: f64) -> Chain {
        let (r, t) = self.joint_motion(j, value);
        let mut c = self.clone();
        c.h.remove(j);
        c.p.remove(j);
        c.revolute.remove(j);
        // Every axis after j moves rigidly with joint j's motion.
        for i in j..c.dof() {
            c.h[i] = r * c.h[i];
            c.p[i] = r * c.p[i] + t;
        }
        c.r_tool = r * self.r_tool;
        c.p_tool = r * self.p_tool + t;
        c
    }

    /// Position error (length) and rotation angle (rad) between `T(q)` and `target`.
    pub fn error(&self, q: &[f64], target: &Pose) -> (f64, f64) {
        let (r, t) = self.fk(q);
        let pe = (t - target.1).norm();
        let m = target.0.transpose() * r;
        let v = Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
        let oe = (0.5 * v.norm()).atan2(0.5 * (m.trace() - 1.0));
        (pe, oe)
    }

    /// Polishes a 6-joint solution by damped Gauss–Newton (Levenberg–Marquardt) steps on the
    /// spatial twist error, at most `steps` of them, stopping once the position error is below
    /// `pos_tol` and the rotation angle below `ori_tol`. Returns the final errors.
    pub fn polish6(
        &self,
        q: &mut [f64; 6],
        target: &Pose,
        steps: usize,
        pos_tol: f64,
        ori_tol: f64,
    ) -> (f64, f64) {
        debug_assert_eq!(self.dof(), 6);
        let mut last = (f64::INFINITY, f64::INFINITY);
        for it in 0..=steps {
            // FK with the joint frames needed for the spatial Jacobian.
            let mut r = Matrix3::identity();
            let mut t = Vector3::zeros();
            let mut jac = Matrix6::zeros();
            for i in 0..6 {
                // Axis i in the current configuration (moved by joints before it).
                let w = r * self.h[i];
                let pt = r * self.p[i] + t;
                if self.revolute[i] {
                    // Column of the spatial Jacobian for the point the tool is at is built
                    // below, after the tool position is known; store the axis and point.
                    jac.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&pt);
                } else {
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&w);
                }
                let (ri, ti) = self.joint_motion(i, q[i]);
                t += r * ti;
                r *= ri;
            }
            let rc = r * self.r_tool;
            let pc = r * self.p_tool + t;
            let dp = target.1 - pc;
            let m = target.0 * rc.transpose();
            let v = Vector3::new(
                m[(2, 1)] - m[(1, 2)],
                m[(0, 2)] - m[(2, 0)],
                m[(1, 0)] - m[(0, 1)],
            );
            let sn = 0.5 * v.norm();
            let cs = 0.5 * (m.trace() - 1.0);
            let ang = sn.atan2(cs);
            last = (dp.norm(), ang);
            if (last.0 <= pos_tol && last.1 <= ori_tol) || it == steps {
                break;
            }
            // Rotation vector of target · current⁻¹.
            let dw = if sn > 1e-9 {
                v * (ang / (2.0 * sn))
            } else {
                v * 0.5
            };
            for i in 0..6 {
                if self.revolute[i] {
                    let w: Vector3<f64> = jac.fixed_view::<3, 1>(3, i).into();
                    let pt: Vector3<f64> = jac.fixed_view::<3, 1>(0, i).into();
                    jac.fixed_view_mut::<3, 1>(0, i)
                        .copy_from(&w.cross(&(pc - pt)));
                }
            }
            let e = Vector6::new(dp[0], dp[1], dp[2], dw[0], dw[1], dw[2]);
            // Levenberg–Marquardt with a tiny damping: (JᵀJ + μI) Δ = Jᵀe.
            let jt = jac.transpose();
            let mut a = jt * jac;
            let mu = 1e-12 * a.trace().max(1.0);
            for k in 0..6 {
                a[(k, k)] += mu;
            }
            let Some(dq) = a.cholesky().map(|c| c.solve(&(jt * e))) else {
                break;
            };
            for k in 0..6 {
                q[k] += dq[k];
            }
        }
        last
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model as robots;
    use rand::{Rng, SeedableRng};

    fn check_fk(robot: &Robot) {
        let chain = Chain::from_robot(robot).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let q: Vec<f64> = robot
                .joints()
                .iter()
                .map(|j| rng.random_range(j.lower..=j.upper))
                .collect();
            let f = robot.fk(&q).unwrap()[0];
            let (r, t) = chain.fk(&q);
            let scale = robot.reach();
            assert!(
                (t - f.translation()).norm() < 1e-12 * scale,
                "{}",
                robot.name()
            );
            assert!((r - f.rotation_matrix()).abs().max() < 1e-12);
            // The reversed chain maps T⁻¹.
            let rev = chain.reversed();
            let qr: Vec<f64> = q.iter().rev().map(|v| -v).collect();
            let (r2, t2) = rev.fk(&qr);
            let inv = f.inverse();
            assert!((t2 - inv.translation()).norm() < 1e-11 * scale);
            assert!((r2 - inv.rotation_matrix()).abs().max() < 1e-12);
            // Locking a joint keeps the FK.
            let lock = 2.min(q.len() - 1);
            let l = chain.locked(lock, q[lock]);
            let mut ql = q.clone();
            ql.remove(lock);
            let (r3, t3) = l.fk(&ql);
            assert!((t3 - f.translation()).norm() < 1e-11 * scale);
            assert!((r3 - f.rotation_matrix()).abs().max() < 1e-12);
        }
    }

    #[test]
    fn poe_matches_model_fk() {
        for name in [
            "articulated6_big",
            "articulated6_small",
            "stanford6",
            "scara4",
        ] {
            check_fk(&robots::builtin(name).unwrap());
        }
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/urdf/");
        let ur5 = crate::model::urdf::from_file(format!("{root}ur5.urdf"), "base_link", &["tool0"]);
        check_fk(&ur5.unwrap());
    }

    #[test]
    fn trees_are_refused() {
        let r = robots::builtin("dual_arm17").unwrap();
        assert!(matches!(
            Chain::from_robot(&r),
            Err(NotSerial::SeveralEndEffectors(2))
        ));
    }
}
