//! Environment maps: radiance at infinity from a latitude–longitude image (+y up, Mitsuba's
//! parameterisation u = ½ + atan2(x, −z)/2π, v = acos(y)/π), importance-sampled by a 2-D
//! distribution over its pixels weighted by luminance × sin θ (pbrt-v4 §12.5.2).

use super::LightSample;
use crate::image::Image;
use crate::math::{Transform, Vec2, Vec3A, PI};
use crate::sampling::Distribution2D;
use crate::spectrum::{Spectrum, Wavelengths};
use std::sync::Arc;

/// A lat-long environment map.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMap {
    /// The image (linear RGB).
    pub image: Arc<Image>,
    /// Radiance scale.
    pub scale: f32,
    /// Map → world rotation.
    pub to_world: Transform,
    /// Pixel distribution for importance sampling.
    pub distribution: Arc<Distribution2D>,
}

/// (u, v) of a local direction.
#[inline]
pub fn direction_to_uv(d: Vec3A) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u.rem_euclid(1.0), v)
}

/// The local direction of (u, v).
#[inline]
pub fn uv_to_direction(uv: Vec2) -> Vec3A {
    let (phi, theta) = ((uv.x - 0.5) * 2.0 * PI, uv.y * PI);
    let st = theta.sin();
    Vec3A::new(st * phi.sin(), theta.cos(), -st * phi.cos())
}

impl EnvMap {
    /// Builds the sampling distribution of `image`; `None` when the map is black.
    pub fn new(image: Arc<Image>, scale: f32, to_world: Transform) -> Option<Self> {
        let (w, h) = (image.width as usize, image.height as usize);
        let weights: Vec<f32> = (0..h)
            .flat_map(|y| {
                let sin = (PI * (y as f32 + 0.5) / h as f32).sin();
                let img = &image;
                (0..w).map(move |x| {
                    let p = img.pixels[y * w + x];
                    (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]).max(0.0) * sin
                })
            })
            .collect();
        let distribution = Arc::new(Distribution2D::new(&weights, w, h)?);
        Some(Self {
            image,
            scale,
            to_world,
            distribution,
        })
    }

    /// Radiance arriving from world direction `d` (pointing away from the scene), as a sample
    /// value (texels upsampled as illuminants in spectral mode).
    #[inline]
    pub fn le(&self, d: Vec3A, wl: &Wavelengths) -> Spectrum {
        wl.illuminant(self.le_rgb(d))
    }

    /// Linear RGB radiance arriving from world direction `d`.
    #[inline]
    pub fn le_rgb(&self, d: Vec3A) -> Spectrum {
        let local = self.to_world.inv.transform_vector3a(d).normalize_or_zero();
        let uv = direction_to_uv(local);
        let p = self
            .image
            .bilinear(uv.x * self.image.width as f32, uv.y * self.image.height as f32, true);
        Spectrum::from_array(p) * self.scale
    }

    /// A direction by the pixel distribution; pdf_ω = pdf_uv / (2π² sin θ).
    pub fn sample_li(&self, u: Vec2, wl: &Wavelengths) -> Option<LightSample> {
        let (uv, pdf_uv) = self.distribution.sample(u);
        let sin = (uv.y * PI).sin();
        if sin <= 0.0 || pdf_uv <= 0.0 {
            return None;
        }
        let wi = self.to_world.vector(uv_to_direction(uv)).normalize();
        let li = self.le(wi, wl);
        Some(LightSample {
            wi,
            dist: f32::INFINITY,
            li,
            pdf: pdf_uv / (2.0 * PI * PI * sin),
            is_delta: false,
            n: Vec3A::ZERO,
        })
    }

    /// The density of `sample_li` for world direction `d`.
    pub fn pdf_li(&self, d: Vec3A) -> f32 {
        let local = self.to_world.inv.transform_vector3a(d).normalize_or_zero();
        let uv = direction_to_uv(local);
        let sin = (uv.y * PI).sin();
        if sin <= 0.0 {
            return 0.0;
        }
        self.distribution.pdf(uv) / (2.0 * PI * PI * sin)
    }

    /// Mean radiance over the sphere (for the light's power).
    pub fn average(&self) -> Spectrum {
        let (w, h) = (self.image.width as usize, self.image.height as usize);
        let mut sum = Spectrum::ZERO;
        let mut wsum = 0.0;
        for y in 0..h {
            let sin = (PI * (y as f32 + 0.5) / h as f32).sin();
            for x in 0..w {
                sum += Spectrum::from_array(self.image.pixels[y * w + x]) * sin;
                wsum += sin;
            }
        }
        sum / wsum.max(1e-12) * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{square_to_uniform_sphere, Rng};

    fn sky() -> EnvMap {
        // A 16 × 8 map with a bright spot and a gradient.
        let (w, h) = (16u32, 8u32);
        let pixels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let v = if (x, y) == (5, 2) { 50.0 } else { 0.2 + y as f32 * 0.1 };
                [v, v * 0.8, v * 0.6]
            })
            .collect();
        EnvMap::new(
            Arc::new(Image {
                width: w,
                height: h,
                pixels,
            }),
            1.0,
            Transform::IDENTITY,
        )
        .unwrap()
    }

    #[test]
    fn uv_round_trip() {
        let mut rng = Rng::new(2, 2);
        for _ in 0..1000 {
            let d = square_to_uniform_sphere(rng.uniform2());
            let back = uv_to_direction(direction_to_uv(d));
            assert!((back - d).length() < 1e-4, "{d:?} → {back:?}");
        }
        assert!((uv_to_direction(Vec2::new(0.5, 0.5)) - Vec3A::new(0.0, 0.0, -1.0)).length() < 1e-6);
    }

    #[test]
    fn sampling_density_integrates_and_matches_pdf() {
        let env = sky();
        let mut rng = Rng::new(3, 3);
        // ∫ pdf dω = 1 by uniform sphere sampling, and sample pdfs agree with pdf_li.
        let n = 200_000;
        let mut integral = 0.0f64;
        for _ in 0..n {
            let d = square_to_uniform_sphere(rng.uniform2());
            integral += env.pdf_li(d) as f64 * 4.0 * PI as f64;
        }
        assert!((integral / n as f64 - 1.0).abs() < 0.02, "{}", integral / n as f64);
        // Importance-sampled estimate of ∫ L dω equals the uniform one (4π × average).
        let (mut est, mut est2, mut mismatched) = (0.0f64, 0.0f64, 0);
        for _ in 0..n {
            let s = env.sample_li(rng.uniform2(), &Wavelengths::Rgb).unwrap();
            // Directions on a cell border may round into the neighbour cell: allow a few.
            if (s.pdf - env.pdf_li(s.wi)).abs() > 1e-3 * s.pdf.max(1.0) {
                mismatched += 1;
            }
            let v = (s.li.0.x / s.pdf) as f64;
            est += v;
            est2 += v * v;
        }
        assert!(
            mismatched < n / 1000,
            "{mismatched} samples whose pdf disagrees with pdf_li"
        );
        let m = est / n as f64;
        let se = ((est2 / n as f64 - m * m) / n as f64).sqrt();
        let exact = env.average().0.x as f64 * 4.0 * PI as f64;
        assert!((m - exact).abs() < 5.0 * se + 0.01 * exact, "{m} ± {se} vs {exact}");
    }
}
