//! The `[integrator]` tables of the photon mappers, `type = "photon"` and `type = "sppm"`.

use super::values::{Bounded, Positive};
use crate::integrator::KernelFilter;
use serde::de::{self, Deserializer};
use serde::Deserialize;

/// Most photon paths a scene file can write (per pass for SPPM), a format limit. Loading
/// checks the count against the user-raisable [`Limit::Photons`](super::Limit::Photons)
/// (10⁷ by default: about 40 bytes are stored per bounce, so 10⁷ paths stay within a few GB).
pub const MAX_PHOTONS: u32 = 2_000_000_000;

/// Photon mapping (Jensen 1996).
///
/// ```toml
/// [integrator]
/// type = "photon"
/// photons = 200000     # photon paths for the global map (default 100000)
/// caustic_photons = 1000000 # photon paths for the caustic map (default: = photons)
/// k = 50               # photons per radiance estimate (default 50)
/// gather_k = 16        # photons per estimate at final-gather hits (default 16)
/// max_radius = 0.1     # largest search radius (default: 5 % of the scene's radius)
/// filter = "cone"      # "box", "cone" (default) or "epanechnikov"
/// final_gather = 32    # gather rays per visible point; 0 reads the global map directly
/// max_depth = 8        # bounces of photons and specular bounces of camera rays (default 8)
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhotonDesc {
    /// Photon paths.
    #[serde(default = "default_photons")]
    pub photons: Bounded<1, MAX_PHOTONS>,
    /// Photon paths for the caustic map (default: `photons`).
    pub caustic_photons: Option<Bounded<1, MAX_PHOTONS>>,
    /// Photons per estimate.
    #[serde(default = "default_k")]
    pub k: Bounded<1, 10_000>,
    /// Photons per estimate at final-gather hits.
    #[serde(default = "default_gather_k")]
    pub gather_k: Bounded<1, 10_000>,
    /// Largest search radius.
    pub max_radius: Option<Positive>,
    /// Kernel.
    #[serde(default)]
    pub filter: KernelFilter,
    /// Final-gather rays (0 = none).
    #[serde(default = "default_gather")]
    pub final_gather: Bounded<0, 4096>,
    /// Most bounces.
    #[serde(default = "default_depth")]
    pub max_depth: Bounded<1, 1000>,
}

/// Stochastic progressive photon mapping (Hachisuka & Jensen 2009). The number of passes is
/// the film's `spp` (or `--spp`, or as many as `--time-limit` allows).
///
/// ```toml
/// [integrator]
/// type = "sppm"
/// photons = 100000     # photon paths per pass (default 100000)
/// alpha = 0.7          # fraction of new photons kept per pass, in (0, 1) (default 0.7)
/// initial_radius = 0.1 # first gather radius (default: 2 % of the scene's radius)
/// max_depth = 8        # bounces of photons and specular bounces of camera rays (default 8)
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SppmDesc {
    /// Photon paths per pass.
    #[serde(default = "default_photons")]
    pub photons: Bounded<1, MAX_PHOTONS>,
    /// Radius reduction.
    #[serde(default = "default_alpha")]
    pub alpha: Alpha,
    /// First radius.
    pub initial_radius: Option<Positive>,
    /// Most bounces.
    #[serde(default = "default_depth")]
    pub max_depth: Bounded<1, 1000>,
}

/// A number strictly between 0 and 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alpha(pub f32);

impl<'de> Deserialize<'de> for Alpha {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = f32::deserialize(d)?;
        if v.is_finite() && v > 0.0 && v < 1.0 {
            Ok(Alpha(v))
        } else {
            Err(de::Error::custom(format!(
                "expected alpha strictly between 0 and 1, found {v}"
            )))
        }
    }
}

fn default_photons() -> Bounded<1, MAX_PHOTONS> {
    Bounded(100_000)
}
fn default_k() -> Bounded<1, 10_000> {
    Bounded(50)
}
fn default_gather_k() -> Bounded<1, 10_000> {
    Bounded(16)
}
fn default_gather() -> Bounded<0, 4096> {
    Bounded(32)
}
fn default_depth() -> Bounded<1, 1000> {
    Bounded(8)
}
fn default_alpha() -> Alpha {
    Alpha(0.7)
}
