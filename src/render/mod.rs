//! The render loop: image tiles over rayon threads, deterministic per-sample seeding,
//! progress reporting and cancellation.
//!
//! Every camera sample draws its random numbers from `Sampler::new(kind, seed, pixel, index)`,
//! and every sample lands in its own pixel only, so the image is bit-identical whatever the
//! thread count or tile order, and renders of disjoint sample ranges merge exactly. A
//! spectral sample draws its wavelengths from a number of its own ([`wavelength_u`]), so the
//! path's random numbers are those of the RGB render.

use crate::film::{adaptive, Adaptive, Film};

pub mod memory;
pub mod parts;
use crate::integrator::{
    photon::PhotonReport, radiosity::RadiosityIntegrator, whole_image::WholeImage, Integrator, IntegratorConfig,
    PhotonIntegrator, RayStats, Splat,
};
use crate::math::Vec2;
use crate::sampling::{sample_filter_offset, Sampler};
use crate::scene::Scene;
use crate::spectrum::Wavelengths;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

/// Edge length of a square tile in pixels.
pub const TILE: u32 = 16;

/// Mixed into the seed of the rotation that draws a spectral sample's wavelengths.
pub const SPECTRAL_SEED: u64 = 0x5350_4543_5452_414C;

/// The uniform number from which sample `index` of `pixel` draws its wavelengths: the van der
/// Corput radical inverse of `index` (base 2) rotated by a per-pixel random offset (mod 1), so
/// that every prefix of a pixel's samples (a pass, an adaptive stop, a time limit) covers the
/// visible range evenly, independently of the path's own random numbers.
#[inline]
pub fn wavelength_u(seed: u64, pixel: u64, index: u32) -> f32 {
    let r = crate::sampling::hash_u64(seed ^ SPECTRAL_SEED ^ crate::sampling::hash_u64(pixel)) >> 40;
    let u = index.reverse_bits() as f64 / 4_294_967_296.0 + r as f64 / (1u64 << 24) as f64;
    (u - u.floor()).min(1.0 - f64::EPSILON) as f32
}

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
    /// Adaptive sampling ([`render_progressive`] only): pixels stop before `spp` once their
    /// error estimate is below the threshold (`None`: every pixel gets `spp`).
    pub adaptive: Option<Adaptive>,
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
            adaptive: None,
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
    /// True when `cancel` stopped the render early: [`render`] leaves the tiles not started
    /// black, [`render_progressive`] keeps the passes finished.
    pub interrupted: bool,
    /// Samples per pixel rendered (in every finished tile; adaptive: the most any pixel got);
    /// SPPM: passes.
    pub spp: u32,
    /// Camera samples rendered, all pixels together (SPPM: 0).
    pub samples: u64,
    /// What the photon pass of a photon mapper did.
    pub photons: Option<PhotonReport>,
    /// Named statistics of a whole-image algorithm (SPPM passes, MLT acceptance, …).
    pub report: Vec<(&'static str, f64)>,
}

/// Progress seen by a [`render`] or [`render_progressive`] callback.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Tiles finished (in the current pass of a progressive render).
    pub tiles_done: usize,
    /// Tiles in the image.
    pub tiles_total: usize,
    /// Rays traced so far (all passes).
    pub rays: u64,
    /// Fraction of the render's samples finished, 0 to 1 (all passes).
    pub done: f64,
}

/// Most camera samples (pixels × spp) in one pass of [`render_progressive`]: 64 spp of a
/// 256 × 256 image, 2 of a 1920 × 1080 one (adaptive passes: over the pixels still going).
/// Passes cover the whole image (adaptive ones, every pixel still going), so what a stop
/// keeps has the same spp in every pixel (adaptive: in every pixel still going).
pub const PASS_SAMPLES: u64 = 1 << 22;

/// Samples per pixel of the next pass of [`render_progressive`], after `done` of `spp` were
/// rendered in `elapsed` seconds with passes of `last`; 0 to stop. The first pass is 1 spp
/// and each next one doubles the last, up to [`PASS_SAMPLES`] for `pixels` pixels (and 1024
/// spp), never more than remain: Ctrl-C, which waits for the pass in flight, is answered
/// within about the time already spent, at most one full pass. Passes cost little: 64 spp of
/// the Cornell box in 7 passes measured 0–2 % slower than in one (two series of 12 runs).
/// Without a time limit
/// (`time_limit` ∞) the passes depend only on `spp` and `pixels`, so the image is the same on
/// every run; with one, a pass also holds no more than fits in the time left at the speed
/// measured so far, so that the last pass ends near the limit.
pub fn next_pass(done: u32, spp: u32, last: u32, elapsed: f64, time_limit: f64, pixels: u64) -> u32 {
    if done >= spp {
        return 0;
    }
    if done == 0 {
        return 1;
    }
    let cap = (PASS_SAMPLES / pixels.max(1)).clamp(1, 1024) as u32;
    let mut pass = last.saturating_mul(2).min(cap);
    if time_limit.is_finite() {
        if elapsed >= time_limit {
            return 0;
        }
        let fits = ((time_limit - elapsed) / (elapsed / done as f64)).floor();
        if fits < 1.0 {
            return 0;
        }
        pass = pass.min(fits.min(u32::MAX as f64) as u32);
    }
    pass.clamp(1, spp - done)
}

/// Renders `scene` at its film settings in one pass. `cancel` may be set from another thread
/// to stop after the tiles in flight (the others stay black); `on_progress` is called after
/// every tile. The command line renders through [`render_progressive`] instead, so that a
/// stop keeps whole passes. A photon mapper shoots its photons first; SPPM renders
/// `opts.spp` passes of its own loop (and always whole images: `first_sample` and
/// `sample_count` do not apply to it).
pub fn render(
    scene: &Scene,
    opts: &RenderOptions,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build()?;
    let start = Instant::now();
    if WholeImage::applies(&scene.integrator) {
        return Ok(pool.install(|| {
            render_whole_image(
                scene,
                opts,
                f64::INFINITY,
                cancel,
                on_progress,
                start,
                Continuation::default(),
            )
        }));
    }
    let photons = pool.install(|| prepare(scene, opts.seed));
    let (mut out, _) = if scene.integrator.splats() {
        pool.install(|| render_splatting(scene, opts, cancel, on_progress))
    } else {
        pool.install(|| render_prepared(scene, photons.as_ref(), opts, None, cancel, on_progress))
    };
    out.threads = pool.current_num_threads();
    out.seconds = start.elapsed().as_secs_f64();
    out.report = photons.as_ref().map_or_else(Vec::new, Prepared::report);
    out.photons = photons.and_then(Prepared::photon_report);
    Ok(out)
}

/// Most samples per pixel of one range of [`render_splatting`].
const SPLAT_RANGE_SPP: u32 = 1024;

/// Most camera samples whose splats a render keeps at once before adding them to the film
/// (in tile order): tiles are rendered in batches of about this many samples.
const SPLAT_BATCH_SAMPLES: u64 = 1 << 18;

/// [`render`] for an integrator that splats: its samples in ranges of at most
/// [`SPLAT_RANGE_SPP`] per pixel, so that the splats held at once stay bounded whatever the
/// spp (with the tile batches of `render_with`). `cancel` stops after the range in flight.
fn render_splatting(
    scene: &Scene,
    opts: &RenderOptions,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> (RenderOutput, Option<Film>) {
    let end = opts.first_sample.saturating_add(opts.sample_count).min(opts.spp);
    let mut first = opts.first_sample;
    let mut total: Option<RenderOutput> = None;
    while first < end {
        let count = (end - first).min(SPLAT_RANGE_SPP);
        let o = RenderOptions {
            first_sample: first,
            sample_count: count,
            ..*opts
        };
        let (out, _) = render_prepared(scene, None, &o, None, cancel, on_progress);
        first += count;
        let stop = out.interrupted || cancel.load(Ordering::Relaxed);
        total = Some(match total {
            None => out,
            Some(mut t) => {
                t.film.merge(&out.film, 0, 0);
                t.stats += out.stats;
                t.samples += out.samples;
                t.spp += out.spp;
                t.interrupted |= out.interrupted;
                t
            }
        });
        if stop {
            break;
        }
    }
    let out = total.unwrap_or_else(|| render_prepared(scene, None, opts, None, cancel, on_progress).0);
    (out, None)
}

/// An integrator whose samples need work done first: photon maps, a radiosity solution.
pub enum Prepared {
    /// Photon mapping with its maps built.
    Photon(PhotonIntegrator),
    /// Radiosity with its solution, and the solve's statistics.
    Radiosity(RadiosityIntegrator, Vec<(&'static str, f64)>),
}

impl Prepared {
    /// The photon maps' report, for photon mapping.
    fn photon_report(self) -> Option<PhotonReport> {
        match self {
            Prepared::Photon(p) => Some(p.report),
            Prepared::Radiosity(..) => None,
        }
    }

    /// Named statistics of the preparation.
    fn report(&self) -> Vec<(&'static str, f64)> {
        match self {
            Prepared::Photon(_) => Vec::new(),
            Prepared::Radiosity(_, r) => r.clone(),
        }
    }
}

/// The photon pass of a photon-mapping scene, or the radiosity solve (none for other
/// integrators).
pub fn prepare(scene: &Scene, seed: u64) -> Option<Prepared> {
    match &scene.integrator {
        IntegratorConfig::Photon(cfg) => Some(Prepared::Photon(PhotonIntegrator::new(scene, cfg, seed))),
        IntegratorConfig::Radiosity(cfg) => {
            let (solution, warning) = cfg.solution(scene, seed, &|_, _| {});
            if let Some(w) = warning {
                eprintln!("warning: {w}");
            }
            let report = crate::integrator::radiosity::report(&solution.stats);
            Some(Prepared::Radiosity(
                RadiosityIntegrator {
                    solution,
                    interpolate: cfg.interpolate,
                    final_gather: cfg.final_gather,
                },
                report,
            ))
        }
        _ => None,
    }
}

/// A render by a whole-image algorithm ([`WholeImage`]) under the shared driver, from the
/// state in `cont` when it holds one (a state that does not restore is reported and the
/// render starts over: the command line checks states before it renders).
fn render_whole_image(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
    start: Instant,
    cont: Continuation,
) -> RenderOutput {
    let mut algo = WholeImage::new(scene, opts).expect("called for whole-image integrators only");
    let mut resumed = 0;
    if let (true, Some(film)) = (cont.done > 0, cont.film) {
        match algo.restore(cont.done, &cont.state, film) {
            Ok(()) => resumed = cont.done,
            Err(e) => eprintln!("warning: cannot resume: {e}; starting over"),
        }
    }
    let pass_seconds = if cont.pass_seconds > 0.0 {
        cont.pass_seconds
    } else {
        f64::INFINITY
    };
    let out = crate::integrator::whole_image::drive(
        scene,
        algo,
        opts,
        time_limit,
        start,
        cancel,
        on_progress,
        resumed,
        cont.after_pass,
        pass_seconds,
    );
    RenderOutput {
        film: out.film,
        stats: out.stats,
        seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        interrupted: cancel.load(Ordering::Relaxed) && out.units < opts.spp,
        spp: out.units,
        samples: 0,
        photons: None,
        report: out.report,
    }
}

/// One render of `opts` with the photon maps (if any) already built, in the current pool.
/// With `mask` (adaptive passes: one flag per pixel, row-major), only the pixels flagged get
/// samples, and the film of their samples of even index comes back too.
fn render_prepared(
    scene: &Scene,
    photons: Option<&Prepared>,
    opts: &RenderOptions,
    mask: Option<&[bool]>,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> (RenderOutput, Option<Film>) {
    let t = Tiles {
        opts,
        mask,
        cancel,
        on_progress,
    };
    let Rendered {
        film,
        half,
        stats,
        samples,
        interrupted,
        ..
    } = match (&scene.integrator, photons) {
        (_, Some(Prepared::Photon(p))) => render_with(scene, p, &t),
        (_, Some(Prepared::Radiosity(r, _))) => render_with(scene, r, &t),
        (IntegratorConfig::Whitted(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Path(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Direct(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Ao(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Aov(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Bdpt(i), _) => render_with(scene, i, &t),
        (IntegratorConfig::Photon(_) | IntegratorConfig::Radiosity(_), None) => match prepare(scene, opts.seed) {
            Some(Prepared::Photon(p)) => render_with(scene, &p, &t),
            Some(Prepared::Radiosity(r, _)) => render_with(scene, &r, &t),
            None => unreachable!("photon mapping and radiosity are prepared"),
        },
        (IntegratorConfig::Sppm(_) | IntegratorConfig::Mlt(_), None) => {
            unreachable!("whole-image integrators render under their own driver")
        }
    };
    let spp = opts
        .first_sample
        .saturating_add(opts.sample_count)
        .min(opts.spp)
        .saturating_sub(opts.first_sample);
    let out = RenderOutput {
        film,
        stats,
        seconds: 0.0,
        threads: rayon::current_num_threads(),
        interrupted,
        spp,
        samples,
        photons: None,
        report: Vec::new(),
    };
    (out, half)
}

/// Renders in passes until `opts.spp` samples per pixel are done, `time_limit` seconds have
/// passed (∞: none), or `cancel` is set. `cancel` is only looked at between passes, so the
/// image always holds whole passes: every pixel has the same number of samples, except with
/// `opts.adaptive`, where pixels stop on their own (passes then follow
/// [`next_adaptive_pass`], and `opts.spp` is the most any pixel gets). Pass sizes follow
/// [`next_pass`]: doubling from 1 spp up to [`PASS_SAMPLES`], and with a time limit
/// sized to the measured time per sample so that the last pass ends near the limit. The
/// samples are those of a single render of `opts.spp` samples, so a progressive render that
/// reaches `opts.spp` equals the one-shot render bit for bit (the film sums are exact). A
/// photon mapper shoots its photons once, before the first pass (that time counts in the
/// limit); SPPM runs its own passes, one photon pass each, until the limit.
pub fn render_progressive(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    render_progressive_from(scene, opts, time_limit, Continuation::default(), cancel, on_progress)
}

/// What [`Continuation::after_pass`] is called as: with the film so far, the samples per
/// pixel it holds (whole-image algorithms: units done), and a whole-image algorithm's own
/// state as named per-pixel channels ([`WholeImage::snapshot`]; empty for the others).
pub type AfterPass<'a> = dyn FnMut(&Film, u32, &crate::film::state::AlgorithmState) + Send + 'a;

/// Where a [`render_progressive_from`] starts, and what it does after each pass: the state
/// that checkpoints save and resumed renders start from. (A whole-image algorithm resumes
/// from `film`, `done` and `state` together.)
#[derive(Default)]
pub struct Continuation<'a> {
    /// A film that already holds the first `done` samples per pixel of the range (from a
    /// checkpoint); `None`: a black film.
    pub film: Option<Film>,
    /// Samples per pixel `film` holds, from `opts.first_sample` on (whole-image algorithms:
    /// units done).
    pub done: u32,
    /// A whole-image algorithm's saved state ([`WholeImage::snapshot`]), restored before
    /// its next pass.
    pub state: crate::film::state::AlgorithmState,
    /// Called after every pass with the film so far and the samples per pixel it holds (from
    /// `opts.first_sample` on): where checkpoints are written.
    pub after_pass: Option<&'a mut AfterPass<'a>>,
    /// With `after_pass`: the longest a pass should take, in seconds (the checkpoint
    /// interval), so that a crash loses at most about that much; passes are sized to it at
    /// the speed measured so far. 0 or ∞: no limit.
    pub pass_seconds: f64,
}

/// [`render_progressive`] over the sample range `opts.first_sample ..
/// opts.first_sample + opts.sample_count` (within `opts.spp`), continuing from `cont`.
/// Because the film's sums are exact ([`crate::film::fixed`]), the image of a range does not
/// depend on how its samples were split into passes, runs or parts: a render resumed from a
/// checkpoint, however often it was interrupted, ends bit-identical to an uninterrupted one.
/// The pass sizes restart from 1 spp after a resume (and follow the time limit from the
/// speed measured in this run). With `opts.adaptive` the range must be the whole render and
/// `cont` empty; whole-image integrators ignore `cont`.
pub fn render_progressive_from(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    mut cont: Continuation,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<RenderOutput, rayon::ThreadPoolBuildError> {
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(opts.threads).build()?;
    if WholeImage::applies(&scene.integrator) {
        return Ok(pool.install(|| render_whole_image(scene, opts, time_limit, cancel, on_progress, start, cont)));
    }
    let photons = pool.install(|| prepare(scene, opts.seed));
    let never = AtomicBool::new(false);
    let (w, h) = (scene.film.width, scene.film.height);
    let first = opts.first_sample.min(opts.spp);
    let total = opts.first_sample.saturating_add(opts.sample_count).min(opts.spp) - first;
    let resumed = cont.done.min(total);
    let mut film = match cont.film.take() {
        Some(f) if (f.width, f.height) == (w, h) => f,
        _ => Film::new(w, h),
    };
    let mut stats = RayStats::default();
    let pixels = w as u64 * h as u64;
    // Adaptive: the pixels still sampled and the film of their even samples.
    let mut active = opts.adaptive.map(|_| vec![true; pixels as usize]);
    let mut half = Film::new(w, h);
    let (mut done, mut count, mut samples) = (resumed, 0u32, 0u64);
    // Adaptive: the samples per pixel at which the stopping test runs next (`min_spp`, then
    // twice the last), reached in passes of at most `PASS_SAMPLES`.
    let mut target = opts.adaptive.map_or(opts.spp, |a| a.min_spp.clamp(1, opts.spp));
    let threads = pool.current_num_threads();
    let pass_seconds = if cont.pass_seconds > 0.0 {
        cont.pass_seconds
    } else {
        f64::INFINITY
    };
    loop {
        let elapsed = start.elapsed().as_secs_f64();
        // Adaptive: the pixels still going (the pass samples them alone).
        let going = active.as_ref().map(|a| a.iter().filter(|&&x| x).count() as u64);
        count = match going {
            Some(going) => next_adaptive_pass(done, target, elapsed, time_limit, going, samples),
            None => {
                // Passes of this run, counted from where it started.
                let (run, left) = (done - resumed, total - resumed);
                let pass = next_pass(run, left, count, elapsed, time_limit, pixels);
                if pass_seconds.is_finite() && run > 0 && pass > 0 {
                    pass.min(next_pass(run, left, count, elapsed, elapsed + pass_seconds, pixels).max(1))
                } else {
                    pass
                }
            }
        };
        if count == 0 {
            break;
        }
        let o = RenderOptions {
            first_sample: first + done,
            sample_count: count,
            ..*opts
        };
        // The pass's progress as a part of the whole render.
        let (earlier, before) = (stats.total(), done);
        // Adaptive: the samples done over those done plus what the pixels still going would
        // take up to `opts.spp` (the most the render can still cost), so the fraction never
        // runs ahead and grows as pixels stop (the whole image's spp would sit near its first
        // passes' fraction until the end).
        let pass_progress = |p: Progress| {
            let done = match going {
                Some(going) => {
                    let now = samples as f64 + going as f64 * count as f64 * p.done;
                    now / (samples as f64 + going as f64 * (opts.spp - before) as f64).max(1.0)
                }
                None => (before as f64 + count as f64 * p.done) / total.max(1) as f64,
            };
            on_progress(Progress {
                rays: earlier + p.rays,
                done,
                ..p
            })
        };
        let mask = active.as_deref();
        let (out, pass_half) =
            pool.install(|| render_prepared(scene, photons.as_ref(), &o, mask, &never, &pass_progress));
        film.merge(&out.film, 0, 0);
        if let Some(pass_half) = &pass_half {
            half.merge(pass_half, 0, 0);
        }
        stats += out.stats;
        samples += out.samples;
        done += count;
        if let Some(after) = cont.after_pass.as_mut() {
            after(&film, done, &Default::default());
        }
        if let (Some(a), Some(act)) = (&opts.adaptive, &mut active) {
            if done == target {
                // The test needs two samples (one of them even) to compare.
                if done >= 2 {
                    *act = adaptive::still_active(&film, &half, a.threshold, act);
                    if !act.contains(&true) {
                        break;
                    }
                }
                target = done.saturating_mul(2).min(opts.spp);
            }
        }
        if cancel.load(Ordering::Relaxed) {
            break;
        }
    }
    let finished = done >= total || active.is_some_and(|a| !a.contains(&true));
    Ok(RenderOutput {
        film,
        stats,
        seconds: start.elapsed().as_secs_f64(),
        threads,
        interrupted: cancel.load(Ordering::Relaxed) && !finished,
        spp: done,
        samples,
        report: photons.as_ref().map_or_else(Vec::new, Prepared::report),
        photons: photons.and_then(Prepared::photon_report),
    })
}

/// Samples per pixel of the next pass of an adaptive [`render_progressive`] towards `target`
/// (where its stopping test runs next: `min_spp`, then twice the last, so at powers of two
/// when `min_spp` is one, where the Sobol sampler's strata are whole), after `done` were
/// rendered (`samples` camera samples in all, `elapsed` seconds) and `active` pixels still
/// need samples; 0 to stop. As in [`next_pass`]: the first pass is 1 spp, each next one as
/// many as are done, within [`PASS_SAMPLES`] camera samples (over the active pixels) and,
/// with a time limit, what fits in the time left at the speed measured so far.
pub fn next_adaptive_pass(done: u32, target: u32, elapsed: f64, time_limit: f64, active: u64, samples: u64) -> u32 {
    if done >= target || active == 0 {
        return 0;
    }
    if done == 0 {
        return 1;
    }
    let cap = (PASS_SAMPLES / active).clamp(1, u32::MAX as u64) as u32;
    let mut pass = done.min(cap);
    if time_limit.is_finite() {
        if elapsed >= time_limit || samples == 0 {
            return 0;
        }
        let fits = ((time_limit - elapsed) / (elapsed / samples as f64) / active as f64).floor();
        if fits < 1.0 {
            return 0;
        }
        pass = pass.min(fits.min(u32::MAX as f64) as u32);
    }
    pass.clamp(1, target - done)
}

/// Samples per pixel of the AOV layers of [`render_with_aovs`] (fewer when the image itself
/// is asked for fewer): first-hit quantities converge in a few samples.
pub const AOV_SPP: u32 = 16;

/// The part of a time limit that the AOV layers of [`render_with_aovs`] may take at most
/// (they take what their [`AOV_SPP`] samples need, usually far less; the image has the rest).
pub const AOV_TIME_SHARE: f64 = 0.1;

/// An image with AOV layers (`aovs`: albedo, normal, depth of the first hit), under one time
/// limit and one cancel flag: the layers first, each by [`render_progressive`] with
/// min(`opts.spp`, [`AOV_SPP`]) samples per pixel, together within [`AOV_TIME_SHARE`] of
/// `time_limit` (what is left of that share goes equally to the layers still to render), then
/// the image with `opts` in the time left. Every render does at least its first pass of 1 spp,
/// so a limit too short for all of them is overrun by those passes only. `cancel` stops each
/// render after its pass in flight (the later ones do their first pass): every layer and the
/// image keep whole passes. `on_progress` follows the image. Returns the image's output (its
/// `seconds` are the image's alone) and the layers' outputs, in the order of `aovs`.
pub fn render_with_aovs(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    aovs: &[crate::integrator::Aov],
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<(RenderOutput, Vec<RenderOutput>), rayon::ThreadPoolBuildError> {
    render_with_aovs_from(
        scene,
        opts,
        time_limit,
        aovs,
        Continuation::default(),
        cancel,
        on_progress,
    )
}

/// [`render_with_aovs`] whose image renders by [`render_progressive_from`] from `cont` (the
/// layers are rendered whole: they take a few samples per pixel).
pub fn render_with_aovs_from(
    scene: &Scene,
    opts: &RenderOptions,
    time_limit: f64,
    aovs: &[crate::integrator::Aov],
    cont: Continuation,
    cancel: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<(RenderOutput, Vec<RenderOutput>), rayon::ThreadPoolBuildError> {
    let start = Instant::now();
    let layer_opts = RenderOptions::new(opts.spp.clamp(1, AOV_SPP), opts.threads, opts.seed);
    let mut layers = Vec::with_capacity(aovs.len());
    // One copy of the scene for all layers (only its integrator changes).
    let mut layer = scene.clone();
    // The layers are RGB first-hit values (albedo, normal, depth, spp) in either mode.
    layer.film.spectral = false;
    for (i, &aov) in aovs.iter().enumerate() {
        layer.integrator = IntegratorConfig::Aov(aov);
        let left = AOV_TIME_SHARE * time_limit - start.elapsed().as_secs_f64();
        let budget = (left / (aovs.len() - i) as f64).max(0.0);
        layers.push(render_progressive(&layer, &layer_opts, budget, cancel, &|_| {})?);
    }
    let left = (time_limit - start.elapsed().as_secs_f64()).max(0.0);
    Ok((
        render_progressive_from(scene, opts, left, cont, cancel, on_progress)?,
        layers,
    ))
}

/// What the tiles of one render share: its options, the adaptive mask (see
/// [`render_prepared`]), the cancel flag and the progress callback.
struct Tiles<'a> {
    opts: &'a RenderOptions,
    mask: Option<&'a [bool]>,
    cancel: &'a AtomicBool,
    on_progress: &'a (dyn Fn(Progress) + Sync),
}

/// The image, the film of the even samples (with a mask), the rays, and whether `cancel`
/// left tiles out.
/// What the tiles of one render gave.
struct Rendered {
    /// The image.
    film: Film,
    /// With a mask: the film of the even samples.
    half: Option<Film>,
    /// Rays traced.
    stats: RayStats,
    /// Camera samples rendered (in the tiles finished).
    samples: u64,
    /// With a mask: those of even index (the half film's light paths).
    half_samples: u64,
    /// True when `cancel` left tiles out.
    interrupted: bool,
    /// Light-tracing splats of the tile's samples, in the order they were made.
    splats: Vec<Splat>,
    /// With a mask: the splats of the even samples.
    half_splats: Vec<Splat>,
}

fn render_with<I: Integrator>(scene: &Scene, integrator: &I, t: &Tiles) -> Rendered {
    use rayon::prelude::*;
    let Tiles {
        opts,
        mask,
        cancel,
        on_progress,
    } = *t;
    let (w, h) = (scene.film.width, scene.film.height);
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let tiles: Vec<(u32, u32)> = (0..ty)
        .flat_map(|y| (0..tx).map(move |x| (x * TILE, y * TILE)))
        .collect();
    let done = AtomicUsize::new(0);
    let rays = AtomicU64::new(0);
    let mut film = Film::new(w, h);
    let mut half = mask.map(|_| Film::new(w, h));
    let mut stats = RayStats::default();
    let (mut samples, mut half_samples, mut interrupted) = (0, 0, false);
    // Splats land anywhere on the image: applied tile after tile, in a fixed order.
    let splat = |film: &mut Film, splats: &[Splat]| {
        for s in splats {
            let x = ((s.film.x * w as f32) as u32).min(w - 1);
            let y = ((s.film.y * h as f32) as u32).min(h - 1);
            film.add_splat(x, y, s.l);
        }
    };
    // A splatting integrator's tiles go in batches of about SPLAT_BATCH_SAMPLES samples, whose
    // splats are added before the next batch starts (memory bounded whatever the image size).
    let per_tile = (TILE * TILE) as u64 * opts.sample_count.max(1) as u64;
    let batch = if I::SPLATS {
        (SPLAT_BATCH_SAMPLES / per_tile).max(1) as usize
    } else {
        tiles.len().max(1)
    };
    for chunk in tiles.chunks(batch) {
        let results: Vec<Option<(u32, u32, Rendered)>> = chunk
            .par_iter()
            .map(|&(x0, y0)| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                let tile = render_tile(scene, integrator, opts, mask, x0, y0);
                let stats = tile.stats;
                let r = rays.fetch_add(stats.total(), Ordering::Relaxed) + stats.total();
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                on_progress(Progress {
                    tiles_done: d,
                    tiles_total: tiles.len(),
                    rays: r,
                    done: d as f64 / tiles.len() as f64,
                });
                Some((x0, y0, tile))
            })
            .collect();
        for r in results {
            match r {
                Some((x0, y0, tile)) => {
                    samples += tile.samples;
                    half_samples += tile.half_samples;
                    film.merge(&tile.film, x0, y0);
                    splat(&mut film, &tile.splats);
                    if let (Some(half), Some(tile_half)) = (&mut half, &tile.half) {
                        half.merge(tile_half, x0, y0);
                        splat(half, &tile.half_splats);
                    }
                    stats += tile.stats;
                }
                None => interrupted = true,
            }
        }
    }
    if I::SPLATS {
        // Light paths traced: one per camera sample.
        film.splat_paths = samples;
        if let Some(half) = &mut half {
            half.splat_paths = half_samples;
        }
    }
    Rendered {
        film,
        half,
        stats,
        samples,
        half_samples,
        interrupted,
        splats: Vec::new(),
        half_splats: Vec::new(),
    }
}

/// Renders the tile whose top-left pixel is (x0, y0): with `mask`, only its flagged pixels,
/// and their samples of even index into a second film.
fn render_tile<I: Integrator>(
    scene: &Scene,
    integrator: &I,
    opts: &RenderOptions,
    mask: Option<&[bool]>,
    x0: u32,
    y0: u32,
) -> Rendered {
    let (w, h) = (scene.film.width, scene.film.height);
    let (tw, th) = (TILE.min(w - x0), TILE.min(h - y0));
    let mut film = Film::new(tw, th);
    let mut half = mask.map(|_| Film::new(tw, th));
    let mut stats = RayStats::default();
    let (mut samples, mut half_samples) = (0u64, 0u64);
    let (mut splats, mut half_splats) = (Vec::new(), Vec::new());
    let inv = Vec2::new(1.0 / w as f32, 1.0 / h as f32);
    let end = opts.first_sample.saturating_add(opts.sample_count).min(opts.spp);
    // Light tracing splats each onto one pixel, which is the box filter's image: the camera
    // samples of a splatting integrator use that filter too, so that both estimate the same
    // pixel integral.
    let filter = if I::SPLATS {
        crate::film::Filter::Box
    } else {
        scene.film.filter
    };
    // Views of first-hit values (normals, albedo, depth, occlusion) stay RGB.
    let spectral =
        scene.film.spectral && !matches!(scene.integrator, IntegratorConfig::Aov(_) | IntegratorConfig::Ao(_));
    for y in 0..th {
        for x in 0..tw {
            let (px, py) = (x0 + x, y0 + y);
            let pixel = py as u64 * w as u64 + px as u64;
            if mask.is_some_and(|m| !m[pixel as usize]) {
                continue;
            }
            samples += end.saturating_sub(opts.first_sample) as u64;
            for s in opts.first_sample..end {
                let mut rng = Sampler::new(scene.sampler, opts.seed, pixel, s, opts.spp);
                let jitter = rng.uniform2();
                let (offset, weight) = sample_filter_offset(filter, jitter);
                let film_pos = (Vec2::new(px as f32 + 0.5, py as f32 + 0.5) + offset) * inv;
                let lens = rng.uniform2();
                let ray = scene.camera.generate_ray(film_pos, lens);
                let mut wl = if spectral {
                    Wavelengths::sample(wavelength_u(opts.seed, pixel, s))
                } else {
                    Wavelengths::Rgb
                };
                let first_splat = splats.len();
                let l = if I::SPLATS {
                    integrator.li_splats(scene, &ray, &mut rng, &mut stats, &mut wl, &mut splats)
                } else {
                    integrator.li(scene, &ray, &mut rng, &mut stats, &mut wl)
                };
                let l = wl.to_rgb(l);
                film.add_sample(x, y, l, weight);
                if let (Some(half), 0) = (&mut half, s % 2) {
                    half.add_sample(x, y, l, weight);
                    half_splats.extend_from_slice(&splats[first_splat..]);
                    half_samples += 1;
                }
            }
        }
    }
    Rendered {
        film,
        half,
        stats,
        samples,
        half_samples,
        interrupted: false,
        splats,
        half_splats,
    }
}

#[cfg(test)]
mod tests;
