//! Owen-scrambled Sobol points four dimensions at a time, with the same values as
//! `sobol_burley::sample_4d` (Burley 2020, "Practical Hash-based Owen Scrambling", with the
//! crate's improved Laine–Karras hash) but cheaper per call:
//! - the Sobol matrix–vector product is linear over GF(2), so the product with a 16-bit
//!   (bit-reversed) index is the XOR of four table entries, one per nibble of the index
//!   (tables of 16 entries per nibble and dimension set, built once from the crate's own
//!   `sobol_int4_rev`), instead of a loop with one data-dependent branch per set bit;
//! - the shuffled (Owen-scrambled) index depends only on the sample and the seed, not on the
//!   dimension set, so [`SobolPoint`] computes it once per camera sample.

use sobol_burley::parts::{hash, hash_int4, owen_scramble_int4_rev, owen_scramble_rev, sobol_int4_rev, Int4};
use sobol_burley::NUM_DIMENSION_SETS_4D;
use std::sync::OnceLock;

/// `TABLES[set][k][v]`: the Sobol vectors (bit-reversed) of dimension set `set` for the index
/// whose only non-zero nibble is nibble `k` (from the top) of the reversed index, equal to `v`.
type Tables = [[[[u32; 4]; 16]; 4]];

static TABLES: OnceLock<Box<Tables>> = OnceLock::new();

fn tables() -> &'static Tables {
    TABLES.get_or_init(|| {
        (0..NUM_DIMENSION_SETS_4D)
            .map(|set| {
                let mut t = [[[0u32; 4]; 16]; 4];
                for (k, nibble) in t.iter_mut().enumerate() {
                    for (v, e) in nibble.iter_mut().enumerate() {
                        *e = sobol_int4_rev((v as u32) << (28 - 4 * k), set).into();
                    }
                }
                t
            })
            .collect()
    })
}

/// One sample of a scrambled Sobol sequence: its shuffled index under one seed, ready to give
/// any of the sequence's `4 · NUM_DIMENSION_SETS_4D` dimensions.
#[derive(Clone, Copy, Debug)]
pub struct SobolPoint {
    shuffled_rev: u32,
    seed: u32,
    tables: &'static Tables,
}

impl SobolPoint {
    /// Sample `index` (< 2^16) of the sequence seeded by `seed`: the index shuffle of
    /// `sobol_burley::sample_4d`, owen_scramble(reverse(index), hash(seed ^ 0x79c68e4a)).
    #[inline]
    pub fn new(index: u32, seed: u32) -> Self {
        debug_assert!(index < 1 << 16);
        Self {
            shuffled_rev: owen_scramble_rev(index.reverse_bits(), hash(seed ^ 0x79c68e4a)),
            seed,
            tables: tables(),
        }
    }

    /// Dimensions 4·set … 4·set + 3 (set < `NUM_DIMENSION_SETS_4D`), identical to
    /// `sobol_burley::sample_4d(index, set, seed)`: the Sobol point of the shuffled index,
    /// Owen-scrambled per dimension by hash(seed·0x9c8f2d3b ^ set ^ cᵢ).
    #[inline]
    pub fn set4(&self, set: u32) -> [f32; 4] {
        let t = &self.tables[set as usize];
        let r = self.shuffled_rev;
        let nib = |k: usize| Int4::from(t[k][((r >> (28 - 4 * k)) & 15) as usize]);
        let sobol = nib(0) ^ nib(1) ^ nib(2) ^ nib(3);
        let scramble = Int4::from([self.seed.wrapping_mul(0x9c8f2d3b); 4])
            ^ Int4::from([set; 4])
            ^ Int4::from([0x912f69ba, 0x174f18ab, 0x691e72ca, 0xb40cc1b8]);
        owen_scramble_int4_rev(sobol, hash_int4(scramble))
            .reverse_bits()
            .to_f32_norm()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_sobol_burley_sample_4d() {
        let mut seed = 0x1234_5678u32;
        for index in (0..1u32 << 16).step_by(97).chain([0, 1, 2, 3, 65535]) {
            seed = hash(seed);
            let p = SobolPoint::new(index, seed);
            for set in (0..NUM_DIMENSION_SETS_4D)
                .step_by(7)
                .chain([0, 1, NUM_DIMENSION_SETS_4D - 1])
            {
                assert_eq!(
                    p.set4(set),
                    sobol_burley::sample_4d(index, set, seed),
                    "{index} {set} {seed}"
                );
            }
        }
    }
}
