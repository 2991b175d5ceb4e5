//! Helpers shared by the whole-render tests.
#![allow(dead_code)]

use lancer::film::Film;
use lancer::render::{render, RenderOptions};
use lancer::scene::{load_str, Scene};
use std::sync::atomic::AtomicBool;

/// Loads a scene from TOML text (panics with the error message: the tests' scenes are valid).
pub fn scene(src: &str) -> Scene {
    load_str(src, "test.toml".as_ref()).unwrap_or_else(|e| panic!("{e}"))
}

/// Renders `scene` with `spp` samples on `threads` threads with `seed`.
pub fn render_scene(scene: &Scene, spp: u32, threads: usize, seed: u64) -> Film {
    render(
        scene,
        &RenderOptions::new(spp, threads, seed),
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap()
    .film
}

/// Mean and standard error of the mean of `xs`.
pub fn mean_and_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let m = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}
