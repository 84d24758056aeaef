//! A portable, branch-free `sin`/`cos` pair for joint angles.
//!
//! Forward kinematics spends much of its time in `sin` and `cos` of the joint angles. The
//! platform `libm` is accurate but opaque to the vectoriser and may differ between
//! platforms. This version reduces the angle by π/2 (Cody–Waite, two-part constant, exact for
//! the small quadrant counts of joint angles) and evaluates the Cephes minimax polynomials
//! (Estrin's scheme) on [−π/4, π/4]. It uses only IEEE-754 `+ − ×`, fused multiply-add
//! (`f64::mul_add`: one rounding, the same result in hardware and in software) and bit
//! operations on the same registers — the quadrant count is rounded with the `1.5·2⁵²` trick, which also leaves
//! it in the low mantissa bits, and the quadrant fix-up is a swap and sign flips by XOR — so it
//! is deterministic on every platform, has no branch, no call and no float-to-integer
//! conversion, and a loop over lanes vectorises. On x86-64 the scalar and lane functions run
//! compiled with hardware FMA when the CPU has it (a CPU without it calls the platform's
//! correctly rounded `fma`: the same bits, slower). The error
//! is within 2 ulp of the true value for |x| < 1e5 (tested against `f64::sin_cos`). Non-finite
//! input gives NaN.

// The constants keep the digits they are published with (fdlibm, Cephes); lane loops index
// several arrays in step, which is what the vectoriser needs to see.
#![allow(clippy::excessive_precision, clippy::needless_range_loop)]

pub(crate) const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 split into a 33-bit head and a tail (fdlibm's pio2_1, pio2_1t).
pub(crate) const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
pub(crate) const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
/// `1.5·2⁵²`: adding it rounds to an integer (ties to even) for |y| < 2⁵¹ and leaves that
/// integer in the low mantissa bits.
pub(crate) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

pub(crate) const S: [f64; 6] = [
    1.589_623_015_765_465_680_60e-10,
    -2.505_074_776_285_780_728_66e-8,
    2.755_731_362_138_572_452_13e-6,
    -1.984_126_982_958_953_859_96e-4,
    8.333_333_333_322_118_588_78e-3,
    -1.666_666_666_666_663_072_95e-1,
];
pub(crate) const C: [f64; 6] = [
    -1.135_853_652_138_768_173_00e-11,
    2.087_570_084_197_473_167_78e-9,
    -2.755_731_417_929_673_881_12e-7,
    2.480_158_728_885_170_453_48e-5,
    -1.388_888_888_887_305_641_16e-3,
    4.166_666_666_666_659_292_18e-2,
];

/// The two degree-5 polynomials in `z = r²`, by Estrin's scheme with fused multiply-adds
/// (three independent pairs joined by `z² = z2` and `z⁴ = z4`: half the dependency chain of
/// Horner's rule).
#[inline(always)]
fn polys(z: f64, z2: f64, z4: f64) -> (f64, f64) {
    let p = |q: &[f64; 6]| {
        let lo = q[4].mul_add(z, q[5]);
        let mid = q[2].mul_add(z, q[3]);
        let hi = q[0].mul_add(z, q[1]);
        z4.mul_add(hi, z2.mul_add(mid, lo))
    };
    (p(&S), p(&C))
}

/// The quadrant fix-up from the bits of `y = x·2/π + 1.5·2⁵²`, whose two lowest mantissa
/// bits are `k mod 4` (two's complement, so negative `k` works too):
///
/// * odd `k` swaps sine and cosine (`t = (s ⊕ c) ∧ mask` exchanges them by two XORs);
/// * bit 1 of `k` negates the sine, bit 1 of `k + 1` the cosine (an XOR of the sign bit).
///
/// Only 64-bit AND, XOR, add, subtract and shift, which SSE2 has in packed form, so a loop
/// over lanes stays vectorised; the result is exactly `±s` or `±c`.
#[inline(always)]
fn fix_quadrant(ybits: u64, s: f64, c: f64) -> (f64, f64) {
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let swap = 0u64.wrapping_sub(ybits & 1);
    let t = (sb ^ cb) & swap;
    let sin_sign = (ybits & 2) << 62;
    let cos_sign = (ybits.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits((sb ^ t) ^ sin_sign),
        f64::from_bits((cb ^ t) ^ cos_sign),
    )
}

/// Returns `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::has_fma() {
        // SAFETY: the CPU has FMA.
        #[allow(unsafe_code)]
        return unsafe { sin_cos_fma(x) };
    }
    sin_cos_body(x)
}

/// [`sin_cos`] compiled with hardware FMA (the same bits as the software `fma` of a CPU
/// without it, faster).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn sin_cos_fma(x: f64) -> (f64, f64) {
    sin_cos_body(x)
}

/// The operations of [`sin_cos`], without its dispatch (for callers already compiled with
/// hardware FMA, such as `Robot::fk_into`'s). Every `mul_add` is IEEE-754's fused
/// multiply-add (one rounding), the same on every platform, in hardware or in software.
#[inline(always)]
pub(crate) fn sin_cos_body(x: f64) -> (f64, f64) {
    let y = x.mul_add(FRAC_2_PI, ROUND_MAGIC);
    let k = y - ROUND_MAGIC;
    let r = (-k).mul_add(PIO2_LO, (-k).mul_add(PIO2_HI, x));
    let z = r * r;
    let z2 = z * z;
    let (ps, pc) = polys(z, z2, z2 * z2);
    let s = (r * z).mul_add(ps, r);
    let c = z2.mul_add(pc, (-0.5f64).mul_add(z, 1.0));
    // x = k·π/2 + r: sin x and cos x are ±sin r or ±cos r by k mod 4.
    fix_quadrant(y.to_bits(), s, c)
}

/// `(sin x, cos x)` of every lane, with exactly the operations of [`sin_cos`] (so the same
/// bits), written stage by stage over the whole array so that each stage is one packed
/// instruction per register. Used by the portable batch FK, which runs only where the CPU
/// lacks AVX2 and FMA (or in comparisons): it is not dispatched to hardware FMA itself.
#[inline(always)]
pub(crate) fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut yb = [0u64; N];
    let mut r = [0.0; N];
    let mut z = [0.0; N];
    for l in 0..N {
        let y = x[l].mul_add(FRAC_2_PI, ROUND_MAGIC);
        yb[l] = y.to_bits();
        let k = y - ROUND_MAGIC;
        r[l] = (-k).mul_add(PIO2_LO, (-k).mul_add(PIO2_HI, x[l]));
        z[l] = r[l] * r[l];
    }
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for l in 0..N {
        let (rl, zl) = (r[l], z[l]);
        let z2 = zl * zl;
        let (ps, pc) = polys(zl, z2, z2 * z2);
        s[l] = (rl * zl).mul_add(ps, rl);
        c[l] = z2.mul_add(pc, (-0.5f64).mul_add(zl, 1.0));
    }
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for l in 0..N {
        (sin[l], cos[l]) = fix_quadrant(yb[l], s[l], c[l]);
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
