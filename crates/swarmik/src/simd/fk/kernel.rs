//! The body of [`BatchFk`]'s vector chunk kernels, written once over the operations of
//! `simd/x86.rs` (`x4`: AVX2, `avx2.rs`; `x8`: AVX-512, `avx512.rs`).
//!
//! The body performs exactly the IEEE-754 operations of the portable code in `fk.rs` and
//! `sincos.rs`, in the same order (the same products, sums, fused multiply-adds and sign
//! flips), so every kernel gives the same bits; the unit tests `avx2_kernel_agrees_bit_for_bit`
//! and `avx512_kernel_agrees_bit_for_bit` (`kinematics/fk.rs`) check that. Writing it with
//! explicit intrinsics keeps the three frame rows in registers, which the compiler does not
//! manage reliably from the portable lane loops.
//!
//! [`BatchFk`]: crate::kinematics::BatchFk

/// The sine/cosine constants of `sincos`, each in all `N` lanes (the last two unused): read
/// from memory as full register operands (the compiler would otherwise broadcast each from
/// 8 bytes inside the loop).
pub(super) fn sin_cos_constants<const N: usize>() -> SinCosK<N> {
    use crate::kinematics::sincos::{C, FRAC_8_PI, PIO8_HI, PIO8_LO, ROUND_MAGIC, S};
    let v = [
        FRAC_8_PI,
        ROUND_MAGIC,
        PIO8_HI,
        PIO8_LO,
        S[0],
        S[1],
        S[2],
        S[3],
        S[4],
        C[0],
        C[1],
        C[2],
        C[3],
        C[4],
        0.0,
        0.0,
    ];
    SinCosK(v.map(|v| [v; N]))
}

/// The sine/cosine constants, on a cache-line boundary (each is one full-register load).
#[derive(Debug, Clone)]
#[repr(align(64))]
pub(crate) struct SinCosK<const N: usize>(pub(super) [[f64; N]; 16]);

/// `fk::apply` on rows of vectors (a macro, so that it is always inlined: a
/// `#[target_feature]` function cannot be `#[inline(always)]`, and a call would move the
/// rows through memory).
macro_rules! apply {
    ($rows:expr, $op:expr) => {
        match *$op {
            LinkOp::Identity => {}
            LinkOp::Tx { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    r.p = fma(a, r.x, r.p);
                }
            }
            LinkOp::RxPos => {
                for r in $rows.iter_mut() {
                    (r.y, r.z) = (r.z, neg(r.y));
                }
            }
            LinkOp::RxNeg => {
                for r in $rows.iter_mut() {
                    (r.y, r.z) = (neg(r.z), r.y);
                }
            }
            LinkOp::TxRxPos { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    r.p = fma(a, r.x, r.p);
                    (r.y, r.z) = (r.z, neg(r.y));
                }
            }
            LinkOp::TxRxNeg { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    r.p = fma(a, r.x, r.p);
                    (r.y, r.z) = (neg(r.z), r.y);
                }
            }
            LinkOp::TxRx { a, ca, sa } => {
                let (a, ca, sa) = (splat(a), splat(ca), splat(sa));
                for r in $rows.iter_mut() {
                    let (x, y, z) = (r.x, r.y, r.z);
                    r.y = fma(ca, y, mul(sa, z));
                    r.z = fnma(sa, y, mul(ca, z));
                    r.p = fma(a, x, r.p);
                }
            }
            LinkOp::General(ref g) => {
                for r in $rows.iter_mut() {
                    let (x, y, z) = (r.x, r.y, r.z);
                    r.x = comb(x, y, z, &g.x);
                    r.y = comb(x, y, z, &g.y);
                    r.z = comb(x, y, z, &g.z);
                    r.p = add(r.p, comb(x, y, z, &g.p));
                }
            }
        }
    };
}

/// The kernel body for the `simd` module in scope, compiled for `$feature`. The module
/// provides `Frames` (where kept frames live) with `load_base`, `load_frame` and
/// `store_frame`.
macro_rules! lane_kernel {
    ($feature:literal) => {
        /// One frame row `(x, y, z | p)` for every lane.
        #[derive(Clone, Copy)]
        struct Row {
            x: V,
            y: V,
            z: V,
            p: V,
        }

        type Rows = [Row; 3];

        /// `sincos::sin_cos_lanes` on one register: `(sin x, cos x)`; `k` from
        /// `kernel::sin_cos_constants`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn sin_cos(x: V, k: &[[f64; WIDTH]; 16]) -> (V, V) {
            use crate::kinematics::sincos::{COS16, SIN16};
            let magic = ld(&k[1]);
            let y = fma(x, ld(&k[0]), magic);
            let kk = sub(y, magic);
            let r = fnma(kk, ld(&k[3]), fnma(kk, ld(&k[2]), x));
            let z = mul(r, r);
            let horner = |q: &[[f64; WIDTH]]| {
                let p = fma(ld(&q[4]), z, ld(&q[3]));
                let p = fma(p, z, ld(&q[2]));
                let p = fma(p, z, ld(&q[1]));
                fma(p, z, ld(&q[0]))
            };
            let sr = fma(mul(r, z), horner(&k[4..9]), r);
            let cr = fma(z, horner(&k[9..14]), splat(1.0));
            let (sk, ck) = (lookup16(&SIN16, y), lookup16(&COS16, y));
            (fma(sk, cr, mul(ck, sr)), fnma(sk, sr, mul(ck, cr)))
        }

        /// `x·v₀ + y·v₁ + z·v₂`, left to right.
        #[inline]
        #[target_feature(enable = $feature)]
        fn comb(x: V, y: V, z: V, v: &[f64; 3]) -> V {
            add(
                add(mul(x, splat(v[0])), mul(y, splat(v[1]))),
                mul(z, splat(v[2])),
            )
        }

        /// Phase 2, `fk::chain` for every lane at once, parents first; kept frames go to
        /// `frames`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn chain(steps: &[Step], joints: &[Joint], base: &PoseLanes, frames: &mut Frames<'_>) {
            let mut cur = load_base(base);
            for ((i, step), jl) in steps.iter().enumerate().zip(joints) {
                match step.from {
                    From::Running => {}
                    From::Base => cur = load_base(base),
                    From::Stored(p) => cur = load_frame(frames, p),
                }
                apply!(cur, &step.pre);
                let (c, s) = (ld(&jl.c), ld(&jl.s));
                for r in cur.iter_mut() {
                    let (x, y) = (r.x, r.y);
                    r.x = fma(c, x, mul(s, y));
                    r.y = fnma(s, x, mul(c, y));
                }
                if step.with_d {
                    let d = ld(&jl.d);
                    for r in cur.iter_mut() {
                        r.p = fma(d, r.z, r.p);
                    }
                }
                apply!(cur, &step.post);
                if step.keep {
                    store_frame(frames, i, &cur);
                }
            }
        }
    };
}
