//! A portable, branch-free `atan2` for the orientation error.
//!
//! The orientation error (`pose_error.rs`, docs/kinematics.md (pose error)) is the angle `atan2(sin, cos)` of the
//! rotation between a pose and its target, and the swarm computes it once per end-effector
//! per evaluation. The platform `libm`'s `atan2` is a call per lane, and its last bit
//! depends on the platform (glibc alone picks a different variant on CPUs with and without
//! FMA). This version uses only IEEE-754 `+ − × ÷`, fused multiply-add (one rounding, in
//! hardware or in software), comparisons and selects, so it gives the same bits on every
//! platform and inlines into the fitness's lane loop. (The compiler
//! keeps its octant choice as branches, which predict well there: nearly every orientation
//! error is in the first octant. A branch-free, vectorised lane version measured slower.)
//!
//! The octant reduction works on `a = |x|`, `b = |y|`, with one division:
//!
//! * `b ≤ tan(π/8)·a`: `u = b/a`, base angle 0;
//! * `tan(π/8)·a < b < tan(3π/8)·a`: `u = (b − a)/(b + a)`, base π/4;
//! * `b ≥ tan(3π/8)·a`: `u = −a/b`, base π/2;
//!
//! so that `|u| ≤ tan(π/8)` and `atan2(b, a) = base + atan(u)`, with `atan(u)` from fdlibm's
//! odd polynomial `u − u·(z·E(z²) + z²·O(z²))`, `z = u²` (a polynomial rather than Cephes'
//! rational approximation: no second division, whose latency held up the swarm's fitness),
//! by Horner's rule with fused multiply-adds. Negative `x` maps the angle to
//! `π − angle`, taken as base `π − base` and `atan(−u)`; each base angle carries a low-order
//! part; the sign of `y` is copied onto the result. The result is within 2 ulp of libm's
//! (`f64::atan2`, tested); the special values follow IEEE 754 / C99 (`atan2(±0, −0) = ±π`,
//! `atan2(±∞, ±∞) = ±π/4, ±3π/4`), and NaN in either argument gives NaN.

// The constants keep the digits they are published with (fdlibm).
#![allow(clippy::excessive_precision)]

/// tan(π/8) = √2 − 1 and tan(3π/8) = √2 + 1, the octant bounds.
const TAN_PI_8: f64 = 0.414_213_562_373_095_048_80;
const TAN_3PI_8: f64 = 2.414_213_562_373_095_048_80;
/// The base angles 0, π/4, π/2, 3π/4 and π, each as the nearest double plus the rest.
const PIO4_HI: f64 = std::f64::consts::FRAC_PI_4;
const PIO4_LO: f64 = 3.061_616_997_868_383e-17;
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
const PI3O4_HI: f64 = 2.356_194_490_192_345;
const PI3O4_LO: f64 = 9.184_850_993_605_148e-17;
const PI_HI: f64 = std::f64::consts::PI;
const PI_LO: f64 = 1.224_646_799_147_353_2e-16;

/// fdlibm's `atan` polynomial on `|u| < 7/16`: `atan u = u − u·(z·E(w) + w·O(w))`,
/// `z = u²`, `w = z²`, `E` from the even-indexed coefficients, `O` from the odd ones.
const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-1,
    -1.999_999_999_987_648_324_76e-1,
    1.428_571_427_250_346_637_11e-1,
    -1.111_111_040_546_235_578_80e-1,
    9.090_887_133_436_506_561_96e-2,
    -7.691_876_205_044_829_994_95e-2,
    6.661_073_137_387_531_206_69e-2,
    -5.833_570_133_790_573_486_45e-2,
    4.976_877_994_615_932_360_17e-2,
    -3.653_157_274_421_691_552_70e-2,
    1.628_582_011_536_578_236_23e-2,
];

with_fma! {
    /// `atan2(y, x)`: the angle of the point `(x, y)`, in `[−π, π]`.
    pub fn atan2(y: f64, x: f64) -> f64 = atan2_body
}

/// The operations of [`atan2`], without its dispatch (for callers already compiled with
/// hardware FMA).
#[inline(always)]
pub(crate) fn atan2_body(y: f64, x: f64) -> f64 {
    let (a, b) = (x.abs(), y.abs());
    let low = b <= TAN_PI_8 * a;
    let high = b >= TAN_3PI_8 * a;
    // Both infinite: the middle octant with u = 0 gives π/4 exactly.
    let both_inf = a == f64::INFINITY && b == f64::INFINITY;
    let (num, den) = if low {
        (b, a)
    } else if high {
        (-a, b)
    } else {
        (b - a, b + a)
    };
    // 0/0 (both zero) and ∞/∞ become 0; any other quotient is finite or NaN from NaN input.
    let u = if den == 0.0 || both_inf {
        0.0
    } else {
        num / den
    };
    // For negative x the angle is π − (base + atan u) = (π − base) + atan(−u): the bases
    // become π, 3π/4 and π/2, and u changes sign (exactly: the approximation is odd).
    let neg = x.is_sign_negative();
    let (base_hi, base_lo) = match (low && !both_inf, high && !both_inf, neg) {
        (true, _, false) => (0.0, 0.0),
        (true, _, true) => (PI_HI, PI_LO),
        (false, true, _) => (PIO2_HI, PIO2_LO),
        (false, false, false) => (PIO4_HI, PIO4_LO),
        (false, false, true) => (PI3O4_HI, PI3O4_LO),
    };
    let u = if neg { -u } else { u };
    let z = u * u;
    let w = z * z;
    let h = |acc: f64, c: f64| acc.mul_add(w, c);
    let even = h(h(h(h(h(AT[10], AT[8]), AT[6]), AT[4]), AT[2]), AT[0]);
    let odd = h(h(h(h(AT[9], AT[7]), AT[5]), AT[3]), AT[1]);
    let s = w.mul_add(odd, z * even);
    // atan u = u − u·s, the correction added to the base's low part first.
    let t = base_hi + (u + (-u).mul_add(s, base_lo));
    let t = if x.is_nan() || y.is_nan() {
        f64::NAN
    } else {
        t
    };
    t.copysign(y)
}

/// The body of the lane versions of [`atan2`], for the vector type `V` and the operations
/// of `crate::simd::x4` or `x8` in scope, compiled for `$feature`: the same IEEE-754
/// operations as the scalar function in the same order, with its octant choices made by
/// selects (the divisions and the polynomial run in every lane), so each lane has the
/// scalar function's bits; a unit test checks that.
#[cfg(target_arch = "x86_64")]
macro_rules! lane_atan2 {
    ($feature:literal) => {
        /// `atan2(y, x)` of each lane. Only callable where the CPU has the features.
        #[inline]
        #[target_feature(enable = $feature)]
        pub(crate) fn atan2(y: V, x: V) -> V {
            let (a, b) = (abs(x), abs(y));
            let low = le(b, mul(splat(TAN_PI_8), a));
            let high = ge(b, mul(splat(TAN_3PI_8), a));
            let inf = splat(f64::INFINITY);
            let both_inf = and(eq(a, inf), eq(b, inf));
            let num = select(low, b, select(high, neg(a), sub(b, a)));
            let den = select(low, a, select(high, b, add(b, a)));
            let zero = splat(0.0);
            let no_quotient = or(eq(den, zero), both_inf);
            let u = select(no_quotient, zero, div(num, den));
            let negative = sign_set(x);
            let (low, high) = (and_not(both_inf, low), and_not(both_inf, high));
            let base = |lo0: f64, lo_neg: f64, hi: f64, mid: f64, mid_neg: f64| {
                let for_low = select(negative, splat(lo_neg), splat(lo0));
                let for_mid = select(negative, splat(mid_neg), splat(mid));
                select(low, for_low, select(high, splat(hi), for_mid))
            };
            let base_hi = base(0.0, PI_HI, PIO2_HI, PIO4_HI, PI3O4_HI);
            let base_lo = base(0.0, PI_LO, PIO2_LO, PIO4_LO, PI3O4_LO);
            let u = flip_sign_by(u, x);
            let z = mul(u, u);
            let w = mul(z, z);
            let h = |acc: V, c: f64| fma(acc, w, splat(c));
            let even = h(h(h(h(h(splat(AT[10]), AT[8]), AT[6]), AT[4]), AT[2]), AT[0]);
            let odd = h(h(h(h(splat(AT[9]), AT[7]), AT[5]), AT[3]), AT[1]);
            let s = fma(w, odd, mul(z, even));
            let t = add(base_hi, add(u, fnma(u, s, base_lo)));
            let t = select(unordered(x, y), splat(f64::NAN), t);
            copysign(t, y)
        }

        /// [`atan2`] of lanes given as an array (for the tests). Only callable where the
        /// CPU has the features.
        #[cfg(test)]
        #[target_feature(enable = $feature)]
        pub(crate) fn atan2_lanes(y: &[f64; WIDTH], x: &[f64; WIDTH]) -> [f64; WIDTH] {
            let mut out = [0.0; WIDTH];
            st(&mut out, atan2(ld(y), ld(x)));
            out
        }
    };
}

/// [`atan2`] on four lanes at once (AVX2), for the swarm's fitness (`objective.rs`).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::*;
    use crate::simd::x4::*;
    lane_atan2!("avx2,fma");
}

/// [`atan2`] on eight lanes at once (AVX-512 F and DQ), for the swarm's fitness.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    use super::*;
    use crate::simd::x8::*;
    lane_atan2!("avx512f,avx512dq");
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    /// Distance in units in the last place (of the reference).
    fn ulp_diff(a: f64, b: f64) -> f64 {
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        (a - b).abs() / ulp
    }

    #[test]
    fn matches_libm_to_2_ulp() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut worst = 0.0f64;
        let mut differ = [0usize; 3];
        for i in 0..2_000_000 {
            // Uniform in the square, then points spread over many magnitudes, then the
            // orientation error's own arguments (sin ≥ 0, cos of an angle in [0, π]).
            let (y, x) = match i % 3 {
                0 => (
                    2.0 * rng.random::<f64>() - 1.0,
                    2.0 * rng.random::<f64>() - 1.0,
                ),
                1 => {
                    let e = |r: &mut rand_chacha::ChaCha8Rng| {
                        let s = if r.random::<bool>() { 1.0 } else { -1.0 };
                        s * 10f64.powf(60.0 * r.random::<f64>() - 30.0)
                    };
                    (e(&mut rng), e(&mut rng))
                }
                _ => {
                    let angle = PI * rng.random::<f64>().powi(4);
                    (angle.sin().abs(), angle.cos())
                }
            };
            let (got, want) = (atan2(y, x), y.atan2(x));
            let d = ulp_diff(got, want);
            assert!(
                d <= 2.0,
                "atan2({y:e}, {x:e}) = {got:e}, libm {want:e}: {d} ulp"
            );
            worst = worst.max(d);
            differ[i % 3] += usize::from(got != want);
        }
        eprintln!("largest difference from libm: {worst} ulp; results not equal to libm's, of 2e6/3 per kind: {differ:?}");
    }

    #[test]
    fn small_angles_are_accurate() {
        // The orientation error near the goal: sin tiny, cos ≈ 1.
        for k in 1..300 {
            let s = 10f64.powf(-(k as f64) / 10.0);
            let c = (1.0 - s * s).sqrt();
            assert!(ulp_diff(atan2(s, c), s.atan2(c)) <= 1.0, "sin {s:e}");
        }
    }

    #[test]
    fn special_values_follow_c99() {
        let inf = f64::INFINITY;
        let bits = |v: f64| v.to_bits();
        let cases = [
            ((0.0, 0.0), 0.0),
            ((-0.0, 0.0), -0.0),
            ((0.0, -0.0), PI),
            ((-0.0, -0.0), -PI),
            ((0.0, 1.0), 0.0),
            ((0.0, -1.0), PI),
            ((-0.0, -1.0), -PI),
            ((1.0, 0.0), FRAC_PI_2),
            ((-1.0, 0.0), -FRAC_PI_2),
            ((1.0, -0.0), FRAC_PI_2),
            ((1.0, inf), 0.0),
            ((1.0, -inf), PI),
            ((-1.0, -inf), -PI),
            ((inf, 1.0), FRAC_PI_2),
            ((-inf, -1.0), -FRAC_PI_2),
            ((inf, inf), FRAC_PI_4),
            ((inf, -inf), 3.0 * FRAC_PI_4),
            ((-inf, -inf), -3.0 * FRAC_PI_4),
            ((1.0, 1.0), FRAC_PI_4),
            ((1.0, -1.0), 3.0 * FRAC_PI_4),
        ];
        for ((y, x), want) in cases {
            let got = atan2(y, x);
            assert!(
                bits(got) == bits(want) || ulp_diff(got, want) <= 1.0,
                "atan2({y}, {x}) = {got}, want {want}"
            );
            assert_eq!(got.is_sign_negative(), want.is_sign_negative(), "{y}, {x}");
        }
        for (y, x) in [(f64::NAN, 1.0), (1.0, f64::NAN), (f64::NAN, f64::NAN)] {
            assert!(atan2(y, x).is_nan());
        }
    }
    /// The AVX2 and AVX-512 lanes give the scalar function's bits, on random, wide-range,
    /// near-octant-bound and special arguments.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vector_lanes_equal_scalar_bit_for_bit() {
        if !crate::cpu::has_avx2() {
            eprintln!("this CPU has no AVX2: nothing to compare");
            return;
        }
        let inf = f64::INFINITY;
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            inf,
            -inf,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE,
            -5e-324,
            TAN_PI_8,
            TAN_3PI_8,
            1e300,
        ];
        let mut pairs: Vec<(f64, f64)> = specials
            .iter()
            .flat_map(|&y| specials.iter().map(move |&x| (y, x)))
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for i in 0..400_000 {
            let e = |r: &mut rand_chacha::ChaCha8Rng| {
                let s = if r.random::<bool>() { 1.0 } else { -1.0 };
                s * 10f64.powf(40.0 * r.random::<f64>() - 20.0)
            };
            pairs.push(match i % 3 {
                0 => (
                    2.0 * rng.random::<f64>() - 1.0,
                    2.0 * rng.random::<f64>() - 1.0,
                ),
                1 => (e(&mut rng), e(&mut rng)),
                _ => {
                    // Near the octant bounds.
                    let x = e(&mut rng);
                    let k = [TAN_PI_8, TAN_3PI_8][i % 2];
                    (x * k * (1.0 + 1e-15 * (rng.random::<f64>() - 0.5)), x)
                }
            });
        }
        /// Every pair through `lanes` (`N` at a time, short chunks padded) against the
        /// scalar function.
        fn compare<const N: usize>(
            name: &str,
            pairs: &[(f64, f64)],
            lanes: impl Fn(&[f64; N], &[f64; N]) -> [f64; N],
        ) {
            for c in pairs.chunks(N) {
                let (mut y, mut x) = ([0.5; N], [0.5; N]);
                for (l, &(yl, xl)) in c.iter().enumerate() {
                    (y[l], x[l]) = (yl, xl);
                }
                let got = lanes(&y, &x);
                for l in 0..N {
                    let want = atan2(y[l], x[l]);
                    assert!(
                        got[l].to_bits() == want.to_bits() || (got[l].is_nan() && want.is_nan()),
                        "{name} atan2({:e}, {:e}): lanes {:e}, scalar {:e}",
                        y[l],
                        x[l],
                        got[l],
                        want
                    );
                }
            }
        }
        // SAFETY (both): the CPU has the features (checked).
        #[allow(unsafe_code)]
        compare("AVX2", &pairs, |y, x| unsafe { avx2::atan2_lanes(y, x) });
        if crate::cpu::has_avx512() {
            #[allow(unsafe_code)]
            compare("AVX-512", &pairs, |y, x| unsafe {
                avx512::atan2_lanes(y, x)
            });
        } else {
            eprintln!("this CPU has no AVX-512: only the AVX2 lanes are compared");
        }
    }
}
