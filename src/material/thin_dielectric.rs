//! A thin dielectric sheet (a window pane, a soap film): it reflects and transmits but never
//! bends rays, since its two faces are parallel and close (pbrt-v4 `ThinDielectricBxDF`).
//! Without a thickness the sheet's inter-reflections add incoherently, R' = R + T²R/(1 − R²);
//! with a thickness in nanometres the sheet is a film that interferes with itself (the Airy
//! sum, [`super::thin_film::sheet_reflectance`]): per wavelength in spectral renders, by
//! Belcour & Barla's spectrally integrated form in RGB renders.

use super::thin_film::{airy_reflectance_rgb, sheet_reflectance};
use super::{BsdfSample, SpecularLobe, SpecularLobes};
use crate::math::{Vec3A, Vec4};
use crate::spectrum::Spectrum;

/// A sheet of index `ior` in air, optionally of a coherent `thickness` (nm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectric {
    /// Index of the sheet.
    pub ior: f32,
    /// Thickness in nanometres for interference; `None` for an incoherent sheet.
    pub thickness: Option<f32>,
    /// The sample's wavelengths in spectral renders (`None`: RGB).
    pub lambda: Option<Vec4>,
}

impl ThinDielectric {
    /// Reflectance R' at incidence |cos θ| (per lane: channels or wavelengths).
    pub fn reflectance(&self, cos: f32) -> Spectrum {
        let cos = cos.abs().clamp(1e-6, 1.0);
        match (self.lambda, self.thickness) {
            (Some(l), _) => Spectrum::lanes(
                l.to_array()
                    .map(|l| sheet_reflectance(cos, l, self.ior, self.thickness)),
            ),
            (None, None) => Spectrum::splat(sheet_reflectance(cos, 550.0, self.ior, None)),
            (None, Some(d)) => Spectrum::from_array(airy_reflectance_rgb(cos, 1.0, self.ior, d, [1.0; 3], [0.0; 3])),
        }
    }

    /// Both delta lobes: the mirror direction with weight R', straight through with 1 − R'.
    pub fn specular(&self, wo: Vec3A) -> SpecularLobes {
        let r = self.reflectance(wo.z);
        SpecularLobes {
            reflection: Some(SpecularLobe {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: r,
            }),
            transmission: Some(SpecularLobe {
                wi: -wo,
                weight: Spectrum::ONE - r,
            }),
        }
    }

    /// Reflection with probability p = mean(R') (chosen by `uc`), else transmission; the
    /// weight is the lobe's over its probability.
    pub fn sample(&self, wo: Vec3A, uc: f32) -> Option<BsdfSample> {
        let r = self.reflectance(wo.z);
        let p = r.average().clamp(0.0, 1.0);
        if uc < p {
            Some(BsdfSample {
                wi: Vec3A::new(-wo.x, -wo.y, wo.z),
                weight: r / p,
                pdf: p,
                delta: true,
            })
        } else if p < 1.0 {
            Some(BsdfSample {
                wi: -wo,
                weight: (Spectrum::ONE - r) / (1.0 - p),
                pdf: 1.0 - p,
                delta: true,
            })
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_is_conserved_and_rays_are_not_bent() {
        for thickness in [None, Some(400.0)] {
            for lambda in [None, Some(Vec4::new(450.0, 520.0, 610.0, 700.0))] {
                let s = ThinDielectric {
                    ior: 1.33,
                    thickness,
                    lambda,
                };
                for c in [1.0f32, 0.7, 0.3, 0.05] {
                    let wo = Vec3A::new((1.0 - c * c).sqrt(), 0.0, c);
                    let l = s.specular(wo);
                    let (r, t) = (l.reflection.unwrap(), l.transmission.unwrap());
                    assert_eq!(t.wi, -wo);
                    let sum = r.weight + t.weight;
                    assert!((sum.0 - Vec4::ONE).abs().max_element() < 1e-6, "{sum:?}");
                    assert!(r.weight.0.min_element() >= 0.0 && r.weight.0.max_element() <= 1.0);
                    // Sampling is unbiased: E[weight] over uc is R' + T' per lobe.
                    let n = 1000;
                    let mut acc = Spectrum::ZERO;
                    for i in 0..n {
                        if let Some(b) = s.sample(wo, (i as f32 + 0.5) / n as f32) {
                            acc += b.weight / n as f32;
                        }
                    }
                    assert!((acc.0 - Vec4::ONE).abs().max_element() < 1e-2, "{acc:?}");
                }
            }
        }
    }

    #[test]
    fn an_incoherent_sheet_reflects_2r_over_1_plus_r_at_normal_incidence() {
        let s = ThinDielectric {
            ior: 1.5,
            thickness: None,
            lambda: None,
        };
        let r: f32 = 0.04;
        let expect = 2.0 * r / (1.0 + r);
        assert!((s.reflectance(1.0).0.x - expect).abs() < 1e-5);
    }

    #[test]
    fn a_soap_film_reflects_wavelengths_differently() {
        let s = ThinDielectric {
            ior: 1.33,
            thickness: Some(400.0),
            lambda: Some(Vec4::new(450.0, 520.0, 610.0, 700.0)),
        };
        let r = s.reflectance(1.0).0;
        assert!(r.max_element() - r.min_element() > 0.05, "{r:?}");
    }
}
