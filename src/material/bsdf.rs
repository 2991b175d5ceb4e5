//! The BSDF at a hit: one lobe or a blend of two, with plain (untextured) parameters.

use super::*;

/// One scattering lobe with its parameters resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lobe {
    /// Lambertian.
    Diffuse(Diffuse),
    /// Modified Phong.
    Phong(Phong),
    /// Perfect mirror.
    Mirror(Mirror),
    /// Smooth dielectric.
    Dielectric(Dielectric),
    /// Rough dielectric.
    RoughDielectric(RoughDielectric),
    /// Conductor (smooth or rough).
    Conductor(Conductor),
    /// Coated diffuse.
    Plastic(Plastic),
    /// Thin sheet (delta reflection and straight transmission).
    ThinDielectric(ThinDielectric),
    /// A coating over a diffuse or metal base, by a random walk (`coated_diffuse`,
    /// `coated_conductor`).
    Layered(Layered),
}

impl Lobe {
    /// f(wo, wi) of the non-delta part.
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> Spectrum {
        match self {
            Lobe::Diffuse(l) => l.eval(wo, wi),
            Lobe::Phong(l) => l.eval(wo, wi),
            Lobe::Mirror(_) | Lobe::Dielectric(_) | Lobe::ThinDielectric(_) => Spectrum::ZERO,
            Lobe::RoughDielectric(l) => l.eval(wo, wi, mode),
            Lobe::Conductor(l) => l.eval(wo, wi),
            Lobe::Plastic(l) => l.eval(wo, wi),
            Lobe::Layered(l) => l.eval(wo, wi, mode),
        }
    }

    /// Solid-angle pdf of sampling wi (non-delta part).
    #[inline]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        match self {
            Lobe::Diffuse(l) => l.pdf(wo, wi),
            Lobe::Phong(l) => l.pdf(wo, wi),
            Lobe::Mirror(_) | Lobe::Dielectric(_) | Lobe::ThinDielectric(_) => 0.0,
            Lobe::RoughDielectric(l) => l.pdf(wo, wi),
            Lobe::Conductor(l) => l.pdf(wo, wi),
            Lobe::Plastic(l) => l.pdf(wo, wi),
            Lobe::Layered(l) => l.pdf(wo, wi),
        }
    }

    /// Samples wi.
    #[inline]
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        match self {
            Lobe::Diffuse(l) => l.sample(wo, u),
            Lobe::Phong(l) => l.sample(wo, uc, u),
            Lobe::Mirror(l) => l.sample(wo),
            Lobe::Dielectric(l) => l.sample(wo, uc, mode),
            Lobe::RoughDielectric(l) => l.sample(wo, uc, u, mode),
            Lobe::Conductor(l) => l.sample(wo, u),
            Lobe::Plastic(l) => l.sample(wo, uc, u),
            Lobe::ThinDielectric(l) => l.sample(wo, uc),
            Lobe::Layered(l) => l.sample(wo, uc, u, mode),
        }
    }

    /// True when `sample` reads its `uc` argument: a choice between reflection and refraction
    /// (dielectrics), between lobes (Phong, plastic); Lambert, mirrors and conductors do not.
    #[inline]
    pub fn uses_uc(&self) -> bool {
        matches!(
            self,
            Lobe::Phong(_)
                | Lobe::Dielectric(_)
                | Lobe::RoughDielectric(_)
                | Lobe::Plastic(_)
                | Lobe::ThinDielectric(_)
                | Lobe::Layered(_)
        )
    }

    /// True when every sample is a delta.
    #[inline]
    pub fn is_delta(&self) -> bool {
        match self {
            Lobe::Mirror(_) | Lobe::Dielectric(_) | Lobe::ThinDielectric(_) => true,
            Lobe::Conductor(c) => c.is_smooth(),
            Lobe::Layered(l) => l.is_delta(),
            _ => false,
        }
    }

    /// Delta directions for Whitted ray tracing (smooth conductors and the smooth coating of
    /// plastic included, by their Fresnel factor at wo).
    pub fn specular(&self, wo: Vec3A, mode: TransportMode) -> SpecularLobes {
        let mirror = |w: Spectrum| SpecularLobes {
            reflection: Some(SpecularLobe {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: w,
            }),
            transmission: None,
        };
        match self {
            Lobe::Mirror(l) => l.specular(wo),
            Lobe::Dielectric(l) => l.specular(wo, mode),
            Lobe::ThinDielectric(l) => l.specular(wo),
            Lobe::Conductor(c) if c.is_smooth() => mirror(c.fresnel(wo.z)),
            Lobe::Plastic(p) if p.alpha < SMOOTH_ALPHA => mirror(p.fresnel(wo.z.abs())),
            Lobe::Layered(l) => l.specular(wo),
            _ => SpecularLobes::default(),
        }
    }

    /// A rough measure of the lobe's colour, for the `albedo` view.
    pub fn albedo(&self) -> Spectrum {
        match self {
            Lobe::Diffuse(l) => l.reflectance,
            Lobe::Phong(l) => l.diffuse + l.specular,
            Lobe::Mirror(l) => l.reflectance,
            Lobe::Dielectric(_) | Lobe::RoughDielectric(_) | Lobe::ThinDielectric(_) => Spectrum::ONE,
            Lobe::Conductor(c) => c.fresnel(1.0),
            Lobe::Plastic(p) => p.diffuse,
            Lobe::Layered(l) => l.albedo(),
        }
    }

    /// The lobe's diffuse (Lambertian) reflectance, what radiosity solves with: ρ for
    /// `diffuse`, k_d for Phong, and for plastic the base seen through its coating,
    /// ρ·(1 − F̄)² / (η²·(1 − ρ·F̄_int)) with F̄ the diffuse Fresnel reflectance; zero for
    /// mirrors, glass and metals. A coated diffuse base counts as plastic of the same index
    /// (its slab's absorption and scattering ignored), a coated metal as a metal.
    pub fn diffuse_albedo(&self) -> Spectrum {
        match self {
            Lobe::Diffuse(l) => l.reflectance,
            Lobe::Phong(l) => l.diffuse,
            Lobe::Plastic(p) => {
                let t = 1.0 - super::fresnel_diffuse_reflectance(p.eta);
                Spectrum((p.diffuse.0 * (t * t / (p.eta * p.eta))) / (1.0 - p.diffuse.0 * p.fdr_internal))
            }
            Lobe::Layered(l) => match l.base {
                super::layered::Base::Diffuse(rho) => {
                    let eta = l.interface.eta;
                    let t = 1.0 - super::fresnel_diffuse_reflectance(eta);
                    let fdr = super::fresnel_diffuse_reflectance(1.0 / eta);
                    Spectrum((rho.0 * (t * t / (eta * eta))) / (1.0 - rho.0 * fdr))
                }
                super::layered::Base::Conductor(_) => Spectrum::ZERO,
            },
            _ => Spectrum::ZERO,
        }
    }
}

/// The BSDF at a surface point: (1 − w)·a + w·b, or just a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bsdf {
    /// First lobe.
    pub a: Lobe,
    /// Second lobe and its weight.
    pub b: Option<(Lobe, f32)>,
}

impl Bsdf {
    /// A single lobe.
    pub fn single(a: Lobe) -> Self {
        Self { a, b: None }
    }

    /// f(wo, wi) of the non-delta parts.
    #[inline]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A, mode: TransportMode) -> Spectrum {
        match &self.b {
            None => self.a.eval(wo, wi, mode),
            Some((b, w)) => self.a.eval(wo, wi, mode) * (1.0 - w) + b.eval(wo, wi, mode) * *w,
        }
    }

    /// Solid-angle pdf of the non-delta parts.
    #[inline]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        match &self.b {
            None => self.a.pdf(wo, wi),
            Some((b, w)) => self.a.pdf(wo, wi) * (1.0 - w) + b.pdf(wo, wi) * w,
        }
    }

    /// Samples a lobe with `uc` (remapped for reuse), then a direction from it; for blends,
    /// non-delta samples are weighted by the whole mixture's value and pdf.
    pub fn sample(&self, wo: Vec3A, uc: f32, u: Vec2, mode: TransportMode) -> Option<BsdfSample> {
        let Some((b, w)) = &self.b else {
            return self.a.sample(wo, uc, u, mode);
        };
        let (first, uc) = if uc < *w {
            (false, uc / w)
        } else {
            (true, (uc - w) / (1.0 - w))
        };
        let chosen = if first { &self.a } else { b };
        let p_choose = if first { 1.0 - w } else { *w };
        let s = chosen.sample(wo, uc.min(1.0 - f32::EPSILON), u, mode)?;
        if s.delta {
            return Some(BsdfSample {
                pdf: s.pdf * p_choose,
                ..s
            });
        }
        let pdf = self.pdf(wo, s.wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            weight: self.eval(wo, s.wi, mode) * (s.wi.z.abs() / pdf),
            pdf,
            ..s
        })
    }

    /// True when `sample` reads its `uc` argument (a blend always does, to choose its lobe), so
    /// that a sampler need not compute that dimension otherwise.
    #[inline]
    pub fn uses_uc(&self) -> bool {
        self.b.is_some() || self.a.uses_uc()
    }

    /// True when the BSDF has a non-delta part (so light sampling can reach it).
    #[inline]
    pub fn has_smooth_part(&self) -> bool {
        !self.a.is_delta() || self.b.as_ref().is_some_and(|(b, _)| !b.is_delta())
    }

    /// True when every sample is a delta.
    #[inline]
    pub fn is_delta(&self) -> bool {
        !self.has_smooth_part()
    }

    /// Delta directions for Whitted ray tracing, blended lobes scaled by their weights.
    pub fn specular(&self, wo: Vec3A, mode: TransportMode) -> SpecularLobes {
        let Some((b, w)) = &self.b else {
            return self.a.specular(wo, mode);
        };
        let (la, lb) = (self.a.specular(wo, mode), b.specular(wo, mode));
        let scale = |l: Option<SpecularLobe>, s: f32| {
            l.map(|l| SpecularLobe {
                weight: l.weight * s,
                ..l
            })
        };
        let add = |x: Option<SpecularLobe>, y: Option<SpecularLobe>| match (x, y) {
            (Some(x), Some(y)) => Some(SpecularLobe {
                weight: x.weight + y.weight,
                ..x
            }),
            (x, None) => x,
            (None, y) => y,
        };
        SpecularLobes {
            reflection: add(scale(la.reflection, 1.0 - w), scale(lb.reflection, *w)),
            transmission: add(scale(la.transmission, 1.0 - w), scale(lb.transmission, *w)),
        }
    }

    /// Colour for the `albedo` view.
    pub fn albedo(&self) -> Spectrum {
        match &self.b {
            None => self.a.albedo(),
            Some((b, w)) => self.a.albedo() * (1.0 - w) + b.albedo() * *w,
        }
    }

    /// The diffuse reflectance radiosity solves with ([`Lobe::diffuse_albedo`]), blends
    /// weighted.
    pub fn diffuse_albedo(&self) -> Spectrum {
        match &self.b {
            None => self.a.diffuse_albedo(),
            Some((b, w)) => self.a.diffuse_albedo() * (1.0 - w) + b.diffuse_albedo() * *w,
        }
    }
}
