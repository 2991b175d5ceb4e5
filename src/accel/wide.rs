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

    /// Entry distances of the ray into the four child boxes (∞ where it misses or where the
    /// entry lies beyond `t_max`). Written as four-lane loops with ordered comparisons so that
    /// they compile to packed SSE/NEON min/max; NaNs from 0·∞ on a box face compare false and
    /// drop out, as in the scalar slab test.
    #[inline(always)]
    pub fn intersect(&self, r: &WideRay, t_max: f32) -> [f32; 4] {
        let mut t0 = [0.0f32; 4];
        let mut t1 = [t_max; 4];
        for axis in 0..3 {
            let (o, inv) = (r.o[axis], r.inv[axis]);
            let (lo, hi) = if r.neg[axis] {
                (&self.max[axis], &self.min[axis])
            } else {
                (&self.min[axis], &self.max[axis])
            };
            for lane in 0..4 {
                // (p − o)·inv, not p·inv − o·inv: the latter cancels and would lose rays
                // through box edges (and with them watertightness).
                let near = (lo[lane] - o) * inv;
                let far = (hi[lane] - o) * inv * ROUND_UP;
                t0[lane] = if near > t0[lane] { near } else { t0[lane] };
                t1[lane] = if far < t1[lane] { far } else { t1[lane] };
            }
        }
        let mut out = [f32::INFINITY; 4];
        for lane in 0..4 {
            out[lane] = if t0[lane] <= t1[lane] { t0[lane] } else { f32::INFINITY };
        }
        out
    }
}

/// 1 + 2γ(3): keeps the far slab distance conservative under rounding (pbrt-v4 §6.8.2).
const ROUND_UP: f32 = 1.0 + 2.0 * crate::math::gamma(3);

/// A ray prepared for 4-wide box tests: origin, reciprocal direction, and which slab face is
/// near on each axis.
#[derive(Clone, Copy, Debug)]
pub struct WideRay {
    o: [f32; 3],
    inv: [f32; 3],
    neg: [bool; 3],
}

impl WideRay {
    /// Prepares `ray` (±∞ reciprocals for zero direction components are handled by the test).
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let inv = ray.d.recip();
        Self {
            o: ray.o.to_array(),
            inv: inv.to_array(),
            // The sign bit, not `d < 0`: a component of −0.0 has the reciprocal −∞, so its
            // slabs must be taken in the negative order too (else every box is missed).
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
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
