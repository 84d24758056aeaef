//! Closed-form 6R inverse kinematics by subproblem decomposition (Elias and Wen 2022,
//! "IK-Geo", §IV), for the families of [`super::family`], in the chain's own direction.
//!
//! Notation: `Eᵢ = exp(ξᵢ qᵢ)` moves a point `x` to `rot(hᵢ, qᵢ)(x − pᵢ) + pᵢ` and fixes
//! every point of axis `i`; `Rᵢ = rot(hᵢ, qᵢ)`; the target is `(R_t, p_t)`, the tool pose at
//! `q = 0` is `(R_M, p_M)`, and `R_tt = R_t R_Mᵀ` is the rotation `R₁⋯R₆`.
//!
//! * **Spherical wrist** (axes 4, 5, 6 meet at `W₀`): `E₁E₂E₃ W₀ = W_t = p_t + R_tt (W₀ − p_M)`.
//!   - axes 1, 2 meet at `O`: `‖E₃W₀ − O‖ = ‖W_t − O‖` gives q₃ (subproblem 3), then
//!     `rot(h₁, −q₁)(W_t − O) = rot(h₂, q₂)(E₃W₀ − O)` gives q₁, q₂ (subproblem 2);
//!   - axes 2 ∥ 3: rotations about them keep the component along h₂, so
//!     `h₂ᵀ rot(h₁, −q₁)(W_t − p₁) = h₂ᵀ(W₀ − p₁)` gives q₁ (subproblem 4); then
//!     `‖E₃W₀ − p₂‖ = ‖E₁⁻¹W_t − p₂‖` gives q₃ (subproblem 3) and q₂ follows (subproblem 1);
//!   - the wrist: `R₄R₅R₆ = R_w = (R₁R₂R₃)ᵀ R_tt`; `rot(h₄, −q₄) R_w h₆ = rot(h₅, q₅) h₆`
//!     gives q₄, q₅ (subproblem 2), and q₆ follows (subproblem 1).
//! * **Three parallel axes** 2 ∥ 3 ∥ 4 with axes 5, 6 meeting at `O₀` (UR type):
//!   `E₁⋯E₄ O₀ = O_t = p_t + R_tt (O₀ − p_M)`, so `h₂ᵀ rot(h₁, −q₁)(O_t − p₁) = h₂ᵀ(O₀ − p₁)`
//!   gives q₁ (subproblem 4); `R₂R₃R₄ = rot(h₂, θ)` leaves h₂ fixed, so
//!   `h₂ᵀ R₁ᵀ R_tt h₆ = h₂ᵀ rot(h₅, q₅) h₆` gives q₅ (subproblem 4), then q₆ and θ
//!   (subproblem 1), and the planar elbow gives q₃ (subproblem 3), q₂ (subproblem 1) and
//!   q₄ (subproblem 1).
//!
//! Each solver returns the candidate branches (up to 8) and whether a continuum was met
//! (a free angle: the candidates then hold one representative of it, that angle set to 0).

use super::chain::{Chain, Pose};
use super::family::{Family, Geometry};
use super::subproblems::{rot, sp1, sp2, sp3, sp4, Pair, Two};
use nalgebra::{Matrix3, Vector3};

/// Up to eight candidate joint vectors of a 6R arm.
#[derive(Debug, Clone, Default)]
pub struct Candidates {
    /// Candidate joint vectors (not yet polished or checked against limits).
    pub q: Vec<[f64; 6]>,
    /// A subproblem met a continuum of solutions (a singular pose).
    pub continuum: bool,
}

/// The precomputed geometry a family's solver needs.
#[derive(Debug, Clone)]
pub struct Solver6 {
    chain: Chain,
    family: Family,
    /// Spherical wrist: the wrist centre; UR type: the point where axes 5, 6 meet.
    centre: Vector3<f64>,
    /// For SphericalTwoIntersecting: the point where axes 1 and 2 meet.
    shoulder: Vector3<f64>,
    /// A unit vector orthogonal to h₂ (UR type).
    perp2: Vector3<f64>,
}

/// The point nearest both lines `(p1, h1)` and `(p2, h2)` (midpoint of the common normal).
fn closest_point(
    p1: &Vector3<f64>,
    h1: &Vector3<f64>,
    p2: &Vector3<f64>,
    h2: &Vector3<f64>,
) -> Vector3<f64> {
    let w = p1 - p2;
    let b = h1.dot(h2);
    let d = h1.dot(&w);
    let e = h2.dot(&w);
    let den = 1.0 - b * b;
    let s = (b * e - d) / den;
    let t = (e - b * d) / den;
    0.5 * ((p1 + h1 * s) + (p2 + h2 * t))
}

/// A unit vector orthogonal to `h`.
fn orthogonal(h: &Vector3<f64>) -> Vector3<f64> {
    let a = if h[0].abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    h.cross(&a).normalize()
}

/// Subproblem 1 with a continuum mapped to the representative 0.
#[inline]
fn sp1_or_zero(p: &Vector3<f64>, q: &Vector3<f64>, k: &Vector3<f64>, cont: &mut bool) -> f64 {
    match sp1(p, q, k) {
        Some(a) => a.theta,
        None => {
            *cont = true;
            0.0
        }
    }
}

/// Subproblem 4's angles, a continuum mapped to the representative 0.
#[inline]
fn sp_two(t: Two, cont: &mut bool) -> ([f64; 2], usize) {
    let mut out = [0.0; 2];
    let mut n = 0;
    match t {
        Two::Continuum => {
            *cont = true;
            return ([0.0, 0.0], 1);
        }
        Two::Finite(a) => {
            for x in a.iter().flatten() {
                out[n] = x.theta;
                n += 1;
            }
        }
    }
    (out, n)
}

/// Subproblem 2 `rot(k₁,θ₁)p₁ = rot(k₂,θ₂)p₂`; on a continuum θ₁ = 0 and θ₂ by subproblem 1.
#[inline]
fn sp2_or_rep(
    p1: &Vector3<f64>,
    p2: &Vector3<f64>,
    k1: &Vector3<f64>,
    k2: &Vector3<f64>,
    cont: &mut bool,
) -> ([(f64, f64); 2], usize) {
    let mut out = [(0.0, 0.0); 2];
    let mut n = 0;
    match sp2(p1, p2, k1, k2) {
        Pair::Continuum => {
            *cont = true;
            let t2 = sp1_or_zero(p2, p1, k2, cont);
            out[0] = (0.0, t2);
            n = 1;
        }
        Pair::Finite(a) => {
            for x in a.iter().flatten() {
                out[n] = (x.theta1, x.theta2);
                n += 1;
            }
        }
    }
    (out, n)
}

impl Solver6 {
    /// The solver of a chain of the given closed-form family (forward direction); `None` when
    /// the family has no closed form here or the chain does not have 6 joints.
    pub fn new(chain: &Chain, family: Family) -> Option<Solver6> {
        if chain.dof() != 6 || !family.closed_form() {
            return None;
        }
        let g = Geometry::new(chain);
        let (h, p) = (&chain.h, &chain.p);
        let (centre, shoulder) = match family {
            Family::SphericalTwoIntersecting => (
                g.meet([3, 4, 5])?,
                closest_point(&p[0], &h[0], &p[1], &h[1]),
            ),
            Family::SphericalTwoParallel => (g.meet([3, 4, 5])?, Vector3::zeros()),
            Family::ThreeParallelTwoIntersecting => {
                (closest_point(&p[4], &h[4], &p[5], &h[5]), Vector3::zeros())
            }
            _ => return None,
        };
        Some(Solver6 {
            chain: chain.clone(),
            family,
            centre,
            shoulder,
            perp2: orthogonal(&h[1]),
        })
    }

    /// The family solved.
    pub fn family(&self) -> Family {
        self.family
    }

    /// The candidate branches for the target pose (base frame).
    pub fn candidates(&self, target: &Pose) -> Candidates {
        match self.family {
            Family::ThreeParallelTwoIntersecting => self.three_parallel(target),
            _ => self.spherical(target),
        }
    }

    /// `E_i x` for joint `i` at angle `q`.
    #[inline]
    fn apply(&self, i: usize, q: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let p = &self.chain.p[i];
        rot(&self.chain.h[i], q) * (x - p) + p
    }

    fn spherical(&self, (rt, pt): &Pose) -> Candidates {
        let c = &self.chain;
        let (h, p) = (&c.h, &c.p);
        let rtt = rt * c.r_tool.transpose();
        let w0 = self.centre;
        let wt = pt + rtt * (w0 - c.p_tool);
        let mut out = Candidates::default();
        let mut cont = false;
        // Position: (q1, q2, q3) triples.
        let mut arm: [[f64; 3]; 4] = [[0.0; 3]; 4];
        let mut n_arm = 0;
        match self.family {
            Family::SphericalTwoIntersecting => {
                let o = self.shoulder;
                let d = (wt - o).norm();
                let (q3s, n3) = sp_two(sp3(&(w0 - p[2]), &(o - p[2]), &h[2], d), &mut cont);
                for &q3 in &q3s[..n3] {
                    let v = self.apply(2, q3, &w0) - o;
                    let (pairs, n) = sp2_or_rep(&(wt - o), &v, &h[0], &h[1], &mut cont);
                    for &(t1, q2) in &pairs[..n] {
                        arm[n_arm] = [-t1, q2, q3];
                        n_arm += 1;
                    }
                }
            }
            _ => {
                let d = h[1].dot(&(w0 - p[0]));
                let (t1s, n1) = sp_two(sp4(&h[1], &(wt - p[0]), &h[0], d), &mut cont);
                for &t1 in &t1s[..n1] {
                    let q1 = -t1;
                    let w = self.apply(0, -q1, &wt);
                    let dist = (w - p[1]).norm();
                    let (q3s, n3) =
                        sp_two(sp3(&(w0 - p[2]), &(p[1] - p[2]), &h[2], dist), &mut cont);
                    for &q3 in &q3s[..n3] {
                        let v = self.apply(2, q3, &w0) - p[1];
                        let q2 = sp1_or_zero(&v, &(w - p[1]), &h[1], &mut cont);
                        arm[n_arm] = [q1, q2, q3];
                        n_arm += 1;
                    }
                }
            }
        }
        for a in &arm[..n_arm] {
            let r03 = rot(&h[0], a[0]) * rot(&h[1], a[1]) * rot(&h[2], a[2]);
            let rw = r03.transpose() * rtt;
            let (pairs, n) = sp2_or_rep(&(rw * h[5]), &h[5], &h[3], &h[4], &mut cont);
            for &(t4, q5) in &pairs[..n] {
                let q4 = -t4;
                let r45 = rot(&h[3], q4) * rot(&h[4], q5);
                let x = h[4] - h[5] * h[5].dot(&h[4]);
                let q6 = sp1_or_zero(&x, &(r45.transpose() * rw * x), &h[5], &mut cont);
                out.q.push([a[0], a[1], a[2], q4, q5, q6]);
            }
        }
        out.continuum = cont;
        out
    }

    fn three_parallel(&self, (rt, pt): &Pose) -> Candidates {
        let c = &self.chain;
        let (h, p) = (&c.h, &c.p);
        let rtt: Matrix3<f64> = rt * c.r_tool.transpose();
        let o0 = self.centre;
        let ot = pt + rtt * (o0 - c.p_tool);
        let mut out = Candidates::default();
        let mut cont = false;
        let d1 = h[1].dot(&(o0 - p[0]));
        let (t1s, n1) = sp_two(sp4(&h[1], &(ot - p[0]), &h[0], d1), &mut cont);
        for &t1 in &t1s[..n1] {
            let q1 = -t1;
            let r1 = rot(&h[0], q1);
            let m = r1.transpose() * rtt; // = rot(h2, θ) R5 R6
            let d5 = h[1].dot(&(m * h[5]));
            let (q5s, n5) = sp_two(sp4(&h[1], &h[5], &h[4], d5), &mut cont);
            for &q5 in &q5s[..n5] {
                let r5 = rot(&h[4], q5);
                // rot(h6, −q6) (R5ᵀ h2) = mᵀ h2
                let t6 = sp1_or_zero(
                    &(r5.transpose() * h[1]),
                    &(m.transpose() * h[1]),
                    &h[5],
                    &mut cont,
                );
                let q6 = -t6;
                let r234 = m * rot(&h[5], q6).transpose() * r5.transpose();
                let w = self.apply(0, -q1, &ot);
                let u = w - p[1] - r234 * (o0 - p[3]);
                let a = p[3] - p[2];
                let b = p[2] - p[1];
                let (q3s, n3) = sp_two(sp3(&a, &(-b), &h[2], u.norm()), &mut cont);
                for &q3 in &q3s[..n3] {
                    let v = b + rot(&h[2], q3) * a;
                    let q2 = sp1_or_zero(&v, &u, &h[1], &mut cont);
                    let r23 = rot(&h[1], q2) * rot(&h[2], q3);
                    let x = self.perp2;
                    let q4 = sp1_or_zero(&x, &(r23.transpose() * r234 * x), &h[3], &mut cont);
                    out.q.push([q1, q2, q3, q4, q5, q6]);
                }
            }
        }
        out.continuum = cont;
        out
    }
}
