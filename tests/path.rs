//! Path tracing against exact answers: white furnaces, pbrt-v4's point light in a diffuse
//! sphere, and agreement between `direct`, `path` at max_depth = 1 and `whitted`.
//! Tolerances come from the spread of independent renders (different seeds).

mod common;
use common::*;
use lancer::scene::Scene;

/// Mean and standard error of the image mean over `seeds` renders.
fn estimate(s: &Scene, spp: u32, seeds: u64) -> (f64, f64) {
    let means: Vec<f64> = (0..seeds)
        .map(|seed| render_scene(s, spp, 0, seed).mean().0.x as f64)
        .collect();
    mean_and_se(&means)
}

fn inside_sphere(material: &str, integrator: &str, extra: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
fov = 60
[film]
width = 12
height = 12
[integrator]
{integrator}
[materials.m]
{material}
[[shapes]]
type = "sphere"
radius = 1.0
material = "m"
{extra}
"#
    )
}

#[test]
fn white_furnace_emitting_diffuse_enclosure() {
    // Every point of a closed enclosure emits Le = 1 and reflects ρ = 0.5 diffusely:
    // L = Le / (1 − ρ) = 2 everywhere, with unlimited depth and Russian roulette.
    let s = scene(&inside_sphere(
        "type = \"diffuse\"\nreflectance = 0.5",
        "type = \"path\"\nmax_depth = -1\nrr_depth = 2",
        "emission = 1.0\ntwo_sided = true",
    ));
    let (m, se) = estimate(&s, 16, 8);
    assert!((m - 2.0).abs() < 4.0 * se + 2e-3, "{m} ± {se}, expected 2");
    // Truncated at max_depth = 2: Le (1 + ρ + ρ²) = 1.75 exactly in expectation.
    let s = scene(&inside_sphere(
        "type = \"diffuse\"\nreflectance = 0.5",
        "type = \"path\"\nmax_depth = 2",
        "emission = 1.0\ntwo_sided = true",
    ));
    let (m, se) = estimate(&s, 16, 8);
    assert!((m - 1.75).abs() < 4.0 * se + 2e-3, "{m} ± {se}, expected 1.75");
}

#[test]
fn point_light_inside_a_diffuse_sphere() {
    // pbrt-v4's analytic scene: ρ = 0.5, point light of intensity π at the centre of the unit
    // sphere: E = π, direct L = ρ/π·E = 0.5, and all bounces L = 0.5 / (1 − 0.5) = 1.
    let light = "[[lights]]\ntype = \"point\"\nposition = [0.0, 0.0, 0.0]\nintensity = 3.14159265";
    let mat = "type = \"diffuse\"\nreflectance = 0.5";
    let path = scene(&inside_sphere(mat, "type = \"path\"", light));
    let (m, se) = estimate(&path, 16, 8);
    assert!((m - 1.0).abs() < 4.0 * se + 2e-3, "path: {m} ± {se}, expected 1");
    let direct = scene(&inside_sphere(mat, "type = \"direct\"", light));
    let (m, se) = estimate(&direct, 4, 4);
    assert!((m - 0.5).abs() < 4.0 * se + 1e-3, "direct: {m} ± {se}, expected 0.5");
    let whitted = scene(&inside_sphere(mat, "type = \"whitted\"", light));
    let (m, _) = estimate(&whitted, 4, 1);
    assert!((m - 0.5).abs() < 1e-3, "whitted: {m}, expected 0.5");
}

#[test]
fn energy_conserving_spheres_vanish_under_a_constant_environment() {
    // A closed object of an energy-conserving, non-absorbing BSDF under uniform radiance 1
    // looks like the background: L = 1 in every pixel. (Rough dielectrics are left out: the
    // single-scattering microfacet model loses 2–15 % per interaction, most from inside.)
    for material in [
        "type = \"diffuse\"\nreflectance = 1.0",
        "type = \"dielectric\"\nior = 1.5",
        "type = \"mirror\"",
    ] {
        let src = format!(
            r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 30
[film]
width = 10
height = 10
[integrator]
type = "path"
rr_depth = 3
[materials.m]
{material}
[[shapes]]
type = "sphere"
material = "m"
[[lights]]
type = "constant"
radiance = 1.0
"#
        );
        let s = scene(&src);
        let (m, se) = estimate(&s, 16, 6);
        assert!((m - 1.0).abs() < 4.0 * se + 5e-3, "{material}: {m} ± {se}, expected 1");
    }
}

#[test]
fn direct_path_at_depth_one_and_whitted_agree() {
    // A diffuse Cornell-like scene lit by a point light and an area light: direct light only.
    let base = |integrator: &str| {
        format!(
            r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 3.9]
target = [0.0, 0.0, 0.0]
[film]
width = 24
height = 24
[integrator]
{integrator}
[materials.white]
type = "diffuse"
reflectance = 0.7
[materials.red]
type = "diffuse"
reflectance = [0.6, 0.1, 0.1]
[[shapes]]
type = "rectangle"
material = "white"
to_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}, {{ translate = [0.0, -1.0, 0.0] }}]
[[shapes]]
type = "rectangle"
material = "white"
to_world = [{{ translate = [0.0, 0.0, -1.0] }}]
[[shapes]]
type = "sphere"
center = [0.3, -0.6, -0.2]
radius = 0.4
material = "red"
[[shapes]]
type = "rectangle"
emission = 6.0
to_world = [{{ scale = 0.3 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 0.9, 0.0] }}]
[[lights]]
type = "point"
position = [-0.5, 0.5, 0.5]
intensity = 1.5
"#
        )
    };
    let w = estimate(&scene(&base("type = \"whitted\"\nlight_samples = 4")), 16, 6);
    let p = estimate(&scene(&base("type = \"path\"\nmax_depth = 1")), 16, 6);
    let d = estimate(&scene(&base("type = \"direct\"")), 16, 6);
    for (name, (m, se)) in [("path", p), ("direct", d)] {
        let tol = 4.0 * (se * se + w.1 * w.1).sqrt() + 1e-3;
        assert!((m - w.0).abs() < tol, "{name}: {m} ± {se} vs whitted {} ± {}", w.0, w.1);
    }
    // And light bounces add light: the full path tracer is brighter.
    let full = estimate(&scene(&base("type = \"path\"")), 16, 3);
    assert!(full.0 > p.0 + 4.0 * (full.1 + p.1), "{full:?} vs {p:?}");
}

#[test]
fn the_issue_materials_parse_as_written() {
    let src = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
[film]
width = 16
height = 12
[integrator]
type = "path"
max_depth = 4

[materials.gold]
type = "conductor"
eta = [0.143036, 0.375307, 1.44205]   # or preset = "Au" | "Ag" | "Cu" | "Al" instead of eta and k
k = [3.983, 2.38556, 1.60336]
alpha = 0.15

[materials.frosted]
type = "rough_dielectric"
ior = 1.5
alpha = 0.1

[materials.varnish]
type = "plastic"
diffuse = [0.2, 0.4, 0.8]
ior = 1.5
alpha = 0.0

[materials.checker]
type = "diffuse"
reflectance = { type = "checkerboard", color0 = [0.1, 0.1, 0.1], color1 = [0.9, 0.9, 0.9], scale = 8.0 }

[materials.silver]
type = "conductor"
preset = "Ag"

[materials.mix]
type = "blend"
materials = ["varnish", "silver"]
weight = 0.3

[[shapes]]
type = "sphere"
center = [-1.2, 0.0, 0.0]
radius = 0.5
material = "gold"
[[shapes]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 0.5
material = "frosted"
[[shapes]]
type = "sphere"
center = [1.2, 0.0, 0.0]
radius = 0.5
material = "mix"
[[shapes]]
type = "rectangle"
material = "checker"
to_world = [{ scale = 5.0 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = -90.0 } }, { translate = [0.0, -0.5, 0.0] }]
[[lights]]
type = "spot"
position = [0.0, 3.0, 2.0]
target = [0.0, 0.0, 0.0]
intensity = 20.0
cutoff_angle = 35.0
[[lights]]
type = "directional"
direction = [0.3, -1.0, -0.2]
irradiance = 0.5
[[lights]]
type = "constant"
radiance = 0.1
"#;
    let s = scene(src);
    assert_eq!(s.materials.len(), 6);
    let film = render_scene(&s, 4, 0, 0);
    assert!(film.mean().is_finite() && film.mean().max_component() > 0.01);
    assert_eq!(film.rejected, 0);
}

#[test]
fn environment_maps_and_image_textures() {
    let dir = std::env::temp_dir().join(format!("lancer-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A uniform map of radiance 1 (64 × 32 EXR): a white diffuse sphere vanishes in it.
    let mut film = lancer::film::Film::new(64, 32);
    for y in 0..32 {
        for x in 0..64 {
            film.add_sample(x, y, lancer::spectrum::Spectrum::ONE, 1.0);
        }
    }
    lancer::film::write_exr(&film, &dir.join("white.exr")).unwrap();
    let furnace = "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 30\n[film]\nwidth = 10\nheight = 10\n[integrator]\ntype = \"path\"\n[materials.w]\ntype = \"diffuse\"\nreflectance = 1.0\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"w\"\n[[lights]]\ntype = \"envmap\"\nfile = \"white.exr\"\nscale = 2.0\n";
    std::fs::write(dir.join("furnace.toml"), furnace).unwrap();
    let s = lancer::scene::load_file(&dir.join("furnace.toml")).unwrap_or_else(|e| panic!("{e}"));
    let (m, se) = estimate(&s, 16, 6);
    assert!(
        (m - 2.0).abs() < 4.0 * se + 1e-2,
        "{m} ± {se}, expected 2 (the map's radiance × scale)"
    );

    // A four-colour sRGB PNG as a texture, seen through the albedo view: each quarter of a
    // rectangle shows its texel (uv (0, 0) is the bottom left of the image).
    // (Quadrants of 4 × 4 texels, so bilinear filtering at the quadrant centres is exact.)
    let mut tex = lancer::film::Film::new(8, 8);
    let colours = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
    for y in 0..8 {
        for x in 0..8 {
            let c = colours[(x / 4 + 2 * (y / 4)) as usize];
            tex.add_sample(x, y, lancer::spectrum::Spectrum::from_array(c), 1.0);
        }
    }
    lancer::film::write_png(&tex, &dir.join("tex.png"), 0.0).unwrap();
    let textured = "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 36.8699\n[film]\nwidth = 4\nheight = 4\n[integrator]\ntype = \"albedo\"\n[materials.t]\ntype = \"diffuse\"\nreflectance = { type = \"bitmap\", file = \"tex.png\" }\n[[shapes]]\ntype = \"rectangle\"\nmaterial = \"t\"\n";
    std::fs::write(dir.join("tex.toml"), textured).unwrap();
    let s = lancer::scene::load_file(&dir.join("tex.toml")).unwrap_or_else(|e| panic!("{e}"));
    let f = render_scene(&s, 4, 1, 0);
    // The camera looks down −z with +x to the right: image top-left shows texel (0, 0) = red.
    let px = |x, y| f.pixel(x, y).0;
    // (Texels wrap around, so the image's edges blend a little with the opposite edge.)
    assert!(px(0, 0).x > 0.8 && px(0, 0).y < 0.2, "{:?}", px(0, 0));
    assert!(px(3, 0).y > 0.8 && px(3, 0).x < 0.2, "{:?}", px(3, 0));
    assert!(px(0, 3).z > 0.8 && px(0, 3).x < 0.2, "{:?}", px(0, 3));
    assert!(px(3, 3).min_element() > 0.8, "{:?}", px(3, 3));
    // A missing image is an error at the material's line.
    std::fs::write(dir.join("bad.toml"), textured.replace("tex.png", "nope.png")).unwrap();
    let e = lancer::scene::load_file(&dir.join("bad.toml"))
        .map(|_| ())
        .expect_err("missing image");
    assert!(e.to_string().contains("nope.png"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A blend's weight may be a texture: with a checkerboard weight of 0 and 1 between two
/// diffuse materials the albedo is exactly a checkerboard of their reflectances, and a grey
/// weight mixes them.
#[test]
fn textured_blend_weights_follow_the_texture() {
    let head = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
fov = 40.0
[film]
width = 24
height = 24
spp = 1
[integrator]
type = "albedo"
[materials.dark]
type = "diffuse"
reflectance = 0.1
[materials.light]
type = "diffuse"
reflectance = 0.9
[[shapes]]
type = "rectangle"
material = "m"
[[lights]]
type = "constant"
radiance = 1.0
"#;
    let blend = |weight: &str| {
        format!("{head}[materials.m]\ntype = \"blend\"\nmaterials = [\"dark\", \"light\"]\nweight = {weight}\n")
    };
    let checks = r#"{ type = "checkerboard", color0 = 0.0, color1 = 1.0, scale = 4.0 }"#;
    let a = render_scene(&scene(&blend(checks)), 1, 1, 3);
    let b = render_scene(
        &scene(&format!(
            "{head}[materials.m]\ntype = \"diffuse\"\nreflectance = {{ type = \"checkerboard\", color0 = 0.1, color1 = 0.9, scale = 4.0 }}\n"
        )),
        1,
        1,
        3,
    );
    assert_eq!(a.pixels(), b.pixels());
    let both = a.pixels().iter().filter(|p| p.average() > 0.5).count();
    assert!(both > 100 && both < 400, "{both} light pixels of 576");
    // A constant weight given as a grey table, and as a number.
    let c = render_scene(&scene(&blend("[0.25, 0.25, 0.25]")), 1, 1, 3);
    let d = render_scene(&scene(&blend("0.25")), 1, 1, 3);
    assert_eq!(c.pixels(), d.pixels());
    let centre = c.pixels()[12 * 24 + 12].average();
    assert!((centre - 0.3).abs() < 1e-5, "{centre}");
}

/// Roughness may be a texture (its luminance is α) on conductors, rough glass and plastic, and
/// `remap_roughness` takes α = √(value) as pbrt-v4's `remaproughness`: a checkerboard's squares
/// give the lobe their α, a grey texture renders as the number, and a remapped 0.09 as 0.3.
#[test]
fn textured_roughness_gives_each_point_its_alpha() {
    let head = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
[film]
width = 16
height = 16
spp = 4
[[shapes]]
type = "sphere"
material = "m"
[[lights]]
type = "constant"
radiance = 1.0
[[lights]]
type = "point"
position = [1.0, 2.0, 3.0]
intensity = 10.0
"#;
    let with = |m: &str| scene(&format!("{head}[materials.m]\n{m}\n"));
    let s = with(
        "type = \"conductor\"\npreset = \"Au\"\nalpha = { type = \"checkerboard\", color0 = 0.05, color1 = 0.5, scale = 2.0 }",
    );
    let mut wl = lancer::spectrum::Wavelengths::Rgb;
    for (uv, want) in [((0.25, 0.25), 0.05), ((0.75, 0.25), 0.5)] {
        let b = s.materials[0].bsdf(lancer::math::Vec2::new(uv.0, uv.1), &mut wl);
        match b.a {
            lancer::material::Lobe::Conductor(c) => assert!((c.alpha - want).abs() < 1e-6, "{}", c.alpha),
            other => panic!("{other:?}"),
        }
    }
    let close = |a: &lancer::film::Film, b: &lancer::film::Film| {
        let (a, b) = (a.pixels(), b.pixels());
        a.iter()
            .zip(&b)
            .all(|(x, y)| (*x - *y).map(f32::abs).max_component() <= 1e-3 * (1.0 + y.max_component()))
    };
    for kind in [
        "type = \"conductor\"\npreset = \"Cu\"",
        "type = \"rough_dielectric\"",
        "type = \"plastic\"\ndiffuse = 0.4",
    ] {
        let number = render_scene(&with(&format!("{kind}\nalpha = 0.3")), 4, 1, 5);
        let grey = render_scene(
            &with(&format!(
                "{kind}\nalpha = {{ type = \"checkerboard\", color0 = 0.3, color1 = 0.3 }}"
            )),
            4,
            1,
            5,
        );
        let remapped = render_scene(&with(&format!("{kind}\nalpha = 0.09\nremap_roughness = true")), 4, 1, 5);
        assert!(close(&grey, &number) && close(&remapped, &number), "{kind}");
    }
}
