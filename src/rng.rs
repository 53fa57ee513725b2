//! Seeded randomness. Every random result in facevo comes from a generator made here from an
//! explicit seed, so any run can be reproduced from the seed it prints.

use rand::SeedableRng;

/// The one generator type used throughout (PCG, 128-bit state: fast, small, reproducible).
pub type SeededRng = rand_pcg::Pcg64;

/// A generator for `seed`.
pub fn seeded(seed: u64) -> SeededRng {
    SeededRng::seed_from_u64(seed)
}

/// An independent generator for sub-task `stream` of a run seeded with `seed` (one repetition,
/// one individual…), so parallel work is deterministic whatever the thread count.
pub fn substream(seed: u64, stream: u64) -> SeededRng {
    // SplitMix64 finaliser decorrelates nearby (seed, stream) pairs.
    let mut z = seed ^ stream.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    SeededRng::seed_from_u64(z ^ (z >> 31))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn same_seed_same_stream() {
        let a: Vec<u64> = (0..4).map(|_| seeded(7).random()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let x: u64 = substream(7, 0).random();
        let y: u64 = substream(7, 1).random();
        assert_ne!(x, y);
        assert_eq!(x, substream(7, 0).random::<u64>());
    }
}
