//! The watertight ray/triangle test of Woop, Benthin & Wald 2013 ("Watertight Ray/Triangle
//! Intersection"), done lane-wise on [`Tri8`] blocks: eight triangles per AVX2 register, or
//! four per SSE register (a block in two halves). The axis permutation and the shear depend only
//! on the ray, so they are the same for all lanes: each sheared coordinate is one load of a
//! whole coordinate lane, one subtraction and one multiply-subtract.
//!
//! Every lane performs exactly the floating-point operations of
//! [`Triangle::intersect_prepared`](crate::shape::Triangle::intersect_prepared), in the same
//! order and without fused multiply-adds, so the hits are bit-identical. The rare lanes whose
//! edge function rounds to exactly zero (the ray goes through an edge or a vertex, where the
//! scalar test redoes it in f64 and applies its top-left rule) are handed to the scalar test.

use super::leaf::{HitFilter, LeafHit, Tri8};
use crate::shape::TriangleRay;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// True when the CPU has AVX2 and FMA (detected once, then a cached flag).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx2() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

/// True when the CPU also has AVX-512 F and VL (detected once, then a cached flag): the
/// triangle queries then run the AVX2 code compiled with them (see `leaf::closest`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn has_avx512() -> bool {
    has_avx2() && is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512vl")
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

/// The closest hit in the blocks of one leaf (consecutive blocks) that `f` keeps, shrinking
/// t_max block by block; `WIDE` tests a block at once with AVX2 (only call it with `WIDE` from
/// code compiled for AVX2), otherwise in two SSE halves.
#[inline(always)]
pub fn closest_in<const WIDE: bool, F: HitFilter>(
    blocks: &[Tri8],
    tr: &TriangleRay,
    sr: &SimdRay,
    mut t_max: f32,
    f: &F,
) -> Option<LeafHit> {
    let mut best = None;
    for b in blocks {
        let h;
        #[cfg(target_arch = "x86_64")]
        {
            h = if WIDE {
                // SAFETY: `WIDE` is only set in functions compiled for AVX2, called after
                // run-time detection (see `leaf::closest`).
                unsafe { closest8_avx2(b, tr, sr, t_max, f) }
            } else {
                // SAFETY: SSE2 is part of the x86-64 baseline.
                unsafe { closest8_sse(b, tr, sr, t_max, f) }
            };
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = sr;
            h = closest8_scalar(b, tr, t_max, f);
        }
        if let Some(h) = h {
            t_max = h.t;
            best = Some(h);
        }
    }
    best
}

/// True when a triangle of the leaf's blocks is hit with 0 < t < t_max, by a hit `f` keeps.
#[inline(always)]
pub fn any_in<const WIDE: bool, F: HitFilter>(
    blocks: &[Tri8],
    tr: &TriangleRay,
    sr: &SimdRay,
    t_max: f32,
    f: &F,
) -> bool {
    for b in blocks {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: as in `closest_in`.
            if WIDE && unsafe { any8_avx2(b, tr, sr, t_max, f) } {
                return true;
            }
            // SAFETY: SSE2 is part of the x86-64 baseline.
            if !WIDE && unsafe { any8_sse(b, tr, sr, t_max, f) } {
                return true;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = sr;
            if closest8_scalar(b, tr, t_max, f).is_some() {
                return true;
            }
        }
    }
    false
}

/// The reference: the scalar test on each lane in turn (the path on non-x86 targets, and for
/// the tests' reference).
#[inline]
#[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
pub fn closest8_scalar<F: HitFilter>(b: &Tri8, tr: &TriangleRay, mut t_max: f32, f: &F) -> Option<LeafHit> {
    let mut best = None;
    for lane in 0..8 {
        if b.prim[lane] == u32::MAX {
            continue;
        }
        if let Some((t, uv)) = b.triangle(lane).intersect_prepared(tr, t_max) {
            if F::KEEPS_ALL || f.keep(b.prim[lane], uv) {
                t_max = t;
                best = Some(LeafHit {
                    t,
                    uv,
                    prim: b.prim[lane],
                });
            }
        }
    }
    best
}

/// The scalar test on the lanes of `lanes` (bit i: lane i of block `b`), merged into `best`.
#[cold]
#[inline(never)]
fn scalar_lanes<F: HitFilter>(
    b: &Tri8,
    lanes: u32,
    tr: &TriangleRay,
    t_max: f32,
    best: Option<LeafHit>,
    f: &F,
) -> Option<LeafHit> {
    let mut best = best;
    for lane in 0..8 {
        if lanes & (1 << lane) == 0 || b.prim[lane] == u32::MAX {
            continue;
        }
        let t_max = best.map_or(t_max, |h: LeafHit| h.t);
        if let Some((t, uv)) = b.triangle(lane).intersect_prepared(tr, t_max) {
            if F::KEEPS_ALL || f.keep(b.prim[lane], uv) {
                best = Some(LeafHit {
                    t,
                    uv,
                    prim: b.prim[lane],
                });
            }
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
    /// The nearest accepted lane (the lowest among equals) that `f` keeps, then the scalar
    /// lanes; the lanes are those of block `b` from lane `first` on (4 for an SSE test of its
    /// upper half). A rejected lane is dropped and the next nearest taken.
    #[inline(always)]
    fn resolve<F: HitFilter>(&self, b: &Tri8, first: usize, tr: &TriangleRay, t_max: f32, f: &F) -> Option<LeafHit> {
        let mut candidates = self.hit;
        let hit = loop {
            let mut best: Option<(f32, usize)> = None;
            let mut bits = candidates;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if best.is_none_or(|(t, _)| self.t[lane] < t) {
                    best = Some((self.t[lane], lane));
                }
            }
            let Some((t, lane)) = best else { break None };
            let h = LeafHit {
                t,
                uv: crate::math::Vec2::new(self.b1[lane], self.b2[lane]),
                prim: b.prim[first + lane],
            };
            if F::KEEPS_ALL || f.keep(h.prim, h.uv) {
                break Some(h);
            }
            candidates &= !(1 << lane);
        };
        if self.zero != 0 {
            return scalar_lanes(b, self.zero << first, tr, t_max, hit, f);
        }
        hit
    }

    /// True when a lane is accepted and `f` keeps it, or a scalar lane hits and is kept.
    #[inline(always)]
    fn any_kept<F: HitFilter>(&self, b: &Tri8, first: usize, tr: &TriangleRay, t_max: f32, f: &F) -> bool {
        let mut bits = self.hit;
        while bits != 0 {
            let lane = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if f.keep(
                b.prim[first + lane],
                crate::math::Vec2::new(self.b1[lane], self.b2[lane]),
            ) {
                return true;
            }
        }
        self.zero != 0 && scalar_lanes(b, self.zero << first, tr, t_max, None, f).is_some()
    }
}

/// Lane-wise watertight test of one block in two SSE halves: the closest hit in it (the upper
/// half only when it holds triangles).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn closest8_sse<F: HitFilter>(b: &Tri8, tr: &TriangleRay, sr: &SimdRay, t_max: f32, f: &F) -> Option<LeafHit> {
    let mut best = None;
    let mut t_max = t_max;
    for first in [0, 4] {
        if first == 4 && b.prim[4] == u32::MAX {
            break;
        }
        let l = lanes4_sse_impl(b, first, sr, t_max);
        if l.hit | l.zero != 0 {
            if let Some(h) = l.lanes().resolve(b, first, tr, t_max, f) {
                t_max = h.t;
                best = Some(h);
            }
        }
    }
    best
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn any8_sse<F: HitFilter>(b: &Tri8, tr: &TriangleRay, sr: &SimdRay, t_max: f32, f: &F) -> bool {
    for first in [0, 4] {
        if first == 4 && b.prim[4] == u32::MAX {
            break;
        }
        let l = lanes4_sse_impl(b, first, sr, t_max);
        if F::KEEPS_ALL {
            if l.hit != 0 || (l.zero != 0 && scalar_lanes(b, l.zero << first, tr, t_max, None, f).is_some()) {
                return true;
            }
        } else if l.hit | l.zero != 0 && l.lanes().any_kept(b, first, tr, t_max, f) {
            return true;
        }
    }
    false
}

/// The lane-wise test itself, one instantiation per register width: `$v` is the vector type,
/// `$load(block, first, vertex, axis)` loads a coordinate lane from lane `first` on, and the
/// remaining names are that width's intrinsics.
macro_rules! lane_test {
    ($name:ident, $n:literal, $feature:literal, $v:ty, $load:expr, $set1:ident, $sub:ident, $mul:ident, $add:ident,
     $div:ident, $and:ident, $or:ident, $eq:expr, $gt:expr, $lt:expr, $movemask:ident, $store:ident) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        #[inline]
        fn $name(b: &Tri8, first: usize, sr: &SimdRay, t_max: f32) -> Raw<$v> {
            let load = $load;
            let (eq, gt, lt) = ($eq, $gt, $lt);
            let [kx, ky, kz] = sr.axes;
            let (ox, oy, oz) = ($set1(sr.o[0]), $set1(sr.o[1]), $set1(sr.o[2]));
            let (sx, sy, sz) = ($set1(sr.s[0]), $set1(sr.s[1]), $set1(sr.s[2]));
            // The vertex in the sheared ray space: (x − sx·z, y − sy·z, sz·z) of q = p − o.
            // The vertex in the sheared ray space, negated: with o − p for p − o (so that the
            // coordinate's load folds into the subtraction, which takes its memory operand
            // second) every sheared coordinate is exactly the negation of the scalar test's
            // (round to nearest is symmetric), the edge functions U, V, W (products of two
            // negated coordinates) are exactly the scalar test's, and the distance's
            // numerator below is exactly its negation, which the comparisons and the
            // reciprocal take into account.
            let shear = |k: usize| -> ($v, $v, $v) {
                let qx = $sub(ox, load(b, first, k, kx));
                let qy = $sub(oy, load(b, first, k, ky));
                let qz = $sub(oz, load(b, first, k, kz));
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
            // −T of the scalar test (its T = U·az + V·bz + W·cz with the coordinates negated),
            // and −t_max·det = (−t_max)·det: the tests 0 < T < t_max·det (det > 0) and
            // t_max·det < T < 0 (det < 0) with both sides negated.
            let neg_tt = $add($add($mul(u, az), $mul(v, bz)), $mul(w, cz));
            let neg_tmd = $mul($set1(-t_max), det);
            let ok_pos = $and(pos, $and(lt(neg_tt, zero), gt(neg_tt, neg_tmd)));
            let ok_neg = $and(neg, $and(gt(neg_tt, zero), lt(neg_tt, neg_tmd)));
            let inv = $div($set1(1.0), det);
            // (−T)·(−1/det) = T·(1/det), exactly.
            let t = $mul(neg_tt, $sub(zero, inv));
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
    // SAFETY (both closures): `p[k][axis]` is an [f32; 8] aligned to 32 bytes (`Tri8` is
    // 64-aligned, its rows 32 bytes), and `first` is 0 or 4; k is 0, 1 or 2 and axis one of
    // `SimdRay::axes`, a permutation of 0, 1, 2.
    |b: &Tri8, first: usize, k: usize, axis: usize| unsafe {
        debug_assert!(first == 0 || first == 4);
        _mm_load_ps(b.p[k].get_unchecked(axis).as_ptr().add(first))
    },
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
    |b: &Tri8, _first: usize, k: usize, axis: usize| unsafe { _mm256_load_ps(b.p[k].get_unchecked(axis).as_ptr()) },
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

/// One block with AVX2: the closest hit in it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn closest8_avx2<F: HitFilter>(b: &Tri8, tr: &TriangleRay, sr: &SimdRay, t_max: f32, f: &F) -> Option<LeafHit> {
    let l = lanes8_avx2_impl(b, 0, sr, t_max);
    if l.hit | l.zero == 0 {
        return None;
    }
    l.lanes().resolve(b, 0, tr, t_max, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
fn any8_avx2<F: HitFilter>(b: &Tri8, tr: &TriangleRay, sr: &SimdRay, t_max: f32, f: &F) -> bool {
    let l = lanes8_avx2_impl(b, 0, sr, t_max);
    if F::KEEPS_ALL {
        l.hit != 0 || (l.zero != 0 && scalar_lanes(b, l.zero, tr, t_max, None, f).is_some())
    } else {
        l.hit | l.zero != 0 && l.lanes().any_kept(b, 0, tr, t_max, f)
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::accel::leaf::Opaque;
    use crate::math::{Ray, Vec3A};
    use crate::sampling::Rng;

    fn random_block(rng: &mut Rng, lanes: usize) -> Tri8 {
        let mut b = Tri8::PADDING;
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

    /// SSE halves and AVX2 blocks give the hits of the scalar test on each lane in turn,
    /// including rays through shared vertices (edge functions of exactly zero, which go to
    /// the scalar test), for blocks of one to eight triangles.
    #[test]
    fn sse_and_avx2_blocks_match_the_scalar_test() {
        let mut rng = Rng::new(77, 3);
        let (mut hits, mut on_edge, mut upper) = (0, 0, 0);
        for i in 0..20_000 {
            let b = random_block(&mut rng, 1 + i % 8);
            let o = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 6.0 - Vec3A::splat(3.0);
            let t0 = b.triangle(i % (1 + i % 8));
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
            let expected = closest8_scalar(&b, &tr, t_max, &Opaque);
            // Hits at exactly the same distance may pick another triangle (the vector lanes'
            // lowest before the scalar lanes); anything else must be the same hit.
            let same = |got: Option<LeafHit>, what: &str| {
                assert_eq!(got.map(|h| h.t), expected.map(|h| h.t), "{what}, ray {i}");
                if got != expected {
                    let (g, e) = (got.unwrap(), expected.unwrap());
                    assert!(g.prim != e.prim, "{what}, ray {i}: {g:?} vs {e:?}");
                }
            };
            // SAFETY: SSE2 is baseline.
            same(unsafe { closest8_sse(&b, &tr, &sr, t_max, &Opaque) }, "SSE");
            assert_eq!(
                unsafe { any8_sse(&b, &tr, &sr, t_max, &Opaque) },
                expected.is_some(),
                "ray {i}"
            );
            hits += expected.is_some() as u32;
            upper += expected.is_some_and(|h| h.prim >= 4 * 7) as u32;
            // SAFETY: SSE2 is baseline.
            on_edge += (unsafe { lanes4_sse_impl(&b, 0, &sr, t_max) }.zero != 0) as u32;
            if has_avx2() {
                // SAFETY: AVX2 and FMA were detected.
                same(unsafe { closest8_avx2(&b, &tr, &sr, t_max, &Opaque) }, "AVX2");
                assert_eq!(
                    unsafe { any8_avx2(&b, &tr, &sr, t_max, &Opaque) },
                    expected.is_some(),
                    "ray {i}"
                );
            }
        }
        assert!(hits > 2000, "the test must hit something: {hits}");
        assert!(upper > 500, "the test must hit the upper half's lanes: {upper}");
        assert!(on_edge > 100, "the test must go through vertices: {on_edge}");
    }

    /// A filter that keeps hits by triangle and barycentrics (as an opacity mask does).
    struct Holes;
    impl HitFilter for Holes {
        const KEEPS_ALL: bool = false;
        fn keep(&self, prim: u32, uv: crate::math::Vec2) -> bool {
            prim % 3 != 1 && uv.x + 0.5 * uv.y > 0.2
        }
    }

    /// With a filter, the lane-wise tests give the nearest kept hit, as the scalar test that
    /// skips rejected hits does, and the any-hit tests agree with it.
    #[test]
    fn filtered_blocks_match_the_filtered_scalar_test() {
        let mut rng = Rng::new(78, 5);
        let (mut rejected_nearest, mut kept) = (0, 0);
        for i in 0..20_000 {
            let b = random_block(&mut rng, 1 + i % 8);
            let o = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 6.0 - Vec3A::splat(3.0);
            let t0 = b.triangle(i % (1 + i % 8));
            let d = if i % 2 == 0 {
                ((t0.p[0] + t0.p[1] + t0.p[2]) / 3.0 - o).normalize()
            } else {
                crate::sampling::square_to_uniform_sphere(rng.uniform2())
            };
            let ray = Ray::new(o, d);
            let tr = TriangleRay::new(&ray);
            let sr = SimdRay::new(&tr);
            let t_max = f32::INFINITY;
            let expected = closest8_scalar(&b, &tr, t_max, &Holes);
            let nearest = closest8_scalar(&b, &tr, t_max, &Opaque);
            kept += expected.is_some() as u32;
            rejected_nearest += (nearest.is_some() && nearest.map(|h| h.prim) != expected.map(|h| h.prim)) as u32;
            let same = |got: Option<LeafHit>, what: &str| {
                assert_eq!(got.map(|h| h.t), expected.map(|h| h.t), "{what}, ray {i}");
            };
            // SAFETY: SSE2 is baseline.
            same(unsafe { closest8_sse(&b, &tr, &sr, t_max, &Holes) }, "SSE");
            assert_eq!(
                unsafe { any8_sse(&b, &tr, &sr, t_max, &Holes) },
                expected.is_some(),
                "ray {i}"
            );
            if has_avx2() {
                // SAFETY: AVX2 and FMA were detected.
                same(unsafe { closest8_avx2(&b, &tr, &sr, t_max, &Holes) }, "AVX2");
                assert_eq!(
                    unsafe { any8_avx2(&b, &tr, &sr, t_max, &Holes) },
                    expected.is_some(),
                    "ray {i}"
                );
            }
        }
        assert!(kept > 1000, "some hits must be kept: {kept}");
        assert!(
            rejected_nearest > 500,
            "the nearest hit must often be rejected: {rejected_nearest}"
        );
    }
}
