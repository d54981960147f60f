//! Per-run random streams.
//!
//! A run's stream depends on `(study seed, run index)` and nothing else: no thread id, clock or
//! global generator is ever consulted, so a run computed alone, in order or in parallel draws
//! bit-identical numbers. The mixing is SplitMix64 (Steele, Lea & Flood 2014), whose output
//! function is a fixed sequence of wrapping integer operations and therefore portable; the
//! stream itself is ChaCha8 from `rand_chacha`, whose output is specified by the ChaCha
//! algorithm and is the same on every platform.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Human-readable name of the generator, for provenance records.
pub const GENERATOR_NAME: &str = "ChaCha8Rng (rand_chacha 0.9), 256-bit key = 4 SplitMix64 \
     outputs from seed, seed = run_seed(study seed, run index) (SplitMix64 mix)";

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 finaliser: a bijective, well-avalanched mix of 64 bits.
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hash of two words; not symmetric, so `(a, b)` and `(b, a)` give unrelated values.
pub(crate) fn hash2(a: u64, b: u64) -> u64 {
    mix64(
        mix64(a.wrapping_add(GOLDEN)) ^ b.wrapping_mul(GOLDEN).wrapping_add(0x632B_E59B_D9B4_E019),
    )
}

/// The seed of run `run` of a study seeded with `study_seed`. Pure and portable.
pub fn run_seed(study_seed: u64, run: u64) -> u64 {
    hash2(study_seed, run)
}

/// The random stream of a run, from its seed (see [`run_seed`]).
pub fn rng_from_seed(seed: u64) -> ChaCha8Rng {
    // Expand the 64-bit seed into the 256-bit key with the SplitMix64 sequence, written out
    // here rather than relying on `seed_from_u64`'s internal expansion, so the key schedule
    // is part of this crate's documented contract.
    let mut key = [0u8; 32];
    let mut state = seed;
    for chunk in key.chunks_exact_mut(8) {
        state = state.wrapping_add(GOLDEN);
        chunk.copy_from_slice(&mix64(state).to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// A uniform number in the open interval (0, 1) with 53 random bits.
pub(crate) fn open01(bits: u64) -> f64 {
    ((bits >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}
