//! Primary sample space (Kelemen et al. 2002; pbrt-v3 §16.4.2 `MLTSampler`): a path is a
//! function of a vector of uniform numbers, and a Markov chain mutates that vector. A large
//! step draws every number afresh; a small step moves each by a normal offset of deviation
//! σ, wrapped to [0, 1). Numbers are mutated lazily, when the path reads them, and kept in
//! three interleaved streams (camera subpath, light subpath, connection) so that a mutation
//! of one subpath does not shift the numbers of the others.
//!
//! A chain's first state is a bootstrap state: its numbers are those of a padded Sobol
//! sequence per path depth (the bootstrap's i-th state of a depth is the sequence's i-th
//! point), so that the bootstrap's estimate of the normalisation is stratified rather than
//! plain Monte Carlo. Mutations draw from the chain's own PCG stream.

use crate::math::Vec2;
use crate::sampling::{PathSampler, Rng, Sampler, SamplerKind};

/// Streams: camera subpath, light subpath, connection.
pub const STREAMS: u32 = 3;
/// The camera subpath's stream (film position, wavelengths, lens, then its bounces).
pub const CAMERA_STREAM: u32 = 0;
/// The light subpath's stream.
pub const LIGHT_STREAM: u32 = 1;
/// The connection's stream (the light or lens point it samples).
pub const CONNECTION_STREAM: u32 = 2;

/// One number of the vector, with what is needed to undo a rejected mutation.
#[derive(Clone, Copy, Debug, Default)]
struct PrimarySample {
    value: f32,
    /// The iteration that last changed it.
    modified: u64,
    backup: f32,
    backup_modified: u64,
}

/// The mutable vector of a Metropolis chain.
#[derive(Clone, Debug)]
pub struct MltSampler {
    rng: Rng,
    sigma: f32,
    large_step_probability: f32,
    x: Vec<PrimarySample>,
    iteration: u64,
    large_step: bool,
    last_large_step: u64,
    stream: u32,
    index: u32,
    /// The bootstrap state: (seed, depth, index in that depth's Sobol sequence).
    initial: (u64, u64, u32),
}

impl MltSampler {
    /// The sampler of bootstrap state `sequence` of `seed`, for paths of `depths` lengths
    /// (state `sequence` is the ⌊sequence / depths⌋-th of depth `sequence mod depths`): the
    /// same sequence always starts with the same path.
    pub fn new(seed: u64, sequence: u64, depths: u64, sigma: f32, large_step_probability: f32) -> Self {
        let depths = depths.max(1);
        let index = (sequence / depths).min(u32::MAX as u64) as u32;
        Self {
            initial: (seed, sequence % depths, index),
            // Bootstrap states draw nothing from it; chains replace it (`for_chain`).
            rng: Rng::new(seed, sequence),
            sigma,
            large_step_probability,
            x: Vec::new(),
            iteration: 0,
            large_step: true,
            last_large_step: 0,
            stream: 0,
            index: 0,
        }
    }

    /// Appends the chain's state (generator, vector, iteration counts, stream position) to
    /// `w`, bit for bit; `sigma`, the large-step probability and the bootstrap state come
    /// from the configuration and the bootstrap.
    pub(super) fn encode(&self, w: &mut super::snapshot::Writer) {
        let (state, inc) = self.rng.to_parts();
        w.u64(state);
        w.u64(inc);
        w.u64(self.iteration);
        w.bool(self.large_step);
        w.u64(self.last_large_step);
        w.u32(self.stream);
        w.u32(self.index);
        w.u64(self.x.len() as u64);
        for x in &self.x {
            w.f32(x.value);
            w.u64(x.modified);
            w.f32(x.backup);
            w.u64(x.backup_modified);
        }
    }

    /// This sampler with the state [`MltSampler::encode`] wrote, read from `r` (`None` when
    /// the bytes run out).
    pub(super) fn decoded(&self, r: &mut super::snapshot::Reader) -> Option<Self> {
        let rng = Rng::from_parts(r.u64()?, r.u64()?);
        let (iteration, large_step, last_large_step) = (r.u64()?, r.bool()?, r.u64()?);
        let (stream, index) = (r.u32()?, r.u32()?);
        let n = r.u64()? as usize;
        // 24 bytes per number: a count beyond what is left is damage, not an allocation.
        if n > r.left() / 24 {
            return None;
        }
        let mut x = Vec::with_capacity(n);
        for _ in 0..n {
            x.push(PrimarySample {
                value: r.f32()?,
                modified: r.u64()?,
                backup: r.f32()?,
                backup_modified: r.u64()?,
            });
        }
        Some(Self {
            rng,
            x,
            iteration,
            large_step,
            last_large_step,
            stream,
            index,
            ..self.clone()
        })
    }

    /// Starts a mutation: a large step with its probability, otherwise a small one.
    pub fn start_iteration(&mut self) {
        self.iteration += 1;
        self.large_step = self.rng.uniform() < self.large_step_probability;
    }

    /// Keeps the mutation.
    pub fn accept(&mut self) {
        if self.large_step {
            self.last_large_step = self.iteration;
        }
    }

    /// Undoes the mutation.
    pub fn reject(&mut self) {
        for xi in &mut self.x {
            if xi.modified == self.iteration {
                xi.value = xi.backup;
                xi.modified = xi.backup_modified;
            }
        }
        self.iteration -= 1;
    }

    /// Reads from stream `stream` from its first number on.
    pub fn start_stream(&mut self, stream: u32) {
        self.stream = stream;
        self.index = 0;
    }

    /// Number `i` of the bootstrap state: each stream takes sets of four Sobol dimensions in
    /// turn, so that the pairs a stream reads after `align4` are 2D Sobol points.
    fn initial_value(&self, i: usize) -> f32 {
        let (seed, depth, index) = self.initial;
        let (stream, j) = (i as u32 % STREAMS, i as u32 / STREAMS);
        let dim = 4 * (STREAMS * (j / 4) + stream) + j % 4;
        let mut s = Sampler::new(SamplerKind::Sobol, seed, depth, index, 1);
        s.skip(dim);
        s.uniform()
    }

    /// The sampler of chain `chain`: its mutations and acceptance tests draw from a stream of
    /// the chain's own, so that two chains started at the same bootstrap state still move
    /// apart.
    pub fn for_chain(mut self, chain: u64) -> Self {
        self.rng = Rng::new(self.initial.0 ^ 0x4D4C_545F_4348_4149, chain);
        self
    }

    /// A uniform number from the chain's own generator (acceptance tests), not part of the
    /// vector.
    pub fn chain_uniform(&mut self) -> f32 {
        self.rng.uniform()
    }

    /// Brings number `i` up to the current iteration: numbers not touched since the last
    /// accepted large step are drawn afresh first, then the pending mutations are applied
    /// (n small steps at once: one of deviation σ√n).
    fn ensure_ready(&mut self, i: usize) {
        if i >= self.x.len() {
            let unread = PrimarySample {
                value: f32::NAN,
                ..PrimarySample::default()
            };
            self.x.resize(i + 1, unread);
        }
        // A number never read so far holds its value in the bootstrap state (then the
        // mutations since, below), not a default 0.
        if self.x[i].value.is_nan() {
            let v = self.initial_value(i);
            let xi = &mut self.x[i];
            xi.value = v;
            xi.modified = 0;
        }
        let (iteration, last_large) = (self.iteration, self.last_large_step);
        if iteration == 0 {
            let xi = &mut self.x[i];
            xi.backup = xi.value;
            xi.backup_modified = 0;
            return;
        }
        let xi = &mut self.x[i];
        if xi.modified < last_large {
            xi.value = self.rng.uniform();
            xi.modified = last_large;
        }
        xi.backup = xi.value;
        xi.backup_modified = xi.modified;
        if self.large_step {
            xi.value = self.rng.uniform();
        } else {
            let n = (iteration - xi.modified) as f32;
            let normal = std::f32::consts::SQRT_2 * crate::math::erf_inv(2.0 * self.rng.uniform() - 1.0);
            let v = xi.value + normal * self.sigma * n.sqrt();
            xi.value = v - v.floor();
            if xi.value >= 1.0 {
                xi.value = 0.0;
            }
        }
        xi.modified = iteration;
    }
}

impl PathSampler for MltSampler {
    #[inline]
    fn uniform(&mut self) -> f32 {
        let i = (self.stream + STREAMS * self.index) as usize;
        self.index += 1;
        self.ensure_ready(i);
        self.x[i].value
    }

    #[inline]
    fn uniform2(&mut self) -> Vec2 {
        let x = self.uniform();
        Vec2::new(x, self.uniform())
    }

    #[inline]
    fn align4(&mut self) {
        self.index = self.index.next_multiple_of(4);
    }

    /// Streams already keep each subpath's numbers apart.
    #[inline]
    fn seek(&mut self, _dim: u32) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejected_mutations_restore_the_vector_and_replays_are_identical() {
        let mut a = MltSampler::new(7, 3, 4, 0.01, 0.3);
        let first: Vec<f32> = (0..6).map(|_| a.uniform()).collect();
        let mut b = MltSampler::new(7, 3, 4, 0.01, 0.3);
        let again: Vec<f32> = (0..6).map(|_| b.uniform()).collect();
        assert_eq!(first, again);
        for _ in 0..20 {
            a.start_iteration();
            a.start_stream(0);
            let moved: Vec<f32> = (0..6).map(|_| a.uniform()).collect();
            assert!(moved.iter().all(|v| (0.0..1.0).contains(v)));
            a.reject();
            let kept: Vec<f32> = (0..6).map(|k| a.x[3 * k].value).collect();
            assert_eq!(kept, first);
        }
    }

    /// Small steps move each number by about σ (wrapped), large steps anywhere.
    #[test]
    fn small_steps_are_small() {
        let mut s = MltSampler::new(1, 1, 4, 0.01, 0.0);
        let x0 = s.uniform();
        let mut total = 0.0;
        for _ in 0..1000 {
            s.start_iteration();
            s.start_stream(0);
            let x = s.uniform();
            let d = (x - x0).abs();
            total += d.min(1.0 - d);
            s.reject();
        }
        let mean = total / 1000.0;
        // E|N(0, σ)| = σ √(2/π) ≈ 0.008.
        assert!((mean - 0.008).abs() < 0.0015, "{mean}");
    }
}
