//! The 8-wide BVH that traversal uses: the binary SAH tree collapsed so that every node holds
//! up to eight children whose boxes are tested together (structure of arrays, one SIMD lane
//! per child, 256 bytes: four cache lines). With AVX2 (detected at run time by the callers,
//! see `leaf.rs`) the eight slab tests are one register per axis; without it they run as two
//! SSE halves on any x86-64, and as plain lane loops elsewhere. Embree's BVH8 has the same
//! shape. `collapse.rs` makes these nodes from the binary build tree.

use crate::math::{Aabb, Ray, Vec3A};

/// Children per wide node.
pub const WIDTH: usize = 8;

/// A node with eight child slots; box coordinates in lanes, one lane per child.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Node8 {
    /// Lower corners: x, y, z lanes.
    pub min: [[f32; WIDTH]; 3],
    /// Upper corners.
    pub max: [[f32; WIDTH]; 3],
    /// Interior child: node index. Leaf child: first primitive in the order array (or first
    /// triangle block, once packed).
    pub child: [u32; WIDTH],
    /// Interior child: `INTERIOR`, and once [`pack`](super::leaf::pack)ed, `OWN_LEAVES` |
    /// its first leaf block when the child has leaf children of its own (which traversal
    /// prefetches with the child node); the other bits are 0. Leaf child: its primitive
    /// count. Unused slot: `EMPTY`.
    pub count: [u32; WIDTH],
}

/// The flag of interior children in [`Node8::count`] (the sign bit, so that one `movemask`
/// of the counts gives the interior lanes).
pub const INTERIOR: u32 = 1 << 31;

/// The flag of interior children whose node has leaf children in [`Node8::count`]: the
/// low bits then name the first of their triangle blocks ([`BLOCK_BITS`]).
pub const OWN_LEAVES: u32 = 1 << 30;

/// The bits of an interior child's count field that name its first leaf block.
pub const BLOCK_BITS: u32 = OWN_LEAVES - 1;

/// Marks an unused child slot (its box is empty, so it is never entered).
pub const EMPTY: u32 = u32::MAX;

/// What a node test gives traversal: which children are entered, which of them are interior,
/// and the entry distances.
#[derive(Clone, Copy, Debug)]
pub struct NodeHits {
    /// Bit i: child i is entered before t_max. Unused slots never are, for rays that
    /// [`WideRay::traceable`] accepts: their empty boxes (+∞ lower, −∞ upper corner) give an
    /// entry distance of +∞ and an exit distance of −∞.
    pub mask: u32,
    /// Bit i: child i is an interior node (unused slots also have their bit set; they are
    /// never in `mask`).
    pub interior: u32,
    /// Entry distances (meaningful where `mask` is set).
    pub t: [f32; WIDTH],
}

impl Node8 {
    /// A node with every slot unused.
    pub(super) fn empty() -> Self {
        Node8 {
            min: [[f32::INFINITY; WIDTH]; 3],
            max: [[f32::NEG_INFINITY; WIDTH]; 3],
            child: [0; WIDTH],
            count: [EMPTY; WIDTH],
        }
    }

    /// The slab test (Kay & Kajiya) of the ray against the eight child boxes, with ordered
    /// min/max so that NaNs from 0·∞ on a box face drop out. `AVX2` selects the one-register
    /// version: set it only in code compiled for AVX2 (callers detect it at run time). `INT`
    /// (with `AVX2`, for rays whose `int_order` flag is set) reduces the distances as
    /// integers (the crate-private `hits_portable_in` explains why that is right).
    #[inline(always)]
    pub fn hits<const AVX2: bool, const INT: bool>(&self, r: &WideRay, t_max: f32) -> NodeHits {
        debug_assert!(!INT || (AVX2 && r.int_order));
        #[cfg(target_arch = "x86_64")]
        {
            if AVX2 && INT {
                // SAFETY: as below.
                unsafe { self.hits_avx2_int(r, t_max) }
            } else if AVX2 {
                // SAFETY: only instantiated with AVX2 inside functions compiled for AVX2,
                // which are called after run-time detection; the offsets in `r` keep the loads
                // inside `min`/`max` (48 floats at offset 0, 32-byte aligned rows).
                unsafe { self.hits_avx2(r, t_max) }
            } else {
                // SAFETY: SSE2 is part of the x86-64 baseline; loads as above.
                unsafe { self.hits_sse(r, t_max) }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.hits_portable(r, t_max)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn hits_avx2(&self, r: &WideRay, t_max: f32) -> NodeHits {
        use std::arch::x86_64::*;
        let base = self as *const Node8 as *const f32;
        let mut t0 = _mm256_setzero_ps();
        let mut t1 = _mm256_set1_ps(t_max);
        for axis in 0..3 {
            let o = _mm256_set1_ps(r.o[axis]);
            let lo = _mm256_load_ps(base.add(r.near[axis]));
            let hi = _mm256_load_ps(base.add(r.far[axis]));
            // (o − p)·(−inv), not p·inv − o·inv: the latter cancels and would lose rays
            // through box edges (and with them watertightness). o − p rather than p − o lets
            // the plane's load fold into the subtraction (see `WideRay::neg_inv`).
            let near = _mm256_mul_ps(_mm256_sub_ps(o, lo), _mm256_set1_ps(r.neg_inv[axis]));
            let far = _mm256_mul_ps(_mm256_sub_ps(o, hi), _mm256_set1_ps(r.neg_inv_far[axis]));
            // maxps/minps return their second operand when either is NaN.
            t0 = _mm256_max_ps(near, t0);
            t1 = _mm256_min_ps(far, t1);
        }
        let count = _mm256_load_si256(self.count.as_ptr() as *const __m256i);
        // The sign bits: interior children (and unused slots, which `mask` never has).
        let interior = _mm256_movemask_ps(_mm256_castsi256_ps(count)) as u32;
        let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32;
        let mut t = [0.0f32; WIDTH];
        _mm256_storeu_ps(t.as_mut_ptr(), t0);
        NodeHits { mask, interior, t }
    }

    /// [`Node8::hits_avx2`] with integer max/min (one cycle each where the float ones take
    /// four) and an integer comparison, for rays whose distances are never NaN.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    unsafe fn hits_avx2_int(&self, r: &WideRay, t_max: f32) -> NodeHits {
        use std::arch::x86_64::*;
        let base = self as *const Node8 as *const f32;
        let i = _mm256_castps_si256;
        let mut t0 = _mm256_setzero_si256();
        let mut t1 = i(_mm256_set1_ps(t_max));
        for axis in 0..3 {
            let o = _mm256_set1_ps(r.o[axis]);
            let lo = _mm256_load_ps(base.add(r.near[axis]));
            let hi = _mm256_load_ps(base.add(r.far[axis]));
            let near = _mm256_mul_ps(_mm256_sub_ps(o, lo), _mm256_set1_ps(r.neg_inv[axis]));
            let far = _mm256_mul_ps(_mm256_sub_ps(o, hi), _mm256_set1_ps(r.neg_inv_far[axis]));
            t0 = _mm256_max_epi32(i(near), t0);
            t1 = _mm256_min_epi32(i(far), t1);
        }
        let count = _mm256_load_si256(self.count.as_ptr() as *const __m256i);
        let interior = _mm256_movemask_ps(_mm256_castsi256_ps(count)) as u32;
        let out = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(t0, t1))) as u32;
        let mut t = [0.0f32; WIDTH];
        _mm256_storeu_ps(t.as_mut_ptr(), _mm256_castsi256_ps(t0));
        NodeHits {
            mask: !out & 0xFF,
            interior,
            t,
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn hits_sse(&self, r: &WideRay, t_max: f32) -> NodeHits {
        use std::arch::x86_64::*;
        let base = self as *const Node8 as *const f32;
        let mut out = NodeHits {
            mask: 0,
            interior: 0,
            t: [0.0; WIDTH],
        };
        for half in 0..2 {
            let mut t0 = _mm_setzero_ps();
            let mut t1 = _mm_set1_ps(t_max);
            for axis in 0..3 {
                let o = _mm_set1_ps(r.o[axis]);
                let lo = _mm_load_ps(base.add(r.near[axis] + 4 * half));
                let hi = _mm_load_ps(base.add(r.far[axis] + 4 * half));
                let near = _mm_mul_ps(_mm_sub_ps(o, lo), _mm_set1_ps(r.neg_inv[axis]));
                let far = _mm_mul_ps(_mm_sub_ps(o, hi), _mm_set1_ps(r.neg_inv_far[axis]));
                t0 = _mm_max_ps(near, t0);
                t1 = _mm_min_ps(far, t1);
            }
            let count = _mm_load_si128(self.count.as_ptr().add(4 * half) as *const __m128i);
            let interior = _mm_movemask_ps(_mm_castsi128_ps(count)) as u32;
            let mask = _mm_movemask_ps(_mm_cmple_ps(t0, t1)) as u32;
            out.mask |= mask << (4 * half);
            out.interior |= interior << (4 * half);
            _mm_storeu_ps(out.t.as_mut_ptr().add(4 * half), t0);
        }
        out
    }

    /// [`Node8::hits`] as plain lane loops in float order (the SSE test's operations in the
    /// same order, and the test on other architectures).
    #[inline(always)]
    #[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
    pub(crate) fn hits_portable(&self, r: &WideRay, t_max: f32) -> NodeHits {
        self.hits_portable_in(r, t_max, false)
    }

    /// The lane loops with float reductions (maxps and minps keep their second operand unless
    /// the first is beyond it, so when either is NaN) or, with `int`, the AVX2 integer ones:
    /// the float bits compared as `i32` (Embree's trick: one cycle per max or min instead of
    /// four). In integer order every negative float lies below every non-negative one, and
    /// non-negative floats keep their order. For rays that [`WideRay::int_order`] admits no
    /// distance is NaN, and:
    /// - t0 = max(0, near_x, near_y, near_z) starts at +0, so it is the float maximum;
    /// - t1 = min(t_max, far_x, far_y, far_z) is the float minimum when every far distance is
    ///   ≥ +0; otherwise it is negative as an integer, below t0, and the box is missed. Float
    ///   order misses it too, except when the negative far distance is −0 (a ray leaving the
    ///   box through the face its origin lies on, with a positive direction component: the
    ///   distance is +0·(−1/d)): float order then enters a box that holds no point at t > 0,
    ///   so integer order loses no hit.
    #[inline(always)]
    #[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
    pub(crate) fn hits_portable_in(&self, r: &WideRay, t_max: f32, int: bool) -> NodeHits {
        let mut t0 = [0.0f32; WIDTH];
        let mut t1 = [t_max; WIDTH];
        let flat = floats(self);
        let beyond = |a: f32, b: f32| {
            if int {
                (a.to_bits() as i32) > (b.to_bits() as i32)
            } else {
                a > b
            }
        };
        for axis in 0..3 {
            let (o, neg_inv, neg_inv_far) = (r.o[axis], r.neg_inv[axis], r.neg_inv_far[axis]);
            let lo = &flat[r.near[axis]..r.near[axis] + WIDTH];
            let hi = &flat[r.far[axis]..r.far[axis] + WIDTH];
            for lane in 0..WIDTH {
                let near = (o - lo[lane]) * neg_inv;
                let far = (o - hi[lane]) * neg_inv_far;
                t0[lane] = if beyond(near, t0[lane]) { near } else { t0[lane] };
                t1[lane] = if beyond(t1[lane], far) { far } else { t1[lane] };
            }
        }
        let (mut mask, mut interior) = (0, 0);
        for lane in 0..WIDTH {
            // Float order: t0 <= t1 (false for NaN); integer order: not t0 > t1.
            if if int {
                !beyond(t0[lane], t1[lane])
            } else {
                t0[lane] <= t1[lane]
            } {
                mask |= 1 << lane;
            }
            if self.count[lane] & INTERIOR != 0 {
                interior |= 1 << lane;
            }
        }
        NodeHits { mask, interior, t: t0 }
    }
}

/// The 48 box coordinates of a node as one array (min x, y, z lanes, then max).
#[inline(always)]
#[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
fn floats(n: &Node8) -> &[f32; 6 * WIDTH] {
    // SAFETY: `Node8` is `repr(C)` and starts with `min: [[f32; 8]; 3]` followed directly by
    // `max: [[f32; 8]; 3]` (no padding between f32 arrays), i.e. 48 consecutive f32.
    unsafe { &*(n as *const Node8 as *const [f32; 6 * WIDTH]) }
}

/// 1 + 2γ(4), folded into the reciprocal used for far slab planes: keeps the far distance
/// conservative under rounding. pbrt-v4 (§6.8.2) multiplies the far distance by 1 + 2γ(3)
/// after computing it; folding the factor into the reciprocal adds one rounding, covered by
/// γ(4) (then far·(1 − γ(4))·(1 + 2γ(4)) ≥ near·(1 + γ(3)) whenever far ≥ near).
const ROUND_UP: f32 = 1.0 + 2.0 * crate::math::gamma(4);

/// A ray prepared for wide box tests: origin, reciprocal direction, and for each axis the
/// offsets (in floats from the node's start) of the near and far slab planes, so that the
/// test loads them without branching (Williams et al. 2005's sign trick).
#[derive(Clone, Copy, Debug)]
pub struct WideRay {
    o: [f32; 3],
    /// −1/d: the distance to a plane p is (o − p)·(−1/d), which is exactly (p − o)·(1/d)
    /// except for the sign of a zero distance (o on the plane: o − p is +0, as p − o is), and
    /// which lets the plane's load fold into the subtraction (AVX subtracts its memory
    /// operand, so p − o would need a separate load).
    neg_inv: [f32; 3],
    /// `neg_inv`·[`ROUND_UP`], for the far planes.
    neg_inv_far: [f32; 3],
    near: [usize; 3],
    far: [usize; 3],
    /// The reciprocals are finite and non-zero (no direction component is zero, subnormal or
    /// infinite): then no distance (o − p)·(−1/d) is NaN (o − p is finite, or ±∞ in unused
    /// slots), and the AVX2 test may reduce them as integers.
    pub(crate) int_order: bool,
}

impl WideRay {
    /// True for rays the node test handles: a finite origin and a direction without NaN (±∞
    /// reciprocals of zero components are fine). Traversal answers "no hit" for the others,
    /// whose NaN distances would enter every child, unused slots included.
    #[inline(always)]
    pub fn traceable(ray: &Ray) -> bool {
        ray.o.is_finite() && !ray.d.is_nan()
    }

    /// Prepares `ray` (±∞ reciprocals for zero direction components are handled by the test).
    #[inline(always)]
    pub fn new(ray: &Ray) -> Self {
        let inv = ray.d.recip();
        // The reciprocal's sign, not `d < 0`: a component of −0.0 has the reciprocal −∞, so
        // its slabs must be taken in the negative order too (else every box is missed). Plain
        // arithmetic on whole words: byte fields read back as a vector stalled the load.
        let neg = |a: f32| (a < 0.0) as usize;
        let (nx, ny, nz) = (neg(inv.x), neg(inv.y), neg(inv.z));
        let upper = 3 * WIDTH;
        let inv_far = inv * ROUND_UP;
        Self {
            o: ray.o.to_array(),
            neg_inv: (-inv).to_array(),
            neg_inv_far: (-inv_far).to_array(),
            int_order: (inv_far.abs().cmplt(Vec3A::INFINITY) & inv.cmpne(Vec3A::ZERO)).all(),
            near: [upper * nx, WIDTH + upper * ny, 2 * WIDTH + upper * nz],
            far: [upper * (1 - nx), WIDTH + upper * (1 - ny), 2 * WIDTH + upper * (1 - nz)],
        }
    }
}

/// Bounds of a wide root.
pub fn bounds(nodes: &[Node8]) -> Aabb {
    let Some(n) = nodes.first() else { return Aabb::EMPTY };
    let mut b = Aabb::EMPTY;
    for lane in 0..WIDTH {
        if n.count[lane] != EMPTY {
            b = b.union(&Aabb {
                min: Vec3A::new(n.min[0][lane], n.min[1][lane], n.min[2][lane]),
                max: Vec3A::new(n.max[0][lane], n.max[1][lane], n.max[2][lane]),
            });
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// The SSE and AVX2 node tests agree exactly with the plain lane loops: same entered
    /// children, same interior mask, same entry distances, including axis-parallel rays
    /// (±0 direction components) and rays starting on box faces.
    #[test]
    fn simd_node_tests_match_the_lane_loops() {
        let mut rng = Rng::new(4, 4);
        let mut u = move || rng.uniform();
        let mut differ = 0;
        for i in 0..20_000 {
            let mut n = Node8::empty();
            for lane in 0..WIDTH {
                if (i + lane) % 7 == 3 {
                    continue; // an unused slot
                }
                for axis in 0..3 {
                    let a = u() * 4.0 - 2.0;
                    n.min[axis][lane] = a;
                    n.max[axis][lane] = a + u();
                }
                n.count[lane] = if lane % 3 == 0 {
                    INTERIOR | lane as u32
                } else {
                    (lane % 3) as u32
                };
                n.child[lane] = lane as u32;
            }
            let mut o = Vec3A::new(u(), u(), u()) * 6.0 - Vec3A::splat(3.0);
            if i % 11 == 0 {
                o.x = n.max[0][0]; // on a face
            }
            let mut d = crate::sampling::square_to_uniform_sphere(crate::math::Vec2::new(u(), u()));
            match i % 13 {
                0 => d.x = 0.0,
                1 => d.y = -0.0,
                2 => (d.x, d.z) = (0.0, -0.0),
                _ => {}
            }
            let r = WideRay::new(&Ray::new(o, d));
            let t_max = if i % 3 == 0 { u() * 5.0 } else { f32::INFINITY };
            let want = n.hits_portable(&r, t_max);
            let unused = (0..WIDTH).filter(|&l| n.count[l] == EMPTY).fold(0, |m, l| m | 1 << l);
            assert_eq!(want.mask & unused, 0, "an unused slot was entered, case {i}");
            let check = |got: NodeHits, want: NodeHits, what: &str| {
                assert_eq!((got.mask, got.interior), (want.mask, want.interior), "{what}, case {i}");
                for lane in 0..WIDTH {
                    if want.mask & (1 << lane) != 0 {
                        assert_eq!(got.t[lane].to_bits(), want.t[lane].to_bits(), "{what}, case {i}");
                    }
                }
            };
            #[cfg(target_arch = "x86_64")]
            {
                check(n.hits::<false, false>(&r, t_max), want, "SSE");
                if crate::accel::tri_simd::has_avx2() {
                    // SAFETY: AVX2 was detected.
                    check(unsafe { n.hits_avx2(&r, t_max) }, want, "AVX2");
                }
            }
            check(n.hits_portable(&r, t_max), want, "portable");
            assert_eq!(r.int_order, d.cmpne(Vec3A::ZERO).all(), "case {i}");
            if r.int_order {
                // The integer order enters what the float order enters, except boxes that
                // the ray leaves at t = 0 (its origin on a face, case 11k).
                let int = n.hits_portable_in(&r, t_max, true);
                assert_eq!(int.mask & !want.mask, 0, "case {i}");
                if i % 11 != 0 {
                    assert_eq!(int.mask, want.mask, "case {i}");
                }
                differ += (int.mask != want.mask) as u32;
                #[cfg(target_arch = "x86_64")]
                if crate::accel::tri_simd::has_avx2() {
                    // SAFETY: AVX2 was detected.
                    check(unsafe { n.hits_avx2_int(&r, t_max) }, int, "AVX2, integer order");
                }
            }
        }
        assert!(
            differ > 0,
            "the cases where the two orders differ must be tested: {differ}"
        );
    }

    /// Where the orders differ: a ray leaving a box through the face its origin lies on, with
    /// a positive direction component (far distance +0·(−1/d) = −0), enters it in float order
    /// and not in integer order; leaving with a negative component (+0), or entering through
    /// that face, it enters in both.
    #[test]
    fn integer_order_skips_only_boxes_left_at_t_zero() {
        let mut n = Node8::empty();
        for axis in 0..3 {
            n.min[axis][0] = 0.0;
            n.max[axis][0] = 1.0;
        }
        n.count[0] = 1;
        let ray = |o: [f32; 3], d: [f32; 3]| WideRay::new(&Ray::new(Vec3A::from(o), Vec3A::from(d).normalize()));
        let cases = [
            // (ray, float order enters, integer order enters)
            (ray([0.0, 0.5, 0.5], [-1.0, 0.1, 0.1]), true, true),
            (ray([1.0, 0.5, 0.5], [1.0, 0.1, 0.1]), true, false),
            (ray([0.0, 0.5, 0.5], [1.0, 0.1, 0.1]), true, true),
            (ray([1.5, 0.5, 0.5], [1.0, 0.1, 0.1]), false, false),
        ];
        for (k, (r, float, int)) in cases.iter().enumerate() {
            assert!(r.int_order);
            assert_eq!(n.hits_portable(r, f32::INFINITY).mask, *float as u32, "case {k}");
            assert_eq!(n.hits_portable_in(r, f32::INFINITY, true).mask, *int as u32, "case {k}");
            #[cfg(target_arch = "x86_64")]
            if crate::accel::tri_simd::has_avx2() {
                // SAFETY: AVX2 was detected.
                assert_eq!(
                    unsafe { n.hits_avx2_int(r, f32::INFINITY) }.mask,
                    *int as u32,
                    "case {k}"
                );
            }
        }
        // A zero direction component (a ray in a face's plane: 0·∞ = NaN) takes the float order.
        assert!(!ray([1.0, 0.5, -1.0], [0.0, 0.1, 1.0]).int_order);
    }
}
