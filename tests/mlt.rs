//! Metropolis light transport against the path tracer, and its determinism.

mod common;
use common::*;
use lancer::integrator::{IntegratorConfig, Mlt, PathTracer};
use lancer::render::{render, render_progressive, RenderOptions, RenderOutput};
use lancer::scene::Scene;
use std::sync::atomic::AtomicBool;

fn diffuse_cornell(size: u32) -> Scene {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell-box.toml");
    let mut s = lancer::scene::load_file(file.as_ref()).unwrap_or_else(|e| panic!("{e}"));
    s.set_resolution(size, size);
    s
}

fn mlt(max_depth: u32, bootstrap_samples: u32, chains: u32) -> IntegratorConfig {
    IntegratorConfig::Mlt(Mlt {
        max_depth,
        bootstrap_samples,
        chains,
        large_step_probability: 0.3,
        sigma: 0.01,
    })
}

fn with(s: &Scene, i: IntegratorConfig) -> Scene {
    let mut s = s.clone();
    s.integrator = i;
    s
}

fn run(s: &Scene, spp: u32, threads: usize, seed: u64) -> RenderOutput {
    render(
        s,
        &RenderOptions::new(spp, threads, seed),
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap()
}

fn stat(out: &RenderOutput, name: &str) -> f64 {
    out.report
        .iter()
        .find(|(k, _)| *k == name)
        .map(|r| r.1)
        .unwrap_or_else(|| panic!("no {name}"))
}

#[test]
fn mlt_mean_equals_path_on_the_cornell_box() {
    let s = diffuse_cornell(12);
    let p = with(
        &s,
        IntegratorConfig::Path(PathTracer {
            max_depth: Some(8),
            rr_depth: 1000,
        }),
    );
    let films: Vec<_> = (0..8).map(|k| render_scene(&p, 512, 0, k)).collect();
    let out = run(&with(&s, mlt(8, 100_000, 1000)), 4096, 0, 1);
    let m = out.film.mean().to_array();
    // The image's luminance is the bootstrap's normalisation b (a stratified estimate from
    // 900k paths, within about 0.5 %); each channel's share of it comes from where the chains
    // spent their time, within about 1 % (one standard deviation over seeds) at 4096
    // mutations per pixel.
    let luminance = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let mut path_mean = [0.0; 3];
    for (c, p) in path_mean.iter_mut().enumerate() {
        let (pm, pse) = mean_and_se(&films.iter().map(|f| f.mean().to_array()[c] as f64).collect::<Vec<_>>());
        assert!(pse < 0.002 * pm, "channel {c}: path {pm} ± {pse}");
        assert!(
            (m[c] as f64 - pm).abs() < 0.03 * pm,
            "channel {c}: mlt {} against path {pm} ± {pse}",
            m[c]
        );
        *p = pm;
    }
    let (lm, lp) = (luminance(m.map(|v| v as f64)), luminance(path_mean));
    assert!((lm - lp).abs() < 0.01 * lp, "luminance: mlt {lm} against path {lp}");
    let acceptance = stat(&out, "acceptance rate");
    assert!((0.2..0.9).contains(&acceptance), "acceptance {acceptance}");
    assert_eq!(stat(&out, "mutations"), 4096.0 * 144.0);
}

#[test]
fn mlt_images_do_not_depend_on_threads_or_passes() {
    let s = with(&diffuse_cornell(12), mlt(5, 2000, 64));
    let a = run(&s, 8, 1, 3);
    let b = run(&s, 8, 2, 3);
    assert_eq!(a.film.pixels(), b.film.pixels());
    // In passes of 1, 2, 4 and 1 mutations per pixel: the same chains, summed in another order.
    let c = render_progressive(
        &s,
        &RenderOptions::new(8, 2, 3),
        f64::INFINITY,
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap();
    assert_eq!(c.spp, 8);
    for (p, q) in a.film.pixels().iter().zip(c.film.pixels()) {
        assert!(
            (p.0 - q.0).abs().max_element() <= 1e-4 * p.max_component().max(1.0),
            "{p:?} {q:?}"
        );
    }
    // Another seed gives another image.
    assert_ne!(run(&s, 8, 2, 4).film.pixels(), a.film.pixels());
}

#[test]
fn a_stopped_mlt_render_is_normalised_by_the_mutations_done() {
    // A render stopped by its time limit keeps the mutations done so far, divided by their
    // number: its mean is that of a full render (the normalisation b), only noisier.
    let s = with(&diffuse_cornell(12), mlt(5, 2000, 64));
    let full = run(&s, 64, 2, 9);
    let stopped = render_progressive(
        &s,
        &RenderOptions::new(1 << 20, 2, 9),
        0.3,
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap();
    assert!(stopped.spp >= 1 && stopped.spp < 1 << 20);
    let (a, b) = (full.film.mean().luminance(), stopped.film.mean().luminance());
    assert!((a - b).abs() < 0.01 * a, "{a} {b}");
}
