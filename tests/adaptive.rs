//! Adaptive sampling (`--adaptive-threshold`): deterministic whatever the thread count,
//! samples where the noise is, and a lower error per sample than uniform sampling on the
//! Cornell box, whose error sits mostly at the light's edges.

mod common;
use common::*;
use lancer::film::{Adaptive, Film};
use lancer::render::{render_progressive, RenderOptions, RenderOutput};
use lancer::scene::Scene;
use std::sync::atomic::AtomicBool;

fn render(scene: &Scene, spp: u32, threads: usize, seed: u64, adaptive: Option<Adaptive>) -> RenderOutput {
    let opts = RenderOptions {
        adaptive,
        ..RenderOptions::new(spp, threads, seed)
    };
    // The progress reported stays within [0, 1].
    let progress = |p: lancer::render::Progress| assert!((0.0..=1.0).contains(&p.done), "{}", p.done);
    render_progressive(scene, &opts, f64::INFINITY, &AtomicBool::new(false), &progress).unwrap()
}

fn cornell(size: u32) -> Scene {
    let mut s = lancer::scene::builtin::cornell().unwrap();
    s.set_resolution(size, size);
    s
}

/// Mean squared error against `reference`, over all pixels and channels.
fn mse(a: &Film, reference: &Film) -> f64 {
    let (mut sum, mut n) = (0.0, 0.0);
    for y in 0..a.height {
        for x in 0..a.width {
            let d = a.pixel(x, y).0 - reference.pixel(x, y).0;
            sum += d.length_squared() as f64;
            n += 3.0;
        }
    }
    sum / n
}

#[test]
fn adaptive_renders_do_not_depend_on_thread_count() {
    let s = cornell(32);
    let a = Some(Adaptive {
        threshold: 0.1,
        min_spp: 4,
    });
    let (one, two) = (render(&s, 64, 1, 3, a), render(&s, 64, 2, 3, a));
    assert_eq!(one.film, two.film);
    assert_eq!(one.samples, two.samples);
    // Some pixels stopped early and some went on: the test exercises both.
    let pixels = 32 * 32;
    assert!(one.samples > 4 * pixels && one.samples < 64 * pixels, "{}", one.samples);
    // Without adaptive sampling every pixel gets every sample.
    assert_eq!(render(&s, 8, 2, 3, None).samples, 8 * pixels);
}

#[test]
fn a_minimum_of_one_sample_still_tests_at_two() {
    // One sample is its own even half (no disagreement to measure): the first test waits for
    // the second sample, so the render does not stop every pixel at 1 spp.
    let s = cornell(16);
    let a = |min_spp| {
        Some(Adaptive {
            threshold: 0.1,
            min_spp,
        })
    };
    let (one, two) = (render(&s, 64, 2, 5, a(1)), render(&s, 64, 2, 5, a(2)));
    assert!(one.samples > 2 * 16 * 16, "{}", one.samples);
    assert_eq!(one.film, two.film);
}

#[test]
fn samples_go_where_the_noise_is() {
    // A diffuse sphere lit by a small spherical light, on a black background: the background
    // has no noise and stops after the first pass; the lit sphere goes on.
    let s = scene(
        r#"
[camera]
type = "perspective"
origin = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
fov = 40
[film]
width = 24
height = 24
[integrator]
type = "path"
[materials.white]
type = "diffuse"
reflectance = 0.8
[materials.lamp]
type = "diffuse"
reflectance = 0.0
[[shapes]]
type = "sphere"
radius = 0.8
material = "white"
[[shapes]]
type = "sphere"
center = [2.5, 2.5, 2.5]
radius = 0.3
material = "lamp"
emission = 10.0
"#,
    );
    let out = render(
        &s,
        256,
        2,
        1,
        Some(Adaptive {
            threshold: 0.01,
            min_spp: 8,
        }),
    );
    let count = |x: u32, y: u32| out.film.weight_sum(x, y);
    for (x, y) in [(0, 0), (23, 0), (0, 23), (23, 23)] {
        assert_eq!(count(x, y), 8.0, "background pixel ({x}, {y})");
    }
    let centre: f32 = (10..14)
        .flat_map(|y| (10..14).map(move |x| (x, y)))
        .map(|(x, y)| count(x, y))
        .sum::<f32>()
        / 16.0;
    assert!(centre >= 32.0, "the sphere's centre got {centre} samples per pixel");
    assert!(out.samples < 256 * 24 * 24 / 2, "{}", out.samples);
}

#[test]
fn adaptive_sampling_lowers_the_error_per_sample() {
    // The Cornell box at 32 × 32: half its squared error sits in the few pixels at the
    // light's edges, where adaptive sampling puts its samples. Uniform sampling gets at least
    // as many samples: the adaptive mean rounded up to a power of two (where the Sobol
    // sampler's strata are whole: at 103 spp its MSE is that of 64). The MSE is taken against the
    // mean of two 1024-spp uniform references of other seeds, less their own noise (a quarter
    // of their mean squared difference).
    let s = cornell(32);
    let (r1, r2) = (render(&s, 1024, 2, 100, None).film, render(&s, 1024, 2, 101, None).film);
    let mut reference = r1.clone();
    reference.merge(&r2, 0, 0);
    let noise = mse(&r1, &r2) / 4.0;
    let adaptive = render(
        &s,
        256,
        2,
        1,
        Some(Adaptive {
            threshold: 0.15,
            min_spp: 8,
        }),
    );
    let spp = adaptive.samples.div_ceil(32 * 32).next_power_of_two() as u32;
    let uniform = render(&s, spp, 2, 1, None);
    let (u, a) = (
        mse(&uniform.film, &reference) - noise,
        mse(&adaptive.film, &reference) - noise,
    );
    // Measured: 103 spp on average, MSE 5.8e-4 against 1.3e-3 at 128 spp (0.44).
    assert!(a < 0.7 * u, "MSE at {spp} spp: adaptive {a:.3e}, uniform {u:.3e}");
    // And it converges to the same image: mean radiance within 1 % of the reference's.
    let (ma, mr) = (adaptive.film.mean().0, reference.mean().0);
    assert!(((ma - mr).abs() / mr).max_element() < 0.01, "{ma:?} vs {mr:?}");
}

#[test]
fn the_scene_file_sets_adaptive_sampling_and_rejects_bad_thresholds() {
    let base = |film: &str| {
        format!(
            "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[film]\nwidth = 8\nheight = 8\n{film}\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"m\"\n"
        )
    };
    let s = scene(&base("adaptive_threshold = 0.02\nmin_spp = 4"));
    assert_eq!(
        s.film.adaptive(),
        Some(Adaptive {
            threshold: 0.02,
            min_spp: 4
        })
    );
    let s = scene(&base("adaptive_threshold = 0.5"));
    assert_eq!(s.film.adaptive().map(|a| a.min_spp), Some(16));
    assert_eq!(scene(&base("")).film.adaptive(), None);
    // min_spp alone is kept for a threshold given on the command line.
    assert_eq!(scene(&base("min_spp = 2")).film.min_spp, 2);
    for (bad, expected) in [
        ("adaptive_threshold = 0.0", "positive"),
        ("adaptive_threshold = -1.0", "positive"),
        ("adaptive_threshold = \"x\"", "adaptive_threshold"),
        ("adaptive_threshold = 0.01\nmin_spp = 0", "min_spp"),
    ] {
        let err = lancer::scene::load_str(&base(bad), std::path::Path::new("t.toml"))
            .err()
            .unwrap_or_else(|| panic!("{bad} was accepted"))
            .to_string();
        assert!(err.contains(expected) && err.contains("t.toml"), "{bad}: {err}");
    }
}

#[test]
fn the_spp_layer_shows_where_the_samples_went() {
    let dir = std::env::temp_dir().join(format!("lancer-spp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |extra: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
            .current_dir(&dir)
            .args([
                "-o",
                "spp.exr",
                "--aov",
                "spp,depth",
                "--width",
                "24",
                "--height",
                "24",
                "-q",
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let image = exr::prelude::read_first_flat_layer_from_file(dir.join("spp.exr")).unwrap();
        let channels = &image.layer_data.channel_data.list;
        let values = |name: &str| -> Vec<f32> {
            let c = channels
                .iter()
                .find(|c| c.name.to_string() == name)
                .unwrap_or_else(|| panic!("no {name}"));
            c.sample_data.values_as_f32().collect()
        };
        (values("spp.Y"), values("depth.Z"))
    };
    // Uniform: every pixel got --spp; the depth layer beside it is still the depth.
    let (spp, depth) = run(&["--spp", "8"]);
    assert!(spp.iter().all(|&n| n == 8.0), "{spp:?}");
    assert!(depth.iter().all(|d| d.is_finite() && *d > 0.0));
    // Adaptive: between the minimum and the most, and not the same everywhere.
    let (spp, _) = run(&["--spp", "64", "--adaptive-threshold", "0.1", "--min-spp", "4"]);
    assert!(spp.iter().all(|&n| (4.0..=64.0).contains(&n)), "{spp:?}");
    assert!(spp.iter().any(|&n| n < 64.0) && spp.iter().any(|&n| n > 4.0), "{spp:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sppm_refuses_adaptive_sampling() {
    // SPPM's passes each trace a new photon map, so there is no per-pixel estimate to stop on:
    // the command line says so instead of ignoring the flag.
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/caustic-sphere-area.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lancer"))
        .args(["render", scene, "--adaptive-threshold", "0.01", "--spp", "1", "-q"])
        .args(["--width", "8", "--height", "8", "-o"])
        .arg(std::env::temp_dir().join("lancer-sppm-adaptive.png"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("sppm"), "{err}");
}
