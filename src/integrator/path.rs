//! Unidirectional path tracing with next-event estimation and multiple importance sampling
//! (Veach & Guibas 1995, power heuristic), written as pbrt-v4's `PathIntegrator::Li`: at every
//! vertex, emission found by the BSDF-sampled ray is weighted against light sampling, one light
//! (chosen by power) is sampled with a shadow ray, and the path continues by BSDF sampling with
//! Russian roulette after `rr_depth` bounces.

use super::{Integrator, RayStats};
use crate::material::TransportMode;
use crate::math::{Ray, Vec2, Vec3A};
use crate::sampling::Sampler;
use crate::scene::{Interaction, Scene};
use crate::spectrum::{Spectrum, Wavelengths};

/// Parameters of the path tracer.
#[derive(Clone, Debug, PartialEq)]
pub struct PathTracer {
    /// Most scattering events (1 = direct light only, `None` = unlimited).
    pub max_depth: Option<u32>,
    /// Bounces before Russian roulette starts.
    pub rr_depth: u32,
}

/// Power heuristic with β = 2: w = p_a² / (p_a² + p_b²).
#[inline]
pub fn power_heuristic(pa: f32, pb: f32) -> f32 {
    let (a, b) = (pa * pa, pb * pb);
    if a.is_infinite() {
        return 1.0;
    }
    if a + b > 0.0 {
        a / (a + b)
    } else {
        0.0
    }
}

/// One light sample at `it` by the scene's light distribution, MIS-weighted against the BSDF
/// when the light is not a delta: Σ f·Li·|cos|·w/p. Shared with the `direct` integrator.
pub fn sample_one_light(
    scene: &Scene,
    it: &Interaction,
    bsdf: &crate::material::Bsdf,
    wo: Vec3A,
    rng: &mut Sampler,
    stats: &mut RayStats,
    wl: &Wavelengths,
) -> Spectrum {
    let u_select = rng.uniform();
    light_sample(scene, it, bsdf, wo, u_select, rng.uniform2(), stats, true, wl)
}

/// One light sample at `it` by the scene's light distribution, without MIS: Σ f·Li·|cos|/p,
/// for integrators (photon mapping) that never count emission found by BSDF sampling.
pub fn sample_one_light_unweighted(
    scene: &Scene,
    it: &Interaction,
    bsdf: &crate::material::Bsdf,
    wo: Vec3A,
    rng: &mut Sampler,
    stats: &mut RayStats,
    wl: &Wavelengths,
) -> Spectrum {
    let u_select = rng.uniform();
    light_sample(scene, it, bsdf, wo, u_select, rng.uniform2(), stats, false, wl)
}

/// One light sample: `u_select` picks the light, `u` the point on it.
#[allow(clippy::too_many_arguments)]
#[inline]
fn light_sample(
    scene: &Scene,
    it: &Interaction,
    bsdf: &crate::material::Bsdf,
    wo: Vec3A,
    u_select: f32,
    u: Vec2,
    stats: &mut RayStats,
    mis: bool,
    wl: &Wavelengths,
) -> Spectrum {
    let Some(dist) = &scene.light_distribution else {
        return Spectrum::ZERO;
    };
    let (index, _) = dist.sample(u_select);
    let pmf = dist.pmf(index);
    let light = &scene.lights[index];
    if let crate::light::Light::Area(a) = light {
        if a.prim == it.prim && !a.lights_itself(&scene.shapes[a.prim as usize]) {
            return Spectrum::ZERO;
        }
    }
    let Some(ls) = light.sample_li(&scene.shapes, it.geo.p, u, wl) else {
        return Spectrum::ZERO;
    };
    if ls.li.is_black() || ls.pdf <= 0.0 {
        return Spectrum::ZERO;
    }
    let wi = it.frame.to_local(ls.wi);
    let f = bsdf.eval(wo, wi, TransportMode::Radiance) * wi.z.abs();
    if f.is_black() {
        return Spectrum::ZERO;
    }
    stats.shadow += 1;
    let (ray, t_max) = it.shadow_ray(&ls);
    if scene.occluded(&ray, t_max) {
        return Spectrum::ZERO;
    }
    let p_light = ls.pdf * pmf;
    if ls.is_delta || !mis {
        f * ls.li / p_light
    } else {
        let w = power_heuristic(p_light, bsdf.pdf(wo, wi));
        f * ls.li * (w / p_light)
    }
}

/// The MIS weight of emission found by a BSDF-sampled ray that left `prev` with density
/// `pdf_bsdf` and reached the emitter `light` at point `p` with normal `n`.
pub fn emission_weight(scene: &Scene, light: u32, prev: Vec3A, p: Vec3A, n: Vec3A, pdf_bsdf: f32) -> f32 {
    let Some(dist) = &scene.light_distribution else {
        return 1.0;
    };
    let l = &scene.lights[light as usize];
    let p_light = dist.pmf(light as usize) * l.pdf_li(&scene.shapes, prev, p, n);
    power_heuristic(pdf_bsdf, p_light)
}

/// The next number of `rng` when `needed`; otherwise its dimension is skipped (never
/// computed) and the value, which nobody reads, is 0.
#[inline]
fn draw_if(rng: &mut Sampler, needed: bool) -> f32 {
    if needed {
        rng.uniform()
    } else {
        rng.skip(1);
        0.0
    }
}

impl Integrator for PathTracer {
    fn li(
        &self,
        scene: &Scene,
        camera_ray: &Ray,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
    ) -> Spectrum {
        stats.camera += 1;
        let mut l = Spectrum::ZERO;
        let mut beta = Spectrum::ONE;
        let mut ray = *camera_ray;
        let mut specular_bounce = true;
        let mut pdf_bsdf = 1.0f32;
        let mut prev_p = ray.o;
        let mut depth = 0u32;
        loop {
            let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
                // Escaped: the environment, MIS-weighted unless reached by a delta bounce.
                let le = scene.escaped(&ray, wl);
                if !le.is_black() {
                    let w = match scene.environment {
                        Some(e) if !specular_bounce => {
                            emission_weight(scene, e, prev_p, prev_p + ray.d, ray.d, pdf_bsdf)
                        }
                        _ => 1.0,
                    };
                    l += beta * le * w;
                }
                break;
            };
            let it = scene.interaction(&ray, &hit);
            // Emission at the hit, weighted against the light sampling of the previous vertex.
            let le = scene.emitted(&it, wl);
            if let (false, Some(light)) = (le.is_black(), it.light) {
                let w = if specular_bounce {
                    1.0
                } else {
                    emission_weight(scene, light, prev_p, it.geo.p, it.geo.n, pdf_bsdf)
                };
                l += beta * le * w;
            }
            if self.max_depth.is_some_and(|m| depth >= m) {
                break;
            }
            let bsdf = scene.bsdf(&it, wl);
            let wo = it.frame.to_local(it.wo);
            // This vertex's random numbers: one set of four holds the light point and the BSDF
            // direction (a 2D Sobol sample each); the next set holds the 1D decisions (light,
            // lobe, Russian roulette), computed only when one of them is needed.
            rng.align4();
            let u_light = rng.uniform2();
            let u_bsdf = rng.uniform2();
            let several_lights = scene.light_distribution.as_ref().is_some_and(|d| d.len() > 1);
            let u_select = draw_if(rng, several_lights);
            let uc = draw_if(rng, bsdf.uses_uc());
            if bsdf.has_smooth_part() {
                l += beta * light_sample(scene, &it, &bsdf, wo, u_select, u_light, stats, true, wl);
            }
            let Some(bs) = bsdf.sample(wo, uc, u_bsdf, TransportMode::Radiance) else {
                break;
            };
            if bs.weight.is_black() || !bs.weight.is_finite() {
                break;
            }
            beta *= bs.weight;
            specular_bounce = bs.delta;
            pdf_bsdf = bs.pdf;
            prev_p = it.geo.p;
            ray = it.spawn_ray(it.frame.to_world(bs.wi));
            stats.secondary += 1;
            depth += 1;
            // Russian roulette: survive with probability q = max throughput (at most 1), so the
            // estimate stays unbiased (beta / q).
            if depth >= self.rr_depth {
                let q = beta.max_component().min(1.0);
                if q < 1.0 {
                    if rng.uniform() >= q {
                        break;
                    }
                    beta = beta / q;
                }
            }
        }
        l
    }
}
