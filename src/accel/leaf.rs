//! Triangle leaves pre-gathered for SIMD tests, after Embree's `Triangle4` (Wald et al. 2014,
//! "Embree: A Kernel Framework for Efficient CPU Ray Tracing"), eight lanes wide: the vertices
//! of up to eight triangles of one leaf stored as structure of arrays, so that a leaf costs no
//! index indirection and no scattered vertex loads, and its triangles are tested at once (one
//! AVX2 register per coordinate, or two SSE halves) with the watertight test of Woop, Benthin
//! & Wald 2013 done lane-wise (`tri_simd.rs`).
//!
//! [`pack`] rewrites the leaf children of a [`Bvh`]'s wide nodes so that `child` is the index
//! of the leaf's first [`Tri8`] block in `Bvh::leaves` and `count` its number of blocks;
//! every leaf starts a new block (its last block is padded with NaN triangles,
//! which never hit). The primitive order is then no longer needed and is dropped.

use super::tri_simd::{self, SimdRay};
use super::wide::{BLOCK_BITS, INTERIOR, OWN_LEAVES};
use super::Bvh;
use crate::math::{Ray, Vec2, Vec3A};
use crate::shape::{Triangle, TriangleRay};

/// Triangles that one leaf test takes at once: one [`Tri8`] block in AVX2 registers (four
/// lanes cost about as much). Triangle hierarchies are built with this block
/// size ([`Bvh::build_blocked`]), so the SAH costs a leaf of up to eight triangles as one test
/// and no longer bins or splits such nodes. Against blocks of four (1.5 blocks per leaf on
/// average), best of 4 interleaved runs on 1 thread: generated sphere coherent +3.5 %, dragon
/// coherent +3.5 % and incoherent +4.5 %, builds 14 % faster.
pub const LEAF_TRIANGLES: u32 = 8;

/// Eight triangles in SIMD layout (Embree's `Triangle4` eight lanes wide, without precomputed
/// edges: the watertight test needs the vertices themselves). Each coordinate lane is one
/// aligned AVX2 load (or two SSE loads); a block is five cache lines (320 bytes, 64-aligned).
/// Before, a leaf of up to eight triangles was two blocks of four, whose lanes AVX2 loaded
/// as two halves joined in a register: a load and an insert more per coordinate lane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Tri8 {
    /// Vertex coordinates: `p[vertex][axis][lane]`; NaN in padding lanes.
    pub p: [[[f32; 8]; 3]; 3],
    /// The triangle of each lane (`u32::MAX` in padding lanes, which come after the others).
    pub prim: [u32; 8],
}

impl Tri8 {
    /// A block of padding (NaN vertices never hit).
    pub const PADDING: Tri8 = Tri8 {
        p: [[[f32::NAN; 8]; 3]; 3],
        prim: [u32::MAX; 8],
    };

    /// The triangle in `lane`.
    #[inline]
    pub fn triangle(&self, lane: usize) -> Triangle {
        let v = |k: usize| Vec3A::new(self.p[k][0][lane], self.p[k][1][lane], self.p[k][2][lane]);
        Triangle { p: [v(0), v(1), v(2)] }
    }

    fn set(&mut self, lane: usize, prim: u32, p: [Vec3A; 3]) {
        for (k, v) in p.iter().enumerate() {
            for axis in 0..3 {
                self.p[k][axis][lane] = v[axis];
            }
        }
        self.prim[lane] = prim;
    }
}

/// Which of the hits a triangle query finds it keeps: opacity masks
/// ([`Masked`](crate::shape::Masked)) reject hits where the surface is transparent, as if the
/// triangle were not there for this ray, and the query goes on to the next one. A filter sees
/// every candidate nearer than the best kept hit so far, in no particular order.
pub trait HitFilter {
    /// True when every hit is kept: the unfiltered code is compiled, unchanged.
    const KEEPS_ALL: bool;
    /// Whether the hit on triangle `prim` at barycentrics `uv` (b1, b2) is kept.
    fn keep(&self, prim: u32, uv: Vec2) -> bool;
}

/// Keeps every hit (opaque triangles).
#[derive(Clone, Copy, Debug)]
pub struct Opaque;

impl HitFilter for Opaque {
    const KEEPS_ALL: bool = true;
    #[inline(always)]
    fn keep(&self, _prim: u32, _uv: Vec2) -> bool {
        true
    }
}

/// A closest hit found in the leaves: distance, barycentrics (b1, b2) and triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafHit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// Barycentrics (b1, b2) as [`Triangle::intersect`] gives them.
    pub uv: Vec2,
    /// The triangle (the index `pack`'s `triangle` function was given).
    pub prim: u32,
}

/// Gathers the triangles of every leaf of `bvh` into [`Tri8`] blocks in `Bvh::leaves` (in
/// the order of the nodes, so that the leaves of one node lie side by side in memory), points
/// the leaf children at them and drops `Bvh::order`. `triangle(prim)` gives the vertices of
/// primitive `prim`. The blocks are written once, in parallel (no serial pre-fill).
pub fn pack(bvh: &mut Bvh, triangle: impl Fn(u32) -> [Vec3A; 3] + Sync) {
    use rayon::prelude::*;
    // Every leaf child: its node and lane, and the offset of its first block (prefix sum).
    let mut leaves: Vec<(u32, u8, u32)> = Vec::new();
    let mut total = 0u32;
    for (i, n) in bvh.nodes.iter().enumerate() {
        for lane in 0..super::WIDTH {
            if n.count[lane] & INTERIOR == 0 {
                leaves.push((i as u32, lane as u8, total));
                total += n.count[lane].div_ceil(8);
            }
        }
    }
    let mut blocks: Vec<Tri8> = Vec::with_capacity(total as usize);
    super::huge_pages::advise(&mut blocks);
    let mut rest = &mut blocks.spare_capacity_mut()[..total as usize];
    let mut jobs = Vec::with_capacity(leaves.len());
    for &(node, lane, _) in &leaves {
        let n = &bvh.nodes[node as usize];
        let (first, count) = (n.child[lane as usize], n.count[lane as usize]);
        let (mine, tail) = rest.split_at_mut(count.div_ceil(8) as usize);
        rest = tail;
        jobs.push((first, count, mine));
    }
    let order = &bvh.order;
    jobs.into_par_iter()
        .with_min_len(1024)
        .for_each(|(first, count, mine)| {
            for (k, slot) in mine.iter_mut().enumerate() {
                let mut block = Tri8::PADDING;
                for lane in 0..8 {
                    let i = 8 * k as u32 + lane as u32;
                    if i < count {
                        let prim = order[(first + i) as usize];
                        block.set(lane, prim, triangle(prim));
                    }
                }
                slot.write(block);
            }
        });
    // SAFETY: the jobs' slices partition the first `total` slots, and every slot of every
    // slice was written above.
    unsafe { blocks.set_len(total as usize) };
    for &(node, lane, start) in &leaves {
        let n = &mut bvh.nodes[node as usize];
        n.child[lane as usize] = start;
        n.count[lane as usize] = n.count[lane as usize].div_ceil(8);
    }
    // Interior children with leaves of their own: the first of their blocks, for traversal
    // to prefetch with the child. Children without (whose blocks would be those of some node
    // further down) are not flagged: prefetching for them fetched lines that the ray rarely
    // needed next.
    let mut first = vec![u32::MAX; bvh.nodes.len()];
    for &(node, _, start) in leaves.iter().rev() {
        first[node as usize] = start;
    }
    if total <= BLOCK_BITS {
        for n in &mut bvh.nodes {
            for lane in 0..super::WIDTH {
                if n.count[lane] != super::wide::EMPTY && n.count[lane] & INTERIOR != 0 {
                    let own = first[n.child[lane] as usize];
                    if own != u32::MAX {
                        n.count[lane] = INTERIOR | OWN_LEAVES | own;
                    }
                }
            }
        }
    }
    bvh.leaves = blocks;
    bvh.order = Vec::new();
}

/// Closest hit with 0 < t < t_max over the triangles of a [`pack`]ed hierarchy: the same
/// hit (t, triangle, barycentrics) as testing each triangle with
/// [`Triangle::intersect_prepared`], except that among hits at exactly the same distance
/// the block's lowest lane wins. Uses AVX2 (eight triangles per test) where the CPU has it,
/// detected at run time, SSE elsewhere on x86-64, scalar tests on other targets. Panics when
/// `bvh` was not packed.
///
/// Where the CPU also has AVX-512 (F and VL), the same AVX2 code runs compiled with it: the
/// same operations on the same 256-bit vectors, so the same hits, but with 32 vector
/// registers instead of 16, so that the traversal loop keeps the ray's broadcast constants
/// (node and triangle tests together need about 15) in registers instead of spilling them.
/// In one process alternating the two (30 rounds each, AMD Zen 4, 1 thread, a slow phase of
/// the machine): coherent rays +3.8 % (generated sphere) and +6.1 % (dragon), incoherent
/// +4.2 % and +3.6 % (medians of the paired ratios). Before the blocks of 8, in a faster
/// phase, the same comparison gave coherent +1.4 % and +0.2 %, incoherent −1.3 % and −1.7 %.
#[inline]
pub fn closest(bvh: &Bvh, ray: &Ray, t_max: f32) -> Option<LeafHit> {
    closest_kept(bvh, ray, t_max, &Opaque)
}

/// [`closest`] among the hits that `f` keeps (opacity masks): the nearest kept hit, a rejected
/// triangle being as if it were not there for this ray.
#[inline]
pub fn closest_kept<F: HitFilter>(bvh: &Bvh, ray: &Ray, t_max: f32, f: &F) -> Option<LeafHit> {
    let blocks = packed_blocks(bvh);
    #[cfg(target_arch = "x86_64")]
    {
        if tri_simd::has_avx512() {
            // SAFETY: the CPU supports AVX-512 F and VL, AVX2 and FMA (checked at run time).
            return unsafe { closest_avx512(bvh, blocks, ray, t_max, f) };
        }
        if tri_simd::has_avx2() {
            // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
            return unsafe { closest_avx2(bvh, blocks, ray, t_max, f) };
        }
    }
    closest_with::<false, F>(bvh, blocks, ray, t_max, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
fn closest_avx512<F: HitFilter>(bvh: &Bvh, blocks: &[Tri8], ray: &Ray, t_max: f32, f: &F) -> Option<LeafHit> {
    closest_with::<true, F>(bvh, blocks, ray, t_max, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn closest_avx2<F: HitFilter>(bvh: &Bvh, blocks: &[Tri8], ray: &Ray, t_max: f32, f: &F) -> Option<LeafHit> {
    closest_with::<true, F>(bvh, blocks, ray, t_max, f)
}

/// The traversal, monomorphised for the AVX2 (`WIDE`) and baseline leaf tests.
#[inline(always)]
fn closest_with<const WIDE: bool, F: HitFilter>(
    bvh: &Bvh,
    blocks: &[Tri8],
    ray: &Ray,
    t_max: f32,
    f: &F,
) -> Option<LeafHit> {
    // The triangles' setup is made only for rays that enter one of the root's children.
    let mut leaves = None;
    let made = &mut leaves;
    bvh.closest_leaves_with::<WIDE, _>(ray, t_max, || made.insert(Leaves::<WIDE, F>::new(blocks, ray, f)));
    leaves.and_then(|l| l.best)
}

/// The leaf tests of the triangle queries, compiled into the traversal loop (see
/// [`LeafClosest`](super::bvh::LeafClosest)): `WIDE` as in [`tri_simd::closest_in`].
struct Leaves<'a, const WIDE: bool, F> {
    blocks: &'a [Tri8],
    tr: TriangleRay,
    sr: SimdRay,
    /// Which hits count.
    filter: &'a F,
    /// The closest hit so far.
    best: Option<LeafHit>,
}

impl<'a, const WIDE: bool, F: HitFilter> Leaves<'a, WIDE, F> {
    /// The tests of `ray` against `blocks`, no hit yet.
    #[inline(always)]
    fn new(blocks: &'a [Tri8], ray: &Ray, filter: &'a F) -> Self {
        let tr = TriangleRay::new(ray);
        Self {
            blocks,
            sr: SimdRay::new(&tr),
            tr,
            filter,
            best: None,
        }
    }
}

impl<const WIDE: bool, F: HitFilter> super::bvh::LeafClosest for &mut Leaves<'_, WIDE, F> {
    #[inline(always)]
    fn closest(&mut self, first: u32, count: u32, t_max: f32) -> Option<f32> {
        let blocks = leaf_blocks(self.blocks, first, count);
        let h = tri_simd::closest_in::<WIDE, F>(blocks, &self.tr, &self.sr, t_max, self.filter)?;
        self.best = Some(h);
        Some(h.t)
    }
}

impl<const WIDE: bool, F: HitFilter> super::bvh::LeafAny for &mut Leaves<'_, WIDE, F> {
    #[inline(always)]
    fn any(&mut self, first: u32, count: u32, t_max: f32) -> bool {
        let blocks = leaf_blocks(self.blocks, first, count);
        tri_simd::any_in::<WIDE, F>(blocks, &self.tr, &self.sr, t_max, self.filter)
    }
}

/// True when any triangle of a [`pack`]ed hierarchy is hit with 0 < t < t_max (shadow rays);
/// the same answer as [`Triangle::intersect_prepared`] on each triangle. Panics when `bvh`
/// was not packed. Chooses its code as [`closest`] does.
#[inline]
pub fn any(bvh: &Bvh, ray: &Ray, t_max: f32) -> bool {
    any_kept(bvh, ray, t_max, &Opaque)
}

/// [`any`] among the hits that `f` keeps (opacity masks).
#[inline]
pub fn any_kept<F: HitFilter>(bvh: &Bvh, ray: &Ray, t_max: f32, f: &F) -> bool {
    let blocks = packed_blocks(bvh);
    #[cfg(target_arch = "x86_64")]
    {
        if tri_simd::has_avx512() {
            // SAFETY: the CPU supports AVX-512 F and VL, AVX2 and FMA (checked at run time).
            return unsafe { any_avx512(bvh, blocks, ray, t_max, f) };
        }
        if tri_simd::has_avx2() {
            // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
            return unsafe { any_avx2(bvh, blocks, ray, t_max, f) };
        }
    }
    any_with::<false, F>(bvh, blocks, ray, t_max, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,avx512f,avx512vl")]
fn any_avx512<F: HitFilter>(bvh: &Bvh, blocks: &[Tri8], ray: &Ray, t_max: f32, f: &F) -> bool {
    any_with::<true, F>(bvh, blocks, ray, t_max, f)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn any_avx2<F: HitFilter>(bvh: &Bvh, blocks: &[Tri8], ray: &Ray, t_max: f32, f: &F) -> bool {
    any_with::<true, F>(bvh, blocks, ray, t_max, f)
}

#[inline(always)]
fn any_with<const WIDE: bool, F: HitFilter>(bvh: &Bvh, blocks: &[Tri8], ray: &Ray, t_max: f32, f: &F) -> bool {
    let mut leaves = None;
    let made = &mut leaves;
    bvh.any_leaves_with::<WIDE, _>(ray, t_max, || made.insert(Leaves::<WIDE, F>::new(blocks, ray, f)))
}

/// The blocks of a [`pack`]ed hierarchy. Panics for a hierarchy that was not packed (its
/// leaf fields name primitives, not blocks: the unchecked block ranges of [`leaf_blocks`]
/// rely on this check). A packed hierarchy, or one without nodes, has no primitive order.
#[inline]
fn packed_blocks(bvh: &Bvh) -> &[Tri8] {
    assert!(
        bvh.order.is_empty(),
        "the triangle queries need a hierarchy packed by leaf::pack"
    );
    &bvh.leaves
}

/// The `count` blocks of a leaf child from block `first` on (its `child` and `count` fields).
#[inline(always)]
fn leaf_blocks(blocks: &[Tri8], first: u32, count: u32) -> &[Tri8] {
    let range = first as usize..first as usize + count as usize;
    debug_assert!(range.end <= blocks.len());
    // SAFETY: `pack` wrote every leaf child's fields to name a range of the blocks it wrote,
    // the fields are crate-private (as traversal trusts the child indices), and the queries
    // check that the hierarchy was packed (`packed_blocks`).
    unsafe { blocks.get_unchecked(range) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    /// `n` random triangles around the origin (of size `size`, some degenerate ones mixed in).
    fn soup(seed: u64, n: usize, size: f32) -> Vec<[Vec3A; 3]> {
        let mut rng = Rng::new(seed, 1);
        let mut v = |s: f32| Vec3A::new(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) * s;
        (0..n)
            .map(|i| {
                let c = v(4.0);
                let a = c + v(size);
                if i % 17 == 0 {
                    [a, a, c + v(size)] // degenerate: never hit
                } else {
                    [a, c + v(size), c + v(size)]
                }
            })
            .collect()
    }

    fn brute(tris: &[[Vec3A; 3]], ray: &Ray, t_max: f32) -> Option<LeafHit> {
        brute_kept(tris, ray, t_max, &Opaque)
    }

    /// The nearest hit that `f` keeps, testing every triangle.
    fn brute_kept<F: HitFilter>(tris: &[[Vec3A; 3]], ray: &Ray, t_max: f32, f: &F) -> Option<LeafHit> {
        let r = TriangleRay::new(ray);
        let mut best: Option<LeafHit> = None;
        for (i, p) in tris.iter().enumerate() {
            let t_max = best.map_or(t_max, |b| b.t);
            if let Some((t, uv)) = (Triangle { p: *p }).intersect_prepared(&r, t_max) {
                if f.keep(i as u32, uv) {
                    best = Some(LeafHit { t, uv, prim: i as u32 });
                }
            }
        }
        best
    }

    /// Keeps a triangle's hit by its index and barycentrics, as an opacity mask would.
    struct Holes;
    impl HitFilter for Holes {
        const KEEPS_ALL: bool = false;
        fn keep(&self, prim: u32, uv: Vec2) -> bool {
            !prim.is_multiple_of(3) && uv.x > 0.2 * uv.y
        }
    }

    fn packed(tris: &[[Vec3A; 3]]) -> Bvh {
        let bounds: Vec<_> = tris.iter().map(|p| Triangle { p: *p }.bounds()).collect();
        let mut bvh = Bvh::build_blocked(&bounds, LEAF_TRIANGLES);
        pack(&mut bvh, |i| tris[i as usize]);
        bvh
    }

    #[test]
    fn pack_holds_every_triangle_once_and_pads_with_nan() {
        let tris = soup(1, 1000, 0.5);
        let bvh = packed(&tris);
        assert!(bvh.order.is_empty());
        let blocks = &bvh.leaves;
        let mut seen: Vec<u32> = blocks.iter().flat_map(|b| b.prim).filter(|&p| p != u32::MAX).collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..1000).collect::<Vec<_>>());
        for b in blocks {
            for lane in 0..8 {
                if b.prim[lane] == u32::MAX {
                    assert!(b.p.iter().flatten().all(|a| a[lane].is_nan()));
                } else {
                    assert_eq!(b.triangle(lane).p, tris[b.prim[lane] as usize]);
                }
            }
        }
    }

    /// After packing, an interior child's count field keeps the interior flag and, where the
    /// child has leaves of its own, the `OWN_LEAVES` flag and its first leaf block (what
    /// traversal prefetches with the child); other interior children have no other bit.
    #[test]
    fn interior_children_name_their_first_leaf_block() {
        let tris = soup(3, 5000, 0.2);
        let bvh = packed(&tris);
        let own_first = |node: usize| {
            let n = &bvh.nodes[node];
            (0..super::super::WIDTH)
                .filter(|&l| n.count[l] & INTERIOR == 0)
                .map(|l| n.child[l])
                .min()
        };
        let (mut interior, mut with_leaves) = (0, 0);
        for n in &bvh.nodes {
            for lane in 0..super::super::WIDTH {
                if n.count[lane] == super::super::wide::EMPTY || n.count[lane] & INTERIOR == 0 {
                    continue;
                }
                interior += 1;
                let child = n.child[lane] as usize;
                let named = n.count[lane] & BLOCK_BITS;
                match own_first(child) {
                    Some(first) => {
                        assert_eq!(n.count[lane], INTERIOR | OWN_LEAVES | first, "child {child}");
                        assert!((named as usize) < bvh.leaves.len());
                        with_leaves += 1;
                    }
                    None => assert_eq!(n.count[lane], INTERIOR, "child {child}"),
                }
            }
        }
        assert!(
            interior > 100 && with_leaves > 50 && with_leaves < interior,
            "{interior} interior children, {with_leaves} with leaves"
        );
    }

    /// The queries refuse a hierarchy that was not packed (whose leaf fields name primitives,
    /// which the unchecked block ranges would read as blocks).
    #[test]
    #[should_panic(expected = "packed by leaf::pack")]
    fn queries_need_a_packed_hierarchy() {
        let tris = soup(7, 50, 0.5);
        let bounds: Vec<_> = tris.iter().map(|t| Triangle { p: *t }.bounds()).collect();
        let bvh = Bvh::build_blocked(&bounds, LEAF_TRIANGLES);
        closest(&bvh, &Ray::new(Vec3A::ZERO, Vec3A::X), f32::INFINITY);
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]
        /// The packed SIMD leaves (AVX2 where the CPU has it, and the baseline path always)
        /// give exactly the brute-force scalar hit: same t, triangle and barycentrics, and the
        /// same any-hit answer, for random triangle soups and rays.
        #[test]
        fn simd_leaves_match_scalar_triangles(seed in 0u64..1000, n in 1usize..400, size in 0.2f32..3.0) {
            let tris = soup(seed, n, size);
            let bvh = packed(&tris);
            let blocks = &bvh.leaves[..];
            let mut rng = Rng::new(seed, 2);
            for i in 0..300 {
                let o = Vec3A::new(rng.uniform() * 10.0 - 5.0, rng.uniform() * 10.0 - 5.0, rng.uniform() * 10.0 - 5.0);
                // Some rays aimed exactly at vertices and edge midpoints.
                let d = if i % 3 == 0 {
                    let t = tris[rng.next_u32() as usize % n];
                    let target = if i % 2 == 0 { t[0] } else { 0.5 * (t[1] + t[2]) };
                    (target - o).normalize_or_zero()
                } else {
                    crate::sampling::square_to_uniform_sphere(rng.uniform2())
                };
                prop_assume!(d != Vec3A::ZERO);
                let ray = Ray::new(o, d);
                let t_max = if rng.uniform() < 0.3 { rng.uniform() * 6.0 } else { f32::INFINITY };
                let expected = brute(&tris, &ray, t_max);
                prop_assert_eq!(closest(&bvh, &ray, t_max), expected);
                prop_assert_eq!(closest_with::<false, _>(&bvh, blocks, &ray, t_max, &Opaque), expected);
                prop_assert_eq!(super::any(&bvh, &ray, t_max), expected.is_some());
                prop_assert_eq!(super::any_with::<false, _>(&bvh, blocks, &ray, t_max, &Opaque), expected.is_some());
                // With a filter: the nearest kept hit, found by every code path.
                let kept = brute_kept(&tris, &ray, t_max, &Holes);
                prop_assert_eq!(closest_kept(&bvh, &ray, t_max, &Holes), kept);
                prop_assert_eq!(closest_with::<false, _>(&bvh, blocks, &ray, t_max, &Holes), kept);
                prop_assert_eq!(any_kept(&bvh, &ray, t_max, &Holes), kept.is_some());
                prop_assert_eq!(super::any_with::<false, _>(&bvh, blocks, &ray, t_max, &Holes), kept.is_some());
                // The AVX2 code also where `closest` and `any` chose its AVX-512 build.
                #[cfg(target_arch = "x86_64")]
                if tri_simd::has_avx2() {
                    // SAFETY: AVX2 and FMA were detected.
                    prop_assert_eq!(unsafe { closest_avx2(&bvh, blocks, &ray, t_max, &Opaque) }, expected);
                    prop_assert_eq!(unsafe { any_avx2(&bvh, blocks, &ray, t_max, &Opaque) }, expected.is_some());
                    prop_assert_eq!(unsafe { closest_avx2(&bvh, blocks, &ray, t_max, &Holes) }, kept);
                    prop_assert_eq!(unsafe { any_avx2(&bvh, blocks, &ray, t_max, &Holes) }, kept.is_some());
                }
            }
        }
    }
}
