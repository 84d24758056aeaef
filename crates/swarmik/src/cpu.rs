//! CPU feature detection for the kernels chosen at run time.
//!
//! swarmik is built for baseline x86-64. A hot loop may also exist written for AVX2 (today
//! the batch FK's chunk kernel, `kinematics/fk/avx2.rs`), chosen when the CPU has it; such a
//! pair performs the same IEEE-754 operations in the same order (Rust never fuses a
//! multiply and an add on its own), so the results are the same bits whichever runs.

/// Whether the CPU has AVX2 (cached by the standard library after the first query); always
/// `false` off x86-64.
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
