//! The vector kernels and the CPU dispatch: every intrinsic and every CPU-feature check of
//! the crate lives in this module.
//!
//! swarmik is built for baseline x86-64. Its hot loops also exist compiled for wider
//! instruction sets, and one [`CpuLevel`] is chosen for each batch FK, objective and swarm
//! run when it is made (a `Kernels` value, kept for its lifetime), never per call:
//!
//! | kernel | AVX2 + FMA | AVX-512 F, DQ, VL | portable twin |
//! |---|---|---|---|
//! | batch FK chunk (`fk`) | 4 joint vectors, intrinsics | 8, intrinsics | `BatchFk::chunk` |
//! | IK fitness of a chunk, with `atan2` (`fitness`, `atan2`) | 4 lanes | 8 lanes | `PoseObjective::chunk_fitness_lanes`, `kinematics::atan2` |
//! | swarm clamp/reflect move (`swarm_move`) | the portable loop compiled for AVX2 | compiled for AVX-512 | `Tiles::move_loop` |
//! | bulk ChaCha8 words (`chacha8`) | — | 16 blocks per pass | `rand_chacha`'s `fill`, reordered |
//! | scalar FK, `sin_cos`, `atan2`, pose errors | compiled with hardware FMA | same | software `fma` |
//!
//! Every fast kernel performs the IEEE-754 operations of its portable twin in the same order
//! (fused multiply-adds exactly where the portable code calls `f64::mul_add`, and nowhere
//! else: Rust never fuses on its own; the ChaCha8 words are integer arithmetic), so each
//! level gives the same bits. The unit tests beside each kernel compare it with its twin at
//! every level the CPU has, and `tests/cpu_levels.rs` of the command-line crate compares
//! whole solves across levels.
//!
//! The level is the widest the CPU has, capped by the environment variable `SWARMIK_CPU`
//! (`portable`, `avx2` or `avx512`; read once per process): a CPU without AVX-512 runs
//! `avx512` as `avx2`. [`level`] is the level in use, [`available_levels`] the ones this CPU
//! has.

#[macro_use]
mod dispatch;
pub(crate) mod aligned;
pub(crate) mod atan2;
#[cfg(target_arch = "x86_64")]
pub(crate) mod chacha8;
pub(crate) mod fitness;
pub(crate) mod fk;
pub(crate) mod swarm_move;
#[cfg(target_arch = "x86_64")]
mod x86;

pub use dispatch::{available_levels, level, requested_level, CpuLevel};
#[cfg(target_arch = "x86_64")]
pub(crate) use dispatch::{Avx2, Avx512};
pub(crate) use dispatch::{Body, Kernels};
