//! Padded Owen-scrambled Sobol points, as pbrt-v4's `PaddedSobolSampler` takes them: every
//! 2D sample is dimensions 0 and 1 of the Sobol sequence under a seed of its own (Burley 2020,
//! "Practical Hash-based Owen Scrambling", with `sobol_burley`'s improved Laine–Karras hash).
//! Those two dimensions form a (0, 2)-sequence, whose every aligned block of 2^m samples is a
//! (0, m, 2)-net (one point in each of the 2^m elementary intervals of every shape), and the
//! seed gives each pair its own index shuffle and scramble, so pairs are decorrelated from
//! each other. The later dimensions of one sequence stratify their 2D projections less well:
//! on the Cornell box (`scenes/cornell-box.toml`, mean over 16 seeds, 6 at 256 spp) padding
//! lowered the RMSE against a 2048-spp reference by 9 % at 16 spp, 2 % at 64 and 3 % at 256
//! against sets of four consecutive dimensions (`sobol_burley::sample_4d(index, set, seed)`).
//!
//! The values equal `sobol_burley::sample_4d(index, 0, seed)[0..2]` but cost less: each
//! dimension of the (bit-reversed) Sobol point, a product over GF(2) with the 16-bit index, is
//! the XOR of four table entries, one per nibble of the index (instead of a loop with one
//! data-dependent branch per set bit), and only the two dimensions used are computed.

use sobol_burley::parts::{hash, owen_scramble_rev, sobol_rev, u32_to_f32_norm};
use std::sync::OnceLock;

/// `TABLES[k][v]`: dimensions 0 and 1 of the Sobol point (bit-reversed) of the reversed index
/// whose only non-zero nibble is nibble `k` (from the top), equal to `v`.
type Tables = [[[u32; 2]; 16]; 4];

static TABLES: OnceLock<Tables> = OnceLock::new();

fn tables() -> &'static Tables {
    TABLES.get_or_init(|| {
        let mut t = [[[0u32; 2]; 16]; 4];
        for (k, nibble) in t.iter_mut().enumerate() {
            for (v, e) in nibble.iter_mut().enumerate() {
                let rev = (v as u32) << (28 - 4 * k);
                *e = [sobol_rev(rev, 0), sobol_rev(rev, 1)];
            }
        }
        t
    })
}

/// One sample (by index) of the padded sequences of one pixel: gives the pairs of any
/// dimension set.
#[derive(Clone, Copy, Debug)]
pub struct PaddedSobol {
    index_rev: u32,
    seed: u32,
    tables: &'static Tables,
}

impl PaddedSobol {
    /// Sample `index` (< 2^16) of the sequences seeded by `seed`.
    #[inline]
    pub fn new(index: u32, seed: u32) -> Self {
        debug_assert!(index < 1 << 16);
        Self {
            index_rev: index.reverse_bits(),
            seed,
            tables: tables(),
        }
    }

    /// The seeds of the two pairs of dimension set `set` (dimensions 4·set … 4·set + 3).
    #[inline]
    pub fn seeds(&self, set: u32) -> [u32; 2] {
        let a = hash(self.seed ^ set.wrapping_mul(0x9E37_79B9));
        [a, hash(a ^ 0x5BD1_E995)]
    }

    /// Dimensions 4·set … 4·set + 3: two 2D points, each `sobol_burley::sample_4d(index, 0,
    /// s)[0..2]` for its seed s of [`PaddedSobol::seeds`]. The four lanes' scrambles and bit
    /// reversals are vectorised with AVX2 where the CPU has it (detected at run time): SSE2
    /// alone has no 32-bit lane multiply or byte shuffle. A set costs 148 instructions this
    /// way (callgrind, on the Cornell box), against 249 with `sobol_burley`'s SSE2 `Int4`.
    #[inline]
    pub fn set4(&self, set: u32) -> [f32; 4] {
        #[cfg(target_arch = "x86_64")]
        if is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked at run time).
            return unsafe { self.set4_avx2(set) };
        }
        self.set4_in(set)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn set4_avx2(&self, set: u32) -> [f32; 4] {
        self.set4_in(set)
    }

    #[inline(always)]
    fn set4_in(&self, set: u32) -> [f32; 4] {
        let seeds = self.seeds(set);
        // The shuffled index; the Sobol matrices use its top 16 bits (reversed).
        let shuffle = |seed: u32| owen_scramble_rev(self.index_rev, hash(seed ^ 0x79c68e4a));
        let t = self.tables;
        let sobol = |r: u32| {
            let [a, b, c, d] = [
                &t[0][(r >> 28) as usize],
                &t[1][(r >> 24 & 15) as usize],
                &t[2][(r >> 20 & 15) as usize],
                &t[3][(r >> 16 & 15) as usize],
            ];
            [a[0] ^ b[0] ^ c[0] ^ d[0], a[1] ^ b[1] ^ c[1] ^ d[1]]
        };
        let ([a0, a1], [b0, b1]) = (sobol(shuffle(seeds[0])), sobol(shuffle(seeds[1])));
        let sobol = [a0, a1, b0, b1];
        let (sa, sb) = (seeds[0].wrapping_mul(0x9c8f2d3b), seeds[1].wrapping_mul(0x9c8f2d3b));
        let scramble = [sa ^ 0x912f69ba, sa ^ 0x174f18ab, sb ^ 0x912f69ba, sb ^ 0x174f18ab];
        // Lane by lane, which the compiler vectorises (with AVX2: native 32-bit multiplies).
        std::array::from_fn(|i| u32_to_f32_norm(owen_scramble_rev(sobol[i], hash(scramble[i])).reverse_bits()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_the_first_two_dimensions_under_their_seeds() {
        let mut seed = 0x0bad_5eedu32;
        for index in (0..1u32 << 16).step_by(89).chain([0, 1, 2, 65535]) {
            seed = hash(seed);
            let p = PaddedSobol::new(index, seed);
            for set in [0, 1, 2, 17, 1000] {
                let [sa, sb] = p.seeds(set);
                let (a, b) = (
                    sobol_burley::sample_4d(index, 0, sa),
                    sobol_burley::sample_4d(index, 0, sb),
                );
                assert_eq!(p.set4(set), [a[0], a[1], b[0], b[1]], "{index} {seed} {set}");
                assert_eq!(p.set4_in(set), p.set4(set), "without AVX2: {index} {seed} {set}");
            }
        }
    }

    /// Every pair of a set (sets 0, 3 and 1000 here), over the first 2^m samples of a pixel,
    /// is a (0, m, 2)-net:
    /// each elementary interval of area 2^-m (2^i × 2^(m−i) cells) holds exactly one point.
    /// Consecutive dimensions of one sequence, which the sampler took before padding, are not:
    /// over 64 samples, dimensions 2 and 3 of `sample_4d` leave 64 of the 448 cells empty or
    /// doubled, and dimensions 4 and 5 leave 128.
    #[test]
    fn every_pair_is_a_net_at_powers_of_two() {
        for m in [4u32, 6] {
            let n = 1u32 << m;
            for seed in [1u32, 99, 12345] {
                for (set, pair) in [0u32, 3, 1000].into_iter().flat_map(|s| [(s, 0), (s, 1)]) {
                    let pts: Vec<[f32; 4]> = (0..n).map(|i| PaddedSobol::new(i, seed).set4(set)).collect();
                    for i in 0..=m {
                        let (nx, ny) = (1u32 << i, 1u32 << (m - i));
                        let mut seen = vec![false; n as usize];
                        for p in &pts {
                            let (x, y) = (p[2 * pair], p[2 * pair + 1]);
                            let cell = (x * nx as f32) as u32 + nx * (y * ny as f32) as u32;
                            assert!(
                                !seen[cell as usize],
                                "m {m} seed {seed} set {set} pair {pair} shape {nx}x{ny}"
                            );
                            seen[cell as usize] = true;
                        }
                    }
                }
            }
        }
    }
}
