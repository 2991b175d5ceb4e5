//! Direct illumination ("illumination directe"): light arriving at the first visible surface
//! straight from the emitters, estimated by light sampling and BSDF sampling combined by MIS
//! (as Mitsuba's `direct`), without any further bounce.

use super::path::{emission_weight, sample_one_light};
use super::{Integrator, RayStats};
use crate::material::TransportMode;
use crate::math::Ray;
use crate::sampling::Sampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// Parameters of the direct-lighting integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct Direct {
    /// Light samples per camera sample.
    pub emitter_samples: u32,
    /// BSDF samples per camera sample.
    pub bsdf_samples: u32,
}

impl Integrator for Direct {
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, wl: &mut Wavelengths) -> Spectrum {
        stats.camera += 1;
        let Some(hit) = scene.intersect(ray, f32::INFINITY) else {
            return scene.escaped(ray, wl);
        };
        let it = scene.interaction(ray, &hit);
        let mut l = scene.emitted(&it, wl);
        let bsdf = scene.bsdf(&it, wl);
        let wo = it.frame.to_local(it.wo);
        if !bsdf.has_smooth_part() {
            return l;
        }
        // Light sampling (MIS weights already include the BSDF strategy at its own count).
        let (ne, nb) = (self.emitter_samples as f32, self.bsdf_samples as f32);
        for _ in 0..self.emitter_samples {
            l += sample_one_light(scene, &it, &bsdf, wo, rng, stats, wl) / ne;
        }
        // BSDF sampling: emission reached by the sampled rays, weighted against light sampling.
        for _ in 0..self.bsdf_samples {
            let Some(bs) = bsdf.sample(wo, rng.uniform(), rng.uniform2(), TransportMode::Radiance) else {
                continue;
            };
            if bs.delta {
                continue; // delta lobes are not "direct" light from a smooth surface
            }
            let next = it.spawn_ray(it.frame.to_world(bs.wi));
            stats.secondary += 1;
            match scene.intersect(&next, f32::INFINITY) {
                Some(h) => {
                    let e = scene.interaction(&next, &h);
                    let le = scene.emitted(&e, wl);
                    if let (false, Some(light)) = (le.is_black(), e.light) {
                        let w = emission_weight(scene, light, it.geo.p, e.geo.p, e.geo.n, bs.pdf);
                        l += bs.weight * le * (w / nb);
                    }
                }
                None => {
                    let le = scene.escaped(&next, wl);
                    if let (false, Some(env)) = (le.is_black(), scene.environment) {
                        let w = emission_weight(scene, env, it.geo.p, it.geo.p + next.d, next.d, bs.pdf);
                        l += bs.weight * le * (w / nb);
                    }
                }
            }
        }
        // The power-heuristic weights of the two strategies sum to one for every direction, so
        // the estimate stays unbiased whatever the two sample counts.
        l
    }
}
