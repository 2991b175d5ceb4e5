//! Measures photon mapping: photons traced per second, kd-tree build time, and the error that
//! `path`, `photon` and `sppm` reach in a given time on the glass-sphere caustic under a small
//! sphere light (scenes/caustic-sphere-area.toml, at 64 × 48, over the pixels that see the
//! floor) against a long path-traced reference. The figures in the README come from
//!   cargo run --release --example photon_bench
//! (add `-- quick` for a shorter reference). Prints one line per measurement.

use lancer::film::Film;
use lancer::integrator::photon::{trace_photons, KdTree, Photon};
use lancer::integrator::{IntegratorConfig, PhotonMapper, Sppm};
use lancer::render::{render, RenderOptions};
use lancer::scene::{load_file, Scene};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

fn scene(name: &str) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Renders and returns the film and the wall-clock seconds (photon pass included).
fn timed(s: &Scene, spp: u32, seed: u64) -> (Film, f64) {
    let start = Instant::now();
    let out = render(s, &RenderOptions::new(spp, 0, seed), &AtomicBool::new(false), &|_| {}).unwrap();
    (out.film, start.elapsed().as_secs_f64())
}

/// The pixels that see only the floor: no ray through a pixel's corners or centre hits
/// anything but primitive 0 (the plane). The glass sphere's pixels are left out: the sphere
/// light's pin-point reflections in it (radiance ~400), found by the same camera rays in
/// every method, would dominate the error and hide the caustic's.
fn floor_mask(s: &Scene) -> Vec<bool> {
    let (w, h) = (s.film.width, s.film.height);
    let mut mask = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let ok = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)]
                .iter()
                .all(|&(dx, dy)| {
                    let film = lancer::math::Vec2::new((x as f32 + dx) / w as f32, (y as f32 + dy) / h as f32);
                    let ray = s.camera.generate_ray(film, lancer::math::Vec2::splat(0.5));
                    s.intersect(&ray, f32::INFINITY).is_some_and(|hit| hit.prim == 0)
                });
            mask.push(ok);
        }
    }
    mask
}

/// RMS difference over the floor's pixels, relative to the reference's mean there (all three
/// channels).
fn rel_rmse(f: &Film, r: &Film, mask: &[bool]) -> f64 {
    let (a, b) = (f.pixels(), r.pixels());
    let n = mask.iter().filter(|m| **m).count() as f64;
    let mean: f64 = b
        .iter()
        .zip(mask)
        .filter(|p| *p.1)
        .map(|(p, _)| p.average() as f64)
        .sum::<f64>()
        / n;
    let s2: f64 = a
        .iter()
        .zip(&b)
        .zip(mask)
        .filter(|p| *p.1)
        .map(|((x, y), _)| {
            let d = x.0 - y.0;
            (d.dot(d) / 3.0) as f64
        })
        .sum();
    (s2 / n).sqrt() / mean
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let threads = rayon::current_num_threads();
    println!("threads: {threads}");

    // Photons traced per second and kd-tree build time.
    for name in ["caustic-sphere.toml", "caustic-cornell.toml"] {
        let s = scene(name);
        let n = 2_000_000;
        let t = in_pool(threads, || trace_photons(&s, 0, n, 1, 8, &|_: &Photon| true));
        println!(
            "{name}: {n} photon paths traced in {:.3} s = {:.2} M paths/s, {:.2} M rays/s, {} photons stored",
            t.seconds,
            n as f64 / t.seconds / 1e6,
            t.rays as f64 / t.seconds / 1e6,
            t.photons.len()
        );
        let photons: Vec<Photon> = t.photons.into_iter().take(1_000_000).collect();
        for th in [1, threads] {
            let p = photons.clone();
            let start = Instant::now();
            let tree = in_pool(th, || KdTree::build(p));
            println!(
                "{name}: kd-tree of {} photons built in {:.3} s on {th} thread(s), {:.1} MB",
                tree.len(),
                start.elapsed().as_secs_f64(),
                tree.memory_bytes() as f64 / 1e6
            );
        }
    }

    // Error against time on the sphere-light caustic.
    let mut base = scene("caustic-sphere-area.toml");
    base.set_resolution(64, 48);
    let with = |cfg: IntegratorConfig| {
        let mut s = base.clone();
        s.integrator = cfg;
        s
    };
    let path = with(IntegratorConfig::Path(lancer::integrator::PathTracer {
        max_depth: None,
        rr_depth: 5,
    }));
    let ref_spp = if quick { 8192 } else { 65536 };
    let (reference, secs) = timed(&path, ref_spp, 12345);
    let mask = floor_mask(&base);
    println!(
        "reference: path, {ref_spp} spp, {secs:.1} s; error over the {} floor pixels of {}",
        mask.iter().filter(|m| **m).count(),
        mask.len()
    );
    for spp in [64, 256, 1024, 4096, 16384] {
        let (f, t) = timed(&path, spp, 1);
        println!(
            "path spp={spp}: {t:.2} s, relative RMSE {:.4}",
            rel_rmse(&f, &reference, &mask)
        );
    }
    for (caustic, spp) in [(100_000u64, 4), (400_000, 16), (1_600_000, 64), (6_400_000, 256)] {
        let s = with(IntegratorConfig::Photon(PhotonMapper {
            photons: 100_000,
            caustic_photons: caustic,
            k: 64,
            gather_k: 16,
            max_radius: 0.05,
            filter: lancer::integrator::KernelFilter::Cone,
            final_gather: 8,
            max_depth: 8,
        }));
        let (f, t) = timed(&s, spp, 1);
        println!(
            "photon caustic_photons={caustic} spp={spp}: {t:.2} s, relative RMSE {:.4}",
            rel_rmse(&f, &reference, &mask)
        );
    }
    for passes in [4, 16, 64, 256, 1024] {
        let s = with(IntegratorConfig::Sppm(Sppm {
            photons: 50_000,
            alpha: 0.7,
            initial_radius: 0.05,
            max_depth: 8,
        }));
        let (f, t) = timed(&s, passes, 1);
        println!(
            "sppm passes={passes} (50k photons each): {t:.2} s, relative RMSE {:.4}",
            rel_rmse(&f, &reference, &mask)
        );
    }
}
