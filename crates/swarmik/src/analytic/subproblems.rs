//! The Paden–Kahan subproblems (Paden 1985; Murray, Li and Sastry 1994, §3.2; in the form
//! of Elias and Wen 2022, "IK-Geo", §III), each returning every solution.
//!
//! `rot(k, θ)` is the rotation by θ about the unit axis `k` (Rodrigues' formula). Every
//! subproblem has a least-squares form: when the data admit no exact solution (a target just out
//! of reach, or a model whose axes are parallel only to within the detection tolerance), the
//! solver returns the angle that minimises the residual and marks it `exact = false`; its
//! callers polish every candidate on the true model and keep only those that verify.

use nalgebra::{Matrix3, Vector3};

/// One angle returned by a subproblem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Angle {
    /// The angle (rad), in `(-π, π]`.
    pub theta: f64,
    /// Whether the equation holds exactly (to rounding), not only in the least-squares sense.
    pub exact: bool,
}

/// Relative slack within which a cosine slightly outside `[-1, 1]` (or a negative square) is
/// taken as the boundary value: the nearest (least-squares) solution, marked inexact. Beyond
/// it the subproblem reports no solution.
pub const NEAR_BOUNDARY: f64 = 1e-6;

/// Below this, a projected length counts as zero (relative to the data's scale): the angle is
/// then undetermined (a continuum of solutions).
pub const DEGENERATE: f64 = 1e-12;

/// `rot(k, θ)` for a unit axis `k`: `I + sin θ [k]× + (1 − cos θ) [k]×²`.
#[inline]
pub fn rot(k: &Vector3<f64>, theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    let v = 1.0 - c;
    let (x, y, z) = (k[0], k[1], k[2]);
    Matrix3::new(
        c + x * x * v,
        x * y * v - z * s,
        x * z * v + y * s,
        y * x * v + z * s,
        c + y * y * v,
        y * z * v - x * s,
        z * x * v - y * s,
        z * y * v + x * s,
        c + z * z * v,
    )
}

/// Subproblem 1: θ with `rot(k, θ) p = q`.
///
/// The least-squares solution (it is exact when `k·p = k·q` and the components of `p` and `q`
/// orthogonal to `k` have equal lengths). `None` when the component of `p` or `q` orthogonal to
/// `k` vanishes: every θ then gives the same residual (a continuum).
#[inline]
pub fn sp1(p: &Vector3<f64>, q: &Vector3<f64>, k: &Vector3<f64>) -> Option<Angle> {
    let pp = p - k * k.dot(p);
    let qp = q - k * k.dot(q);
    let scale = p.norm().max(q.norm()).max(f64::MIN_POSITIVE);
    if pp.norm() <= DEGENERATE * scale || qp.norm() <= DEGENERATE * scale {
        return None;
    }
    let theta = k.dot(&pp.cross(&qp)).atan2(pp.dot(&qp));
    let exact = ((pp.norm() - qp.norm()).abs() <= 1e-9 * scale)
        && ((k.dot(p) - k.dot(q)).abs() <= 1e-9 * scale);
    Some(Angle { theta, exact })
}

/// Solves `a cos θ + b sin θ = c`: up to two angles (one at a tangency). A ratio
/// `|c| / √(a² + b²)` up to `1 + NEAR_BOUNDARY` is taken as 1 (inexact); `None` beyond it or
/// when `a = b = 0` (then θ is free if `c = 0`, impossible otherwise).
#[inline]
fn cos_sin_eq(a: f64, b: f64, c: f64, scale: f64) -> Option<[Option<Angle>; 2]> {
    let r = a.hypot(b);
    if r <= DEGENERATE * scale {
        return None;
    }
    let phi = b.atan2(a);
    let ratio = c / r;
    if ratio.abs() > 1.0 + NEAR_BOUNDARY {
        return Some([None, None]);
    }
    if ratio.abs() >= 1.0 {
        let t = if ratio > 0.0 {
            phi
        } else {
            phi + std::f64::consts::PI
        };
        return Some([
            Some(Angle {
                theta: wrap(t),
                exact: ratio.abs() == 1.0,
            }),
            None,
        ]);
    }
    let d = ratio.acos();
    Some([
        Some(Angle {
            theta: wrap(phi + d),
            exact: true,
        }),
        Some(Angle {
            theta: wrap(phi - d),
            exact: true,
        }),
    ])
}

/// The outcome of a subproblem with up to two solutions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Two {
    /// Zero, one or two solutions.
    Finite([Option<Angle>; 2]),
    /// Every θ is a solution (or none is): the angle is undetermined by this equation.
    Continuum,
}

impl Two {
    /// The solutions found (none for a continuum).
    pub fn iter(&self) -> impl Iterator<Item = Angle> + '_ {
        let arr: &[Option<Angle>] = match self {
            Two::Finite(a) => a,
            Two::Continuum => &[],
        };
        arr.iter().flatten().copied()
    }
}

/// Subproblem 4: θ with `hᵀ rot(k, θ) p = d` (up to two solutions).
///
/// `hᵀ rot(k,θ) p = (h·k)(k·p) + cos θ · h·(p − (k·p)k) + sin θ · h·(k × p)`.
#[inline]
pub fn sp4(h: &Vector3<f64>, p: &Vector3<f64>, k: &Vector3<f64>, d: f64) -> Two {
    let kp = k.dot(p);
    let a = h.dot(&(p - k * kp));
    let b = h.dot(&k.cross(p));
    let c = d - h.dot(k) * kp;
    let scale = p.norm().max(d.abs()).max(f64::MIN_POSITIVE);
    match cos_sin_eq(a, b, c, scale) {
        Some(s) => Two::Finite(s),
        None => Two::Continuum,
    }
}

/// Subproblem 3: θ with `‖rot(k, θ) p₁ − p₂‖ = d` (up to two solutions).
///
/// Expands to `‖p₁‖² + ‖p₂‖² − 2 p₂ᵀ rot(k,θ) p₁ = d²`, i.e. subproblem 4 with `h = p₂`.
#[inline]
pub fn sp3(p1: &Vector3<f64>, p2: &Vector3<f64>, k: &Vector3<f64>, d: f64) -> Two {
    let rhs = 0.5 * (p1.norm_squared() + p2.norm_squared() - d * d);
    let kp = k.dot(p1);
    let a = p2.dot(&(p1 - k * kp));
    let b = p2.dot(&k.cross(p1));
    let c = rhs - p2.dot(k) * kp;
    let scale = (p1.norm() * p2.norm()).max(d * d).max(f64::MIN_POSITIVE);
    match cos_sin_eq(a, b, c, scale) {
        Some(s) => Two::Finite(s),
        None => Two::Continuum,
    }
}

/// One solution `(θ₁, θ₂)` of subproblem 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnglePair {
    /// θ₁ (rad).
    pub theta1: f64,
    /// θ₂ (rad).
    pub theta2: f64,
    /// Whether the equation holds exactly.
    pub exact: bool,
}

/// The outcome of subproblem 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pair {
    /// Zero, one or two solutions.
    Finite([Option<AnglePair>; 2]),
    /// A one-parameter family (parallel axes, or a vector on an axis).
    Continuum,
}

impl Pair {
    /// The solutions found (none for a continuum).
    pub fn iter(&self) -> impl Iterator<Item = AnglePair> + '_ {
        let arr: &[Option<AnglePair>] = match self {
            Pair::Finite(a) => a,
            Pair::Continuum => &[],
        };
        arr.iter().flatten().copied()
    }
}

/// Subproblem 2: `(θ₁, θ₂)` with `rot(k₁, θ₁) p₁ = rot(k₂, θ₂) p₂` (up to two solutions).
///
/// The common vector `c` lies on both circles: `k₁·c = k₁·p₁`, `k₂·c = k₂·p₂`, `‖c‖ = ‖p‖`
/// (the mean of `‖p₁‖` and `‖p₂‖` in the least-squares form). Writing
/// `c = α k₁ + β k₂ + γ (k₁ × k₂)` gives α, β from a 2×2 linear system and `γ = ±√(…)`;
/// θ₁ and θ₂ follow from subproblem 1.
pub fn sp2(p1: &Vector3<f64>, p2: &Vector3<f64>, k1: &Vector3<f64>, k2: &Vector3<f64>) -> Pair {
    let k12 = k1.dot(k2);
    let x = k1.cross(k2);
    let x2 = x.norm_squared();
    let scale = p1.norm().max(p2.norm()).max(f64::MIN_POSITIVE);
    if x2 <= DEGENERATE {
        return Pair::Continuum;
    }
    let (a1, a2) = (k1.dot(p1), k2.dot(p2));
    // [1 k12; k12 1] [α; β] = [a1; a2]
    let alpha = (a1 - k12 * a2) / x2;
    let beta = (a2 - k12 * a1) / x2;
    let r = 0.5 * (p1.norm() + p2.norm());
    let g2 = (r * r - alpha * alpha - beta * beta - 2.0 * alpha * beta * k12) / x2;
    let exact_norms = (p1.norm() - p2.norm()).abs() <= 1e-9 * scale;
    let base = k1 * alpha + k2 * beta;
    let mk = |c: Vector3<f64>, exact: bool| -> Option<AnglePair> {
        let t1 = sp1(p1, &c, k1)?;
        let t2 = sp1(p2, &c, k2)?;
        Some(AnglePair {
            theta1: t1.theta,
            theta2: t2.theta,
            exact: exact && exact_norms,
        })
    };
    if g2 < -NEAR_BOUNDARY * scale * scale / x2 {
        return Pair::Finite([None, None]);
    }
    if g2 <= 0.0 {
        let c = base;
        if c.norm() <= DEGENERATE * scale {
            return Pair::Continuum;
        }
        return Pair::Finite([mk(c, g2 == 0.0), None]);
    }
    let g = g2.sqrt();
    let s1 = mk(base + x * g, true);
    let s2 = mk(base - x * g, true);
    if s1.is_none() && s2.is_none() {
        return Pair::Continuum;
    }
    Pair::Finite([s1, s2])
}

/// An angle wrapped into `(-π, π]`.
#[inline]
pub fn wrap(t: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Most angles are already in range (`t % TAU` would return them unchanged).
    if t > -PI && t <= PI {
        return t;
    }
    let mut r = t % TAU;
    if r > PI {
        r -= TAU;
    } else if r <= -PI {
        r += TAU;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn unit(v: [f64; 3]) -> Option<Vector3<f64>> {
        let v = Vector3::from(v);
        let n = v.norm();
        (n > 0.2).then(|| v / n)
    }

    fn vec3() -> impl Strategy<Value = [f64; 3]> {
        [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64]
    }

    #[test]
    fn rot_is_rodrigues() {
        let k = Vector3::new(0.0, 0.0, 1.0);
        let r = rot(&k, std::f64::consts::FRAC_PI_2);
        let v = r * Vector3::new(1.0, 0.0, 0.0);
        assert!((v - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        let k = Vector3::new(1.0, 2.0, 3.0).normalize();
        let r = rot(&k, 0.7);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-15);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!((r * k - k).norm() < 1e-15);
    }

    #[test]
    fn wrap_range() {
        use std::f64::consts::PI;
        assert_eq!(wrap(PI), PI);
        assert!((wrap(-PI) - PI).abs() < 1e-15);
        assert!((wrap(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn sp1_degenerate_is_continuum() {
        let k = Vector3::new(0.0, 0.0, 1.0);
        assert!(sp1(
            &Vector3::new(0.0, 0.0, 2.0),
            &Vector3::new(0.0, 0.0, 2.0),
            &k
        )
        .is_none());
    }

    #[test]
    fn sp1_inexact_is_flagged() {
        let k = Vector3::new(0.0, 0.0, 1.0);
        let a = sp1(
            &Vector3::new(1.0, 0.0, 0.0),
            &Vector3::new(0.0, 2.0, 0.0),
            &k,
        );
        let a = a.unwrap();
        assert!(!a.exact);
        assert!((a.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn sp3_out_of_reach_has_none_and_tangent_has_one() {
        let k = Vector3::new(0.0, 0.0, 1.0);
        let p1 = Vector3::new(1.0, 0.0, 0.0);
        let p2 = Vector3::new(3.0, 0.0, 0.0);
        // distances range over [2, 4]
        assert_eq!(sp3(&p1, &p2, &k, 5.0).iter().count(), 0);
        assert_eq!(sp3(&p1, &p2, &k, 1.0).iter().count(), 0);
        let t: Vec<_> = sp3(&p1, &p2, &k, 4.0).iter().collect();
        assert_eq!(t.len(), 1);
        assert!((t[0].theta.abs() - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(sp3(&p1, &p2, &k, 3.0).iter().count(), 2);
    }

    #[test]
    fn sp2_parallel_axes_is_continuum() {
        let k = Vector3::new(0.0, 0.0, 1.0);
        let p = Vector3::new(1.0, 0.0, 0.0);
        assert_eq!(sp2(&p, &p, &k, &k), Pair::Continuum);
    }

    #[test]
    fn sp4_free_angle_is_continuum() {
        // h ⟂ the circle's plane and p on the axis: hᵀ rot p does not depend on θ.
        let k = Vector3::new(0.0, 0.0, 1.0);
        assert_eq!(
            sp4(&k, &Vector3::new(0.0, 0.0, 1.0), &k, 1.0),
            Two::Continuum
        );
    }

    proptest! {
        #[test]
        fn sp1_recovers_angle(k in vec3(), p in vec3(), t in -3.1..3.1f64) {
            let Some(k) = unit(k) else { return Ok(()) };
            let p = Vector3::from(p);
            prop_assume!((p - k * k.dot(&p)).norm() > 1e-3);
            let q = rot(&k, t) * p;
            let a = sp1(&p, &q, &k).unwrap();
            prop_assert!(a.exact);
            prop_assert!((rot(&k, a.theta) * p - q).norm() < 1e-12);
            prop_assert!((wrap(a.theta - t)).abs() < 1e-9);
        }

        #[test]
        fn sp2_solutions_hold_and_include_truth(
            k1 in vec3(), k2 in vec3(), p2 in vec3(), t1 in -3.1..3.1f64, t2 in -3.1..3.1f64
        ) {
            let (Some(k1), Some(k2)) = (unit(k1), unit(k2)) else { return Ok(()) };
            prop_assume!(k1.cross(&k2).norm() > 0.05);
            let p2 = Vector3::from(p2);
            prop_assume!(p2.norm() > 0.1);
            // p1 chosen so that (t1, t2) solves it.
            let c = rot(&k2, t2) * p2;
            let p1 = rot(&k1, -t1) * c;
            prop_assume!((p1 - k1 * k1.dot(&p1)).norm() > 1e-3);
            prop_assume!((p2 - k2 * k2.dot(&p2)).norm() > 1e-3);
            let sols: Vec<_> = sp2(&p1, &p2, &k1, &k2).iter().collect();
            prop_assert!(!sols.is_empty());
            for s in &sols {
                let r = (rot(&k1, s.theta1) * p1 - rot(&k2, s.theta2) * p2).norm();
                prop_assert!(r < 1e-9, "residual {}", r);
            }
            prop_assert!(sols.iter().any(|s| wrap(s.theta1 - t1).abs() < 1e-6
                && wrap(s.theta2 - t2).abs() < 1e-6));
        }

        #[test]
        fn sp3_solutions_hold_and_include_truth(
            k in vec3(), p1 in vec3(), p2 in vec3(), t in -3.1..3.1f64
        ) {
            let Some(k) = unit(k) else { return Ok(()) };
            let (p1, p2) = (Vector3::from(p1), Vector3::from(p2));
            prop_assume!((p1 - k * k.dot(&p1)).norm() > 1e-2);
            prop_assume!((p2 - k * k.dot(&p2)).norm() > 1e-2);
            let d = (rot(&k, t) * p1 - p2).norm();
            let sols: Vec<_> = sp3(&p1, &p2, &k, d).iter().collect();
            prop_assert!(!sols.is_empty());
            for s in &sols {
                let r = ((rot(&k, s.theta) * p1 - p2).norm() - d).abs();
                prop_assert!(r < 1e-7, "residual {}", r);
            }
            prop_assert!(sols.iter().any(|s| wrap(s.theta - t).abs() < 1e-5));
        }

        #[test]
        fn sp4_solutions_hold_and_include_truth(
            h in vec3(), k in vec3(), p in vec3(), t in -3.1..3.1f64
        ) {
            let (Some(h), Some(k)) = (unit(h), unit(k)) else { return Ok(()) };
            let p = Vector3::from(p);
            prop_assume!((p - k * k.dot(&p)).norm() > 1e-2);
            prop_assume!(h.cross(&k).norm() > 1e-2);
            let d = h.dot(&(rot(&k, t) * p));
            let sols: Vec<_> = sp4(&h, &p, &k, d).iter().collect();
            prop_assert!(!sols.is_empty());
            for s in &sols {
                let r = (h.dot(&(rot(&k, s.theta) * p)) - d).abs();
                prop_assert!(r < 1e-7, "residual {}", r);
            }
            prop_assert!(sols.iter().any(|s| wrap(s.theta - t).abs() < 1e-4));
        }
    }
}
