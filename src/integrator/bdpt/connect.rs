//! Joining a light subpath prefix of `s` vertices to a camera subpath prefix of `t` vertices
//! (pbrt-v3 §16.3.4 `ConnectBDPT`), and the multiple-importance weight of that strategy
//! against every other (s', t') that could have made the same path (§16.3.5 `MISWeight`,
//! balance heuristic), computed from the stored forward and reverse densities without
//! tracing anything again.

use super::vertex::{unoccluded, Kind, Vertex};
use crate::integrator::RayStats;
use crate::light::SceneSphere;
use crate::material::TransportMode;
use crate::math::Vec2;
use crate::sampling::PathSampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// What one strategy contributes: the (MIS-weighted) value, and for light tracing (t = 1)
/// the film position it lands on.
#[derive(Clone, Copy, Debug)]
pub struct Contribution {
    /// The value, weighted unless the connection was asked for unweighted.
    pub l: Spectrum,
    /// Light tracing: where on the film (\[0,1\]², y down) it lands.
    pub film: Option<Vec2>,
}

const NONE: Contribution = Contribution {
    l: Spectrum::ZERO,
    film: None,
};

/// The contribution of strategy (s, t) given the subpaths `light` and `camera` (the vertices
/// past `s` and `t` are ignored), drawing the random numbers a connection needs (a light
/// sample for s = 1, a lens point for t = 1) from `sampler`. `weighted`: times its MIS weight.
#[allow(clippy::too_many_arguments)]
pub fn connect<S: PathSampler>(
    scene: &Scene,
    sphere: &SceneSphere,
    light: &[Vertex],
    camera: &[Vertex],
    s: usize,
    t: usize,
    sampler: &mut S,
    stats: &mut RayStats,
    wl: &Wavelengths,
    weighted: bool,
) -> Contribution {
    // A camera subpath that escaped only counts as hitting the environment.
    if t > 1 && s != 0 && camera[t - 1].kind == Kind::Light {
        return NONE;
    }
    let mut sampled = None;
    let mut film = None;
    let mut l = Spectrum::ZERO;
    if s == 0 {
        // The camera subpath found an emitter.
        let pt = &camera[t - 1];
        if pt.is_light() {
            l = pt.le(scene, &camera[t - 2], wl) * pt.beta;
        }
    } else if t == 1 {
        // Light tracing: the light subpath's end seen by a point of the lens.
        let qs = &light[s - 1];
        let u = sampler.uniform2();
        if !qs.connectible(scene) {
            return NONE;
        }
        let Some(cs) = scene.camera.sample_wi(qs.p, u) else {
            return NONE;
        };
        if cs.pdf <= 0.0 || cs.we <= 0.0 {
            return NONE;
        }
        let cam = Vertex::camera(cs.p_lens, Spectrum::splat(cs.we / cs.pdf));
        l = qs.beta * qs.f(&cam, TransportMode::Importance) * cam.beta;
        if qs.on_surface() {
            l = l * cs.wi.dot(qs.ns()).abs();
        }
        if l.is_black() {
            return NONE;
        }
        stats.shadow += 1;
        if !unoccluded(scene, qs, &cam) {
            return NONE;
        }
        film = Some(cs.film);
        sampled = Some(cam);
    } else if s == 1 {
        // Next-event estimation: a point sampled on a light.
        let pt = &camera[t - 1];
        let u = sampler.uniform2();
        let u_select = sampler.uniform();
        let Some(dist) = &scene.light_distribution else {
            return NONE;
        };
        if !pt.connectible(scene) {
            return NONE;
        }
        let (index, _) = dist.sample(u_select);
        let pmf = dist.pmf(index);
        let lt = &scene.lights[index];
        if let crate::light::Light::Area(a) = lt {
            if a.prim == pt.prim && !a.lights_itself(&scene.shapes[a.prim as usize]) {
                return NONE;
            }
        }
        let Some(ls) = lt.sample_li(&scene.shapes, pt.p, u, wl) else {
            return NONE;
        };
        if (ls.pdf.is_nan() || ls.pdf <= 0.0) || ls.li.is_black() || pmf <= 0.0 {
            return NONE;
        }
        let infinite = !ls.dist.is_finite();
        let reach = if infinite { 2.0 * sphere.radius } else { ls.dist };
        let mut lv = Vertex::light(
            index as u32,
            pt.p + ls.wi * reach,
            ls.n,
            infinite,
            ls.li / (ls.pdf * pmf),
            0.0,
        );
        lv.pdf_fwd = lv.pdf_light_origin(scene, sphere, pt);
        l = pt.beta * pt.f(&lv, TransportMode::Radiance) * lv.beta;
        if pt.on_surface() {
            l = l * ls.wi.dot(pt.ns()).abs();
        }
        if l.is_black() {
            return NONE;
        }
        stats.shadow += 1;
        if !unoccluded(scene, pt, &lv) {
            return NONE;
        }
        sampled = Some(lv);
    } else {
        // Both subpaths end on surfaces: join them with a deterministic segment.
        let (qs, pt) = (&light[s - 1], &camera[t - 1]);
        if !qs.connectible(scene) || !pt.connectible(scene) {
            return NONE;
        }
        l = qs.beta * qs.f(pt, TransportMode::Importance) * pt.f(qs, TransportMode::Radiance) * pt.beta;
        if l.is_black() {
            return NONE;
        }
        let g = geometry_term(qs, pt);
        if g.is_nan() || g <= 0.0 {
            return NONE;
        }
        stats.shadow += 1;
        if !unoccluded(scene, qs, pt) {
            return NONE;
        }
        l = l * g;
    }
    if l.is_black() || !l.is_finite() {
        return NONE;
    }
    if weighted {
        l = l * mis_weight(scene, sphere, light, camera, sampled.as_ref(), s, t);
    }
    Contribution { l, film }
}

/// G = |cos θa| |cos θb| / d² between two vertices (shading normals, as the BSDFs use them;
/// a point vertex has no cosine).
fn geometry_term(a: &Vertex, b: &Vertex) -> f32 {
    let d = a.p - b.p;
    let d2 = d.length_squared();
    if d2 == 0.0 {
        return 0.0;
    }
    let w = d / d2.sqrt();
    let mut g = 1.0 / d2;
    if a.on_surface() {
        g *= a.ns().dot(w).abs();
    }
    if b.on_surface() {
        g *= b.ns().dot(w).abs();
    }
    g
}

/// The balance-heuristic weight of strategy (s, t): 1 / Σ_{s'} p_{s'}/p_s over the
/// strategies that could sample the same path, the ratios built vertex by vertex from the
/// forward and reverse densities (a density of 0, from a delta lobe, counts as 1 and the
/// strategies that would need to connect to a delta vertex are left out). The endpoints'
/// reverse densities change with the connection: they are computed here and read in place of
/// the stored ones (the subpaths are not modified), and `sampled` stands for the light's
/// vertex (s = 1) or the lens's (t = 1) that the connection sampled.
pub fn mis_weight(
    scene: &Scene,
    sphere: &SceneSphere,
    light: &[Vertex],
    camera: &[Vertex],
    sampled: Option<&Vertex>,
    s: usize,
    t: usize,
) -> f32 {
    if s + t == 2 {
        return 1.0;
    }
    // The vertices as the connected path has them.
    let light_at = |i: usize| match sampled {
        Some(v) if s == 1 && i == 0 => v,
        _ => &light[i],
    };
    let camera_at = |i: usize| match sampled {
        Some(v) if t == 1 && i == 0 => v,
        _ => &camera[i],
    };
    let pt = camera_at(t - 1);
    let qs = (s > 0).then(|| light_at(s - 1));
    let pt_minus = (t > 1).then(|| camera_at(t - 2));
    let qs_minus = (s > 1).then(|| light_at(s - 2));
    // The connection's new reverse densities.
    let pt_rev = match qs {
        Some(qs) => qs.pdf(scene, sphere, qs_minus, pt),
        None => pt_minus.map_or(0.0, |m| pt.pdf_light_origin(scene, sphere, m)),
    };
    let pt_minus_rev = pt_minus.map_or(0.0, |m| match qs {
        Some(qs) => pt.pdf(scene, sphere, Some(qs), m),
        None => pt.pdf_light(scene, sphere, m),
    });
    let qs_rev = qs.map_or(0.0, |q| pt.pdf(scene, sphere, pt_minus, q));
    let qs_minus_rev = match (qs, qs_minus) {
        (Some(q), Some(m)) => q.pdf(scene, sphere, Some(pt), m),
        _ => 0.0,
    };
    // (pdf_rev, pdf_fwd, delta) of each vertex, with the connection's changes.
    let camera_v = |i: usize| {
        let v = camera_at(i);
        if i == t - 1 {
            (pt_rev, v.pdf_fwd, false)
        } else if t > 1 && i == t - 2 {
            (pt_minus_rev, v.pdf_fwd, v.delta)
        } else {
            (v.pdf_rev, v.pdf_fwd, v.delta)
        }
    };
    let light_v = |i: usize| {
        let v = light_at(i);
        if i + 1 == s {
            (qs_rev, v.pdf_fwd, false)
        } else if i + 2 == s {
            (qs_minus_rev, v.pdf_fwd, v.delta)
        } else {
            (v.pdf_rev, v.pdf_fwd, v.delta)
        }
    };
    // Next-event estimation samples an area light by solid angle (or cone), not by area as
    // light subpaths start: the strategy s' = 1 gets its own density for the light's vertex.
    let nee = match (s, qs, pt_minus) {
        (0, _, Some(m)) => nee_factor(scene, pt, m),
        (0, _, None) => 1.0,
        (1, Some(q), _) => nee_factor(scene, q, pt),
        _ => nee_factor(scene, light_at(0), light_at(1)),
    };
    let remap = |f: f32| if f != 0.0 { f } else { 1.0 };
    let mut sum = 0.0f32;
    let mut ri = 1.0f32;
    for i in (1..t).rev() {
        let (rev, fwd, delta) = camera_v(i);
        ri *= remap(rev) / remap(fwd);
        if !delta && !camera_v(i - 1).2 {
            // The strategy with s' = s + t − i light vertices.
            sum += match s {
                0 if i == t - 1 => ri * nee,
                1 => ri / nee,
                _ => ri,
            };
        }
    }
    ri = 1.0;
    for i in (0..s).rev() {
        let (rev, fwd, delta) = light_v(i);
        ri *= remap(rev) / remap(fwd);
        let delta_before = if i > 0 {
            light_v(i - 1).2
        } else {
            light_at(0).is_delta_light(scene)
        };
        if !delta && !delta_before {
            // The strategy with s' = i light vertices.
            sum += match (s, i) {
                (1, 0) => ri / nee,
                (2.., 1) => ri * nee,
                _ => ri,
            };
        }
    }
    let w = 1.0 / (1.0 + sum);
    if w.is_finite() && w >= 0.0 {
        w
    } else {
        0.0
    }
}

/// The density with which next-event estimation from `x1` samples the point `x0` of an area
/// light, over the density with which a light subpath starts there (both per unit area, both
/// times the light's selection probability, which cancels): `pdf_li · |cos θ0| / d² · A`.
/// 1 for other lights (point lights and lights at infinity are sampled alike both ways).
fn nee_factor(scene: &Scene, x0: &Vertex, x1: &Vertex) -> f32 {
    let Some(crate::light::Light::Area(a)) = x0.light.map(|l| &scene.lights[l as usize]) else {
        return 1.0;
    };
    if x0.infinite || !x0.is_light() {
        return 1.0;
    }
    let shape = &scene.shapes[a.prim as usize];
    let d = x0.p - x1.p;
    let d2 = d.length_squared();
    let area = shape.area();
    if d2 == 0.0 || !(area.is_finite() && area > 0.0) {
        return 1.0;
    }
    let cos = x0.n.dot(d).abs() / d2.sqrt();
    let pdf = a.pdf_li(shape, x1.p, x0.p, x0.n);
    let f = pdf * cos / d2 * area;
    if f.is_finite() {
        f
    } else {
        1.0
    }
}
