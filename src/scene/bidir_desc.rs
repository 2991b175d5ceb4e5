//! The `[integrator]` tables of the bidirectional methods, `type = "bdpt"` and `type = "mlt"`.

use super::values::{Bounded, Positive, Probability};
use serde::Deserialize;
use toml::Spanned;

/// Bidirectional path tracing:
///
/// ```toml
/// [integrator]
/// type = "bdpt"
/// max_depth = 8        # most scattering events, as for `path` (default 8, at most 1000)
/// # strategy = [2, 2]  # debugging: only this (s, t) strategy, without MIS weight
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BdptDesc {
    /// Most scattering events.
    #[serde(default = "default_depth")]
    pub max_depth: Bounded<1, 1000>,
    /// Only this strategy: light vertices s, camera vertices t (t ≥ 1, s + t ≥ 2).
    pub strategy: Option<Spanned<[u32; 2]>>,
}

/// Metropolis light transport over bidirectional paths in primary sample space:
///
/// ```toml
/// [integrator]
/// type = "mlt"
/// max_depth = 8                # most scattering events (default 8, at most 1000)
/// bootstrap_samples = 100000   # paths per depth that estimate the normalisation (default 100000)
/// chains = 1000                # Markov chains (default 1000)
/// large_step_probability = 0.3 # probability of an independent proposal (default 0.3)
/// sigma = 0.01                 # standard deviation of a small step (default 0.01)
/// ```
/// The film's `spp` is the number of mutations per pixel.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MltDesc {
    /// Most scattering events.
    #[serde(default = "default_depth")]
    pub max_depth: Bounded<1, 1000>,
    /// Bootstrap paths per depth.
    #[serde(default = "default_bootstrap")]
    pub bootstrap_samples: Bounded<1, 100_000_000>,
    /// Markov chains.
    #[serde(default = "default_chains")]
    pub chains: Bounded<1, 1_000_000>,
    /// Probability of a large step.
    #[serde(default = "default_large_step")]
    pub large_step_probability: Probability,
    /// Small-step size.
    #[serde(default = "default_sigma")]
    pub sigma: Positive,
}

fn default_depth() -> Bounded<1, 1000> {
    Bounded(8)
}
fn default_bootstrap() -> Bounded<1, 100_000_000> {
    Bounded(100_000)
}
fn default_chains() -> Bounded<1, 1_000_000> {
    Bounded(1000)
}
fn default_large_step() -> Probability {
    Probability(0.3)
}
fn default_sigma() -> Positive {
    Positive(0.01)
}
