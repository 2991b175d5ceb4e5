//! Environment maps: radiance at infinity from an image, in one of two mappings of the sphere
//! of directions ([`EnvMapping`]):
//!
//! - **latitude–longitude** (the default): +y up, Mitsuba's parameterisation
//!   u = ½ + atan2(x, −z)/2π, v = acos(y)/π, importance-sampled by a 2-D distribution over its
//!   pixels weighted by luminance × sin θ (pbrt-v4 §12.5.2), so pdf_ω = pdf_uv / (2π² sin θ);
//! - **equal-area** (pbrt-v4's `ImageInfiniteLight`): a square image mapped onto the sphere by
//!   Clarberg's octahedral equal-area map ("Fast equal-area mapping of the (hemi)sphere using
//!   SIMD", JGT 2008; pbrt-v4 `EqualAreaSquareToSphere`). Every pixel covers the same solid
//!   angle, so the pixel distribution is weighted by luminance alone and pdf_ω = pdf_uv / 4π.
//!
//! The equal-area map is laid out in pbrt's light space (+z at the image centre, +x at the
//! middle of the right edge, +y at the middle of the bottom edge, −z at the four corners),
//! which is taken to lancer's local frame by (x, y, z)_pbrt → (−y, z, x): the centre of the
//! image is straight up (+y), the middle of its left edge looks along −z, like the centre column
//! of a lat-long map. That is the frame in which pbrt-v3's lat-long maps (+z up, φ from +x
//! towards +y) land on lancer's, so an equal-area map made from a lat-long one by pbrt-v4's
//! `imgtool makeequiarea` shows the same sky with the same `to_world`.

use super::LightSample;
use crate::image::Image;
use crate::math::{Transform, Vec2, Vec3A, PI};
use crate::sampling::Distribution2D;
use crate::spectrum::{Spectrum, Wavelengths};
use std::sync::Arc;

/// How an environment image covers the sphere of directions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvMapping {
    /// Latitude–longitude, +y up (Mitsuba's): u = ½ + atan2(x, −z)/2π, v = acos(y)/π.
    #[default]
    LatLong,
    /// Clarberg's equal-area octahedral map of a square image (pbrt-v4), its centre +y.
    EqualArea,
}

impl EnvMapping {
    /// (u, v) ∈ [0, 1]² of a local unit direction.
    #[inline]
    pub fn direction_to_uv(self, d: Vec3A) -> Vec2 {
        match self {
            EnvMapping::LatLong => direction_to_uv(d),
            EnvMapping::EqualArea => equal_area_direction_to_uv(d),
        }
    }

    /// The local unit direction of (u, v) ∈ [0, 1]².
    #[inline]
    pub fn uv_to_direction(self, uv: Vec2) -> Vec3A {
        match self {
            EnvMapping::LatLong => uv_to_direction(uv),
            EnvMapping::EqualArea => equal_area_uv_to_direction(uv),
        }
    }
}

/// An environment map.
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
    /// How the image covers the sphere.
    pub mapping: EnvMapping,
}

/// (u, v) of a local direction (lat-long).
#[inline]
pub fn direction_to_uv(d: Vec3A) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u.rem_euclid(1.0), v)
}

/// The local direction of (u, v) (lat-long).
#[inline]
pub fn uv_to_direction(uv: Vec2) -> Vec3A {
    let (phi, theta) = ((uv.x - 0.5) * 2.0 * PI, uv.y * PI);
    let st = theta.sin();
    Vec3A::new(st * phi.sin(), theta.cos(), -st * phi.cos())
}

/// (u, v) ∈ [0, 1]² of a local unit direction `d` (+y up) in the equal-area map: with
/// (x, y, z) = (d.z, −d.x, d.y) in pbrt's light space, r = √(1 − |z|) is the distance from the
/// centre (|u'| + |v'| = r in the first octant, u', v' ∈ [−1, 1]), and the angle
/// φ = atan2(|y|, |x|)·2/π ∈ [0, 1] splits r into v' = φ r, u' = r − v'; the lower hemisphere
/// folds out over the square's corners, (u', v') → (1 − v', 1 − u'), and the signs of x and y
/// pick the quadrant.
#[inline]
pub fn equal_area_direction_to_uv(d: Vec3A) -> Vec2 {
    let (x, y, z) = (d.z, -d.x, d.y);
    let r = (1.0 - z.abs()).max(0.0).sqrt();
    let phi = y.abs().atan2(x.abs()) * (2.0 / PI);
    let v = phi * r;
    let u = r - v;
    let (u, v) = if z < 0.0 { (1.0 - v, 1.0 - u) } else { (u, v) };
    Vec2::new(0.5 * (u.copysign(x) + 1.0), 0.5 * (v.copysign(y) + 1.0))
}

/// The local unit direction (+y up) of (u, v) ∈ [0, 1]² in the equal-area map, the inverse of
/// [`equal_area_direction_to_uv`]: with u', v' ∈ [−1, 1], the signed distance from the diagonal
/// |u'| + |v'| = 1 (the equator) gives r = 1 − |1 − |u'| − |v'||, z = ±(1 − r²) and
/// φ = (π/4)·((|v'| − |u'|)/r + 1); x, y = (cos φ, sin φ)·r√(2 − r²) with the signs of u', v'.
#[inline]
pub fn equal_area_uv_to_direction(uv: Vec2) -> Vec3A {
    let (u, v) = (2.0 * uv.x - 1.0, 2.0 * uv.y - 1.0);
    let (au, av) = (u.abs(), v.abs());
    let signed = 1.0 - (au + av);
    let r = 1.0 - signed.abs();
    let phi = if r == 0.0 { 1.0 } else { (av - au) / r + 1.0 } * (PI / 4.0);
    let z = (1.0 - r * r).copysign(signed);
    let k = r * (2.0 - r * r).max(0.0).sqrt();
    let (s, c) = phi.sin_cos();
    let (x, y) = (c.copysign(u) * k, s.copysign(v) * k);
    // pbrt's light space (x, y, z) → lancer's local frame.
    Vec3A::new(-y, z, x)
}

/// Bilinear lookup in a square equal-area image at continuous pixel coordinates, the texels
/// beyond an edge read across it as the octahedral map folds: across the left or right edge,
/// column −1 is column 0 (and w is w − 1) of the mirrored row h − 1 − y; across the top or
/// bottom edge, row −1 is row 0 of the mirrored column w − 1 − x, so that the four corners
/// (all −y) meet. (pbrt-v4's `WrapMode::OctahedralSphere` mirrors pixel −1 to pixel 1, one
/// texel off; its `ImageInfiniteLight` looks up the nearest texel.)
fn bilinear_octahedral(img: &Image, px: f32, py: f32) -> [f32; 3] {
    let (w, h) = (img.width as i64, img.height as i64);
    let (fx, fy) = (px - 0.5, py - 0.5);
    let (x0, y0) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0, fy - y0);
    let texel = |mut x: i64, mut y: i64| {
        if x < 0 {
            (x, y) = (-1 - x, h - 1 - y);
        } else if x >= w {
            (x, y) = (2 * w - 1 - x, h - 1 - y);
        }
        if y < 0 {
            (x, y) = (w - 1 - x, -1 - y);
        } else if y >= h {
            (x, y) = (w - 1 - x, 2 * h - 1 - y);
        }
        img.texel(x, y)
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let (a, b) = (texel(x0, y0), texel(x0 + 1, y0));
    let (c, d) = (texel(x0, y0 + 1), texel(x0 + 1, y0 + 1));
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = (a[i] * (1.0 - tx) + b[i] * tx) * (1.0 - ty) + (c[i] * (1.0 - tx) + d[i] * tx) * ty;
    }
    out
}

impl EnvMap {
    /// A lat-long map: [`EnvMap::with_mapping`] with [`EnvMapping::LatLong`].
    pub fn new(image: Arc<Image>, scale: f32, to_world: Transform) -> Option<Self> {
        Self::with_mapping(image, scale, to_world, EnvMapping::LatLong)
    }

    /// Builds the sampling distribution of `image` in `mapping`; `None` when the map is black.
    /// (An equal-area image should be square; one that is not is stretched onto the square.)
    pub fn with_mapping(image: Arc<Image>, scale: f32, to_world: Transform, mapping: EnvMapping) -> Option<Self> {
        let (w, h) = (image.width as usize, image.height as usize);
        let weights: Vec<f32> = (0..h)
            .flat_map(|y| {
                // Each pixel's solid angle, up to a constant: sin θ of its row, or equal.
                let sin = match mapping {
                    EnvMapping::LatLong => (PI * (y as f32 + 0.5) / h as f32).sin(),
                    EnvMapping::EqualArea => 1.0,
                };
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
            mapping,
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
        let (w, h) = (self.image.width as f32, self.image.height as f32);
        let p = match self.mapping {
            EnvMapping::LatLong => {
                let uv = direction_to_uv(local);
                self.image.bilinear(uv.x * w, uv.y * h, true)
            }
            EnvMapping::EqualArea => {
                let uv = equal_area_direction_to_uv(local);
                bilinear_octahedral(&self.image, uv.x * w, uv.y * h)
            }
        };
        Spectrum::from_array(p) * self.scale
    }

    /// The solid-angle density of a direction of map point `uv` whose density on the unit
    /// square is `pdf_uv`: pdf_uv / (2π² sin θ) lat-long (0 at the poles), pdf_uv / 4π
    /// equal-area.
    #[inline]
    fn pdf_omega(&self, uv: Vec2, pdf_uv: f32) -> f32 {
        match self.mapping {
            EnvMapping::LatLong => {
                let sin = (uv.y * PI).sin();
                if sin <= 0.0 {
                    return 0.0;
                }
                pdf_uv / (2.0 * PI * PI * sin)
            }
            EnvMapping::EqualArea => pdf_uv / (4.0 * PI),
        }
    }

    /// A direction by the pixel distribution, with its solid-angle density: pdf_uv / (2π² sin θ)
    /// lat-long, pdf_uv / 4π equal-area.
    pub fn sample_li(&self, u: Vec2, wl: &Wavelengths) -> Option<LightSample> {
        let (uv, pdf_uv) = self.distribution.sample(u);
        let pdf = self.pdf_omega(uv, pdf_uv);
        if pdf <= 0.0 || pdf_uv <= 0.0 {
            return None;
        }
        let wi = self.to_world.vector(self.mapping.uv_to_direction(uv)).normalize();
        let li = self.le(wi, wl);
        Some(LightSample {
            wi,
            dist: f32::INFINITY,
            li,
            pdf,
            is_delta: false,
            n: Vec3A::ZERO,
        })
    }

    /// The density of `sample_li` for world direction `d`.
    pub fn pdf_li(&self, d: Vec3A) -> f32 {
        let local = self.to_world.inv.transform_vector3a(d).normalize_or_zero();
        let uv = self.mapping.direction_to_uv(local);
        self.pdf_omega(uv, self.distribution.pdf(uv))
    }

    /// Mean radiance over the sphere (for the light's power). Equal-area, it is the mean pixel,
    /// which is also exactly the mean of the bilinear `le`: the octahedral folds tile the plane.
    pub fn average(&self) -> Spectrum {
        let (w, h) = (self.image.width as usize, self.image.height as usize);
        let mut sum = Spectrum::ZERO;
        let mut wsum = 0.0;
        for y in 0..h {
            let sin = match self.mapping {
                EnvMapping::LatLong => (PI * (y as f32 + 0.5) / h as f32).sin(),
                EnvMapping::EqualArea => 1.0,
            };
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
        // Directions on a cell border may round into the neighbour cell: pdfs near 0 are
        // compared against 1.
        check_importance_sampling(&env, &mut rng, n, 1.0, 0.01);
    }

    /// An equal-area map of n × n pixels from `f(x, y)`, under `to_world`.
    /// `n` light samples: unit directions, pdfs that agree with `pdf_li` (within 10⁻³ of
    /// max(pdf, `pdf_floor`), all but 0.1 % of them), and an importance-sampled ∫ L dω equal to
    /// 4π × the map's average within 5 standard errors + `rel` of it.
    fn check_importance_sampling(env: &EnvMap, rng: &mut Rng, n: usize, pdf_floor: f32, rel: f64) {
        let (mut est, mut est2, mut mismatched) = (0.0f64, 0.0f64, 0);
        for _ in 0..n {
            let s = env.sample_li(rng.uniform2(), &Wavelengths::Rgb).unwrap();
            assert!((s.wi.length() - 1.0).abs() < 1e-5);
            if (s.pdf - env.pdf_li(s.wi)).abs() > 1e-3 * s.pdf.max(pdf_floor) {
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
        assert!((m - exact).abs() < 5.0 * se + rel * exact, "{m} ± {se} vs {exact}");
    }

    fn square(n: u32, to_world: Transform, f: impl Fn(u32, u32) -> [f32; 3]) -> EnvMap {
        let pixels = (0..n * n).map(|i| f(i % n, i / n)).collect();
        let image = Arc::new(Image {
            width: n,
            height: n,
            pixels,
        });
        EnvMap::with_mapping(image, 1.0, to_world, EnvMapping::EqualArea).unwrap()
    }

    /// The importer's light → lancer-local conversion, lancer (a, b, c) → pbrt (c, −a, b).
    fn pbrt_frame() -> Transform {
        use crate::math::{Affine3A, Vec3};
        let m = Affine3A::from_cols(
            Vec3::new(0.0, -1.0, 0.0).into(),
            Vec3::Z.into(),
            Vec3::X.into(),
            Vec3A::ZERO,
        );
        Transform::new(m).unwrap()
    }

    #[test]
    fn equal_area_round_trip_and_landmarks() {
        let mut rng = Rng::new(5, 5);
        for _ in 0..20_000 {
            let d = square_to_uniform_sphere(rng.uniform2());
            let uv = equal_area_direction_to_uv(d);
            assert!((0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y), "{uv:?}");
            let back = equal_area_uv_to_direction(uv);
            assert!((back - d).length() < 2e-4, "{d:?} → {uv:?} → {back:?}");
            // And from the square (uv on a fold maps back to either side: compare directions).
            let uv = rng.uniform2();
            let d = equal_area_uv_to_direction(uv);
            assert!((d.length() - 1.0).abs() < 1e-5, "{uv:?} → {d:?}");
            let uv2 = equal_area_direction_to_uv(d);
            assert!((uv2 - uv).length() < 2e-4, "{uv:?} → {d:?} → {uv2:?}");
        }
        // The centre is straight up, the corners straight down; the middles of the edges:
        // right +z, bottom −x, left −z, top +x (pbrt's +x, +y, −x, −y).
        let at = |u: f32, v: f32| equal_area_uv_to_direction(Vec2::new(u, v));
        for (uv, want) in [
            ((0.5, 0.5), Vec3A::Y),
            ((0.0, 0.0), -Vec3A::Y),
            ((1.0, 0.0), -Vec3A::Y),
            ((0.0, 1.0), -Vec3A::Y),
            ((1.0, 1.0), -Vec3A::Y),
            ((1.0, 0.5), Vec3A::Z),
            ((0.5, 1.0), -Vec3A::X),
            ((0.0, 0.5), -Vec3A::Z),
            ((0.5, 0.0), Vec3A::X),
        ] {
            let d = at(uv.0, uv.1);
            assert!((d - want).length() < 1e-6, "{uv:?} → {d:?}, expected {want:?}");
        }
    }

    #[test]
    fn equal_area_map_is_equal_area() {
        // Uniform directions fill the 8 × 8 cells of the square equally, and uniform points of
        // the square fill 8 × 8 equal-area cells of the sphere (z = y bands × φ sectors)
        // equally: Pearson's χ² with 63 degrees of freedom, against a bound far in its tail.
        let (n, cells) = (128_000usize, 64usize);
        let chi2 = |counts: &[f64]| {
            let e = n as f64 / cells as f64;
            counts.iter().map(|c| (c - e) * (c - e) / e).sum::<f64>()
        };
        let mut rng = Rng::new(6, 6);
        let (mut square, mut sphere) = (vec![0.0f64; cells], vec![0.0f64; cells]);
        for _ in 0..n {
            let uv = equal_area_direction_to_uv(square_to_uniform_sphere(rng.uniform2()));
            square[((uv.y * 8.0) as usize).min(7) * 8 + ((uv.x * 8.0) as usize).min(7)] += 1.0;
            let d = equal_area_uv_to_direction(rng.uniform2());
            let band = (((d.y + 1.0) * 4.0) as usize).min(7);
            let sector = (((d.x.atan2(d.z) / PI + 1.0) * 4.0) as usize).min(7);
            sphere[band * 8 + sector] += 1.0;
        }
        // The 99.999th percentile of χ²(63) is about 120.
        assert!(chi2(&square) < 120.0, "square cells: χ² = {}", chi2(&square));
        assert!(chi2(&sphere) < 120.0, "sphere cells: χ² = {}", chi2(&sphere));
    }

    #[test]
    fn equal_area_lookups_are_continuous_across_the_folds() {
        // A random image: le just either side of an edge of the square (the lower half-
        // meridians y = 0 and x = 0 of pbrt's frame, where the map folds) and of its corners
        // (straight down) agree, since the texels beyond an edge are read across the fold.
        let mut rng = Rng::new(7, 7);
        let px: Vec<[f32; 3]> = (0..64).map(|_| [rng.uniform(), rng.uniform(), rng.uniform()]).collect();
        let env = square(8, pbrt_frame(), |x, y| px[(y * 8 + x) as usize]);
        let eps = 1e-4;
        for i in 0..2000 {
            let a = rng.uniform() * PI;
            let (s, c) = a.sin_cos();
            // On a fold (pbrt frame, z < 0), or near straight down.
            let (p, off) = match i % 3 {
                0 => (Vec3A::new(c, 0.0, -s), Vec3A::Y),
                1 => (Vec3A::new(0.0, c, -s), Vec3A::X),
                _ => (Vec3A::new(0.0, 0.0, -1.0), Vec3A::new(c, s, 0.0)),
            };
            let l1 = env.le_rgb((p + eps * off).normalize());
            let l2 = env.le_rgb((p - eps * off).normalize());
            assert!(
                (l1 - l2).0.abs().max_element() < 0.02,
                "{p:?} ± {off:?}: {l1:?} vs {l2:?}"
            );
        }
    }

    #[test]
    fn equal_area_sampling_density_integrates_and_matches_pdf() {
        let env = square(8, Transform::IDENTITY, |x, y| {
            let v = if (x, y) == (6, 1) {
                40.0
            } else {
                0.1 + 0.05 * (x + y) as f32
            };
            [v, v * 0.7, v * 0.5]
        });
        let mut rng = Rng::new(8, 8);
        let n = 200_000;
        let (mut integral, mut integral2) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let d = square_to_uniform_sphere(rng.uniform2());
            let v = env.pdf_li(d) as f64 * 4.0 * PI as f64;
            integral += v;
            integral2 += v * v;
        }
        let m = integral / n as f64;
        let se = ((integral2 / n as f64 - m * m) / n as f64).sqrt();
        assert!((m - 1.0).abs() < 5.0 * se, "∫ pdf dω = {m} ± {se}");
        // ∫ L dω = 4π × the mean pixel (exact for the bilinear lookup, see `average`).
        check_importance_sampling(&env, &mut rng, n, 0.0, 1e-3);
    }

    #[test]
    fn constant_equal_area_map_is_a_constant_environment() {
        let c = [0.3f32, 0.5, 0.7];
        let env = square(4, pbrt_frame(), |_, _| c);
        let want = Spectrum::from_array(c);
        assert!((env.average() - want).0.abs().max_element() < 1e-6);
        let mut rng = Rng::new(9, 9);
        for _ in 0..5000 {
            let d = square_to_uniform_sphere(rng.uniform2());
            assert!((env.le_rgb(d) - want).0.abs().max_element() < 1e-5, "{d:?}");
            // Sampling is uniform: pdf 1/4π, so li/pdf is 4π L exactly as for `constant`.
            let s = env.sample_li(rng.uniform2(), &Wavelengths::Rgb).unwrap();
            assert!((s.pdf * 4.0 * PI - 1.0).abs() < 1e-5, "{}", s.pdf);
            assert!((s.li - want).0.abs().max_element() < 1e-5);
        }
    }

    #[test]
    fn bright_texels_light_pbrt_v4_directions() {
        // pbrt-v4 `EqualAreaSquareToSphere` at a texel centre (u', v' = 2uv − 1): r =
        // 1 − |1 − |u'| − |v'||, φ = (π/4)((|v'| − |u'|)/r + 1), z = ±(1 − r²), (x, y) =
        // (cos φ, sin φ) r √(2 − r²) with the signs of u', v'. In pbrt's light space, with the
        // importer's conversion as `to_world`:
        let k = |r: f32| r * (2.0 - r * r).sqrt();
        let f = |r: f32, phi: f32, z: f32| Vec3A::new(phi.cos() * k(r), phi.sin() * k(r), z);
        let cases = [
            // (4, 4) of 8: u' = v' = 1/8, r = 1/4, φ = π/4, z = 15/16: just off +z.
            ((4, 4), f(0.25, PI / 4.0, 15.0 / 16.0)),
            // (5, 4): u' = 3/8, v' = 1/8, r = 1/2, φ = π/8, z = 3/4: towards +x.
            ((5, 4), f(0.5, PI / 8.0, 0.75)),
            // (7, 4): u' = 7/8, v' = 1/8, r = 1, φ = π/16, z = 0: on the equator near +x.
            ((7, 4), f(1.0, PI / 16.0, 0.0)),
            // (4, 6): u′ = 1/8, v′ = 5/8, r = 3/4, φ = (π/4)(2/3 + 1) = 5π/12, z = 7/16: towards +y.
            ((4, 6), f(0.75, 5.0 * PI / 12.0, 7.0 / 16.0)),
            // (0, 0): u' = v' = −7/8, r = 1/4, φ = π/4, z = −15/16, x, y < 0: near −z.
            ((0, 0), {
                let d = f(0.25, PI / 4.0, -15.0 / 16.0);
                Vec3A::new(-d.x, -d.y, d.z)
            }),
        ];
        for ((tx, ty), dir) in cases {
            let env = square(
                8,
                pbrt_frame(),
                |x, y| if (x, y) == (tx, ty) { [9.0; 3] } else { [0.0; 3] },
            );
            let dir = dir.normalize();
            let l = env.le_rgb(dir).0.x;
            assert!((l - 9.0).abs() < 0.05, "texel ({tx}, {ty}) towards {dir:?}: {l}");
            assert!(env.le_rgb(-dir).0.x < 1e-6, "texel ({tx}, {ty}) seen opposite {dir:?}");
            // Light sampling goes there: every sample is within a texel of it.
            let s = env.sample_li(Vec2::new(0.37, 0.61), &Wavelengths::Rgb).unwrap();
            assert!(
                s.wi.dot(dir) > 0.9,
                "({tx}, {ty}): sampled {:?}, expected near {dir:?}",
                s.wi
            );
        }
    }
}
