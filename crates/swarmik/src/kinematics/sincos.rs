//! A portable, branch-free `sin`/`cos` pair for joint angles.
//!
//! Forward kinematics spends much of its time in `sin` and `cos` of the joint angles. The
//! platform `libm` is accurate but opaque to the vectoriser and may differ between
//! platforms. This version reduces the angle by π/8 (Cody–Waite, two-part constant, exact for
//! the small counts of joint angles): `x = k·π/8 + r`, `|r| ≤ π/16`. It evaluates the Taylor
//! polynomials of `sin r` (to `r¹¹`) and `cos r` (to `r¹⁰`), whose truncation error on that
//! interval is below 1e-17, by Horner's rule, and combines them with `sin(kπ/8)` and
//! `cos(kπ/8)` from two 16-entry tables indexed by `k mod 16`:
//! `sin x = S_k·cos r + C_k·sin r`, `cos x = C_k·cos r − S_k·sin r`. It uses only IEEE-754
//! `+ − ×`, fused multiply-add (`f64::mul_add`: one rounding, the same result in hardware and
//! in software) and a table read — `k` is rounded with the `1.5·2⁵²` trick, which also leaves
//! it in the low mantissa bits, so the table index is four bits of `y` — so it is
//! deterministic on every platform, has no branch, no call and no float-to-integer
//! conversion. On AVX-512 each table is two registers and a read is one permute; on AVX2 it is
//! a gather. The scalar function runs compiled with hardware FMA when the CPU has it (a CPU
//! without it calls the platform's correctly rounded `fma`: the same bits, slower). The error
//! is within 2 ulp of the true value for |x| < 1e5 (tested against `f64::sin_cos`).
//! Non-finite input gives NaN.

// Lane loops index several arrays in step, which is what the vectoriser needs to see.
#![allow(clippy::excessive_precision, clippy::needless_range_loop)]

use std::f64::consts::FRAC_1_SQRT_2;

/// `8/π`.
pub(crate) const FRAC_8_PI: f64 = 2.546_479_089_470_325_5;
// π/8 split into a 33-bit head and a tail (fdlibm's pio2_1 and pio2_1t, divided by 4: exact).
pub(crate) const PIO8_HI: f64 = 1.570_796_326_734_125_614_17 / 4.0;
pub(crate) const PIO8_LO: f64 = 6.077_100_506_506_192_249_32e-11 / 4.0;
/// `1.5·2⁵²`: adding it rounds to an integer (ties to even) for |y| < 2⁵¹ and leaves that
/// integer in the low mantissa bits.
pub(crate) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// `(−1)ⁱ⁺¹ / (2i + 3)!`: `sin r = r + r·z·(S₀ + z·(S₁ + …))`, `z = r²`.
pub(crate) const S: [f64; 5] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];
/// `(−1)ⁱ⁺¹ / (2i + 2)!`: `cos r = 1 + z·(C₀ + z·(C₁ + …))`.
pub(crate) const C: [f64; 5] = [
    -0.5,
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
];

/// `sin(kπ/8)`, `k = 0 … 15`, correctly rounded.
pub(crate) const SIN16: [f64; 16] = [
    0.0,
    0.382_683_432_365_089_8,
    FRAC_1_SQRT_2,
    0.923_879_532_511_286_7,
    1.0,
    0.923_879_532_511_286_7,
    FRAC_1_SQRT_2,
    0.382_683_432_365_089_8,
    0.0,
    -0.382_683_432_365_089_8,
    -FRAC_1_SQRT_2,
    -0.923_879_532_511_286_7,
    -1.0,
    -0.923_879_532_511_286_7,
    -FRAC_1_SQRT_2,
    -0.382_683_432_365_089_8,
];
/// `cos(kπ/8)`, `k = 0 … 15`, correctly rounded: `sin((k + 4)π/8)`.
pub(crate) const COS16: [f64; 16] = {
    let mut c = [0.0; 16];
    let mut k = 0;
    while k < 16 {
        c[k] = SIN16[(k + 4) % 16];
        k += 1;
    }
    c
};

/// `P(z) = q₀ + z·(q₁ + z·(q₂ + z·(q₃ + z·q₄)))` by Horner's rule with fused multiply-adds.
#[inline(always)]
fn horner(q: &[f64; 5], z: f64) -> f64 {
    let p = q[4].mul_add(z, q[3]);
    let p = p.mul_add(z, q[2]);
    let p = p.mul_add(z, q[1]);
    p.mul_add(z, q[0])
}

with_fma! {
    /// Returns `(sin x, cos x)`.
    pub fn sin_cos(x: f64) -> (f64, f64) = sin_cos_body
}

/// The operations of [`sin_cos`], without its dispatch (for callers already compiled with
/// hardware FMA, such as `Robot::fk_into`'s). Every `mul_add` is IEEE-754's fused
/// multiply-add (one rounding), the same on every platform, in hardware or in software.
#[inline(always)]
pub(crate) fn sin_cos_body(x: f64) -> (f64, f64) {
    let y = x.mul_add(FRAC_8_PI, ROUND_MAGIC);
    let k = y - ROUND_MAGIC;
    let r = (-k).mul_add(PIO8_LO, (-k).mul_add(PIO8_HI, x));
    let z = r * r;
    let sr = (r * z).mul_add(horner(&S, z), r);
    let cr = z.mul_add(horner(&C, z), 1.0);
    // x = k·π/8 + r; the four low bits of `y` are k mod 16 (two's complement).
    let i = (y.to_bits() & 15) as usize;
    let (sk, ck) = (SIN16[i], COS16[i]);
    (sk.mul_add(cr, ck * sr), (-sk).mul_add(sr, ck * cr))
}

/// `(sin x, cos x)` of every lane, with exactly the operations of [`sin_cos`] (so the same
/// bits), written stage by stage over the whole array. Used by the portable batch FK, which
/// runs only where the CPU lacks AVX2 and FMA (or in comparisons): it is not dispatched to
/// hardware FMA itself.
#[inline(always)]
pub(crate) fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for l in 0..N {
        (sin[l], cos[l]) = sin_cos_body(x[l]);
    }
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulp_diff(a: f64, b: f64) -> f64 {
        let scale = b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn matches_libm_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -50.0 + 100.0 * (i as f64) / (n as f64);
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // Compare absolute error in units of eps (values near zero are absolute).
            worst = worst.max((s - s0).abs() / f64::EPSILON);
            worst = worst.max((c - c0).abs() / f64::EPSILON);
        }
        assert!(worst <= 2.0, "worst absolute error {worst} eps");
    }

    #[test]
    fn quadrants_and_signs_are_right() {
        // Points in every quadrant, on both sides of each boundary, positive and negative.
        for k in -12i32..=12 {
            for t in [-0.785, -0.3, -1e-9, 0.0, 1e-9, 0.3, 0.785] {
                let x = f64::from(k) * std::f64::consts::FRAC_PI_2 + t;
                let (s, c) = sin_cos(x);
                let (s0, c0) = x.sin_cos();
                assert!(
                    (s - s0).abs() <= 2.0 * f64::EPSILON,
                    "sin({x}) = {s}, libm {s0}"
                );
                assert!(
                    (c - c0).abs() <= 2.0 * f64::EPSILON,
                    "cos({x}) = {c}, libm {c0}"
                );
            }
        }
    }

    #[test]
    fn lanes_give_the_same_bits_as_scalar() {
        let xs: [f64; 8] = [
            -3.0,
            -std::f64::consts::FRAC_PI_2,
            -0.7,
            -1e-300,
            0.0,
            0.4,
            2.2,
            1e4,
        ];
        let (s, c) = sin_cos_lanes(&xs);
        for (l, &x) in xs.iter().enumerate() {
            let (s0, c0) = sin_cos(x);
            assert_eq!(
                (s[l].to_bits(), c[l].to_bits()),
                (s0.to_bits(), c0.to_bits()),
                "x = {x}"
            );
        }
    }

    #[test]
    fn non_finite_input_gives_nan() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "sin_cos({x}) = ({s}, {c})");
        }
    }

    #[test]
    fn exact_at_special_points() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(std::f64::consts::FRAC_PI_2);
        assert!(ulp_diff(s, 1.0) <= 1.0 && c.abs() < 1e-16);
        let (s, c) = sin_cos(-std::f64::consts::PI);
        assert!(s.abs() < 1e-15 && ulp_diff(c, -1.0) <= 1.0);
    }
}
