//! The random words of a buffered move: `rand_chacha`'s ChaCha8 stream, in bulk.
//!
//! The clamp and reflect moves draw all `n·d` 64-bit words of a step up front
//! (`swarm.rs`). On a CPU with AVX-512 F those words are computed here, four ChaCha8
//! blocks per 512-bit register with the rotations as single instructions, straight from
//! the generator's key, stream and word position, after which the generator is moved past
//! them (`set_word_pos`); elsewhere they come from `Rng::fill`. Both give the same words:
//! ChaCha8 is a fixed function of (key, stream, block counter), and the unit tests compare
//! the two word for word, at odd word positions and across the counter's 32-bit carry, and
//! check that the generator continues identically afterwards. `rand_chacha` stays the
//! generator of record (seeding, seeking, every other draw).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Words per ChaCha block.
#[cfg(target_arch = "x86_64")]
const BLOCK_WORDS: usize = 16;

/// Fills `out` with the next `out.len()` 64-bit words of `rng`, exactly as `rng.fill(out)`
/// does, and leaves `rng` where that leaves it.
pub(crate) struct BulkWords {
    /// The generator's key, as eight little-endian words (fixed for a run).
    #[cfg(target_arch = "x86_64")]
    key: [u32; 8],
    /// Whole blocks of keystream covering the words of one fill.
    #[cfg(target_arch = "x86_64")]
    scratch: Vec<u32>,
    /// Whether the CPU has AVX-512 F (else `fill` is `Rng::fill`).
    #[cfg(target_arch = "x86_64")]
    avx512: bool,
}

impl BulkWords {
    /// For fills of up to `words` 64-bit words from `rng`'s key.
    pub(crate) fn new(rng: &ChaCha8Rng, words: usize) -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let seed = rng.get_seed();
            let key = std::array::from_fn(|i| {
                u32::from_le_bytes([
                    seed[4 * i],
                    seed[4 * i + 1],
                    seed[4 * i + 2],
                    seed[4 * i + 3],
                ])
            });
            let avx512 = crate::cpu::has_avx512f();
            // The words may start anywhere in a block: one block more, rounded up to whole
            // groups of four blocks.
            let blocks = (2 * words).div_ceil(BLOCK_WORDS) + 1;
            let len = if avx512 {
                blocks.div_ceil(4) * 4 * BLOCK_WORDS
            } else {
                0
            };
            Self {
                key,
                scratch: vec![0; len],
                avx512,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = (rng, words);
            Self {}
        }
    }

    /// `rng.fill(out)`, computed in bulk where the CPU allows.
    pub(crate) fn fill(&mut self, rng: &mut ChaCha8Rng, out: &mut [u64]) {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            debug_assert!(
                rng.get_seed()
                    .chunks_exact(4)
                    .zip(&self.key)
                    .all(|(b, k)| { u32::from_le_bytes([b[0], b[1], b[2], b[3]]) == *k }),
                "BulkWords used with another generator than the one it was made for"
            );
            let pos = rng.get_word_pos();
            let first_block = (pos / BLOCK_WORDS as u128) as u64;
            let offset = (pos % BLOCK_WORDS as u128) as usize;
            let words = 2 * out.len();
            let groups = (offset + words).div_ceil(4 * BLOCK_WORDS);
            if 4 * BLOCK_WORDS * groups > self.scratch.len() {
                // Longer than the fills this was sized for.
                rng.fill(out);
                return;
            }
            let stream = rng.get_stream();
            // SAFETY: the CPU has AVX-512 F (checked in `new`).
            #[allow(unsafe_code)]
            unsafe {
                avx512::blocks(&self.key, stream, first_block, groups, &mut self.scratch)
            };
            let src = &self.scratch[offset..offset + words];
            for (o, pair) in out.iter_mut().zip(src.chunks_exact(2)) {
                *o = u64::from(pair[0]) | (u64::from(pair[1]) << 32);
            }
            rng.set_word_pos(pos + words as u128);
            return;
        }
        rng.fill(out);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// "expand 32-byte k".
    const SIGMA: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

    /// Four words repeated in each 128-bit lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn row(w: &[u32; 4]) -> __m512i {
        // SAFETY: reads the 16 bytes of `w`.
        #[allow(unsafe_code)]
        let v = unsafe { _mm_loadu_si128(w.as_ptr().cast()) };
        _mm512_broadcast_i32x4(v)
    }

    /// One ChaCha quarter-round on four rows, each row holding one row of four blocks.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn quarter(a: &mut __m512i, b: &mut __m512i, c: &mut __m512i, d: &mut __m512i) {
        *a = _mm512_add_epi32(*a, *b);
        *d = _mm512_rol_epi32::<16>(_mm512_xor_si512(*d, *a));
        *c = _mm512_add_epi32(*c, *d);
        *b = _mm512_rol_epi32::<12>(_mm512_xor_si512(*b, *c));
        *a = _mm512_add_epi32(*a, *b);
        *d = _mm512_rol_epi32::<8>(_mm512_xor_si512(*d, *a));
        *c = _mm512_add_epi32(*c, *d);
        *b = _mm512_rol_epi32::<7>(_mm512_xor_si512(*b, *c));
    }

    /// `count` groups of four ChaCha8 blocks from block `first` on (the 64-bit counter
    /// wrapping as `rand_chacha`'s does), written in stream order to `out`, which must hold
    /// `64·count` words. Callers check that the CPU has AVX-512 F. (Interleaving four
    /// groups to overlap their dependency chains measured no faster: the out-of-order core
    /// already overlaps consecutive groups.)
    #[target_feature(enable = "avx512f")]
    pub(super) fn blocks(key: &[u32; 8], stream: u64, first: u64, count: usize, out: &mut [u32]) {
        debug_assert!(out.len() >= 64 * count);
        let a0 = row(&SIGMA);
        let b0 = row(&[key[0], key[1], key[2], key[3]]);
        let c0 = row(&[key[4], key[5], key[6], key[7]]);
        for (g, out) in out.chunks_exact_mut(64).take(count).enumerate() {
            // Row 3 of block j of the group: counter (low, high), stream (low, high).
            let mut d = [0u32; 16];
            for j in 0..4 {
                let ctr = first.wrapping_add((4 * g + j) as u64);
                d[4 * j] = ctr as u32;
                d[4 * j + 1] = (ctr >> 32) as u32;
                d[4 * j + 2] = stream as u32;
                d[4 * j + 3] = (stream >> 32) as u32;
            }
            // SAFETY: reads the 64 bytes of a local array.
            #[allow(unsafe_code)]
            let d0 = unsafe { _mm512_loadu_si512(d.as_ptr().cast()) };
            let (mut a, mut b, mut c, mut d) = (a0, b0, c0, d0);
            for _ in 0..4 {
                quarter(&mut a, &mut b, &mut c, &mut d);
                // Diagonals: rotate rows 1, 2, 3 left by 1, 2, 3 words, and back.
                b = _mm512_shuffle_epi32::<0x39>(b);
                c = _mm512_shuffle_epi32::<0x4E>(c);
                d = _mm512_shuffle_epi32::<0x93>(d);
                quarter(&mut a, &mut b, &mut c, &mut d);
                b = _mm512_shuffle_epi32::<0x93>(b);
                c = _mm512_shuffle_epi32::<0x4E>(c);
                d = _mm512_shuffle_epi32::<0x39>(d);
            }
            let (a, b) = (_mm512_add_epi32(a, a0), _mm512_add_epi32(b, b0));
            let (c, d) = (_mm512_add_epi32(c, c0), _mm512_add_epi32(d, d0));
            // Transpose the 4×4 grid of 128-bit rows: register r lane j = row r of block j.
            let t0 = _mm512_shuffle_i32x4::<0x44>(a, b); // a0 a1 b0 b1
            let t1 = _mm512_shuffle_i32x4::<0xEE>(a, b); // a2 a3 b2 b3
            let t2 = _mm512_shuffle_i32x4::<0x44>(c, d); // c0 c1 d0 d1
            let t3 = _mm512_shuffle_i32x4::<0xEE>(c, d); // c2 c3 d2 d3
            let blocks = [
                _mm512_shuffle_i32x4::<0x88>(t0, t2),
                _mm512_shuffle_i32x4::<0xDD>(t0, t2),
                _mm512_shuffle_i32x4::<0x88>(t1, t3),
                _mm512_shuffle_i32x4::<0xDD>(t1, t3),
            ];
            for (dst, blk) in out.chunks_exact_mut(16).zip(blocks) {
                // SAFETY: `dst` is 16 words long.
                #[allow(unsafe_code)]
                unsafe {
                    _mm512_storeu_si512(dst.as_mut_ptr().cast(), blk)
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// The bulk words equal `rng.fill`'s, and the generator continues identically, from
    /// word positions at every offset within a block, across the counter's 32-bit carry,
    /// and for fill lengths that end anywhere in a group of blocks.
    #[test]
    fn bulk_words_are_the_generators_words() {
        for seed in [0u64, 7, 2020, u64::MAX] {
            let base = ChaCha8Rng::seed_from_u64(seed);
            for start in [0u128, 1, 5, 15, 16, 17, 63, 64, 1001, (1u128 << 36) - 40] {
                for len in [1usize, 2, 7, 8, 31, 32, 33, 240, 480] {
                    let mut a = base.clone();
                    a.set_word_pos(start);
                    let mut b = a.clone();
                    let mut bulk = BulkWords::new(&a, 480);
                    let mut wa = vec![0u64; len];
                    let mut wb = vec![0u64; len];
                    bulk.fill(&mut a, &mut wa);
                    b.fill(&mut wb[..]);
                    assert_eq!(wa, wb, "seed {seed}, start {start}, len {len}");
                    assert_eq!(a.get_word_pos(), b.get_word_pos());
                    for _ in 0..40 {
                        assert_eq!(a.random::<u64>(), b.random::<u64>());
                    }
                }
            }
        }
    }

    /// A fill from another generator than the one the words were made for is caught (in
    /// debug builds; on a CPU without AVX-512 the words come from that generator anyway).
    #[test]
    #[cfg(debug_assertions)]
    fn another_generator_is_caught() {
        let a = ChaCha8Rng::seed_from_u64(1);
        let mut b = ChaCha8Rng::seed_from_u64(2);
        let mut bulk = BulkWords::new(&a, 8);
        let mut w = [0u64; 8];
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            bulk.fill(&mut b, &mut w);
        }))
        .is_err();
        assert_eq!(caught, crate::cpu::has_avx512f());
    }

    /// Each call continues where the last one ended, as repeated fills do.
    #[test]
    fn consecutive_fills_continue_the_stream() {
        let mut a = ChaCha8Rng::seed_from_u64(11);
        let mut b = a.clone();
        let mut bulk = BulkWords::new(&a, 480);
        let (mut wa, mut wb) = (vec![0u64; 480], vec![0u64; 480]);
        for step in 0..50 {
            bulk.fill(&mut a, &mut wa);
            b.fill(&mut wb[..]);
            assert_eq!(wa, wb, "step {step}");
            // Other draws in between, as initialisation and mutation make.
            assert_eq!(a.random::<f64>().to_bits(), b.random::<f64>().to_bits());
        }
    }
}
