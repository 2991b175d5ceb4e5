//! Whitted ray tracing (Whitted 1980, "An Improved Illumination Model for Shaded Display"),
//! made physical: direct light from point lights (hard shadows) and area lights (sampled,
//! soft shadows) at diffuse and Phong surfaces, emission seen directly, and recursion along
//! perfect mirror reflection and Fresnel-weighted refraction. No ambient term.

use super::{Integrator, RayStats};
use crate::material::{Bsdf, TransportMode};
use crate::math::Ray;
use crate::sampling::Sampler;
use crate::scene::{Interaction, Scene};
use crate::spectrum::{Spectrum, Wavelengths};

/// Parameters of the Whitted integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct Whitted {
    /// Most specular bounces after the camera ray.
    pub max_depth: u32,
    /// Samples per area light at each diffuse or Phong hit.
    pub light_samples: u32,
}

/// Below this throughput a branch of the specular tree is continued by Russian roulette
/// (unbiased: survivors are divided by their survival probability), so a glass sphere's
/// tree of internal reflections does not grow as 2^depth.
const ROULETTE_BELOW: f32 = 0.05;

impl Integrator for Whitted {
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, wl: &mut Wavelengths) -> Spectrum {
        stats.camera += 1;
        self.trace(scene, ray, 0, 1.0, rng, stats, wl)
    }
}

impl Whitted {
    /// Radiance along `ray`, `depth` specular bounces after the camera, with path throughput
    /// `beta` (used only to decide Russian roulette).
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &self,
        scene: &Scene,
        ray: &Ray,
        depth: u32,
        beta: f32,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
    ) -> Spectrum {
        let Some(hit) = scene.intersect(ray, f32::INFINITY) else {
            return scene.escaped(ray, wl);
        };
        let it = scene.interaction(ray, &hit);
        // Emission seen directly (camera rays and specular chains).
        let mut l = scene.emitted(&it, wl);
        let bsdf = scene.bsdf(&it, wl);
        let wo = it.frame.to_local(it.wo);
        if bsdf.has_smooth_part() {
            l += self.direct(scene, &it, &bsdf, rng, stats, wl);
        }
        if depth >= self.max_depth {
            return l;
        }
        let lobes = bsdf.specular(wo, TransportMode::Radiance);
        for lobe in [lobes.reflection, lobes.transmission].into_iter().flatten() {
            let w = lobe.weight.max_component();
            if w <= 0.0 {
                continue;
            }
            let mut weight = lobe.weight;
            let b = beta * w;
            let b = if b < ROULETTE_BELOW {
                let q = b / ROULETTE_BELOW;
                if rng.uniform() >= q {
                    continue;
                }
                weight = weight / q;
                ROULETTE_BELOW
            } else {
                b
            };
            let wi = it.frame.to_world(lobe.wi);
            stats.secondary += 1;
            let next = it.spawn_ray(wi);
            l += weight * self.trace(scene, &next, depth + 1, b, rng, stats, wl);
        }
        l
    }

    /// Direct light Σ f·Li·|cos θ| / pdf from every light, with one shadow ray per sample.
    fn direct(
        &self,
        scene: &Scene,
        it: &Interaction,
        bsdf: &Bsdf,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &Wavelengths,
    ) -> Spectrum {
        let wo = it.frame.to_local(it.wo);
        let mut l = Spectrum::ZERO;
        for light in &scene.lights {
            if let crate::light::Light::Area(a) = light {
                if a.prim == it.prim && !a.lights_itself(&scene.shapes[a.prim as usize]) {
                    continue;
                }
            }
            let n = if light.is_delta() { 1 } else { self.light_samples };
            let mut sum = Spectrum::ZERO;
            for _ in 0..n {
                let u = rng.uniform2();
                let Some(ls) = light.sample_li(&scene.shapes, it.geo.p, u, wl) else {
                    continue;
                };
                let wi = it.frame.to_local(ls.wi);
                let f = bsdf.eval(wo, wi, TransportMode::Radiance);
                if f.is_black() {
                    continue;
                }
                stats.shadow += 1;
                let (ray, t_max) = it.shadow_ray(&ls);
                if scene.occluded(&ray, t_max) {
                    continue;
                }
                sum += f * ls.li * (wi.z.abs() / ls.pdf);
            }
            l += sum / n as f32;
        }
        l
    }
}
