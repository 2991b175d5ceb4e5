//! Layered BSDFs evaluated by a stochastic random walk between the layers: pbrt-v4's
//! `LayeredBxDF` (book §14.3, after Guo, Hašan & Zhao 2018, "Position-Free Monte Carlo
//! Simulation for Arbitrary Layered BSDFs"), as `coated_diffuse` (a dielectric over a Lambertian
//! base) and `coated_conductor` (a dielectric over a metal).
//!
//! The model: a dielectric [`Interface`] on top, an opaque [`Base`] at the bottom, and between
//! them a slab of `thickness` filled with a homogeneous medium of extinction σ_t = 1 (so a
//! straight crossing at cos θ keeps exp(−thickness/|cos θ|)), single-scattering `albedo`
//! (0: the slab only absorbs) and a Henyey–Greenstein phase function of asymmetry `g`.
//! Nothing is tabulated: every query follows random paths through the slab.
//! - `eval` estimates f(wo, wi) with `samples` walks of at most `max_depth` bounces, each with
//!   next-event estimation towards wi through the top and multiple importance sampling;
//! - `sample` follows one walk from wo until it leaves through the top; its weight is the
//!   walk's throughput, an unbiased estimate of f·|cos θi|/p for the density p of the exit
//!   directions (pbrt's `pdfIsProportional`);
//! - `pdf` is a stochastic approximation of that density, only used for MIS weights.
//!
//! All three are stochastic, and the interface gives them no random numbers beyond (uc, u):
//! as in pbrt-v4, each seeds a small PCG generator from a hash of its arguments, so that a
//! query is a deterministic function of its inputs (renders stay reproducible and
//! thread-count independent, and `sample`'s pdf equals `pdf` at the sampled direction).
//!
//! Two deliberate differences from pbrt-v4, in `pdf` only (they change MIS weights, never the
//! expected image): the entrance reflection is counted with its Fresnel probability and the
//! paths through the layer with 1 − F(cos θo), so that the estimate integrates to about one
//! instead of about two for rough coatings; and the 10% defensive mixture is uniform over wo's
//! hemisphere instead of the sphere, with zero density below (the base is opaque).
//!
//! Both materials are two-sided, like pbrt's: a wo below the surface sees the same layers.

mod interface;
#[cfg(test)]
mod tests;

pub use interface::{Base, Interface};

use super::{BsdfSample, SpecularLobe, SpecularLobes, TransportMode};
use crate::math::{Frame, Vec2, Vec3A, PI};
use crate::sampling::{hash_u64, Rng};
use crate::spectrum::Spectrum;
use interface::{Events, Scatter};

/// A dielectric coating over an opaque base with a scattering slab between them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layered {
    /// The coating.
    pub interface: Interface,
    /// The base.
    pub base: Base,
    /// Thickness of the slab in units of the mean free path (σ_t = 1); at least the smallest
    /// positive float.
    pub thickness: f32,
    /// Single-scattering albedo of the slab's medium (zero: no scattering, only absorption).
    pub albedo: Spectrum,
    /// Henyey–Greenstein asymmetry g in (−1, 1).
    pub g: f32,
    /// Most bounces a walk makes.
    pub max_depth: u32,
    /// Walks per `eval` and `pdf` query.
    pub samples: u32,
}

/// The other transport mode (for the adjoint direction of next-event estimation).
#[inline]
fn adjoint(mode: TransportMode) -> TransportMode {
    match mode {
        TransportMode::Radiance => TransportMode::Importance,
        TransportMode::Importance => TransportMode::Radiance,
    }
}

/// The power heuristic (β = 2) for one sample from each of two strategies.
#[inline]
fn power_heuristic(f: f32, g: f32) -> f32 {
    let (f2, g2) = (f * f, g * g);
    if f2.is_infinite() {
        return 1.0;
    }
    if f2 + g2 <= 0.0 {
        return 0.0;
    }
    f2 / (f2 + g2)
}

/// Transmittance exp(−|dz / cos θ|) of a straight path across a height dz at direction w.
#[inline]
fn tr(dz: f32, w: Vec3A) -> f32 {
    if dz.abs() <= f32::MIN_POSITIVE {
        return 1.0;
    }
    (-(dz / w.z).abs()).exp()
}

/// The Henyey–Greenstein phase function for directions pointing away from the scattering
/// point (pbrt-v4's convention): p = (1 − g²) / (4π (1 + g² + 2g wo·wi)^{3/2}), so g > 0
/// scatters forward (wi near −wo).
#[derive(Clone, Copy, Debug)]
struct HenyeyGreenstein {
    g: f32,
}

impl HenyeyGreenstein {
    #[inline]
    fn p(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        let g = self.g;
        let denom = 1.0 + g * g + 2.0 * g * wo.dot(wi);
        (1.0 - g * g) / (4.0 * PI * denom * denom.max(0.0).sqrt())
    }

    /// wi with density `p(wo, wi)` (the value and the density are equal).
    #[inline]
    fn sample(&self, wo: Vec3A, u: Vec2) -> (Vec3A, f32) {
        let g = self.g;
        let cos = if g.abs() < 1e-3 {
            1.0 - 2.0 * u.x
        } else {
            let s = (1.0 - g * g) / (1.0 + g - 2.0 * g * u.x);
            -(1.0 + g * g - s * s) / (2.0 * g)
        }
        .clamp(-1.0, 1.0);
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let phi = 2.0 * PI * u.y;
        let wi = Frame::from_normal(wo).to_world(Vec3A::new(sin * phi.cos(), sin * phi.sin(), cos));
        (wi, self.p(wo, wi))
    }
}

/// A hash of a few floats' bits, to seed a query's generator.
#[inline]
fn hash_floats(v: &[f32]) -> u64 {
    v.iter()
        .fold(0x51_7c_c1_b7_27_22_0a_95, |h, x| hash_u64(h ^ x.to_bits() as u64))
}

/// A query's generator, seeded from two hashes (pbrt-v4's `RNG(Hash(…), Hash(…))`).
struct Walk {
    rng: Rng,
}

impl Walk {
    fn new(a: u64, b: u64) -> Self {
        Walk { rng: Rng::new(a, b) }
    }
    #[inline]
    fn u(&mut self) -> f32 {
        self.rng.uniform().min(1.0 - f32::EPSILON)
    }
    #[inline]
    fn u2(&mut self) -> Vec2 {
        let x = self.u();
        Vec2::new(x, self.u())
    }
}

/// Seeds from a direction's components.
#[inline]
fn hash_dir(w: Vec3A) -> u64 {
    hash_floats(&[w.x, w.y, w.z])
}

impl Layered {
    /// True when the medium scatters.
    #[inline]
    fn scatters(&self) -> bool {
        !self.albedo.is_black()
    }

    /// True when every path is a delta: a smooth coating over a smooth metal with a medium
    /// that does not scatter.
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.interface.is_specular() && self.base.is_specular() && !self.scatters()
    }

    /// The top boundary's sample, for the base the base's (reflection only).
    #[inline]
    fn sample_at(&self, top: bool, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode) -> Option<Scatter> {
        if top {
            self.interface.sample(wo, uc, u, mode, Events::All)
        } else {
            self.base.sample(wo, u)
        }
        .filter(Scatter::usable)
    }

    /// An estimate of f(wo, wi) from `samples` random walks (pbrt-v4's `LayeredBxDF::f`,
    /// specialised to an opaque base entered from the top).
    pub fn eval(&self, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> Spectrum {
        if wo.z * wi.z <= 0.0 {
            return Spectrum::ZERO;
        }
        let (wo, wi) = if wo.z < 0.0 { (-wo, -wi) } else { (wo, wi) };
        let (top, base) = (&self.interface, &self.base);
        let n = self.samples.max(1);
        let h = self.thickness;
        // Reflection at the coating itself.
        let mut f = Spectrum::splat(top.f(wo, wi, mode) * n as f32);
        let mut r = Walk::new(hash_dir(wo), hash_dir(wi));
        let phase = HenyeyGreenstein { g: self.g };
        for _ in 0..n {
            // Into the layer from wo, and (for next-event estimation) from wi, adjoint.
            let Some(wos) = top
                .sample(wo, r.u(), r.u2(), mode, Events::Transmission)
                .filter(Scatter::usable)
            else {
                continue;
            };
            let Some(wis) = top
                .sample(wi, r.u(), r.u2(), adjoint(mode), Events::Transmission)
                .filter(Scatter::usable)
            else {
                continue;
            };
            let mut beta = wos.f * (wos.wi.z.abs() / wos.pdf);
            let mut z = h;
            let mut w = wos.wi;
            for depth in 0..self.max_depth {
                // Russian roulette once the path carries little.
                if depth > 3 && beta.max_component() < 0.25 {
                    let q = (1.0 - beta.max_component()).max(0.0);
                    if r.u() < q {
                        break;
                    }
                    beta = beta * (1.0 / (1.0 - q));
                }
                if !self.scatters() {
                    z = if z == h { 0.0 } else { h };
                    beta = beta * tr(h, w);
                } else {
                    // A free flight through the medium (σ_t = 1).
                    let dz = -(1.0 - r.u()).ln() * w.z.abs();
                    let zp = if w.z > 0.0 { z + dz } else { z - dz };
                    if zp == z {
                        continue;
                    }
                    if 0.0 < zp && zp < h {
                        // Scattering inside the slab: next-event estimation out through the
                        // top along wis, then a new direction from the phase function.
                        let wt = if top.is_specular() {
                            1.0
                        } else {
                            power_heuristic(wis.pdf, phase.p(-w, -wis.wi))
                        };
                        f += beta * self.albedo * wis.f * (phase.p(-w, -wis.wi) * wt * tr(zp - h, wis.wi) / wis.pdf);
                        let (wn, ppdf) = phase.sample(-w, r.u2());
                        if ppdf <= 0.0 || wn.z == 0.0 {
                            continue;
                        }
                        beta *= self.albedo;
                        w = wn;
                        z = zp;
                        if w.z > 0.0 && !top.is_specular() {
                            let fexit = top.f(-w, wi, mode);
                            if fexit > 0.0 {
                                let wt = power_heuristic(ppdf, top.pdf(wi, -w, Events::Transmission));
                                f += beta * (tr(zp - h, w) * fexit * wt);
                            }
                        }
                        continue;
                    }
                    z = zp.clamp(0.0, h);
                }
                if z == h {
                    // Back at the coating from inside: reflect into the slab.
                    let Some(bs) = top
                        .sample(-w, r.u(), r.u2(), mode, Events::Reflection)
                        .filter(Scatter::usable)
                    else {
                        break;
                    };
                    beta = beta * bs.f * (bs.wi.z.abs() / bs.pdf);
                    w = bs.wi;
                } else {
                    // At the base: next-event estimation along wis, then a reflection.
                    if !base.is_specular() {
                        let wt = if top.is_specular() {
                            1.0
                        } else {
                            power_heuristic(wis.pdf, base.pdf(-w, -wis.wi))
                        };
                        f += beta * base.f(-w, -wis.wi) * wis.f * (wis.wi.z.abs() * wt * tr(h, wis.wi) / wis.pdf);
                    }
                    let (uc, u) = (r.u(), r.u2());
                    let Some(bs) = self.sample_at(false, -w, uc, u, mode) else {
                        break;
                    };
                    beta = beta * bs.f * (bs.wi.z.abs() / bs.pdf);
                    w = bs.wi;
                    if !top.is_specular() {
                        let fexit = top.f(-w, wi, mode);
                        if fexit > 0.0 {
                            let wt = if base.is_specular() {
                                1.0
                            } else {
                                power_heuristic(bs.pdf, top.pdf(wi, -w, Events::Transmission))
                            };
                            f += beta * (tr(h, bs.wi) * fexit * wt);
                        }
                    }
                }
            }
        }
        f * (1.0 / n as f32)
    }

    /// One random walk from wo until it leaves through the coating (pbrt-v4's
    /// `LayeredBxDF::Sample_f`). A non-delta sample's pdf is [`Self::pdf`] at its direction
    /// (for MIS); a delta sample's is the walk's discrete probability.
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let flip = wo.z < 0.0;
        let wo_up = if flip { -wo } else { wo };
        let out = |w: Vec3A| if flip { -w } else { w };
        let bs = self.sample_at(true, wo_up, uc, u, mode)?;
        let finish = |wi_up: Vec3A, f: Spectrum, pdf: f32, specular: bool| -> Option<BsdfSample> {
            let wi = out(wi_up);
            let weight = f * (wi_up.z.abs() / pdf);
            if !weight.is_finite() || weight.is_black() {
                return None;
            }
            let pdf = if specular { pdf } else { self.pdf(wo, wi) };
            (pdf > 0.0).then_some(BsdfSample {
                wi,
                weight,
                pdf,
                delta: specular,
            })
        };
        if !bs.transmission {
            return finish(bs.wi, bs.f, bs.pdf, bs.specular);
        }
        let mut r = Walk::new(hash_dir(wo_up), hash_floats(&[uc, u.x, u.y]));
        let h = self.thickness;
        let phase = HenyeyGreenstein { g: self.g };
        let mut f = bs.f * bs.wi.z.abs();
        let mut pdf = bs.pdf;
        let mut z = h;
        let mut w = bs.wi;
        let mut specular = bs.specular;
        for depth in 0..self.max_depth {
            let rr = f.max_component() / pdf;
            if depth > 3 && rr < 0.25 {
                let q = (1.0 - rr).max(0.0);
                if r.u() < q {
                    return None;
                }
                pdf *= 1.0 - q;
            }
            if w.z == 0.0 {
                return None;
            }
            if self.scatters() {
                let dz = -(1.0 - r.u()).ln() * w.z.abs();
                let zp = if w.z > 0.0 { z + dz } else { z - dz };
                if zp == z {
                    return None;
                }
                if 0.0 < zp && zp < h {
                    let (wn, ppdf) = phase.sample(-w, r.u2());
                    if ppdf <= 0.0 || wn.z == 0.0 {
                        return None;
                    }
                    // The phase function's value equals its density.
                    f = f * self.albedo * ppdf;
                    pdf *= ppdf;
                    specular = false;
                    w = wn;
                    z = zp;
                    continue;
                }
                z = zp.clamp(0.0, h);
            } else {
                z = if z == h { 0.0 } else { h };
                f = f * tr(h, w);
            }
            let (uc, u) = (r.u(), r.u2());
            let bs = self.sample_at(z == h, -w, uc, u, mode)?;
            f *= bs.f;
            pdf *= bs.pdf;
            specular &= bs.specular;
            w = bs.wi;
            if bs.transmission {
                return finish(w, f, pdf, specular);
            }
            f = f * bs.wi.z.abs();
        }
        None
    }

    /// An approximation of the density of [`Self::sample`]'s non-delta directions (pbrt-v4's
    /// `LayeredBxDF::PDF`, with the two changes listed in the module documentation).
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        if wo.z * wi.z <= 0.0 {
            return 0.0;
        }
        let (wo, wi) = if wo.z < 0.0 { (-wo, -wi) } else { (wo, wi) };
        let (top, base) = (&self.interface, &self.base);
        let mode = TransportMode::Radiance;
        let n = self.samples.max(1);
        let mut r = Walk::new(hash_dir(wi), hash_dir(wo));
        let mut through = 0.0;
        for _ in 0..n {
            let wos = top.sample(wo, r.u(), r.u2(), mode, Events::Transmission);
            let wis = top.sample(wi, r.u(), r.u2(), adjoint(mode), Events::Transmission);
            let (Some(wos), Some(wis)) = (wos.filter(Scatter::usable), wis.filter(Scatter::usable)) else {
                continue;
            };
            if top.is_specular() {
                through += base.pdf(-wos.wi, -wis.wi);
                continue;
            }
            let (uc, u) = (r.u(), r.u2());
            let Some(rs) = self.sample_at(false, -wos.wi, uc, u, mode) else {
                continue;
            };
            if base.is_specular() {
                through += top.pdf(-rs.wi, wi, Events::All);
            } else {
                // MIS of the two ways of estimating the product of the base's and the exit's
                // densities.
                let rpdf = base.pdf(-wos.wi, -wis.wi);
                through += power_heuristic(wis.pdf, rpdf) * rpdf;
                let tpdf = top.pdf(-rs.wi, wi, Events::All);
                through += power_heuristic(rs.pdf, tpdf) * tpdf;
            }
        }
        let entrance = top.pdf(wo, wi, Events::All);
        let enter = 1.0 - super::fresnel_dielectric(wo.z, top.eta);
        let estimate = entrance + enter * through / n as f32;
        0.1 / (2.0 * PI) + 0.9 * estimate
    }

    /// Delta directions for Whitted ray tracing: with a smooth coating, the mirror direction
    /// with the coating's reflectance, plus, over a smooth metal, every unscattered path inside
    /// the slab summed in closed form: R + T²·R_b·A / (1 − R·R_b·A), A = exp(−2h/cos θt).
    pub fn specular(&self, wo: Vec3A) -> SpecularLobes {
        if !self.interface.is_specular() {
            return SpecularLobes::default();
        }
        let c = wo.z.abs();
        let eta = self.interface.eta;
        let r = super::fresnel_dielectric(c, eta);
        let mut weight = Spectrum::splat(r);
        if let Base::Conductor(m) = &self.base {
            if m.is_smooth() {
                let sin2_t = (1.0 - c * c) / (eta * eta);
                let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
                if cos_t > 0.0 {
                    let a = (-2.0 * self.thickness / cos_t).exp();
                    let rb = m.fresnel(cos_t) * a;
                    let t = 1.0 - r;
                    let series = Spectrum((rb.0 * (t * t)) / (Spectrum::ONE - rb * r).0);
                    weight += series;
                }
            }
        }
        SpecularLobes {
            reflection: Some(SpecularLobe {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight,
            }),
            transmission: None,
        }
    }

    /// The base's colour, for the `albedo` view.
    pub fn albedo(&self) -> Spectrum {
        match &self.base {
            Base::Diffuse(r) => *r,
            Base::Conductor(c) => c.fresnel(1.0),
        }
    }
}

/// The base of a layered material, possibly textured.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseMaterial {
    /// Lambertian.
    Diffuse {
        /// Reflectance ρ.
        reflectance: super::Texture,
    },
    /// A metal.
    Conductor {
        /// Real index per channel (RGB renders).
        eta: Spectrum,
        /// Absorption per channel (RGB renders).
        k: Spectrum,
        /// The complex index in spectral renders.
        spectral: super::MetalIndex,
        /// GGX roughness (0 = smooth).
        alpha: f32,
    },
}

impl BaseMaterial {
    /// The base at `uv` with its values at the sample's wavelengths.
    #[inline]
    pub fn at(&self, uv: Vec2, wl: &crate::spectrum::Wavelengths) -> Base {
        match self {
            BaseMaterial::Diffuse { reflectance } => Base::Diffuse(reflectance.eval_at(uv, wl)),
            BaseMaterial::Conductor {
                eta,
                k,
                spectral,
                alpha,
            } => {
                let (eta, k) = match wl {
                    crate::spectrum::Wavelengths::Rgb => (*eta, *k),
                    crate::spectrum::Wavelengths::Sampled(s) => spectral.at(s),
                };
                Base::Conductor(super::Conductor {
                    eta,
                    k,
                    alpha: *alpha,
                    distribution: crate::material::Distribution::Ggx,
                    film: None,
                })
            }
        }
    }
}
