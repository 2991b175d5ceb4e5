//! Bidirectional path tracing (Veach & Guibas 1995, Veach 1997 ch. 10; after pbrt-v3 §16.3).
//!
//! Every camera sample traces a camera subpath (up to `max_depth + 2` vertices, the camera
//! included) and a light subpath (up to `max_depth + 1`, the light included), then joins
//! every prefix pair: a light prefix of `s` vertices with a camera prefix of `t`, for each
//! path length up to `max_depth` scattering events. The strategies are
//! - s = 0: the camera subpath hits an emitter (or escapes to the environment);
//! - s = 1: a point sampled on a light is joined to the camera subpath (next-event estimation);
//! - t = 1: the light subpath is joined to a point of the lens (light tracing); this light
//!   lands on another pixel and is *splatted* there ([`Splat`]);
//! - otherwise the two ends are joined by a shadow ray.
//!
//! Each contribution is weighted by the balance heuristic over all strategies that could
//! have produced the same path ([`connect::mis_weight`]), computed from the densities stored
//! on the vertices: no ray is traced again. The subpaths carry no Russian roulette; their
//! length is bounded by `max_depth`. Delta lights, delta BSDFs and lights at infinity are
//! handled as in pbrt (strategies that would have to hit a delta are left out of the weights).

pub mod connect;
pub mod vertex;
pub mod walk;

use super::{Integrator, RayStats, Splat};
use crate::math::Ray;
use crate::sampling::Sampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};
use std::cell::RefCell;
use vertex::Vertex;

/// Parameters of `type = "bdpt"`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bdpt {
    /// Most scattering events of a path (as for `path`: 1 = direct light only).
    pub max_depth: u32,
    /// Debugging: only this strategy (s, t), without MIS weight.
    pub strategy: Option<(u32, u32)>,
}

/// Where each part of a BDPT sample reads its random numbers in a camera sample's sampler, so
/// that every part reads the same dimensions in every sample of a pixel (and so keeps their
/// strata) however many the parts before it used: the camera ray takes dimensions 0–3 and
/// each camera bounce a set of four after them (at most `max_depth + 1` bounces); the light
/// subpath starts at `light` (two sets for its start, a set per bounce); the connection of
/// strategy (s, t) takes a set of its own from `connections` on.
struct Dimensions {
    light: u32,
    connections: u32,
    /// More than s's range (0 to max_depth + 1): max_depth + 3.
    stride: u32,
}

impl Dimensions {
    fn new(max_depth: usize) -> Self {
        let sets = max_depth as u32 + 2;
        Self {
            light: 4 * sets,
            connections: 8 * sets + 4,
            stride: max_depth as u32 + 3,
        }
    }

    fn connection(&self, s: usize, t: usize) -> u32 {
        // In the order the strategies are visited (t, then s), so seeks only go forwards.
        self.connections + 4 * (t as u32 * self.stride + s as u32)
    }
}

thread_local! {
    /// Each thread's camera and light subpaths, reused from sample to sample.
    static SUBPATHS: RefCell<(Vec<Vertex>, Vec<Vertex>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl Bdpt {
    /// The radiance along `ray` by every strategy with t ≥ 2; light tracing's contributions
    /// (t = 1) are pushed onto `splats`, converted to linear RGB.
    pub fn radiance(
        &self,
        scene: &Scene,
        ray: &Ray,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
        splats: &mut Vec<Splat>,
    ) -> Spectrum {
        stats.camera += 1;
        let sphere = crate::integrator::photon::scene_sphere(scene);
        let depth = self.max_depth as usize;
        let first_splat = splats.len();
        let l = SUBPATHS.with(|cell| {
            let (camera, light) = &mut *cell.borrow_mut();
            // Fixed dimensions for each part (see `dimensions`): the camera subpath's bounces
            // follow the camera ray's four, then the light subpath, then the connections.
            let dims = Dimensions::new(depth);
            walk::camera_subpath(scene, ray, rng, depth + 2, camera, stats, wl);
            rng.seek(dims.light);
            walk::light_subpath(scene, &sphere, rng, depth + 1, light, stats, wl);
            if light.is_empty() {
                // No light subpath: next-event estimation (s = 1) still has its vertex slot.
                light.push(Vertex::light(0, ray.o, ray.d, false, Spectrum::ZERO, 0.0));
            }
            let mut l = Spectrum::ZERO;
            for t in 1..=camera.len() {
                for s in 0..=light.len() {
                    let d = s + t;
                    if (s == 1 && t == 1) || d < 2 || d - 2 > depth {
                        continue;
                    }
                    if self.strategy.is_some_and(|st| st != (s as u32, t as u32)) {
                        continue;
                    }
                    let weighted = self.strategy.is_none();
                    rng.seek(dims.connection(s, t));
                    let c = connect::connect(scene, &sphere, light, camera, s, t, rng, stats, wl, weighted);
                    if c.l.is_black() {
                        continue;
                    }
                    match c.film {
                        Some(film) => splats.push(Splat { film, l: c.l }),
                        None => l += c.l,
                    }
                }
            }
            l
        });
        for s in &mut splats[first_splat..] {
            s.l = wl.to_rgb(s.l);
        }
        l
    }
}

impl Integrator for Bdpt {
    const SPLATS: bool = true;

    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, wl: &mut Wavelengths) -> Spectrum {
        // Without a film to splat on, light tracing's part is lost: only `li_splats` is used
        // by the renderer.
        let mut splats = Vec::new();
        self.radiance(scene, ray, rng, stats, wl, &mut splats)
    }

    fn li_splats(
        &self,
        scene: &Scene,
        ray: &Ray,
        rng: &mut Sampler,
        stats: &mut RayStats,
        wl: &mut Wavelengths,
        splats: &mut Vec<Splat>,
    ) -> Spectrum {
        self.radiance(scene, ray, rng, stats, wl, splats)
    }
}
