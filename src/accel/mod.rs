//! Ray queries over all primitives of a scene: closest hit and any hit.
//!
//! Today this is a flat list (every bounded primitive, then every unbounded one, tested in
//! turn, with a bounding-box reject for the bounded ones); the BVH of the meshes issue
//! replaces it behind the same two methods, so no caller changes.

use crate::math::{Aabb, Ray};
use crate::shape::{Hit, Shape};

/// The acceleration structure over a scene's primitives.
#[derive(Clone, Debug, Default)]
pub struct Accel {
    /// Bounded primitives with their boxes.
    bounded: Vec<(Aabb, u32)>,
    /// Unbounded primitives (planes).
    unbounded: Vec<u32>,
}

impl Accel {
    /// Builds the structure over `shapes` (primitive i is `shapes[i]`).
    pub fn build(shapes: &[Shape]) -> Self {
        let mut a = Accel::default();
        for (i, s) in shapes.iter().enumerate() {
            match s.bounds() {
                Some(b) => a.bounded.push((b, i as u32)),
                None => a.unbounded.push(i as u32),
            }
        }
        a
    }

    /// The closest hit with 0 < t < t_max.
    #[inline]
    pub fn intersect(&self, shapes: &[Shape], ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut t_max = t_max;
        let mut test = |prim: u32, t_max: &mut f32| {
            if let Some((t, uv)) = shapes[prim as usize].intersect(ray, *t_max) {
                *t_max = t;
                best = Some(Hit { t, prim, uv });
            }
        };
        for &(ref b, prim) in &self.bounded {
            if b.intersect(ray, t_max).is_some() {
                test(prim, &mut t_max);
            }
        }
        for &prim in &self.unbounded {
            test(prim, &mut t_max);
        }
        best
    }

    /// True when anything is hit with 0 < t < t_max (shadow rays stop at the first hit).
    #[inline]
    pub fn occluded(&self, shapes: &[Shape], ray: &Ray, t_max: f32) -> bool {
        self.bounded.iter().any(|(b, prim)| {
            b.intersect(ray, t_max).is_some() && shapes[*prim as usize].intersect(ray, t_max).is_some()
        }) || self
            .unbounded
            .iter()
            .any(|&prim| shapes[prim as usize].intersect(ray, t_max).is_some())
    }

    /// Bounds of all bounded primitives.
    pub fn bounds(&self) -> Aabb {
        self.bounded.iter().fold(Aabb::EMPTY, |a, (b, _)| a.union(b))
    }
}
