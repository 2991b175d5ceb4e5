//! How much memory a render will take, estimated before it starts, so that `--max-memory`
//! can refuse a render that would exhaust the machine instead of letting it be killed.
//!
//! The estimate counts what rendering allocates on top of the loaded scene: the films (exact
//! sums are 68 bytes per pixel: 3 × i128 + i128 + u32; the render keeps the image, the film of
//! its even samples and the pass in flight), light-tracing splat sums, adaptive masks, AOV
//! layers, the photon maps, SPPM's per-pixel state, Metropolis splats, radiosity's solve, and
//! the buffers of writing (and denoising) the image. Every term is listed in the refusal, so
//! that it says what to shrink. The loaded scene itself (meshes, BVHs, images, volumes,
//! radiosity patches) is measured by the caller: see [`MemoryEstimate::scene`].

use crate::integrator::IntegratorConfig;
use crate::scene::{bytes, grouped, Scene};

/// Bytes of one pixel of a film's exact sums: Σ w·L (3 × i128), Σ w (i128), count (u32).
pub const FILM_BYTES_PER_PIXEL: u64 = 3 * 16 + 16 + 4;
/// Bytes of one pixel of a film's light-tracing splat sums (3 × i128), once splats arrive.
pub const SPLAT_BYTES_PER_PIXEL: u64 = 3 * 16;
/// Bytes of one stored photon.
pub const PHOTON_BYTES: u64 = std::mem::size_of::<crate::integrator::photon::Photon>() as u64;

/// What a render will be asked to do besides what its scene says.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderPlan {
    /// AOV layers rendered besides the image (albedo, normal, depth; the denoiser's guides).
    pub aov_layers: usize,
    /// Adaptive sampling is on.
    pub adaptive: bool,
    /// The image is denoised.
    pub denoise: bool,
    /// The output is OpenEXR (else PNG).
    pub exr: bool,
}

/// The estimate: its terms, each with what it is, and their total.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MemoryEstimate {
    /// Each main allocation: what it is (with its arithmetic) and its bytes.
    pub terms: Vec<(String, u64)>,
}

impl MemoryEstimate {
    /// The sum of the terms.
    pub fn total(&self) -> u64 {
        self.terms.iter().fold(0u64, |a, t| a.saturating_add(t.1))
    }

    /// Adds the loaded scene's `bytes` (the caller's measure: resident memory once loaded, or
    /// the meshes' [`MeshSummary::bytes`](crate::scene::MeshSummary::bytes)) as the first term.
    pub fn scene(mut self, what: &str, bytes: u64) -> Self {
        self.terms.insert(0, (what.to_string(), bytes));
        self
    }

    /// An error listing the terms when the total exceeds `max` bytes.
    pub fn check(&self, max: u64) -> Result<(), String> {
        let total = self.total();
        if total <= max {
            return Ok(());
        }
        let mut terms: Vec<&(String, u64)> = self.terms.iter().filter(|t| t.1 > 0).collect();
        terms.sort_by_key(|t| std::cmp::Reverse(t.1));
        let list: Vec<String> = terms.iter().map(|(w, b)| format!("{w} = {}", bytes(*b))).collect();
        Err(format!(
            "the render needs about {} of memory, more than --max-memory {} allows (raise it with --max-memory SIZE, or render a smaller image or fewer photons): {}",
            bytes(total),
            bytes(max),
            list.join("; ")
        ))
    }

    fn add(&mut self, what: String, bytes: u64) {
        self.terms.push((what, bytes));
    }
}

/// The memory a render of `scene` (at its film's resolution and integrator) will allocate,
/// besides the scene itself.
pub fn estimate(scene: &Scene, plan: &RenderPlan) -> MemoryEstimate {
    let mut e = MemoryEstimate::default();
    let (w, h) = (scene.film.width as u64, scene.film.height as u64);
    let px = w * h;
    let size = format!("{w} × {h} px");
    let whole_image = crate::integrator::whole_image::WholeImage::applies(&scene.integrator);
    // Films while rendering: the image, its even samples' film, and the pass in flight (with
    // adaptive sampling, the pass's even samples too); whole-image algorithms keep the image
    // and the film they hand over.
    let films: u64 = match (whole_image, plan.adaptive) {
        (true, _) => 2,
        (false, false) => 3,
        (false, true) => 4,
    };
    e.add(
        format!("{films} films × {FILM_BYTES_PER_PIXEL} B × {size}"),
        films * FILM_BYTES_PER_PIXEL * px,
    );
    if scene.integrator.splats() || matches!(scene.integrator, IntegratorConfig::Mlt(_)) {
        let n = if plan.adaptive { 4 } else { 2 };
        e.add(
            format!("{n} splat sums × {SPLAT_BYTES_PER_PIXEL} B × {size}"),
            n * SPLAT_BYTES_PER_PIXEL * px,
        );
    }
    if plan.adaptive {
        e.add(format!("adaptive masks 2 B × {size}"), 2 * px);
    }
    if plan.aov_layers > 0 {
        let n = plan.aov_layers as u64;
        // Each layer's film is kept; rendering one needs its pass and even-sample films.
        e.add(
            format!("{n} AOV layers: {} films × {FILM_BYTES_PER_PIXEL} B × {size}", n + 2),
            (n + 2) * FILM_BYTES_PER_PIXEL * px,
        );
        // The layers render a copy of the scene (its shapes and top-level BVH).
        let shapes = scene.shapes.len() as u64;
        let per =
            (std::mem::size_of::<crate::shape::Shape>() + std::mem::size_of::<crate::scene::PrimInfo>()) as u64 + 48;
        e.add(
            format!("AOV scene copy {} shapes × {per} B", grouped(shapes)),
            shapes * per,
        );
    }
    // Writing: the pixels as floats (16 B), then 8-bit (PNG) or float (EXR) channels; the
    // denoiser adds its colour, albedo and normal buffers, its output and a film.
    let write = if plan.exr { 16 + 2 * 12 } else { 16 + 2 * 3 };
    let denoise = if plan.denoise { 6 * 12 + FILM_BYTES_PER_PIXEL } else { 0 };
    // These come after rendering, once the pass films are gone: they count where they exceed
    // them (about one film).
    let after = (write + denoise).saturating_sub(FILM_BYTES_PER_PIXEL);
    if after > 0 {
        let what = if plan.denoise {
            "denoising and writing"
        } else {
            "writing"
        };
        e.add(format!("{what} {after} B × {size}"), after * px);
    }
    match &scene.integrator {
        IntegratorConfig::Photon(p) => {
            e.add(
                format!(
                    "global photon map {} paths × 1.5 stored × {PHOTON_BYTES} B × 1.5 while built",
                    grouped(p.photons)
                ),
                map_bytes(p.photons, GLOBAL_PER_PATH),
            );
            e.add(
                format!(
                    "caustic photon map {} paths × 0.25 stored × {PHOTON_BYTES} B × 1.5 while built",
                    grouped(p.caustic_photons)
                ),
                map_bytes(p.caustic_photons, CAUSTIC_PER_PATH),
            );
        }
        IntegratorConfig::Sppm(p) => {
            let per_pixel = crate::integrator::sppm::bytes_per_pixel();
            e.add(format!("SPPM pixel state {per_pixel} B × {size}"), per_pixel * px);
            e.add(
                format!(
                    "SPPM photons of a pass {} paths × 1.5 stored × {PHOTON_BYTES} B × 1.5 while built",
                    grouped(p.photons)
                ),
                map_bytes(p.photons, GLOBAL_PER_PATH),
            );
        }
        IntegratorConfig::Mlt(m) => {
            let splat = std::mem::size_of::<crate::integrator::Splat>() as u64;
            e.add(
                format!("Metropolis splats of a pass 2 × {splat} B × {size}"),
                2 * splat * px,
            );
            let chains = m.chains as u64;
            e.add(format!("Metropolis chains {} × 4 KiB", grouped(chains)), chains * 4096);
        }
        IntegratorConfig::Radiosity(r) if r.cached.is_none() => {
            let n = r.patches.elements.len() as u64;
            let (what, b) = match r.method {
                crate::integrator::radiosity::Method::Matrix => (
                    format!("radiosity form factors {} patches² × 12 B", grouped(n)),
                    n.saturating_mul(n).saturating_mul(12),
                ),
                _ => (
                    format!("radiosity solve {} patches × {RADIOSITY_BYTES_PER_PATCH} B", grouped(n)),
                    n.saturating_mul(RADIOSITY_BYTES_PER_PATCH),
                ),
            };
            e.add(what, b);
        }
        _ => {}
    }
    e
}

/// Photons a global (or SPPM) path stores on average, in quarters: 1.5 (4.1 M from 3 M paths
/// in `scenes/caustic-cornell.toml`, a closed box; open scenes store fewer).
const GLOBAL_PER_PATH: u64 = 6;
/// Photons a caustic path stores on average, in quarters: 0.25 (0.07 in the caustic Cornell
/// box, whose glass sphere is a large part of the scene).
const CAUSTIC_PER_PATH: u64 = 1;

/// Bytes of a photon map from `paths` paths storing `quarters`/4 photons each: the traced
/// chunks (grown by doubling) and the map coexist while it is built, about 1.5 × the map.
fn map_bytes(paths: u64, quarters: u64) -> u64 {
    paths.saturating_mul(quarters) / 4 * PHOTON_BYTES * 3 / 2
}
/// Bytes the hierarchical and progressive solvers take per patch (links, hierarchy, sides).
const RADIOSITY_BYTES_PER_PATCH: u64 = 1024;

/// The resident memory of this process now (`/proc/self/statm`), when it can be read.
pub fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // 4 KiB pages (x86-64 and most arm64 Linux kernels).
    Some(pages * 4096)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_film_term_is_68_bytes_a_pixel_per_film() {
        let mut s = crate::scene::builtin::cornell().unwrap();
        s.set_resolution(1000, 1000);
        let e = estimate(&s, &RenderPlan::default());
        assert_eq!(e.terms[0].1, 3 * 68 * 1_000_000, "{e:?}");
        assert!(e.check(e.total()).is_ok());
        let msg = e.clone().scene("loaded scene", 5 << 20).check(100 << 20).unwrap_err();
        assert!(
            msg.contains("--max-memory") && msg.contains("3 films × 68 B × 1000 × 1000 px"),
            "{msg}"
        );
        let with = estimate(
            &s,
            &RenderPlan {
                aov_layers: 2,
                adaptive: true,
                denoise: true,
                exr: true,
            },
        );
        assert!(with.total() > e.total() + 4 * 68 * 1_000_000, "{with:?}");
    }
}
