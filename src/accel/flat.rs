//! The rectangles of a small scene (walls, boxes, area lights: a Cornell box has 18), tested
//! eight at a time without a hierarchy. For so few primitives a BVH query costs one or two
//! node tests and then a rectangle test per leaf entered, each with its own unpredictable
//! branches; here the rectangles sit lane by lane in blocks of eight (structure of arrays), and
//! one block is a handful of AVX2 instructions.
//!
//! Every lane performs the floating-point operations of
//! [`Rectangle::intersect`](crate::shape::Rectangle::intersect) in the same order (no fused
//! multiply-adds), so hits are bit-identical to testing the rectangles one by one; among hits
//! at exactly the same distance the lowest index wins.

use crate::math::{Aabb, Ray, Vec2};
use crate::shape::Rectangle;

/// Scenes with at most this many rectangles test them this way (the others through the BVH).
/// Every ray pays for every block, while a BVH query grows with the logarithm: in the Cornell
/// box the 3 blocks cost about two thirds of the BVH query they replace, so the break-even
/// should lie near 5 blocks. 4 blocks stays below it (an estimate, not measured at the limit).
pub const MAX_FLAT: usize = 32;

/// Eight rectangles lane by lane: centres and the columns of their affine frames M
/// (`m[column][row][lane]`); padding lanes are NaN and never hit.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
struct Block {
    c: [[f32; 8]; 3],
    m: [[[f32; 8]; 3]; 3],
    prim: [u32; 8],
}

/// The rectangles of a scene in blocks of eight.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FlatRects {
    blocks: Vec<Block>,
    /// Bounds of all the rectangles.
    bounds: Aabb,
}

impl FlatRects {
    /// Lays out `rects` (each with its primitive index), in the given order.
    pub fn new(rects: &[(u32, Rectangle)]) -> Self {
        let mut blocks = Vec::new();
        let bounds = rects.iter().fold(Aabb::EMPTY, |b, (_, r)| b.union(&r.bounds()));
        for chunk in rects.chunks(8) {
            let mut b = Block {
                c: [[f32::NAN; 8]; 3],
                m: [[[f32::NAN; 8]; 3]; 3],
                prim: [u32::MAX; 8],
            };
            for (lane, (prim, r)) in chunk.iter().enumerate() {
                let (c, m) = r.frame();
                for row in 0..3 {
                    b.c[row][lane] = c[row];
                    for (col, m) in m.iter().enumerate() {
                        b.m[col][row][lane] = m[row];
                    }
                }
                b.prim[lane] = *prim;
            }
            blocks.push(b);
        }
        Self { blocks, bounds }
    }

    /// Bounds of all the rectangles (empty when there are none).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Bytes of the blocks.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of_val(&self.blocks[..])
    }

    /// True when there is nothing to test.
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// The closest hit with 0 < t < t_max: (t, (a, b), primitive), as
    /// [`Rectangle::intersect`] gives it.
    #[inline]
    pub fn closest(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2, u32)> {
        #[cfg(target_arch = "x86_64")]
        {
            if super::tri_simd::has_avx2() {
                // SAFETY: the CPU supports AVX2 (checked at run time).
                return unsafe { self.closest_avx2(ray, t_max) };
            }
        }
        self.closest_lanes(ray, t_max)
    }

    /// True when a rectangle is hit with 0 < t < t_max.
    #[inline]
    pub fn any(&self, ray: &Ray, t_max: f32) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            if super::tri_simd::has_avx2() {
                // SAFETY: as in `closest`.
                return unsafe { self.any_avx2(ray, t_max) };
            }
        }
        self.closest_lanes(ray, t_max).is_some()
    }

    /// The same test lane by lane (other CPUs, and the tests' reference).
    fn closest_lanes(&self, ray: &Ray, mut t_max: f32) -> Option<(f32, Vec2, u32)> {
        let (o, d) = (ray.o.to_array(), ray.d.to_array());
        let mut best = None;
        for b in &self.blocks {
            for lane in 0..8 {
                if let Some((t, ab)) = lane_test(b, lane, o, d, t_max) {
                    t_max = t;
                    best = Some((t, ab, b.prim[lane]));
                }
            }
        }
        best
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_avx2(&self, ray: &Ray, mut t_max: f32) -> Option<(f32, Vec2, u32)> {
        let mut best = None;
        for b in &self.blocks {
            let l = lanes_avx2(b, ray, t_max);
            let mut bits = l.hit;
            let mut pick: Option<usize> = None;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if pick.is_none_or(|p| l.t[lane] < l.t[p]) {
                    pick = Some(lane);
                }
            }
            if let Some(lane) = pick {
                t_max = l.t[lane];
                best = Some((t_max, Vec2::new(l.a[lane], l.b[lane]), b.prim[lane]));
            }
        }
        best
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn any_avx2(&self, ray: &Ray, t_max: f32) -> bool {
        self.blocks.iter().any(|b| lanes_avx2(b, ray, t_max).hit != 0)
    }
}

/// [`Rectangle::intersect`] on lane `lane` of `b`, operation by operation.
fn lane_test(b: &Block, lane: usize, o: [f32; 3], d: [f32; 3], t_max: f32) -> Option<(f32, Vec2)> {
    let q = [0, 1, 2].map(|r| o[r] - b.c[r][lane]);
    // M·v as the sum of the columns scaled by v's components, lane (row) by lane.
    let local =
        |v: [f32; 3], row: usize| b.m[0][row][lane] * v[0] + b.m[1][row][lane] * v[1] + b.m[2][row][lane] * v[2];
    let (ol, dl) = ([0, 1, 2].map(|r| local(q, r)), [0, 1, 2].map(|r| local(d, r)));
    let t = -ol[2] / dl[2];
    if !(t > 0.0 && t < t_max) {
        return None;
    }
    let (a, bb) = (ol[0] + t * dl[0], ol[1] + t * dl[1]);
    (a.abs() <= 1.0 && bb.abs() <= 1.0).then_some((t, Vec2::new(a, bb)))
}

/// One block's lanes: distances, local coordinates and the mask of hits.
#[cfg(target_arch = "x86_64")]
struct Lanes {
    t: [f32; 8],
    a: [f32; 8],
    b: [f32; 8],
    hit: u32,
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn lanes_avx2(b: &Block, ray: &Ray, t_max: f32) -> Lanes {
    use std::arch::x86_64::*;
    let load = |p: &[f32; 8]| {
        // SAFETY: the rows are 32-byte aligned [f32; 8] (`Block` is align(32), every row a
        // multiple of 32 bytes from its start).
        unsafe { _mm256_load_ps(p.as_ptr()) }
    };
    let (o, d) = (ray.o.to_array(), ray.d.to_array());
    let q = [0, 1, 2].map(|r| _mm256_sub_ps(_mm256_set1_ps(o[r]), load(&b.c[r])));
    let local = |v: [__m256; 3], row: usize| {
        _mm256_add_ps(
            _mm256_add_ps(
                _mm256_mul_ps(load(&b.m[0][row]), v[0]),
                _mm256_mul_ps(load(&b.m[1][row]), v[1]),
            ),
            _mm256_mul_ps(load(&b.m[2][row]), v[2]),
        )
    };
    let dv = [0, 1, 2].map(|r| _mm256_set1_ps(d[r]));
    let (oz, dz) = (local(q, 2), local(dv, 2));
    let t = _mm256_div_ps(_mm256_sub_ps(_mm256_setzero_ps(), oz), dz);
    let in_range = _mm256_and_ps(
        _mm256_cmp_ps::<_CMP_GT_OQ>(t, _mm256_setzero_ps()),
        _mm256_cmp_ps::<_CMP_LT_OQ>(t, _mm256_set1_ps(t_max)),
    );
    let mut out = Lanes {
        t: [0.0; 8],
        a: [0.0; 8],
        b: [0.0; 8],
        hit: 0,
    };
    if _mm256_movemask_ps(in_range) == 0 {
        return out;
    }
    let a = _mm256_add_ps(local(q, 0), _mm256_mul_ps(t, local(dv, 0)));
    let bb = _mm256_add_ps(local(q, 1), _mm256_mul_ps(t, local(dv, 1)));
    let abs = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFF_FFFF));
    let one = _mm256_set1_ps(1.0);
    let inside = _mm256_and_ps(
        _mm256_cmp_ps::<_CMP_LE_OQ>(_mm256_and_ps(a, abs), one),
        _mm256_cmp_ps::<_CMP_LE_OQ>(_mm256_and_ps(bb, abs), one),
    );
    out.hit = _mm256_movemask_ps(_mm256_and_ps(in_range, inside)) as u32;
    if out.hit != 0 {
        // SAFETY: each array holds one register (unaligned stores).
        unsafe {
            _mm256_storeu_ps(out.t.as_mut_ptr(), t);
            _mm256_storeu_ps(out.a.as_mut_ptr(), a);
            _mm256_storeu_ps(out.b.as_mut_ptr(), bb);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3A;
    use crate::sampling::Rng;

    /// Random rectangles (some axis-aligned, as in box scenes) and rays, some aimed exactly at
    /// corners and edges: the blocks (AVX2 where the CPU has it, and the lane loop) give the
    /// same hit as `Rectangle::intersect` one rectangle after the other, bit for bit, and the
    /// same any-hit answer.
    #[test]
    fn blocks_match_rectangles_one_by_one() {
        let mut rng = Rng::new(21, 4);
        let mut u = move || rng.uniform();
        let mut hits = 0;
        for case in 0..300 {
            let n = 1 + case % 23;
            let rects: Vec<(u32, Rectangle)> = (0..n)
                .filter_map(|i| {
                    let c = Vec3A::new(u(), u(), u()) * 4.0 - Vec3A::splat(2.0);
                    let (ex, ey) = if i % 3 == 0 {
                        (Vec3A::X * (0.2 + u()), Vec3A::Z * (0.2 + u()))
                    } else {
                        (
                            Vec3A::new(u(), u(), u()) - Vec3A::splat(0.5),
                            Vec3A::new(u(), u(), u()) - Vec3A::splat(0.5),
                        )
                    };
                    Rectangle::from_edges(c, ex, ey, ex.cross(ey)).map(|r| (i as u32 * 3, r))
                })
                .collect();
            let flat = FlatRects::new(&rects);
            for k in 0..200 {
                let o = Vec3A::new(u(), u(), u()) * 8.0 - Vec3A::splat(4.0);
                let d = if k % 4 == 0 && !rects.is_empty() {
                    let (_, r) = rects[(u() * rects.len() as f32) as usize % rects.len()];
                    let (c, _) = r.frame();
                    let corner = c + r.ex * if k % 8 == 0 { 1.0 } else { 0.0 } + r.ey;
                    (corner - o).normalize_or_zero()
                } else {
                    crate::sampling::square_to_uniform_sphere(Vec2::new(u(), u()))
                };
                if d == Vec3A::ZERO {
                    continue;
                }
                let ray = Ray::new(o, d);
                let t_max = if k % 3 == 0 { u() * 6.0 } else { f32::INFINITY };
                let mut expected = None;
                let mut tm = t_max;
                for (prim, r) in &rects {
                    if let Some((t, ab)) = r.intersect(&ray, tm) {
                        tm = t;
                        expected = Some((t, ab, *prim));
                    }
                }
                hits += expected.is_some() as u32;
                assert_eq!(flat.closest(&ray, t_max), expected, "case {case}, ray {k}");
                assert_eq!(flat.closest_lanes(&ray, t_max), expected, "case {case}, ray {k}");
                assert_eq!(flat.any(&ray, t_max), expected.is_some(), "case {case}, ray {k}");
            }
        }
        assert!(hits > 5000, "the test must hit something: {hits}");
    }
}
