//! Binned SAH construction of [`Bvh`] (Wald 2007), parallel over subtrees with rayon.
//!
//! At every node the primitives' centroids are binned into 16 slabs along each axis, the
//! surface area heuristic cost(split) = 1 + (A_L·C(N_L) + A_R·C(N_R))/A is evaluated at the 15
//! bin boundaries of all three axes, and the node becomes a leaf when that is no cheaper than
//! intersecting its N primitives (cost C(N)) and N is small. C(N) = ⌈N/B⌉ counts the SIMD
//! blocks of B primitives that are tested at once (B = 4 for triangle leaves, as in Embree's
//! builders; B = 1 for primitives tested one by one). Subtrees with many primitives are
//! built in parallel and spliced together; depth is capped so traversal stacks cannot overflow.

use super::bvh::Node;
use crate::math::{Aabb, Vec3A};

const BINS: usize = 16;
/// Leaves never hold more than this many primitives unless they cannot be split.
const MAX_LEAF: usize = 8;
/// Depth cap (bounds the traversal stacks: at most three pushes per level).
const MAX_DEPTH: u32 = 60;
/// Subtrees with more primitives than this are built in parallel.
const PARALLEL_BELOW: usize = 16 * 1024;
/// Cost of visiting a node relative to intersecting a primitive: 1 (measured: smaller values
/// make one-triangle leaves and deeper trees that trace no faster and take more memory).
const TRAVERSAL_COST: f32 = 1.0;

#[derive(Clone, Copy, Debug)]
struct PrimRef {
    min: Vec3A,
    max: Vec3A,
    index: u32,
}

impl PrimRef {
    #[inline]
    fn centroid(&self) -> Vec3A {
        0.5 * (self.min + self.max)
    }
}

/// Builds the binary tree over `bounds` (empty or non-finite boxes are left out); returns
/// the nodes and the primitive indices in leaf order. Leaves are costed in blocks of `block`
/// primitives.
pub fn build(bounds: &[Aabb], block: u32) -> (Vec<Node>, Vec<u32>) {
    let mut refs: Vec<PrimRef> = bounds
        .iter()
        .enumerate()
        .filter(|(_, b)| !b.is_empty() && b.min.is_finite() && b.max.is_finite())
        .map(|(i, b)| PrimRef {
            min: b.min,
            max: b.max,
            index: i as u32,
        })
        .collect();
    if refs.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mut nodes = Vec::with_capacity(2 * refs.len() / MAX_LEAF.min(4) + 1);
    let cost = Cost { block: block.max(1) };
    build_node(&mut refs, 0, 0, &mut nodes, cost);
    let order = refs.iter().map(|r| r.index).collect();
    (nodes, order)
}

/// The leaf cost model: primitives are intersected `block` at a time.
#[derive(Clone, Copy, Debug)]
struct Cost {
    block: u32,
}

impl Cost {
    /// Cost of intersecting `n` primitives, in units of one block test.
    #[inline]
    fn leaf(self, n: u32) -> f32 {
        n.div_ceil(self.block) as f32
    }
}

fn surface_area(min: Vec3A, max: Vec3A) -> f32 {
    let d = (max - min).max(Vec3A::ZERO);
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

/// Appends the subtree over `refs` (whose first element is primitive `base` of the final
/// order) to `out`; node indices are relative to `out`'s start.
fn build_node(refs: &mut [PrimRef], base: u32, depth: u32, out: &mut Vec<Node>, cost: Cost) {
    let (mut bmin, mut bmax) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    let (mut cmin, mut cmax) = (bmin, bmax);
    for r in refs.iter() {
        bmin = bmin.min(r.min);
        bmax = bmax.max(r.max);
        let c = r.centroid();
        cmin = cmin.min(c);
        cmax = cmax.max(c);
    }
    let n = refs.len();
    let leaf = |out: &mut Vec<Node>| {
        out.push(Node {
            min: bmin.to_array(),
            offset: base,
            max: bmax.to_array(),
            count: n as u32,
        });
    };
    if n == 1 || depth >= MAX_DEPTH {
        return leaf(out);
    }
    let split = find_split(refs, cmin, cmax, bmin, bmax, cost);
    let mid = match split {
        Some((axis, bin, c)) if c < cost.leaf(n as u32) || n > MAX_LEAF => {
            let scale = BINS as f32 / (cmax[axis] - cmin[axis]);
            let m = partition(refs, |r| bin_of(r.centroid()[axis], cmin[axis], scale) <= bin);
            (m, axis)
        }
        Some(_) => return leaf(out),
        None if n <= MAX_LEAF => return leaf(out),
        // All centroids coincide: halve by count.
        None => (n / 2, 0),
    };
    let (m, axis) = mid;
    let me = out.len();
    out.push(Node {
        min: bmin.to_array(),
        offset: 0,
        max: bmax.to_array(),
        count: (axis as u32) << 30,
    });
    let (left, right) = refs.split_at_mut(m);
    if n > PARALLEL_BELOW {
        let (mut lv, mut rv) = (Vec::new(), Vec::new());
        rayon::join(
            || build_node(left, base, depth + 1, &mut lv, cost),
            || build_node(right, base + m as u32, depth + 1, &mut rv, cost),
        );
        let l_start = out.len() as u32;
        splice(out, &lv, l_start);
        let r_start = out.len() as u32;
        splice(out, &rv, r_start);
        out[me].offset = r_start;
    } else {
        build_node(left, base, depth + 1, out, cost);
        out[me].offset = out.len() as u32;
        build_node(right, base + m as u32, depth + 1, out, cost);
    }
}

/// Appends `sub` (indices relative to its own start) at position `start` of `out`.
fn splice(out: &mut Vec<Node>, sub: &[Node], start: u32) {
    out.extend(sub.iter().map(|n| {
        let mut n = *n;
        if !n.is_leaf() {
            n.offset += start;
        }
        n
    }));
}

#[inline]
fn bin_of(c: f32, min: f32, scale: f32) -> usize {
    (((c - min) * scale) as usize).min(BINS - 1)
}

/// The best (axis, last bin of the left side, SAH cost in units of primitive intersections).
fn find_split(
    refs: &[PrimRef],
    cmin: Vec3A,
    cmax: Vec3A,
    bmin: Vec3A,
    bmax: Vec3A,
    cost: Cost,
) -> Option<(usize, usize, f32)> {
    let area = surface_area(bmin, bmax);
    let mut best: Option<(usize, usize, f32)> = None;
    for axis in 0..3 {
        let extent = cmax[axis] - cmin[axis];
        if extent.is_nan() || extent <= 0.0 || !extent.is_finite() {
            continue;
        }
        let scale = BINS as f32 / extent;
        let mut counts = [0u32; BINS];
        let mut mins = [Vec3A::splat(f32::INFINITY); BINS];
        let mut maxs = [Vec3A::splat(f32::NEG_INFINITY); BINS];
        for r in refs {
            let b = bin_of(r.centroid()[axis], cmin[axis], scale);
            counts[b] += 1;
            mins[b] = mins[b].min(r.min);
            maxs[b] = maxs[b].max(r.max);
        }
        // Sweep from the right: area × count of bins i+1.. for every boundary i.
        let mut right_cost = [0.0f32; BINS];
        let (mut rmin, mut rmax, mut rc) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY), 0u32);
        for i in (1..BINS).rev() {
            rmin = rmin.min(mins[i]);
            rmax = rmax.max(maxs[i]);
            rc += counts[i];
            right_cost[i - 1] = if rc > 0 {
                surface_area(rmin, rmax) * cost.leaf(rc)
            } else {
                0.0
            };
        }
        let (mut lmin, mut lmax, mut lc) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY), 0u32);
        for i in 0..BINS - 1 {
            lmin = lmin.min(mins[i]);
            lmax = lmax.max(maxs[i]);
            lc += counts[i];
            if lc == 0 || lc as usize == refs.len() {
                continue;
            }
            let c = TRAVERSAL_COST
                + (surface_area(lmin, lmax) * cost.leaf(lc) + right_cost[i]) / area.max(f32::MIN_POSITIVE);
            if best.is_none_or(|b| c < b.2) {
                best = Some((axis, i, c));
            }
        }
    }
    best
}

/// Moves the elements satisfying `left` to the front; returns how many there are.
fn partition(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let (mut i, mut j) = (0, refs.len());
    while i < j {
        if left(&refs[i]) {
            i += 1;
        } else {
            j -= 1;
            refs.swap(i, j);
        }
    }
    i
}
