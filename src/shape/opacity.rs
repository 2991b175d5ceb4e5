//! Opacity masks: where a surface is there at all (leaves cut out of quads, fences, lace).
//!
//! An opacity α(u, v) ∈ \[0, 1\] comes from a constant, a checkerboard or one channel of an
//! image, looked up at the hit's surface coordinates. A hit is kept with probability α: where
//! α is 0 or 1 the answer is certain, in between it is decided by a hash of the ray, the
//! shape and the element hit (pbrt-v4's stochastic alpha test, Pharr, Jakob & Humphreys,
//! *Physically Based Rendering*, 4th ed., §7.1.1). The same ray always gets the same answer,
//! so closest-hit and shadow queries agree and renders stay deterministic, while over many
//! rays a fraction 1 − α passes through: the expected image is that of a surface covering α.

use crate::material::UvTransform;
use crate::math::{Ray, Vec2};
use std::sync::Arc;

/// The opacity of a masked shape over its surface coordinates.
#[derive(Clone, Debug, PartialEq)]
pub enum Opacity {
    /// The same α everywhere.
    Constant(f32),
    /// `value0` where ⌊u·scale⌋ + ⌊v·scale⌋ is even, `value1` where it is odd (as the
    /// checkerboard texture).
    Checkerboard {
        /// α of the even squares.
        value0: f32,
        /// α of the odd squares.
        value1: f32,
        /// Squares per unit of uv.
        scale: f32,
    },
    /// One channel of an image over uv ∈ \[0,1\]², (0, 0) at the bottom left, repeated in u,
    /// clamped in v, bilinearly filtered (as the bitmap texture), looked up at an affine map
    /// of the uv when one is given.
    Image(Arc<MaskImage>, Option<UvTransform>),
}

/// One channel of an image, values in \[0, 1\].
#[derive(Clone, Debug, PartialEq)]
pub struct MaskImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major values, top row first.
    pub values: Vec<f32>,
}

impl MaskImage {
    /// The value at pixel (x, y), x wrapped, y clamped.
    #[inline]
    fn texel(&self, x: i64, y: i64) -> f32 {
        let x = x.rem_euclid(self.width as i64) as usize;
        let y = y.clamp(0, self.height as i64 - 1) as usize;
        self.values[y * self.width as usize + x]
    }

    /// Bilinear lookup at uv, with the bitmap texture's conventions (pixel centres at
    /// half-integers, v = 0 at the bottom).
    pub fn lookup(&self, uv: Vec2) -> f32 {
        let (u, v) = (uv.x.rem_euclid(1.0), 1.0 - uv.y.rem_euclid(1.0));
        let (fx, fy) = (u * self.width as f32 - 0.5, v * self.height as f32 - 0.5);
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = self.texel(x0, y0) * (1.0 - tx) + self.texel(x0 + 1, y0) * tx;
        let bottom = self.texel(x0, y0 + 1) * (1.0 - tx) + self.texel(x0 + 1, y0 + 1) * tx;
        top * (1.0 - ty) + bottom * ty
    }

    /// Bytes of pixel data.
    pub fn memory_bytes(&self) -> usize {
        self.values.len() * 4
    }
}

impl Opacity {
    /// α at surface coordinates `uv`.
    #[inline]
    pub fn eval(&self, uv: Vec2) -> f32 {
        match self {
            Opacity::Constant(a) => *a,
            Opacity::Checkerboard { value0, value1, scale } => {
                let (i, j) = ((uv.x * scale).floor() as i64, (uv.y * scale).floor() as i64);
                if (i + j).rem_euclid(2) == 0 {
                    *value0
                } else {
                    *value1
                }
            }
            Opacity::Image(img, None) => img.lookup(uv),
            Opacity::Image(img, Some(to_uv)) => img.lookup(to_uv.apply(uv)),
        }
    }

    /// Whether the hit on element `sub` at surface coordinates `uv`, for the ray whose
    /// [`ray_hash`] is `hash`, is kept.
    #[inline]
    pub fn keeps(&self, uv: Vec2, hash: u64, sub: u32) -> bool {
        let alpha = self.eval(uv);
        alpha >= 1.0 || (alpha > 0.0 && element_uniform(hash, sub) < alpha)
    }
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective mix of 64 bits.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A hash of the ray's origin and direction bits and of `salt` (the shape's index in the
/// scene), so that two masked shapes along one ray decide independently.
#[inline]
pub fn ray_hash(ray: &Ray, salt: u32) -> u64 {
    let mut h = mix(0x6a09_e667_f3bc_c909 ^ salt as u64);
    for v in [ray.o.x, ray.o.y, ray.o.z, ray.d.x, ray.d.y, ray.d.z] {
        h = mix(h ^ v.to_bits() as u64);
    }
    h
}

/// A number in \[0, 1) from the ray's hash and the element hit (the triangle of a mesh, the
/// root of a sphere or cylinder), so that the elements along one ray decide independently.
#[inline]
pub fn element_uniform(hash: u64, sub: u32) -> f32 {
    (mix(hash ^ (sub as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)) >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3A;

    /// Over many rays, a constant α keeps a fraction α of the hits, within 4 standard
    /// deviations, and the elements along one ray decide independently.
    #[test]
    fn a_fraction_alpha_of_the_rays_is_kept() {
        let n = 200_000u32;
        for alpha in [0.1f32, 0.5, 0.83] {
            let o = Opacity::Constant(alpha);
            let (mut kept, mut both) = (0u32, 0u32);
            for i in 0..n {
                let ray = Ray::new(Vec3A::new(i as f32 * 1e-3, 0.25, -1.0), Vec3A::new(0.0, 0.1, 1.0));
                let h = ray_hash(&ray, 7);
                let (a, b) = (o.keeps(Vec2::ZERO, h, 3), o.keeps(Vec2::ZERO, h, 4));
                kept += a as u32;
                both += (a && b) as u32;
            }
            let sd = (n as f64 * alpha as f64 * (1.0 - alpha as f64)).sqrt();
            let want = n as f64 * alpha as f64;
            assert!((kept as f64 - want).abs() < 4.0 * sd, "α {alpha}: kept {kept} of {n}");
            let want2 = n as f64 * (alpha as f64).powi(2);
            assert!(
                (both as f64 - want2).abs() < 4.0 * want2.sqrt() + 10.0,
                "α {alpha}: both {both}"
            );
        }
        assert!(Opacity::Constant(1.0).keeps(Vec2::ZERO, 0, 0));
        assert!(!Opacity::Constant(0.0).keeps(Vec2::ZERO, u64::MAX, 0));
    }

    /// The same ray and element always give the same answer; the salt changes it.
    #[test]
    fn the_test_is_a_function_of_the_ray() {
        let ray = Ray::new(Vec3A::new(0.1, 0.2, 0.3), Vec3A::new(0.0, 0.6, 0.8));
        let u = element_uniform(ray_hash(&ray, 0), 5);
        assert_eq!(u, element_uniform(ray_hash(&ray, 0), 5));
        assert_ne!(u, element_uniform(ray_hash(&ray, 1), 5));
        assert!((0.0..1.0).contains(&u));
    }

    /// Bilinear lookups follow the bitmap texture: pixel centres exact, v = 0 at the bottom,
    /// u repeated.
    #[test]
    fn image_lookups_match_the_bitmap_convention() {
        let img = MaskImage {
            width: 2,
            height: 2,
            values: vec![0.0, 1.0, 0.25, 0.5],
        };
        let at = |u: f32, v: f32| img.lookup(Vec2::new(u, v));
        assert_eq!(at(0.25, 0.75), 0.0); // top left pixel centre
        assert_eq!(at(0.75, 0.75), 1.0);
        assert_eq!(at(0.25, 0.25), 0.25); // bottom left
        assert_eq!(at(0.75, 0.25), 0.5);
        assert_eq!(at(1.25, 0.25), 0.25); // repeated in u
        assert!((at(0.5, 0.75) - 0.5).abs() < 1e-6); // halfway between the top pixels
        let c = Opacity::Checkerboard {
            value0: 1.0,
            value1: 0.0,
            scale: 2.0,
        };
        assert_eq!(c.eval(Vec2::new(0.1, 0.1)), 1.0);
        assert_eq!(c.eval(Vec2::new(0.6, 0.1)), 0.0);
    }
}
