//! Generating the two subpaths (pbrt-v3 §16.3.2–16.3.3): a camera subpath from the camera
//! ray, a light subpath from a light chosen by power, both continued by BSDF sampling. Each
//! new vertex records its forward density and sets its predecessor's reverse density.

use super::vertex::{infinite_light_density, Vertex};
use crate::integrator::RayStats;
use crate::light::SceneSphere;
use crate::material::TransportMode;
use crate::math::Ray;
use crate::sampling::PathSampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// Appends to `path` the vertices a random walk along `ray` finds, starting with throughput
/// `beta` and with `pdf` the solid-angle density of `ray`'s direction, until `max_vertices`
/// are added, the BSDF absorbs, or a camera ray escapes (it then ends on a vertex at
/// infinity). `path` already holds the walk's start.
#[allow(clippy::too_many_arguments)]
fn random_walk<S: PathSampler>(
    scene: &Scene,
    mut ray: Ray,
    sampler: &mut S,
    mut beta: Spectrum,
    pdf: f32,
    max_vertices: usize,
    mode: TransportMode,
    path: &mut Vec<Vertex>,
    stats: &mut RayStats,
    wl: &mut Wavelengths,
) {
    if max_vertices == 0 {
        return;
    }
    let mut pdf_fwd = pdf;
    let mut added = 0;
    loop {
        let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
            if mode == TransportMode::Radiance {
                let v = Vertex::escaped(scene, &ray, beta, pdf_fwd);
                path.push(v);
            }
            return;
        };
        let it = scene.interaction(&ray, &hit);
        let bsdf = scene.bsdf(&it, wl);
        let v = Vertex::surface(
            &it,
            bsdf,
            beta,
            pdf_fwd,
            path.last().expect("a walk starts after its first vertex"),
        );
        path.push(v);
        added += 1;
        if added >= max_vertices {
            return;
        }
        let wo = it.frame.to_local(it.wo);
        // The direction's pair first, at the start of a set of four (a 2D point).
        sampler.align4();
        let u = sampler.uniform2();
        let uc = sampler.uniform();
        let Some(bs) = bsdf.sample(wo, uc, u, mode) else {
            return;
        };
        if bs.weight.is_black() || !bs.weight.is_finite() || (bs.pdf.is_nan() || bs.pdf <= 0.0) {
            return;
        }
        let wi = it.frame.to_world(bs.wi);
        beta *= bs.weight * super::vertex::correct_shading_normal(it.geo.n, it.frame.n, it.wo, wi, mode);
        let (mut pdf_rev, delta) = (bsdf.pdf(bs.wi, wo), bs.delta);
        pdf_fwd = bs.pdf;
        if delta {
            pdf_fwd = 0.0;
            pdf_rev = 0.0;
        }
        let n = path.len();
        path[n - 1].delta = delta;
        path[n - 2].pdf_rev = path[n - 1].convert_density(pdf_rev, &path[n - 2]);
        ray = it.spawn_ray(wi);
        stats.secondary += 1;
    }
}

/// The camera subpath of at most `max_vertices` vertices (camera included) that starts with
/// `ray` (already counted in `stats`).
#[allow(clippy::too_many_arguments)]
pub fn camera_subpath<S: PathSampler>(
    scene: &Scene,
    ray: &Ray,
    sampler: &mut S,
    max_vertices: usize,
    path: &mut Vec<Vertex>,
    stats: &mut RayStats,
    wl: &mut Wavelengths,
) {
    path.clear();
    if max_vertices == 0 {
        return;
    }
    path.push(Vertex::camera(ray.o, Spectrum::ONE));
    let (_, pdf_dir) = scene.camera.pdf_we(ray);
    random_walk(
        scene,
        *ray,
        sampler,
        Spectrum::ONE,
        pdf_dir,
        max_vertices - 1,
        TransportMode::Radiance,
        path,
        stats,
        wl,
    );
}

/// The light subpath of at most `max_vertices` vertices (the light's included): a light
/// chosen by the scene's light distribution, a ray sampled from it, then a random walk.
#[allow(clippy::too_many_arguments)]
pub fn light_subpath<S: PathSampler>(
    scene: &Scene,
    sphere: &SceneSphere,
    sampler: &mut S,
    max_vertices: usize,
    path: &mut Vec<Vertex>,
    stats: &mut RayStats,
    wl: &mut Wavelengths,
) {
    path.clear();
    sampler.align4();
    let (u_pos, u_dir) = (sampler.uniform2(), sampler.uniform2());
    let (u_light, uc) = (sampler.uniform(), sampler.uniform());
    if max_vertices == 0 {
        return;
    }
    let Some(dist) = &scene.light_distribution else {
        return;
    };
    let (index, _) = dist.sample(u_light);
    let pmf = dist.pmf(index);
    let light = &scene.lights[index];
    let Some(e) = light.sample_le(&scene.shapes, sphere, u_pos, u_dir, uc, wl) else {
        return;
    };
    if !(e.pdf_pos > 0.0 && e.pdf_dir > 0.0 && pmf > 0.0) || e.le.is_black() {
        return;
    }
    let infinite = light.is_infinite();
    let beta = e.weight() / pmf;
    path.push(Vertex::light(
        index as u32,
        e.origin,
        e.n,
        infinite,
        e.le,
        e.pdf_pos * pmf,
    ));
    stats.secondary += 1;
    random_walk(
        scene,
        Ray::new(e.origin, e.dir),
        sampler,
        beta,
        e.pdf_dir,
        max_vertices - 1,
        TransportMode::Importance,
        path,
        stats,
        wl,
    );
    if infinite {
        // A light at infinity: the first surface is reached with the disk's density
        // (projected), and the start's density is that of the direction.
        if path.len() > 1 {
            let v = &mut path[1];
            v.pdf_fwd = e.pdf_pos;
            if v.on_surface() {
                v.pdf_fwd *= e.dir.dot(v.n).abs();
            }
        }
        path[0].pdf_fwd = infinite_light_density(scene, e.dir);
    }
}
