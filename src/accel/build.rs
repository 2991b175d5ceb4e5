//! Binned SAH construction of [`Bvh`] (Wald 2007), parallel over subtrees with rayon.
//!
//! At every node the primitives' centroids are binned into 16 slabs along each axis, the
//! surface area heuristic cost(split) = ½ + (A_L·N_L + A_R·N_R)/A is evaluated at the 15 bin
//! boundaries of all three axes, and the node becomes a leaf when that is no cheaper than
//! intersecting its N primitives (cost N) and N is small. Subtrees with many primitives are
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
/// the nodes and the primitive indices in leaf order.
pub fn build(bounds: &[Aabb]) -> (Vec<Node>, Vec<u32>) {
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
    build_node(&mut refs, 0, 0, &mut nodes);
    let order = refs.iter().map(|r| r.index).collect();
    (nodes, order)
}

fn surface_area(min: Vec3A, max: Vec3A) -> f32 {
    let d = (max - min).max(Vec3A::ZERO);
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

/// Appends the subtree over `refs` (whose first element is primitive `base` of the final
/// order) to `out`; node indices are relative to `out`'s start.
fn build_node(refs: &mut [PrimRef], base: u32, depth: u32, out: &mut Vec<Node>) {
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
    let split = find_split(refs, cmin, cmax, bmin, bmax);
    let mid = match split {
        Some((axis, bin, cost)) if cost < n as f32 || n > MAX_LEAF => {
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
            || build_node(left, base, depth + 1, &mut lv),
            || build_node(right, base + m as u32, depth + 1, &mut rv),
        );
        let l_start = out.len() as u32;
        splice(out, &lv, l_start);
        let r_start = out.len() as u32;
        splice(out, &rv, r_start);
        out[me].offset = r_start;
    } else {
        build_node(left, base, depth + 1, out);
        out[me].offset = out.len() as u32;
        build_node(right, base + m as u32, depth + 1, out);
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
fn find_split(refs: &[PrimRef], cmin: Vec3A, cmax: Vec3A, bmin: Vec3A, bmax: Vec3A) -> Option<(usize, usize, f32)> {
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
                surface_area(rmin, rmax) * rc as f32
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
            let cost =
                TRAVERSAL_COST + (surface_area(lmin, lmax) * lc as f32 + right_cost[i]) / area.max(f32::MIN_POSITIVE);
            if best.is_none_or(|b| cost < b.2) {
                best = Some((axis, i, cost));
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
