//! An independent reference for the kinematics tests: the paper robots' DH tables written out
//! by hand (transcribed from `paper-robots.json`, Tables 1–6 of the paper) and a plain
//! 4×4-matrix product chain built from nalgebra's generic rotations and translations.
//!
//! Nothing here uses swarmik's `Frame`, `sin_cos` or segment code, so agreement with
//! `Robot::fk` is evidence, not a tautology.

#![allow(dead_code)]

use nalgebra::{Matrix3, Matrix4, Rotation3, Translation3, Vector3};
use std::f64::consts::FRAC_PI_2;

/// Which DH parameter the joint variable adds to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Var {
    /// Revolute: θ = theta + q.
    Theta,
    /// Prismatic: d = d + q.
    D,
}

/// One standard-DH row `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    pub a: f64,
    pub d: f64,
    pub theta: f64,
    pub alpha: f64,
    pub var: Var,
    pub lower: f64,
    pub upper: f64,
}

const H: f64 = FRAC_PI_2;

/// A revolute row with the paper's ±π/2 range.
pub const fn rev(a: f64, d: f64, alpha: f64) -> Row {
    Row {
        a,
        d,
        theta: 0.0,
        alpha,
        var: Var::Theta,
        lower: -H,
        upper: H,
    }
}

/// A prismatic row with constant θ and range `[lo, hi]`.
pub const fn pri(a: f64, theta: f64, alpha: f64, lo: f64, hi: f64) -> Row {
    Row {
        a,
        d: 0.0,
        theta,
        alpha,
        var: Var::D,
        lower: lo,
        upper: hi,
    }
}

/// A chain of a (possibly trivial) tree.
#[derive(Debug, Clone)]
pub struct RefChain {
    /// Index of the parent chain (attached at its last row), `None` for the base.
    pub parent: Option<usize>,
    pub rows: Vec<Row>,
    /// End-effector name at the end of this chain.
    pub ee: Option<&'static str>,
}

/// A reference robot: chains in topological order; the joint vector is flat in that order.
#[derive(Debug, Clone)]
pub struct RefRobot {
    pub name: &'static str,
    pub chains: Vec<RefChain>,
    /// Ideal joints as printed: revolute in degrees, prismatic in mm.
    pub ideal_printed: Vec<f64>,
}

impl RefRobot {
    pub fn rows(&self) -> impl Iterator<Item = &Row> {
        self.chains.iter().flat_map(|c| c.rows.iter())
    }

    pub fn dof(&self) -> usize {
        self.rows().count()
    }

    /// The ideal joints in rad / mm.
    pub fn ideal(&self) -> Vec<f64> {
        self.rows()
            .zip(&self.ideal_printed)
            .map(|(r, &v)| match r.var {
                Var::Theta => v.to_radians(),
                Var::D => v,
            })
            .collect()
    }

    /// `(name, 4×4 pose)` of every end-effector, in chain order.
    pub fn fk(&self, q: &[f64]) -> Vec<(&'static str, Matrix4<f64>)> {
        assert_eq!(q.len(), self.dof());
        let mut ends: Vec<Matrix4<f64>> = Vec::new();
        let mut out = Vec::new();
        let mut k = 0;
        for c in &self.chains {
            let mut t = match c.parent {
                None => Matrix4::identity(),
                Some(p) => ends[p],
            };
            for r in &c.rows {
                let (theta, d) = match r.var {
                    Var::Theta => (r.theta + q[k], r.d),
                    Var::D => (r.theta, r.d + q[k]),
                };
                k += 1;
                t *= dh_standard(r.a, r.alpha, d, theta);
            }
            ends.push(t);
            if let Some(name) = c.ee {
                out.push((name, t));
            }
        }
        out
    }
}

/// `Rz(θ)` as a 4×4 homogeneous matrix.
pub fn rz(theta: f64) -> Matrix4<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), theta).to_homogeneous()
}

/// `Rx(α)` as a 4×4 homogeneous matrix.
pub fn rx(alpha: f64) -> Matrix4<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), alpha).to_homogeneous()
}

/// `Tz(d)`.
pub fn tz(d: f64) -> Matrix4<f64> {
    Translation3::new(0.0, 0.0, d).to_homogeneous()
}

/// `Tx(a)`.
pub fn tx(a: f64) -> Matrix4<f64> {
    Translation3::new(a, 0.0, 0.0).to_homogeneous()
}

/// Standard DH: `Rz(θ)·Tz(d)·Tx(a)·Rx(α)`.
pub fn dh_standard(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    rz(theta) * tz(d) * tx(a) * rx(alpha)
}

/// Modified (Craig) DH: `Rx(α)·Tx(a)·Rz(θ)·Tz(d)`.
pub fn dh_modified(a: f64, alpha: f64, d: f64, theta: f64) -> Matrix4<f64> {
    rx(alpha) * tx(a) * rz(theta) * tz(d)
}

/// The six paper robots (Tables 1–6; `paper-robots.json`), ideal joints from Table 18 and the
/// spec (joint 4 = −90°; the dual arm's are ours).
pub fn paper_robots() -> Vec<RefRobot> {
    let serial = |name, rows: Vec<Row>, ideal: Vec<f64>| RefRobot {
        name,
        chains: vec![RefChain {
            parent: None,
            rows,
            ee: Some("tool"),
        }],
        ideal_printed: ideal,
    };
    let six = vec![80.0, 20.0, -60.0, -90.0, 50.0, 10.0];
    vec![
        serial(
            "scara4",
            vec![
                pri(0.0, 0.0, 0.0, 0.0, 300.0),
                rev(350.0, 0.0, 0.0),
                rev(350.0, 0.0, 0.0),
                rev(0.0, 200.0, 0.0),
            ],
            vec![200.0, 20.0, -60.0, -90.0],
        ),
        serial(
            "articulated3",
            vec![
                rev(70.0, 200.0, -H),
                rev(150.0, 0.0, 0.0),
                rev(150.0, 0.0, 0.0),
            ],
            vec![80.0, 20.0, -60.0],
        ),
        serial(
            "articulated6_small",
            vec![
                rev(64.5, 170.0, -H),
                rev(305.0, 0.0, 0.0),
                rev(0.0, 0.0, H),
                rev(0.0, -220.0, -H),
                rev(0.0, 0.0, H),
                rev(0.0, -36.0, 0.0),
            ],
            six.clone(),
        ),
        serial(
            "articulated6_big",
            vec![
                rev(300.0, 320.0, -H),
                rev(700.0, 0.0, 0.0),
                rev(0.0, 0.0, -H),
                rev(0.0, 697.5, H),
                rev(0.0, 0.0, -H),
                rev(0.0, 127.5, 0.0),
            ],
            six,
        ),
        serial(
            "stanford6",
            vec![
                rev(154.0, 412.0, -H),
                rev(0.0, 0.0, 0.0),
                pri(0.0, -H, -H, 50.0, 154.0),
                rev(0.0, 0.0, H),
                rev(0.0, 0.0, -H),
                rev(0.0, 263.0, 0.0),
            ],
            vec![80.0, 20.0, 60.0, -90.0, 50.0, 10.0],
        ),
        RefRobot {
            name: "dual_arm17",
            chains: vec![
                RefChain {
                    parent: None,
                    rows: vec![rev(0.0, 400.0, H)],
                    ee: None,
                },
                RefChain {
                    parent: Some(0),
                    rows: vec![
                        rev(0.0, 200.0, H),
                        rev(0.0, 0.0, 0.0),
                        rev(0.0, 0.0, -H),
                        rev(0.0, 150.0, H),
                        rev(0.0, 0.0, -H),
                        rev(0.0, 150.0, H),
                        rev(0.0, 0.0, -H),
                        rev(0.0, 150.0, 0.0),
                    ],
                    ee: Some("arm_a"),
                },
                RefChain {
                    parent: Some(0),
                    rows: vec![
                        rev(0.0, -200.0, -H),
                        rev(0.0, 0.0, 0.0),
                        rev(0.0, 0.0, H),
                        rev(0.0, -150.0, -H),
                        rev(0.0, 0.0, H),
                        rev(0.0, -150.0, -H),
                        rev(0.0, 0.0, H),
                        rev(0.0, -150.0, 0.0),
                    ],
                    ee: Some("arm_b"),
                },
            ],
            ideal_printed: vec![
                10.0, 80.0, 20.0, -60.0, -90.0, 50.0, 10.0, 30.0, -45.0, -80.0, -20.0, 60.0, 90.0,
                -50.0, -10.0, -30.0, 45.0,
            ],
        },
    ]
}

/// The rotation block of a 4×4 matrix.
pub fn rot(m: &Matrix4<f64>) -> Matrix3<f64> {
    m.fixed_view::<3, 3>(0, 0).into_owned()
}

/// The translation column of a 4×4 matrix.
pub fn pos(m: &Matrix4<f64>) -> Vector3<f64> {
    m.fixed_view::<3, 1>(0, 3).into_owned()
}

/// Largest absolute entry difference between a swarmik frame and a 4×4 matrix:
/// `(position difference, rotation difference)`.
pub fn frame_vs_matrix(f: &swarmik::Frame, m: &Matrix4<f64>) -> (f64, f64) {
    let dp = (f.translation() - pos(m)).abs().max();
    let dr = (f.rotation_matrix() - rot(m)).abs().max();
    (dp, dr)
}

/// A seeded joint vector drawn uniformly inside the limits.
pub fn random_joints(robot: &swarmik::Robot, rng: &mut impl rand::Rng) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect()
}
