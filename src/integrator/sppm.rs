//! Stochastic progressive photon mapping (Hachisuka & Jensen 2009), after pbrt-v3's `SPPM`.
//!
//! Every pass (one per "sample per pixel"):
//! 1. a camera pass traces one path per pixel through specular surfaces to its first surface
//!    with a non-delta part, adding emission met on the way and direct light there (light
//!    sampling), and records that *visible point* (position, BSDF, throughput);
//! 2. a photon pass traces `photons` photons and builds a kd-tree of those that bounced at
//!    least once (direct light is already counted);
//! 3. each pixel gathers the photons within its radius R (Φ = Σ β·f·Φp, M photons) and
//!    updates N' = N + αM, R' = R·√(N'/(N + M)), τ' = (τ + Φ)·R'²/R².
//!
//! The pixel is Ld/passes + τ/(passes·π R²): the radius shrinks while the photon count grows,
//! so the estimate converges to the right image (the bias vanishes, unlike a single photon
//! map). Gathering per pixel from a photon kd-tree (rather than splatting photons into a grid
//! of visible points) keeps every sum in a fixed order: the image is identical whatever the
//! thread count.

use super::photon::{pick_specular, trace_photons, KdTree};
use super::RayStats;
use crate::film::Film;
use crate::material::{Bsdf, TransportMode};
use crate::math::{Frame, Vec2, Vec3A, PI};
use crate::sampling::Sampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// Parameters of `type = "sppm"`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sppm {
    /// Photon paths per pass.
    pub photons: u64,
    /// Fraction of new photons kept per pass, in (0, 1) (0.7 in the paper).
    pub alpha: f32,
    /// Gather radius of the first pass.
    pub initial_radius: f32,
    /// Most specular bounces of a camera path, and most scattering events of a photon.
    pub max_depth: u32,
}

/// A camera path's first non-specular vertex.
#[derive(Clone, Copy, Debug)]
struct VisiblePoint {
    p: Vec3A,
    wo: Vec3A,
    frame: Frame,
    bsdf: Bsdf,
    beta: Spectrum,
    wl: Wavelengths,
}

/// What a pixel accumulates over the passes.
#[derive(Clone, Copy, Debug)]
struct PixelState {
    ld: Spectrum,
    tau: Spectrum,
    n: f32,
    r: f32,
}

/// Bytes SPPM keeps per pixel: its statistics, and a pass's camera results (the visible
/// point with its BSDF), for the memory estimate of `--max-memory`.
pub(crate) fn bytes_per_pixel() -> u64 {
    (std::mem::size_of::<PixelState>() + std::mem::size_of::<(Spectrum, Option<VisiblePoint>, RayStats)>()) as u64
}

/// An SPPM render in progress: every pixel's statistics after the passes done.
#[derive(Clone, Debug)]
pub struct SppmState {
    cfg: Sppm,
    seed: u64,
    /// The render's planned passes (the sampler's strata are laid out for them).
    spp: u32,
    pixels: Vec<PixelState>,
    /// Passes finished.
    pub passes: u32,
}

impl SppmState {
    /// A render of `spp` passes with `seed`, none done yet.
    pub fn new(scene: &Scene, cfg: &Sppm, seed: u64, spp: u32) -> Self {
        let (w, h) = (scene.film.width, scene.film.height);
        let px = PixelState {
            ld: Spectrum::ZERO,
            tau: Spectrum::ZERO,
            n: 0.0,
            r: cfg.initial_radius,
        };
        Self {
            cfg: cfg.clone(),
            seed,
            spp,
            pixels: vec![px; (w * h) as usize],
            passes: 0,
        }
    }

    /// The per-pixel statistics as named channels (`ld.0`‥`ld.3`, `tau.0`‥`tau.3`, `n`, `r`,
    /// one value per pixel, row-major): what a checkpoint saves, bit for bit.
    pub fn snapshot(&self) -> Vec<(String, Vec<f32>)> {
        let lane = |name: &str, k: usize, f: fn(&PixelState) -> Spectrum| {
            (
                format!("{name}.{k}"),
                self.pixels.iter().map(|p| f(p).to_lanes()[k]).collect(),
            )
        };
        let mut out = Vec::with_capacity(10);
        for k in 0..4 {
            out.push(lane("ld", k, |p| p.ld));
        }
        for k in 0..4 {
            out.push(lane("tau", k, |p| p.tau));
        }
        out.push(("n".into(), self.pixels.iter().map(|p| p.n).collect()));
        out.push(("r".into(), self.pixels.iter().map(|p| p.r).collect()));
        out
    }

    /// Restores the statistics of [`SppmState::snapshot`] after `passes` passes; an error
    /// naming the channel when one is missing or of the wrong size.
    pub fn restore(&mut self, passes: u32, channels: &[(String, Vec<f32>)]) -> Result<(), String> {
        let n = self.pixels.len();
        let get = |name: &str| -> Result<&[f32], String> {
            match channels.iter().find(|(c, _)| c == name) {
                Some((_, v)) if v.len() == n => Ok(v),
                Some(_) => Err(format!("the SPPM channel `{name}` has the wrong size")),
                None => Err(format!("the SPPM channel `{name}` is missing")),
            }
        };
        let lanes =
            |name: &str| -> Result<Vec<&[f32]>, String> { (0..4).map(|k| get(&format!("{name}.{k}"))).collect() };
        let (ld, tau, nn, r) = (lanes("ld")?, lanes("tau")?, get("n")?, get("r")?);
        for (i, px) in self.pixels.iter_mut().enumerate() {
            px.ld = Spectrum::lanes([ld[0][i], ld[1][i], ld[2][i], ld[3][i]]);
            px.tau = Spectrum::lanes([tau[0][i], tau[1][i], tau[2][i], tau[3][i]]);
            px.n = nn[i];
            px.r = r[i];
        }
        self.passes = passes;
        Ok(())
    }

    /// Photon paths traced so far.
    pub fn photons(&self) -> u64 {
        self.passes as u64 * self.cfg.photons
    }

    /// Runs passes until `passes` are done (in the current rayon pool); returns their rays.
    pub fn run_to(&mut self, scene: &Scene, passes: u32) -> RayStats {
        let mut stats = RayStats::default();
        while self.passes < passes {
            stats += self.pass(scene);
        }
        stats
    }

    /// One pass: camera paths, photons, gathering.
    fn pass(&mut self, scene: &Scene) -> RayStats {
        use rayon::prelude::*;
        let (cfg, pass) = (&self.cfg, self.passes);
        let (w, h) = (scene.film.width, scene.film.height);
        let inv = Vec2::new(1.0 / w as f32, 1.0 / h as f32);
        let mut stats = RayStats::default();
        // 1. Camera pass.
        let camera: Vec<(Spectrum, Option<VisiblePoint>, RayStats)> = (0..(w * h) as u64)
            .into_par_iter()
            .map(|pixel| {
                let (px, py) = ((pixel % w as u64) as u32, (pixel / w as u64) as u32);
                let mut rng = Sampler::new(scene.sampler, self.seed, pixel, pass, self.spp);
                let film_pos = (Vec2::new(px as f32, py as f32) + rng.uniform2()) * inv;
                let lens = rng.uniform2();
                let ray = scene.camera.generate_ray(film_pos, lens);
                let mut s = RayStats::default();
                // Spectral passes draw each pixel's wavelengths from a stream of their own.
                let mut wl = if scene.film.spectral {
                    Wavelengths::sample(crate::render::wavelength_u(self.seed, pixel, pass))
                } else {
                    Wavelengths::Rgb
                };
                let (ld, vp) = camera_path(scene, cfg, ray, &mut rng, &mut s, &mut wl);
                (wl.to_rgb(ld), vp, s)
            })
            .collect();
        // 2. Photon pass: photons that bounced at least once.
        let traced = trace_photons(
            scene,
            pass as u64 * cfg.photons,
            cfg.photons,
            self.seed ^ 0x5350_504D,
            cfg.max_depth,
            &|p| p.depth() > 0,
        );
        stats.secondary += traced.rays;
        let tree = KdTree::build(traced.photons);
        // 3. Gather and update.
        self.pixels.par_iter_mut().zip(&camera).for_each(|(px, (ld, vp, _))| {
            // A non-finite value would stay in the pixel's sums for good: drop it.
            if ld.is_finite() {
                px.ld += *ld;
            }
            let Some(vp) = vp else {
                return;
            };
            let wo = vp.frame.to_local(vp.wo);
            let mut phi = Spectrum::ZERO;
            let mut m = 0u32;
            tree.within(vp.p, px.r * px.r, |ph, _| {
                let wi = vp.frame.to_local(ph.incoming());
                let f = vp.bsdf.eval(wo, wi, TransportMode::Radiance);
                if !f.is_black() {
                    phi += f * vp.wl.illuminant_signed(ph.flux());
                }
                m += 1;
            });
            if m > 0 {
                let n_new = px.n + cfg.alpha * m as f32;
                let r_new = px.r * (n_new / (px.n + m as f32)).sqrt();
                let add = vp.wl.to_rgb(vp.beta * phi);
                let add = if add.is_finite() { add } else { Spectrum::ZERO };
                px.tau = (px.tau + add) * ((r_new * r_new) / (px.r * px.r));
                px.n = n_new;
                px.r = r_new;
            }
        });
        for (_, _, s) in &camera {
            stats += *s;
        }
        self.passes += 1;
        stats
    }

    /// The image after the passes done: Ld/passes + τ/(passes·π R²) (one sample of weight 1
    /// per pixel).
    pub fn film(&self, scene: &Scene) -> Film {
        let (w, h) = (scene.film.width, scene.film.height);
        let mut film = Film::new(w, h);
        let k = 1.0 / self.passes.max(1) as f32;
        for (i, px) in self.pixels.iter().enumerate() {
            let l = px.ld * k + px.tau * (k / (PI * px.r * px.r));
            film.add_sample(i as u32 % w, i as u32 / w, l, 1.0);
        }
        film
    }
}

/// One camera path: emission and direct light along it, and its visible point. At a surface
/// with both delta and non-delta parts the path either stops there (a visible point) or goes
/// on along a delta lobe, with probability ½ each.
fn camera_path(
    scene: &Scene,
    cfg: &Sppm,
    mut ray: crate::math::Ray,
    rng: &mut Sampler,
    stats: &mut RayStats,
    wl: &mut Wavelengths,
) -> (Spectrum, Option<VisiblePoint>) {
    stats.camera += 1;
    let mut l = Spectrum::ZERO;
    let mut beta = Spectrum::ONE;
    for depth in 0..=cfg.max_depth {
        let Some(hit) = scene.intersect(&ray, f32::INFINITY) else {
            l += beta * scene.escaped(&ray, wl);
            break;
        };
        let it = scene.interaction(&ray, &hit);
        l += beta * scene.emitted(&it, wl);
        let bsdf = scene.bsdf(&it, wl);
        let wo = it.frame.to_local(it.wo);
        let smooth = bsdf.has_smooth_part();
        if smooth {
            l += beta * super::path::sample_one_light_unweighted(scene, &it, &bsdf, wo, rng, stats, wl);
        }
        let u = rng.uniform();
        let lobes = bsdf.specular(wo, TransportMode::Radiance);
        let has_delta = lobes.reflection.is_some() || lobes.transmission.is_some();
        let specular = depth < cfg.max_depth && has_delta;
        // With both parts: the visible point with probability ½, else the delta lobes.
        let (stop_here, p_stop) = match (smooth, specular) {
            (true, false) => (true, 1.0),
            (false, _) => (false, 1.0),
            (true, true) => (u < 0.5, 0.5),
        };
        if stop_here {
            let vp = VisiblePoint {
                p: it.geo.p,
                wo: it.wo,
                frame: it.frame,
                bsdf,
                beta: beta / p_stop,
                wl: *wl,
            };
            return (l, Some(vp));
        }
        if !specular {
            break;
        }
        let Some((wi, weight)) = pick_specular(&bsdf, wo, rng.uniform()) else {
            break;
        };
        beta *= weight / p_stop;
        stats.secondary += 1;
        ray = it.spawn_ray(it.frame.to_world(wi));
    }
    (l, None)
}
