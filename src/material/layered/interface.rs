//! The two boundaries of a layered BSDF, seen by the random walk: the dielectric interface on
//! top and the opaque base at the bottom. Unlike the lobes of [`crate::material::Lobe`], they
//! work with values f (not weights) and can be asked to sample or evaluate only reflection or
//! only transmission, as pbrt-v4's `BxDFReflTransFlags` do: the walk needs "refract into the
//! layer" and "reflect back into it" as separate events.

use crate::material::microfacet::{Ggx, SMOOTH_ALPHA};
use crate::material::{fresnel_dielectric, refract, Conductor, TransportMode};
use crate::math::{Vec2, Vec3A, INV_PI};
use crate::sampling::square_to_cosine_hemisphere;
use crate::spectrum::Spectrum;

/// Which events a boundary may sample or evaluate the density of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Events {
    /// Reflection and transmission, each with its probability.
    All,
    /// Reflection only (its probability is then 1).
    Reflection,
    /// Transmission only.
    Transmission,
}

/// One scattering event at a boundary: its value f (no cosine), direction and density.
#[derive(Clone, Copy, Debug)]
pub(super) struct Scatter {
    /// f(wo, wi).
    pub f: Spectrum,
    /// The new direction, away from the boundary.
    pub wi: Vec3A,
    /// Its density: per solid angle, or the discrete probability of a specular event.
    pub pdf: f32,
    /// A delta event.
    pub specular: bool,
    /// wi is on the other side of the boundary from wo.
    pub transmission: bool,
}

impl Scatter {
    /// False for the degenerate samples the walk discards (pbrt-v4's `!bs->f || bs->pdf == 0
    /// || bs->wi.z == 0`).
    #[inline]
    pub fn usable(&self) -> bool {
        !self.f.is_black() && self.pdf > 0.0 && self.wi.z != 0.0
    }
}

/// The density D_w(m) of visible normals for either side of the macro surface:
/// G1(w)·|w·m|·D(m)/|cos θw|, with m on the +z side.
#[inline]
fn visible_density(g: &Ggx, w: Vec3A, m: Vec3A) -> f32 {
    let c = w.z.abs();
    if c == 0.0 {
        return 0.0;
    }
    g.g1(w) * w.dot(m).abs() * g.d(m) / c
}

/// A dielectric interface of relative index η (below over above), smooth or GGX-rough: the
/// coating of a layered BSDF (pbrt-v4's `DielectricBxDF`). The layer lies on its −z side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interface {
    /// Index of the layer over the outside.
    pub eta: f32,
    /// GGX roughness α (below [`SMOOTH_ALPHA`], smooth).
    pub alpha: f32,
}

impl Interface {
    /// True when the interface scatters only in delta directions (smooth, or index matched).
    #[inline]
    pub(super) fn is_specular(&self) -> bool {
        self.eta == 1.0 || self.alpha < SMOOTH_ALPHA
    }

    /// The probabilities of reflection and transmission for Fresnel reflectance `r`.
    #[inline]
    fn split(r: f32, events: Events) -> (f32, f32) {
        match events {
            Events::All => (r, 1.0 - r),
            Events::Reflection => (r, 0.0),
            Events::Transmission => (0.0, 1.0 - r),
        }
    }

    /// The relative index η' seen from wo's side and the normal on that side.
    #[inline]
    fn side(&self, cos_o: f32) -> f32 {
        if cos_o > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        }
    }

    /// The generalised half vector of (wo, wi) on the +z side and η' (1 for reflection), or
    /// `None` when degenerate or when a direction sees the microfacet from behind.
    fn half_vector(&self, wo: Vec3A, wi: Vec3A) -> Option<(Vec3A, f32, bool)> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect = co * ci > 0.0;
        let etap = if reflect { 1.0 } else { self.side(co) };
        let wm = (wi * etap + wo).try_normalize()?;
        let wm = if wm.z < 0.0 { -wm } else { wm };
        if wm.dot(wi) * ci < 0.0 || wm.dot(wo) * co < 0.0 {
            return None;
        }
        Some((wm, etap, reflect))
    }

    /// f(wo, wi) of the rough interface (zero when specular): D·G·F/|4 cos θo cos θi| for
    /// reflection, D·G·(1 − F)·|wi·m wo·m| / |cos θi cos θo (wi·m + wo·m/η')²| for
    /// transmission, divided by η'² for radiance.
    pub(super) fn f(&self, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> f32 {
        if self.is_specular() {
            return 0.0;
        }
        let Some((wm, etap, reflect)) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let g = Ggx { alpha: self.alpha };
        let fr = fresnel_dielectric(wo.dot(wm), self.eta);
        if reflect {
            return g.d(wm) * g.g(wo, wi) * fr / (4.0 * wo.z * wi.z).abs();
        }
        let denom = (wi.dot(wm) + wo.dot(wm) / etap).powi(2) * wi.z * wo.z;
        let mut ft = g.d(wm) * (1.0 - fr) * g.g(wo, wi) * (wi.dot(wm) * wo.dot(wm) / denom).abs();
        if mode == TransportMode::Radiance {
            ft /= etap * etap;
        }
        ft
    }

    /// The density of [`Self::sample`] restricted to `events` (zero when specular).
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A, events: Events) -> f32 {
        if self.is_specular() {
            return 0.0;
        }
        let Some((wm, etap, reflect)) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let (pr, pt) = Self::split(fresnel_dielectric(wo.dot(wm), self.eta), events);
        if pr + pt <= 0.0 {
            return 0.0;
        }
        let dvis = visible_density(&Ggx { alpha: self.alpha }, wo, wm);
        if reflect {
            dvis / (4.0 * wo.dot(wm).abs()) * pr / (pr + pt)
        } else {
            let dwm_dwi = wi.dot(wm).abs() / (wi.dot(wm) + wo.dot(wm) / etap).powi(2);
            dvis * dwm_dwi * pt / (pr + pt)
        }
    }

    /// Reflection or refraction at a smooth interface, or at a visible microfacet normal of a
    /// rough one, chosen with `uc` by the Fresnel factor among the allowed `events`.
    pub(super) fn sample(&self, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode, events: Events) -> Option<Scatter> {
        if wo.z == 0.0 {
            return None;
        }
        if self.is_specular() {
            let (pr, pt) = Self::split(fresnel_dielectric(wo.z, self.eta), events);
            if pr + pt <= 0.0 {
                return None;
            }
            if uc < pr / (pr + pt) {
                let wi = Vec3A::new(-wo.x, -wo.y, wo.z);
                return Some(Scatter {
                    f: Spectrum::splat(pr / wi.z.abs()),
                    wi,
                    pdf: pr / (pr + pt),
                    specular: true,
                    transmission: false,
                });
            }
            let etap = self.side(wo.z);
            let n = if wo.z > 0.0 { Vec3A::Z } else { -Vec3A::Z };
            let wi = refract(wo, n, etap)?;
            let mut ft = pt / wi.z.abs();
            if mode == TransportMode::Radiance {
                ft /= etap * etap;
            }
            return Some(Scatter {
                f: Spectrum::splat(ft),
                wi,
                pdf: pt / (pr + pt),
                specular: true,
                transmission: true,
            });
        }
        let g = Ggx { alpha: self.alpha };
        // A visible normal on the +z side, whichever side wo is on.
        let wm = g.sample_visible(wo, u);
        let (pr, pt) = Self::split(fresnel_dielectric(wo.dot(wm), self.eta), events);
        if pr + pt <= 0.0 {
            return None;
        }
        let wi = if uc < pr / (pr + pt) {
            let wi = 2.0 * wo.dot(wm) * wm - wo;
            if wi.z * wo.z <= 0.0 {
                return None;
            }
            wi
        } else {
            let (n, etap) = if wo.dot(wm) >= 0.0 {
                (wm, self.eta)
            } else {
                (-wm, 1.0 / self.eta)
            };
            let wi = refract(wo, n, etap)?;
            if wi.z * wo.z >= 0.0 {
                return None;
            }
            wi
        };
        let pdf = self.pdf(wo, wi, events);
        let f = self.f(wo, wi, mode);
        (pdf > 0.0 && pdf.is_finite()).then_some(Scatter {
            f: Spectrum::splat(f),
            wi,
            pdf,
            specular: false,
            transmission: wi.z * wo.z < 0.0,
        })
    }
}

/// The opaque bottom of a layered BSDF, reflecting on the +z side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Base {
    /// Lambertian of reflectance ρ.
    Diffuse(Spectrum),
    /// A smooth or rough conductor.
    Conductor(Conductor),
}

impl Base {
    /// True when the base only reflects in the mirror direction.
    #[inline]
    pub(super) fn is_specular(&self) -> bool {
        match self {
            Base::Diffuse(_) => false,
            Base::Conductor(c) => c.is_smooth(),
        }
    }

    /// f(wo, wi) (zero for a smooth conductor).
    #[inline]
    pub(super) fn f(&self, wo: Vec3A, wi: Vec3A) -> Spectrum {
        match self {
            Base::Diffuse(r) if wo.z * wi.z > 0.0 => *r * INV_PI,
            Base::Diffuse(_) => Spectrum::ZERO,
            Base::Conductor(c) => c.eval(wo, wi),
        }
    }

    /// The density of [`Self::sample`].
    #[inline]
    pub(super) fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        match self {
            Base::Diffuse(_) if wo.z * wi.z > 0.0 => wi.z.abs() * INV_PI,
            Base::Diffuse(_) => 0.0,
            Base::Conductor(c) => c.pdf(wo, wi),
        }
    }

    /// A reflected direction: cosine-distributed, or a visible normal reflected (the mirror
    /// direction for a smooth conductor).
    pub(super) fn sample(&self, wo: Vec3A, u: Vec2) -> Option<Scatter> {
        match self {
            Base::Diffuse(r) => {
                let mut wi = square_to_cosine_hemisphere(u);
                if wo.z < 0.0 {
                    wi.z = -wi.z;
                }
                Some(Scatter {
                    f: *r * INV_PI,
                    wi,
                    pdf: wi.z.abs() * INV_PI,
                    specular: false,
                    transmission: false,
                })
            }
            Base::Conductor(c) => {
                let s = c.sample(wo, u)?;
                // The lobe returns the weight f·|cos θi|/pdf: recover f.
                let cos = s.wi.z.abs();
                (cos > 0.0).then(|| Scatter {
                    f: s.weight * (s.pdf / cos),
                    wi: s.wi,
                    pdf: s.pdf,
                    specular: s.delta,
                    transmission: false,
                })
            }
        }
    }
}
