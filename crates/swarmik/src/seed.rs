//! Seeds: independent, reproducible random streams from one master seed — the one derivation
//! used by `solve`, `track`, the CLI's batches and the experiments.
//!
//! A stream's seed is `mix(mix(master) ^ key)`, where `mix` is the SplitMix64 finaliser
//! (Steele, Lea & Flood 2014) and the key names the stream:
//!
//! * [`derive()`]: a stream by number `id` (the `i`-th target of a batch, the `i`-th pose of a
//!   trajectory, a solver's internal rounds), key `id · 0xD6E8_FEB8_6659_FD93` (an odd
//!   constant that spreads consecutive ids over the whole word);
//! * [`derive_named`]: a stream by a canonical identity string (an experiment run), key
//!   `fnv1a64(identity)`.
//!
//! Seeds depend on the identity of the work, never on the order in which threads pick it up,
//! so results do not depend on scheduling. These functions are fixed forever: a change would
//! silently change every recorded result (the tests pin values).

/// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
#[inline]
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of the stream keyed by `key` under `master`: `mix(mix(master) ^ key)`.
#[inline]
fn split(master: u64, key: u64) -> u64 {
    mix(mix(master) ^ key)
}

/// The seed of stream number `id` under `master`.
pub fn derive(master: u64, id: u64) -> u64 {
    split(master, id.wrapping_mul(0xD6E8_FEB8_6659_FD93))
}

/// The seed of item `index` (0-based) of a batch of targets: line `index + 1` of the CLI's
/// `solve --targets` file, item `index` of the Python package's `solve_batch`. The same seed
/// whatever thread solves the item.
pub fn batch_item(master: u64, index: u64) -> u64 {
    derive(master, index.wrapping_add(1))
}

/// The seed of the stream named by `identity` under `master`.
pub fn derive_named(master: u64, identity: &str) -> u64 {
    split(master, fnv1a64(identity.as_bytes()))
}

/// FNV-1a, 64 bit, over `bytes` (a stable string hash; `std`'s `DefaultHasher` is explicitly
/// not stable across Rust releases).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_are_stable() {
        assert_ne!(derive(1, 1), derive(1, 2));
        assert_ne!(derive(1, 1), derive(2, 1));
        assert_eq!(derive(7, 3), derive(7, 3));
        assert_ne!(derive_named(1, "a"), derive_named(1, "b"));
        assert_ne!(derive_named(1, "a"), derive_named(2, "a"));
        // Pinned values: a change here would silently change every recorded result.
        assert_eq!(mix(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(derive_named(0, ""), mix(mix(0) ^ 0xcbf2_9ce4_8422_2325));
    }

    #[test]
    fn fnv_matches_reference_vectors() {
        // Reference values of FNV-1a 64 (Fowler/Noll/Vo test suite).
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
