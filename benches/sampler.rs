//! Sampler throughput: `cargo bench --bench sampler`. Each iteration draws the first 16
//! dimensions (8 pairs, as a camera sample with three path vertices uses them) of 4,096
//! camera samples (64 pixels × 64 samples); the counter is 2D samples, so divan reports pairs
//! per second for each sampler.

use divan::counter::ItemsCount;
use divan::Bencher;
use lancer::math::Vec2;
use lancer::sampling::{Sampler, SamplerKind};

fn main() {
    divan::main();
}

const KINDS: [SamplerKind; 3] = [SamplerKind::Sobol, SamplerKind::Stratified, SamplerKind::Independent];

#[divan::bench(args = KINDS, sample_count = 20)]
fn pairs(bencher: Bencher, kind: SamplerKind) {
    bencher.counter(ItemsCount::new(64usize * 64 * 8)).bench(|| {
        let mut sum = Vec2::ZERO;
        for pixel in 0..64u64 {
            for index in 0..64u32 {
                let mut s = Sampler::new(kind, 1, pixel, index, 64);
                for _ in 0..8 {
                    sum += s.uniform2();
                }
            }
        }
        divan::black_box(sum)
    });
}
