//! Pose error: the quantity every solver minimises (docs/kinematics.md, pose error).
//!
//! * position error `e_p = ‖p(q) − p*‖₂` (robot length unit);
//! * orientation error `e_R = angle(R*ᵀ R(q)) ∈ [0, π]` (rad), computed as
//!   `atan2(‖vee(M − Mᵀ)‖/2, (tr M − 1)/2)` with `M = R*ᵀR`, which stays accurate near 0 and
//!   near π where a bare `acos` of the trace loses half the digits; the `atan2` is swarmik's
//!   own (`atan2.rs`), so the error has the same bits on every platform;
//! * fitness `f = Σ_ee w_p·e_p + λ·e_R` with λ in length per radian.

use crate::model::Frame;

with_fma! {
    /// Position and orientation error of one pose against a target.
    pub fn pose_errors(pose: &Frame, target: &Frame) -> (f64, f64) = pose_errors_body
}

#[inline(always)]
fn pose_errors_body(pose: &Frame, target: &Frame) -> (f64, f64) {
    let dp = [
        pose.p[0] - target.p[0],
        pose.p[1] - target.p[1],
        pose.p[2] - target.p[2],
    ];
    (norm(&dp), orientation_error_body(pose, target))
}

/// `‖v‖₂` as the fitness computes it: `√(v₂·v₂ + (v₁·v₁ + v₀·v₀))`, each product fused
/// into the sum after it.
#[inline(always)]
pub(crate) fn norm(v: &[f64; 3]) -> f64 {
    dot(v, v).sqrt()
}

/// `a · b` as the fitness computes it: `a₂b₂ + (a₁b₁ + a₀b₀)`, by two fused multiply-adds.
#[inline(always)]
pub(crate) fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[2].mul_add(b[2], a[1].mul_add(b[1], a[0] * b[0]))
}

with_fma! {
    /// Orientation error in radians, in `[0, π]`.
    pub fn orientation_error(pose: &Frame, target: &Frame) -> f64 = orientation_error_body
}

#[inline(always)]
fn orientation_error_body(pose: &Frame, target: &Frame) -> f64 {
    let t = [target.x, target.y, target.z];
    let r = [pose.x, pose.y, pose.z];
    // M_ij = t_i · r_j  (M = R*ᵀ R)
    let m = |i: usize, j: usize| dot(&t[i], &r[j]);
    let tr = m(0, 0) + m(1, 1) + m(2, 2);
    let v = [m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)];
    let sin = 0.5 * norm(&v);
    let cos = 0.5 * (tr - 1.0);
    super::atan2::atan2_body(sin, cos)
}

/// The rotation vector `ω` (axis × angle, base frame) that turns `pose`'s orientation into
/// `target`'s: `R* = exp([ω]×)·R`. Robust at every angle, including π.
pub fn rotation_error_vector(pose: &Frame, target: &Frame) -> [f64; 3] {
    // E = R* Rᵀ in the base frame.
    let t = target.rotation_matrix();
    let r = pose.rotation_matrix();
    let e = t * r.transpose();
    // Shepperd's method (inside nalgebra) stays accurate at every angle.
    let rot = nalgebra::Rotation3::from_matrix_unchecked(e);
    let v = nalgebra::UnitQuaternion::from_rotation_matrix(&rot).scaled_axis();
    [v[0], v[1], v[2]]
}
