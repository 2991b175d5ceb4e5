//! Binned SAH construction of [`Bvh`](super::Bvh) (Wald 2007, "On fast Construction of
//! SAH-based Bounding Volume Hierarchies"), parallel over subtrees with rayon.
//!
//! At every node the primitives' centroids are binned into 32 slabs along each axis (16 in
//! nodes of at most 4096 primitives; one pass over the primitives for all three axes), the surface area heuristic
//! cost(split) = 1 + (A_L·C(N_L) + A_R·C(N_R))/A is evaluated at the 15 bin boundaries of all
//! three axes, and the node becomes a leaf when that is no cheaper than intersecting its N
//! primitives (cost C(N)) and N is small. C(N) = ⌈N/B⌉ counts the SIMD blocks of B primitives
//! that are tested at once (B = 4 for triangle leaves, as in Embree's builders; B = 1 for
//! primitives tested one by one). The partition pass also computes both children's boxes and
//! centroid bounds, so every node costs two passes over its primitives (bin, partition).
//! Subtrees with many primitives are built in parallel and spliced together; depth is capped
//! so traversal stacks cannot overflow.

use super::bvh::Node;
use crate::math::{Aabb, Vec3A, Vec4};

/// Bins per axis for nodes with more than `FINE_ABOVE` primitives (where the tree's quality
/// is decided), and for the others (where the per-node sweep over the bins dominates).
const FINE_BINS: usize = 32;
const COARSE_BINS: usize = 16;
const FINE_ABOVE: usize = 4096;
/// Leaves never hold more than this many primitives unless they cannot be split.
const MAX_LEAF: usize = 8;
/// Depth cap (bounds the traversal stacks: at most seven pushes per level).
const MAX_DEPTH: u32 = 60;
/// Subtrees with more primitives than this are built in parallel.
const PARALLEL_BELOW: usize = 16 * 1024;
/// Cost of visiting a node relative to intersecting a primitive (block): 1 (measured:
/// smaller values make one-triangle leaves and deeper trees that trace no faster and take
/// more memory).
pub(super) const TRAVERSAL_COST: f32 = 1.0;

/// A primitive's box, 32 bytes: the primitive's index rides in the w lane of `min`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct PrimRef {
    min: Vec4,
    max: Vec4,
}

impl PrimRef {
    /// The lower corner, with 0 in place of the index riding in `min.w`: as a float that
    /// index is usually subnormal, and every float operation on a subnormal lane costs a
    /// microcode assist (it was most of the binning's time).
    #[inline(always)]
    fn lo(&self) -> Vec3A {
        Vec3A::from_vec4(self.min.with_w(0.0))
    }

    #[inline(always)]
    fn hi(&self) -> Vec3A {
        Vec3A::from_vec4(self.max)
    }

    /// True for the placeholders of boxes left out (see [`build_with`]).
    #[inline(always)]
    fn is_placeholder(&self) -> bool {
        self.min.x.is_nan()
    }

    #[inline(always)]
    fn index(&self) -> u32 {
        self.min.w.to_bits()
    }

    /// Twice the centroid (the factor ½ cancels in the binning).
    #[inline(always)]
    fn centroid2(&self) -> Vec3A {
        self.lo() + self.hi()
    }
}

/// A node's box and the bounds of its primitives' (doubled) centroids.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    bmin: Vec3A,
    bmax: Vec3A,
    cmin: Vec3A,
    cmax: Vec3A,
}

impl Bounds {
    const EMPTY: Bounds = Bounds {
        bmin: Vec3A::INFINITY,
        bmax: Vec3A::NEG_INFINITY,
        cmin: Vec3A::INFINITY,
        cmax: Vec3A::NEG_INFINITY,
    };

    #[inline(always)]
    fn grow(&mut self, r: &PrimRef) {
        self.bmin = self.bmin.min(r.lo());
        self.bmax = self.bmax.max(r.hi());
        let c = r.centroid2();
        self.cmin = self.cmin.min(c);
        self.cmax = self.cmax.max(c);
    }

    fn union(&self, o: &Bounds) -> Bounds {
        Bounds {
            bmin: self.bmin.min(o.bmin),
            bmax: self.bmax.max(o.bmax),
            cmin: self.cmin.min(o.cmin),
            cmax: self.cmax.max(o.cmax),
        }
    }

    fn of(refs: &[PrimRef]) -> Bounds {
        let mut b = Bounds::EMPTY;
        for r in refs {
            b.grow(r);
        }
        b
    }
}

/// [`build_with`] over the boxes of a slice.
#[cfg(test)]
pub fn build(bounds: &[Aabb], block: u32) -> (Vec<Node>, Vec<u32>) {
    build_with(bounds.len() as u32, |i| bounds[i as usize], block)
}

/// Builds the binary tree over primitives 0..`n` whose boxes `bounds_of` gives (called once
/// each, in parallel, as the primitive references are written: no array of boxes in
/// between); empty or non-finite boxes are left out. Returns the nodes and the primitive
/// indices in leaf order. Leaves are costed in blocks of `block` primitives.
pub fn build_with(n: u32, bounds_of: impl Fn(u32) -> Aabb + Sync, block: u32) -> (Vec<Node>, Vec<u32>) {
    use rayon::prelude::*;
    // One indexed collect (written in place, where a filtered one gathers pieces and copies
    // them: a fifth of a one-thread build), the boxes to leave out kept as placeholders with
    // a NaN corner, and then dropped in the rare case that there are any.
    // Written in place into memory asked to be backed by huge pages (like the arrays of the
    // final hierarchy): each 4 KB page first written costs a page fault.
    let mut refs: Vec<PrimRef> = Vec::with_capacity(n as usize);
    super::huge_pages::advise(&mut refs);
    (0..n)
        .into_par_iter()
        .map(|i| {
            let b = bounds_of(i);
            let keep = !b.is_empty() && b.min.is_finite() && b.max.is_finite();
            PrimRef {
                min: if keep { b.min } else { Vec3A::NAN }.extend(f32::from_bits(i)),
                max: b.max.extend(0.0),
            }
        })
        .collect_into_vec(&mut refs);
    let (b, dropped) = refs
        .par_chunks(PARALLEL_BELOW)
        .map(|chunk| {
            let (mut b, mut dropped) = (Bounds::EMPTY, 0usize);
            for r in chunk {
                if r.is_placeholder() {
                    dropped += 1;
                } else {
                    b.grow(r);
                }
            }
            (b, dropped)
        })
        .reduce(|| (Bounds::EMPTY, 0), |(a, m), (b, n)| (a.union(&b), m + n));
    if dropped > 0 {
        refs.retain(|r| !r.is_placeholder());
    }
    if refs.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mut nodes = Vec::with_capacity(2 * refs.len() / MAX_LEAF.min(4) + 1);
    super::huge_pages::advise(&mut nodes);
    let cost = Cost { block: block.max(1) };
    build_node(&mut refs, b, 0, 0, &mut nodes, cost);
    let order = refs.par_iter().map(|r| r.index()).collect();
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

fn half_area(min: Vec3A, max: Vec3A) -> f32 {
    let d = (max - min).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Appends the subtree over `refs` (bounded by `b`; its first element is primitive `base` of
/// the final order) to `out`; node indices are relative to `out`'s start.
fn build_node(refs: &mut [PrimRef], b: Bounds, base: u32, depth: u32, out: &mut Vec<Node>, cost: Cost) {
    let n = refs.len();
    let leaf = |out: &mut Vec<Node>| {
        out.push(Node {
            min: b.bmin.to_array(),
            offset: base,
            max: b.bmax.to_array(),
            count: n as u32,
        });
    };
    // At most one block: no split can be cheaper than the leaf (a split costs the traversal
    // step plus at least one block), so the binning is skipped; the tree is the same.
    if n as u32 <= cost.block || depth >= MAX_DEPTH {
        return leaf(out);
    }
    let bins = if n > FINE_ABOVE { FINE_BINS } else { COARSE_BINS };
    let split = if bins == FINE_BINS {
        find_split::<FINE_BINS>(refs, &b, cost)
    } else {
        find_split::<COARSE_BINS>(refs, &b, cost)
    };
    let (m, axis, lb, rb) = match split {
        Some((axis, bin, c)) if c < cost.leaf(n as u32) || n > MAX_LEAF => {
            let scale = bins as f32 / (b.cmax[axis] - b.cmin[axis]);
            match partition(refs, axis, bin, b.cmin[axis], scale, bins) {
                // Both sides are non-empty by construction of the split; halve if not.
                (m, lb, rb) if m > 0 && m < n => (m, axis, lb, rb),
                _ => (n / 2, 0, Bounds::of(&refs[..n / 2]), Bounds::of(&refs[n / 2..])),
            }
        }
        Some(_) => return leaf(out),
        None if n <= MAX_LEAF => return leaf(out),
        // All centroids coincide: halve by count.
        None => {
            let m = n / 2;
            (m, 0, Bounds::of(&refs[..m]), Bounds::of(&refs[m..]))
        }
    };
    let me = out.len();
    out.push(Node {
        min: b.bmin.to_array(),
        offset: 0,
        max: b.bmax.to_array(),
        count: (axis as u32) << 30,
    });
    let (left, right) = refs.split_at_mut(m);
    if n > PARALLEL_BELOW {
        let (mut lv, mut rv) = (Vec::new(), Vec::new());
        rayon::join(
            || build_node(left, lb, base, depth + 1, &mut lv, cost),
            || build_node(right, rb, base + m as u32, depth + 1, &mut rv, cost),
        );
        let l_start = out.len() as u32;
        splice(out, &lv, l_start);
        let r_start = out.len() as u32;
        splice(out, &rv, r_start);
        out[me].offset = r_start;
    } else {
        build_node(left, lb, base, depth + 1, out, cost);
        out[me].offset = out.len() as u32;
        build_node(right, rb, base + m as u32, depth + 1, out, cost);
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

#[inline(always)]
fn bin_of(c: f32, min: f32, scale: f32, bins: usize) -> usize {
    (((c - min) * scale) as usize).min(bins - 1)
}

/// `(f[axis] as usize).min(bins − 1)` for the three axes at once. The bin coordinates are
/// never negative or NaN ((c − cmin)·scale with c ≥ cmin, scale ≥ 0 and finite) and below
/// 2^31, so one truncating conversion of the register gives the same bins as `bin_of`
/// without the saturation checks of `as usize` (a dozen instructions per axis, in the
/// builder's hottest loop). No float operation may touch the register's fourth lane: it
/// holds primitive indices as float bits, often subnormal, and a float op on a subnormal
/// costs a microcode assist.
#[inline(always)]
fn bins3(f: Vec3A, bins: usize) -> [usize; 3] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86-64 baseline.
        let k = unsafe { _mm_cvttps_epi32(f.into()) };
        let mut out = [0i32; 4];
        // SAFETY: `out` holds one register (unaligned store).
        unsafe { _mm_storeu_si128(out.as_mut_ptr() as *mut __m128i, k) };
        [0, 1, 2].map(|a| (out[a] as u32 as usize).min(bins - 1))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        [0, 1, 2].map(|a| (f[a] as usize).min(bins - 1))
    }
}

/// Nodes with more primitives than this bin them in parallel, in chunks of `BIN_CHUNK`: the
/// top nodes, where one thread would otherwise bin while the other waits. The bins are the
/// same as one pass's (counts add, boxes unite exactly), so the tree is the same.
const PARALLEL_BIN_ABOVE: usize = 256 * 1024;
const BIN_CHUNK: usize = 32 * 1024;

/// What binning gives per axis and bin: the primitives' count and the bounds of their boxes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Bins<const BINS: usize> {
    counts: [[u32; BINS]; 3],
    mins: [[Vec3A; BINS]; 3],
    maxs: [[Vec3A; BINS]; 3],
}

impl<const BINS: usize> Bins<BINS> {
    fn empty() -> Self {
        Self {
            counts: [[0; BINS]; 3],
            mins: [[Vec3A::INFINITY; BINS]; 3],
            maxs: [[Vec3A::NEG_INFINITY; BINS]; 3],
        }
    }

    /// One pass over `refs`: each centroid binned on every axis at (c − `cmin`)·`scale`.
    fn of(refs: &[PrimRef], cmin: Vec3A, scale: Vec3A) -> Self {
        let mut out = Self::empty();
        for (i, r) in refs.iter().enumerate() {
            // The references of the top nodes are tens of megabytes: ask for them 1 KiB ahead
            // (dragon build on 2 threads, median of 8: 0.28 -> 0.24 s; in the partition the
            // same did nothing).
            super::bvh::prefetch(refs.as_ptr().wrapping_add(i + 32), 1);
            let (lo, hi) = (r.lo(), r.hi());
            // Bin coordinates of all three axes at once, lane by lane the operations of
            // `bin_of` (which the partition uses).
            let f = (r.centroid2() - cmin) * scale;
            let ks = bins3(f, BINS);
            for (axis, &k) in ks.iter().enumerate() {
                out.counts[axis][k] += 1;
                out.mins[axis][k] = out.mins[axis][k].min(lo);
                out.maxs[axis][k] = out.maxs[axis][k].max(hi);
            }
        }
        out
    }

    /// The bins of both passes' primitives together.
    fn merge(mut self, other: Self) -> Self {
        for axis in 0..3 {
            for k in 0..BINS {
                self.counts[axis][k] += other.counts[axis][k];
                self.mins[axis][k] = self.mins[axis][k].min(other.mins[axis][k]);
                self.maxs[axis][k] = self.maxs[axis][k].max(other.maxs[axis][k]);
            }
        }
        self
    }
}

/// The best (axis, last bin of the left side, SAH cost in units of block intersections).
fn find_split<const BINS: usize>(refs: &[PrimRef], b: &Bounds, cost: Cost) -> Option<(usize, usize, f32)> {
    let extent = b.cmax - b.cmin;
    let usable = [0, 1, 2].map(|a| extent[a] > 0.0 && (BINS as f32 / extent[a]).is_finite());
    if !usable.iter().any(|&u| u) {
        return None;
    }
    // Unusable axes get scale 0: all their primitives land in bin 0 (and are skipped below).
    let scale = Vec3A::from_array([0, 1, 2].map(|a| if usable[a] { BINS as f32 / extent[a] } else { 0.0 }));
    let bins = if refs.len() > PARALLEL_BIN_ABOVE {
        use rayon::prelude::*;
        refs.par_chunks(BIN_CHUNK)
            .map(|c| Bins::<BINS>::of(c, b.cmin, scale))
            .reduce(Bins::empty, Bins::merge)
    } else {
        Bins::of(refs, b.cmin, scale)
    };
    let Bins { counts, mins, maxs } = bins;
    let area = half_area(b.bmin, b.bmax).max(f32::MIN_POSITIVE);
    let mut best: Option<(usize, usize, f32)> = None;
    for axis in 0..3 {
        if !usable[axis] {
            continue;
        }
        let (counts, mins, maxs) = (&counts[axis], &mins[axis], &maxs[axis]);
        // Sweep from the right: area × cost of bins i+1.. for every boundary i.
        let mut right_cost = [0.0f32; BINS];
        let (mut rmin, mut rmax, mut rc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in (1..BINS).rev() {
            rmin = rmin.min(mins[i]);
            rmax = rmax.max(maxs[i]);
            rc += counts[i];
            right_cost[i - 1] = if rc > 0 {
                half_area(rmin, rmax) * cost.leaf(rc)
            } else {
                0.0
            };
        }
        let (mut lmin, mut lmax, mut lc) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in 0..BINS - 1 {
            lmin = lmin.min(mins[i]);
            lmax = lmax.max(maxs[i]);
            lc += counts[i];
            if lc == 0 || lc as usize == refs.len() {
                continue;
            }
            let c = TRAVERSAL_COST + (half_area(lmin, lmax) * cost.leaf(lc) + right_cost[i]) / area;
            if best.is_none_or(|b| c < b.2) {
                best = Some((axis, i, c));
            }
        }
    }
    best
}

/// Moves the primitives whose centroid bin on `axis` is at most `bin` to the front; returns
/// how many there are and the bounds of both sides.
fn partition(
    refs: &mut [PrimRef],
    axis: usize,
    bin: usize,
    cmin: f32,
    scale: f32,
    bins: usize,
) -> (usize, Bounds, Bounds) {
    let (mut lb, mut rb) = (Bounds::EMPTY, Bounds::EMPTY);
    let (mut i, mut j) = (0, refs.len());
    // Every element is classified exactly once: either it stays left of i, or it is swapped
    // to j and never looked at again.
    while i < j {
        let r = refs[i];
        if bin_of(r.centroid2()[axis], cmin, scale, bins) <= bin {
            lb.grow(&r);
            i += 1;
        } else {
            rb.grow(&r);
            j -= 1;
            refs.swap(i, j);
        }
    }
    (i, lb, rb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// The three-lane bin conversion gives the bins of `bin_of` (which the partition uses) for
    /// the values binning produces: 0 and up, bin edges, the top edge and just beyond it, and
    /// with subnormal garbage in the unused fourth lane.
    #[test]
    fn three_lane_bins_match_bin_of() {
        let mut rng = Rng::new(9, 9);
        for bins in [8usize, 16, 32] {
            for i in 0..20_000 {
                let pick = |u: f32| match i % 4 {
                    0 => (u * bins as f32).floor(),
                    1 => bins as f32 * (1.0 + u * 1e-6),
                    _ => u * (bins as f32 + 0.5),
                };
                let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform());
                let cmin = Vec3A::ZERO;
                let scale = Vec3A::splat(1.0);
                let f = Vec3A::new(pick(c.x), pick(c.y), pick(c.z));
                let garbage = Vec4::from((f, f32::from_bits(i as u32 + 1)));
                let got = bins3(Vec3A::from_vec4(garbage), bins);
                for a in 0..3 {
                    assert_eq!(got[a], bin_of(f[a], cmin[a], scale[a], bins), "f = {f:?}, bins {bins}");
                }
            }
        }
    }

    /// Empty and non-finite boxes are left out of the tree, wherever they are, and the other
    /// primitives all appear once, under boxes that contain them.
    #[test]
    fn boxes_left_out_are_dropped_and_the_rest_kept() {
        let mut rng = Rng::new(4, 2);
        let mut bounds = Vec::new();
        for i in 0..5000u32 {
            let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0;
            bounds.push(match i % 97 {
                3 => Aabb::EMPTY,
                5 => Aabb {
                    min: Vec3A::new(f32::NAN, 0.0, 0.0),
                    max: Vec3A::ONE,
                },
                7 => Aabb {
                    min: Vec3A::ZERO,
                    max: Vec3A::new(0.0, f32::INFINITY, 0.0),
                },
                _ => Aabb {
                    min: c,
                    max: c + Vec3A::splat(0.1),
                },
            });
        }
        let (nodes, order) = build(&bounds, 8);
        let mut expected: Vec<u32> = (0..5000u32).filter(|i| ![3, 5, 7].contains(&(i % 97))).collect();
        let mut got = order.clone();
        got.sort_unstable();
        expected.sort_unstable();
        assert_eq!(got, expected);
        for n in nodes.iter().filter(|n| n.is_leaf()) {
            for &p in &order[n.offset as usize..(n.offset + n.prim_count()) as usize] {
                let b = bounds[p as usize];
                let nb = n.bounds();
                assert!(
                    nb.min.cmple(b.min).all() && b.max.cmple(nb.max).all(),
                    "leaf {n:?} does not contain {b:?}"
                );
            }
        }
        assert_eq!(build(&[Aabb::EMPTY; 3], 1), (Vec::new(), Vec::new()));
    }

    /// Binning in chunks and merging gives exactly the bins of one pass (what the parallel
    /// binning of the top nodes relies on for building the same tree as one thread).
    #[test]
    fn bins_of_chunks_merge_into_the_bins_of_one_pass() {
        let mut rng = Rng::new(8, 3);
        let refs: Vec<PrimRef> = (0..10_000u32)
            .map(|i| {
                let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0;
                let d = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform());
                PrimRef {
                    min: c.extend(f32::from_bits(i)),
                    max: (c + d).extend(0.0),
                }
            })
            .collect();
        let b = Bounds::of(&refs);
        let scale = Vec3A::splat(32.0) / (b.cmax - b.cmin);
        let whole = Bins::<32>::of(&refs, b.cmin, scale);
        assert_eq!(whole.counts[1].iter().sum::<u32>(), 10_000);
        assert!(whole
            .counts
            .iter()
            .all(|axis| axis.iter().filter(|&&c| c > 0).count() > 16));
        for chunk in [1, 7, 1000, 4096] {
            let merged = refs
                .chunks(chunk)
                .map(|c| Bins::<32>::of(c, b.cmin, scale))
                .fold(Bins::empty(), Bins::merge);
            assert_eq!(merged, whole, "chunks of {chunk}");
        }
    }

    /// Primitive references hand back their index, and their corners and centroid do not
    /// carry it (the fourth lane is 0).
    #[test]
    fn prim_refs_keep_the_index_out_of_the_arithmetic() {
        let b = build(
            &[Aabb {
                min: Vec3A::new(0.0, 1.0, 2.0),
                max: Vec3A::new(1.0, 2.0, 3.0),
            }; 3],
            1,
        );
        assert_eq!(b.1.len(), 3);
        let r = PrimRef {
            min: Vec3A::ZERO.extend(f32::from_bits(7)),
            max: Vec3A::ONE.extend(0.0),
        };
        assert_eq!(r.index(), 7);
        #[cfg(target_arch = "x86_64")]
        {
            let w = |v: Vec3A| {
                // SAFETY: on x86-64 a Vec3A is one SSE register (four f32 lanes).
                let lanes: [f32; 4] = unsafe { std::mem::transmute(v) };
                lanes[3]
            };
            assert_eq!(w(r.lo()), 0.0);
            assert_eq!(w(r.centroid2()), 0.0);
        }
    }
}
