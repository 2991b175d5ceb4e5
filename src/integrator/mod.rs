//! Integrators: estimate the radiance arriving along a camera ray.
//!
//! An integrator runs once per camera sample; the renderer is generic over the trait (no
//! dynamic dispatch on the hot path) and [`IntegratorConfig`] picks one by `match`.

mod stats;
mod whitted;

pub use stats::RayStats;
pub use whitted::Whitted;

use crate::math::Ray;
use crate::sampling::Rng;
use crate::scene::Scene;
use crate::spectrum::Spectrum;

/// A light-transport algorithm.
pub trait Integrator: Sync {
    /// Radiance arriving at the camera along `ray`, using `rng` for every random decision
    /// and counting the rays it traces in `stats` (the camera ray included).
    fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Rng, stats: &mut RayStats) -> Spectrum;
}

/// The integrator chosen in a scene's `[integrator]` table.
#[derive(Clone, Debug, PartialEq)]
pub enum IntegratorConfig {
    /// Whitted ray tracing.
    Whitted(Whitted),
}

impl IntegratorConfig {
    /// The name used in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            IntegratorConfig::Whitted(_) => "whitted",
        }
    }
}
