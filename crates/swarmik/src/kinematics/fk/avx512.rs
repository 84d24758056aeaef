//! The AVX-512 kernel of [`BatchFk`]: two chunks (eight joint vectors) at once, every lane
//! array of both held in one 512-bit register.
//!
//! It performs exactly the IEEE-754 operations of the AVX2 kernel (`avx2.rs`) and of the
//! portable code, in the same order, so it gives the same bits; the unit test
//! `dispatched_and_portable_paths_agree_bit_for_bit` checks that. The frames it keeps are
//! stored as two [`PoseLanes`] (joint vectors 0–3 and 4–7), which the chunk visitors read
//! as two ordinary chunks.
//!
//! The only `unsafe` code is the load and store of lane arrays (valid `&[f64; 4]` and
//! `&[f64; 8]`), and [`BatchFk`] calls [`chunk`] only after checking that the CPU has
//! AVX-512 F and DQ.

#![allow(unsafe_code)]

use super::{BatchFk, From, LinkOp, PoseLanes, Step, L, LANES};
use crate::kinematics::sincos::{C, FRAC_2_PI, PIO2_HI, PIO2_LO, ROUND_MAGIC, S};
use std::arch::x86_64::*;

/// Joint vectors per AVX-512 chunk.
pub(super) const WIDE: usize = 2 * LANES;

/// Eight lanes.
pub(super) type L8 = [f64; WIDE];

/// `cos θ`, `sin θ` and `d` of one segment for the eight lanes of a wide chunk.
#[derive(Debug, Clone, Copy)]
pub(super) struct Joint8 {
    pub(super) c: L8,
    pub(super) s: L8,
    pub(super) d: L8,
}

/// The scratch space of the AVX-512 kernel.
#[derive(Debug, Clone)]
pub(super) struct Wide {
    /// Per joint: its values in the current wide chunk.
    pub(super) qt: Vec<L8>,
    /// Per segment: its joint lanes (constants for the fixed parts).
    pub(super) joints: Vec<Joint8>,
    /// Lanes 4–7 of the kept frames (lanes 0–3 are in `BatchFk::frames`).
    pub(super) frames_hi: Vec<PoseLanes>,
    /// Lanes 4–7 of the tooled end-effector poses.
    pub(super) ee_poses_hi: Vec<PoseLanes>,
}

impl Wide {
    /// Scratch space matching `fk`'s.
    pub(super) fn new(fk: &BatchFk) -> Wide {
        let joints = fk
            .joints
            .iter()
            .map(|j| Joint8 {
                c: [j.c[0]; WIDE],
                s: [j.s[0]; WIDE],
                d: [j.d[0]; WIDE],
            })
            .collect();
        Wide {
            qt: vec![[0.0; WIDE]; fk.dof],
            joints,
            frames_hi: fk.frames.clone(),
            ee_poses_hi: fk.ee_poses.clone(),
        }
    }
}

type V = __m512d;

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn ld(a: &L8) -> V {
    // SAFETY: `a` points to eight initialised f64 (unaligned loads are allowed).
    unsafe { _mm512_loadu_pd(a.as_ptr()) }
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn st(a: &mut L8, v: V) {
    // SAFETY: `a` points to eight writable f64 (unaligned stores are allowed).
    unsafe { _mm512_storeu_pd(a.as_mut_ptr(), v) }
}

/// Lanes 0–3 from `lo`, 4–7 from `hi`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn ld2(lo: &L, hi: &L) -> V {
    // SAFETY: `lo` and `hi` each point to four initialised f64.
    unsafe {
        let lo = _mm256_loadu_pd(lo.as_ptr());
        let hi = _mm256_loadu_pd(hi.as_ptr());
        _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(lo), hi)
    }
}

/// Lanes 0–3 of `v` into `lo`, 4–7 into `hi`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn st2(lo: &mut L, hi: &mut L, v: V) {
    // SAFETY: `lo` and `hi` each point to four writable f64.
    unsafe {
        _mm256_storeu_pd(lo.as_mut_ptr(), _mm512_castpd512_pd256(v));
        _mm256_storeu_pd(hi.as_mut_ptr(), _mm512_extractf64x4_pd::<1>(v));
    }
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn splat(x: f64) -> V {
    _mm512_set1_pd(x)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn add(a: V, b: V) -> V {
    _mm512_add_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn sub(a: V, b: V) -> V {
    _mm512_sub_pd(a, b)
}

#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn mul(a: V, b: V) -> V {
    _mm512_mul_pd(a, b)
}

/// `-v` (a flip of the sign bit, as Rust's negation).
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn neg(v: V) -> V {
    _mm512_xor_pd(v, splat(-0.0))
}

/// The AVX2 kernel's `sin_cos` on eight lanes: `(sin x, cos x)`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn sin_cos(x: V) -> (V, V) {
    let magic = splat(ROUND_MAGIC);
    let y = add(mul(x, splat(FRAC_2_PI)), magic);
    let kk = sub(y, magic);
    let r = sub(sub(x, mul(kk, splat(PIO2_HI))), mul(kk, splat(PIO2_LO)));
    let z = mul(r, r);
    let z2 = mul(z, z);
    let z4 = mul(z2, z2);
    let poly = |q: &[f64; 6]| {
        let lo = add(mul(splat(q[4]), z), splat(q[5]));
        let mid = mul(z2, add(mul(splat(q[2]), z), splat(q[3])));
        let hi = mul(z4, add(mul(splat(q[0]), z), splat(q[1])));
        add(add(lo, mid), hi)
    };
    let ps = poly(&S);
    let pc = poly(&C);
    let s = add(r, mul(mul(r, z), ps));
    let c = add(sub(splat(1.0), mul(splat(0.5), z)), mul(mul(z, z), pc));
    fix_quadrant(y, s, c)
}

/// The AVX2 kernel's `fix_quadrant` on eight lanes: a swap where bit 0 of the quadrant
/// (the low bits of `y`) is set, and sign flips from bits 1 of `k` and `k + 1`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn fix_quadrant(y: V, s: V, c: V) -> (V, V) {
    let yb = _mm512_castpd_si512(y);
    let one = _mm512_set1_epi64(1);
    let two = _mm512_set1_epi64(2);
    let odd = _mm512_test_epi64_mask(yb, one);
    let (sw, cw) = (
        _mm512_mask_blend_pd(odd, s, c),
        _mm512_mask_blend_pd(odd, c, s),
    );
    let sin_sign = _mm512_castsi512_pd(_mm512_slli_epi64::<62>(_mm512_and_si512(yb, two)));
    let cos_sign = _mm512_castsi512_pd(_mm512_slli_epi64::<62>(_mm512_and_si512(
        _mm512_add_epi64(yb, one),
        two,
    )));
    (_mm512_xor_pd(sw, sin_sign), _mm512_xor_pd(cw, cos_sign))
}

/// One frame row `(x, y, z | p)` for the eight lanes.
#[derive(Clone, Copy)]
struct Row {
    x: V,
    y: V,
    z: V,
    p: V,
}

type Rows = [Row; 3];

/// The rows of a pose whose lanes 0–3 are in `lo` and 4–7 in `hi`.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn load_rows(lo: &PoseLanes, hi: &PoseLanes) -> Rows {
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
fn store_rows(lo: &mut PoseLanes, hi: &mut PoseLanes, rows: &Rows) {
    for (i, r) in rows.iter().enumerate() {
        st2(&mut lo.r[0][i], &mut hi.r[0][i], r.x);
        st2(&mut lo.r[1][i], &mut hi.r[1][i], r.y);
        st2(&mut lo.r[2][i], &mut hi.r[2][i], r.z);
        st2(&mut lo.p[i], &mut hi.p[i], r.p);
    }
}

/// `x·v₀ + y·v₁ + z·v₂`, left to right.
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn comb(x: V, y: V, z: V, v: &[f64; 3]) -> V {
    add(
        add(mul(x, splat(v[0])), mul(y, splat(v[1]))),
        mul(z, splat(v[2])),
    )
}

/// `fk::apply` (a macro, for the reason given in `avx2.rs`).
macro_rules! apply {
    ($rows:expr, $op:expr) => {
        match *$op {
            LinkOp::Identity => {}
            LinkOp::Tx { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    r.p = add(r.p, mul(a, r.x));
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
                    r.p = add(r.p, mul(a, r.x));
                    (r.y, r.z) = (r.z, neg(r.y));
                }
            }
            LinkOp::TxRxNeg { a } => {
                let a = splat(a);
                for r in $rows.iter_mut() {
                    r.p = add(r.p, mul(a, r.x));
                    (r.y, r.z) = (neg(r.z), r.y);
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

/// `fk::chain` for the eight lanes at once; kept frames go to `frames` (lanes 0–3) and
/// `frames_hi` (lanes 4–7).
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn chain(
    steps: &[Step],
    joints: &[Joint8],
    base: &PoseLanes,
    frames: &mut [PoseLanes],
    frames_hi: &mut [PoseLanes],
) {
    let mut cur = load_rows(base, base);
    for ((i, step), jl) in steps.iter().enumerate().zip(joints) {
        match step.from {
            From::Running => {}
            From::Base => cur = load_rows(base, base),
            From::Stored(p) => cur = load_rows(&frames[p], &frames_hi[p]),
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
            store_rows(&mut frames[i], &mut frames_hi[i], &cur);
        }
    }
}

/// The chunk's joint values joint-major (lanes `m..` repeat lane 0, so stay finite).
#[inline]
#[target_feature(enable = "avx512f,avx512dq")]
fn transpose(chunk: &[f64], dof: usize, m: usize, qt: &mut [L8]) {
    for l in 0..WIDE {
        let row = if l < m {
            &chunk[l * dof..][..dof]
        } else {
            &chunk[..dof]
        };
        for (t, &q) in qt.iter_mut().zip(row) {
            t[l] = q;
        }
    }
}

/// [`BatchFk`]'s phases for the `m` (`LANES < m ≤ 8`) joint vectors of `chunk`, on
/// AVX-512: lanes 0–3 of the kept frames and tooled poses land where the other kernels put
/// them, lanes 4–7 in `wide`.
#[target_feature(enable = "avx512f,avx512dq")]
pub(super) fn chunk(fk: &mut BatchFk, wide: &mut Wide, chunk: &[f64], m: usize) {
    transpose(chunk, fk.dof, m, &mut wide.qt);
    for &(seg, j, theta) in &fk.revolute {
        let (s, c) = sin_cos(add(ld(&wide.qt[j]), splat(theta)));
        let jl = &mut wide.joints[seg];
        st(&mut jl.s, s);
        st(&mut jl.c, c);
    }
    for &(seg, j, d) in &fk.prismatic {
        let v = add(ld(&wide.qt[j]), splat(d));
        st(&mut wide.joints[seg].d, v);
    }
    chain(
        &fk.steps,
        &wide.joints,
        &fk.base,
        &mut fk.frames,
        &mut wide.frames_hi,
    );
    fk.apply_tools();
    for ((seg, tool), pose) in fk.ees.iter().zip(wide.ee_poses_hi.iter_mut()) {
        if let Some(t) = tool {
            *pose = wide.frames_hi[*seg].compose(t);
        }
    }
}
