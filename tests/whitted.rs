//! Whitted ray tracing against exact answers: mirror reflection, Fresnel transmission through
//! a glass sphere (with its internal reflections), emission seen directly, depth limits,
//! and hard shadows.

mod common;
use common::*;

const CAMERA: &str = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov = 0.2
[film]
width = 3
height = 3
"#;

/// A large two-sided emitter of radiance 1 (diffuse black, so it only emits) at z = `z`.
fn backdrop(z: f32) -> String {
    format!(
        r#"
[materials.black]
type = "diffuse"
reflectance = 0.0
[[shapes]]
type = "rectangle"
material = "black"
emission = 1.0
two_sided = true
to_world = [{{ scale = 50.0 }}, {{ translate = [0.0, 0.0, {z}] }}]
"#
    )
}

#[test]
fn emission_is_seen_directly_on_its_front_side_only() {
    let front = scene(&format!("{CAMERA}{}", backdrop(-3.0)));
    assert!((render_scene(&front, 4, 1, 0).mean().0.x - 1.0).abs() < 1e-6);
    let one_sided = format!("{CAMERA}{}", backdrop(-3.0)).replace("two_sided = true", "");
    // The rectangle faces +z, towards the camera: seen.
    assert!((render_scene(&scene(&one_sided), 4, 1, 0).mean().0.x - 1.0).abs() < 1e-6);
    // Turned around (facing −z), its back is black.
    let back = one_sided.replace(
        "{ scale = 50.0 }",
        "{ scale = 50.0 }, { rotate = { axis = [0.0, 1.0, 0.0], angle = 180.0 } }",
    );
    assert_eq!(render_scene(&scene(&back), 4, 1, 0).mean().0.x, 0.0);
}

#[test]
fn a_mirror_reflects_r_times_the_radiance() {
    // Mirror at z = 0 facing the camera; the emitter is behind the camera at z = 10.
    let src = format!(
        r#"{CAMERA}{}
[materials.m]
type = "mirror"
reflectance = [0.9, 0.5, 0.25]
[[shapes]]
type = "rectangle"
material = "m"
"#,
        backdrop(10.0)
    );
    let s = scene(&src);
    let l = render_scene(&s, 4, 1, 0).mean().0;
    assert!(
        (l.x - 0.9).abs() < 1e-5 && (l.y - 0.5).abs() < 1e-5 && (l.z - 0.25).abs() < 1e-5,
        "{l:?}"
    );
    // With max_depth = 0 there is no reflection at all.
    let s0 = scene(&format!("{src}\n[integrator]\ntype = \"whitted\"\nmax_depth = 0\n"));
    assert_eq!(render_scene(&s0, 4, 1, 0).mean().0.x, 0.0);
}

#[test]
fn glass_sphere_transmits_fresnel_weighted_radiance() {
    // On the axis, both interfaces are at normal incidence, F = ((η−1)/(η+1))² = 0.04, and the
    // 1/η² radiance factors of entering and leaving cancel. Light reaches the camera after
    // 2k internal reflections with weight T²·R^{2k}: L = T²/(1 − R²) = (1 − R)/(1 + R).
    let src = format!(
        r#"{CAMERA}{}
[materials.glass]
type = "dielectric"
ior = 1.5
[[shapes]]
type = "sphere"
radius = 1.0
material = "glass"
"#,
        backdrop(-3.0)
    );
    let s = scene(&src);
    let r = 0.04f64;
    let exact = (1.0 - r) / (1.0 + r);
    let means: Vec<f64> = (0..8)
        .map(|seed| render_scene(&s, 64, 0, seed).mean().0.x as f64)
        .collect();
    let (m, se) = mean_and_se(&means);
    // The narrow view is not exactly axial: allow 0.1 % for the angular spread.
    assert!((m - exact).abs() < 4.0 * se + 1e-3, "{m} ± {se} vs {exact}");
    // With max_depth = 1 the ray enters but cannot leave: black.
    let s1 = scene(&format!("{src}\n[integrator]\ntype = \"whitted\"\nmax_depth = 1\n"));
    assert_eq!(render_scene(&s1, 4, 1, 0).mean().0.x, 0.0);
    // With max_depth = 2: exactly one pass through, T² = 0.9216.
    let s2 = scene(&format!("{src}\n[integrator]\ntype = \"whitted\"\nmax_depth = 2\n"));
    let l2 = render_scene(&s2, 4, 1, 0).mean().0.x as f64;
    assert!((l2 - 0.96 * 0.96).abs() < 1e-3, "{l2}");
}

#[test]
fn hard_shadow_behind_an_occluder() {
    // A diffuse floor (ρ = 0.5) under a point light of 4 W/sr at height 2: E = 4/4 = 1 and
    // L = ρ/π; with a small sphere half-way up, the point below it is black.
    let src = |occluder: bool| {
        format!(
            r#"
[camera]
type = "perspective"
origin = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 0.5
[film]
width = 1
height = 1
[materials.grey]
type = "diffuse"
[[shapes]]
type = "plane"
normal = [0.0, 1.0, 0.0]
material = "grey"
{}
[[lights]]
type = "point"
position = [0.0, 2.0, 0.0]
intensity = 4.0
"#,
            if occluder {
                "[[shapes]]\ntype = \"sphere\"\ncenter = [0.0, 1.0, 0.0]\nradius = 0.05\nmaterial = \"grey\""
            } else {
                ""
            }
        )
    };
    let lit = render_scene(&scene(&src(false)), 1, 1, 0).mean().0.x;
    assert!((lit - 0.5 / std::f32::consts::PI * 4.0 / 4.0).abs() < 1e-3, "{lit}");
    // Seen from slightly off-axis (so the camera ray misses the sphere), the floor point under
    // the sphere is in its shadow: the shadow ray to the light is blocked.
    let shadowed = src(true).replace("origin = [0.0, 3.0, 0.0]", "origin = [0.3, 3.0, 0.0]");
    let s = scene(&shadowed);
    assert_eq!(render_scene(&s, 1, 1, 0).mean().0.x, 0.0);
}
