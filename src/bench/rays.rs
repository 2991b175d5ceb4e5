//! The two ray sets of `bench-trace`, generated exactly as specified (issue "Real meshes under
//! a BVH that rivals Embree").

use crate::math::{Ray, Vec3A};
use crate::sampling::hash_u64;

/// Seed of the incoherent set.
pub const BENCH_SEED: u64 = 20240601;

/// Uniform number of stream `i`: the SplitMix64 counter hash z = SEED + (i+1)·φ64 mixed by
/// the SplitMix64 finaliser, u = (z >> 40)·2⁻²⁴.
pub fn splitmix_uniform(seed: u64, i: u64) -> f64 {
    let z = hash_u64(seed.wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15)));
    (z >> 40) as f64 * (1.0 / 16_777_216.0)
}

/// 1024 × 1024 pinhole rays through pixel centres from (0, 0, 3) looking down −z with a
/// half-angle of 20° (y outer, x inner).
pub fn coherent_rays() -> Vec<Ray> {
    let n = 1024;
    let t = 20f64.to_radians().tan();
    let mut rays = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let dx = (2.0 * (x as f64 + 0.5) / n as f64 - 1.0) * t;
            let dy = (1.0 - 2.0 * (y as f64 + 0.5) / n as f64) * t;
            let len = (dx * dx + dy * dy + 1.0).sqrt();
            rays.push(Ray::new(
                Vec3A::new(0.0, 0.0, 3.0),
                Vec3A::new((dx / len) as f32, (dy / len) as f32, (-1.0 / len) as f32),
            ));
        }
    }
    rays
}

/// 1,048,576 rays from uniform points of the box [lo, hi] in uniform directions; ray k uses
/// the streams 5k … 5k+4 (origin x, y, z; then z = 1 − 2u₃ and φ = 2πu₄), in f64.
pub fn incoherent_rays(lo: [f32; 3], hi: [f32; 3]) -> Vec<Ray> {
    let n = 1 << 20;
    (0..n as u64)
        .map(|k| {
            let u = |j: u64| splitmix_uniform(BENCH_SEED, 5 * k + j);
            let o = |a: usize, j: u64| lo[a] as f64 + u(j) * (hi[a] as f64 - lo[a] as f64);
            let z = 1.0 - 2.0 * u(3);
            let phi = 2.0 * std::f64::consts::PI * u(4);
            let r = (1.0 - z * z).max(0.0).sqrt();
            Ray::new(
                Vec3A::new(o(0, 0) as f32, o(1, 1) as f32, o(2, 2) as f32),
                Vec3A::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_reference_values() {
        // The reference SplitMix64 sequence for seed 0 starts 0xE220A8397B1DCDAF.
        assert_eq!(hash_u64(0), 0xE220_A839_7B1D_CDAF);
        let u = splitmix_uniform(0, 0);
        assert_eq!(u, (0xE220_A839_7B1D_CDAFu64 >> 40) as f64 / 16_777_216.0);
        let rays = coherent_rays();
        assert_eq!(rays.len(), 1 << 20);
        assert!((rays[0].d.length() - 1.0).abs() < 1e-6);
        // Top-left pixel looks up and to the left.
        assert!(rays[0].d.x < 0.0 && rays[0].d.y > 0.0);
    }
}
