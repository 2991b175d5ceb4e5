//! Measures the bidirectional methods against the path tracer at equal time: on the diffuse
//! Cornell box, the caustic of a point light under a glass sphere, and the room lit through a
//! door ajar, each of `path`, `bdpt`, `mlt` (and `sppm` on the caustic) renders for the same
//! wall-clock time, and its relative RMSE against a long BDPT reference (independent seed) is
//! printed with its samples per second. Also prints BDPT's cost per camera sample against
//! path's and MLT's mutations per second and acceptance rate. The README's figures come from
//!   T=5 cargo run --release --example bidir_bench        (T s a render, default 10; 40 T for references)
//!   cargo run --release --example bidir_bench -- quick   (T = 2 s)
//! The equal-time images go to docs/bidir-SCENE-INTEGRATOR.png, and the door's reference at
//! the size of its test to tests/data/door-ajar-reference.exr (with `-- reference`).

use lancer::film::{write_exr, write_png, Film};
use lancer::integrator::{Bdpt, IntegratorConfig, Mlt, PathTracer, Sppm};
use lancer::render::{render_progressive, RenderOptions, RenderOutput};
use lancer::scene::{load_file, Scene};
use std::sync::atomic::AtomicBool;

fn scene(name: &str, w: u32, h: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    let mut s = load_file(&path).unwrap_or_else(|e| panic!("{e}"));
    s.set_resolution(w, h);
    s
}

fn with(s: &Scene, i: IntegratorConfig) -> Scene {
    let mut s = s.clone();
    s.integrator = i;
    s
}

/// A render of `seconds` (at most 2^20 spp).
fn timed(s: &Scene, seconds: f64, seed: u64) -> RenderOutput {
    let opts = RenderOptions::new(1 << 20, 0, seed);
    render_progressive(s, &opts, seconds, &AtomicBool::new(false), &|_| {}).unwrap()
}

/// RMS difference over all pixels and channels, relative to the reference's mean.
fn rel_rmse(f: &Film, r: &Film) -> f64 {
    let (a, b) = (f.pixels(), r.pixels());
    let mean = b.iter().map(|p| p.average() as f64).sum::<f64>() / b.len() as f64;
    let s2 = a
        .iter()
        .zip(&b)
        .map(|(x, y)| {
            let d = x.0 - y.0;
            (d.dot(d) / 3.0) as f64
        })
        .sum::<f64>()
        / b.len() as f64;
    s2.sqrt() / mean
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "quick");
    let t: f64 = match std::env::var("T") {
        Ok(v) => v.parse().expect("T: seconds per render"),
        Err(_) if quick => 2.0,
        Err(_) => 10.0,
    };
    let path = |d| {
        IntegratorConfig::Path(PathTracer {
            max_depth: Some(d),
            rr_depth: 5,
        })
    };
    let bdpt = |d| {
        IntegratorConfig::Bdpt(Bdpt {
            max_depth: d,
            strategy: None,
        })
    };
    let mlt = |d| {
        IntegratorConfig::Mlt(Mlt {
            max_depth: d,
            bootstrap_samples: 100_000,
            chains: 1000,
            large_step_probability: 0.3,
            sigma: 0.01,
        })
    };
    println!("threads: {}", rayon::current_num_threads());
    if args.iter().any(|a| a == "reference") {
        let s = with(&scene("door-ajar.toml", 40, 30), bdpt(8));
        let r = timed(&s, 40.0 * t, 1000);
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/door-ajar-reference.exr");
        write_exr(&r.film, &file).unwrap();
        println!(
            "door-ajar reference: bdpt, {} spp in {:.0} s → {}",
            r.spp,
            r.seconds,
            file.display()
        );
        return;
    }
    // Cost per camera sample on the Cornell box, and MLT's mutation rate.
    let cornell = scene("cornell-box.toml", 128, 128);
    for (name, i) in [("path", path(8)), ("bdpt", bdpt(8))] {
        let out = timed(&with(&cornell, i), t, 1);
        println!(
            "cornell-box {name}: {:.3} M camera samples/s ({} spp in {:.1} s), {:.1} M rays/s",
            out.samples as f64 / out.seconds / 1e6,
            out.spp,
            out.seconds,
            out.stats.total() as f64 / out.seconds / 1e6
        );
    }
    let out = timed(&with(&cornell, mlt(8)), t, 1);
    let get = |k: &str| out.report.iter().find(|r| r.0 == k).map_or(f64::NAN, |r| r.1);
    println!(
        "cornell-box mlt: {:.3} M mutations/s after a {:.2} s bootstrap, acceptance {:.3}",
        get("mutations") / (out.seconds - get("bootstrap seconds")) / 1e6,
        get("bootstrap seconds"),
        get("acceptance rate")
    );
    // Equal time on three scenes.
    let cases: [(&str, u32, u32, Option<f32>); 3] = [
        ("cornell-box", 96, 96, None),
        ("caustic-sphere", 128, 96, Some(0.04)),
        ("door-ajar", 128, 96, None),
    ];
    for (name, w, h, sppm_radius) in cases {
        let s = scene(&format!("{name}.toml"), w, h);
        let reference = timed(&with(&s, bdpt(8)), 40.0 * t, 999);
        println!(
            "{name} ({w}×{h}): reference bdpt, {} spp in {:.0} s",
            reference.spp, reference.seconds
        );
        let mut list = vec![("path", path(8)), ("bdpt", bdpt(8)), ("mlt", mlt(8))];
        if let Some(r) = sppm_radius {
            list.push((
                "sppm",
                IntegratorConfig::Sppm(Sppm {
                    photons: 200_000,
                    alpha: 0.7,
                    initial_radius: r,
                    max_depth: 8,
                }),
            ));
        }
        for (iname, i) in list {
            let out = timed(&with(&s, i), t, 7);
            let rate = match iname {
                "mlt" => "mutations per pixel".to_string(),
                "sppm" => "passes".to_string(),
                _ => format!("spp, {:.3} M samples/s", out.samples as f64 / out.seconds / 1e6),
            };
            println!(
                "{name} {iname}: {:.1} s, {} {rate}, relative RMSE {:.4}",
                out.seconds,
                out.spp,
                rel_rmse(&out.film, &reference.film)
            );
            let png = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("docs/bidir-{name}-{iname}.png"));
            write_png(&out.film, &png, 0.0).unwrap();
        }
    }
}
