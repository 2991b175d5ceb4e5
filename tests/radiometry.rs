//! Radiometry against closed-form answers: point-light irradiance (inverse-square and cosine
//! laws), area-light irradiance (the rectangle form factor) and soft-shadow convergence.

mod common;
use common::*;

/// A diffuse plane (ρ = 0.5) at y = 0 under a point light of intensity π at height 1, seen
/// straight down by a camera at height 3 with an odd number of pixels, so the centre pixel
/// looks at the point below the light.
fn point_light_scene(n: u32) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 60.0
[film]
width = {n}
height = {n}
spp = 64
[materials.grey]
type = "diffuse"
reflectance = 0.5
[[shapes]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "grey"
[[lights]]
type = "point"
position = [0.0, 1.0, 0.0]
intensity = 3.14159265
"#
    )
}

/// L = ρ/π · I · cos θ / r² for the point (x, 0, z) of the plane.
fn exact_radiance(x: f64, z: f64) -> f64 {
    let r2 = x * x + z * z + 1.0;
    let cos = 1.0 / r2.sqrt();
    0.5 / std::f64::consts::PI * std::f64::consts::PI * cos / r2
}

#[test]
fn point_light_over_a_diffuse_plane() {
    let n = 33;
    let s = scene(&point_light_scene(n));
    let film = render_scene(&s, 64, 0, 1);
    let c = film.pixel(n / 2, n / 2).0;
    eprintln!("centre pixel {c:?}");
    assert!(
        (c.x - 0.5).abs() < 0.005,
        "pixel below the light: {c:?}, expected 0.5 within 1 %"
    );
    assert!((c.x - c.y).abs() < 1e-6 && (c.x - c.z).abs() < 1e-6);
    // Every pixel against the analytic radiance averaged over the pixel's footprint: the
    // camera looks straight down, so image coordinates map linearly to the plane.
    let half = 3.0 * (30f64).to_radians().tan();
    let sub = 16;
    for py in 0..n {
        for px in 0..n {
            let mut exact = 0.0;
            for j in 0..sub {
                for i in 0..sub {
                    let u = (px as f64 + (i as f64 + 0.5) / sub as f64) / n as f64;
                    let v = (py as f64 + (j as f64 + 0.5) / sub as f64) / n as f64;
                    exact += exact_radiance((2.0 * u - 1.0) * half, (2.0 * v - 1.0) * half);
                }
            }
            exact /= (sub * sub) as f64;
            let got = film.pixel(px, py).0.x as f64;
            assert!(
                (got - exact).abs() < 0.02 * exact,
                "pixel ({px}, {py}): {got} vs {exact}"
            );
        }
    }
}

/// A diffuse floor (ρ = 0.8) under a 2 × 2 square emitter of radiance `le` at height 1.5,
/// facing down; the camera looks at the floor point below the emitter's centre through a
/// very narrow field of view, so every pixel sees (almost) that point.
fn area_light_scene(light_samples: u32) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 1.0, 3.0]
target = [0.0, 0.0, 0.0]
fov = 0.5
[film]
width = 4
height = 4
[integrator]
type = "whitted"
light_samples = {light_samples}
[materials.floor]
type = "diffuse"
reflectance = 0.8
[[shapes]]
type = "rectangle"
material = "floor"
to_world = [{{ scale = 20.0 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]
[[shapes]]
type = "rectangle"
emission = 2.0
to_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 1.5, 0.0] }}]
"#
    )
}

/// Irradiance from a unit-radiance 2 × 2 square at height h, below its centre: four corner
/// rectangles with the form factor F = 1/(2π)·[A/√(1+A²)·atan(B/√(1+A²)) + B/√(1+B²)·atan(A/√(1+B²))].
fn square_irradiance(h: f64) -> f64 {
    let (a, b) = (1.0 / h, 1.0 / h);
    let f = (a / (1.0 + a * a).sqrt() * (b / (1.0 + a * a).sqrt()).atan()
        + b / (1.0 + b * b).sqrt() * (a / (1.0 + b * b).sqrt()).atan())
        / (2.0 * std::f64::consts::PI);
    4.0 * std::f64::consts::PI * f
}

#[test]
fn area_light_irradiance_matches_the_form_factor_and_converges() {
    let exact = 0.8 / std::f64::consts::PI * 2.0 * square_irradiance(1.5);
    let s = scene(&area_light_scene(1));
    // Independent renders (seeds) give independent estimates: their spread measures the
    // error, and the tolerance is derived from it.
    let estimate = |spp: u32| {
        let means: Vec<f64> = (0..12)
            .map(|seed| render_scene(&s, spp, 0, seed).mean().0.x as f64)
            .collect();
        mean_and_se(&means)
    };
    let (m4, se4) = estimate(4);
    let (m64, se64) = estimate(64);
    eprintln!("area light: exact {exact}, 4 spp {m4} ± {se4}, 64 spp {m64} ± {se64}");
    assert!(
        (m64 - exact).abs() < 4.0 * se64 + 2e-3 * exact,
        "{m64} ± {se64} vs {exact}"
    );
    assert!((m4 - exact).abs() < 4.0 * se4 + 2e-3 * exact, "{m4} ± {se4} vs {exact}");
    // 16× the samples: the standard error shrinks about 4× (Monte Carlo 1/√n).
    assert!(se64 < se4 / 2.5, "se {se4} at 4 spp, {se64} at 64 spp");
    // More light samples per camera sample give the same mean with less noise. The square
    // is close (half-diagonal ≥ half the distance), so it is sampled by solid angle and each
    // light sample varies only with the floor's cosine: part of the remaining spread is the
    // camera sample's position, which 8 light samples do not average (1.85× less at 12 seeds,
    // where area sampling gave more than 2×).
    let s8 = scene(&area_light_scene(8));
    let means: Vec<f64> = (0..12)
        .map(|seed| render_scene(&s8, 4, 0, seed).mean().0.x as f64)
        .collect();
    let (m, se) = mean_and_se(&means);
    assert!((m - exact).abs() < 4.0 * se + 2e-3 * exact, "{m} ± {se} vs {exact}");
    assert!(se < se4 / 1.5, "se {se} with 8 light samples, {se4} with 1");
}
