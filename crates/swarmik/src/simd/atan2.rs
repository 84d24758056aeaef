//! The orientation error's `atan2` on four (AVX2) or eight (AVX-512) lanes, for the IK
//! fitness kernels (`fitness.rs`). The portable twin is `kinematics::atan2`, whose
//! operations each lane performs in the same order (its octant choices made by selects), so
//! each lane has its bits; the unit tests below check that at each level.

/// The body of the lane versions of [`atan2`](crate::kinematics::atan2::atan2), for the vector type `V` and the operations
/// of `simd::x86::x4` or `x8` in scope, compiled for `$feature`: the same IEEE-754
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

/// `atan2` on four lanes at once (AVX2).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use crate::kinematics::atan2::*;
    use crate::simd::x86::x4::*;
    lane_atan2!("avx2,fma");
}

/// `atan2` on eight lanes at once (AVX-512 F and DQ).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    use crate::kinematics::atan2::*;
    use crate::simd::x86::x8::*;
    lane_atan2!("avx512f,avx512dq");
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    #![allow(unsafe_code)]
    use super::*;
    use crate::kinematics::atan2::{atan2, TAN_3PI_8, TAN_PI_8};
    use crate::simd::{CpuLevel, Kernels};
    use rand::{Rng, SeedableRng};

    /// Random, wide-range, near-octant-bound and special arguments.
    fn pairs() -> Vec<(f64, f64)> {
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
        pairs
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

    /// The AVX2 lanes give the scalar function's bits.
    #[test]
    #[cfg_attr(not(swarmik_cpu_avx2), ignore = "this CPU has no AVX2 and FMA")]
    fn avx2_lanes_equal_scalar_bit_for_bit() {
        let k = Kernels::exactly(CpuLevel::Avx2).expect("the CPU has AVX2 (build.rs)");
        assert!(k.avx2().is_some());
        // SAFETY: the CPU has AVX2 and FMA (the token exists).
        compare("AVX2", &pairs(), |y, x| unsafe { avx2::atan2_lanes(y, x) });
    }

    /// The AVX-512 lanes give the scalar function's bits.
    #[test]
    #[cfg_attr(not(swarmik_cpu_avx512), ignore = "this CPU has no AVX-512")]
    fn avx512_lanes_equal_scalar_bit_for_bit() {
        let k = Kernels::exactly(CpuLevel::Avx512).expect("the CPU has AVX-512 (build.rs)");
        assert!(k.avx512().is_some());
        // SAFETY: the CPU has AVX-512 F and DQ (the token exists).
        compare("AVX-512", &pairs(), |y, x| unsafe {
            avx512::atan2_lanes(y, x)
        });
    }
}
