//! Stable seeds: FNV-1a over a canonical string, finished with SplitMix64.
//!
//! `std`'s `DefaultHasher` is explicitly not stable across Rust releases, so the seeds of the
//! runs would silently change with the compiler; these functions are fixed forever.

/// FNV-1a, 64 bit, over `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Seed derived from a master seed and a canonical identity string.
///
/// `derive_seed(m, s) = splitmix64(splitmix64(m) ^ fnv1a64(s))`.
pub fn derive_seed(master: u64, identity: &str) -> u64 {
    splitmix64(splitmix64(master) ^ fnv1a64(identity.as_bytes()))
}

/// Canonical text of an `f64` for identities: the IEEE bits in hex (`-0.0` folded into `0.0`).
pub fn canonical_f64(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v };
    format!("{:016x}", v.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_reference_vectors() {
        // Reference values of FNV-1a 64 (Fowler/Noll/Vo test suite).
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn splitmix_matches_reference_stream() {
        // The first output of SplitMix64 seeded with 0 is splitmix64(0) in this formulation.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
    }

    #[test]
    fn seeds_differ_by_identity_and_master() {
        let a = derive_seed(1, "x|0");
        assert_ne!(a, derive_seed(1, "x|1"));
        assert_ne!(a, derive_seed(2, "x|0"));
        assert_eq!(a, derive_seed(1, "x|0"));
    }

    #[test]
    fn negative_zero_is_canonicalised() {
        assert_eq!(canonical_f64(-0.0), canonical_f64(0.0));
        assert_ne!(canonical_f64(0.7), canonical_f64(0.70000001));
    }
}
