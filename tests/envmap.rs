//! Equal-area environment maps (`mapping = "equal_area"`, pbrt-v4's square maps) in whole
//! renders: a constant map is the same white furnace as a `constant` environment, the sky of
//! docs/lights.md lights a sphere from above with its sky and from below with its ground,
//! bidirectional path tracing (which emits from the map) agrees with the path tracer, and a map
//! that is not square is an error at its `file`.

mod common;

use common::{mean_and_se, render_scene};
use lancer::scene::{load_file, load_str, Scene};
use lancer::spectrum::Spectrum;
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The example scene of docs/lights.md, verbatim (the test checks that it is there).
/// `scenes/assets/sky-equal-area.png` is 8 × 8: a sky-blue inner diamond (the upper
/// hemisphere), a white 2 × 2 sun at its centre (the zenith) and brown ground outside.
const DOCS_SCENE: &str = r#"[camera]
type = "perspective"
origin = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 35.0

[film]
width = 16
height = 16

[materials.white]
type = "diffuse"
reflectance = 0.8

[[shapes]]
type = "sphere"
material = "white"

[[lights]]
type = "envmap"
file = "assets/sky-equal-area.png"   # 8 × 8, from scenes/assets/sky-equal-area.py
mapping = "equal_area"               # pbrt-v4's square maps: the centre is straight up
"#;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lancer-envmap-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes a `w` × `h` EXR of one colour.
fn write_exr(path: &Path, w: u32, h: u32, c: [f32; 3]) {
    let mut film = lancer::film::Film::new(w, h);
    for y in 0..h {
        for x in 0..w {
            film.add_sample(x, y, Spectrum::from_array(c), 1.0);
        }
    }
    lancer::film::write_exr(&film, path).unwrap();
}

/// The mean over the image and its standard error, from renders with independent seeds.
fn estimate(s: &Scene, spp: u32, seeds: u64) -> (f64, f64) {
    let means: Vec<f64> = (0..seeds)
        .map(|seed| render_scene(s, spp, 0, seed).mean().0.x as f64)
        .collect();
    mean_and_se(&means)
}

#[test]
fn constant_equal_area_map_is_a_white_furnace_like_constant() {
    let dir = temp_dir("furnace");
    write_exr(&dir.join("white.exr"), 8, 8, [1.0; 3]);
    let scene = |light: &str| {
        format!(
            "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 30\n\
             [film]\nwidth = 10\nheight = 10\n[integrator]\ntype = \"path\"\n[materials.w]\ntype = \"diffuse\"\n\
             reflectance = 1.0\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"w\"\n[[lights]]\n{light}\n"
        )
    };
    let map = scene("type = \"envmap\"\nfile = \"white.exr\"\nmapping = \"equal_area\"\nscale = 2.0");
    std::fs::write(dir.join("map.toml"), map).unwrap();
    let map = load_file(&dir.join("map.toml")).unwrap_or_else(|e| panic!("{e}"));
    let constant = load_str(&scene("type = \"constant\"\nradiance = 2.0"), &dir.join("c.toml")).unwrap();
    let (m, se) = estimate(&map, 16, 6);
    let (c, se_c) = estimate(&constant, 16, 6);
    assert!((m - 2.0).abs() < 4.0 * se + 1e-2, "equal-area: {m} ± {se}, expected 2");
    assert!(
        (c - 2.0).abs() < 4.0 * se_c + 1e-2,
        "constant: {c} ± {se_c}, expected 2"
    );
    assert!(
        (m - c).abs() < 4.0 * (se * se + se_c * se_c).sqrt() + 1e-2,
        "{m} ± {se} vs {c} ± {se_c}"
    );
    // Both have the same power (what light selection and `lancer info` use).
    let power = |s: &Scene| s.lights[0].power(&s.shapes, 1.0).0.x;
    assert!((power(&map) - power(&constant)).abs() < 1e-4 * power(&constant));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn docs_sky_lights_the_sphere_from_above() {
    let md = std::fs::read_to_string(Path::new(ROOT).join("docs/lights.md")).unwrap();
    assert!(
        md.contains(DOCS_SCENE),
        "docs/lights.md no longer shows this test's scene"
    );
    let s = load_str(DOCS_SCENE, &Path::new(ROOT).join("scenes/docs-example.toml")).unwrap_or_else(|e| panic!("{e}"));
    let f = render_scene(&s, 64, 0, 1);
    // Rows 3–4 are near the sphere's top, 11–12 near its bottom (columns 6–9).
    let band = |rows: [u32; 2]| {
        let mut sum = Spectrum::ZERO;
        for y in rows {
            for x in 6..10 {
                sum += f.pixel(x, y);
            }
        }
        sum.to_array()
    };
    let (top, bottom) = (band([3, 4]), band([11, 12]));
    // The top sees the sun and the blue sky; the bottom sees the brown ground as well, and is
    // redder (upside down, the top would be the redder and the darker).
    let sum = |c: [f32; 3]| c.iter().sum::<f32>();
    assert!(top[2] > 1.5 * top[0], "top {top:?}");
    assert!(
        top[2] / top[0] > 1.5 * bottom[2] / bottom[0],
        "top {top:?}, bottom {bottom:?}"
    );
    assert!(sum(top) > 1.3 * sum(bottom), "top {top:?}, bottom {bottom:?}");
}

#[test]
fn bdpt_and_path_agree_under_an_equal_area_sky() {
    use lancer::integrator::{Bdpt, IntegratorConfig, PathTracer};
    let dir = temp_dir("bdpt");
    // A 16 × 16 sky: brighter towards one corner of the square, and one bright texel.
    let mut film = lancer::film::Film::new(16, 16);
    for y in 0..16 {
        for x in 0..16 {
            let v = if (x, y) == (9, 6) {
                40.0
            } else {
                0.2 + 0.1 * (x + y) as f32
            };
            film.add_sample(x, y, Spectrum::from_array([v, 0.8 * v, 0.6]), 1.0);
        }
    }
    lancer::film::write_exr(&film, &dir.join("sky.exr")).unwrap();
    let src = "[camera]\ntype = \"perspective\"\norigin = [0.0, 2.0, 4.0]\ntarget = [0.0, 0.3, 0.0]\nfov = 45\n\
               [film]\nwidth = 12\nheight = 9\n[materials.grey]\ntype = \"diffuse\"\nreflectance = 0.6\n\
               [[shapes]]\ntype = \"rectangle\"\nmaterial = \"grey\"\n\
               to_world = [{ scale = 3.0 }, { rotate = { axis = [1.0, 0.0, 0.0], angle = -90.0 } }]\n\
               [[shapes]]\ntype = \"sphere\"\ncenter = [0.3, 0.5, 0.0]\nradius = 0.5\nmaterial = \"grey\"\n\
               [[lights]]\ntype = \"envmap\"\nfile = \"sky.exr\"\nmapping = \"equal_area\"\n";
    std::fs::write(dir.join("s.toml"), src).unwrap();
    let mut s = load_file(&dir.join("s.toml")).unwrap_or_else(|e| panic!("{e}"));
    s.integrator = IntegratorConfig::Path(PathTracer {
        max_depth: Some(4),
        rr_depth: 1000,
    });
    let (p, se_p) = estimate(&s, 64, 8);
    s.integrator = IntegratorConfig::Bdpt(Bdpt {
        max_depth: 4,
        strategy: None,
    });
    let (b, se_b) = estimate(&s, 16, 8);
    let se = (se_p * se_p + se_b * se_b).sqrt();
    assert!(
        (p - b).abs() < 4.0 * se + 0.01 * p,
        "path {p} ± {se_p}, bdpt {b} ± {se_b}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn equal_area_maps_must_be_square() {
    let dir = temp_dir("square");
    write_exr(&dir.join("wide.exr"), 8, 4, [1.0; 3]);
    let src = "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
               [[lights]]\ntype = \"envmap\"\nfile = \"wide.exr\"\nmapping = \"equal_area\"\n";
    let e = load_str(src, &dir.join("s.toml")).map(|_| ()).unwrap_err().to_string();
    assert!(
        e.contains("must be square") && e.contains("8 × 4") && e.contains("s.toml:7"),
        "{e}"
    );
    // The lat-long default takes it; a misspelt mapping is an error naming the choices.
    load_str(&src.replace("mapping = \"equal_area\"\n", ""), &dir.join("s.toml")).unwrap();
    let e = load_str(&src.replace("equal_area", "octahedral"), &dir.join("s.toml"))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("latlong") && e.contains("equal_area"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
