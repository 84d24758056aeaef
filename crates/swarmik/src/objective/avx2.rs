//! The fitness of one batch-FK chunk with AVX2 intrinsics: four lanes per register, the
//! orientation error's `atan2` included (`kinematics::atan2::avx2`).
//!
//! It performs the IEEE-754 operations of `PoseObjective::chunk_fitness_lanes` and
//! `rotation_sin_cos` in the same order (no fused multiply-add), so it gives the same bits;
//! the unit test `batch_fitness_equals_frame_fitness` checks that. The compiler leaves the
//! portable lane loops mostly scalar, because `atan2`'s octant choice stays as branches.

#![allow(unsafe_code)]

use super::PoseObjective;
use crate::kinematics::atan2::avx2::atan2;
use crate::kinematics::{ChunkPoses, Frame, Lanes, PoseLanes};
use std::arch::x86_64::*;

#[inline]
#[target_feature(enable = "avx2")]
fn ld(a: &Lanes) -> __m256d {
    // SAFETY: `a` points to four initialised f64 (unaligned loads are allowed).
    unsafe { _mm256_loadu_pd(a.as_ptr()) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn splat(v: f64) -> __m256d {
    _mm256_set1_pd(v)
}

#[inline]
#[target_feature(enable = "avx2")]
fn add(a: __m256d, b: __m256d) -> __m256d {
    _mm256_add_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn sub(a: __m256d, b: __m256d) -> __m256d {
    _mm256_sub_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn mul(a: __m256d, b: __m256d) -> __m256d {
    _mm256_mul_pd(a, b)
}

/// `(sin, cos)` of the rotation angle between each lane's pose and `target`, as
/// `rotation_sin_cos` computes them.
#[inline]
#[target_feature(enable = "avx2")]
fn rotation_sin_cos(pose: &PoseLanes, target: &Frame) -> (__m256d, __m256d) {
    let t = [target.x, target.y, target.z];
    // M_ij = t_i · r_j, left to right.
    let m = |i: usize, j: usize| {
        let r = &pose.r[j];
        add(
            add(
                mul(splat(t[i][0]), ld(&r[0])),
                mul(splat(t[i][1]), ld(&r[1])),
            ),
            mul(splat(t[i][2]), ld(&r[2])),
        )
    };
    let tr = add(add(m(0, 0), m(1, 1)), m(2, 2));
    let vx = sub(m(2, 1), m(1, 2));
    let vy = sub(m(0, 2), m(2, 0));
    let vz = sub(m(1, 0), m(0, 1));
    let norm2 = add(add(mul(vx, vx), mul(vy, vy)), mul(vz, vz));
    let sin = mul(splat(0.5), _mm256_sqrt_pd(norm2));
    let cos = mul(splat(0.5), sub(tr, splat(1.0)));
    (sin, cos)
}

/// `PoseObjective::chunk_fitness_lanes` on AVX2. Only callable where the CPU has AVX2.
#[target_feature(enable = "avx2")]
pub(super) fn chunk_fitness(obj: &PoseObjective<'_>, poses: &ChunkPoses<'_>) -> Lanes {
    let mut f = splat(0.0);
    let lambda = splat(obj.lambda);
    for (k, (t, on)) in obj.goal.targets.iter().zip(&obj.orientation_on).enumerate() {
        let pose = poses.get(k);
        let t = &t.pose;
        let dp: [__m256d; 3] = std::array::from_fn(|i| sub(ld(&pose.p[i]), splat(t.p[i])));
        let d2 = add(add(mul(dp[0], dp[0]), mul(dp[1], dp[1])), mul(dp[2], dp[2]));
        f = add(f, _mm256_sqrt_pd(d2));
        if *on != 0.0 {
            let (sin, cos) = rotation_sin_cos(pose, t);
            f = add(f, mul(lambda, atan2(sin, cos)));
        }
    }
    let mut out = [0.0; 4];
    // SAFETY: stores four f64 into an array of four.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), f) };
    out
}
