//! Ray queries over all primitives of a scene: closest hit and any hit, through a bounding
//! volume hierarchy (binned SAH build in `build.rs`, collapsed to 8-wide nodes in `collapse.rs`
//! and tested in `wide.rs`,
//! traversed in `bvh.rs`) over the bounded primitives, plus a list of the unbounded ones
//! (infinite planes). Meshes pack their triangles into SIMD leaf blocks (`leaf.rs`, tested
//! lane-wise by `tri_simd.rs`). Large node and block arrays ask for huge pages
//! (`huge_pages.rs`).

mod build;
mod bvh;
mod collapse;
mod flat;
mod huge_pages;
pub mod leaf;
mod tri_simd;
mod wide;

pub use bvh::{Bvh, Node, PrimTest};
pub use leaf::{HitFilter, LeafHit, Opaque, Tri8};
pub use wide::{Node8, NodeHits, WideRay, WIDTH};

use crate::math::{Aabb, Ray};
use crate::shape::{Hit, Shape};

/// The acceleration structure over a scene's primitives.
#[derive(Clone, Debug, Default)]
pub struct Accel {
    /// Hierarchy over the bounded primitives (indices into the scene's shapes), except the
    /// rectangles of small scenes, which are in `rects`.
    bvh: Bvh,
    /// Unbounded primitives (planes).
    unbounded: Vec<u32>,
    /// The rectangles, when the scene has at most [`flat::MAX_FLAT`] of them: tested eight at
    /// a time without a hierarchy (`flat.rs`).
    rects: flat::FlatRects,
}

impl Accel {
    /// Builds the structure over `shapes` (primitive i is `shapes[i]`).
    pub fn build(shapes: &[Shape]) -> Self {
        let rects: Vec<(u32, crate::shape::Rectangle)> = shapes
            .iter()
            .enumerate()
            .filter_map(|(i, s)| match s {
                Shape::Rectangle(r) => Some((i as u32, *r)),
                _ => None,
            })
            .collect();
        let flat = rects.len() <= flat::MAX_FLAT;
        let bounds: Vec<Aabb> = shapes
            .iter()
            .map(|s| match s {
                Shape::Rectangle(_) if flat => Aabb::EMPTY,
                s => s.bounds().unwrap_or(Aabb::EMPTY),
            })
            .collect();
        let unbounded = shapes
            .iter()
            .enumerate()
            .filter(|(_, s)| s.bounds().is_none())
            .map(|(i, _)| i as u32)
            .collect();
        Accel {
            bvh: Bvh::build(&bounds),
            unbounded,
            rects: if flat {
                flat::FlatRects::new(&rects)
            } else {
                flat::FlatRects::default()
            },
        }
    }

    /// The closest hit with 0 < t < t_max.
    #[inline]
    pub fn intersect(&self, shapes: &[Shape], ray: &Ray, t_max: f32) -> Option<Hit> {
        let mut test = ShapeTest {
            shapes,
            ray,
            best: None,
        };
        let mut t_max = t_max;
        for &prim in &self.unbounded {
            if let Some(t) = test.closest(prim, t_max) {
                t_max = t;
            }
        }
        if !self.rects.is_empty() {
            if let Some((t, uv, prim)) = self.rects.closest(ray, t_max) {
                t_max = t;
                test.best = Some(Hit { t, prim, uv, sub: 0 });
            }
        }
        self.bvh.closest(ray, t_max, &mut test);
        test.best
    }

    /// True when anything is hit with 0 < t < t_max (shadow rays stop at the first hit).
    #[inline]
    pub fn occluded(&self, shapes: &[Shape], ray: &Ray, t_max: f32) -> bool {
        let mut test = ShapeTest {
            shapes,
            ray,
            best: None,
        };
        self.unbounded.iter().any(|&prim| test.occludes(prim, t_max))
            || (!self.rects.is_empty() && self.rects.any(ray, t_max))
            || self.bvh.any(ray, t_max, &mut test)
    }

    /// Bounds of all bounded primitives.
    pub fn bounds(&self) -> Aabb {
        self.bvh.bounds().union(&self.rects.bounds())
    }

    /// Bytes used by the hierarchy.
    pub fn memory_bytes(&self) -> usize {
        self.bvh.memory_bytes() + self.unbounded.len() * 4 + self.rects.memory_bytes()
    }
}

/// The scene's primitive tests, keeping the closest hit found.
struct ShapeTest<'a> {
    shapes: &'a [Shape],
    ray: &'a Ray,
    best: Option<Hit>,
}

impl PrimTest for ShapeTest<'_> {
    #[inline(always)]
    fn closest(&mut self, prim: u32, t_max: f32) -> Option<f32> {
        let h = self.shapes[prim as usize].intersect(self.ray, t_max)?;
        self.best = Some(Hit {
            t: h.t,
            prim,
            uv: h.uv,
            sub: h.sub,
        });
        Some(h.t)
    }

    #[inline(always)]
    fn occludes(&mut self, prim: u32, t_max: f32) -> bool {
        self.shapes[prim as usize].occludes(self.ray, t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3A;
    use crate::sampling::Rng;
    use crate::shape::{Plane, Rectangle, Sphere, Triangle};
    use proptest::prelude::*;

    fn soup(seed: u64, n: usize, spheres: bool) -> Vec<Shape> {
        let mut rng = Rng::new(seed, 3);
        let mut v = |s: f32| {
            Vec3A::new(
                rng.uniform() * 2.0 - 1.0,
                rng.uniform() * 2.0 - 1.0,
                rng.uniform() * 2.0 - 1.0,
            ) * s
        };
        (0..n)
            .map(|i| {
                let c = v(4.0);
                if spheres && i % 5 == 0 {
                    Shape::Sphere(Sphere {
                        center: c,
                        radius: 0.05 + v(0.2).x.abs(),
                    })
                } else if spheres && i % 7 == 3 {
                    let (ex, ey) = (v(0.5), v(0.5));
                    Rectangle::from_edges(c, ex, ey, ex.cross(ey))
                        .map(Shape::Rectangle)
                        .unwrap_or(Shape::Sphere(Sphere { center: c, radius: 0.1 }))
                } else {
                    Shape::Triangle(Triangle {
                        p: [c + v(0.5), c + v(0.5), c + v(0.5)],
                    })
                }
            })
            .collect()
    }

    fn brute(shapes: &[Shape], ray: &Ray, t_max: f32) -> Option<(f32, u32)> {
        let mut best: Option<(f32, u32)> = None;
        for (i, s) in shapes.iter().enumerate() {
            if let Some(h) = s.intersect(ray, best.map_or(t_max, |b| b.0)) {
                best = Some((h.t, i as u32));
            }
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, rng_seed: proptest::test_runner::RngSeed::Fixed(3), ..ProptestConfig::default() })]
        /// The BVH finds exactly the brute-force closest hit (same t and primitive) and the same
        /// any-hit answer, for random soups of triangles, spheres and rectangles (in blocks
        /// without a hierarchy up to 32 of them, in the BVH beyond) and random rays.
        #[test]
        fn bvh_matches_brute_force(seed in 0u64..1000, n in 1usize..600, with_plane in any::<bool>()) {
            let mut shapes = soup(seed, n, true);
            if with_plane {
                shapes.push(Shape::Plane(Plane { point: Vec3A::new(0.0, -3.0, 0.0), normal: Vec3A::Y }));
            }
            let accel = Accel::build(&shapes);
            let mut rng = Rng::new(seed, 11);
            for _ in 0..200 {
                let o = Vec3A::new(rng.uniform() * 12.0 - 6.0, rng.uniform() * 12.0 - 6.0, rng.uniform() * 12.0 - 6.0);
                let d = crate::sampling::square_to_uniform_sphere(rng.uniform2());
                let ray = Ray::new(o, d);
                let t_max = if rng.uniform() < 0.3 { rng.uniform() * 8.0 } else { f32::INFINITY };
                let expected = brute(&shapes, &ray, t_max);
                let got = accel.intersect(&shapes, &ray, t_max).map(|h| (h.t, h.prim));
                prop_assert_eq!(got, expected);
                prop_assert_eq!(accel.occluded(&shapes, &ray, t_max), expected.is_some());
            }
        }
    }

    #[test]
    fn negative_zero_direction_components_still_hit() {
        // −0.0 (e.g. the negation of a directional light's direction (0, −0.4, −1)) has the
        // reciprocal −∞: the wide slab test must order that axis's slabs as negative.
        let shapes = vec![
            Shape::Sphere(Sphere {
                center: Vec3A::new(0.0, 0.5, 0.0),
                radius: 0.5,
            }),
            Shape::Sphere(Sphere {
                center: Vec3A::new(3.0, 0.5, 0.0),
                radius: 0.5,
            }),
        ];
        let accel = Accel::build(&shapes);
        for dx in [0.0f32, -0.0] {
            let ray = Ray::new(Vec3A::new(0.0, 0.0, -1.5), Vec3A::new(dx, 0.3713907, 0.92847675));
            assert!(accel.intersect(&shapes, &ray, f32::INFINITY).is_some(), "d.x = {dx:?}");
            assert!(accel.occluded(&shapes, &ray, f32::INFINITY), "d.x = {dx:?}");
        }
    }

    /// Rays with a NaN or infinite origin, or a NaN direction, hit nothing (their NaN slab
    /// distances would otherwise enter every child, unused slots included), in the scene's
    /// hierarchy and in a packed mesh's.
    #[test]
    fn rays_with_nan_or_infinite_parts_hit_nothing() {
        let shapes = soup(7, 300, true);
        let accel = Accel::build(&shapes);
        let tris: Vec<[Vec3A; 3]> = shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Triangle(t) => Some(t.p),
                _ => None,
            })
            .collect();
        let bounds: Vec<Aabb> = tris.iter().map(|p| Triangle { p: *p }.bounds()).collect();
        let mut mesh = Bvh::build_blocked(&bounds, leaf::LEAF_TRIANGLES);
        leaf::pack(&mut mesh, |i| tris[i as usize]);
        let (nan, inf) = (f32::NAN, f32::INFINITY);
        let rays = [
            Ray::new(Vec3A::new(nan, 0.0, 0.0), Vec3A::Z),
            Ray::new(Vec3A::new(0.0, -inf, 0.0), Vec3A::Y),
            Ray::new(Vec3A::ZERO, Vec3A::new(0.0, nan, 1.0)),
            Ray::new(Vec3A::splat(nan), Vec3A::splat(nan)),
        ];
        for ray in &rays {
            assert!(accel.intersect(&shapes, ray, f32::INFINITY).is_none(), "{ray:?}");
            assert!(!accel.occluded(&shapes, ray, f32::INFINITY), "{ray:?}");
            assert!(leaf::closest(&mesh, ray, f32::INFINITY).is_none(), "{ray:?}");
            assert!(!leaf::any(&mesh, ray, f32::INFINITY), "{ray:?}");
        }
        // The same hierarchies are hit by a sound ray (aimed at a triangle's centroid).
        let c = (tris[0][0] + tris[0][1] + tris[0][2]) / 3.0;
        let o = Vec3A::new(0.0, 0.0, -20.0);
        let ray = Ray::new(o, (c - o).normalize());
        assert!(accel.intersect(&shapes, &ray, f32::INFINITY).is_some());
        assert!(leaf::closest(&mesh, &ray, f32::INFINITY).is_some() && leaf::any(&mesh, &ray, f32::INFINITY));
    }

    #[test]
    fn degenerate_inputs_build() {
        // No primitives, one primitive, and many with the same centroid.
        let none: Vec<Shape> = Vec::new();
        let a = Accel::build(&none);
        let r = Ray::new(Vec3A::ZERO, Vec3A::Z);
        assert!(a.intersect(&none, &r, f32::INFINITY).is_none() && !a.occluded(&none, &r, f32::INFINITY));
        let same: Vec<Shape> = (0..100)
            .map(|i| {
                Shape::Sphere(Sphere {
                    center: Vec3A::new(0.0, 0.0, 5.0),
                    radius: 0.5 + i as f32 * 0.001,
                })
            })
            .collect();
        let a = Accel::build(&same);
        let h = a.intersect(&same, &r, f32::INFINITY).unwrap();
        assert_eq!(h.prim, 99, "the largest sphere is hit first");
        // Every leaf holds at most 8 primitives unless they cannot be separated.
        let shapes = soup(1, 5000, false);
        let a = Accel::build(&shapes);
        assert!(a
            .bvh
            .nodes
            .iter()
            .flat_map(|n| n.count)
            .all(|c| c & wide::INTERIOR != 0 || c <= 8));
        assert_eq!(a.bvh.order.len(), 5000);
        let mut seen = a.bvh.order.clone();
        seen.sort();
        assert!(
            seen.iter().enumerate().all(|(i, &p)| p == i as u32),
            "every primitive exactly once"
        );
    }
}
