//! The AVX-512 kernel of [`BatchFk`]: two chunks (eight joint vectors) at once, every lane
//! array of both held in one 512-bit register. The body is `kernel.rs`'s. The frames it
//! keeps are stored as two [`PoseLanes`] (joint vectors 0–3 and 4–7), which the chunk
//! visitors read as two ordinary chunks. `simd/fk.rs` calls [`chunk`] only with the AVX-512
//! token.

use super::kernel::sin_cos_constants;
use crate::kinematics::fk::{From, LinkOp, Step};
use crate::kinematics::{BatchFk, PoseLanes, LANES};
use crate::simd::x86::x8::*;

/// Joint vectors per AVX-512 chunk.
pub(super) const WIDE: usize = 2 * LANES;

/// `cos θ`, `sin θ` and `d` of one segment for the eight lanes of a wide chunk.
#[derive(Debug, Clone, Copy)]
#[repr(align(64))]
pub(super) struct Joint {
    c: [f64; WIDTH],
    s: [f64; WIDTH],
    d: [f64; WIDTH],
}

/// The scratch space of the AVX-512 kernel.
#[derive(Debug, Clone)]
pub(crate) struct Wide {
    /// Per segment: its joint lanes (constants for the fixed parts).
    joints: Vec<Joint>,
    /// The sine/cosine constants of the kernel.
    sin_cos_k: super::kernel::SinCosK<WIDTH>,
    /// Lanes 4–7 of the kept frames (lanes 0–3 are in `BatchFk::frames`).
    pub(super) frames_hi: Vec<PoseLanes>,
    /// Lanes 4–7 of the tooled end-effector poses.
    pub(super) ee_poses_hi: Vec<PoseLanes>,
}

impl Wide {
    /// Scratch space matching `fk`'s.
    pub(crate) fn new(fk: &BatchFk) -> Wide {
        let joints = fk
            .joints
            .iter()
            .map(|j| Joint {
                c: [j.c[0]; WIDTH],
                s: [j.s[0]; WIDTH],
                d: [j.d[0]; WIDTH],
            })
            .collect();
        Wide {
            joints,
            sin_cos_k: sin_cos_constants(),
            frames_hi: fk.frames.clone(),
            ee_poses_hi: fk.ee_poses.clone(),
        }
    }
}

const _: () = assert!(WIDTH == WIDE);

/// Where the chunk's kept frames live: lanes 0–3 in `lo`, 4–7 in `hi`.
struct Frames<'a> {
    lo: &'a mut [PoseLanes],
    hi: &'a mut [PoseLanes],
}

/// The rows of a pose whose lanes 0–3 are in `lo` and 4–7 in `hi`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn load_pair(lo: &PoseLanes, hi: &PoseLanes) -> Rows {
    let row = |i: usize| Row {
        x: ld2(&lo.r[0][i], &hi.r[0][i]),
        y: ld2(&lo.r[1][i], &hi.r[1][i]),
        z: ld2(&lo.r[2][i], &hi.r[2][i]),
        p: ld2(&lo.p[i], &hi.p[i]),
    };
    [row(0), row(1), row(2)]
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn load_base(base: &PoseLanes) -> Rows {
    load_pair(base, base)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn load_frame(frames: &Frames<'_>, p: usize) -> Rows {
    load_pair(&frames.lo[p], &frames.hi[p])
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn store_frame(frames: &mut Frames<'_>, i: usize, rows: &Rows) {
    let (lo, hi) = (&mut frames.lo[i], &mut frames.hi[i]);
    for (i, r) in rows.iter().enumerate() {
        st2(&mut lo.r[0][i], &mut hi.r[0][i], r.x);
        st2(&mut lo.r[1][i], &mut hi.r[1][i], r.y);
        st2(&mut lo.r[2][i], &mut hi.r[2][i], r.z);
        st2(&mut lo.p[i], &mut hi.p[i], r.p);
    }
}

lane_kernel!("avx512f,avx512dq");

/// Phase 1 straight from the point-major `chunk` (`m` joint vectors of `dof` values): each
/// joint's eight lanes gathered in one instruction (lanes `m..` repeat lane 0, so stay
/// finite), then `cos θ`, `sin θ` of every revolute joint and `d` of every prismatic one.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn joint_values_gathered(
    fk: &BatchFk,
    chunk: &[f64],
    m: usize,
    joints: &mut [Joint],
    k: &[[f64; WIDTH]; 16],
) {
    let dof = fk.dof;
    let offsets = Offsets::new(std::array::from_fn(|l| if l < m { l * dof } else { 0 }));
    let gather = |j: usize| offsets.gather(&chunk[j..]);
    for &(seg, j, theta) in &fk.revolute {
        let (s, c) = sin_cos(add(gather(j), splat(theta)), k);
        let jl = &mut joints[seg];
        st(&mut jl.s, s);
        st(&mut jl.c, c);
    }
    for &(seg, j, d) in &fk.prismatic {
        st(&mut joints[seg].d, add(gather(j), splat(d)));
    }
}

/// [`BatchFk`]'s phases for the `m` (`LANES < m ≤ 8`) joint vectors of `chunk`, on
/// AVX-512: lanes 0–3 of the kept frames and tooled poses land where the other kernels put
/// them, lanes 4–7 in `wide`.
#[target_feature(enable = "avx512f,avx512dq")]
pub(super) fn chunk(fk: &mut BatchFk, wide: &mut Wide, chunk: &[f64], m: usize) {
    joint_values_gathered(fk, chunk, m, &mut wide.joints, &wide.sin_cos_k.0);
    let mut frames = Frames {
        lo: &mut fk.frames,
        hi: &mut wide.frames_hi,
    };
    chain(&fk.steps, &wide.joints, &fk.base, &mut frames);
    fk.apply_tools();
    for ((seg, tool), pose) in fk.ees.iter().zip(wide.ee_poses_hi.iter_mut()) {
        if let Some(t) = tool {
            *pose = wide.frames_hi[*seg].compose(t);
        }
    }
}
