//! Integrators: estimate the radiance arriving along a camera ray.
//!
//! An integrator runs once per camera sample; the renderer is generic over the trait (no
//! dynamic dispatch on the hot path) and [`IntegratorConfig`] picks one by `match`.

mod aov;
mod direct;
mod path;
pub mod photon;
pub mod sppm;
mod stats;
mod whitted;

pub use aov::{AmbientOcclusion, Aov};
pub use direct::Direct;
pub use path::{power_heuristic, sample_one_light, sample_one_light_unweighted, PathTracer};
pub use photon::{KernelFilter, PhotonIntegrator, PhotonMapper};
pub use sppm::Sppm;
pub use stats::RayStats;
pub use whitted::Whitted;

use crate::math::Ray;
use crate::sampling::Sampler;
use crate::scene::Scene;
use crate::spectrum::{Spectrum, Wavelengths};

/// A light-transport algorithm.
pub trait Integrator: Sync {
    /// Radiance arriving at the camera along `ray` at the sample's wavelengths `wl` (RGB or
    /// spectral; a dispersive interface may keep only the hero), using `rng` for every random
    /// decision and counting the rays it traces in `stats` (the camera ray included).
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Sampler, stats: &mut RayStats, wl: &mut Wavelengths) -> Spectrum;
}

/// The integrator chosen in a scene's `[integrator]` table.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegratorConfig {
    /// Whitted ray tracing.
    Whitted(Whitted),
    /// Path tracing.
    Path(PathTracer),
    /// Direct illumination.
    Direct(Direct),
    /// Ambient occlusion.
    Ao(AmbientOcclusion),
    /// Normals or albedo view.
    Aov(Aov),
    /// Photon mapping (Jensen): the maps are built when the render starts.
    Photon(PhotonMapper),
    /// Stochastic progressive photon mapping (its own render loop).
    Sppm(Sppm),
}

impl IntegratorConfig {
    /// The name used in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            IntegratorConfig::Whitted(_) => "whitted",
            IntegratorConfig::Path(_) => "path",
            IntegratorConfig::Direct(_) => "direct",
            IntegratorConfig::Ao(_) => "ao",
            IntegratorConfig::Aov(Aov::Normals) => "normals",
            IntegratorConfig::Aov(Aov::Albedo) => "albedo",
            IntegratorConfig::Aov(Aov::Normal) => "normal (raw)",
            IntegratorConfig::Aov(Aov::Depth) => "depth",
            IntegratorConfig::Photon(_) => "photon",
            IntegratorConfig::Sppm(_) => "sppm",
        }
    }
}
