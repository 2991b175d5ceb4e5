//! Photon mapping (Jensen 1996, "Global Illumination using Photon Maps") and, in
//! [`crate::integrator::sppm`], its progressive form.
//!
//! Two passes. The photon pass ([`trace_photons`]) shoots photons from the lights and records
//! them on non-delta surfaces in two kd-trees ([`KdTree`]): the *caustic map* (from
//! `caustic_photons` paths, the photons whose path so far is L S+ D) and the *global map*
//! (from `photons` paths, every photon; or, when the indirect light is read from the map
//! directly, only those with a diffuse bounce before).
//! The camera pass ([`PhotonIntegrator::li`]) splits the light leaving a visible surface
//! into disjoint parts, so nothing is counted twice:
//! - emission seen directly or through specular surfaces;
//! - direct light (L D), by light sampling with shadow rays;
//! - caustics (L S+ D), by the radiance estimate from the caustic map;
//! - indirect diffuse light (L …D D), by a final gather (`final_gather` BSDF-sampled rays
//!   that read the global map where they land; emitters they hit are left out, being direct
//!   light) or, with `final_gather = 0`, straight from the map of indirect photons;
//! - specular reflection and refraction, by recursion along one lobe chosen at random.

mod kdtree;
mod trace;

pub use kdtree::{KdTree, Neighbour};
pub use trace::{scene_sphere, trace_photons, TracedPhotons};

use super::{Integrator, RayStats};
use crate::material::{Bsdf, TransportMode};
use crate::math::{Ray, Vec3A, PI};
use crate::sampling::Sampler;
use crate::scene::{Interaction, Scene};
use crate::spectrum::{Spectrum, Wavelengths};
use std::time::Instant;

/// A photon recorded on a surface: 40 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    /// Position.
    pub p: [f32; 3],
    /// Unit direction back towards where the photon came from (world space).
    pub wi: [f32; 3],
    /// Flux it carries (W), already divided by the number of photons shot.
    pub power: [f32; 3],
    /// Bounces before this hit (0 = straight from the light) in the low 31 bits; the top bit
    /// says the path so far was specular only (a caustic photon).
    flags: u32,
}

const CAUSTIC: u32 = 1 << 31;

impl Photon {
    /// A record at `p` of a photon arriving from `wi` with `power` after `depth` bounces.
    pub fn new(p: Vec3A, wi: Vec3A, power: Spectrum, depth: u32, caustic: bool) -> Self {
        Self {
            p: p.to_array(),
            wi: wi.to_array(),
            power: power.to_array(),
            flags: depth.min(CAUSTIC - 1) | if caustic { CAUSTIC } else { 0 },
        }
    }

    /// Position.
    #[inline]
    pub fn position(&self) -> Vec3A {
        Vec3A::from_array(self.p)
    }

    /// Direction towards where it came from.
    #[inline]
    pub fn incoming(&self) -> Vec3A {
        Vec3A::from_array(self.wi)
    }

    /// Flux.
    #[inline]
    pub fn flux(&self) -> Spectrum {
        Spectrum::from_array(self.power)
    }

    /// Bounces before this hit (0 = direct from a light).
    #[inline]
    pub fn depth(&self) -> u32 {
        self.flags & !CAUSTIC
    }

    /// True when every bounce before this hit was specular and there was at least one.
    #[inline]
    pub fn is_caustic(&self) -> bool {
        self.flags & CAUSTIC != 0
    }
}

/// The kernel that weights photons by distance in a radiance estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelFilter {
    /// Constant: 1/(π r²).
    Box,
    /// Jensen's cone filter: weight 1 − d/r, normalised by 3/(π r²) (sharper caustics).
    #[default]
    Cone,
    /// Epanechnikov: 2/(π r²) · (1 − d²/r²), the kernel of least mean integrated error.
    Epanechnikov,
}

impl KernelFilter {
    /// Density weight of a photon at squared distance `d2` in a disk of squared radius `r2`
    /// (integrates to 1 over the disk).
    #[inline]
    pub fn weight(self, d2: f32, r2: f32) -> f32 {
        match self {
            KernelFilter::Box => 1.0 / (PI * r2),
            KernelFilter::Cone => (1.0 - (d2 / r2).sqrt()).max(0.0) * 3.0 / (PI * r2),
            KernelFilter::Epanechnikov => (1.0 - d2 / r2).max(0.0) * 2.0 / (PI * r2),
        }
    }
}

/// Density estimate Σ K(d)·g(photon) over the `k` photons of `map` nearest to `p` within
/// `max_radius`: with g = f(wo, wi)·Φ it estimates reflected radiance, with g = Φ irradiance.
pub fn estimate(
    map: &KdTree,
    p: Vec3A,
    k: usize,
    max_radius: f32,
    filter: KernelFilter,
    g: impl Fn(&Photon) -> Spectrum,
) -> Spectrum {
    if map.is_empty() {
        return Spectrum::ZERO;
    }
    let mut sum = Spectrum::ZERO;
    map.knn(p, k, max_radius * max_radius, |found, r2| {
        if r2 <= 0.0 {
            return;
        }
        for n in found {
            let ph = &map.photons()[n.index as usize];
            sum += g(ph) * filter.weight(n.d2, r2);
        }
    });
    sum
}

/// Parameters of `type = "photon"`.
#[derive(Clone, Debug, PartialEq)]
pub struct PhotonMapper {
    /// Photon paths shot from the lights for the global map.
    pub photons: u64,
    /// Photon paths shot for the caustic map (a pass of its own that keeps caustic photons
    /// only, so caustics can be sharp without a large global map).
    pub caustic_photons: u64,
    /// Photons per radiance estimate of the caustic map (and of the global map when it is
    /// read directly).
    pub k: u32,
    /// Photons per estimate of the global map at final-gather hits (fewer than `k`: the
    /// gather averages many of them).
    pub gather_k: u32,
    /// Largest search radius of an estimate.
    pub max_radius: f32,
    /// Weighting of photons by distance.
    pub filter: KernelFilter,
    /// Final-gather rays per visible diffuse point (0 = read the global map directly).
    pub final_gather: u32,
    /// Most scattering events of a photon path, and most specular bounces of a camera path.
    pub max_depth: u32,
}

/// What the photon pass did, for the CLI and `--stats-json`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PhotonReport {
    /// Photon paths shot.
    pub emitted: u64,
    /// Photons in the caustic map.
    pub caustic_photons: usize,
    /// Photons in the global (or indirect) map.
    pub global_photons: usize,
    /// Rays traced by the photon pass.
    pub rays: u64,
    /// Seconds to trace the photons.
    pub trace_seconds: f64,
    /// Seconds to build the kd-trees.
    pub build_seconds: f64,
    /// Bytes held by the kd-trees.
    pub memory_bytes: usize,
}

/// The photon mapper with its maps built: what renders the camera pass.
#[derive(Clone, Debug)]
pub struct PhotonIntegrator {
    /// The parameters.
    pub config: PhotonMapper,
    /// Photons of L S+ D paths.
    pub caustic: KdTree,
    /// All photons (final gather) or those after a diffuse bounce (direct reading).
    pub global: KdTree,
    /// Statistics of the photon pass.
    pub report: PhotonReport,
}

impl PhotonIntegrator {
    /// Runs the photon pass of a render with `seed` (in the current rayon pool).
    pub fn new(scene: &Scene, config: &PhotonMapper, seed: u64) -> Self {
        let gather = config.final_gather > 0;
        let global = trace_photons(scene, 0, config.photons, seed, config.max_depth, &|p| {
            gather || (p.depth() > 0 && !p.is_caustic())
        });
        let caustic = trace_photons(
            scene,
            0,
            config.caustic_photons,
            seed ^ 0xCA05_71C5,
            config.max_depth,
            &Photon::is_caustic,
        );
        let start = Instant::now();
        let (emitted, rays) = (global.emitted + caustic.emitted, global.rays + caustic.rays);
        let trace_seconds = global.seconds + caustic.seconds;
        let (caustic, global) = rayon::join(|| KdTree::build(caustic.photons), || KdTree::build(global.photons));
        let report = PhotonReport {
            emitted,
            caustic_photons: caustic.len(),
            global_photons: global.len(),
            rays,
            trace_seconds,
            build_seconds: start.elapsed().as_secs_f64(),
            memory_bytes: caustic.memory_bytes() + global.memory_bytes(),
        };
        Self {
            config: config.clone(),
            caustic,
            global,
            report,
        }
    }

    /// Radiance reflected at `it` towards `wo` estimated from the `k` nearest photons of `map`.
    /// Photons hold linear RGB flux (a spectral photon's own wavelengths turned into RGB when
    /// it was stored, negative channels kept); a spectral camera sample reads it upsampled as an
    /// illuminant, its positive and negative parts apart (nothing clamped).
    fn reflected(&self, map: &KdTree, k: u32, it: &Interaction, bsdf: &Bsdf, wo: Vec3A, wl: &Wavelengths) -> Spectrum {
        let c = &self.config;
        estimate(map, it.geo.p, k as usize, c.max_radius, c.filter, |ph| {
            let wi = it.frame.to_local(ph.incoming());
            bsdf.eval(wo, wi, TransportMode::Radiance) * wl.illuminant_signed(ph.flux())
        })
    }

    /// Radiance along `ray` at specular depth `depth`.
    fn radiance(
        &self,
        scene: &Scene,
        ray: &Ray,
        depth: u32,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
    ) -> Spectrum {
        let Some(hit) = scene.intersect(ray, f32::INFINITY) else {
            return scene.escaped(ray, wl);
        };
        let it = scene.interaction(ray, &hit);
        let mut l = scene.emitted(&it, wl);
        let bsdf = scene.bsdf(&it, wl);
        let wo = it.frame.to_local(it.wo);
        if bsdf.has_smooth_part() {
            l += super::path::sample_one_light_unweighted(scene, &it, &bsdf, wo, rng, stats, wl);
            l += self.reflected(&self.caustic, self.config.k, &it, &bsdf, wo, wl);
            l += if self.config.final_gather > 0 {
                self.final_gather(scene, &it, &bsdf, wo, rng, stats, wl)
            } else {
                self.reflected(&self.global, self.config.k, &it, &bsdf, wo, wl)
            };
        }
        if depth < self.config.max_depth {
            if let Some((wi, weight)) = pick_specular(&bsdf, wo, rng.uniform()) {
                stats.secondary += 1;
                let next = it.spawn_ray(it.frame.to_world(wi));
                l += weight * self.radiance(scene, &next, depth + 1, rng, stats, wl);
            }
        }
        l
    }

    /// Indirect diffuse light at `it`: the mean over `final_gather` BSDF samples (of the
    /// non-delta part) of the radiance the global map gives where they land.
    #[allow(clippy::too_many_arguments)]
    fn final_gather(
        &self,
        scene: &Scene,
        it: &Interaction,
        bsdf: &Bsdf,
        wo: Vec3A,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
    ) -> Spectrum {
        let n = self.config.final_gather;
        let mut sum = Spectrum::ZERO;
        for _ in 0..n {
            let (uc, u) = (rng.uniform(), rng.uniform2());
            let Some(bs) = bsdf.sample(wo, uc, u, TransportMode::Radiance) else {
                continue;
            };
            if bs.delta || bs.weight.is_black() {
                continue;
            }
            stats.secondary += 1;
            let ray = it.spawn_ray(it.frame.to_world(bs.wi));
            sum += bs.weight * self.gathered(scene, ray, rng, stats, wl);
        }
        sum / n as f32
    }

    /// Radiance leaving the first surface along a gather ray, emission excluded, following
    /// delta lobes; the global map gives what non-delta parts reflect.
    fn gathered(
        &self,
        scene: &Scene,
        mut ray: Ray,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
    ) -> Spectrum {
        let mut l = Spectrum::ZERO;
        let mut beta = Spectrum::ONE;
        for _ in 0..self.config.max_depth {
            let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
                break;
            };
            let it = scene.interaction(&ray, &hit);
            let bsdf = scene.bsdf(&it, wl);
            let wo = it.frame.to_local(it.wo);
            if bsdf.has_smooth_part() {
                l += beta * self.reflected(&self.global, self.config.gather_k, &it, &bsdf, wo, wl);
            }
            let Some((wi, weight)) = pick_specular(&bsdf, wo, rng.uniform()) else {
                break;
            };
            beta *= weight;
            stats.secondary += 1;
            ray = it.spawn_ray(it.frame.to_world(wi));
        }
        l
    }
}

/// One delta lobe of `bsdf` at `wo` chosen with `u`: lobe i with probability w_i / max(1, Σw)
/// (w = the lobe weight's largest channel, so small weights are also Russian roulette), with
/// its weight divided by that probability. `None` when there is no delta lobe or none chosen.
pub fn pick_specular(bsdf: &Bsdf, wo: Vec3A, u: f32) -> Option<(Vec3A, Spectrum)> {
    let lobes = bsdf.specular(wo, TransportMode::Radiance);
    let w = |l: &Option<crate::material::SpecularLobe>| l.map_or(0.0, |l| l.weight.max_component().max(0.0));
    let (wr, wt) = (w(&lobes.reflection), w(&lobes.transmission));
    let total = (wr + wt).max(1.0);
    let (lobe, p) = if u * total < wr {
        (lobes.reflection?, wr / total)
    } else if u * total < wr + wt {
        (lobes.transmission?, wt / total)
    } else {
        return None;
    };
    Some((lobe.wi, lobe.weight / p))
}

impl Integrator for PhotonIntegrator {
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, wl: &mut Wavelengths) -> Spectrum {
        stats.camera += 1;
        self.radiance(scene, ray, 0, rng, stats, wl)
    }
}
