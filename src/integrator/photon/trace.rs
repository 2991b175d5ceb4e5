//! Photon tracing: photons leave the lights (chosen by power) along emission samples and
//! scatter through the scene by BSDF sampling in importance mode, with Russian roulette that
//! keeps their power about constant (pbrt-v3 SPPM). A photon is recorded at every hit on a
//! surface with a non-delta part.
//!
//! Photon `i` draws its random numbers from a stream seeded by hash(seed, i), and the records
//! are kept in photon order, so the result never depends on the thread count.

use super::Photon;
use crate::light::SceneSphere;
use crate::material::TransportMode;
use crate::math::Ray;
use crate::sampling::{hash_u64, Rng};
use crate::scene::Scene;
use crate::spectrum::Wavelengths;
use std::time::Instant;

/// Photons traced per parallel work item.
const CHUNK: u64 = 2048;

/// The photons recorded by one tracing pass.
#[derive(Clone, Debug, Default)]
pub struct TracedPhotons {
    /// Every recorded hit, in photon order; powers already divided by the photon count.
    pub photons: Vec<Photon>,
    /// Photon paths started.
    pub emitted: u64,
    /// Rays traced.
    pub rays: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The scene's bounding sphere, through whose disk lights at infinity shoot.
pub fn scene_sphere(scene: &Scene) -> SceneSphere {
    let b = scene.bounds();
    let center = if b.is_empty() {
        crate::math::Vec3A::ZERO
    } else {
        b.center()
    };
    SceneSphere {
        center,
        radius: scene.radius(),
    }
}

/// Traces the photons with indices `first..first + count` of a render with `seed`, each
/// scattering at most `max_depth` times, and keeps those for which `keep` is true. Powers are
/// divided by `count`, so a sum of powers is a flux.
pub fn trace_photons(
    scene: &Scene,
    first: u64,
    count: u64,
    seed: u64,
    max_depth: u32,
    keep: &(dyn Fn(&Photon) -> bool + Sync),
) -> TracedPhotons {
    use rayon::prelude::*;
    let start = Instant::now();
    let Some(dist) = &scene.light_distribution else {
        return TracedPhotons {
            emitted: count,
            ..Default::default()
        };
    };
    let sphere = scene_sphere(scene);
    let scale = 1.0 / count.max(1) as f32;
    let chunks: Vec<(Vec<Photon>, u64)> = (0..count.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut rays = 0u64;
            for i in first + c * CHUNK..first + ((c + 1) * CHUNK).min(count) {
                let key = hash_u64(seed ^ hash_u64(i ^ 0x7068_6F74_6F6E));
                let mut rng = Rng::new(key, hash_u64(key));
                rays += trace_one(scene, dist, &sphere, &mut rng, scale, max_depth, keep, &mut out);
            }
            (out, rays)
        })
        .collect();
    let mut photons = Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
    let mut rays = 0;
    for (c, r) in chunks {
        photons.extend_from_slice(&c);
        rays += r;
    }
    TracedPhotons {
        photons,
        emitted: count,
        rays,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// One photon path; returns the rays it traced.
#[allow(clippy::too_many_arguments)]
fn trace_one(
    scene: &Scene,
    dist: &crate::sampling::Distribution1D,
    sphere: &SceneSphere,
    rng: &mut Rng,
    scale: f32,
    max_depth: u32,
    keep: &(dyn Fn(&Photon) -> bool + Sync),
    out: &mut Vec<Photon>,
) -> u64 {
    let (light, _) = dist.sample(rng.uniform());
    let pmf = dist.pmf(light);
    let (u_pos, u_dir, uc) = (rng.uniform2(), rng.uniform2(), rng.uniform());
    if pmf <= 0.0 {
        return 0;
    }
    // A spectral photon carries four wavelengths of its own (drawn only in spectral mode, so
    // that RGB photon maps are unchanged); what it deposits is their linear RGB.
    let mut wl = if scene.film.spectral {
        Wavelengths::sample(rng.uniform())
    } else {
        Wavelengths::Rgb
    };
    let Some(e) = scene.lights[light].sample_le(&scene.shapes, sphere, u_pos, u_dir, uc, &wl) else {
        return 0;
    };
    let mut beta = e.weight() * (scale / pmf);
    if beta.is_black() || !beta.is_finite() {
        return 0;
    }
    let mut ray = Ray::new(e.origin, e.dir);
    let mut rays = 0;
    // True while every bounce so far was specular: the next record closes an L S+ D path.
    let mut specular_only = true;
    let mut depth = 0u32;
    loop {
        rays += 1;
        let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
            break;
        };
        let it = scene.interaction(&ray, &hit);
        let bsdf = scene.bsdf(&it, &mut wl);
        if bsdf.has_smooth_part() {
            let ph = Photon::new(it.geo.p, it.wo, wl.to_rgb(beta), depth, depth > 0 && specular_only);
            if keep(&ph) {
                out.push(ph);
            }
        }
        if depth + 1 >= max_depth {
            break;
        }
        let wo = it.frame.to_local(it.wo);
        let Some(bs) = bsdf.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Importance) else {
            break;
        };
        let wi = it.frame.to_world(bs.wi);
        // Shading normals make importance transport non-symmetric (Veach 1997, §5.3):
        // |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|), 1 where the shading normal is the true one (as
        // pbrt-v3's CorrectShadingNormal and BDPT's).
        let correction = super::super::bdpt::vertex::correct_shading_normal(
            it.geo.n,
            it.geo.ns,
            it.wo,
            wi,
            TransportMode::Importance,
        );
        if correction == 0.0 {
            break;
        }
        let next = beta * bs.weight * correction;
        if next.is_black() || !next.is_finite() {
            break;
        }
        // Russian roulette on the change of throughput: survive with q = min(1, |β'|/|β|) and
        // divide by it, so surviving photons keep about the power they had.
        // (Spectral photons weigh all four lanes: a lane may carry the whole flux.)
        let q = if wl.is_spectral() {
            next.0.element_sum() / beta.0.element_sum()
        } else {
            next.luminance() / beta.luminance()
        }
        .min(1.0);
        if q.is_nan() || q <= 0.0 || rng.uniform() >= q {
            break;
        }
        beta = next / q;
        specular_only &= bs.delta;
        depth += 1;
        ray = it.spawn_ray(wi);
    }
    rays
}
