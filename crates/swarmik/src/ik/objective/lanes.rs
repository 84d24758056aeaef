//! The chunk fitness with vector intrinsics: four lanes per register on AVX2 ([`avx2`]),
//! and the eight joint vectors of an AVX-512 FK chunk at once on AVX-512 ([`avx512`]), the
//! orientation error's `atan2` included (`kinematics::atan2`).
//!
//! Both are one body (`lane_fitness!`) over the operations of `crate::simd`, and perform the
//! IEEE-754 operations of the portable `PoseObjective::chunk_fitness_lanes` and
//! `rotation_sin_cos` in the same order (the same fused multiply-adds), so they give the same bits;
//! the unit test `batch_fitness_equals_frame_fitness` checks that. (The compiler leaves the
//! portable lane loops mostly scalar, because `atan2`'s octant choice stays as branches.)

/// The fitness body for the vector type `V` of the `simd` module in scope and a pose source
/// `Src` (`Src::p(i)`: position row `i`; `Src::r(c, i)`: row `i` of rotation column `c`),
/// compiled for `$feature`.
macro_rules! lane_fitness {
    ($feature:literal) => {
        /// `(sin, cos)` of the rotation angle between each lane's pose and `target`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn rotation_sin_cos(pose: &Src<'_>, target: &Frame) -> (V, V) {
            let t = [target.x, target.y, target.z];
            // M_ij = t_i · r_j, left to right.
            // M_ij = t_i · r_j, as `pose_error::dot`.
            let m = |i: usize, j: usize| {
                fma(
                    splat(t[i][2]),
                    pose.r(j, 2),
                    fma(
                        splat(t[i][1]),
                        pose.r(j, 1),
                        mul(splat(t[i][0]), pose.r(j, 0)),
                    ),
                )
            };
            let tr = add(add(m(0, 0), m(1, 1)), m(2, 2));
            let vx = sub(m(2, 1), m(1, 2));
            let vy = sub(m(0, 2), m(2, 0));
            let vz = sub(m(1, 0), m(0, 1));
            let norm2 = fma(vz, vz, fma(vy, vy, mul(vx, vx)));
            let sin = mul(splat(0.5), sqrt(norm2));
            let cos = mul(splat(0.5), sub(tr, splat(1.0)));
            (sin, cos)
        }

        /// `Σ_ee e_p + λ·e_R` of each lane, end-effector `k`'s poses from `pose(k)`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn fitness<'a>(obj: &PoseObjective<'_>, pose: impl Fn(usize) -> Src<'a>) -> [f64; WIDTH] {
            let mut f = splat(0.0);
            let lambda = splat(obj.lambda);
            for (k, (t, on)) in obj.goal.targets.iter().zip(&obj.orientation_on).enumerate() {
                let src = pose(k);
                let t = &t.pose;
                let dp: [V; 3] = std::array::from_fn(|i| sub(src.p(i), splat(t.p[i])));
                let d2 = fma(dp[2], dp[2], fma(dp[1], dp[1], mul(dp[0], dp[0])));
                f = add(f, sqrt(d2));
                if *on != 0.0 {
                    let (sin, cos) = rotation_sin_cos(&src, t);
                    f = add(f, mul(lambda, atan2(sin, cos)));
                }
            }
            let mut out = [0.0; WIDTH];
            st(&mut out, f);
            out
        }
    };
}

/// Four lanes per register (AVX2): one batch-FK chunk.
pub(super) mod avx2 {
    use super::super::PoseObjective;
    use crate::kinematics::atan2::avx2::atan2;
    use crate::kinematics::{ChunkPoses, Lanes, PoseLanes};
    use crate::model::Frame;
    use crate::simd::x4::*;

    /// One chunk's poses.
    struct Src<'a>(&'a PoseLanes);

    impl Src<'_> {
        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn p(&self, i: usize) -> V {
            ld(&self.0.p[i])
        }

        #[inline]
        #[target_feature(enable = "avx2,fma")]
        fn r(&self, c: usize, i: usize) -> V {
            ld(&self.0.r[c][i])
        }
    }

    lane_fitness!("avx2,fma");

    /// `PoseObjective::chunk_fitness_lanes` on AVX2. Only callable where the CPU has AVX2.
    #[target_feature(enable = "avx2,fma")]
    pub(in crate::ik::objective) fn chunk_fitness(
        obj: &PoseObjective<'_>,
        poses: &ChunkPoses<'_>,
    ) -> Lanes {
        fitness(obj, |k| Src(poses.get(k)))
    }
}

/// Eight lanes per register (AVX-512 F and DQ): the two chunks of one AVX-512 FK chunk.
pub(super) mod avx512 {
    use super::super::PoseObjective;
    use crate::kinematics::atan2::avx512::atan2;
    use crate::kinematics::{ChunkPoses, PoseLanes};
    use crate::model::Frame;
    use crate::simd::x8::*;

    /// Two chunks' poses: lanes 0–3 and 4–7.
    struct Src<'a>(&'a PoseLanes, &'a PoseLanes);

    impl Src<'_> {
        #[inline]
        #[target_feature(enable = "avx512f,avx512dq")]
        fn p(&self, i: usize) -> V {
            ld2(&self.0.p[i], &self.1.p[i])
        }

        #[inline]
        #[target_feature(enable = "avx512f,avx512dq")]
        fn r(&self, c: usize, i: usize) -> V {
            ld2(&self.0.r[c][i], &self.1.r[c][i])
        }
    }

    lane_fitness!("avx512f,avx512dq");

    /// The chunk fitness of the eight lanes of `lo` (0–3) and `hi` (4–7). Only callable
    /// where the CPU has AVX-512 F and DQ.
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(in crate::ik::objective) fn pair_fitness(
        obj: &PoseObjective<'_>,
        lo: &ChunkPoses<'_>,
        hi: &ChunkPoses<'_>,
    ) -> [f64; WIDTH] {
        fitness(obj, |k| Src(lo.get(k), hi.get(k)))
    }
}
