//! The AVX2 kernel of [`BatchFk`]: one chunk of [`LANES`] joint vectors, with every lane
//! array held in one 256-bit register.
//!
//! It performs exactly the IEEE-754 operations of the portable code in `fk.rs` and
//! `sincos.rs`, in the same order (the same products, sums and sign flips, no fused
//! multiply-add), so it gives the same bits; the unit test
//! `dispatched_and_portable_paths_agree_bit_for_bit` checks that. Writing it with explicit
//! intrinsics keeps the three frame rows in registers, which the compiler does not manage
//! reliably from the portable lane loops.
//!
//! The only `unsafe` code is the load and store of a lane array (a valid `&[f64; 4]`), and
//! [`BatchFk`] calls [`chunk`] only after checking that the CPU has AVX2.

#![allow(unsafe_code)]

use super::{transpose, BatchFk, Frame, From, JointLanes, LinkOp, PoseLanes, Step, L, LANES};
use crate::kinematics::sincos::{C, FRAC_2_PI, PIO2_HI, PIO2_LO, ROUND_MAGIC, S};
use std::arch::x86_64::*;

/// Loads a lane array.
#[inline]
#[target_feature(enable = "avx2")]
fn ld(a: &L) -> __m256d {
    // SAFETY: `a` points to four initialised, readable f64 (unaligned loads are allowed).
    unsafe { _mm256_loadu_pd(a.as_ptr()) }
}

/// Stores a lane array.
#[inline]
#[target_feature(enable = "avx2")]
fn st(a: &mut L, v: __m256d) {
    // SAFETY: `a` points to four writable f64 (unaligned stores are allowed).
    unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) }
}

#[inline]
#[target_feature(enable = "avx2")]
fn splat(x: f64) -> __m256d {
    _mm256_set1_pd(x)
}

#[inline]
#[target_feature(enable = "avx2")]
fn add(a: __m256d, b: __m256d) -> __m256d {
    _mm256_add_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn sub(a: __m256d, b: __m256d) -> __m256d {
    _mm256_sub_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx2")]
fn mul(a: __m256d, b: __m256d) -> __m256d {
    _mm256_mul_pd(a, b)
}

/// `-v` (a flip of the sign bit, as Rust's negation).
#[inline]
#[target_feature(enable = "avx2")]
fn neg(v: __m256d) -> __m256d {
    _mm256_xor_pd(v, _mm256_set1_pd(-0.0))
}

/// The constants of `sincos`, each in all four lanes: read from memory as full 256-bit
/// operands (the compiler would otherwise broadcast each from 8 bytes inside the loop).
pub(super) fn sin_cos_constants() -> [L; 16] {
    let mut k = [[0.0; 4]; 16];
    let v = [
        FRAC_2_PI,
        ROUND_MAGIC,
        PIO2_HI,
        PIO2_LO,
        S[0],
        S[1],
        S[2],
        S[3],
        S[4],
        S[5],
        C[0],
        C[1],
        C[2],
        C[3],
        C[4],
        C[5],
    ];
    for (k, v) in k.iter_mut().zip(v) {
        *k = [v; 4];
    }
    k
}

/// `sincos::sin_cos_lanes` on one register: `(sin x, cos x)`; `k` from
/// [`sin_cos_constants`].
#[inline]
#[target_feature(enable = "avx2")]
fn sin_cos(x: __m256d, k: &[L; 16]) -> (__m256d, __m256d) {
    let magic = ld(&k[1]);
    let y = add(mul(x, ld(&k[0])), magic);
    let kk = sub(y, magic);
    let r = sub(sub(x, mul(kk, ld(&k[2]))), mul(kk, ld(&k[3])));
    let z = mul(r, r);
    let z2 = mul(z, z);
    let z4 = mul(z2, z2);
    let poly = |q: &[L]| {
        let lo = add(mul(ld(&q[4]), z), ld(&q[5]));
        let mid = mul(z2, add(mul(ld(&q[2]), z), ld(&q[3])));
        let hi = mul(z4, add(mul(ld(&q[0]), z), ld(&q[1])));
        add(add(lo, mid), hi)
    };
    let ps = poly(&k[4..10]);
    let pc = poly(&k[10..16]);
    let s = add(r, mul(mul(r, z), ps));
    let c = add(sub(splat(1.0), mul(splat(0.5), z)), mul(mul(z, z), pc));
    fix_quadrant(y, s, c)
}

/// `sincos::fix_quadrant` on the bits of `y`, `s` and `c`.
#[inline]
#[target_feature(enable = "avx2")]
fn fix_quadrant(y: __m256d, s: __m256d, c: __m256d) -> (__m256d, __m256d) {
    let yb = _mm256_castpd_si256(y);
    // Bit 0 of `k` moved to the sign bit selects the swap (the blend reads only that bit).
    let odd = _mm256_castsi256_pd(_mm256_slli_epi64::<63>(yb));
    let (sw, cw) = (_mm256_blendv_pd(s, c, odd), _mm256_blendv_pd(c, s, odd));
    let one = _mm256_set1_epi64x(1);
    let two = _mm256_set1_epi64x(2);
    let sin_sign = _mm256_castsi256_pd(_mm256_slli_epi64::<62>(_mm256_and_si256(yb, two)));
    let cos_sign = _mm256_castsi256_pd(_mm256_slli_epi64::<62>(_mm256_and_si256(
        _mm256_add_epi64(yb, one),
        two,
    )));
    (_mm256_xor_pd(sw, sin_sign), _mm256_xor_pd(cw, cos_sign))
}

/// One frame row `(x, y, z | p)` for the four lanes.
#[derive(Clone, Copy)]
struct Row {
    x: __m256d,
    y: __m256d,
    z: __m256d,
    p: __m256d,
}

type Rows = [Row; 3];

#[inline]
#[target_feature(enable = "avx2")]
fn load_rows(f: &PoseLanes) -> Rows {
    let row = |i: usize| Row {
        x: ld(&f.r[0][i]),
        y: ld(&f.r[1][i]),
        z: ld(&f.r[2][i]),
        p: ld(&f.p[i]),
    };
    [row(0), row(1), row(2)]
}

#[inline]
#[target_feature(enable = "avx2")]
fn store_rows(f: &mut PoseLanes, rows: &Rows) {
    for (i, r) in rows.iter().enumerate() {
        st(&mut f.r[0][i], r.x);
        st(&mut f.r[1][i], r.y);
        st(&mut f.r[2][i], r.z);
        st(&mut f.p[i], r.p);
    }
}

/// `RowLanes::trans_x`.
#[inline]
#[target_feature(enable = "avx2")]
fn trans_x(r: &mut Row, a: __m256d) {
    r.p = add(r.p, mul(a, r.x));
}

/// `RowLanes::quarter_pos`.
#[inline]
#[target_feature(enable = "avx2")]
fn quarter_pos(r: &mut Row) {
    (r.y, r.z) = (r.z, neg(r.y));
}

/// `RowLanes::quarter_neg`.
#[inline]
#[target_feature(enable = "avx2")]
fn quarter_neg(r: &mut Row) {
    (r.y, r.z) = (neg(r.z), r.y);
}

/// `fk::apply` (a macro, so that it is always inlined: a `#[target_feature]` function
/// cannot be `#[inline(always)]`, and a call would move the rows through memory).
macro_rules! apply {
    ($rows:expr, $op:expr) => {
        match *$op {
            LinkOp::Identity => {}
            LinkOp::Tx { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    trans_x(r, a);
                }
            }
            LinkOp::RxPos => {
                for r in $rows.iter_mut() {
                    quarter_pos(r);
                }
            }
            LinkOp::RxNeg => {
                for r in $rows.iter_mut() {
                    quarter_neg(r);
                }
            }
            LinkOp::TxRxPos { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    trans_x(r, a);
                    quarter_pos(r);
                }
            }
            LinkOp::TxRxNeg { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    trans_x(r, a);
                    quarter_neg(r);
                }
            }
            LinkOp::TxRx { a, ca, sa } => {
                let (a, ca, sa) = (splat(a), splat(ca), splat(sa));
                for r in $rows.iter_mut() {
                    let (x, y, z) = (r.x, r.y, r.z);
                    r.y = add(mul(ca, y), mul(sa, z));
                    r.z = sub(mul(ca, z), mul(sa, y));
                    r.p = add(r.p, mul(a, x));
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

/// `x·v₀ + y·v₁ + z·v₂`, left to right.
#[inline]
#[target_feature(enable = "avx2")]
fn comb(x: __m256d, y: __m256d, z: __m256d, v: &[f64; 3]) -> __m256d {
    add(
        add(mul(x, splat(v[0])), mul(y, splat(v[1]))),
        mul(z, splat(v[2])),
    )
}

/// `fk::chain` for the four lanes at once.
#[inline]
#[target_feature(enable = "avx2")]
fn chain(steps: &[Step], joints: &[JointLanes], base: &PoseLanes, frames: &mut [PoseLanes]) {
    let mut cur = load_rows(base);
    for ((i, step), jl) in steps.iter().enumerate().zip(joints) {
        match step.from {
            From::Running => {}
            From::Base => cur = load_rows(base),
            From::Stored(p) => cur = load_rows(&frames[p]),
        }
        apply!(cur, &step.pre);
        let (c, s) = (ld(&jl.c), ld(&jl.s));
        for r in cur.iter_mut() {
            let (x, y) = (r.x, r.y);
            r.x = add(mul(c, x), mul(s, y));
            r.y = sub(mul(c, y), mul(s, x));
        }
        if step.with_d {
            let d = ld(&jl.d);
            for r in cur.iter_mut() {
                r.p = add(r.p, mul(d, r.z));
            }
        }
        apply!(cur, &step.post);
        if step.keep {
            store_rows(&mut frames[i], &cur);
        }
    }
}

/// Lane `l` of `pose` into `out[l]` for the four lanes: the twelve lane arrays (the
/// values of a [`Frame`] in field order) are transposed in 4×4 blocks by register shuffles.
#[inline]
#[target_feature(enable = "avx2")]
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
#[target_feature(enable = "avx2")]
pub(super) fn chunk(fk: &mut BatchFk, chunk: &[f64], m: usize) {
    debug_assert_eq!(LANES, 4);
    transpose(chunk, fk.dof, m, &mut fk.qt);
    for &(seg, j, theta) in &fk.revolute {
        let (s, c) = sin_cos(add(ld(&fk.qt[j]), splat(theta)), &fk.sin_cos_k);
        let jl = &mut fk.joints[seg];
        st(&mut jl.s, s);
        st(&mut jl.c, c);
    }
    for &(seg, j, d) in &fk.prismatic {
        let v = add(ld(&fk.qt[j]), splat(d));
        st(&mut fk.joints[seg].d, v);
    }
    chain(&fk.steps, &fk.joints, &fk.base, &mut fk.frames);
    fk.apply_tools();
}
