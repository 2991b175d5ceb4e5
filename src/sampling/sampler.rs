//! Samplers: where each random decision of a camera sample takes its number from.
//!
//! A sampler is created per camera sample from (seed, pixel, sample index) and hands out
//! successive *dimensions*: the first two place the sample in the pixel, the next two on the
//! lens, then each bounce takes its own. The image therefore never depends on thread count.
//! - `independent`: uniform random numbers (PCG32) in every dimension;
//! - `stratified`: each dimension (pair) split into `spp` strata visited in a random order per
//!   pixel and dimension (Kensler 2013 permutations), jittered inside the stratum;
//! - `sobol` (the default): padded Owen-scrambled Sobol points (Burley 2020, crate
//!   `sobol_burley`; pbrt-v4's `PaddedSobolSampler`), scrambled per pixel: every 2D sample is
//!   the first two dimensions of a sequence of its own, so every prefix of 2^k samples
//!   (k ≤ 16; beyond, each block of 2^16 has a fresh scramble) is stratified as a
//!   (0, k, 2)-net in each dimension pair (see `sobol.rs`).

use super::sobol::PaddedSobol;
use super::{hash_u64, Rng};
use crate::math::Vec2;

/// Which sampler a scene uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplerKind {
    /// Independent uniform random numbers.
    Independent,
    /// Jittered strata per dimension.
    Stratified,
    /// Owen-scrambled Sobol (default).
    #[default]
    Sobol,
}

/// The random numbers of one camera sample.
#[derive(Clone, Debug)]
pub struct Sampler {
    kind: SamplerKind,
    rng: Rng,
    index: u32,
    spp: u32,
    dim: u32,
    key: u64,
    /// The Sobol sample (its sequences' seed is the pixel's, and beyond 2^16 samples a fresh
    /// one per block of 2^16).
    point: Option<PaddedSobol>,
    /// Sobol values of the dimension set `set` (two pairs computed at once with SIMD).
    set: u32,
    buf: [f32; 4],
}

impl Sampler {
    /// The sampler of sample `index` (of `spp`) in pixel `pixel` of a render with `seed`.
    pub fn new(kind: SamplerKind, seed: u64, pixel: u64, index: u32, spp: u32) -> Self {
        let key = hash_u64(seed ^ hash_u64(pixel.wrapping_add(0x5851_F42D)));
        let (rng, point) = match kind {
            // The Sobol sampler never draws from the PCG stream: skip seeding it.
            SamplerKind::Sobol => (Rng::new(0, 0), Some(Self::sobol_point(key, index))),
            _ => (Rng::for_sample(seed, pixel, index as u64), None),
        };
        Self {
            kind,
            rng,
            index,
            spp: spp.max(1),
            dim: 0,
            key,
            point,
            set: u32::MAX,
            buf: [0.0; 4],
        }
    }

    /// The Sobol sample: beyond 2^16 samples, a fresh scramble (seed) continues the sequence.
    fn sobol_point(key: u64, index: u32) -> PaddedSobol {
        let (index, block) = (index & 0xFFFF, index >> 16);
        PaddedSobol::new(index, hash_u64(key ^ block as u64) as u32)
    }

    /// The next number in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        let d = self.dim;
        self.dim += 1;
        // The default sampler's path is small enough to inline everywhere.
        if self.kind == SamplerKind::Sobol {
            return self.sobol(d);
        }
        self.uniform_other(d)
    }

    #[inline(never)]
    fn uniform_other(&mut self, d: u32) -> f32 {
        match self.kind {
            SamplerKind::Independent => self.rng.uniform(),
            SamplerKind::Stratified => {
                let stratum = permute(self.index % self.spp, self.spp, self.dim_key(d));
                ((stratum as f32 + self.rng.uniform()) / self.spp as f32).min(ONE_MINUS_EPSILON)
            }
            SamplerKind::Sobol => self.sobol(d),
        }
    }

    /// The next pair of numbers in [0, 1)², stratified jointly where the sampler can.
    #[inline]
    pub fn uniform2(&mut self) -> Vec2 {
        if self.kind == SamplerKind::Sobol {
            let x = self.uniform();
            return Vec2::new(x, self.uniform());
        }
        self.uniform2_other()
    }

    #[inline(never)]
    fn uniform2_other(&mut self) -> Vec2 {
        match self.kind {
            SamplerKind::Independent => {
                self.dim += 2;
                self.rng.uniform2()
            }
            SamplerKind::Stratified => {
                let d = self.dim;
                self.dim += 2;
                let nx = (self.spp as f32).sqrt().ceil() as u32;
                let ny = self.spp.div_ceil(nx);
                let cell = permute(self.index % (nx * ny), nx * ny, self.dim_key(d));
                let (cx, cy) = (cell % nx, cell / nx);
                Vec2::new(
                    ((cx as f32 + self.rng.uniform()) / nx as f32).min(ONE_MINUS_EPSILON),
                    ((cy as f32 + self.rng.uniform()) / ny as f32).min(ONE_MINUS_EPSILON),
                )
            }
            SamplerKind::Sobol => {
                let x = self.uniform();
                Vec2::new(x, self.uniform())
            }
        }
    }

    /// Moves to the first dimension of the next set of four (nothing when already at one), so
    /// that the next two pairs are each a 2D Sobol sample (a 2D sample that straddled two pairs
    /// would be independent in x and y).
    #[inline]
    pub fn align4(&mut self) {
        self.dim = self.dim.next_multiple_of(4);
    }

    /// Moves on to dimension `dim` if it lies ahead (dimensions are never read twice).
    #[inline]
    pub fn seek(&mut self, dim: u32) {
        self.dim = self.dim.max(dim);
    }

    /// Skips `n` dimensions without computing them: a decision that needs no random number
    /// keeps the dimensions of the others where they are.
    #[inline]
    pub fn skip(&mut self, n: u32) {
        self.dim += n;
    }

    fn dim_key(&self, d: u32) -> u32 {
        hash_u64(self.key ^ (d as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)) as u32
    }

    #[inline]
    fn sobol(&mut self, d: u32) -> f32 {
        let set = d / 4;
        if set != self.set {
            self.fill_set(set);
        }
        self.buf[(d % 4) as usize]
    }

    #[inline(never)]
    fn fill_set(&mut self, set: u32) {
        let point = self.point.unwrap_or_else(|| Self::sobol_point(self.key, self.index));
        self.buf = point.set4(set);
        self.set = set;
    }
}

const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A pseudo-random permutation of [0, n) chosen by `key`, evaluated at `i` without storing
/// it (Kensler 2013, "Correlated Multi-Jittered Sampling", cycle-walking hash).
pub fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    if n <= 1 {
        return 0;
    }
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= key;
        i = i.wrapping_mul(0xe170893d);
        i ^= key >> 16;
        i ^= (i & w) >> 4;
        i ^= key >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= key >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | key >> 27);
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    (i.wrapping_add(key)) % n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_bijections() {
        for n in [1u32, 2, 7, 16, 100] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute(i, n, 12345);
                assert!(!seen[p as usize]);
                seen[p as usize] = true;
            }
        }
    }

    /// Error of the estimate of ∫∫ f over [0,1]² with f smooth, averaged over pixels (seeds).
    fn rms_error(kind: SamplerKind, spp: u32) -> f64 {
        let f = |u: Vec2| ((u.x * 3.0).sin() * (u.y * 2.0 + 0.5).cos() + u.x * u.y) as f64;
        // Exact integral by a fine midpoint rule.
        let n = 400;
        let mut exact = 0.0;
        for i in 0..n {
            for j in 0..n {
                exact += f(Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32));
            }
        }
        exact /= (n * n) as f64;
        let pixels = 200;
        let mut e2 = 0.0;
        for p in 0..pixels {
            let mut sum = 0.0;
            for s in 0..spp {
                let mut smp = Sampler::new(kind, 7, p, s, spp);
                let _ = smp.uniform2(); // skip the pixel dimensions: test a later pair
                sum += f(smp.uniform2());
            }
            e2 += (sum / spp as f64 - exact).powi(2);
        }
        (e2 / pixels as f64).sqrt()
    }

    #[test]
    fn stratified_and_sobol_beat_independent_on_smooth_integrands() {
        let spp = 64;
        let (ind, strat, sobol) = (
            rms_error(SamplerKind::Independent, spp),
            rms_error(SamplerKind::Stratified, spp),
            rms_error(SamplerKind::Sobol, spp),
        );
        // Independent error ~ σ/√n; stratified ~ n^-3/4 and Sobol ~ n^-1 or better for smooth f.
        assert!(strat < ind / 2.0, "stratified {strat} vs independent {ind}");
        assert!(sobol < ind / 3.0, "sobol {sobol} vs independent {ind}");
        // All three are unbiased: the mean over pixels of the independent estimate is close.
        assert!(ind < 0.1);
    }

    #[test]
    fn sobol_values_are_those_of_sobol_burley() {
        // Each pair of dimensions 2k, 2k + 1 is the first two dimensions of sample_4d under a
        // seed of its own, from the pixel's seed (a fresh one beyond 2^16 samples), in every
        // dimension (there is no limit of 256 as for consecutive dimensions).
        for (pixel, index) in [(0u64, 0u32), (5, 3), (77, 1000), (9, 70_000)] {
            let mut s = Sampler::new(SamplerKind::Sobol, 11, pixel, index, 100_000);
            let point = PaddedSobol::new(index & 0xFFFF, hash_u64(s.key ^ (index >> 16) as u64) as u32);
            for d in 0..1100u32 {
                let seed = point.seeds(d / 4)[(d % 4 / 2) as usize];
                let want = sobol_burley::sample_4d(index & 0xFFFF, 0, seed)[(d % 2) as usize];
                assert_eq!(s.uniform(), want, "pixel {pixel} index {index} dim {d}");
            }
        }
    }

    #[test]
    fn values_are_in_the_unit_interval_and_deterministic() {
        for kind in [SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Sobol] {
            let a: Vec<f32> = {
                let mut s = Sampler::new(kind, 1, 2, 3, 16);
                (0..300).map(|_| s.uniform()).collect()
            };
            let b: Vec<f32> = {
                let mut s = Sampler::new(kind, 1, 2, 3, 16);
                (0..300).map(|_| s.uniform()).collect()
            };
            assert_eq!(a, b);
            assert!(a.iter().all(|v| (0.0..1.0).contains(v)));
        }
        // Large indices and dimensions do not panic.
        let mut s = Sampler::new(SamplerKind::Sobol, 1, 2, 70_000, 100_000);
        for _ in 0..600 {
            assert!((0.0..1.0).contains(&s.uniform()));
        }
    }
}
