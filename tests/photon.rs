//! Photon mapping and SPPM against exact answers and against the path tracer: the flux of the
//! first photon hits, irradiance under a point light, the caustic of a glass sphere, and the
//! convergence of SPPM. Seeds are fixed; tolerances come from the measured spread.

mod common;
use common::*;
use lancer::integrator::photon::{estimate, trace_photons, KdTree, Photon};
use lancer::integrator::{IntegratorConfig, KernelFilter, PhotonIntegrator};
use lancer::math::Vec3A;
use lancer::scene::Scene;

/// Runs `f` in a rayon pool of two threads (the photon pass runs in the caller's pool).
fn in_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn first_hits_carry_the_emitted_power() {
    // A closed diffuse box (the inside of a cube) holding a point light, a spot light and a
    // rectangular area light: every photon path ends its first flight on a wall, so the
    // first-hit photons carry the lights' total power Σ Φ (within the Monte Carlo error of
    // the spot's falloff; the other lights give every photon the same weight).
    let s = scene(
        r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
[materials.wall]
type = "diffuse"
reflectance = 0.5
[[shapes]]
type = "cube"
material = "wall"
to_world = [{ scale = [2.0, 1.5, 1.0] }]
[[shapes]]
type = "rectangle"
material = "wall"
emission = 2.0
to_world = [{ scale = 0.3 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = 90.0 } }, { translate = [0.5, 1.4, 0.0] }]
[[lights]]
type = "point"
position = [-1.0, 0.2, 0.3]
intensity = 1.5
[[lights]]
type = "spot"
position = [0.5, -0.5, 0.0]
direction = [1.0, 0.3, 0.2]
intensity = 4.0
cutoff_angle = 50.0
falloff_start = 20.0
"#,
    );
    let expected: f64 = s.lights.iter().map(|l| l.power(&s.shapes, s.radius()).0.x as f64).sum();
    let n = 200_000u64;
    let traced = in_pool(|| trace_photons(&s, 0, n, 11, 8, &|p: &Photon| p.depth() == 0));
    assert_eq!(traced.emitted, n);
    // Each path contributes x_i = N·(its first-hit flux) (0 if none): mean and standard error.
    let xs: Vec<f64> = traced.photons.iter().map(|p| p.flux().0.x as f64 * n as f64).collect();
    assert!(
        xs.len() as u64 <= n && xs.len() as u64 > n * 99 / 100,
        "{} first hits",
        xs.len()
    );
    let mut all = xs.clone();
    all.resize(n as usize, 0.0);
    let (m, se) = mean_and_se(&all);
    assert!(
        (m - expected).abs() < 4.0 * se + 1e-4 * expected,
        "{m} ± {se}, emitted {expected}"
    );
    // Later bounces carry less: the walls absorb half.
    let all_hits = in_pool(|| trace_photons(&s, 0, 20_000, 12, 64, &|_: &Photon| true));
    let total: f64 = all_hits.photons.iter().map(|p| p.flux().0.x as f64).sum();
    // Σ over all bounces of ρ^k = 1/(1 − ρ) = 2 times the power.
    assert!(
        (total / expected - 2.0).abs() < 0.05,
        "all bounces carry {total}, expected {}",
        2.0 * expected
    );
}

/// A diffuse floor (the plane y = 0) under a point light of intensity `i` at height `h`.
fn floor_under_point_light(h: f32, i: f32) -> Scene {
    scene(&format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 3.0, 3.0]
target = [0.0, 0.0, 0.0]
[materials.floor]
type = "diffuse"
reflectance = 0.5
[[shapes]]
type = "plane"
normal = [0.0, 1.0, 0.0]
material = "floor"
[[lights]]
type = "point"
position = [0.0, {h}, 0.0]
intensity = {i}
"#
    ))
}

/// RMS relative error of the photon irradiance estimate Σ Φ/(π r²) (k nearest) against
/// E = I·cos θ/r² at 64 points on the floor, with `n` photons.
fn irradiance_error(s: &Scene, n: u64, k: usize, filter: KernelFilter) -> f64 {
    let (h, i) = (1.0f32, 2.0f32);
    let traced = in_pool(|| trace_photons(s, 0, n, 3, 1, &|p: &Photon| p.depth() == 0));
    let tree = in_pool(|| KdTree::build(traced.photons));
    let mut sum2 = 0.0f64;
    let count = 64;
    for j in 0..count {
        // Points on a spiral out to distance 1.5 from the foot of the light.
        let (r, phi) = (1.5 * ((j as f32 + 0.5) / count as f32).sqrt(), j as f32 * 2.4);
        let p = Vec3A::new(r * phi.cos(), 0.0, r * phi.sin());
        let d2 = r * r + h * h;
        let exact = (i * h / (d2 * d2.sqrt())) as f64;
        let e = estimate(&tree, p, k, 1.0, filter, |ph| ph.flux()).0.x as f64;
        sum2 += ((e - exact) / exact).powi(2);
    }
    (sum2 / count as f64).sqrt()
}

#[test]
fn density_estimate_matches_the_inverse_square_law() {
    // The relative error of a k-nearest estimate is about 1/√k (photon noise) plus the bias of
    // the kernel's width, which shrinks as photons grow; k grows as √N here. The bound
    // 1.6/√k (+2 % for the bias, the k/(k−1) factor included) is about 1.7–2× the errors
    // measured with the box kernel (0.160, 0.095, 0.053 for N = 2·10⁴, 2·10⁵, 10⁶); the cone
    // and Epanechnikov kernels, which weight fewer photons fully, measured 0.215, 0.102, 0.069
    // and 0.199, 0.096, 0.065, and get 1.25× the bound.
    let s = floor_under_point_light(1.0, 2.0);
    let mut last = f64::INFINITY;
    for (n, k) in [(20_000u64, 40usize), (200_000, 130), (1_000_000, 300)] {
        let tol = 1.6 / (k as f64).sqrt() + 0.02;
        assert!(tol < last, "the tolerance shrinks");
        last = tol;
        for filter in [KernelFilter::Box, KernelFilter::Cone, KernelFilter::Epanechnikov] {
            let err = irradiance_error(&s, n, k, filter);
            eprintln!("N = {n}, k = {k}, {filter:?}: RMS relative error {err:.4} (tolerance {tol:.4})");
            let tol = if filter == KernelFilter::Box { tol } else { tol * 1.25 };
            assert!(err < tol, "N = {n}, k = {k}, {filter:?}: error {err} ≥ {tol}");
        }
    }
}

/// A glass sphere (radius 0.7, centre at height 1) on a diffuse floor, lit from (1.5, 4, 0)
/// by `light`, seen by a 32 × 24 camera whose centre looks at the caustic's focus on the floor
/// near (−0.5, 0, 0), under the sphere. `integrator` is the body of `[integrator]`.
fn glass_sphere(light: &str, integrator: &str) -> Scene {
    scene(&format!(
        r#"
[camera]
type = "perspective"
origin = [-2.5, 2.0, 0.0]
target = [-0.5, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 30
[film]
width = 32
height = 24
[integrator]
{integrator}
[materials.floor]
type = "diffuse"
reflectance = 0.7
[materials.glass]
type = "dielectric"
ior = 1.5
[materials.lamp]
type = "diffuse"
reflectance = 0.0
[[shapes]]
type = "plane"
normal = [0.0, 1.0, 0.0]
material = "floor"
[[shapes]]
type = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.7
material = "glass"
{light}
"#
    ))
}

const POINT_LIGHT: &str = "[[lights]]\ntype = \"point\"\nposition = [1.5, 4.0, 0.0]\nintensity = 9.0";
/// A sphere of radius 0.15 and radiance 400 (intensity L·π r² ≈ 28 towards the scene).
const SPHERE_LIGHT: &str =
    "[[shapes]]\ntype = \"sphere\"\ncenter = [1.5, 4.0, 0.0]\nradius = 0.15\nmaterial = \"lamp\"\nemission = 400.0";

/// Mean red channel over the pixels [x0, x1) × [y0, y1).
fn window(f: &lancer::film::Film, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> f64 {
    let mut s = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            s += f.pixel(x, y).0.x as f64;
        }
    }
    s / ((x1 - x0) * (y1 - y0)) as f64
}

/// The focus of the caustic: the 4 × 4 pixels at the image centre.
const FOCUS: ((u32, u32), (u32, u32)) = ((14, 18), (10, 14));
/// Open floor beyond the sphere, lit directly: the top-left corner.
const OPEN: ((u32, u32), (u32, u32)) = ((0, 4), (0, 4));

#[test]
fn glass_sphere_focuses_a_point_light_only_photons_can_find() {
    let photon = glass_sphere(
        POINT_LIGHT,
        "type = \"photon\"\nphotons = 20000\ncaustic_photons = 400000\nk = 50\nmax_radius = 0.05\nfinal_gather = 4",
    );
    // Measured: focus 2.28, open floor 0.105 (path: 0.105 too); caustic-map irradiance at the
    // focus 472 against 0.40 unoccluded; path's focus 0.0015.
    let f = render_scene(&photon, 4, 2, 1);
    let (focus, open) = (window(&f, FOCUS.0, FOCUS.1), window(&f, OPEN.0, OPEN.1));
    eprintln!("photon: focus {focus}, open floor {open}");
    assert!(focus > 10.0 * open, "photon: focus {focus} vs open floor {open}");
    // The caustic map alone: irradiance at the focus against the unoccluded floor there.
    let cfg = match &photon.integrator {
        IntegratorConfig::Photon(c) => c.clone(),
        _ => unreachable!(),
    };
    let maps = in_pool(|| PhotonIntegrator::new(&photon, &cfg, 1));
    let e_focus = estimate(
        &maps.caustic,
        Vec3A::new(-0.5, 0.0, 0.0),
        50,
        0.05,
        KernelFilter::Box,
        |p| p.flux(),
    )
    .0
    .x;
    let e_open = 9.0 * 4.0 / 20f32.powf(1.5);
    eprintln!("caustic irradiance at the focus {e_focus}, unoccluded {e_open}");
    assert!(e_focus > 100.0 * e_open, "{e_focus} vs {e_open}");
    // The path tracer cannot sample point light → glass → floor: the focus stays dark.
    let path = glass_sphere(POINT_LIGHT, "type = \"path\"");
    let f = render_scene(&path, 16, 2, 1);
    let (focus, open) = (window(&f, FOCUS.0, FOCUS.1), window(&f, OPEN.0, OPEN.1));
    eprintln!("path: focus {focus}, open floor {open}");
    assert!(focus < 0.5 * open, "path: focus {focus} vs open floor {open}");
}

/// The long path-traced reference of the glass sphere under the sphere light (computed once
/// for the tests that share it): 32 renders of 128 spp with different seeds, and the
/// standard error of the focus mean.
fn sphere_light_reference() -> &'static (lancer::film::Film, f64) {
    static REF: std::sync::OnceLock<(lancer::film::Film, f64)> = std::sync::OnceLock::new();
    REF.get_or_init(|| {
        let s = glass_sphere(SPHERE_LIGHT, "type = \"path\"");
        let mut sum = lancer::film::Film::new(32, 24);
        let mut focus = Vec::new();
        for seed in 0..32 {
            let f = render_scene(&s, 128, 2, 100 + seed);
            focus.push(window(&f, FOCUS.0, FOCUS.1));
            sum.merge(&f, 0, 0);
        }
        let (_, se) = mean_and_se(&focus);
        (sum, se)
    })
}

/// RMS over the image of the difference to the reference, relative to the reference mean.
fn rms_to_reference(f: &lancer::film::Film) -> f64 {
    let (r, _) = sphere_light_reference();
    let (a, b) = (f.pixels(), r.pixels());
    let mean = b.iter().map(|p| p.0.x as f64).sum::<f64>() / b.len() as f64;
    let s2: f64 = a.iter().zip(&b).map(|(x, y)| ((x.0.x - y.0.x) as f64).powi(2)).sum();
    (s2 / a.len() as f64).sqrt() / mean
}

#[test]
fn photon_and_sppm_agree_with_path_tracing_in_the_caustic() {
    // With a small sphere light the path tracer does find the caustic (floor → glass → light
    // by BSDF sampling), slowly: its long render is the reference.
    let (reference, se) = sphere_light_reference();
    let want = window(reference, FOCUS.0, FOCUS.1);
    let photon = glass_sphere(
        SPHERE_LIGHT,
        "type = \"photon\"\nphotons = 20000\ncaustic_photons = 1000000\nk = 100\nmax_radius = 0.05\nfinal_gather = 4",
    );
    let got = window(&render_scene(&photon, 16, 2, 7), FOCUS.0, FOCUS.1);
    eprintln!("focus: path {want} ± {se}, photon {got}");
    let sppm = glass_sphere(
        SPHERE_LIGHT,
        "type = \"sppm\"\nphotons = 50000\ninitial_radius = 0.05\nalpha = 0.7",
    );
    let got_sppm = window(&render_scene(&sppm, 64, 2, 7), FOCUS.0, FOCUS.1);
    eprintln!("focus: sppm {got_sppm}");
    // Measured: path 6.889 ± 0.118, photon 6.942 (+0.8 %), SPPM after 64 passes 6.701 (−2.7 %,
    // the kernel still blurs the peak). Allowed: 5 % for the kernels' bias plus 3σ.
    assert!(
        (got - want).abs() < 0.05 * want + 3.0 * se,
        "photon {got} vs path {want} ± {se}"
    );
    assert!(
        (got_sppm - want).abs() < 0.05 * want + 3.0 * se,
        "sppm {got_sppm} vs path {want} ± {se}"
    );
}

#[test]
fn sppm_error_decreases_with_passes() {
    // Measured relative RMS errors: 1.90, 1.48, 1.08, 0.84 (the reference's own noise is part
    // of them, so they flatten out).
    let sppm = glass_sphere(SPHERE_LIGHT, "type = \"sppm\"\nphotons = 20000\ninitial_radius = 0.08");
    let mut last = f64::INFINITY;
    for passes in [2, 8, 32, 128] {
        let err = rms_to_reference(&render_scene(&sppm, passes, 2, 5));
        eprintln!("sppm {passes} passes: relative RMS error {err:.4}");
        assert!(err < last, "{passes} passes: error {err} ≥ {last}");
        last = err;
    }
}

#[test]
fn photon_and_sppm_images_do_not_depend_on_the_thread_count() {
    for integrator in [
        "type = \"photon\"\nphotons = 5000\ncaustic_photons = 20000\nfinal_gather = 2",
        "type = \"sppm\"\nphotons = 5000",
    ] {
        let s = glass_sphere(SPHERE_LIGHT, integrator);
        let (a, b) = (render_scene(&s, 2, 1, 3), render_scene(&s, 2, 2, 3));
        assert_eq!(a.pixels(), b.pixels(), "{integrator}");
        assert_ne!(
            a.pixels(),
            render_scene(&s, 2, 2, 4).pixels(),
            "{integrator}: the seed matters"
        );
        // A progressive render that reaches its spp (passes) is the one-shot render: the photon
        // maps are built once from the same seed, SPPM runs the same passes.
        let opts = lancer::render::RenderOptions::new(3, 2, 3);
        let never = std::sync::atomic::AtomicBool::new(false);
        let progressive = lancer::render::render_progressive(&s, &opts, 1e9, &never, &|_| {}).unwrap();
        assert_eq!(progressive.spp, 3);
        // (Equal up to the order of the film's sums, as in tests/determinism.rs.)
        let whole = render_scene(&s, 3, 2, 3);
        for (a, b) in whole.pixels().iter().zip(progressive.film.pixels()) {
            let (a, b) = (a.0, b.0);
            assert!(
                (a - b).abs().max_element() <= 1e-5 * a.max_element().max(1.0),
                "{integrator}: progressive"
            );
        }
    }
}

#[test]
fn cornell_box_mean_matches_path_tracing() {
    // Diffuse interreflection only (no caustics): the final gather into the global map, and
    // the global map read directly, against the path tracer on the image mean.
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell-box.toml")).unwrap();
    let with = |integrator: &str| {
        let text = src.replace("type = \"path\"\nmax_depth = 8", integrator);
        let mut s = scene(&text);
        s.set_resolution(32, 32);
        s
    };
    // Measured: +0.44 % (gather), +0.38 % (direct map), −0.18 % (SPPM); the density estimates'
    // blur at the box's corners is their bias.
    means_match_path_tracing(
        with,
        &[
            "type = \"photon\"\nphotons = 100000\nfinal_gather = 16\nmax_depth = 8",
            "type = \"photon\"\nphotons = 200000\nfinal_gather = 0\nk = 100\nmax_depth = 8",
            "type = \"sppm\"\nphotons = 20000\nmax_depth = 8",
        ],
    );
}

/// The image mean (red) of each integrator, 32 spp, within 1.5 % plus 3σ of the path tracer's
/// (depth 8; the mean and its standard error over 8 seeds of 64 spp).
fn means_match_path_tracing(with: impl Fn(&str) -> Scene, integrators: &[&str]) {
    let path = with("type = \"path\"\nmax_depth = 8");
    let means: Vec<f64> = (0..8)
        .map(|seed| render_scene(&path, 64, 2, seed).mean().0.x as f64)
        .collect();
    let (want, se) = mean_and_se(&means);
    for integrator in integrators {
        let got = render_scene(&with(integrator), 32, 2, 1).mean().0.x as f64;
        eprintln!("{integrator}: {got} vs path {want} ± {se}");
        assert!(
            (got - want).abs() < 0.015 * want + 3.0 * se,
            "{integrator}: {got} vs path {want} ± {se}"
        );
    }
}

#[test]
fn sppm_stops_between_passes_on_cancel_and_time_limit() {
    let s = glass_sphere(SPHERE_LIGHT, "type = \"sppm\"\nphotons = 2000");
    let opts = lancer::render::RenderOptions::new(1 << 20, 2, 0);
    let cancel = std::sync::atomic::AtomicBool::new(true);
    let out = lancer::render::render_progressive(&s, &opts, 1e9, &cancel, &|_| {}).unwrap();
    assert!(
        out.interrupted && out.spp == 1,
        "stopped after the first pass: {} passes",
        out.spp
    );
    let out = lancer::render::render(&s, &opts, &cancel, &|_| {}).unwrap();
    assert!(out.interrupted && out.spp == 1, "render(): {} passes", out.spp);
    let t = std::time::Instant::now();
    let never = std::sync::atomic::AtomicBool::new(false);
    let out = lancer::render::render_progressive(&s, &opts, 0.3, &never, &|_| {}).unwrap();
    assert!(
        out.spp > 1 && out.spp < 1 << 20 && !out.interrupted,
        "{} passes",
        out.spp
    );
    assert!(t.elapsed().as_secs_f64() < 3.0, "the time limit is respected");
    assert!(out.film.mean().0.x > 0.0);
}

#[test]
fn mixed_and_glossy_materials_match_path_tracing() {
    // Smooth plastic (a delta coating over a diffuse base), a rough metal and a Phong lobe: the
    // photon mappers split them into delta and non-delta parts differently from the path
    // tracer, and must still agree with it on the image mean.
    let src = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/caustic-cornell.toml")).unwrap();
    let src = src
        .replace(
            "[materials.mirror]\ntype = \"mirror\"",
            "[materials.mirror]\ntype = \"plastic\"\ndiffuse = [0.2, 0.4, 0.7]",
        )
        .replace(
            "[materials.glass]\ntype = \"dielectric\"\nior = 1.5",
            "[materials.glass]\ntype = \"conductor\"\npreset = \"Cu\"\nalpha = 0.3",
        )
        .replace(
            "[materials.white]\ntype = \"diffuse\"\nreflectance = [0.725, 0.71, 0.68]",
            "[materials.white]\ntype = \"phong\"\ndiffuse = [0.5, 0.5, 0.5]\nspecular = 0.2\nexponent = 20",
        );
    assert!(src.contains("plastic") && src.contains("\"Cu\"") && src.contains("phong"));
    let start = src.find("[integrator]").unwrap();
    let end = start + src[start..].find("\n\n").unwrap();
    let with = |integrator: &str| {
        let mut s = scene(&format!("{}[integrator]\n{integrator}{}", &src[..start], &src[end..]));
        s.set_resolution(32, 32);
        s
    };
    // Measured: +0.45 % (photon), +0.21 % (SPPM).
    means_match_path_tracing(
        with,
        &[
            "type = \"photon\"\nphotons = 100000\nfinal_gather = 16\nmax_depth = 8",
            "type = \"sppm\"\nphotons = 20000\nmax_depth = 8",
        ],
    );
}

/// A 32 × 24 view of a diffuse floor (5 × 5) with a red box and a sphere of material `sphere`
/// ("white", "red" or "glass"), lit by `lights`.
fn floor_box_sphere(origin: [f32; 3], target: [f32; 3], integrator: &str, sphere: &str, lights: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = {origin:?}
target = {target:?}
fov = 45
[film]
width = 32
height = 24
[integrator]
{integrator}
[materials.white]
type = "diffuse"
reflectance = 0.6
[materials.red]
type = "diffuse"
reflectance = [0.7, 0.2, 0.2]
[materials.glass]
type = "dielectric"
ior = 1.5
[[shapes]]
type = "rectangle"
material = "white"
to_world = [{{ scale = 2.5 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]
[[shapes]]
type = "cube"
material = "red"
to_world = [{{ scale = 0.4 }}, {{ translate = [-0.7, 0.4, -0.3] }}]
[[shapes]]
type = "sphere"
center = [0.6, 0.45, 0.2]
radius = 0.45
material = "{sphere}"
{lights}
"#
    )
}

#[test]
fn every_delta_and_infinite_light_matches_path_tracing() {
    // Photons from a directional light (through the disk over the scene's bounding sphere) and
    // a spot light, then from a constant sky, then a point light, on a bounded floor with a box and a sphere:
    // image means against path.
    // With a diffuse sphere they must agree; with a glass one the photon mappers also find the
    // caustics of these delta lights, which the path tracer cannot: they are brighter.
    let with = |integrator: &str, sphere: &str, lights: &str| {
        let mut s = scene(&floor_box_sphere(
            [0.0, 2.5, 4.0],
            [0.0, 0.3, 0.0],
            integrator,
            sphere,
            lights,
        ));
        s.set_resolution(32, 24);
        s
    };
    // Measured, diffuse sphere: photon −0.29 %, SPPM −0.40 % (−4.3 % with the directional light
    // alone before its photon disk was fixed); glass sphere: photon +0.72 %, SPPM +0.59 %; the
    // sky: photon +0.21 %, SPPM +0.34 %; a point light: photon −0.15 %, SPPM −0.27 %.
    let lights = "[[lights]]\ntype = \"directional\"\ndirection = [0.4, -1.0, -0.3]\nirradiance = 1.5\n\
        [[lights]]\ntype = \"spot\"\nposition = [1.5, 2.0, 1.5]\ndirection = [-1.0, -1.2, -1.0]\nintensity = 6.0\n\
        cutoff_angle = 35.0\nfalloff_start = 25.0";
    let sky = "[[lights]]\ntype = \"constant\"\nradiance = 0.3";
    let point = "[[lights]]\ntype = \"point\"\nposition = [0.5, 2.0, 1.0]\nintensity = 3.0";
    for (sphere, lights) in [("white", lights), ("glass", lights), ("white", sky), ("white", point)] {
        let path = with("type = \"path\"\nmax_depth = 8", sphere, lights);
        let means: Vec<f64> = (0..8)
            .map(|seed| render_scene(&path, 64, 2, seed).mean().0.x as f64)
            .collect();
        let (want, se) = mean_and_se(&means);
        for integrator in [
            "type = \"photon\"\nphotons = 100000\nfinal_gather = 16\nmax_radius = 0.1",
            "type = \"sppm\"\nphotons = 20000\ninitial_radius = 0.1",
        ] {
            let got = render_scene(&with(integrator, sphere, lights), 32, 2, 1).mean().0.x as f64;
            eprintln!("{sphere} {lights}: {integrator}: {got} vs path {want} ± {se}");
            if sphere == "white" {
                assert!(
                    (got - want).abs() < 0.01 * want + 3.0 * se,
                    "{integrator}: {got} vs path {want} ± {se}"
                );
            } else {
                assert!(
                    got > want + 3.0 * se && got < 1.05 * want,
                    "{integrator}: {got} vs path {want} ± {se}"
                );
            }
        }
    }
}

#[test]
fn environment_map_photons_match_path_tracing() {
    // A dim sky with a bright patch (a 32 × 16 EXR) over a floor, a sphere and a box. Its soft
    // shadows make single renders noisy (0.7 %), and renders of one seed share the camera-side
    // noise, so each integrator is averaged over 6 seeds. Measured: path 0.34217 ± 0.00059,
    // photon 0.34216 ± 0.00089, SPPM 0.34206 ± 0.00092.
    let dir = std::env::temp_dir().join(format!("lancer-photon-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut map = lancer::film::Film::new(32, 16);
    for y in 0..16 {
        for x in 0..32 {
            let v = if (4..7).contains(&y) && (10..14).contains(&x) {
                8.0
            } else {
                0.2
            };
            map.add_sample(x, y, lancer::spectrum::Spectrum::splat(v), 1.0);
        }
    }
    let file = dir.join("sky.exr");
    lancer::film::write_exr(&map, &file).unwrap();
    let sky = format!("[[lights]]\ntype = \"envmap\"\nfile = {:?}", file.to_str().unwrap());
    let with = |integrator: &str| scene(&floor_box_sphere([0.0, 5.0, 1.0], [0.0; 3], integrator, "white", &sky));
    let estimate = |integrator: &str, spp: u32| {
        let s = with(integrator);
        let means: Vec<f64> = (0..6)
            .map(|seed| render_scene(&s, spp, 2, seed).mean().0.x as f64)
            .collect();
        mean_and_se(&means)
    };
    let (want, se) = estimate("type = \"path\"\nmax_depth = 8", 32);
    for integrator in [
        "type = \"photon\"\nphotons = 50000\nfinal_gather = 8\nmax_radius = 0.1",
        "type = \"sppm\"\nphotons = 20000\ninitial_radius = 0.1",
    ] {
        let (got, se_got) = estimate(integrator, 32);
        let tol = 0.005 * want + 3.0 * (se * se + se_got * se_got).sqrt();
        eprintln!("{integrator}: {got} ± {se_got} vs path {want} ± {se}");
        assert!(
            (got - want).abs() < tol,
            "{integrator}: {got} ± {se_got} vs path {want} ± {se}"
        );
    }
}
