//! The fitness of two batch-FK chunks at once with AVX-512 intrinsics: the eight joint
//! vectors of one AVX-512 FK chunk (`kinematics/fk/avx512.rs`) in one register per value,
//! the orientation error's `atan2` included (`kinematics::atan2::avx512`).
//!
//! It performs the IEEE-754 operations of `objective/avx2.rs` (and so of the portable
//! `PoseObjective::chunk_fitness_lanes`) in the same order, so it gives the same bits; the
//! unit test `batch_fitness_equals_frame_fitness` checks that.

#![allow(unsafe_code)]

use super::PoseObjective;
use crate::kinematics::atan2::avx512::atan2;
use crate::kinematics::{ChunkPoses, Frame, Lanes, PoseLanes, LANES};
use std::arch::x86_64::*;

type V = __m512d;

/// Lanes 0–3 from `lo`, 4–7 from `hi`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn ld2(lo: &Lanes, hi: &Lanes) -> V {
    // SAFETY: `lo` and `hi` each point to four initialised f64.
    unsafe {
        let lo = _mm256_loadu_pd(lo.as_ptr());
        let hi = _mm256_loadu_pd(hi.as_ptr());
        _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(lo), hi)
    }
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn splat(v: f64) -> V {
    _mm512_set1_pd(v)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn add(a: V, b: V) -> V {
    _mm512_add_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn sub(a: V, b: V) -> V {
    _mm512_sub_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn mul(a: V, b: V) -> V {
    _mm512_mul_pd(a, b)
}

/// `(sin, cos)` of the rotation angle between each lane's pose (lanes 0–3 in `lo`, 4–7 in
/// `hi`) and `target`, as `objective/avx2.rs` computes them.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn rotation_sin_cos(lo: &PoseLanes, hi: &PoseLanes, target: &Frame) -> (V, V) {
    let t = [target.x, target.y, target.z];
    let m = |i: usize, j: usize| {
        let (rl, rh) = (&lo.r[j], &hi.r[j]);
        add(
            add(
                mul(splat(t[i][0]), ld2(&rl[0], &rh[0])),
                mul(splat(t[i][1]), ld2(&rl[1], &rh[1])),
            ),
            mul(splat(t[i][2]), ld2(&rl[2], &rh[2])),
        )
    };
    let tr = add(add(m(0, 0), m(1, 1)), m(2, 2));
    let vx = sub(m(2, 1), m(1, 2));
    let vy = sub(m(0, 2), m(2, 0));
    let vz = sub(m(1, 0), m(0, 1));
    let norm2 = add(add(mul(vx, vx), mul(vy, vy)), mul(vz, vz));
    let sin = mul(splat(0.5), _mm512_sqrt_pd(norm2));
    let cos = mul(splat(0.5), sub(tr, splat(1.0)));
    (sin, cos)
}

/// The chunk fitness of the eight lanes of `lo` (0–3) and `hi` (4–7). Only callable where
/// the CPU has AVX-512 F and DQ.
#[target_feature(enable = "avx512f,avx512dq")]
pub(super) fn pair_fitness(
    obj: &PoseObjective<'_>,
    lo: &ChunkPoses<'_>,
    hi: &ChunkPoses<'_>,
) -> [f64; 2 * LANES] {
    let mut f = splat(0.0);
    let lambda = splat(obj.lambda);
    for (k, (t, on)) in obj.goal.targets.iter().zip(&obj.orientation_on).enumerate() {
        let (pl, ph) = (lo.get(k), hi.get(k));
        let t = &t.pose;
        let dp: [V; 3] = std::array::from_fn(|i| sub(ld2(&pl.p[i], &ph.p[i]), splat(t.p[i])));
        let d2 = add(add(mul(dp[0], dp[0]), mul(dp[1], dp[1])), mul(dp[2], dp[2]));
        f = add(f, _mm512_sqrt_pd(d2));
        if *on != 0.0 {
            let (sin, cos) = rotation_sin_cos(pl, ph, t);
            f = add(f, mul(lambda, atan2(sin, cos)));
        }
    }
    let mut out = [0.0; 2 * LANES];
    // SAFETY: stores eight f64 into an array of eight.
    unsafe { _mm512_storeu_pd(out.as_mut_ptr(), f) };
    out
}
