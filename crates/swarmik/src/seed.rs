//! Seed derivation: independent, reproducible streams from one master seed.
//!
//! Per-run and per-target seeds are derived from the master seed and the identity of the run
//! (never from the order in which threads pick work), so results do not depend on scheduling.

/// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
#[inline]
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of stream `id` under `master`.
pub fn derive(master: u64, id: u64) -> u64 {
    mix(mix(master) ^ id.wrapping_mul(0xD6E8_FEB8_6659_FD93))
}

/// The seed of item `index` (0-based) of a batch of targets: line `index + 1` of the CLI's
/// `solve --targets` file, item `index` of the Python package's `solve_batch`. The same seed
/// whatever thread solves the item.
pub fn batch_item(master: u64, index: u64) -> u64 {
    derive(master, index.wrapping_add(1))
}

/// The seed of a stream named by a string (FNV-1a of the bytes, then mixed with `master`).
pub fn derive_str(master: u64, name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    derive(master, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_are_stable() {
        assert_ne!(derive(1, 1), derive(1, 2));
        assert_ne!(derive(1, 1), derive(2, 1));
        assert_eq!(derive(7, 3), derive(7, 3));
        assert_ne!(derive_str(1, "a"), derive_str(1, "b"));
        // Pinned value: a change here would silently change every recorded experiment.
        assert_eq!(mix(0), 0xE220_A839_7B1D_CDAF);
    }
}
