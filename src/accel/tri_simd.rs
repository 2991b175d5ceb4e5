//! The watertight ray/triangle test of Woop, Benthin & Wald 2013 ("Watertight Ray/Triangle
//! Intersection"), done lane-wise on [`Tri4`] blocks: four triangles per SSE register, or two
//! blocks (eight triangles) per AVX2 register. The axis permutation and the shear depend only
//! on the ray, so they are the same for all lanes: each sheared coordinate is one load of a
//! whole coordinate lane, one subtraction and one multiply-subtract.
//!
//! Every lane performs exactly the floating-point operations of
//! [`Triangle::intersect_prepared`](crate::shape::Triangle::intersect_prepared), in the same
//! order and without fused multiply-adds, so the hits are bit-identical. The rare lanes whose
//! edge function rounds to exactly zero (the ray goes through an edge or a vertex, where the
//! scalar test redoes it in f64 and applies its top-left rule) are handed to the scalar test.

use super::leaf::{LeafHit, Tri4};
use crate::shape::TriangleRay;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// True when the CPU has AVX2 and FMA (detected once, then a cached flag).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx2() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

/// The per-ray constants of the lane-wise test: permuted origin and shear.
#[derive(Clone, Copy, Debug)]
pub struct SimdRay {
    /// (kx, ky, kz).
    axes: [usize; 3],
    /// (o\[kx\], o\[ky\], o\[kz\]).
    o: [f32; 3],
    /// (s.x, s.y, s.z) of [`TriangleRay::shear_coefficients`].
    s: [f32; 3],
}

impl SimdRay {
    /// The lane-wise constants of `r`.
    #[inline(always)]
    pub fn new(r: &TriangleRay) -> Self {
        let axes = r.axes();
        debug_assert!(axes.iter().all(|&a| a < 3));
        Self {
            axes,
            o: r.permuted(r.origin()).to_array(),
            s: r.shear_coefficients().to_array(),
        }
    }
}

/// The closest hit in the blocks of one leaf (consecutive blocks), shrinking t_max block by
/// block; `WIDE` tests two blocks at a time with AVX2 (only call it with `WIDE` from code
/// compiled for AVX2).
#[inline(always)]
pub fn closest_in<const WIDE: bool>(
    blocks: &[Tri4],
    tr: &TriangleRay,
    sr: &SimdRay,
    mut t_max: f32,
) -> Option<LeafHit> {
    let mut best = None;
    let mut i = 0;
    while i < blocks.len() {
        let h;
        #[cfg(target_arch = "x86_64")]
        {
            if WIDE && i + 1 < blocks.len() {
                // SAFETY: `WIDE` is only set in functions compiled for AVX2, called after
                // run-time detection (see `leaf::closest`).
                h = unsafe { closest8_avx2(&blocks[i], &blocks[i + 1], tr, sr, t_max) };
                i += 2;
            } else {
                // SAFETY: SSE2 is part of the x86-64 baseline.
                h = unsafe { closest4_sse(&blocks[i], tr, sr, t_max) };
                i += 1;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = sr;
            h = closest4_scalar(&blocks[i], tr, t_max);
            i += 1;
        }
        if let Some(h) = h {
            t_max = h.t;
            best = Some(h);
        }
    }
    best
}

/// True when a triangle of the leaf's blocks is hit with 0 < t < t_max.
#[inline(always)]
pub fn any_in<const WIDE: bool>(blocks: &[Tri4], tr: &TriangleRay, sr: &SimdRay, t_max: f32) -> bool {
    let mut i = 0;
    while i < blocks.len() {
        #[cfg(target_arch = "x86_64")]
        {
            if WIDE && i + 1 < blocks.len() {
                // SAFETY: as in `closest_in`.
                if unsafe { any8_avx2(&blocks[i], &blocks[i + 1], tr, sr, t_max) } {
                    return true;
                }
                i += 2;
                continue;
            }
            // SAFETY: SSE2 is part of the x86-64 baseline.
            if unsafe { any4_sse(&blocks[i], tr, sr, t_max) } {
                return true;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = sr;
            if closest4_scalar(&blocks[i], tr, t_max).is_some() {
                return true;
            }
        }
        i += 1;
    }
    false
}

/// The reference: the scalar test on each lane in turn (the path on non-x86 targets, and for
/// the tests' reference).
#[inline]
#[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
pub fn closest4_scalar(b: &Tri4, tr: &TriangleRay, mut t_max: f32) -> Option<LeafHit> {
    let mut best = None;
    for lane in 0..4 {
        if b.prim[lane] == u32::MAX {
            continue;
        }
        if let Some((t, uv)) = b.triangle(lane).intersect_prepared(tr, t_max) {
            t_max = t;
            best = Some(LeafHit {
                t,
                uv,
                prim: b.prim[lane],
            });
        }
    }
    best
}

/// The scalar test on the lanes of `lanes` (bit i: lane i of block `b`), merged into `best`.
#[cold]
#[inline(never)]
fn scalar_lanes(b: &Tri4, lanes: u32, tr: &TriangleRay, t_max: f32, best: Option<LeafHit>) -> Option<LeafHit> {
    let mut best = best;
    for lane in 0..4 {
        if lanes & (1 << lane) == 0 || b.prim[lane] == u32::MAX {
            continue;
        }
        let t_max = best.map_or(t_max, |h: LeafHit| h.t);
        if let Some((t, uv)) = b.triangle(lane).intersect_prepared(tr, t_max) {
            best = Some(LeafHit {
                t,
                uv,
                prim: b.prim[lane],
            });
        }
    }
    best
}

/// What the lane-wise test gives, in registers: the mask of accepted lanes, the mask of lanes
/// for the scalar test, and per lane t and the barycentrics b1, b2 (meaningful where
/// accepted).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Raw<V> {
    hit: u32,
    zero: u32,
    t: V,
    b1: V,
    b2: V,
}

/// What the lane-wise test leaves for choosing the hit: per lane t, b1, b2, the mask of
/// accepted lanes and the mask of lanes for the scalar test.
#[cfg(target_arch = "x86_64")]
struct Lanes<const N: usize> {
    t: [f32; N],
    b1: [f32; N],
    b2: [f32; N],
    hit: u32,
    zero: u32,
}

#[cfg(target_arch = "x86_64")]
impl<const N: usize> Lanes<N> {
    /// The nearest accepted lane (the lowest among equals), then the scalar lanes.
    #[inline(always)]
    fn resolve(&self, blocks: [&Tri4; 2], tr: &TriangleRay, t_max: f32) -> Option<LeafHit> {
        let mut best: Option<(f32, usize)> = None;
        let mut bits = self.hit;
        while bits != 0 {
            let lane = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if best.is_none_or(|(t, _)| self.t[lane] < t) {
                best = Some((self.t[lane], lane));
            }
        }
        let mut hit = best.map(|(t, lane)| LeafHit {
            t,
            uv: crate::math::Vec2::new(self.b1[lane], self.b2[lane]),
            prim: blocks[lane / 4].prim[lane % 4],
        });
        if self.zero != 0 {
            for (k, b) in blocks.iter().enumerate().take(N / 4) {
                let lanes = (self.zero >> (4 * k)) & 0xF;
                if lanes != 0 {
                    hit = scalar_lanes(b, lanes, tr, t_max, hit);
                }
            }
        }
        hit
    }
}

/// Lane-wise watertight test of one block with SSE: the closest hit in it.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn closest4_sse(b: &Tri4, tr: &TriangleRay, sr: &SimdRay, t_max: f32) -> Option<LeafHit> {
    let l = lanes4_sse(b, sr, t_max);
    if l.hit | l.zero == 0 {
        return None;
    }
    l.lanes().resolve([b, b], tr, t_max)
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn any4_sse(b: &Tri4, tr: &TriangleRay, sr: &SimdRay, t_max: f32) -> bool {
    let l = lanes4_sse(b, sr, t_max);
    l.hit != 0 || (l.zero != 0 && scalar_lanes(b, l.zero, tr, t_max, None).is_some())
}

/// The lane-wise test itself, one instantiation per register width: `$v` is the vector type,
/// `$load(block, vertex, axis)` loads a coordinate lane, and the remaining names are that
/// width's intrinsics.
macro_rules! lane_test {
    ($name:ident, $n:literal, $feature:literal, $v:ty, $load:expr, $set1:ident, $sub:ident, $mul:ident, $add:ident,
     $div:ident, $and:ident, $or:ident, $eq:expr, $gt:expr, $lt:expr, $movemask:ident, $store:ident) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        #[inline]
        fn $name(blocks: [&Tri4; 2], sr: &SimdRay, t_max: f32) -> Raw<$v> {
            let load = $load;
            let (eq, gt, lt) = ($eq, $gt, $lt);
            let [kx, ky, kz] = sr.axes;
            let (ox, oy, oz) = ($set1(sr.o[0]), $set1(sr.o[1]), $set1(sr.o[2]));
            let (sx, sy, sz) = ($set1(sr.s[0]), $set1(sr.s[1]), $set1(sr.s[2]));
            // The vertex in the sheared ray space: (x − sx·z, y − sy·z, sz·z) of q = p − o.
            let shear = |k: usize| -> ($v, $v, $v) {
                let qx = $sub(load(blocks, k, kx), ox);
                let qy = $sub(load(blocks, k, ky), oy);
                let qz = $sub(load(blocks, k, kz), oz);
                ($sub(qx, $mul(sx, qz)), $sub(qy, $mul(sy, qz)), $mul(sz, qz))
            };
            let (ax, ay, az) = shear(0);
            let (bx, by, bz) = shear(1);
            let (cx, cy, cz) = shear(2);
            let u = $sub($mul(cx, by), $mul(cy, bx));
            let v = $sub($mul(ax, cy), $mul(ay, cx));
            let w = $sub($mul(bx, ay), $mul(by, ax));
            let zero = $set1(0.0);
            let on_edge = $or($or(eq(u, zero), eq(v, zero)), eq(w, zero));
            let pos = $and($and(gt(u, zero), gt(v, zero)), gt(w, zero));
            let neg = $and($and(lt(u, zero), lt(v, zero)), lt(w, zero));
            let zero_bits = $movemask(on_edge) as u32;
            let none = $set1(0.0);
            // Most blocks a ray reaches miss entirely: skip the distance and the division.
            if $movemask($or(pos, neg)) as u32 & !zero_bits == 0 {
                return Raw {
                    hit: 0,
                    zero: zero_bits,
                    t: none,
                    b1: none,
                    b2: none,
                };
            }
            let det = $add($add(u, v), w);
            let tt = $add($add($mul(u, az), $mul(v, bz)), $mul(w, cz));
            let tmd = $mul($set1(t_max), det);
            let ok_pos = $and(pos, $and(gt(tt, zero), lt(tt, tmd)));
            let ok_neg = $and(neg, $and(lt(tt, zero), gt(tt, tmd)));
            let inv = $div($set1(1.0), det);
            let t = $mul(tt, inv);
            let hit = $and($or(ok_pos, ok_neg), gt(t, zero));
            Raw {
                hit: $movemask(hit) as u32 & !zero_bits,
                zero: zero_bits,
                t,
                b1: $mul(v, inv),
                b2: $mul(w, inv),
            }
        }

        #[cfg(target_arch = "x86_64")]
        impl Raw<$v> {
            /// The lanes in arrays, for choosing the hit (only called when some lane needs it,
            /// so that the usual miss stores nothing).
            #[target_feature(enable = $feature)]
            #[inline]
            fn lanes(&self) -> Lanes<$n> {
                let mut out = Lanes {
                    t: [0.0; $n],
                    b1: [0.0; $n],
                    b2: [0.0; $n],
                    hit: self.hit,
                    zero: self.zero,
                };
                // SAFETY: the arrays hold exactly one register each (unaligned stores).
                unsafe {
                    $store(out.t.as_mut_ptr(), self.t);
                    $store(out.b1.as_mut_ptr(), self.b1);
                    $store(out.b2.as_mut_ptr(), self.b2);
                }
                out
            }
        }
    };
}

lane_test!(
    lanes4_sse_impl,
    4,
    "sse2",
    __m128,
    // SAFETY (all closures): `p[k][axis]` is an aligned [f32; 4]; k is 0, 1 or 2 and axis one
    // of `SimdRay::axes`, a permutation of 0, 1, 2.
    |b: [&Tri4; 2], k: usize, axis: usize| unsafe { _mm_load_ps(b[0].p[k].get_unchecked(axis).as_ptr()) },
    _mm_set1_ps,
    _mm_sub_ps,
    _mm_mul_ps,
    _mm_add_ps,
    _mm_div_ps,
    _mm_and_ps,
    _mm_or_ps,
    |a, b| _mm_cmpeq_ps(a, b),
    |a, b| _mm_cmpgt_ps(a, b),
    |a, b| _mm_cmplt_ps(a, b),
    _mm_movemask_ps,
    _mm_storeu_ps
);

lane_test!(
    lanes8_avx2_impl,
    8,
    "avx2,fma",
    __m256,
    |b: [&Tri4; 2], k: usize, axis: usize| unsafe {
        _mm256_insertf128_ps::<1>(
            _mm256_castps128_ps256(_mm_load_ps(b[0].p[k].get_unchecked(axis).as_ptr())),
            _mm_load_ps(b[1].p[k].get_unchecked(axis).as_ptr()),
        )
    },
    _mm256_set1_ps,
    _mm256_sub_ps,
    _mm256_mul_ps,
    _mm256_add_ps,
    _mm256_div_ps,
    _mm256_and_ps,
    _mm256_or_ps,
    |a, b| _mm256_cmp_ps::<_CMP_EQ_OQ>(a, b),
    |a, b| _mm256_cmp_ps::<_CMP_GT_OQ>(a, b),
    |a, b| _mm256_cmp_ps::<_CMP_LT_OQ>(a, b),
    _mm256_movemask_ps,
    _mm256_storeu_ps
);

#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn lanes4_sse(b: &Tri4, sr: &SimdRay, t_max: f32) -> Raw<__m128> {
    lanes4_sse_impl([b, b], sr, t_max)
}

/// Two blocks with AVX2: the closest hit in them.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn closest8_avx2(b0: &Tri4, b1: &Tri4, tr: &TriangleRay, sr: &SimdRay, t_max: f32) -> Option<LeafHit> {
    let l = lanes8_avx2_impl([b0, b1], sr, t_max);
    if l.hit | l.zero == 0 {
        return None;
    }
    l.lanes().resolve([b0, b1], tr, t_max)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn any8_avx2(b0: &Tri4, b1: &Tri4, tr: &TriangleRay, sr: &SimdRay, t_max: f32) -> bool {
    let l = lanes8_avx2_impl([b0, b1], sr, t_max);
    l.hit != 0
        || (l.zero & 0xF != 0 && scalar_lanes(b0, l.zero & 0xF, tr, t_max, None).is_some())
        || (l.zero >> 4 != 0 && scalar_lanes(b1, l.zero >> 4, tr, t_max, None).is_some())
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::math::{Ray, Vec3A};
    use crate::sampling::Rng;

    fn random_block(rng: &mut Rng, lanes: usize) -> Tri4 {
        let mut b = Tri4::PADDING;
        for lane in 0..lanes {
            let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - Vec3A::ONE;
            for k in 0..3 {
                for axis in 0..3 {
                    b.p[k][axis][lane] = c[axis] + rng.uniform() - 0.5;
                }
            }
            b.prim[lane] = lane as u32 * 7;
        }
        b
    }

    /// SSE and AVX2 lanes give bit-identical hits to the scalar test, block by block,
    /// including rays through shared vertices (edge functions of exactly zero).
    #[test]
    fn sse_and_avx2_blocks_match_the_scalar_test() {
        let mut rng = Rng::new(77, 3);
        let (mut hits, mut on_edge) = (0, 0);
        for i in 0..20_000 {
            let b0 = random_block(&mut rng, 1 + i % 4);
            let b1 = random_block(&mut rng, 1 + (i / 4) % 4);
            let o = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 6.0 - Vec3A::splat(3.0);
            let t0 = b0.triangle(0);
            let d = if i % 5 == 0 {
                (t0.p[1] - o).normalize()
            } else if i % 5 == 1 {
                ((t0.p[0] + t0.p[1] + t0.p[2]) / 3.0 - o).normalize()
            } else {
                crate::sampling::square_to_uniform_sphere(rng.uniform2())
            };
            let ray = Ray::new(o, d);
            let tr = TriangleRay::new(&ray);
            let sr = SimdRay::new(&tr);
            let t_max = if i % 3 == 0 { rng.uniform() * 4.0 } else { f32::INFINITY };
            let expected = closest4_scalar(&b0, &tr, t_max);
            // SAFETY: SSE2 is baseline.
            let sse = unsafe { closest4_sse(&b0, &tr, &sr, t_max) };
            assert_eq!(sse, expected, "ray {i}");
            assert_eq!(unsafe { any4_sse(&b0, &tr, &sr, t_max) }, expected.is_some());
            hits += expected.is_some() as u32;
            // SAFETY: SSE2 is baseline.
            on_edge += (unsafe { lanes4_sse(&b0, &sr, t_max) }.zero != 0) as u32;
            if has_avx2() {
                let t_max1 = expected.map_or(t_max, |h| h.t);
                let expected2 = closest4_scalar(&b1, &tr, t_max1).or(expected);
                // SAFETY: AVX2 and FMA were detected.
                let avx = unsafe { closest8_avx2(&b0, &b1, &tr, &sr, t_max) };
                let near = |h: Option<LeafHit>| h.map(|h| h.t);
                assert_eq!(near(avx), near(expected2), "ray {i}");
                if avx.is_some() && avx != expected2 {
                    // Only an exact tie between the blocks may pick the other triangle.
                    panic!("ray {i}: {avx:?} vs {expected2:?}");
                }
                assert_eq!(unsafe { any8_avx2(&b0, &b1, &tr, &sr, t_max) }, expected2.is_some());
            }
        }
        assert!(hits > 2000, "the test must hit something: {hits}");
        assert!(on_edge > 100, "the test must go through vertices: {on_edge}");
    }
}
