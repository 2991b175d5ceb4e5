//! What bidirectional methods ask of a light beyond sampling it: the densities with which
//! [`Light::sample_le`] would have produced a given ray (pbrt-v3 `Light::Pdf_Le`), so that a
//! path found from the camera side can be weighed against the same path traced from the
//! light (Veach 1997 §10.2).

use super::{Light, SceneSphere};
use crate::math::{Vec3A, PI};
use crate::sampling::square_to_cone_pdf;
use crate::shape::Shape;

impl Light {
    /// Densities of [`Light::sample_le`] for light leaving the point of this light with
    /// geometric normal `n` (area lights) in the unit direction `dir`: (per unit area of the
    /// origin, per unit solid angle of the direction). Positions of point and spot lights and
    /// directions of directional lights are deltas, given as 0 (pbrt's convention: a strategy
    /// that would have to hit them has density 0). Lights at infinity: the disk through which
    /// they shoot for the position, and for `dir` (of travel) the density of the direction of
    /// arrival `-dir`.
    pub fn pdf_le(&self, shapes: &[Shape], sphere: &SceneSphere, n: Vec3A, dir: Vec3A) -> (f32, f32) {
        let disk = 1.0 / (PI * sphere.radius * sphere.radius);
        match self {
            Light::Point(_) => (0.0, 1.0 / (4.0 * PI)),
            Light::Spot(l) => {
                let inside = dir.dot(l.frame.n) > l.cos_cutoff;
                (0.0, if inside { square_to_cone_pdf(l.cos_cutoff) } else { 0.0 })
            }
            Light::Area(l) => {
                let area = shapes[l.prim as usize].area();
                if !(area > 0.0 && area.is_finite()) {
                    return (0.0, 0.0);
                }
                let cos = n.dot(dir);
                let pdf_dir = if l.two_sided {
                    0.5 * cos.abs() / PI
                } else {
                    cos.max(0.0) / PI
                };
                (1.0 / area, pdf_dir)
            }
            Light::Directional(_) => (disk, 0.0),
            Light::Environment(l) => (disk, l.pdf_li()),
            Light::EnvMap(l) => (disk, l.pdf_li(-dir)),
        }
    }

    /// True for lights at infinity (directional and environment lights), whose light paths
    /// start on the disk that covers the scene.
    #[inline]
    pub fn is_infinite(&self) -> bool {
        matches!(self, Light::Directional(_) | Light::Environment(_) | Light::EnvMap(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::AreaLight;
    use crate::math::Vec2;
    use crate::sampling::Rng;
    use crate::shape::Rectangle;
    use crate::spectrum::{EmissionSpectrum, Spectrum, Wavelengths};

    /// `pdf_le` returns the densities `sample_le` reports for its own samples.
    #[test]
    fn emission_densities_match_the_samples() {
        let shapes = vec![Shape::Rectangle(
            Rectangle::new(&crate::math::Transform::IDENTITY).unwrap(),
        )];
        let sphere = SceneSphere {
            center: Vec3A::ZERO,
            radius: 3.0,
        };
        let area = |two_sided| {
            Light::Area(AreaLight {
                prim: 0,
                emission: Spectrum::splat(1.0),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
                two_sided,
            })
        };
        let env = Light::Environment(crate::light::ConstantEnvironment {
            radiance: Spectrum::splat(1.0),
            spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
        });
        let mut rng = Rng::new(4, 4);
        for light in [area(false), area(true), env] {
            for _ in 0..200 {
                let (a, b, c): (Vec2, Vec2, f32) = (rng.uniform2(), rng.uniform2(), rng.uniform());
                let Some(e) = light.sample_le(&shapes, &sphere, a, b, c, &Wavelengths::Rgb) else {
                    continue;
                };
                let n = if light.is_infinite() { e.dir } else { Vec3A::Z };
                let (pos, dir) = light.pdf_le(&shapes, &sphere, n, e.dir);
                assert!((pos - e.pdf_pos).abs() <= 1e-5 * e.pdf_pos, "{pos} {}", e.pdf_pos);
                assert!((dir - e.pdf_dir).abs() <= 1e-4 * e.pdf_dir, "{dir} {}", e.pdf_dir);
            }
        }
    }
}
