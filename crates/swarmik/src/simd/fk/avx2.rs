//! The AVX2 kernel of [`BatchFk`]: one chunk of [`LANES`] joint vectors, with every lane
//! array held in one 256-bit register. The body is `kernel.rs`'s; `simd/fk.rs` calls
//! [`chunk`] only with the AVX2 token.

use super::kernel::sin_cos_constants;
use crate::kinematics::fk::{transpose, From, JointLanes, LinkOp, Step};
use crate::kinematics::{BatchFk, PoseLanes, LANES};
use crate::model::Frame;
use crate::simd::x86::x4::*;
use std::arch::x86_64::*;

/// A segment's joint lanes.
type Joint = JointLanes;

/// Where the chunk's kept frames live.
type Frames<'a> = [PoseLanes];

#[inline]
#[target_feature(enable = "avx2,fma")]
fn load_base(f: &PoseLanes) -> Rows {
    let row = |i: usize| Row {
        x: ld(&f.r[0][i]),
        y: ld(&f.r[1][i]),
        z: ld(&f.r[2][i]),
        p: ld(&f.p[i]),
    };
    [row(0), row(1), row(2)]
}

#[inline]
#[target_feature(enable = "avx2,fma")]
fn load_frame(frames: &Frames<'_>, p: usize) -> Rows {
    load_base(&frames[p])
}

#[inline]
#[target_feature(enable = "avx2,fma")]
fn store_frame(frames: &mut Frames<'_>, i: usize, rows: &Rows) {
    let f = &mut frames[i];
    for (i, r) in rows.iter().enumerate() {
        st(&mut f.r[0][i], r.x);
        st(&mut f.r[1][i], r.y);
        st(&mut f.r[2][i], r.z);
        st(&mut f.p[i], r.p);
    }
}

lane_kernel!("avx2,fma");

/// Phase 1: `cos θ`, `sin θ` of every revolute joint and `d` of every prismatic
/// joint from the joint-major values `qt`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn joint_values(
    revolute: &[(usize, usize, f64)],
    prismatic: &[(usize, usize, f64)],
    qt: &[[f64; WIDTH]],
    joints: &mut [Joint],
    k: &[[f64; WIDTH]; 16],
) {
    for &(seg, j, theta) in revolute {
        let (s, c) = sin_cos(add(ld(&qt[j]), splat(theta)), k);
        let jl = &mut joints[seg];
        st(&mut jl.s, s);
        st(&mut jl.c, c);
    }
    for &(seg, j, d) in prismatic {
        st(&mut joints[seg].d, add(ld(&qt[j]), splat(d)));
    }
}

/// The sine/cosine constants of the kernel.
pub(super) fn constants() -> super::kernel::SinCosK<LANES> {
    sin_cos_constants()
}

/// Lane `l` of `pose` into `out[l]` for the four lanes: the twelve lane arrays (the
/// values of a [`Frame`] in field order) are transposed in 4×4 blocks by register shuffles.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) fn unpack(pose: &PoseLanes, mut out: [&mut Frame; 4]) {
    let v = [
        &pose.r[0][0],
        &pose.r[0][1],
        &pose.r[0][2],
        &pose.r[1][0],
        &pose.r[1][1],
        &pose.r[1][2],
        &pose.r[2][0],
        &pose.r[2][1],
        &pose.r[2][2],
        &pose.p[0],
        &pose.p[1],
        &pose.p[2],
    ];
    for b in 0..3 {
        let r: [__m256d; 4] = std::array::from_fn(|i| ld(v[4 * b + i]));
        let t0 = _mm256_unpacklo_pd(r[0], r[1]);
        let t1 = _mm256_unpackhi_pd(r[0], r[1]);
        let t2 = _mm256_unpacklo_pd(r[2], r[3]);
        let t3 = _mm256_unpackhi_pd(r[2], r[3]);
        let cols = [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ];
        for (f, c) in out.iter_mut().zip(cols) {
            let f: *mut Frame = &mut **f;
            // SAFETY: `Frame` is `repr(C)` with twelve `f64` and no padding (checked at
            // compile time below), so values `4b..4b + 4` of `*f` are four writable f64.
            unsafe { _mm256_storeu_pd(f.cast::<f64>().add(4 * b), c) }
        }
    }
}

const _: () = assert!(std::mem::size_of::<Frame>() == 12 * std::mem::size_of::<f64>());

/// [`BatchFk`]'s phases for the `m` joint vectors of `chunk`, on AVX2.
#[target_feature(enable = "avx2,fma")]
pub(super) fn chunk(fk: &mut BatchFk, chunk: &[f64], m: usize) {
    transpose(chunk, fk.dof, m, &mut fk.qt);
    joint_values(
        &fk.revolute,
        &fk.prismatic,
        &fk.qt,
        &mut fk.joints,
        &fk.sin_cos_k.0,
    );
    chain(&fk.steps, &fk.joints, &fk.base, &mut fk.frames);
    fk.apply_tools();
}
