//! Thin wrappers over the x86-64 vector intrinsics of the run-time-chosen kernels, with the
//! same names for both widths: [`x4`] (AVX2, four `f64` per `__m256d`) and [`x8`] (AVX-512 F
//! and DQ, eight per `__m512d`). A kernel body written once in terms of these names (a
//! `macro_rules!` body, see `atan2.rs`, `fk/kernel.rs`, `fitness.rs`)
//! compiles for either width, and both perform the same IEEE-754 operations as the portable
//! code (`fma`, `fnma` where it calls `f64::mul_add`, and nowhere else).
//!
//! Each wrapper is a safe `#[target_feature]` function: callable without `unsafe` from code
//! compiled for the same features, which is where the kernels call them. The only `unsafe`
//! code is the loads and stores of lane arrays, which point to valid, initialised `f64`.

#![allow(unsafe_code)]

/// AVX2: four lanes per register; a mask is a vector whose lanes are all ones or all zeros
/// (the blends read only the sign bit).
pub(crate) mod x4 {
    use std::arch::x86_64::*;

    /// Lanes per register.
    pub(crate) const WIDTH: usize = 4;
    /// Four `f64`.
    pub(crate) type V = __m256d;
    /// A lane mask.
    pub(crate) type Mask = __m256d;

    /// `v` in every lane.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn splat(v: f64) -> V {
        _mm256_set1_pd(v)
    }

    /// Loads four lanes.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn ld(a: &[f64; WIDTH]) -> V {
        // SAFETY: `a` points to four initialised f64 (unaligned loads are allowed).
        unsafe { _mm256_loadu_pd(a.as_ptr()) }
    }

    /// Stores four lanes.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn st(a: &mut [f64; WIDTH], v: V) {
        // SAFETY: `a` points to four writable f64 (unaligned stores are allowed).
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) }
    }

    /// `a + b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn add(a: V, b: V) -> V {
        _mm256_add_pd(a, b)
    }

    /// `a − b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn sub(a: V, b: V) -> V {
        _mm256_sub_pd(a, b)
    }

    /// `a · b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn mul(a: V, b: V) -> V {
        _mm256_mul_pd(a, b)
    }

    /// `a·b + c`, rounded once.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn fma(a: V, b: V, c: V) -> V {
        _mm256_fmadd_pd(a, b, c)
    }

    /// `c − a·b`, rounded once.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn fnma(a: V, b: V, c: V) -> V {
        _mm256_fnmadd_pd(a, b, c)
    }

    /// `a / b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn div(a: V, b: V) -> V {
        _mm256_div_pd(a, b)
    }

    /// `√a`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn sqrt(a: V) -> V {
        _mm256_sqrt_pd(a)
    }

    /// `−v` (a flip of the sign bit, as Rust's negation).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn neg(v: V) -> V {
        _mm256_xor_pd(v, splat(-0.0))
    }

    /// `|v|` (the sign bit cleared).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn abs(v: V) -> V {
        _mm256_andnot_pd(splat(-0.0), v)
    }

    /// `v` with its sign bit flipped where `s`'s is set.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn flip_sign_by(v: V, s: V) -> V {
        _mm256_xor_pd(v, _mm256_and_pd(s, splat(-0.0)))
    }

    /// `v` with the sign of `s` (`f64::copysign`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn copysign(v: V, s: V) -> V {
        let sign = splat(-0.0);
        _mm256_or_pd(_mm256_andnot_pd(sign, v), _mm256_and_pd(s, sign))
    }

    /// `if m { a } else { b }`, lane by lane.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn select(m: Mask, a: V, b: V) -> V {
        _mm256_blendv_pd(b, a, m)
    }

    /// `a ≤ b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn le(a: V, b: V) -> Mask {
        _mm256_cmp_pd::<_CMP_LE_OQ>(a, b)
    }

    /// `a ≥ b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn ge(a: V, b: V) -> Mask {
        _mm256_cmp_pd::<_CMP_GE_OQ>(a, b)
    }

    /// `a = b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn eq(a: V, b: V) -> Mask {
        _mm256_cmp_pd::<_CMP_EQ_OQ>(a, b)
    }

    /// Either of `a`, `b` is NaN.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn unordered(a: V, b: V) -> Mask {
        _mm256_cmp_pd::<_CMP_UNORD_Q>(a, b)
    }

    /// The lanes where `v`'s sign bit is set.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn sign_set(v: V) -> Mask {
        // `select` reads only the sign bit of its mask.
        v
    }

    /// `a ∧ b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn and(a: Mask, b: Mask) -> Mask {
        _mm256_and_pd(a, b)
    }

    /// `a ∨ b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn or(a: Mask, b: Mask) -> Mask {
        _mm256_or_pd(a, b)
    }

    /// `¬a ∧ b`.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn and_not(a: Mask, b: Mask) -> Mask {
        _mm256_andnot_pd(a, b)
    }

    /// `table[k mod 16]` in each lane, `k` in the four low bits of `y`'s bits (`sincos`'s
    /// rounded multiple of π/8): a gather, its indices masked to the table.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub(crate) fn lookup16(table: &[f64; 16], y: V) -> V {
        let i = _mm256_and_si256(_mm256_castpd_si256(y), _mm256_set1_epi64x(15));
        // SAFETY: every index is in 0..16, inside `table`.
        unsafe { _mm256_i64gather_pd::<8>(table.as_ptr(), i) }
    }
}

/// AVX-512 F and DQ: eight lanes per register; a mask is a `__mmask8`.
pub(crate) mod x8 {
    use std::arch::x86_64::*;

    /// Lanes per register.
    pub(crate) const WIDTH: usize = 8;
    /// Eight `f64`.
    pub(crate) type V = __m512d;
    /// A lane mask.
    pub(crate) type Mask = __mmask8;

    /// `v` in every lane.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn splat(v: f64) -> V {
        _mm512_set1_pd(v)
    }

    /// Loads eight lanes.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn ld(a: &[f64; WIDTH]) -> V {
        // SAFETY: `a` points to eight initialised f64 (unaligned loads are allowed).
        unsafe { _mm512_loadu_pd(a.as_ptr()) }
    }

    /// Stores eight lanes.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn st(a: &mut [f64; WIDTH], v: V) {
        // SAFETY: `a` points to eight writable f64 (unaligned stores are allowed).
        unsafe { _mm512_storeu_pd(a.as_mut_ptr(), v) }
    }

    /// Lanes 0–3 from `lo`, 4–7 from `hi`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn ld2(lo: &[f64; 4], hi: &[f64; 4]) -> V {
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
    pub(crate) fn st2(lo: &mut [f64; 4], hi: &mut [f64; 4], v: V) {
        // SAFETY: `lo` and `hi` each point to four writable f64.
        unsafe {
            _mm256_storeu_pd(lo.as_mut_ptr(), _mm512_castpd512_pd256(v));
            _mm256_storeu_pd(hi.as_mut_ptr(), _mm512_extractf64x4_pd::<1>(v));
        }
    }

    /// `a + b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn add(a: V, b: V) -> V {
        _mm512_add_pd(a, b)
    }

    /// `a − b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn sub(a: V, b: V) -> V {
        _mm512_sub_pd(a, b)
    }

    /// `a · b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn mul(a: V, b: V) -> V {
        _mm512_mul_pd(a, b)
    }

    /// `a·b + c`, rounded once.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn fma(a: V, b: V, c: V) -> V {
        _mm512_fmadd_pd(a, b, c)
    }

    /// `c − a·b`, rounded once.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn fnma(a: V, b: V, c: V) -> V {
        _mm512_fnmadd_pd(a, b, c)
    }

    /// `a / b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn div(a: V, b: V) -> V {
        _mm512_div_pd(a, b)
    }

    /// `√a`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn sqrt(a: V) -> V {
        _mm512_sqrt_pd(a)
    }

    /// `−v` (a flip of the sign bit, as Rust's negation).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn neg(v: V) -> V {
        _mm512_xor_pd(v, splat(-0.0))
    }

    /// `|v|` (the sign bit cleared).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn abs(v: V) -> V {
        _mm512_andnot_pd(splat(-0.0), v)
    }

    /// `v` with its sign bit flipped where `s`'s is set.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn flip_sign_by(v: V, s: V) -> V {
        _mm512_xor_pd(v, _mm512_and_pd(s, splat(-0.0)))
    }

    /// `v` with the sign of `s` (`f64::copysign`).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn copysign(v: V, s: V) -> V {
        let sign = splat(-0.0);
        _mm512_or_pd(_mm512_andnot_pd(sign, v), _mm512_and_pd(s, sign))
    }

    /// `if m { a } else { b }`, lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn select(m: Mask, a: V, b: V) -> V {
        _mm512_mask_blend_pd(m, b, a)
    }

    /// `a ≤ b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn le(a: V, b: V) -> Mask {
        _mm512_cmp_pd_mask::<_CMP_LE_OQ>(a, b)
    }

    /// `a ≥ b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn ge(a: V, b: V) -> Mask {
        _mm512_cmp_pd_mask::<_CMP_GE_OQ>(a, b)
    }

    /// `a = b` (false if either is NaN).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn eq(a: V, b: V) -> Mask {
        _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(a, b)
    }

    /// Either of `a`, `b` is NaN.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn unordered(a: V, b: V) -> Mask {
        _mm512_cmp_pd_mask::<_CMP_UNORD_Q>(a, b)
    }

    /// The lanes where `v`'s sign bit is set.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn sign_set(v: V) -> Mask {
        _mm512_movepi64_mask(_mm512_castpd_si512(v))
    }

    /// `a ∧ b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn and(a: Mask, b: Mask) -> Mask {
        a & b
    }

    /// `a ∨ b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn or(a: Mask, b: Mask) -> Mask {
        a | b
    }

    /// `¬a ∧ b`.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn and_not(a: Mask, b: Mask) -> Mask {
        !a & b
    }

    /// Eight offsets into a slice, for [`Offsets::gather`].
    #[derive(Clone, Copy)]
    pub(crate) struct Offsets {
        idx: __m512i,
        max: usize,
    }

    impl Offsets {
        /// The offsets `o` (each below `i64::MAX`).
        #[inline]
        #[target_feature(enable = "avx512f,avx512dq")]
        pub(crate) fn new(o: [usize; WIDTH]) -> Offsets {
            let max = o.iter().copied().max().unwrap_or(0);
            let o = o.map(|v| v as i64);
            let idx = _mm512_set_epi64(o[7], o[6], o[5], o[4], o[3], o[2], o[1], o[0]);
            Offsets { idx, max }
        }

        /// Lane `l` = `base[o_l]`, in one gather. Panics if an offset is outside `base`.
        #[inline]
        #[target_feature(enable = "avx512f,avx512dq")]
        pub(crate) fn gather(&self, base: &[f64]) -> V {
            assert!(self.max < base.len(), "gather offset outside the slice");
            // SAFETY: every offset is at most `max`, which is below `base.len()`, so each
            // lane reads an initialised f64 of `base`.
            unsafe { _mm512_i64gather_pd::<8>(self.idx, base.as_ptr()) }
        }
    }

    /// `table[k mod 16]` in each lane, `k` in the four low bits of `y`'s bits: the table
    /// is two registers and the read one two-source permute (which uses only those bits).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn lookup16(table: &[f64; 16], y: V) -> V {
        let lo: [f64; WIDTH] = std::array::from_fn(|i| table[i]);
        let hi: [f64; WIDTH] = std::array::from_fn(|i| table[WIDTH + i]);
        _mm512_permutex2var_pd(ld(&lo), _mm512_castpd_si512(y), ld(&hi))
    }
}
