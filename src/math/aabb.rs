//! Axis-aligned bounding boxes.

use super::{Ray, Vec3A};

/// An axis-aligned box [min, max]. The empty box has min = +∞ and max = −∞ so that
/// `union` with it is the identity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3A,
    /// Upper corner.
    pub max: Vec3A,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3A::splat(f32::INFINITY),
        max: Vec3A::splat(f32::NEG_INFINITY),
    };

    /// The box spanned by two corners, in any order.
    pub fn from_points(a: Vec3A, b: Vec3A) -> Self {
        Self {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// True when the box contains no point.
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// The smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The smallest box holding this one and `p`.
    pub fn grow(&self, p: Vec3A) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// Centre of the box.
    pub fn center(&self) -> Vec3A {
        0.5 * (self.min + self.max)
    }

    /// Edge lengths.
    pub fn extent(&self) -> Vec3A {
        self.max - self.min
    }

    /// Slab test (Kay & Kajiya): the parametric interval [t0, t1] of the ray inside the box,
    /// clipped to [0, t_max], or `None` when it misses.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, f32)> {
        let inv = ray.d.recip();
        let ta = (self.min - ray.o) * inv;
        let tb = (self.max - ray.o) * inv;
        let t0 = ta.min(tb).max_element().max(0.0);
        // Scale the far bound by 1 + 2γ(3) so rays grazing a face are not lost (pbrt-v4).
        let t1 = ta.max(tb).min_element() * (1.0 + 2.0 * super::gamma(3));
        let t1 = t1.min(t_max);
        (t0 <= t1).then_some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_hits_and_misses() {
        let b = Aabb::from_points(Vec3A::splat(-1.0), Vec3A::splat(1.0));
        let r = Ray::new(Vec3A::new(0.0, 0.0, 5.0), Vec3A::new(0.0, 0.0, -1.0));
        let (t0, t1) = b.intersect(&r, f32::INFINITY).unwrap();
        assert!((t0 - 4.0).abs() < 1e-5 && (t1 - 6.0).abs() < 1e-4);
        let miss = Ray::new(Vec3A::new(2.0, 0.0, 5.0), Vec3A::new(0.0, 0.0, -1.0));
        assert!(b.intersect(&miss, f32::INFINITY).is_none());
        assert!(b.intersect(&r, 3.0).is_none());
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.union(&b), b);
    }
}
