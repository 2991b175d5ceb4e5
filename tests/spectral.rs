//! Spectral rendering against RGB rendering and closed forms: grey scenes give the same image
//! in both modes, spectral emission and measured metals agree with their RGB colours,
//! dispersion separates colours, renders are deterministic, and bad spectral values give
//! located errors.

mod common;
use common::*;
use lancer::film::Film;
use lancer::scene::load_str;

/// A grey diffuse sphere (ρ = 0.5) under a white constant environment, path traced: the
/// sphere's radiance is a furnace-like answer, the same at every wavelength.
fn furnace(spectral: bool, extra: &str) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 40.0
[film]
width = 24
height = 24
spp = 64
spectral = {spectral}
[integrator]
type = "path"
max_depth = 16
[materials.grey]
type = "diffuse"
reflectance = 0.5
[[shapes]]
type = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.0
material = "grey"
[[lights]]
type = "constant"
radiance = [1.0, 1.0, 1.0]
{extra}
"#
    )
}

fn channel_means(f: &Film) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for y in 0..f.height {
        for x in 0..f.width {
            let p = f.pixel(x, y).to_array();
            for c in 0..3 {
                m[c] += p[c] as f64;
            }
        }
    }
    m.map(|v| v / (f.width * f.height) as f64)
}

#[test]
fn a_grey_furnace_is_the_same_in_spectral_and_rgb_modes() {
    let rgb = channel_means(&render_scene(&scene(&furnace(false, "")), 64, 0, 1));
    let spec = channel_means(&render_scene(&scene(&furnace(true, "")), 64, 0, 1));
    eprintln!("rgb {rgb:?} spectral {spec:?}");
    for c in 0..3 {
        assert!(
            (spec[c] - rgb[c]).abs() < 0.005 * rgb[c],
            "channel {c}: spectral {} vs rgb {}",
            spec[c],
            rgb[c]
        );
    }
    // The white environment seen directly (the camera turned away from the sphere) is
    // (1, 1, 1) in both modes, on average over the image (each pixel has colour noise).
    let away = furnace(true, "").replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 0.0, 8.0]");
    let env = channel_means(&render_scene(&scene(&away), 64, 0, 1));
    eprintln!("environment {env:?}");
    for c in env {
        assert!((c - 1.0).abs() < 3e-3, "{env:?}");
    }
}

#[test]
fn spectral_renders_do_not_depend_on_thread_count() {
    let s = scene(&furnace(true, ""));
    assert_eq!(render_scene(&s, 8, 1, 5), render_scene(&s, 8, 2, 5));
}

/// A white diffuse square lit by an emitter above it, seen from above.
fn lit_square(emission: &str, material: &str, spectral: bool) -> String {
    format!(
        r#"
[camera]
type = "perspective"
origin = [0.0, 3.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 30.0
[film]
width = 16
height = 16
spp = 64
spectral = {spectral}
[integrator]
type = "path"
max_depth = 2
{material}
[[shapes]]
type = "rectangle"
material = "floor"
to_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = -90.0 }} }}]
[[shapes]]
type = "rectangle"
emission = {emission}
to_world = [{{ rotate = {{ axis = [1.0, 0.0, 0.0], angle = 90.0 }} }}, {{ translate = [0.0, 1.0, 0.0] }}, {{ scale = 0.5 }}]
"#
    )
}

const WHITE_FLOOR: &str = "[materials.floor]\ntype = \"diffuse\"\nreflectance = 0.8\n";

#[test]
fn a_blackbody_emitter_has_the_same_colour_in_both_modes() {
    let e = "{ type = \"blackbody\", temperature = 3200.0, scale = 4.0 }";
    let rgb = channel_means(&render_scene(&scene(&lit_square(e, WHITE_FLOOR, false)), 64, 0, 1));
    let spec = channel_means(&render_scene(&scene(&lit_square(e, WHITE_FLOOR, true)), 64, 0, 1));
    eprintln!("rgb {rgb:?} spectral {spec:?}");
    // 3200 K is orange: red > green > blue.
    assert!(rgb[0] > rgb[1] && rgb[1] > rgb[2], "{rgb:?}");
    for c in 0..3 {
        assert!(
            (spec[c] - rgb[c]).abs() < 0.03 * rgb[0],
            "channel {c}: {spec:?} vs {rgb:?}"
        );
    }
}

#[test]
fn measured_gold_looks_like_rgb_gold() {
    let gold = "[materials.floor]\ntype = \"conductor\"\npreset = \"Au\"\nalpha = 0.3\n";
    let e = "[1.0, 1.0, 1.0]";
    let rgb = channel_means(&render_scene(&scene(&lit_square(e, gold, false)), 64, 0, 1));
    let spec = channel_means(&render_scene(&scene(&lit_square(e, gold, true)), 64, 0, 1));
    eprintln!("rgb {rgb:?} spectral {spec:?}");
    assert!(spec[0] > spec[1] && spec[1] > spec[2], "{spec:?}");
    for c in 0..3 {
        assert!(
            (spec[c] - rgb[c]).abs() < 0.15 * rgb[0],
            "channel {c}: {spec:?} vs {rgb:?}"
        );
    }
}

/// A conductor whose `eta` and `k` are tables copied from a preset's measured spectra.
fn tabulated_copy(name: &str, alpha: f32) -> String {
    let rows = lancer::spectrum::metals::metal(name).unwrap().rows();
    let col = |f: fn(&(f32, f32, f32)) -> f32| {
        let v: Vec<String> = rows.iter().map(|r| format!("{:?}", f(r))).collect();
        format!("[{}]", v.join(", "))
    };
    let w = col(|r| r.0);
    format!(
        "[materials.floor]\ntype = \"conductor\"\nalpha = {alpha}\neta = {{ wavelengths = {w}, values = {} }}\nk = {{ wavelengths = {w}, values = {} }}\n",
        col(|r| r.1),
        col(|r| r.2)
    )
}

#[test]
fn a_tabulated_copy_of_a_preset_renders_as_the_preset() {
    // Spectral renders evaluate the table as the preset's measured spectrum: the same image,
    // bit for bit. RGB renders use the table's sRGB colour under D65, where the presets use
    // Mitsuba's RGB values (from other measurements): close, not equal.
    let e = "[1.0, 1.0, 1.0]";
    for name in ["Au", "Cu"] {
        let preset = format!("[materials.floor]\ntype = \"conductor\"\npreset = \"{name}\"\nalpha = 0.3\n");
        let copy = tabulated_copy(name, 0.3);
        let a = render_scene(&scene(&lit_square(e, &preset, true)), 16, 0, 1);
        let b = render_scene(&scene(&lit_square(e, &copy, true)), 16, 0, 1);
        assert!(a.pixels() == b.pixels(), "{name}: spectral renders differ");
        let rgb_preset = channel_means(&render_scene(&scene(&lit_square(e, &preset, false)), 16, 0, 1));
        let rgb_copy = channel_means(&render_scene(&scene(&lit_square(e, &copy, false)), 16, 0, 1));
        let spec = channel_means(&a);
        eprintln!("{name}: RGB preset {rgb_preset:?}, RGB table {rgb_copy:?}, spectral {spec:?}");
        for c in 0..3 {
            assert!(
                (rgb_copy[c] - rgb_preset[c]).abs() < 0.15 * rgb_preset[0],
                "{name} channel {c}: {rgb_copy:?} vs {rgb_preset:?}"
            );
        }
    }
}

#[test]
fn dispersive_glass_uses_its_550_nm_index_in_rgb_and_the_hero_index_in_spectral_mode() {
    use lancer::material::{Lobe, LobeMaterial};
    use lancer::math::Vec2;
    use lancer::spectrum::ior::named_glass;
    use lancer::spectrum::Wavelengths;
    let src = furnace(false, "[materials.glass]\ntype = \"dielectric\"\nior = \"BK7\"\n");
    let s = scene(&src);
    let i = s.material_names.iter().position(|n| n == "glass").unwrap();
    let bk7 = named_glass("BK7").unwrap();
    let m = &s.materials[i];
    assert!(matches!(m.a, LobeMaterial::Dielectric { .. }));
    let mut rgb = Wavelengths::Rgb;
    let Lobe::Dielectric(d) = m.bsdf(Vec2::ZERO, &mut rgb).a else {
        panic!("not a dielectric")
    };
    assert_eq!(d.eta, bk7.ior(550.0));
    let mut wl = Wavelengths::sample(0.2);
    let hero = wl.hero().unwrap();
    let Lobe::Dielectric(d) = m.bsdf(Vec2::ZERO, &mut wl).a else {
        panic!("not a dielectric")
    };
    assert_eq!(d.eta, bk7.ior(hero));
    let Wavelengths::Sampled(sw) = wl else { panic!() };
    assert!(sw.secondary_terminated());
}

/// A located error: the message names the file and a line.
fn error_of(src: &str) -> String {
    let e = load_str(src, "bad.toml".as_ref()).expect_err("the scene should be refused");
    format!("{e}")
}

#[test]
fn bad_spectral_values_give_located_errors() {
    let cases = [
        ("{ type = \"blackbody\", temperature = -5.0 }", "temperature"),
        ("{ type = \"blackbody\" }", "temperature"),
        ("{ type = \"D50\" }", "unknown spectrum type"),
        ("{ wavelengths = [500.0, 400.0], values = [1.0, 1.0] }", "increasing"),
        ("{ wavelengths = [400.0, 500.0], values = [1.0] }", "tabulated"),
        ("{ wavelengths = [400.0, 500.0], values = [1.0, -1.0] }", "tabulated"),
        ("{ type = \"blackbody\", temperature = 3000.0, colour = 1.0 }", "colour"),
    ];
    for (e, expect) in cases {
        let msg = error_of(&lit_square(e, WHITE_FLOOR, true));
        eprintln!("{msg}");
        assert!(msg.contains("bad.toml:"), "{msg}");
        assert!(msg.contains(expect), "{e}: {msg}");
    }
    // Lights take spectra too: a point light's intensity.
    let point = |i: &str| {
        furnace(
            true,
            &format!("[[lights]]\ntype = \"point\"\nposition = [0.0, 3.0, 0.0]\nintensity = {i}\n"),
        )
    };
    let msg = error_of(&point("{ type = \"blackbody\", temperature = 0.0 }"));
    assert!(msg.contains("bad.toml:") && msg.contains("temperature"), "{msg}");
    let s = scene(&point("{ type = \"A\", scale = 2.0 }"));
    let lancer::light::Light::Point(p) = &s.lights[1] else {
        panic!("{:?}", s.lights)
    };
    // Illuminant A at luminance 2 is warm: red > green > blue, and its luminance is 2.
    let c = p.intensity.to_array();
    assert!(
        c[0] > c[1] && c[1] > c[2] && (p.intensity.luminance() - 2.0).abs() < 0.01,
        "{c:?}"
    );
    for (ior, expect) in [
        ("\"BK8\"", "unknown glass `BK8`"),
        ("-1.5", "positive"),
        ("{ cauchy = [1.5] }", "2"),
        (
            "{ sellmeier = { B = [1.0, 0.0, 0.0], C = [0.2, 0.0, 0.0] } }",
            "pole at 447",
        ),
        // A weak pole whose negative n² lies between whole nanometres' samples.
        (
            "{ sellmeier = { B = [1.0, 0.01, 0.0], C = [0.01, 0.2, 0.0] } }",
            "pole at 447",
        ),
        ("{ cauchy = [-2.0, 0.01] }", "index"),
        (
            "{ cauchy = [1.5, 0.004], sellmeier = { B = [1.0, 0.0, 0.0], C = [0.0, 0.0, 0.0] } }",
            "either",
        ),
    ] {
        let floor = format!("[materials.floor]\ntype = \"dielectric\"\nior = {ior}\n");
        let msg = error_of(&lit_square("1.0", &floor, true));
        eprintln!("{msg}");
        assert!(msg.contains("bad.toml:"), "{msg}");
        assert!(msg.contains(expect), "{ior}: {msg}");
    }
}

/// Every `toml` block of docs/spectral.md parses; the complete scene loads and renders a soap
/// film whose head-on colour is not grey (interference), with every value in [0, 1].
#[test]
fn the_spectral_docs_examples_parse_and_the_soap_film_renders() {
    let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/spectral.md")).unwrap();
    let blocks: Vec<&str> = md
        .split("```toml\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap())
        .collect();
    assert!(blocks.len() >= 4);
    let mut complete = 0;
    for b in &blocks {
        if b.contains("[camera]") {
            complete += 1;
            let s = scene(b);
            assert!(s.film.spectral);
            // Head-on, the film shows the Airy reflectance integrated against the CIE curves
            // (under the white sky; the black backing sends nothing through): the centre 4 × 4
            // pixels (within 1° of normal incidence) at 256 spp, in both modes.
            use lancer::material::thin_film::{integrate_rgb_cie, sheet_reflectance};
            let expect = integrate_rgb_cie(|l| sheet_reflectance(1.0, l, 1.33, Some(400.0)));
            for spectral in [true, false] {
                let mut s2 = s.clone();
                s2.film.spectral = spectral;
                let f = render_scene(&s2, 256, 0, 1);
                let mut m = [0.0f32; 3];
                for y in 30..34 {
                    for x in 30..34 {
                        let p = f.pixel(x, y).to_array();
                        for k in 0..3 {
                            m[k] += p[k] / 16.0;
                        }
                    }
                }
                eprintln!("spectral {spectral}: {m:?}, Airy x CIE {expect:?}");
                let (lo, hi) = (
                    m.iter().cloned().fold(1.0, f32::min),
                    m.iter().cloned().fold(0.0, f32::max),
                );
                assert!(hi - lo > 0.02, "a 400 nm soap film is coloured: {m:?}");
                for k in 0..3 {
                    assert!(
                        (m[k] - expect[k]).abs() < 0.01,
                        "spectral {spectral}: {m:?} vs {expect:?}"
                    );
                }
            }
        } else {
            // Fragments: put them in a minimal scene (materials, or shapes with a material).
            let camera = "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n";
            let src = format!("{camera}[materials.floor]\ntype = \"diffuse\"\n{b}");
            let src = src.replace(
                "type = \"rectangle\"\nemission",
                "type = \"rectangle\"\nmaterial = \"floor\"\nemission",
            );
            load_str(&src, "scenes/doc.toml".as_ref()).unwrap_or_else(|e| panic!("{e}\n{src}"));
        }
    }
    assert_eq!(complete, 1);
}

/// pbrt-v4's point light of intensity π inside a diffuse unit sphere of ρ = 0.5 (L = 1 at every
/// bounce count summed), in spectral mode: every channel is 1 within the noise.
#[test]
fn the_point_light_in_a_sphere_is_exact_in_spectral_mode() {
    let src = r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 0.0]
target = [0.0, 0.0, -1.0]
fov = 60
[film]
width = 12
height = 12
spectral = true
[integrator]
type = "path"
[materials.m]
type = "diffuse"
reflectance = 0.5
[[shapes]]
type = "sphere"
radius = 1.0
material = "m"
[[lights]]
type = "point"
position = [0.0, 0.0, 0.0]
intensity = 3.14159265
"#;
    let s = scene(src);
    let runs: Vec<[f64; 3]> = (0..8)
        .map(|seed| channel_means(&render_scene(&s, 16, 0, seed)))
        .collect();
    for c in 0..3 {
        let (m, se) = mean_and_se(&runs.iter().map(|r| r[c]).collect::<Vec<_>>());
        eprintln!("channel {c}: {m} ± {se}");
        assert!((m - 1.0).abs() < 4.0 * se + 3e-3, "channel {c}: {m} ± {se}, expected 1");
    }
}

/// The built-in Cornell box with every colour made grey (walls, the Phong cube, the lights):
/// spectral and RGB renders have the same mean within 0.5 %, and the photon mappers (photon,
/// sppm) render spectrally on 1 and 2 threads alike.
#[test]
fn a_grey_cornell_box_has_the_same_mean_in_both_modes() {
    let grey = lancer::scene::builtin::CORNELL
        .replace("[0.725, 0.71, 0.68]", "0.7")
        .replace("[0.63, 0.065, 0.05]", "0.5")
        .replace("[0.14, 0.45, 0.091]", "0.3")
        .replace("[0.15, 0.3, 0.55]", "0.3")
        .replace("[17.0, 12.0, 4.0]", "12.0");
    assert!(!grey.contains("0.065"), "the built-in scene changed: update this test");
    let mut s = scene(&grey);
    s.set_resolution(32, 32);
    let mean = |spectral: bool| {
        let mut s = s.clone();
        s.film.spectral = spectral;
        let runs: Vec<f64> = (0..4)
            .map(|seed| channel_means(&render_scene(&s, 32, 0, seed)).iter().sum::<f64>() / 3.0)
            .collect();
        mean_and_se(&runs)
    };
    let ((rgb, se_rgb), (spec, se_spec)) = (mean(false), mean(true));
    eprintln!("grey Cornell box: rgb {rgb} ± {se_rgb}, spectral {spec} ± {se_spec}");
    let tol = (0.005 * rgb).max(4.0 * (se_rgb * se_rgb + se_spec * se_spec).sqrt());
    assert!(
        (spec - rgb).abs() < tol,
        "spectral {spec} vs rgb {rgb} (tolerance {tol})"
    );
    for integrator in [
        "type = \"photon\"\nphotons = 20000\ncaustic_photons = 20000",
        "type = \"sppm\"\nphotons = 5000",
    ] {
        let src = grey.replace("type = \"path\"", integrator);
        let mut s = scene(&src);
        s.set_resolution(16, 16);
        s.film.spectral = true;
        let (a, b) = (render_scene(&s, 4, 1, 3), render_scene(&s, 4, 2, 3));
        assert_eq!(a, b, "{integrator}: spectral renders differ between 1 and 2 threads");
        assert!(a.mean().max_component() > 0.01);
    }
}
