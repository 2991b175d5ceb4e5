//! Microfacet distributions with Smith masking and visible-normal sampling, in the local frame
//! (z = macro normal); α is the roughness as in Mitsuba:
//!
//! - GGX / Trowbridge–Reitz (Walter et al. 2007), sampled as in Heitz 2018, "Sampling the GGX
//!   Distribution of Visible Normals";
//! - Beckmann (Walter et al. 2007), sampled by the visible slopes of Heitz & d'Eon 2014,
//!   "Importance Sampling Microfacet-Based BSDFs using the Distribution of Visible Normals".
//!
//! [`Microfacet`] is either, for the materials that offer both (Mitsuba's default is Beckmann).

use crate::math::{erf_inv, erfc_positive, one_plus_erf, Vec2, Vec3A, FRAC_1_SQRT_PI, PI};

/// Isotropic GGX distribution of roughness α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    /// Roughness α (the distribution's width; 0 is a perfect mirror).
    pub alpha: f32,
}

/// Below this roughness a surface is treated as perfectly smooth (delta lobes).
pub const SMOOTH_ALPHA: f32 = 1e-3;

impl Ggx {
    /// D(m) = 1 / (π α² cos⁴θm (1 + tan²θm / α²)²) for m above the macro surface, 0 below.
    #[inline]
    pub fn d(&self, m: Vec3A) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let cos2 = m.z * m.z;
        let a2 = self.alpha * self.alpha;
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        let e = 1.0 + tan2 / a2;
        1.0 / (PI * a2 * cos2 * cos2 * e * e)
    }

    /// Smith Λ(w) = (−1 + √(1 + α² tan²θ)) / 2.
    #[inline]
    pub fn lambda(&self, w: Vec3A) -> f32 {
        let cos2 = w.z * w.z;
        if cos2 <= 0.0 {
            return f32::INFINITY;
        }
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        0.5 * (-1.0 + (1.0 + self.alpha * self.alpha * tan2).sqrt())
    }

    /// Masking G1(w) ([`Microfacet::g1`]).
    #[inline]
    pub fn g1(&self, w: Vec3A) -> f32 {
        Microfacet::Ggx(*self).g1(w)
    }

    /// Height-correlated masking-shadowing G(wo, wi) ([`Microfacet::g`]).
    #[inline]
    pub fn g(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        Microfacet::Ggx(*self).g(wo, wi)
    }

    /// Density of visible normals seen from w ([`Microfacet::d_visible`]).
    #[inline]
    pub fn d_visible(&self, w: Vec3A, m: Vec3A) -> f32 {
        Microfacet::Ggx(*self).d_visible(w, m)
    }

    /// A visible normal from w (on w's side of the macro surface) for the uniform sample u.
    pub fn sample_visible(&self, w: Vec3A, u: Vec2) -> Vec3A {
        // Stretch to the hemisphere configuration, sample a disk section, unstretch.
        let mut wh = Vec3A::new(self.alpha * w.x, self.alpha * w.y, w.z).normalize();
        if wh.z < 0.0 {
            wh = -wh;
        }
        let t1 = if wh.z < 0.99999 {
            Vec3A::Z.cross(wh).normalize()
        } else {
            Vec3A::X
        };
        let t2 = wh.cross(t1);
        let r = u.x.sqrt();
        let phi = 2.0 * PI * u.y;
        let (mut px, py) = (r * phi.cos(), r * phi.sin());
        let h = (1.0 - px * px).max(0.0).sqrt();
        let s = 0.5 * (1.0 + wh.z);
        let py = (1.0 - s) * h + s * py;
        let pz = (1.0 - px * px - py * py).max(0.0).sqrt();
        if !px.is_finite() {
            px = 0.0;
        }
        let nh = px * t1 + py * t2 + pz * wh;
        Vec3A::new(self.alpha * nh.x, self.alpha * nh.y, nh.z.max(1e-6)).normalize()
    }
}

/// Which microfacet distribution a rough material uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Distribution {
    /// GGX / Trowbridge–Reitz (long tails).
    #[default]
    Ggx,
    /// Beckmann (Gaussian slopes).
    Beckmann,
}

/// Isotropic Beckmann distribution of roughness α: slopes normally distributed with
/// variance α²/2 per axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beckmann {
    /// Roughness α (the RMS slope; 0 is a perfect mirror).
    pub alpha: f32,
}

impl Beckmann {
    /// D(m) = exp(−tan²θm/α²) / (π α² cos⁴θm) for m above the macro surface, 0 below.
    #[inline]
    pub fn d(&self, m: Vec3A) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let cos2 = m.z * m.z;
        let a2 = self.alpha * self.alpha;
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        (-tan2 / a2).exp() / (PI * a2 * cos2 * cos2)
    }

    /// Smith Λ(w) = (e^(−a²)/(a√π) − erfc(a)) / 2 with a = 1/(α tan θ).
    #[inline]
    pub fn lambda(&self, w: Vec3A) -> f32 {
        let cos2 = w.z * w.z;
        if cos2 <= 0.0 {
            return f32::INFINITY;
        }
        let tan = ((1.0 - cos2).max(0.0) / cos2).sqrt();
        if tan == 0.0 {
            return 0.0;
        }
        let a = 1.0 / (self.alpha * tan);
        if a > 8.0 {
            return 0.0;
        }
        (0.5 * ((-a * a).exp() * FRAC_1_SQRT_PI / a - erfc_positive(a))).max(0.0)
    }

    /// A visible normal from w (on w's side of the macro surface) for the uniform sample u:
    /// in the configuration stretched to α = 1, the slope x̃ along w's azimuth has the density
    /// ∝ (cot θ − x̃)·e^(−x̃²) for x̃ < cot θ, whose CDF F(x̃) ∝ cot θ·(√π/2)(1 + erf x̃) +
    /// e^(−x̃²)/2 is inverted by safeguarded Newton steps; the slope across it is Gaussian.
    pub fn sample_visible(&self, w: Vec3A, u: Vec2) -> Vec3A {
        let mut ws = Vec3A::new(self.alpha * w.x, self.alpha * w.y, w.z).normalize();
        if ws.z < 0.0 {
            ws = -ws;
        }
        let sin = (ws.x * ws.x + ws.y * ws.y).sqrt();
        let (sx, sy) = if sin < 1e-4 {
            // Normal incidence: the visible slopes are the slopes.
            (erf_inv(2.0 * u.x - 1.0), erf_inv(2.0 * u.y - 1.0))
        } else {
            let cot = ws.z / sin;
            let half_sqrt_pi = 0.5 / FRAC_1_SQRT_PI;
            let cdf = |x: f32| cot * half_sqrt_pi * one_plus_erf(x) + 0.5 * (-x * x).exp();
            let hi_x = cot.min(6.0);
            let total = cdf(hi_x);
            let target = u.x.clamp(1e-7, 1.0 - 1e-7) * total;
            let (mut lo, mut hi) = (-6.0f32, hi_x);
            let mut x = erf_inv(2.0 * u.x - 1.0).clamp(lo, hi);
            for _ in 0..40 {
                let f = cdf(x) - target;
                if f.abs() <= 1e-6 * total {
                    break;
                }
                if f > 0.0 {
                    hi = x;
                } else {
                    lo = x;
                }
                let slope = (cot - x) * (-x * x).exp();
                let next = x - f / slope;
                x = if slope > 0.0 && next > lo && next < hi {
                    next
                } else {
                    0.5 * (lo + hi)
                };
            }
            let y = erf_inv(2.0 * u.y - 1.0);
            // Rotate from w's azimuth back to the frame.
            let (c, s) = (ws.x / sin, ws.y / sin);
            (c * x - s * y, s * x + c * y)
        };
        Vec3A::new(-self.alpha * sx, -self.alpha * sy, 1.0).normalize()
    }
}

/// A rough material's distribution and roughness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Microfacet {
    /// GGX.
    Ggx(Ggx),
    /// Beckmann.
    Beckmann(Beckmann),
}

impl Microfacet {
    /// The distribution `d` of roughness `alpha`.
    #[inline]
    pub fn new(d: Distribution, alpha: f32) -> Self {
        match d {
            Distribution::Ggx => Microfacet::Ggx(Ggx { alpha }),
            Distribution::Beckmann => Microfacet::Beckmann(Beckmann { alpha }),
        }
    }

    /// D(m).
    #[inline]
    pub fn d(&self, m: Vec3A) -> f32 {
        match self {
            Microfacet::Ggx(g) => g.d(m),
            Microfacet::Beckmann(b) => b.d(m),
        }
    }

    /// Smith Λ(w).
    #[inline]
    pub fn lambda(&self, w: Vec3A) -> f32 {
        match self {
            Microfacet::Ggx(g) => g.lambda(w),
            Microfacet::Beckmann(b) => b.lambda(w),
        }
    }

    /// Masking G1(w) = 1 / (1 + Λ(w)).
    #[inline]
    pub fn g1(&self, w: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking-shadowing G(wo, wi) = 1 / (1 + Λ(wo) + Λ(wi)).
    #[inline]
    pub fn g(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Density of visible normals seen from w: D_w(m) = G1(w)·max(0, w·m)·D(m)/|cos θw|.
    #[inline]
    pub fn d_visible(&self, w: Vec3A, m: Vec3A) -> f32 {
        let c = w.z.abs();
        if c == 0.0 {
            return 0.0;
        }
        self.g1(w) * w.dot(m).max(0.0) * self.d(m) / c
    }

    /// A visible normal from w for the uniform sample u.
    #[inline]
    pub fn sample_visible(&self, w: Vec3A, u: Vec2) -> Vec3A {
        match self {
            Microfacet::Ggx(g) => g.sample_visible(w, u),
            Microfacet::Beckmann(b) => b.sample_visible(w, u),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{square_to_uniform_sphere, Rng};

    #[test]
    fn projected_area_is_one_and_visible_normals_integrate_to_one() {
        for (alpha, d) in [0.05f32, 0.3, 0.8]
            .into_iter()
            .flat_map(|a| [(a, Distribution::Ggx), (a, Distribution::Beckmann)])
        {
            let g = Microfacet::new(d, alpha);
            let mut rng = Rng::new(3, alpha.to_bits() as u64);
            let n = 400_000;
            let wo = Vec3A::new(0.5, 0.1, 0.7).normalize();
            let (mut proj, mut vis) = (0.0f64, 0.0f64);
            for _ in 0..n {
                let m = square_to_uniform_sphere(rng.uniform2());
                let w = 4.0 * PI as f64;
                proj += (g.d(m) * m.z.max(0.0)) as f64 * w;
                vis += g.d_visible(wo, m) as f64 * w;
            }
            // ∫ D(m) cos θm dm = 1 and ∫ D_wo(m) dm = 1 (loose: the narrow lobes are noisy).
            let tol = if alpha < 0.1 { 0.2 } else { 0.03 };
            assert!(
                ((proj / n as f64) - 1.0).abs() < tol,
                "{d:?} α {alpha}: ∫D cos = {}",
                proj / n as f64
            );
            assert!(
                ((vis / n as f64) - 1.0).abs() < tol,
                "{d:?} α {alpha}: ∫D_wo = {}",
                vis / n as f64
            );
        }
    }

    #[test]
    fn beckmann_visible_normals_follow_their_density() {
        // A χ² test of sampled normals against D_wo, from normal to grazing incidence, over a
        // grid in (r, φ) with r = 1 − exp(−tan²θm/α²), in which D(m) cos θm dm = dr dφ/2π:
        // the expected count of a cell is ∫ D_wo/(D cos θm) dr dφ/2π, a smooth integrand.
        use crate::sampling::Rng;
        let (nr, np) = (16usize, 16usize);
        for alpha in [0.1f32, 0.4, 1.0] {
            let b = Microfacet::new(Distribution::Beckmann, alpha);
            let to_m = |r: f32, phi: f32| {
                let tan2 = -alpha * alpha * (1.0 - r).max(1e-30).ln();
                let ct = 1.0 / (1.0 + tan2).sqrt();
                let st = (1.0 - ct * ct).max(0.0).sqrt();
                Vec3A::new(st * phi.cos(), st * phi.sin(), ct)
            };
            for theta in [0.0f32, 0.6, 1.2, 1.5] {
                let w = Vec3A::new(theta.sin(), 0.0, theta.cos());
                let n = 200_000;
                let mut hist = vec![0.0f64; nr * np];
                let mut rng = Rng::new(9, (alpha.to_bits() as u64) << 8 | theta.to_bits() as u64);
                for _ in 0..n {
                    let m = b.sample_visible(w, rng.uniform2());
                    assert!(m.is_finite() && m.z > 0.0, "{m}");
                    let tan2 = (1.0 - m.z * m.z).max(0.0) / (m.z * m.z);
                    let r = 1.0 - (-tan2 / (alpha * alpha)).exp();
                    let i = ((r * nr as f32) as usize).min(nr - 1);
                    let phi = m.y.atan2(m.x).rem_euclid(2.0 * PI);
                    let j = ((phi / (2.0 * PI) * np as f32) as usize).min(np - 1);
                    hist[i * np + j] += 1.0;
                }
                let (fr, fp) = (16usize, 16usize);
                let mut chi2 = 0.0;
                let mut cells = 0;
                for i in 0..nr {
                    for j in 0..np {
                        let mut e = 0.0f64;
                        for a in 0..fr {
                            for c in 0..fp {
                                let r = (i as f32 + (a as f32 + 0.5) / fr as f32) / nr as f32;
                                let ph = (j as f32 + (c as f32 + 0.5) / fp as f32) / np as f32 * 2.0 * PI;
                                let m = to_m(r, ph);
                                let dc = b.d(m) * m.z;
                                if dc > 0.0 {
                                    e += (b.d_visible(w, m) / dc) as f64;
                                }
                            }
                        }
                        let e = e / (nr * np * fr * fp) as f64 * n as f64;
                        if e > 20.0 {
                            let o = hist[i * np + j];
                            chi2 += (o - e) * (o - e) / e;
                            cells += 1;
                        }
                    }
                }
                // χ² over `cells` − 1 degrees of freedom: mean dof, sd √(2 dof); 5 sd.
                assert!(cells > 20, "α {alpha} θ {theta}: {cells} cells");
                let dof = (cells - 1) as f64;
                assert!(
                    chi2 < dof + 5.0 * (2.0 * dof).sqrt() + 10.0,
                    "α {alpha} θ {theta}: χ² {chi2:.1} over {cells} cells"
                );
            }
        }
    }
}
