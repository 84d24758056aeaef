//! The batch FK's chunk kernels for AVX2 (four joint vectors per register, `fk/avx2.rs`)
//! and AVX-512 (eight, `fk/avx512.rs`), one body written once over the wrappers of
//! `x86.rs` (`fk/kernel.rs`), and the chunk loops of [`BatchFk`] compiled for each. Their
//! portable twin is `BatchFk::chunk` (`kinematics/fk.rs`); the unit tests there compare
//! them bit for bit.

#![allow(unsafe_code)]

#[cfg(target_arch = "x86_64")]
#[macro_use]
mod kernel;
#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;

#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::Wide;
#[cfg(target_arch = "x86_64")]
pub(crate) use kernel::SinCosK;

#[cfg(target_arch = "x86_64")]
use super::{Avx2, Avx512};
#[cfg(target_arch = "x86_64")]
use crate::kinematics::fk::{ChunkVisitor, Unpack};
#[cfg(target_arch = "x86_64")]
use crate::kinematics::{BatchFk, ChunkPoses, LANES};
use crate::model::Frame;

/// The sine/cosine constants of the AVX2 kernel.
#[cfg(target_arch = "x86_64")]
pub(crate) fn constants() -> SinCosK<LANES> {
    avx2::constants()
}

/// [`BatchFk::eval`]'s chunks on the AVX2 kernel, unpacked by register shuffles.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn eval(_: Avx2, fk: &mut BatchFk, qs: &[f64], out: &mut [Frame]) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { eval_avx2(fk, qs, out) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn eval_avx2(fk: &mut BatchFk, qs: &[f64], out: &mut [Frame]) {
    let ne = fk.ees.len();
    let dof = fk.dof;
    let n = qs.len() / dof.max(1);
    let mut start = 0;
    while start < n {
        let m = (n - start).min(LANES);
        avx2::chunk(fk, &qs[start * dof..(start + m) * dof], m);
        let poses = ChunkPoses {
            frames: &fk.frames,
            tooled: &fk.ee_poses,
            ees: &fk.ees,
        };
        let o = &mut out[start * ne..(start + m) * ne];
        if m == LANES {
            for k in 0..ne {
                let mut lanes = o.iter_mut().skip(k).step_by(ne);
                let out4 = std::array::from_fn(|_| lanes.next().expect("four lanes"));
                avx2::unpack(poses.get(k), out4);
            }
        } else {
            Unpack { out: o, ne }.visit(0, m, &poses);
        }
        start += m;
    }
}

/// `BatchFk::chunks` with the AVX2 kernel, the loop and the visitor compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn chunks<V: ChunkVisitor>(_: Avx2, fk: &mut BatchFk, qs: &[f64], visit: &mut V) {
    // SAFETY: the token proves the CPU has AVX2 and FMA.
    unsafe { chunks_avx2(fk, qs, visit) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn chunks_avx2<V: ChunkVisitor>(fk: &mut BatchFk, qs: &[f64], visit: &mut V) {
    fk.chunks(qs, visit, |fk, chunk, m| avx2::chunk(fk, chunk, m));
}

/// `BatchFk::chunks` with the AVX-512 kernel: eight joint vectors at a time, visited as two
/// chunks of [`LANES`] (`ChunkVisitor::visit_pair`); a remainder of at most [`LANES`] on
/// the AVX2 kernel.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn chunks_wide<V: ChunkVisitor>(_: Avx512, fk: &mut BatchFk, qs: &[f64], visit: &mut V) {
    // SAFETY: the token proves the CPU has AVX-512 F, DQ and VL, and AVX2 and FMA.
    unsafe { chunks_avx512(fk, qs, visit) }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512dq")]
fn chunks_avx512<V: ChunkVisitor>(fk: &mut BatchFk, qs: &[f64], visit: &mut V) {
    // Taken out for the loop (the kernel borrows `fk` and it apart), then put back.
    let Some(mut wide) = fk.wide.take() else {
        return fk.chunks(qs, visit, |fk, chunk, m| avx2::chunk(fk, chunk, m));
    };
    let dof = fk.dof;
    let n = qs.len() / dof.max(1);
    let mut start = 0;
    while start < n {
        let m = (n - start).min(avx512::WIDE);
        let chunk = &qs[start * dof..(start + m) * dof];
        if m <= LANES {
            avx2::chunk(fk, chunk, m);
        } else {
            avx512::chunk(fk, &mut wide, chunk, m);
        }
        let lo = ChunkPoses {
            frames: &fk.frames,
            tooled: &fk.ee_poses,
            ees: &fk.ees,
        };
        if m > LANES {
            let hi = ChunkPoses {
                frames: &wide.frames_hi,
                tooled: &wide.ee_poses_hi,
                ees: &fk.ees,
            };
            visit.visit_pair(start, m, &lo, &hi);
        } else {
            visit.visit(start, m, &lo);
        }
        start += m;
    }
    fk.wide = Some(wide);
}
