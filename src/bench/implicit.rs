//! `lancer bench-implicit`: field evaluations per ray and rays per second of every march and
//! refinement method, on four surfaces (a sphere, a torus, a metaball cluster, the Shepp–Logan
//! phantom's iso-surface), with the analytic sphere as the reference cost.
//!
//! Rays: a pinhole camera at (0, 0.4, 3) looking at the origin with a 45° field of view,
//! `size`² rays through pixel centres (most hit the surface, the rest cross its box or miss it).

use crate::math::{offset_ray_origin, Frame, Vec2};
use crate::math::{Aabb, Ray, Vec3A};
use crate::sampling::{hash_u64, square_to_cosine_hemisphere};
use crate::shape::implicit::metaballs::{Ball, Metaballs};
use crate::shape::implicit::volume::Volume;
use crate::shape::implicit::Implicit;
use crate::shape::implicit::{
    expr, phantom, program::Program, Field, ImplicitSettings, ImplicitSurface, MarchMethod, Refinement,
};
use crate::shape::{Shape, Sphere};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// One row of the table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ImplicitReport {
    /// Surface name.
    pub surface: String,
    /// March method (with its step).
    pub march: String,
    /// Refinement.
    pub refine: String,
    /// Mean field evaluations per camera ray (gradient evaluations included).
    pub evals_per_ray: f64,
    /// Closest-hit camera rays per second, in millions.
    pub mrays_per_s: f64,
    /// Camera rays that hit.
    pub hits: usize,
    /// Mean field evaluations per secondary ray: rays leaving the hit points of the camera rays
    /// (origins offset as the renderer does, cosine-distributed directions), the case where
    /// Lipschitz steps start tiny.
    pub evals_per_secondary_ray: f64,
    /// Secondary rays per second, in millions.
    pub secondary_mrays_per_s: f64,
    /// Mean distance of the hit points to the true surface, where it is known (sphere), else 0.
    pub mean_abs_error: f64,
}

/// The camera rays of the benchmark.
pub fn camera_rays(size: u32) -> Vec<Ray> {
    let o = Vec3A::new(0.0, 0.4, 3.0);
    let fwd = (-o).normalize();
    let right = fwd.cross(Vec3A::Y).normalize();
    let up = right.cross(fwd);
    let t = (22.5f32).to_radians().tan();
    (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f32 + 0.5, (i / size) as f32 + 0.5);
            let u = (2.0 * x / size as f32 - 1.0) * t;
            let v = (1.0 - 2.0 * y / size as f32) * t;
            Ray::new(o, (fwd + right * u + up * v).normalize())
        })
        .collect()
}

fn expression(src: &str) -> Field {
    let e = expr::parse(src, &HashMap::new()).expect("the benchmark's expressions parse");
    Field::Expression(Program::compile(&e).expect("and compile"))
}

/// The four benchmark surfaces with their boxes.
pub fn surfaces() -> Vec<(&'static str, Field, Aabb)> {
    let cube = |r: f32| Aabb::from_points(Vec3A::splat(-r), Vec3A::splat(r));
    let mut balls = Vec::new();
    for i in 0..8 {
        let a = i as f32 * std::f32::consts::TAU / 8.0;
        balls.push(Ball {
            center: Vec3A::new(0.6 * a.cos(), 0.25 * (2.0 * a).sin(), 0.6 * a.sin()),
            radius: 0.55,
            strength: 1.0,
        });
    }
    let m = Metaballs { balls, threshold: 0.3 };
    let mb = m.bounds();
    let n = 64;
    let vol = Volume::new([n; 3], phantom::shepp_logan(n), Vec3A::splat(-1.0), Vec3A::splat(1.0))
        .expect("the phantom is a valid volume");
    vec![
        ("sphere", expression("x^2 + y^2 + z^2 - 1"), cube(1.2)),
        (
            "torus",
            expression("(sqrt(x^2 + z^2) - 0.7)^2 + y^2 - 0.25^2"),
            Aabb::from_points(Vec3A::new(-1.0, -0.3, -1.0), Vec3A::new(1.0, 0.3, 1.0)),
        ),
        ("metaballs (8)", Field::Metaballs(m), mb),
        (
            "phantom 64³ (iso 0.5)",
            Field::Volume { volume: vol, iso: 0.5 },
            cube(1.0),
        ),
    ]
}

/// The march and refinement methods compared, with whether second-order steps are allowed.
pub fn methods() -> Vec<(MarchMethod, Refinement, bool)> {
    vec![
        (MarchMethod::FixedStep { step: 0.01 }, Refinement::None, false),
        (MarchMethod::FixedStep { step: 0.01 }, Refinement::Bisection, false),
        (MarchMethod::FixedStep { step: 0.01 }, Refinement::Newton, false),
        (MarchMethod::Lipschitz, Refinement::None, false),
        (MarchMethod::Lipschitz, Refinement::Bisection, false),
        (MarchMethod::Lipschitz, Refinement::Newton, false),
        (MarchMethod::Lipschitz, Refinement::Newton, true),
    ]
}

/// Rays leaving the surface from the hits of `rays`, in cosine-distributed directions around
/// the normal (on the side the camera ray came from), spawned as the renderer spawns them.
pub fn secondary_rays(shape: &Shape, rays: &[Ray]) -> Vec<Ray> {
    rays.iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let h = shape.intersect(r, f32::INFINITY)?;
            let g = shape.geometry(r, &h);
            let n = if g.n.dot(r.d) < 0.0 { g.n } else { -g.n };
            let z = hash_u64(i as u64);
            let u = Vec2::new(
                (z >> 40) as f32 / (1u64 << 24) as f32,
                ((z >> 16) & 0xff_ffff) as f32 / (1u64 << 24) as f32,
            );
            let w = Frame::from_normal(n).to_world(square_to_cosine_hemisphere(u));
            Some(Ray::new(offset_ray_origin(g.p, g.p_err, g.n, w), w))
        })
        .collect()
}

fn time_best<T: Send>(pool: &rayon::ThreadPool, repeats: u32, f: impl Fn() -> T + Sync) -> (T, f64) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let r = pool.install(&f);
        best = best.min(start.elapsed().as_secs_f64());
        out = Some(r);
    }
    (out.expect("at least one repeat"), best)
}

/// Runs the whole table on `pool`.
pub fn run(pool: &rayon::ThreadPool, size: u32, repeats: u32) -> Vec<ImplicitReport> {
    let rays = camera_rays(size);
    let mut out = Vec::new();
    let sphere = Sphere {
        center: Vec3A::ZERO,
        radius: 1.0,
    };
    let ((hits, err), secs) = time_best(pool, repeats, || {
        rays.par_iter()
            .map(|r| match sphere.intersect(r, f32::INFINITY) {
                Some((t, _)) => (1usize, ((r.at(t).length() - 1.0).abs()) as f64),
                None => (0, 0.0),
            })
            .reduce(|| (0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1))
    });
    let sphere_shape = Shape::Sphere(sphere);
    let second = secondary_rays(&sphere_shape, &rays);
    let (_, secs2) = time_best(pool, repeats, || {
        second
            .par_iter()
            .filter(|r| sphere_shape.intersect(r, f32::INFINITY).is_some())
            .count()
    });
    out.push(ImplicitReport {
        surface: "sphere".into(),
        march: "analytic (quadratic)".into(),
        refine: "-".into(),
        evals_per_ray: 0.0,
        mrays_per_s: rays.len() as f64 / secs / 1e6,
        hits,
        evals_per_secondary_ray: 0.0,
        secondary_mrays_per_s: second.len() as f64 / secs2 / 1e6,
        mean_abs_error: err / hits.max(1) as f64,
    });
    for (name, field, bounds) in surfaces() {
        for (march, refine, second_order) in methods() {
            let settings = ImplicitSettings {
                march,
                lipschitz: None,
                refine,
                tolerance: 1e-4,
                second_order,
                ..ImplicitSettings::default()
            };
            let s = Arc::new(ImplicitSurface::new(field.clone(), bounds, settings));
            let second = secondary_rays(&Shape::Implicit(Implicit::new(s.clone(), None)), &rays);
            let (evals2, secs2) = time_best(pool, repeats, || {
                second
                    .par_iter()
                    .map(|r| s.march(r, f32::INFINITY, false).evals as u64)
                    .sum::<u64>()
            });
            let ((hits, evals, err), secs) = time_best(pool, repeats, || {
                rays.par_iter()
                    .map(|r| {
                        let m = s.march(r, f32::INFINITY, false);
                        let e = match (m.hit, name) {
                            (Some((t, _)), "sphere") => ((r.at(t).length() - 1.0).abs()) as f64,
                            _ => 0.0,
                        };
                        (m.hit.is_some() as usize, m.evals as u64, e)
                    })
                    .reduce(|| (0, 0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2))
            });
            out.push(ImplicitReport {
                surface: name.into(),
                march: match march {
                    MarchMethod::FixedStep { step } => format!("fixed_step {step}"),
                    MarchMethod::Lipschitz if second_order => "lipschitz + second order (per-cell L, curvature)".into(),
                    MarchMethod::Lipschitz => "lipschitz (per-cell L)".into(),
                },
                refine: format!("{refine:?}").to_lowercase(),
                evals_per_ray: evals as f64 / rays.len() as f64,
                mrays_per_s: rays.len() as f64 / secs / 1e6,
                hits,
                evals_per_secondary_ray: evals2 as f64 / second.len().max(1) as f64,
                secondary_mrays_per_s: second.len() as f64 / secs2 / 1e6,
                mean_abs_error: err / hits.max(1) as f64,
            });
        }
    }
    out
}

/// The table as GitHub markdown.
pub fn markdown(rows: &[ImplicitReport]) -> String {
    let mut s = String::from(
        "| surface | march | refine | evals/ray | Mrays/s | hits | evals/secondary ray | secondary Mrays/s | mean |error| |\n|---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.1} | {:.2} | {} | {:.1} | {:.2} | {:.1e} |\n",
            r.surface,
            r.march,
            r.refine,
            r.evals_per_ray,
            r.mrays_per_s,
            r.hits,
            r.evals_per_secondary_ray,
            r.secondary_mrays_per_s,
            r.mean_abs_error
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every method finds the same sphere: the hit counts agree (up to grazing rays) and the
    /// refined methods are within their tolerance of the true surface.
    #[test]
    fn methods_agree_on_the_sphere() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let rays = camera_rays(48);
        let analytic = rays
            .iter()
            .filter(|r| {
                Sphere {
                    center: Vec3A::ZERO,
                    radius: 1.0,
                }
                .intersect(r, f32::INFINITY)
                .is_some()
            })
            .count();
        let (name, field, bounds) = surfaces().remove(0);
        assert_eq!(name, "sphere");
        for (march, refine, second_order) in methods() {
            let s = ImplicitSurface::new(
                field.clone(),
                bounds,
                ImplicitSettings {
                    march,
                    refine,
                    tolerance: 1e-4,
                    second_order,
                    ..Default::default()
                },
            );
            let (hits, worst) = pool.install(|| {
                rays.iter()
                    .fold((0, 0.0f32), |(h, w), r| match s.march(r, f32::INFINITY, false).hit {
                        Some((t, _)) => (h + 1, w.max((r.at(t).length() - 1.0).abs())),
                        None => (h, w),
                    })
            });
            assert!(
                (hits as i64 - analytic as i64).abs() <= 2,
                "{march:?} {refine:?}: {hits} vs {analytic}"
            );
            // F = |p|² − 1, so a point within tolerance of the root along the ray is within
            // about tolerance·|d|/|∇F·d|… of the surface; unrefined fixed steps are off by ≤ step.
            let bound = match (march, refine) {
                (MarchMethod::FixedStep { step }, Refinement::None) => step,
                _ => 3e-4,
            };
            assert!(worst <= bound, "{march:?} {refine:?}: worst error {worst}");
        }
    }
}
