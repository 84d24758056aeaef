//! A run's random stream: `rand_chacha`'s ChaCha8 generator, with its bulk fills computed in
//! bulk.
//!
//! The initialisation and the clamp and reflect moves draw all their words up front
//! (`swarm.rs`). On a CPU with AVX-512 F those words are computed here, four ChaCha8 blocks
//! per 512-bit register with the rotations as single instructions, straight from the
//! generator's key, stream and word position; elsewhere they come from `Rng::fill`. Both give
//! the same words: ChaCha8 is a fixed function of (key, stream, block counter), and the unit
//! tests compare the two word for word, at odd word positions and across the counter's
//! 32-bit carry. Moving the generator past the words (`set_word_pos`) makes it compute a
//! buffer of blocks again, so that is put off until the generator itself is next used
//! ([`RunRng::rng`]): consecutive bulk fills never touch it. `rand_chacha` stays the
//! generator of record (seeding, seeking, every other draw).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Words per ChaCha block.
#[cfg(target_arch = "x86_64")]
const BLOCK_WORDS: usize = 16;

/// A run's generator and the bulk fills drawn from it.
pub(crate) struct RunRng {
    rng: ChaCha8Rng,
    /// Where the generator's stream really is, when bulk fills have moved past the position
    /// the generator itself is at.
    pending: Option<u128>,
    /// The words of the last fill where the generator made them (or of whole blocks
    /// covering them, on AVX-512).
    buf: Vec<u32>,
    /// The generator's key, as eight little-endian words.
    #[cfg(target_arch = "x86_64")]
    key: [u32; 8],
    /// Whether the CPU has AVX-512 F (else fills are `Rng::fill`).
    #[cfg(target_arch = "x86_64")]
    avx512: bool,
}

impl RunRng {
    /// The stream of `rng` from where it is, for bulk fills of up to `words` 32-bit words.
    pub(crate) fn new(rng: ChaCha8Rng, words: usize) -> Self {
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
            let len = if avx512 {
                (words.div_ceil(BLOCK_WORDS) + 1).div_ceil(4) * 4 * BLOCK_WORDS
            } else {
                words
            };
            Self {
                rng,
                pending: None,
                buf: vec![0; len],
                key,
                avx512,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Self {
                rng,
                pending: None,
                buf: vec![0; words],
            }
        }
    }

    /// The generator, at the stream position after every fill so far.
    #[inline]
    pub(crate) fn rng(&mut self) -> &mut ChaCha8Rng {
        if let Some(pos) = self.pending.take() {
            self.rng.set_word_pos(pos);
        }
        &mut self.rng
    }

    /// The next `n` 32-bit words of the stream, exactly as `n` calls of `rng().next_u32()`
    /// give them, computed in bulk where the CPU allows. Panics if `n` is more than the
    /// words this was made for.
    pub(crate) fn words(&mut self, n: usize) -> &[u32] {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            let pos = match self.pending {
                Some(pos) => pos,
                None => self.rng.get_word_pos(),
            };
            let first_block = (pos / BLOCK_WORDS as u128) as u64;
            let offset = (pos % BLOCK_WORDS as u128) as usize;
            let groups = (offset + n).div_ceil(4 * BLOCK_WORDS);
            assert!(
                4 * BLOCK_WORDS * groups <= self.buf.len(),
                "RunRng::words: more words than it was made for"
            );
            let stream = self.rng.get_stream();
            // SAFETY: the CPU has AVX-512 F (checked in `new`).
            #[allow(unsafe_code)]
            unsafe {
                avx512::blocks(&self.key, stream, first_block, groups, &mut self.buf)
            };
            self.pending = Some(pos + n as u128);
            return &self.buf[offset..offset + n];
        }
        if self.pending.is_some() {
            self.rng();
        }
        self.rng.fill(&mut self.buf[..n]);
        &self.buf[..n]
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
    use rand::{RngCore, SeedableRng};

    /// The bulk words are the generator's next `u32`s, and the generator continues
    /// identically, from word positions at every offset within a block, across the
    /// counter's 32-bit carry, and for fill lengths that end anywhere in a group of blocks.
    #[test]
    fn bulk_words_are_the_generators_words() {
        for seed in [0u64, 7, 2020, u64::MAX] {
            let base = ChaCha8Rng::seed_from_u64(seed);
            for start in [0u128, 1, 5, 15, 16, 17, 63, 64, 1001, (1u128 << 36) - 40] {
                for len in [1usize, 2, 7, 8, 31, 32, 33, 240, 960] {
                    let mut b = base.clone();
                    b.set_word_pos(start);
                    let mut a = RunRng::new(b.clone(), 960);
                    let wa = a.words(len).to_vec();
                    let wb: Vec<u32> = (0..len).map(|_| b.next_u32()).collect();
                    assert_eq!(wa, wb, "seed {seed}, start {start}, len {len}");
                    assert_eq!(a.rng().get_word_pos(), b.get_word_pos());
                    for _ in 0..40 {
                        assert_eq!(a.rng().random::<u64>(), b.random::<u64>());
                    }
                }
            }
        }
    }

    /// Each fill continues where the last one ended, whether or not the generator was used
    /// in between (as the initialisation, the moves and the mutation do).
    #[test]
    fn consecutive_fills_continue_the_stream() {
        let mut b = ChaCha8Rng::seed_from_u64(11);
        let mut a = RunRng::new(b.clone(), 480);
        for step in 0..60 {
            let len = [480, 17, 240, 1][step % 4];
            let wa = a.words(len).to_vec();
            let wb: Vec<u32> = (0..len).map(|_| b.next_u32()).collect();
            assert_eq!(wa, wb, "step {step}");
            if step % 3 == 0 {
                assert_eq!(
                    a.rng().random::<f64>().to_bits(),
                    b.random::<f64>().to_bits()
                );
                assert_eq!(a.rng().next_u32(), b.next_u32());
            }
        }
        assert_eq!(a.rng().get_word_pos(), b.get_word_pos());
    }

    /// More words than the size given is a programming error, caught.
    #[test]
    fn too_many_words_panic() {
        let mut a = RunRng::new(ChaCha8Rng::seed_from_u64(1), 64);
        let caught =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| a.words(10_000).len()));
        assert!(caught.is_err());
    }
}
