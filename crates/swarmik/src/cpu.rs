//! CPU feature detection for the kernels chosen at run time.
//!
//! swarmik is built for baseline x86-64. A hot loop may also exist compiled for a wider
//! instruction set, chosen when the CPU has it: the batch FK's chunk kernels, written for AVX2
//! and AVX-512 (`kinematics/fk/kernel.rs`, over the wrappers of `simd.rs`); the IK fitness
//! and its `atan2` on four or eight lanes (`objective/lanes.rs`, `kinematics/atan2.rs`); the
//! swarm's clamp/reflect move, the portable loop compiled for AVX-512 (`pso/swarm.rs`); and
//! the bulk ChaCha8 words, written for AVX-512 (`pso/words.rs`). Each gives the bits of the portable path (the float kernels perform the
//! same IEEE-754 operations in the same order — the FK's fused multiply-adds where the
//! portable code calls `f64::mul_add`, and nowhere else, since Rust never fuses a multiply and
//! an add on its own; the ChaCha8 words are integer arithmetic); a unit test beside each
//! checks it.

/// Whether the CPU has AVX2 and FMA (the set the four-lane kernels are compiled for; cached
/// by the standard library after the first query); always `false` off x86-64.
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU has FMA (the fused multiply-add of the sine/cosine, in hardware);
/// always `false` off x86-64, where `f64::mul_add` is the platform's own.
#[inline(always)]
pub(crate) fn has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU has AVX-512 F, DQ and VL (the set the swarm's move is compiled for);
/// always `false` off x86-64.
#[inline(always)]
pub(crate) fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU has AVX-512 F; always `false` off x86-64.
#[inline(always)]
pub(crate) fn has_avx512f() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Whether the CPU has AVX-512 VL (the bulk ChaCha8 words' 256-bit rotations); always
/// `false` off x86-64.
#[inline(always)]
pub(crate) fn has_avx512vl() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// `$vis fn $name(args) -> ret` calling `$body(args)` compiled with hardware FMA where the
/// CPU has it (x86-64 with FMA), else as built: for scalar functions whose `f64::mul_add`s
/// would otherwise be calls to the platform's `fma` on a baseline build. Both give the same
/// bits (a fused multiply-add has one rounding, in hardware or in software).
macro_rules! with_fma {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $body:ident) => {
        $(#[$meta])*
        #[inline]
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::has_fma() {
                #[target_feature(enable = "fma")]
                fn fused($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                // SAFETY: the CPU has FMA.
                #[allow(unsafe_code)]
                return unsafe { fused($($arg),*) };
            }
            $body($($arg),*)
        }
    };
}
