//! The swarm's clamp and reflect move (`Tiles::move_loop` in `pso/swarm.rs`): portable code
//! that the compiler vectorises, compiled once more for AVX2 and for AVX-512 and run on the
//! widest copy the run's kernels allow. The compiler keeps every IEEE-754 operation as
//! written (its fused multiply-adds are the loop's `mul_add`s, and it fuses nothing on its
//! own), so all copies give the bits of the portable one; the unit tests of `pso/swarm.rs`
//! compare them.

use super::{Body, Kernels};

/// `body.run()` compiled for the widest level of `kernels` (AVX-512 F, DQ and VL; AVX2 and
/// FMA; or as built).
#[inline(always)]
pub(crate) fn widest<B: Body>(kernels: Kernels, body: B) -> B::Out {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx512) = kernels.avx512() {
        return avx512.compiled(body);
    }
    #[cfg(target_arch = "x86_64")]
    if let Some(avx2) = kernels.avx2() {
        return avx2.compiled(body);
    }
    let _ = kernels;
    body.run()
}
