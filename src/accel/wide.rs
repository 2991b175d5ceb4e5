//! The 4-wide BVH that traversal uses: the binary SAH tree collapsed so that every node holds
//! up to four children whose boxes are tested together (structure of arrays, one SIMD lane
//! per child; the four-lane loops below compile to SSE on any x86-64 and to NEON on ARM, so
//! no run-time CPU detection is needed). Collapsing follows Wald et al. 2008 ("Getting rid of
//! packets"): a node repeatedly adopts the grandchildren of its largest-area interior child.

use super::bvh::Node;
use crate::math::{Aabb, Ray, Vec3A};

/// A node with four child slots; box coordinates in lanes, one lane per child.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Node4 {
    /// Lower corners: x, y, z lanes.
    pub min: [[f32; 4]; 3],
    /// Upper corners.
    pub max: [[f32; 4]; 3],
    /// Interior child: node index. Leaf child: first primitive in the order array.
    pub child: [u32; 4],
    /// 0 for an interior child, the primitive count for a leaf, `EMPTY` for an unused slot.
    pub count: [u32; 4],
}

/// Marks an unused child slot (its box is empty, so it is never entered).
pub const EMPTY: u32 = u32::MAX;

impl Node4 {
    fn empty() -> Self {
        Node4 {
            min: [[f32::INFINITY; 4]; 3],
            max: [[f32::NEG_INFINITY; 4]; 3],
            child: [0; 4],
            count: [EMPTY; 4],
        }
    }

    /// The slab test of the ray against the four child boxes: a bit mask of the children
    /// entered before `t_max` (bit i for slot i, unused slots excluded) and the entry
    /// distances (meaningful only where the bit is set). Kay & Kajiya slabs with ordered
    /// min/max so that NaNs from 0·∞ on a box face drop out: SSE on x86-64 (part of the
    /// baseline, no detection needed), four-lane loops elsewhere.
    #[inline(always)]
    pub fn hits(&self, r: &WideRay, t_max: f32) -> (u32, [f32; 4]) {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: SSE2 is part of the x86-64 baseline; the offsets in `r` are below 24 so
            // every load stays inside `self.min`/`self.max` (24 aligned floats at offset 0).
            unsafe { self.hits_sse(r, t_max) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.hits_portable(r, t_max)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn hits_sse(&self, r: &WideRay, t_max: f32) -> (u32, [f32; 4]) {
        use std::arch::x86_64::*;
        let base = self as *const Node4 as *const f32;
        let mut t0 = _mm_setzero_ps();
        let mut t1 = _mm_set1_ps(t_max);
        for axis in 0..3 {
            let o = _mm_set1_ps(r.o[axis]);
            let inv = _mm_set1_ps(r.inv[axis]);
            let lo = _mm_load_ps(base.add(r.near[axis] as usize));
            let hi = _mm_load_ps(base.add(r.far[axis] as usize));
            // (p − o)·inv, not p·inv − o·inv: the latter cancels and would lose rays
            // through box edges (and with them watertightness).
            let near = _mm_mul_ps(_mm_sub_ps(lo, o), inv);
            let far = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(hi, o), inv), _mm_set1_ps(ROUND_UP));
            // maxps/minps return their second operand when either is NaN.
            t0 = _mm_max_ps(near, t0);
            t1 = _mm_min_ps(far, t1);
        }
        let count = _mm_load_si128(self.count.as_ptr() as *const __m128i);
        let empty = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(count, _mm_set1_epi32(-1)))) as u32;
        let mask = _mm_movemask_ps(_mm_cmple_ps(t0, t1)) as u32 & !empty;
        let mut t = [0.0f32; 4];
        _mm_storeu_ps(t.as_mut_ptr(), t0);
        (mask, t)
    }

    /// [`Node4::hits`] as plain four-lane loops (the same operations in the same order).
    #[inline(always)]
    #[allow(dead_code)] // the reference for the SSE version, and the path on other targets
    pub(crate) fn hits_portable(&self, r: &WideRay, t_max: f32) -> (u32, [f32; 4]) {
        let mut t0 = [0.0f32; 4];
        let mut t1 = [t_max; 4];
        let flat: &[f32; 24] = bytemuck_floats(self);
        for axis in 0..3 {
            let (o, inv) = (r.o[axis], r.inv[axis]);
            let lo = &flat[r.near[axis] as usize..r.near[axis] as usize + 4];
            let hi = &flat[r.far[axis] as usize..r.far[axis] as usize + 4];
            for lane in 0..4 {
                let near = (lo[lane] - o) * inv;
                let far = (hi[lane] - o) * inv * ROUND_UP;
                t0[lane] = if near > t0[lane] { near } else { t0[lane] };
                t1[lane] = if far < t1[lane] { far } else { t1[lane] };
            }
        }
        let mut mask = 0;
        for lane in 0..4 {
            if t0[lane] <= t1[lane] && self.count[lane] != EMPTY {
                mask |= 1 << lane;
            }
        }
        (mask, t0)
    }

    /// Bit i set when slot i holds an interior child.
    #[inline(always)]
    pub fn interior_mask(&self) -> u32 {
        (self.count[0] == 0) as u32
            | ((self.count[1] == 0) as u32) << 1
            | ((self.count[2] == 0) as u32) << 2
            | ((self.count[3] == 0) as u32) << 3
    }
}

/// The 24 box coordinates of a node as one array (min x, y, z lanes, then max).
#[inline(always)]
fn bytemuck_floats(n: &Node4) -> &[f32; 24] {
    // SAFETY: `Node4` is `repr(C)` and starts with `min: [[f32; 4]; 3]` followed directly by
    // `max: [[f32; 4]; 3]` (no padding between f32 arrays), i.e. 24 consecutive f32.
    unsafe { &*(n as *const Node4 as *const [f32; 24]) }
}

/// 1 + 2γ(3): keeps the far slab distance conservative under rounding (pbrt-v4 §6.8.2).
const ROUND_UP: f32 = 1.0 + 2.0 * crate::math::gamma(3);

/// A ray prepared for 4-wide box tests: origin, reciprocal direction, and for each axis the
/// offsets (in floats from the node's start) of the near and far slab planes, so that the
/// test loads them without branching (Williams et al. 2005's sign trick).
#[derive(Clone, Copy, Debug)]
pub struct WideRay {
    o: [f32; 3],
    inv: [f32; 3],
    near: [u8; 3],
    far: [u8; 3],
}

impl WideRay {
    /// Prepares `ray` (±∞ reciprocals for zero direction components are handled by the test).
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let inv = ray.d.recip().to_array();
        let mut near = [0u8; 3];
        let mut far = [0u8; 3];
        for axis in 0..3 {
            // The sign bit, not `d < 0`: a component of −0.0 has the reciprocal −∞, so its
            // slabs must be taken in the negative order too (else every box is missed).
            let neg = inv[axis] < 0.0;
            let (lo, hi) = (4 * axis as u8, 12 + 4 * axis as u8);
            (near[axis], far[axis]) = if neg { (hi, lo) } else { (lo, hi) };
        }
        Self {
            o: ray.o.to_array(),
            inv,
            near,
            far,
        }
    }
}

/// Collapses a binary tree (root at 0) into 4-wide nodes (root at 0).
pub fn collapse(binary: &[Node]) -> Vec<Node4> {
    let mut out = Vec::with_capacity(binary.len() / 2 + 1);
    if binary.is_empty() {
        return out;
    }
    if binary[0].is_leaf() {
        // A single leaf: a root with one leaf child.
        let mut n = Node4::empty();
        set_child(&mut n, 0, &binary[0], 0, binary[0].prim_count());
        out.push(n);
        return out;
    }
    out.push(Node4::empty());
    collapse_into(binary, 0, 0, &mut out);
    out
}

fn children(binary: &[Node], i: usize) -> [usize; 2] {
    [i + 1, binary[i].offset as usize]
}

fn area(n: &Node) -> f32 {
    let d = (Vec3A::from_array(n.max) - Vec3A::from_array(n.min)).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

fn set_child(w: &mut Node4, lane: usize, n: &Node, child: u32, count: u32) {
    for axis in 0..3 {
        w.min[axis][lane] = n.min[axis];
        w.max[axis][lane] = n.max[axis];
    }
    w.child[lane] = child;
    w.count[lane] = count;
}

/// Fills wide node `w` from the interior binary node `b`, then its interior children.
fn collapse_into(binary: &[Node], b: usize, w: usize, out: &mut Vec<Node4>) {
    let mut kids: Vec<usize> = children(binary, b).to_vec();
    while kids.len() < 4 {
        // Open the interior child with the largest surface area.
        let Some((k, _)) = kids
            .iter()
            .enumerate()
            .filter(|(_, &c)| !binary[c].is_leaf())
            .max_by(|a, b| area(&binary[*a.1]).total_cmp(&area(&binary[*b.1])))
        else {
            break;
        };
        let c = kids.swap_remove(k);
        kids.extend(children(binary, c));
    }
    let mut pending = Vec::new();
    for (lane, &c) in kids.iter().enumerate() {
        let n = &binary[c];
        if n.is_leaf() {
            set_child(&mut out[w], lane, n, n.offset, n.prim_count());
        } else {
            let idx = out.len();
            out.push(Node4::empty());
            set_child(&mut out[w], lane, n, idx as u32, 0);
            pending.push((c, idx));
        }
    }
    for (c, idx) in pending {
        collapse_into(binary, c, idx, out);
    }
}

/// Bounds of a wide root.
pub fn bounds(nodes: &[Node4]) -> Aabb {
    let Some(n) = nodes.first() else { return Aabb::EMPTY };
    let mut b = Aabb::EMPTY;
    for lane in 0..4 {
        if n.count[lane] != EMPTY {
            b = b.union(&Aabb {
                min: Vec3A::new(n.min[0][lane], n.min[1][lane], n.min[2][lane]),
                max: Vec3A::new(n.max[0][lane], n.max[1][lane], n.max[2][lane]),
            });
        }
    }
    b
}
