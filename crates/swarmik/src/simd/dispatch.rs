//! The CPU level: detected once per process, capped by `SWARMIK_CPU`, and carried by the
//! kernels' callers as a [`Kernels`] value; the tokens [`Avx2`] and [`Avx512`] prove that the
//! CPU has a level's instructions, so the kernels that take one are safe to call.

#![allow(unsafe_code)]

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;
use std::sync::OnceLock;

/// An instruction-set level of the vector kernels, narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[non_exhaustive]
pub enum CpuLevel {
    /// The baseline of the target (SSE2 on x86-64): the portable code.
    Portable,
    /// AVX2 and FMA: four `f64` per register.
    Avx2,
    /// AVX-512 F, DQ and VL (with AVX2 and FMA): eight `f64` per register.
    Avx512,
}

impl CpuLevel {
    /// Every level, narrowest first.
    pub const ALL: [CpuLevel; 3] = [CpuLevel::Portable, CpuLevel::Avx2, CpuLevel::Avx512];

    /// The level's name: `portable`, `avx2` or `avx512` (what `SWARMIK_CPU` takes).
    pub fn name(self) -> &'static str {
        match self {
            CpuLevel::Portable => "portable",
            CpuLevel::Avx2 => "avx2",
            CpuLevel::Avx512 => "avx512",
        }
    }
}

impl fmt::Display for CpuLevel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CpuLevel {
    type Err = Error;

    fn from_str(s: &str) -> Result<CpuLevel> {
        CpuLevel::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| {
                Error::InvalidConfig(format!(
                    "unknown CPU level {s:?}: expected portable, avx2 or avx512"
                ))
            })
    }
}

/// The widest level this CPU has.
fn hardware_level() -> CpuLevel {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        let avx2 = has!("avx2") && has!("fma");
        if avx2 && has!("avx512f") && has!("avx512dq") && has!("avx512vl") {
            return CpuLevel::Avx512;
        }
        if avx2 {
            return CpuLevel::Avx2;
        }
    }
    CpuLevel::Portable
}

/// Whether this CPU has FMA (on x86-64; elsewhere `f64::mul_add` is the platform's own).
fn hardware_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The level asked for by the environment variable `SWARMIK_CPU` (`portable`, `avx2`,
/// `avx512`), `None` if it is unset or empty; an error names any other value (which the
/// kernels ignore: they then use the widest level the CPU has).
pub fn requested_level() -> Result<Option<CpuLevel>> {
    match std::env::var("SWARMIK_CPU") {
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(Error::InvalidConfig(format!(
            "SWARMIK_CPU is not UTF-8: {v:?}"
        ))),
        Ok(v) if v.is_empty() => Ok(None),
        Ok(v) => v.parse().map(Some).map_err(|_| {
            Error::InvalidConfig(format!(
                "SWARMIK_CPU={v:?} is not a CPU level: expected portable, avx2 or avx512"
            ))
        }),
    }
}

/// The level the kernels of this process run: the widest this CPU has, capped by
/// `SWARMIK_CPU` (read once).
pub fn level() -> CpuLevel {
    Kernels::detect().level()
}

/// The levels this CPU has (whatever `SWARMIK_CPU` says), narrowest first.
pub fn available_levels() -> Vec<CpuLevel> {
    let widest = hardware_level();
    CpuLevel::ALL.into_iter().filter(|l| *l <= widest).collect()
}

/// The kernels a caller may run: a [`CpuLevel`] the CPU has, and whether its scalar code
/// may use hardware FMA. Only made here, from what the CPU reports, so holding one proves
/// the CPU executes its level's instructions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Kernels {
    level: CpuLevel,
    fma: bool,
}

impl Kernels {
    /// The process's kernels: the widest level the CPU has, capped by `SWARMIK_CPU`; hardware
    /// FMA for scalar code where the CPU has it, unless `SWARMIK_CPU=portable`. Chosen on the
    /// first call, then a load.
    #[inline]
    pub(crate) fn detect() -> Kernels {
        static PROCESS: OnceLock<Kernels> = OnceLock::new();
        *PROCESS.get_or_init(|| {
            let hw = Kernels {
                level: hardware_level(),
                fma: hardware_fma(),
            };
            match requested_level() {
                Ok(Some(cap)) => hw.at_most(cap),
                _ => hw,
            }
        })
    }

    /// The portable code only.
    pub(crate) const fn portable() -> Kernels {
        Kernels {
            level: CpuLevel::Portable,
            fma: false,
        }
    }

    /// Exactly `level`, if this CPU has it (whatever `SWARMIK_CPU` says): for comparing the
    /// levels with each other.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn exactly(level: CpuLevel) -> Option<Kernels> {
        (level <= hardware_level()).then(|| Kernels {
            level,
            fma: level > CpuLevel::Portable,
        })
    }

    /// These kernels, at most `cap` wide (`Portable` also drops hardware FMA).
    pub(crate) fn at_most(self, cap: CpuLevel) -> Kernels {
        Kernels {
            level: self.level.min(cap),
            fma: self.fma && cap > CpuLevel::Portable,
        }
    }

    /// The level.
    pub(crate) fn level(self) -> CpuLevel {
        self.level
    }

    /// The AVX2 token, if the level has AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    pub(crate) fn avx2(self) -> Option<Avx2> {
        (self.level >= CpuLevel::Avx2).then_some(Avx2(()))
    }

    /// The AVX-512 token, if the level has AVX-512 F, DQ and VL.
    #[cfg(target_arch = "x86_64")]
    #[inline]
    pub(crate) fn avx512(self) -> Option<Avx512> {
        (self.level >= CpuLevel::Avx512).then_some(Avx512(()))
    }

    /// `body.run()`, compiled with hardware FMA where these kernels allow it, else as built:
    /// for scalar code whose `f64::mul_add`s would otherwise be calls to the platform's `fma`
    /// (the same bits: one rounding, in hardware or in software).
    #[inline(always)]
    pub(crate) fn fused<B: Body>(self, body: B) -> B::Out {
        #[cfg(target_arch = "x86_64")]
        if self.fma {
            #[target_feature(enable = "fma")]
            fn fused<B: Body>(body: B) -> B::Out {
                body.run()
            }
            // SAFETY: `fma` is set only where the CPU has FMA (`detect`, `exactly`).
            return unsafe { fused(body) };
        }
        body.run()
    }

    /// Whether scalar code runs with hardware FMA.
    #[inline]
    pub(crate) fn fma(self) -> bool {
        self.fma
    }
}

/// A computation the dispatch compiles for a level: its `run` must be `#[inline(always)]`,
/// so that it is compiled inside the level's copy (a closure is not reliably inlined there).
pub(crate) trait Body {
    /// The result.
    type Out;
    /// The computation.
    fn run(self) -> Self::Out;
}

/// Proof that the CPU has AVX2 and FMA (made only by [`Kernels::avx2`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

/// Proof that the CPU has AVX-512 F, DQ and VL, and AVX2 and FMA (made only by
/// [`Kernels::avx512`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx512(());

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// `body.run()` compiled for AVX2 and FMA: portable code that the compiler vectorises
    /// four lanes wide.
    #[inline(always)]
    pub(crate) fn compiled<B: Body>(self, body: B) -> B::Out {
        #[target_feature(enable = "avx2,fma")]
        fn compiled<B: Body>(body: B) -> B::Out {
            body.run()
        }
        // SAFETY: the token exists only where the CPU has AVX2 and FMA.
        unsafe { compiled(body) }
    }
}

#[cfg(target_arch = "x86_64")]
impl Avx512 {
    /// `body.run()` compiled for AVX-512 F, DQ and VL.
    #[inline(always)]
    pub(crate) fn compiled<B: Body>(self, body: B) -> B::Out {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
        fn compiled<B: Body>(body: B) -> B::Out {
            body.run()
        }
        // SAFETY: the token exists only where the CPU has AVX-512 F, DQ and VL.
        unsafe { compiled(body) }
    }
}

/// `$vis fn $name(args) -> ret` calling `$body(args)` (an `#[inline(always)]` function)
/// compiled with hardware FMA where the process's kernels allow it, else as built.
macro_rules! with_fma {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),*) -> $ret:ty = $body:ident) => {
        $(#[$meta])*
        #[inline]
        $vis fn $name($($arg: $ty),*) -> $ret {
            #[cfg(target_arch = "x86_64")]
            if crate::simd::Kernels::detect().fma() {
                #[target_feature(enable = "fma")]
                fn fused($($arg: $ty),*) -> $ret {
                    $body($($arg),*)
                }
                // SAFETY: the process's kernels allow hardware FMA only where the CPU has it.
                #[allow(unsafe_code)]
                return unsafe { fused($($arg),*) };
            }
            $body($($arg),*)
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_parse_from_their_names_and_nothing_else() {
        for l in CpuLevel::ALL {
            assert_eq!(l.name().parse::<CpuLevel>().ok(), Some(l));
            assert_eq!(l.to_string(), l.name());
        }
        for bad in ["", "AVX2", "sse2", "avx-512", "auto"] {
            let e = bad.parse::<CpuLevel>().expect_err(bad).to_string();
            assert!(e.contains("portable, avx2 or avx512"), "{e}");
        }
    }

    /// The process level is one this CPU has, no wider than `SWARMIK_CPU` asks; `exactly`
    /// and `at_most` never exceed the CPU; the tokens follow the level.
    #[test]
    fn the_chosen_level_is_one_the_cpu_has() {
        let available = available_levels();
        assert_eq!(available[0], CpuLevel::Portable);
        let k = Kernels::detect();
        assert!(available.contains(&k.level()), "{k:?} not in {available:?}");
        if let Ok(Some(cap)) = requested_level() {
            assert!(k.level() <= cap, "{k:?} wider than SWARMIK_CPU={cap}");
        }
        for l in CpuLevel::ALL {
            match Kernels::exactly(l) {
                Some(e) => {
                    assert!(available.contains(&l));
                    assert_eq!(e.level(), l);
                    #[cfg(target_arch = "x86_64")]
                    assert_eq!(e.avx2().is_some(), l >= CpuLevel::Avx2);
                    #[cfg(target_arch = "x86_64")]
                    assert_eq!(e.avx512().is_some(), l >= CpuLevel::Avx512);
                }
                None => assert!(!available.contains(&l)),
            }
            assert!(k.at_most(l).level() <= l.min(k.level()));
        }
        let p = Kernels::portable();
        #[cfg(target_arch = "x86_64")]
        assert!(p.avx2().is_none() && p.avx512().is_none());
        struct Fma(f64);
        impl Body for Fma {
            type Out = f64;
            #[inline(always)]
            fn run(self) -> f64 {
                self.0.mul_add(3.0, 1.0)
            }
        }
        assert_eq!(p.fused(Fma(2.0)), 7.0);
        assert_eq!(k.fused(Fma(2.0)), 7.0);
    }

    /// Which vector levels this test run compares with the portable code (the kernel tests
    /// of the levels this CPU lacks are reported as ignored).
    #[test]
    fn report_the_levels_exercised() {
        let available = available_levels();
        eprintln!(
            "CPU levels exercised by the kernel tests: {}; process level: {}",
            available
                .iter()
                .map(|l| l.name())
                .collect::<Vec<_>>()
                .join(", "),
            level()
        );
        // What the build script found is what the CPU reports at run time (else the
        // ignored/not-ignored marks of the kernel tests would be wrong).
        assert_eq!(
            cfg!(swarmik_cpu_avx2),
            available.contains(&CpuLevel::Avx2),
            "build-time and run-time AVX2 differ: rebuild on this machine"
        );
        assert_eq!(
            cfg!(swarmik_cpu_avx512),
            available.contains(&CpuLevel::Avx512),
            "build-time and run-time AVX-512 differ: rebuild on this machine"
        );
    }
}
