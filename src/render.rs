//! The render loop: image tiles over rayon threads, deterministic per-sample seeding,
//! progress reporting and cancellation.
//!
//! Every camera sample draws its random numbers from `Sampler::new(kind, seed, pixel, index)`,
//! and every sample lands in its own pixel only, so the image is bit-identical whatever the
//! thread count or tile order, and renders of disjoint sample ranges merge exactly.

use crate::film::Film;
use crate::integrator::{photon::PhotonReport, Integrator, IntegratorConfig, PhotonIntegrator, RayStats};
use crate::math::Vec2;
use crate::sampling::{sample_filter_offset, Sampler};
use crate::scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// Edge length of a square tile in pixels.
pub const TILE: u32 = 16;

/// What to render beyond the scene itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Samples per pixel of the whole render; the pixel strata are laid out for this count.
    pub spp: u32,
    /// First sample index rendered now (0 for a whole render).
    pub first_sample: u32,
    /// How many samples per pixel are rendered now, from `first_sample` on (`spp` for a whole
    /// render). Films of disjoint ranges of the same `spp` merge into exactly the whole render.
    pub sample_count: u32,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Seed of the random numbers.
    pub seed: u64,
}

impl RenderOptions {
    /// A whole render of `spp` samples per pixel on `threads` threads (0 = all cores).
    pub fn new(spp: u32, threads: usize, seed: u64) -> Self {
        Self {
            spp,
            first_sample: 0,
            sample_count: spp,
            threads,
            seed,
        }
    }
}

/// The result of a render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The accumulated image.
    pub film: Film,
    /// Rays traced.
    pub stats: RayStats,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Threads used.
    pub threads: usize,
    /// True when `cancel` stopped the render early: tiles not started stay black.
    pub interrupted: bool,
    /// Samples per pixel rendered (in every finished tile); SPPM: passes.
    pub spp: u32,
    /// What the photon pass of a photon mapper did.
    pub photons: Option<PhotonReport>,
}

/// Progress seen by a [`render`] callback.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Tiles finished.
    pub tiles_done: usize,
    /// Tiles in the image.
    pub tiles_total: usize,
    /// Rays traced so far.
    pub rays: u64,
}

/// Renders `scene` at its film settings. `cancel` may be set from another thread (Ctrl-C) to
/// stop after the tiles in flight; `on_progress` is called after every tile. A photon
/// mapper shoots its photons first; SPPM renders `opts.spp` passes of its own loop (and
/// always whole images: `first_sample` and `sample_count` do not apply to it).
pub fn render(
    scene: &Scene,
    opts: &RenderOptions,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build()?;
    let start = Instant::now();
    if let IntegratorConfig::Sppm(cfg) = &scene.integrator {
        return Ok(pool.install(|| render_sppm_output(scene, cfg, opts, f64::INFINITY, cancel, on_progress, start)));
    }
    let photons = pool.install(|| prepare_photons(scene, opts.seed));
    let mut out = pool.install(|| render_prepared(scene, photons.as_ref(), opts, cancel, on_progress));
    out.threads = pool.current_num_threads();
    out.seconds = start.elapsed().as_secs_f64();
    out.photons = photons.map(|p| p.report);
    Ok(out)
}

/// The photon pass of a photon-mapping scene (none for other integrators).
fn prepare_photons(scene: &Scene, seed: u64) -> Option<PhotonIntegrator> {
    match &scene.integrator {
        IntegratorConfig::Photon(cfg) => Some(PhotonIntegrator::new(scene, cfg, seed)),
        _ => None,
    }
}

fn render_sppm_output(
    scene: &Scene,
    cfg: &crate::integrator::Sppm,
    opts: &RenderOptions,
    time_limit: f64,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
    start: Instant,
) -> RenderOutput {
    let out = crate::integrator::sppm::render_sppm(scene, cfg, opts, time_limit, cancel, on_progress);
    RenderOutput {
        film: out.film,
        stats: out.stats,
        seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        interrupted: cancel.load(Ordering::Relaxed),
        spp: out.passes,
        photons: None,
    }
}

/// One render of `opts` with the photon maps (if any) already built, in the current pool.
fn render_prepared(
    scene: &Scene,
    photons: Option<&PhotonIntegrator>,
    opts: &RenderOptions,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> RenderOutput {
    let (film, stats, interrupted) = match (&scene.integrator, photons) {
        (_, Some(p)) => render_with(scene, p, opts, cancel, on_progress),
        (IntegratorConfig::Whitted(i), _) => render_with(scene, i, opts, cancel, on_progress),
        (IntegratorConfig::Path(i), _) => render_with(scene, i, opts, cancel, on_progress),
        (IntegratorConfig::Direct(i), _) => render_with(scene, i, opts, cancel, on_progress),
        (IntegratorConfig::Ao(i), _) => render_with(scene, i, opts, cancel, on_progress),
        (IntegratorConfig::Aov(i), _) => render_with(scene, i, opts, cancel, on_progress),
        (IntegratorConfig::Photon(cfg), None) => {
            let p = PhotonIntegrator::new(scene, cfg, opts.seed);
            render_with(scene, &p, opts, cancel, on_progress)
        }
        (IntegratorConfig::Sppm(cfg), None) => {
            let out = crate::integrator::sppm::render_sppm(scene, cfg, opts, f64::INFINITY, cancel, on_progress);
            (out.film, out.stats, cancel.load(Ordering::Relaxed))
        }
    };
    let spp = opts
        .first_sample
        .saturating_add(opts.sample_count)
        .min(opts.spp)
        .saturating_sub(opts.first_sample);
    RenderOutput {
        film,
        stats,
        seconds: 0.0,
        threads: rayon::current_num_threads(),
        interrupted,
        spp,
        photons: None,
    }
}

/// Renders in passes until `opts.spp` samples per pixel are done, `time_limit` seconds have
/// passed, or `cancel` is set. `cancel` is only looked at between passes, so the image always
/// holds whole passes: every pixel has the same number of samples. Pass sizes adapt to the
/// measured time per sample (doubling at most from one pass to the next) so the last pass
/// ends near the limit. The samples are those of a single render of `opts.spp` samples, so a
/// progressive render that reaches `opts.spp` equals the one-shot render exactly. A photon
/// mapper shoots its photons once, before the first pass (that time counts in the limit);
/// SPPM runs its own passes, one photon pass each, until the limit.
pub fn render_progressive(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build()?;
    if let IntegratorConfig::Sppm(cfg) = &scene.integrator {
        return Ok(pool.install(|| render_sppm_output(scene, cfg, opts, time_limit, cancel, on_progress, start)));
    }
    let photons = pool.install(|| prepare_photons(scene, opts.seed));
    let never = AtomicBool::new(false);
    let mut film = Film::new(scene.film.width, scene.film.height);
    let mut stats = RayStats::default();
    let (mut done, mut pass) = (0u32, 1u32);
    let threads = pool.current_num_threads();
    while done < opts.spp {
        let count = pass.min(opts.spp - done);
        let o = RenderOptions {
            first_sample: done,
            sample_count: count,
            ..*opts
        };
        let out = pool.install(|| render_prepared(scene, photons.as_ref(), &o, &never, on_progress));
        film.merge(&out.film, 0, 0);
        stats += out.stats;
        done += count;
        let elapsed = start.elapsed().as_secs_f64();
        if cancel.load(Ordering::Relaxed) || elapsed >= time_limit {
            break;
        }
        let per_sample = elapsed / done as f64;
        let fits = ((time_limit - elapsed) / per_sample).floor() as u64;
        if fits == 0 {
            break;
        }
        pass = (fits.min(2 * pass as u64).min(1024) as u32).max(1);
    }
    Ok(RenderOutput {
        film,
        stats,
        seconds: start.elapsed().as_secs_f64(),
        threads,
        interrupted: cancel.load(Ordering::Relaxed),
        spp: done,
        photons: photons.map(|p| p.report),
    })
}

fn render_with<I: Integrator>(
    scene: &Scene,
    integrator: &I,
    opts: &RenderOptions,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> (Film, RayStats, bool) {
    use rayon::prelude::*;
    let (w, h) = (scene.film.width, scene.film.height);
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let tiles: Vec<(u32, u32)> = (0..ty)
        .flat_map(|y| (0..tx).map(move |x| (x * TILE, y * TILE)))
        .collect();
    let done = AtomicUsize::new(0);
    let rays = AtomicU64::new(0);
    let results: Vec<Option<(u32, u32, Film, RayStats)>> = tiles
        .par_iter()
        .map(|&(x0, y0)| {
            if cancel.load(Ordering::Relaxed) {
                return None;
            }
            let (film, stats) = render_tile(scene, integrator, opts, x0, y0);
            let r = rays.fetch_add(stats.total(), Ordering::Relaxed) + stats.total();
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            on_progress(Progress {
                tiles_done: d,
                tiles_total: tiles.len(),
                rays: r,
            });
            Some((x0, y0, film, stats))
        })
        .collect();
    let mut film = Film::new(w, h);
    let mut stats = RayStats::default();
    let mut interrupted = false;
    for r in results {
        match r {
            Some((x0, y0, tile, s)) => {
                film.merge(&tile, x0, y0);
                stats += s;
            }
            None => interrupted = true,
        }
    }
    (film, stats, interrupted)
}

/// Renders the tile whose top-left pixel is (x0, y0).
fn render_tile<I: Integrator>(
    scene: &Scene,
    integrator: &I,
    opts: &RenderOptions,
    x0: u32,
    y0: u32,
) -> (Film, RayStats) {
    let (w, h) = (scene.film.width, scene.film.height);
    let (tw, th) = (TILE.min(w - x0), TILE.min(h - y0));
    let mut film = Film::new(tw, th);
    let mut stats = RayStats::default();
    let inv = Vec2::new(1.0 / w as f32, 1.0 / h as f32);
    let end = opts.first_sample.saturating_add(opts.sample_count).min(opts.spp);
    for y in 0..th {
        for x in 0..tw {
            let (px, py) = (x0 + x, y0 + y);
            let pixel = py as u64 * w as u64 + px as u64;
            for s in opts.first_sample..end {
                let mut rng = Sampler::new(scene.sampler, opts.seed, pixel, s, opts.spp);
                let jitter = rng.uniform2();
                let (offset, weight) = sample_filter_offset(scene.film.filter, jitter);
                let film_pos = (Vec2::new(px as f32 + 0.5, py as f32 + 0.5) + offset) * inv;
                let lens = rng.uniform2();
                let ray = scene.camera.generate_ray(film_pos, lens);
                let l = integrator.li(scene, &ray, &mut rng, &mut stats);
                film.add_sample(x, y, l, weight);
            }
        }
    }
    (film, stats)
}
