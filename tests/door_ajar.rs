//! The scene that defeats a path tracer: a room lit only through the gap of a door ajar
//! (`scenes/door-ajar.toml`). At equal time, `bdpt` and `mlt` must reach a clearly lower
//! error than `path` against a long reference render (`tests/data/door-ajar-reference.exr`,
//! BDPT, 14,939 spp at 40 × 30 in 80 s, made by `cargo run --release --example bidir_bench --
//! quick reference`).
//!
//! Measured on the 2-core development machine at 2 s a render (six runs): relative RMSE of
//! path 0.586–0.641 (2,400–2,900 spp), bdpt 0.124–0.148 (270–390 spp), mlt 0.171–0.222
//! (1,600–2,300 mutations per pixel). The error of a render falls as 1/√time, so a machine
//! twice as fast or slow moves all three by √2 alike; the test asks for less than half of
//! path's error, well above the measured ratios (at most 0.23 and 0.35).

use lancer::film::Film;
use lancer::integrator::{IntegratorConfig, Mlt};
use lancer::render::{render_progressive, RenderOptions};
use lancer::scene::Scene;
use std::sync::atomic::AtomicBool;

fn rel_rmse(f: &Film, r: &lancer::image::Image) -> f64 {
    let a = f.pixels();
    let mut mean = 0.0;
    let mut s2 = 0.0;
    for (i, p) in a.iter().enumerate() {
        let q = r.texel((i as u32 % f.width) as i64, (i as u32 / f.width) as i64);
        mean += (q[0] + q[1] + q[2]) as f64 / 3.0;
        for (a, b) in p.to_array().iter().zip(q) {
            let d = (a - b) as f64;
            s2 += d * d / 3.0;
        }
    }
    let n = a.len() as f64;
    (s2 / n).sqrt() / (mean / n)
}

#[test]
fn bdpt_and_mlt_beat_path_at_equal_time_through_a_door_ajar() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let reference = lancer::image::Image::load(&dir.join("tests/data/door-ajar-reference.exr")).unwrap();
    let mut s: Scene = lancer::scene::load_file(&dir.join("scenes/door-ajar.toml")).unwrap();
    s.set_resolution(reference.width, reference.height);
    let run = |integrator: IntegratorConfig| {
        let mut s = s.clone();
        s.integrator = integrator;
        let opts = RenderOptions::new(1 << 20, 2, 5);
        let out = render_progressive(&s, &opts, 2.0, &AtomicBool::new(false), &|_| {}).unwrap();
        (rel_rmse(&out.film, &reference), out.spp)
    };
    let path = run(IntegratorConfig::Path(lancer::integrator::PathTracer {
        max_depth: Some(8),
        rr_depth: 5,
    }));
    let bdpt = run(s.integrator.clone());
    let mlt = run(IntegratorConfig::Mlt(Mlt {
        max_depth: 8,
        bootstrap_samples: 20_000,
        chains: 200,
        large_step_probability: 0.3,
        sigma: 0.01,
    }));
    println!("relative RMSE at 2 s: path {path:?}, bdpt {bdpt:?}, mlt {mlt:?}");
    assert!(bdpt.0 < 0.5 * path.0, "bdpt {bdpt:?} against path {path:?}");
    assert!(mlt.0 < 0.5 * path.0, "mlt {mlt:?} against path {path:?}");
}
