//! Bidirectional path tracing against the path tracer: the Cornell box (image mean and
//! per-pixel z-scores), each strategy (s, t) alone for its path length, light tracing alone,
//! every kind of light, a thin lens, and the caustic of a point light under a glass sphere
//! that the path tracer cannot find. Tolerances come from the spread of independent renders.

mod common;
use common::*;
use lancer::film::Film;
use lancer::integrator::{Bdpt, IntegratorConfig, PathTracer};
use lancer::scene::Scene;

/// The built-in scene: a Cornell box with a mirror and a glass sphere, a Phong cube, a point
/// light and an area light.
fn cornell(size: u32) -> Scene {
    let mut s = lancer::scene::builtin::cornell().unwrap();
    s.set_resolution(size, size);
    s
}

/// The classic, diffuse Cornell box (`scenes/cornell-box.toml`): every strategy can sample
/// every path in it.
fn diffuse_cornell(size: u32) -> Scene {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell-box.toml");
    let mut s = lancer::scene::load_file(file.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    s.set_resolution(size, size);
    s
}

fn with(s: &Scene, i: IntegratorConfig) -> Scene {
    let mut s = s.clone();
    s.integrator = i;
    s
}

fn path(max_depth: u32) -> IntegratorConfig {
    IntegratorConfig::Path(PathTracer {
        max_depth: Some(max_depth),
        // No Russian roulette: BDPT has none either, so both have the same variance structure.
        rr_depth: 1000,
    })
}

fn bdpt(max_depth: u32, strategy: Option<(u32, u32)>) -> IntegratorConfig {
    IntegratorConfig::Bdpt(Bdpt { max_depth, strategy })
}

/// Per-pixel means (RGB) and standard errors over `seeds` renders of `spp`.
struct Estimate {
    mean: Vec<[f64; 3]>,
    se: Vec<[f64; 3]>,
    /// Image mean per channel and its standard error (from the spread of the seeds' means).
    image: [(f64, f64); 3],
}

fn estimate(s: &Scene, spp: u32, seeds: u64, first_seed: u64) -> Estimate {
    let films: Vec<Film> = (0..seeds).map(|k| render_scene(s, spp, 0, first_seed + k)).collect();
    let n = (s.film.width * s.film.height) as usize;
    let mut mean = vec![[0.0; 3]; n];
    let mut se = vec![[0.0; 3]; n];
    for (i, (m, e)) in mean.iter_mut().zip(&mut se).enumerate() {
        let (x, y) = (i as u32 % s.film.width, i as u32 / s.film.width);
        for c in 0..3 {
            let v: Vec<f64> = films.iter().map(|f| f.pixel(x, y).to_array()[c] as f64).collect();
            (m[c], e[c]) = mean_and_se(&v);
        }
    }
    let image = [0, 1, 2].map(|c| {
        let v: Vec<f64> = films.iter().map(|f| f.mean().to_array()[c] as f64).collect();
        mean_and_se(&v)
    });
    Estimate { mean, se, image }
}

/// The two images agree: per channel, image means within `rel` and within 4.5 standard
/// errors; per pixel, z-scores distributed as expected: at most 2 % of the pixel channels
/// beyond 4 standard errors (Student's t with 7 to 15 degrees of freedom puts 0.1–0.5 %
/// there; the rest is left to the heavier tails of bidirectional estimates). Channels black in
/// both images are left out.
fn assert_agree(a: &Estimate, b: &Estimate, rel: f64, what: &str) {
    for c in 0..3 {
        let ((ma, sa), (mb, sb)) = (a.image[c], b.image[c]);
        let se = (sa * sa + sb * sb).sqrt();
        assert!(
            (ma - mb).abs() <= 4.5 * se && (ma - mb).abs() <= rel * mb.abs().max(1e-6),
            "{what}, channel {c}: {ma} ± {sa} against {mb} ± {sb}"
        );
    }
    let (mut far, mut total) = (0usize, 0usize);
    for (i, (pa, pb)) in a.mean.iter().zip(&b.mean).enumerate() {
        for c in 0..3 {
            let se = (a.se[i][c].powi(2) + b.se[i][c].powi(2)).sqrt();
            if se > 0.0 && pa[c].abs().max(pb[c].abs()) > 1e-4 {
                total += 1;
                if ((pa[c] - pb[c]) / se).abs() > 4.0 {
                    far += 1;
                }
            }
        }
    }
    assert!(total > 0, "{what}: black images");
    assert!(
        far * 50 <= total,
        "{what}: {far} of {total} pixel channels beyond 4 standard errors"
    );
}

#[test]
fn bdpt_equals_path_on_the_cornell_box() {
    let s = diffuse_cornell(24);
    let reference = estimate(&with(&s, path(8)), 256, 8, 100);
    let b = estimate(&with(&s, bdpt(8, None)), 64, 8, 200);
    assert_agree(&b, &reference, 0.005, "bdpt against path");
}

#[test]
fn bdpt_equals_path_through_mirrors_glass_and_phong() {
    // The built-in scene without its point light (whose caustics through the glass and off
    // the mirror a path tracer cannot find), with the box filter that BDPT's samples use, and
    // its area light 3 × wider (and 9 × dimmer): the small one's caustics on the ceiling, off
    // the mirror sphere, are rare, heavy-tailed events for the path tracer (its 2,048 samples
    // per pixel read 20 % low there, which per-pixel z-scores flag).
    let src = lancer::scene::builtin::CORNELL;
    let start = src.find("[[lights]]").expect("the built-in scene has a point light");
    let src = src[..start]
        .replace("emission = [17.0, 12.0, 4.0]", "emission = [1.889, 1.333, 0.444]")
        .replace("scale = [0.25, 0.2, 1.0]", "scale = [0.75, 0.6, 1.0]");
    let mut s = scene(&src);
    s.set_resolution(24, 24);
    s.film.filter = lancer::film::Filter::Box;
    let reference = estimate(&with(&s, path(8)), 256, 8, 100);
    let b = estimate(&with(&s, bdpt(8, None)), 64, 8, 200);
    assert_agree(&b, &reference, 0.01, "bdpt against path, specular materials");
}

#[test]
fn each_strategy_alone_gives_its_path_length() {
    // pbrt's consistency test: for paths of d scattering events, every strategy (s, t) with
    // s + t = d + 2 alone (unweighted) is an estimator of the same light: that of path(d)
    // minus path(d − 1).
    let s = diffuse_cornell(12);
    let by_depth: Vec<Estimate> = (0..=3).map(|d| estimate(&with(&s, path(d)), 256, 8, 10)).collect();
    for d in 1..=3u32 {
        let (hi, lo) = (&by_depth[d as usize], &by_depth[d as usize - 1]);
        for strategy_s in 0..=d + 1 {
            let t = d + 2 - strategy_s;
            let e = estimate(&with(&s, bdpt(d, Some((strategy_s, t)))), 64, 8, 30);
            for c in 0..3 {
                let m = hi.image[c].0 - lo.image[c].0;
                let se_ref = (hi.image[c].1.powi(2) + lo.image[c].1.powi(2)).sqrt();
                let (mb, sb) = e.image[c];
                let se = (se_ref * se_ref + sb * sb).sqrt();
                assert!(
                    (mb - m).abs() <= 4.5 * se,
                    "depth {d}, strategy s = {strategy_s}, t = {t}, channel {c}: {mb} ± {sb}, expected {m} ± {se_ref}"
                );
            }
        }
    }
}

#[test]
fn light_tracing_alone_equals_path_on_a_diffuse_scene() {
    // Light tracing (t = 1) makes every path of one or more bounces; summed over s it is the
    // path tracer's image without the emitters seen directly (depth 0).
    let s = diffuse_cornell(12);
    let d = 3;
    let total = path_minus_direct_view(&s, d);
    let films: Vec<Vec<Film>> = (0..8u64)
        .map(|k| {
            (2..=d + 1)
                .map(|st| render_scene(&with(&s, bdpt(d, Some((st, 1)))), 64, 0, 300 + k))
                .collect()
        })
        .collect();
    let n = (12 * 12) as usize;
    let mut light = Estimate {
        mean: vec![[0.0; 3]; n],
        se: vec![[0.0; 3]; n],
        image: [(0.0, 0.0); 3],
    };
    for i in 0..n {
        let (x, y) = (i as u32 % 12, i as u32 / 12);
        for c in 0..3 {
            let v: Vec<f64> = films
                .iter()
                .map(|fs| fs.iter().map(|f| f.pixel(x, y).to_array()[c] as f64).sum())
                .collect();
            (light.mean[i][c], light.se[i][c]) = mean_and_se(&v);
        }
    }
    for c in 0..3 {
        let v: Vec<f64> = films
            .iter()
            .map(|fs| fs.iter().map(|f| f.mean().to_array()[c] as f64).sum())
            .collect();
        light.image[c] = mean_and_se(&v);
    }
    assert_agree(&light, &total, 0.02, "light tracing against path");
}

/// path(d) − path(0): the image of paths with one to d bounces, per pixel, with standard
/// errors.
fn path_minus_direct_view(s: &Scene, d: u32) -> Estimate {
    let mut a = estimate(&with(s, path(d)), 256, 8, 40);
    let b = estimate(&with(s, path(0)), 1024, 8, 50);
    for i in 0..a.mean.len() {
        for c in 0..3 {
            a.mean[i][c] -= b.mean[i][c];
            a.se[i][c] = (a.se[i][c].powi(2) + b.se[i][c].powi(2)).sqrt();
        }
    }
    for c in 0..3 {
        a.image[c].0 -= b.image[c].0;
        a.image[c].1 = (a.image[c].1.powi(2) + b.image[c].1.powi(2)).sqrt();
    }
    a
}

/// A diffuse scene (a floor, a box and a sphere, open to the sky) lit by `lights`.
fn lit_by(lights: &str, camera: &str) -> Scene {
    scene(&lit_by_source(lights, camera))
}

fn lit_by_source(lights: &str, camera: &str) -> String {
    format!(
        r#"
{camera}
[film]
width = 16
height = 12
[integrator]
type = "path"
[materials.grey]
type = "diffuse"
reflectance = 0.6
[materials.red]
type = "diffuse"
reflectance = [0.7, 0.2, 0.1]
[[shapes]]
type = "rectangle"
material = "grey"
to_world = [{{ scale = 3.0 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]
[[shapes]]
type = "sphere"
center = [0.3, 0.5, 0.0]
radius = 0.5
material = "red"
[[shapes]]
type = "cube"
material = "grey"
to_world = [{{ scale = 0.3 }}, {{ translate = [-0.8, 0.3, 0.4] }}]
{lights}
"#
    )
}

const PINHOLE: &str = "[camera]\ntype = \"perspective\"\norigin = [0.0, 2.0, 4.0]\ntarget = [0.0, 0.3, 0.0]\nfov = 45";

#[test]
fn every_kind_of_light_agrees_with_path() {
    let lights = [
        "[[lights]]\ntype = \"point\"\nposition = [1.0, 2.5, 1.0]\nintensity = 8.0",
        "[[lights]]\ntype = \"spot\"\nposition = [-1.0, 2.5, 1.0]\ndirection = [0.4, -1.0, -0.3]\nintensity = 12.0\ncutoff_angle = 40.0\nfalloff_start = 25.0",
        "[[lights]]\ntype = \"directional\"\ndirection = [-0.3, -1.0, -0.5]\nirradiance = 2.0",
        "[[lights]]\ntype = \"constant\"\nradiance = 0.8",
        "[[shapes]]\ntype = \"rectangle\"\nmaterial = \"grey\"\nemission = 6.0\nto_world = [{ scale = 0.3 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = 120.0 } }, { translate = [0.0, 1.8, 1.0] }]",
        "[[shapes]]\ntype = \"sphere\"\ncenter = [-1.2, 1.2, -0.5]\nradius = 0.3\nmaterial = \"grey\"\nemission = 6.0",
    ];
    for light in lights {
        let s = lit_by(light, PINHOLE);
        let reference = estimate(&with(&s, path(5)), 256, 8, 60);
        let b = estimate(&with(&s, bdpt(5, None)), 32, 16, 70);
        assert_agree(&b, &reference, 0.02, light);
    }
}

#[test]
fn a_thin_lens_and_an_environment_map_agree_with_path() {
    let dir = std::env::temp_dir().join(format!("lancer-bdpt-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A sky brighter at the top and towards +x.
    let mut film = Film::new(32, 16);
    for y in 0..16 {
        for x in 0..32 {
            let v = 0.2 + 2.0 * (1.0 - y as f32 / 16.0) * (x as f32 / 32.0);
            film.add_sample(x, y, lancer::spectrum::Spectrum::from_array([v, 0.8 * v, 0.6]), 1.0);
        }
    }
    lancer::film::write_exr(&film, &dir.join("sky.exr")).unwrap();
    let thin = "[camera]\ntype = \"thin_lens\"\norigin = [0.0, 2.0, 4.0]\ntarget = [0.0, 0.3, 0.0]\nfov = 45\naperture_radius = 0.2\nfocus_distance = 4.0";
    let src = lit_by_source("[[lights]]\ntype = \"envmap\"\nfile = \"sky.exr\"", thin);
    std::fs::write(dir.join("sky.toml"), src).unwrap();
    let s = lancer::scene::load_file(&dir.join("sky.toml")).unwrap_or_else(|e| panic!("{e}"));
    let reference = estimate(&with(&s, path(5)), 256, 8, 80);
    let b = estimate(&with(&s, bdpt(5, None)), 64, 8, 90);
    assert_agree(&b, &reference, 0.02, "thin lens under an environment map");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bdpt_finds_the_caustic_of_a_point_light_that_path_cannot() {
    // A point light over a glass sphere on a diffuse floor: the focused light under the
    // sphere (point light → glass → glass → floor → camera) has no path a path tracer can
    // sample; light tracing (t = 1) finds it. SPPM, which also finds it, is the reference.
    let src = r#"
[camera]
type = "perspective"
origin = [0.0, 3.2, 4.2]
target = [0.0, 0.3, 0.0]
fov = 40
[film]
width = 32
height = 24
[integrator]
type = "sppm"
photons = 200000
initial_radius = 0.1
[materials.floor]
type = "diffuse"
reflectance = 0.7
[materials.glass]
type = "dielectric"
ior = 1.5
[[shapes]]
type = "rectangle"
material = "floor"
to_world = [{ scale = 4.0 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = -90.0 } }]
[[shapes]]
type = "sphere"
center = [0.0, 1.0, 0.0]
radius = 0.7
material = "glass"
[[lights]]
type = "point"
position = [0.6, 4.0, 0.3]
intensity = 30.0
"#;
    let s = scene(src);
    let sppm = render_scene(&s, 64, 0, 1);
    let b = render_scene(&with(&s, bdpt(6, None)), 256, 0, 2);
    let p = render_scene(&with(&s, path(6)), 256, 0, 3);
    // The caustic: pixels that SPPM finds more than twice as bright as the path tracer.
    let (mut in_sppm, mut in_bdpt, mut in_path, mut count) = (0.0, 0.0, 0.0, 0);
    for y in 0..24 {
        for x in 0..32 {
            let (a, q) = (sppm.pixel(x, y).luminance(), p.pixel(x, y).luminance());
            if a > 2.0 * q + 0.05 {
                in_sppm += a as f64;
                in_bdpt += b.pixel(x, y).luminance() as f64;
                in_path += q as f64;
                count += 1;
            }
        }
    }
    assert!(count >= 6, "the caustic covers {count} pixels");
    assert!(
        (in_bdpt - in_sppm).abs() < 0.12 * in_sppm,
        "caustic: bdpt {in_bdpt}, sppm {in_sppm}, path {in_path} over {count} pixels"
    );
    assert!(in_path < 0.5 * in_sppm, "path {in_path} against sppm {in_sppm}");
}

#[test]
fn bdpt_images_do_not_depend_on_the_thread_count() {
    let s = with(&cornell(20), bdpt(5, None));
    let a = render_scene(&s, 4, 1, 5);
    let b = render_scene(&s, 4, 2, 5);
    assert_eq!(a.pixels(), b.pixels());
    assert!(a.has_splats());
}

/// Every `toml` block of docs/bidirectional.md loads (in a minimal scene) with the integrator
/// it names, and renders.
#[test]
fn the_bidirectional_docs_examples_parse_and_render() {
    let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/bidirectional.md")).unwrap();
    let blocks: Vec<&str> = md
        .split("```toml\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .collect();
    assert_eq!(blocks.len(), 3);
    for b in blocks {
        let src = format!(
            "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n{b}\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"m\"\n[[shapes]]\ntype = \"rectangle\"\nmaterial = \"m\"\nto_world = [{{ scale = 4.0 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}, {{ translate = [0.0, -1.0, 0.0] }}]\n[[lights]]\ntype = \"point\"\nposition = [0.0, 2.0, 2.0]\nintensity = 5.0\n"
        );
        let mut s = scene(&src);
        s.set_resolution(8, 8);
        let name = s.integrator.name();
        assert!(b.contains(&format!("type = \"{name}\"")), "{b}");
        if let IntegratorConfig::Mlt(m) = &mut s.integrator {
            assert_eq!((m.bootstrap_samples, m.chains, s.film.spp), (100_000, 1000, 256));
            m.bootstrap_samples = 100;
            m.chains = 10;
        }
        let f = render_scene(&s, 2, 0, 1);
        assert!(f.mean().max_component() > 0.0, "{name}: black");
    }
}

#[test]
fn spectral_bdpt_equals_spectral_path() {
    // The light subpath carries the camera sample's wavelengths.
    let mut s = diffuse_cornell(12);
    s.film.spectral = true;
    let reference = estimate(&with(&s, path(5)), 256, 8, 400);
    let b = estimate(&with(&s, bdpt(5, None)), 64, 8, 500);
    assert_agree(&b, &reference, 0.01, "spectral bdpt against spectral path");
}

#[test]
fn bdpt_equals_path_on_a_smooth_shaded_mesh() {
    // Interpolated normals make importance transport non-symmetric: light subpaths are
    // corrected by |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|) (Veach 1997 §5.3), or light tracing
    // would disagree with the path tracer on the mesh.
    let blob = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/assets/blob.ply");
    let mesh = format!(
        "[[shapes]]\ntype = \"mesh\"\nfile = \"{blob}\"\nsmooth = true\nmaterial = \"red\"\nto_world = [{{ scale = 0.6 }}, {{ translate = [-0.6, 0.6, 0.3] }}]\n[[shapes]]\ntype = \"rectangle\"\nmaterial = \"grey\"\nemission = 6.0\nto_world = [{{ scale = 0.4 }}, {{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 2.0, 0.5] }}]"
    );
    let s = lit_by(&mesh, PINHOLE);
    let reference = estimate(&with(&s, path(5)), 256, 8, 600);
    let b = estimate(&with(&s, bdpt(5, None)), 64, 8, 700);
    assert_agree(&b, &reference, 0.01, "smooth-shaded mesh");
}
