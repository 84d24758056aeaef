//! Kinematic families: which joint axes of a serial arm intersect or are parallel, and which
//! 6R family (in the naming of Elias and Wen 2022, "IK-Geo", Table I) that makes the arm.
//!
//! Two axes are **parallel** when the angle between them (as lines, so antiparallel counts) is
//! at most [`ANGLE_TOLERANCE`]; two non-parallel axes **intersect** when the distance between
//! the lines is at most [`LENGTH_TOLERANCE`] times the arm's length scale (the sum of the
//! distances between consecutive joint points and the tool); three axes **meet in a point**
//! when the point nearest all three (least squares) is within that distance of each. Arms
//! whose geometry misses a family by more than the tolerances get no family and are solved
//! numerically; within them, the closed form's answer is polished on the true model and
//! verified, so a family detected on slightly imperfect geometry never gives a wrong answer.

use super::chain::Chain;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Largest angle (rad) between two axes that still counts as parallel.
pub const ANGLE_TOLERANCE: f64 = 1e-6;

/// Largest distance between two axes, relative to the arm's length scale, that still counts
/// as intersecting.
pub const LENGTH_TOLERANCE: f64 = 1e-6;

/// A 6R family, named as in IK-Geo (joints numbered 1–6 from the base).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Spherical wrist (axes 4, 5, 6 meet in a point; Pieper) and axes 1, 2 intersect: PUMA
    /// type. Closed form: subproblems 3, 2, then 2 and 1 for the wrist. Up to 8 branches.
    SphericalTwoIntersecting,
    /// Spherical wrist and axes 2 ∥ 3: the common industrial arm with a shoulder offset (ABB,
    /// KUKA, Fanuc type). Closed form: subproblems 4, 3, 1, then 2 and 1. Up to 8 branches.
    SphericalTwoParallel,
    /// Spherical wrist with a general positioning arm (needs subproblem 5 or a 1D search):
    /// detected, solved numerically here.
    Spherical,
    /// Axes 2 ∥ 3 ∥ 4 and axes 5, 6 intersect: the UR type. Closed form: subproblems 4, 4,
    /// 1, 1, 3, 1. Up to 8 branches.
    ThreeParallelTwoIntersecting,
    /// Axes 2 ∥ 3 ∥ 4 otherwise general (needs subproblem 6 or a 1D search): detected,
    /// solved numerically here.
    ThreeParallel,
}

impl Family {
    /// The snake-case name (as in the CLI's output).
    pub fn name(self) -> &'static str {
        match self {
            Family::SphericalTwoIntersecting => "spherical_two_intersecting",
            Family::SphericalTwoParallel => "spherical_two_parallel",
            Family::Spherical => "spherical",
            Family::ThreeParallelTwoIntersecting => "three_parallel_two_intersecting",
            Family::ThreeParallel => "three_parallel",
        }
    }

    /// Whether this crate solves the family in closed form.
    pub fn closed_form(self) -> bool {
        matches!(
            self,
            Family::SphericalTwoIntersecting
                | Family::SphericalTwoParallel
                | Family::ThreeParallelTwoIntersecting
        )
    }

    /// One-line description.
    pub fn describe(self) -> &'static str {
        match self {
            Family::SphericalTwoIntersecting => {
                "spherical wrist (axes 4,5,6 meet), axes 1,2 intersect"
            }
            Family::SphericalTwoParallel => "spherical wrist (axes 4,5,6 meet), axes 2,3 parallel",
            Family::Spherical => "spherical wrist (axes 4,5,6 meet), general positioning arm",
            Family::ThreeParallelTwoIntersecting => {
                "axes 2,3,4 parallel, axes 5,6 intersect (UR type)"
            }
            Family::ThreeParallel => "axes 2,3,4 parallel",
        }
    }
}

/// The family found for a chain, and in which direction it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detected {
    /// The family.
    pub family: Family,
    /// The family holds for the chain traversed from the tool to the base (e.g. a spherical
    /// "wrist" at the shoulder: axes 1, 2, 3 meet).
    pub reversed: bool,
}

impl Detected {
    /// E.g. `spherical_two_parallel` or `spherical_two_parallel (tool to base)`.
    pub fn label(&self) -> String {
        if self.reversed {
            format!("{} (tool to base)", self.family.name())
        } else {
            self.family.name().to_string()
        }
    }
}

/// The geometric relations between the axes of a chain, with the tolerances applied.
#[derive(Debug, Clone)]
pub struct Geometry {
    scale: f64,
    h: Vec<Vector3<f64>>,
    p: Vec<Vector3<f64>>,
    revolute: Vec<bool>,
}

impl Geometry {
    /// The relations of `chain`'s axes.
    pub fn new(chain: &Chain) -> Geometry {
        let n = chain.dof();
        let mut scale = 0.0;
        for i in 1..n {
            scale += (chain.p[i] - chain.p[i - 1]).norm();
        }
        if n > 0 {
            scale += (chain.p_tool - chain.p[n - 1]).norm() + chain.p[0].norm();
        }
        Geometry {
            scale: scale.max(f64::MIN_POSITIVE),
            h: chain.h.clone(),
            p: chain.p.clone(),
            revolute: chain.revolute.clone(),
        }
    }

    /// The length scale (the robot's unit).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Whether joints `i` and `j` are revolute and their axes parallel (or antiparallel).
    pub fn parallel(&self, i: usize, j: usize) -> bool {
        self.revolute[i]
            && self.revolute[j]
            && self.h[i].cross(&self.h[j]).norm() <= ANGLE_TOLERANCE
    }

    /// Whether joints `i` and `j` are revolute, their axes not parallel, and the lines meet.
    pub fn intersect(&self, i: usize, j: usize) -> bool {
        if !(self.revolute[i] && self.revolute[j]) {
            return false;
        }
        let x = self.h[i].cross(&self.h[j]);
        let s = x.norm();
        if s <= ANGLE_TOLERANCE {
            return false;
        }
        ((self.p[j] - self.p[i]).dot(&x) / s).abs() <= LENGTH_TOLERANCE * self.scale
    }

    /// The point where axes `i`, `j`, `k` meet, if they do (least squares over the three lines).
    pub fn meet(&self, idx: [usize; 3]) -> Option<Vector3<f64>> {
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for &i in &idx {
            let proj = Matrix3::identity() - self.h[i] * self.h[i].transpose();
            a += proj;
            b += proj * self.p[i];
        }
        if !(self.intersect(idx[0], idx[1]) && self.intersect(idx[1], idx[2])) {
            return None;
        }
        let x = a.lu().solve(&b)?;
        let ok = idx.iter().all(|&i| {
            let d = x - self.p[i];
            (d - self.h[i] * self.h[i].dot(&d)).norm() <= LENGTH_TOLERANCE * self.scale
        });
        ok.then_some(x)
    }

    /// The 6R family of the chain read from joint 1 to 6, if any.
    pub fn family6(&self) -> Option<Family> {
        if self.h.len() != 6 {
            return None;
        }
        // The closed forms assume six revolute joints.
        let all_revolute = self.revolute.iter().all(|&r| r);
        if self.meet([3, 4, 5]).is_some() {
            return Some(if !all_revolute {
                Family::Spherical
            } else if self.intersect(0, 1) {
                Family::SphericalTwoIntersecting
            } else if self.parallel(1, 2) {
                Family::SphericalTwoParallel
            } else {
                Family::Spherical
            });
        }
        if self.parallel(1, 2) && self.parallel(2, 3) {
            return Some(if all_revolute && self.intersect(4, 5) {
                Family::ThreeParallelTwoIntersecting
            } else {
                Family::ThreeParallel
            });
        }
        None
    }
}

/// The family of a 6-joint chain, forward or reversed, if any (the relations involve revolute
/// joints only; a prismatic joint in the positioning arm leaves the general family). A
/// closed-form family is preferred over one solved numerically, the forward direction over the
/// reversed one.
pub fn detect6(chain: &Chain) -> Option<Detected> {
    if chain.dof() != 6 {
        return None;
    }
    let fwd = Geometry::new(chain).family6();
    let rev = Geometry::new(&chain.reversed()).family6();
    let pick = |f: Option<Family>, reversed| f.map(|family| Detected { family, reversed });
    match (fwd, rev) {
        (Some(f), Some(r)) if !f.closed_form() && r.closed_form() => pick(Some(r), true),
        (Some(f), _) => pick(Some(f), false),
        (None, r) => pick(r, true),
    }
}
