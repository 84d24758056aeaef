//! A run's random stream: `rand_chacha`'s ChaCha8 generator, with its bulk fills computed in
//! bulk, eight blocks side by side.
//!
//! The initialisation and the clamp and reflect moves draw all their words up front
//! (`swarm.rs`) through [`RunRng::words`]. A fill is made of *units* of eight consecutive
//! ChaCha8 blocks of the generator's stream, and hands out each unit's 128 words in *lane
//! order*: word `w` of all eight blocks, then word `w + 1` of all eight, so that eight
//! consecutive coordinates of a move find their words side by side (fill word `8w + b` of a
//! unit is word `w` of its block `b`). This is the order in which a vector kernel computes
//! them: on a CPU with AVX-512 the blocks are computed by `simd/chacha8.rs`, sixteen (or,
//! for an odd last unit, eight) at a time, one block per 32-bit lane, straight from the
//! generator's key, stream and block counter, with no transposition; elsewhere the blocks come from `Rng::fill` and are reordered. Both give
//! the same words: ChaCha8 is a fixed function of (key, stream, block counter), and the
//! unit tests compare the two with the generator's own `next_u32`s, at every word position
//! within a block and across the counter's 32-bit carry.
//!
//! A fill starts at the first block boundary at or after the stream position (the words of
//! a partly used block are skipped), takes whole units, and leaves the stream after its last
//! unit (the unused rest of that unit is skipped). Moving the generator there
//! (`set_word_pos`) makes it compute a buffer of blocks again, so that is put off until the
//! generator itself is next used ([`RunRng::rng`]): consecutive bulk fills never touch it.
//! `rand_chacha` stays the generator of record (seeding, seeking, every other draw).

use crate::simd::Kernels;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Words per ChaCha block.
pub(crate) const BLOCK_WORDS: usize = 16;
/// Blocks per unit of a fill.
pub(crate) const UNIT_BLOCKS: usize = 8;
/// Words per unit of a fill.
pub(crate) const UNIT_WORDS: usize = UNIT_BLOCKS * BLOCK_WORDS;

/// A run's generator and the bulk fills drawn from it.
pub(crate) struct RunRng {
    rng: ChaCha8Rng,
    /// Where the generator's stream really is, when bulk fills have moved past the position
    /// the generator itself is at.
    pending: Option<u128>,
    /// The words of the last fill, in lane order, whole units.
    buf: crate::simd::aligned::Aligned<u32>,
    /// One unit in stream order (the portable fill's scratch space).
    unit: Vec<u32>,
    /// The generator's key, as eight little-endian words.
    #[cfg(target_arch = "x86_64")]
    key: [u32; 8],
    /// The kernels of the fills (chosen at construction): with AVX-512, `simd/chacha8.rs`;
    /// else `Rng::fill`, reordered.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    kernels: Kernels,
}

impl RunRng {
    /// The stream of `rng` from where it is, for bulk fills of up to `words` 32-bit words,
    /// with the process's kernels.
    #[cfg(test)]
    pub(crate) fn new(rng: ChaCha8Rng, words: usize) -> Self {
        Self::with_kernels(rng, words, Kernels::detect())
    }

    /// [`RunRng::new`] with the fills on `kernels`.
    pub(crate) fn with_kernels(rng: ChaCha8Rng, words: usize, kernels: Kernels) -> Self {
        let len = words.div_ceil(UNIT_WORDS) * UNIT_WORDS;
        #[cfg(target_arch = "x86_64")]
        let key = {
            let seed = rng.get_seed();
            std::array::from_fn(|i| {
                u32::from_le_bytes([
                    seed[4 * i],
                    seed[4 * i + 1],
                    seed[4 * i + 2],
                    seed[4 * i + 3],
                ])
            })
        };
        Self {
            rng,
            pending: None,
            buf: crate::simd::aligned::Aligned::new(len, 0),
            unit: vec![0; UNIT_WORDS],
            #[cfg(target_arch = "x86_64")]
            key,
            kernels,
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

    /// The next `n` 32-bit words of the stream in lane order (see the module
    /// documentation): `ceil(n / 128)` units of eight blocks from the next block boundary
    /// on. Panics if `n` is more than the words this was made for.
    pub(crate) fn words(&mut self, n: usize) -> &[u32] {
        let units = n.div_ceil(UNIT_WORDS);
        assert!(
            units * UNIT_WORDS <= self.buf.len(),
            "RunRng::words: more words than it was made for"
        );
        let pos = match self.pending {
            Some(pos) => pos,
            None => self.rng.get_word_pos(),
        };
        let first_block = pos.div_ceil(BLOCK_WORDS as u128);
        let end = (first_block + (units * UNIT_BLOCKS) as u128) * BLOCK_WORDS as u128;
        #[cfg(target_arch = "x86_64")]
        if let Some(avx512) = self.kernels.avx512() {
            let stream = self.rng.get_stream();
            let first = first_block as u64;
            crate::simd::chacha8::units(avx512, &self.key, stream, first, units, &mut self.buf);
            self.pending = Some(end);
            return &self.buf[..n];
        }
        self.pending = None;
        self.rng.set_word_pos(first_block * BLOCK_WORDS as u128);
        for out in self.buf.chunks_exact_mut(UNIT_WORDS).take(units) {
            self.rng.fill(&mut self.unit[..]);
            for (b, block) in self.unit.chunks_exact(BLOCK_WORDS).enumerate() {
                for (w, &word) in block.iter().enumerate() {
                    out[UNIT_BLOCKS * w + b] = word;
                }
            }
        }
        &self.buf[..n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};

    /// The fill `words(len)` would be from a generator at `rng`'s position, made one
    /// `next_u32` at a time from the definition in the module documentation; moves `rng`
    /// past it.
    fn lane_order(rng: &mut ChaCha8Rng, len: usize) -> Vec<u32> {
        let pos = rng.get_word_pos();
        rng.set_word_pos(pos.div_ceil(16) * 16);
        let mut out = Vec::new();
        for _ in 0..len.div_ceil(UNIT_WORDS) {
            let stream: Vec<u32> = (0..UNIT_WORDS).map(|_| rng.next_u32()).collect();
            for w in 0..BLOCK_WORDS {
                for b in 0..UNIT_BLOCKS {
                    out.push(stream[BLOCK_WORDS * b + w]);
                }
            }
        }
        out.truncate(len);
        out
    }

    /// The bulk words are the generator's words in lane order, and the generator continues
    /// identically, from word positions at every offset within a block, across the
    /// counter's 32-bit carry, and for fill lengths that end anywhere in a unit or pair of
    /// units.
    fn bulk_words_are_the_generators_words_in_lane_order(kernels: Kernels) {
        for seed in [0u64, 7, 2020, u64::MAX] {
            let base = ChaCha8Rng::seed_from_u64(seed);
            for start in [0u128, 1, 5, 15, 16, 17, 63, 64, 1001, (1u128 << 36) - 40] {
                for len in [1usize, 2, 7, 8, 31, 128, 129, 255, 256, 257, 640, 960] {
                    let mut b = base.clone();
                    b.set_word_pos(start);
                    let mut a = RunRng::with_kernels(b.clone(), 960, kernels);
                    let wa = a.words(len).to_vec();
                    let wb = lane_order(&mut b, len);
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
    fn consecutive_fills_continue_the_stream(kernels: Kernels) {
        let mut b = ChaCha8Rng::seed_from_u64(11);
        let mut a = RunRng::with_kernels(b.clone(), 480, kernels);
        for step in 0..60 {
            let len = [480, 17, 240, 1][step % 4];
            let wa = a.words(len).to_vec();
            let wb = lane_order(&mut b, len);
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

    /// The portable fills (`Rng::fill`, reordered).
    #[test]
    fn portable_fills_are_the_generators_words() {
        bulk_words_are_the_generators_words_in_lane_order(Kernels::portable());
        consecutive_fills_continue_the_stream(Kernels::portable());
    }

    /// The AVX-512 fills (`simd/chacha8.rs`).
    #[test]
    #[cfg_attr(not(swarmik_cpu_avx512), ignore = "this CPU has no AVX-512")]
    fn avx512_fills_are_the_generators_words() {
        let k = Kernels::exactly(crate::simd::CpuLevel::Avx512).expect("AVX-512 (build.rs)");
        bulk_words_are_the_generators_words_in_lane_order(k);
        consecutive_fills_continue_the_stream(k);
    }

    /// A fill's words are distinct draws: no two units of a long fill repeat, and the
    /// generator's position advances by whole units.
    #[test]
    fn fills_take_whole_units() {
        let mut a = RunRng::new(ChaCha8Rng::seed_from_u64(3), 1024);
        let before = a.rng().get_word_pos();
        let w = a.words(300).to_vec();
        assert_eq!(a.rng().get_word_pos() - before, 3 * UNIT_WORDS as u128);
        let mut sorted = w.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert!(sorted.len() > 290, "{} distinct of 300", sorted.len());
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
