//! Debugging and AOV views: ambient occlusion, shading normals, albedo.

use super::{Integrator, RayStats};
use crate::math::Ray;
use crate::sampling::{square_to_cosine_hemisphere, Sampler};
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// Ambient occlusion: the cosine-weighted fraction of the hemisphere (on the side of the
/// viewer) not blocked within `max_distance`; 1 on open ground, darker in creases.
#[derive(Clone, Debug, PartialEq)]
pub struct AmbientOcclusion {
    /// Occlusion rays per camera sample.
    pub samples: u32,
    /// Blockers farther than this do not count.
    pub max_distance: f32,
}

impl Integrator for AmbientOcclusion {
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, _wl: &mut Wavelengths) -> Spectrum {
        stats.camera += 1;
        let Some(hit) = scene.intersect(ray, f32::INFINITY) else {
            return Spectrum::ZERO;
        };
        let it = scene.interaction(ray, &hit);
        let flip = if it.frame.to_local(it.wo).z < 0.0 { -1.0 } else { 1.0 };
        let mut open = 0u32;
        for _ in 0..self.samples {
            let mut w = square_to_cosine_hemisphere(rng.uniform2());
            w.z *= flip;
            let r = it.spawn_ray(it.frame.to_world(w));
            stats.shadow += 1;
            if !scene.occluded(&r, self.max_distance) {
                open += 1;
            }
        }
        Spectrum::splat(open as f32 / self.samples as f32)
    }
}

/// What a debugging view shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// Shading normal mapped to colour, (n + 1)/2.
    Normals,
    /// The BSDF's albedo (reflectance) at the first hit.
    Albedo,
    /// The world-space shading normal, components in [−1, 1] (for EXR AOVs).
    Normal,
    /// Distance along the camera ray to the first hit (0 where nothing is hit).
    Depth,
}

impl Integrator for Aov {
    fn li(
        &self,
        scene: &Scene,
        ray: &Ray,
        _rng: &mut Sampler,
        stats: &mut RayStats,
        _wl: &mut Wavelengths,
    ) -> Spectrum {
        stats.camera += 1;
        let Some(hit) = scene.intersect(ray, f32::INFINITY) else {
            return Spectrum::ZERO;
        };
        let it = scene.interaction(ray, &hit);
        match self {
            Aov::Normals => Spectrum::from_vec3a((it.geo.ns + crate::math::Vec3A::ONE) * 0.5),
            Aov::Albedo => scene.bsdf(&it, &mut Wavelengths::Rgb).albedo(),
            Aov::Normal => Spectrum::from_vec3a(it.geo.ns),
            Aov::Depth => Spectrum::splat(hit.t * ray.d.length()),
        }
    }
}
