//! Sampling the light a source emits (pbrt-v4's `SampleLe`): an origin and a direction, with
//! their densities, for tracing photons from the lights.
//!
//! The photon that starts along the sample carries the flux weight
//! `Le·|cos θ| / (pdf_pos · pdf_dir)`; averaged over samples it equals the light's power, the
//! value [`super::Light::power`] gives.

use super::{AreaLight, ConstantEnvironment, DirectionalLight, EnvMap, PointLight, SpotLight};
use crate::math::{Frame, Vec2, Vec3A, PI};
use crate::sampling::square_to_uniform_sphere;
use crate::sampling::{square_to_cone, square_to_cone_pdf, square_to_cosine_hemisphere, square_to_disk_concentric};
use crate::shape::Shape;
use crate::spectrum::{Spectrum, Wavelengths};

/// A ray of light leaving a source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionSample {
    /// Where the light leaves (already offset off an emitting surface).
    pub origin: Vec3A,
    /// Unit direction of travel.
    pub dir: Vec3A,
    /// Emitted radiance (area, environment) or intensity (point, spot) or irradiance
    /// (directional) along `dir`.
    pub le: Spectrum,
    /// Density of `origin`: per unit area (area lights, the disk of lights at infinity) or 1
    /// for a fixed position.
    pub pdf_pos: f32,
    /// Density of `dir` per unit solid angle, or 1 for a fixed direction.
    pub pdf_dir: f32,
    /// |cos θ| between `dir` and the emitter's normal (1 where there is none).
    pub cos: f32,
    /// The emitting side's geometric normal (area lights), the direction of travel (lights at
    /// infinity), or zero (point and spot lights).
    pub n: Vec3A,
}

impl EmissionSample {
    /// Flux carried by a photon started along this sample: Le·|cos θ| / (pdf_pos·pdf_dir).
    #[inline]
    pub fn weight(&self) -> Spectrum {
        self.le * (self.cos / (self.pdf_pos * self.pdf_dir))
    }
}

/// The scene's bounding sphere, the disk through which lights at infinity shoot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSphere {
    /// Centre.
    pub center: Vec3A,
    /// Radius (> 0).
    pub radius: f32,
}

impl PointLight {
    /// A uniformly distributed direction from the position.
    pub fn sample_le(&self, u: Vec2, wl: &Wavelengths) -> Option<EmissionSample> {
        Some(EmissionSample {
            origin: self.position,
            dir: square_to_uniform_sphere(u),
            le: wl.emission(self.intensity, &self.spectrum),
            pdf_pos: 1.0,
            pdf_dir: 1.0 / (4.0 * PI),
            cos: 1.0,
            n: Vec3A::ZERO,
        })
    }
}

impl SpotLight {
    /// A direction uniform inside the cutoff cone, scaled by the falloff.
    pub fn sample_le(&self, u: Vec2, wl: &Wavelengths) -> Option<EmissionSample> {
        let dir = self.frame.to_world(square_to_cone(u, self.cos_cutoff));
        let s = self.falloff(dir);
        if s == 0.0 {
            return None;
        }
        Some(EmissionSample {
            origin: self.position,
            dir,
            le: wl.emission(self.intensity, &self.spectrum) * s,
            pdf_pos: 1.0,
            pdf_dir: square_to_cone_pdf(self.cos_cutoff),
            cos: 1.0,
            n: Vec3A::ZERO,
        })
    }
}

impl AreaLight {
    /// A point uniform by area on the emitter, a cosine-distributed direction about its
    /// normal (on a side chosen with `uc` when two-sided).
    pub fn sample_le(
        &self,
        shape: &Shape,
        u_pos: Vec2,
        u_dir: Vec2,
        uc: f32,
        wl: &Wavelengths,
    ) -> Option<EmissionSample> {
        let a = shape.sample_area(u_pos)?;
        if !(a.pdf_area > 0.0 && a.pdf_area.is_finite()) {
            return None;
        }
        let (n, side_pdf) = if self.two_sided {
            (if uc < 0.5 { a.n } else { -a.n }, 0.5)
        } else {
            (a.n, 1.0)
        };
        let local = square_to_cosine_hemisphere(u_dir);
        if local.z <= 0.0 {
            return None;
        }
        let dir = Frame::from_normal(n).to_world(local);
        // No intersection error bound comes with an area sample: offset by a relative 2⁻¹⁹.
        let err = Vec3A::splat(a.p.abs().max_element() * 2e-6 + 1e-7);
        Some(EmissionSample {
            origin: crate::math::offset_ray_origin(a.p, err, a.n, dir),
            dir,
            le: wl.emission(self.emission, &self.spectrum),
            pdf_pos: a.pdf_area,
            pdf_dir: local.z / PI * side_pdf,
            cos: local.z,
            n,
        })
    }
}

/// A point on the disk of radius R perpendicular to `dir`, behind the scene sphere: the
/// origin of a parallel ray that crosses the scene, with density 1/(πR²).
fn disk_origin(sphere: &SceneSphere, dir: Vec3A, u: Vec2) -> (Vec3A, f32) {
    let d = square_to_disk_concentric(u);
    let f = Frame::from_normal(dir);
    let origin = sphere.center + sphere.radius * (f.s * d.x + f.t * d.y) - dir * sphere.radius;
    (origin, 1.0 / (PI * sphere.radius * sphere.radius))
}

impl DirectionalLight {
    /// A parallel ray through the disk that covers the scene sphere.
    pub fn sample_le(&self, sphere: &SceneSphere, u: Vec2, wl: &Wavelengths) -> Option<EmissionSample> {
        let (origin, pdf_pos) = disk_origin(sphere, self.direction, u);
        Some(EmissionSample {
            origin,
            dir: self.direction,
            le: wl.emission(self.irradiance, &self.spectrum),
            pdf_pos,
            pdf_dir: 1.0,
            cos: 1.0,
            n: self.direction,
        })
    }
}

impl ConstantEnvironment {
    /// A uniformly distributed direction of arrival, then a parallel ray through the disk that
    /// covers the scene sphere.
    pub fn sample_le(
        &self,
        sphere: &SceneSphere,
        u_dir: Vec2,
        u_pos: Vec2,
        wl: &Wavelengths,
    ) -> Option<EmissionSample> {
        let dir = -square_to_uniform_sphere(u_dir);
        let (origin, pdf_pos) = disk_origin(sphere, dir, u_pos);
        Some(EmissionSample {
            origin,
            dir,
            le: self.le(wl),
            pdf_pos,
            pdf_dir: 1.0 / (4.0 * PI),
            cos: 1.0,
            n: dir,
        })
    }
}

impl EnvMap {
    /// A direction of arrival importance-sampled from the image (as for light sampling), then
    /// a parallel ray through the disk that covers the scene sphere.
    pub fn sample_le(
        &self,
        sphere: &SceneSphere,
        u_dir: Vec2,
        u_pos: Vec2,
        wl: &Wavelengths,
    ) -> Option<EmissionSample> {
        let ls = self.sample_li(u_dir, wl)?;
        if ls.pdf.is_nan() || ls.pdf <= 0.0 || ls.li.is_black() {
            return None;
        }
        let dir = -ls.wi;
        let (origin, pdf_pos) = disk_origin(sphere, dir, u_pos);
        Some(EmissionSample {
            origin,
            dir,
            le: ls.li,
            pdf_pos,
            pdf_dir: ls.pdf,
            cos: 1.0,
            n: dir,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::Light;
    use super::*;
    use crate::sampling::Rng;
    use crate::shape::{Rectangle, Sphere};
    use crate::spectrum::EmissionSpectrum;

    /// Mean photon weight over many emission samples, and its standard error, against the
    /// power the light reports.
    fn check_power(light: &Light, shapes: &[Shape]) {
        let sphere = SceneSphere {
            center: Vec3A::ZERO,
            radius: 2.0,
        };
        let mut rng = Rng::new(3, 9);
        let n = 200_000;
        let (mut s, mut s2) = (0.0f64, 0.0f64);
        let mut disk2 = 0.0f64;
        for _ in 0..n {
            let (a, b, c) = (rng.uniform2(), rng.uniform2(), rng.uniform());
            if let Some(e) = light.sample_le(shapes, &sphere, a, b, c, &Wavelengths::Rgb) {
                assert!((e.dir.length() - 1.0).abs() < 1e-4);
                if matches!(light, Light::Directional(_) | Light::Environment(_) | Light::EnvMap(_)) {
                    // From the disk of radius R at distance R before the centre, across it.
                    let v = e.origin - sphere.center;
                    let along = v.dot(e.dir);
                    assert!((along + sphere.radius).abs() < 1e-4, "{along}");
                    let off2 = (v - along * e.dir).length_squared();
                    assert!(off2 <= sphere.radius * sphere.radius * (1.0 + 1e-5), "{off2}");
                    disk2 += off2 as f64;
                }
                let w = e.weight().0.x as f64;
                s += w;
                s2 += w * w;
            }
        }
        if disk2 > 0.0 {
            // Uniform over the disk: E[r²] = R²/2.
            let r2 = (sphere.radius * sphere.radius) as f64;
            assert!((disk2 / n as f64 - r2 / 2.0).abs() < 0.01 * r2, "{}", disk2 / n as f64);
        }
        let m = s / n as f64;
        let se = ((s2 / n as f64 - m * m).max(0.0) / n as f64).sqrt();
        let p = match light {
            // `EnvMap::power` averages the pixels, but `le` interpolates them bilinearly: the
            // emitted flux is π R² ∫ le dω, here by uniform sampling of the sphere.
            Light::EnvMap(e) => {
                let mut r = Rng::new(4, 4);
                let k = 400_000;
                let sum: f64 = (0..k)
                    .map(|_| e.le_rgb(square_to_uniform_sphere(r.uniform2())).0.x as f64)
                    .sum();
                sum / k as f64 * 4.0 * std::f64::consts::PI * (PI * sphere.radius * sphere.radius) as f64
            }
            _ => light.power(shapes, sphere.radius).0.x as f64,
        };
        assert!(
            (m - p).abs() < 5.0 * se + 1e-4 * p,
            "{light:?}: {m} ± {se} vs power {p}"
        );
    }

    /// An 8 × 4 environment image, bright in one pixel and dim elsewhere.
    fn envmap() -> EnvMap {
        let mut pixels = vec![[0.1f32, 0.1, 0.1]; 32];
        pixels[10] = [3.0, 3.0, 3.0];
        let image = crate::image::Image {
            width: 8,
            height: 4,
            pixels,
        };
        EnvMap::new(std::sync::Arc::new(image), 1.0, crate::math::Transform::IDENTITY).unwrap()
    }

    /// A 4 × 4 equal-area environment image, bright in one pixel and dim elsewhere.
    fn envmap_equal_area() -> EnvMap {
        let mut pixels = vec![[0.1f32, 0.1, 0.1]; 16];
        pixels[6] = [3.0, 3.0, 3.0];
        let image = crate::image::Image {
            width: 4,
            height: 4,
            pixels,
        };
        let to_world = crate::math::Transform::IDENTITY;
        EnvMap::with_mapping(
            std::sync::Arc::new(image),
            1.0,
            to_world,
            super::super::EnvMapping::EqualArea,
        )
        .unwrap()
    }

    #[test]
    fn emitted_flux_matches_power() {
        let rect = Shape::Rectangle(
            Rectangle::from_edges(Vec3A::new(0.0, 0.0, 1.0), Vec3A::X * 0.5, Vec3A::Y, -Vec3A::Z).unwrap(),
        );
        let sphere = Shape::Sphere(Sphere {
            center: Vec3A::ZERO,
            radius: 0.3,
        });
        let shapes = [rect, sphere];
        let spot = SpotLight {
            position: Vec3A::ZERO,
            frame: Frame::from_normal(Vec3A::new(0.0, 0.6, 0.8)),
            intensity: Spectrum::splat(2.0),
            spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            cos_cutoff: 0.7,
            cos_falloff_start: 0.9,
        };
        for light in [
            Light::Point(PointLight {
                position: Vec3A::ONE,
                intensity: Spectrum::splat(3.0),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            }),
            Light::Spot(spot),
            Light::Area(AreaLight {
                prim: 0,
                emission: Spectrum::splat(1.5),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
                two_sided: false,
            }),
            Light::Area(AreaLight {
                prim: 1,
                emission: Spectrum::splat(1.5),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
                two_sided: true,
            }),
            Light::Directional(DirectionalLight {
                direction: Vec3A::new(0.0, 0.0, -1.0),
                irradiance: Spectrum::splat(0.7),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            }),
            Light::Environment(ConstantEnvironment {
                radiance: Spectrum::splat(0.2),
                spectrum: EmissionSpectrum::from_rgb(Spectrum::ONE),
            }),
            Light::EnvMap(envmap()),
            Light::EnvMap(envmap_equal_area()),
        ] {
            check_power(&light, &shapes);
        }
    }
}
