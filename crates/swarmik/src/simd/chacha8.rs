//! The bulk ChaCha8 words of `pso/words.rs` on AVX-512: eight or sixteen ChaCha8 blocks side
//! by side, one per 32-bit lane, written straight in the fill's lane order. ChaCha8 is a
//! fixed function of (key, stream, block counter), and its portable twin is `rand_chacha`'s
//! own `fill`, reordered (`RunRng::words`); the unit tests of `pso/words.rs` compare both with
//! the generator's `next_u32`s.

#![allow(unsafe_code)]

use super::Avx512;
use crate::pso::words::{UNIT_BLOCKS, UNIT_WORDS};
use std::arch::x86_64::*;

/// `units` units of eight ChaCha8 blocks each from block `first` on, in lane order, into
/// `out` (at least `128·units` words; panics if shorter).
#[inline(always)]
pub(crate) fn units(
    _: Avx512,
    key: &[u32; 8],
    stream: u64,
    first: u64,
    units: usize,
    out: &mut [u32],
) {
    // SAFETY: the token proves the CPU has AVX-512 F and VL.
    unsafe { units_avx512(key, stream, first, units, out) }
}

/// "expand 32-byte k".
const SIGMA: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

/// One pass of the ChaCha8 block function over `$lanes` blocks, one per 32-bit lane of
/// the register type of `$add`, `$xor`, `$rol`, `$set1`, `$load`: the blocks
/// `first + $base + l`. Evaluates to the sixteen state words after the feed-forward.
macro_rules! pass {
    ($lanes:literal, $key:expr, $stream:expr, $first:expr, $base:expr,
     $add:ident, $xor:ident, $rol:ident, $set1:ident, $load:ident) => {{
        let mut input = [$set1(0); 16];
        for (i, &s) in SIGMA.iter().enumerate() {
            input[i] = $set1(s as i32);
        }
        for (i, &k) in $key.iter().enumerate() {
            input[4 + i] = $set1(k as i32);
        }
        let (mut lo, mut hi) = ([0u32; $lanes], [0u32; $lanes]);
        for l in 0..$lanes {
            let ctr = $first.wrapping_add(($base + l) as u64);
            lo[l] = ctr as u32;
            hi[l] = (ctr >> 32) as u32;
        }
        // SAFETY: reads the bytes of two local arrays of one register each.
        #[allow(unsafe_code)]
        unsafe {
            input[12] = $load(lo.as_ptr().cast());
            input[13] = $load(hi.as_ptr().cast());
        }
        input[14] = $set1($stream as u32 as i32);
        input[15] = $set1(($stream >> 32) as u32 as i32);
        let mut x = input;
        macro_rules! quarter {
            ($a:literal, $b:literal, $c:literal, $d:literal) => {
                x[$a] = $add(x[$a], x[$b]);
                x[$d] = $rol::<16>($xor(x[$d], x[$a]));
                x[$c] = $add(x[$c], x[$d]);
                x[$b] = $rol::<12>($xor(x[$b], x[$c]));
                x[$a] = $add(x[$a], x[$b]);
                x[$d] = $rol::<8>($xor(x[$d], x[$a]));
                x[$c] = $add(x[$c], x[$d]);
                x[$b] = $rol::<7>($xor(x[$b], x[$c]));
            };
        }
        for _ in 0..4 {
            quarter!(0, 4, 8, 12);
            quarter!(1, 5, 9, 13);
            quarter!(2, 6, 10, 14);
            quarter!(3, 7, 11, 15);
            quarter!(0, 5, 10, 15);
            quarter!(1, 6, 11, 12);
            quarter!(2, 7, 8, 13);
            quarter!(3, 4, 9, 14);
        }
        for (x, input) in x.iter_mut().zip(&input) {
            *x = $add(*x, *input);
        }
        x
    }};
}

/// `units` units of eight ChaCha8 blocks each, from block `first` on (the 64-bit
/// counter wrapping as `rand_chacha`'s does), written in lane order to `out`, which must
/// hold `128·units` words. Pairs of units are computed sixteen blocks per pass, one per
/// lane of a 512-bit register (the low and high eight lanes of state word `w` are words
/// `8w..8w + 8` of the first and second unit), an odd last unit eight blocks per pass in
/// a 256-bit register. Only callable where the CPU has AVX-512 F and VL.
#[target_feature(enable = "avx512f,avx512vl")]
fn units_avx512(key: &[u32; 8], stream: u64, first: u64, units: usize, out: &mut [u32]) {
    let pairs = units / 2;
    for (p, out) in out.chunks_exact_mut(2 * UNIT_WORDS).take(pairs).enumerate() {
        let x = pass!(
            16,
            key,
            stream,
            first,
            16 * p,
            _mm512_add_epi32,
            _mm512_xor_si512,
            _mm512_rol_epi32,
            _mm512_set1_epi32,
            _mm512_loadu_si512
        );
        let (first_unit, second_unit) = out.split_at_mut(UNIT_WORDS);
        let rows = first_unit
            .chunks_exact_mut(UNIT_BLOCKS)
            .zip(second_unit.chunks_exact_mut(UNIT_BLOCKS));
        for ((a, b), word) in rows.zip(x) {
            // SAFETY: `a` and `b` are eight words long each.
            #[allow(unsafe_code)]
            unsafe {
                _mm256_storeu_si256(a.as_mut_ptr().cast(), _mm512_castsi512_si256(word));
                _mm256_storeu_si256(b.as_mut_ptr().cast(), _mm512_extracti64x4_epi64::<1>(word));
            }
        }
    }
    if units % 2 == 1 {
        let out = &mut out[2 * UNIT_WORDS * pairs..UNIT_WORDS * units];
        let x = pass!(
            8,
            key,
            stream,
            first,
            16 * pairs,
            _mm256_add_epi32,
            _mm256_xor_si256,
            _mm256_rol_epi32,
            _mm256_set1_epi32,
            _mm256_loadu_si256
        );
        for (a, word) in out.chunks_exact_mut(UNIT_BLOCKS).zip(x) {
            // SAFETY: `a` is eight words long.
            unsafe { _mm256_storeu_si256(a.as_mut_ptr().cast(), word) };
        }
    }
}
