//! A bounding volume hierarchy over primitives given by their boxes: built as a binary tree by
//! binned SAH (Wald 2007, "On fast Construction of SAH-based Bounding Volume Hierarchies",
//! `build.rs`), whose 32-byte nodes are stored depth-first (the left child follows its parent;
//! interior nodes store the index of the right child), then collapsed into 8-wide nodes
//! (`wide.rs`) that traversal tests eight boxes at a time, near-to-far, with a shrinking t_max.
//!
//! The hierarchy knows nothing about what a primitive is: traversal takes a closure (or a
//! [`PrimTest`]) that intersects primitive `i`, so the same code serves the scene's shapes and
//! each mesh's triangles, monomorphised (no dynamic dispatch).

use super::leaf::Tri8;
use super::wide::{self, Node8, NodeHits, WideRay, WIDTH};
use crate::math::{Aabb, Ray, Vec3A};
use std::mem::MaybeUninit;

/// One node of the binary build tree: a box and either two children or a range of primitives.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Node {
    /// Box lower corner.
    pub min: [f32; 3],
    /// Leaf: first primitive in `Bvh::order`. Interior: index of the right child.
    pub offset: u32,
    /// Box upper corner.
    pub max: [f32; 3],
    /// Leaf: number of primitives (> 0). Interior: 0 in the low 30 bits, split axis in the top 2.
    pub count: u32,
}

impl Node {
    /// True for leaves.
    #[inline]
    pub fn is_leaf(&self) -> bool {
        self.count & 0x3FFF_FFFF != 0
    }

    /// Number of primitives of a leaf.
    #[inline]
    pub fn prim_count(&self) -> u32 {
        self.count & 0x3FFF_FFFF
    }

    /// Split axis of an interior node.
    #[inline]
    pub fn axis(&self) -> usize {
        (self.count >> 30) as usize
    }

    /// The node's box.
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: Vec3A::from_array(self.min),
            max: Vec3A::from_array(self.max),
        }
    }
}

/// The hierarchy: 8-wide nodes, and the primitive indices in leaf order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    /// Wide nodes; the root is node 0 (absent when there is no primitive). Crate-private, as
    /// are the other fields: traversal trusts the child indices that the builders wrote.
    pub(crate) nodes: Vec<Node8>,
    /// Primitive indices in the order leaves reference them (emptied by [`pack`](super::leaf::pack)).
    pub(crate) order: Vec<u32>,
    /// For triangles: the SIMD blocks the leaves reference once [`pack`](super::leaf::pack)ed (else empty).
    pub(crate) leaves: Vec<Tri8>,
}

/// Entries of the traversal stack: each wide node visited pushes at most seven more than it
/// pops, and the binary build tree (so also the wide one) is at most 60 deep, so 7·60 + 1
/// entries suffice.
const STACK: usize = 7 * 60 + 8;

/// The primitive tests of [`Bvh::closest`] and [`Bvh::any`]. A trait rather than a closure so
/// that implementations can be `#[inline(always)]`: the tests then compile into the traversal
/// loop instead of being called once per primitive.
pub trait PrimTest {
    /// Closest hit of primitive `prim` with 0 < t < t_max: its distance, or `None`.
    fn closest(&mut self, prim: u32, t_max: f32) -> Option<f32>;
    /// True when primitive `prim` is hit with 0 < t < t_max.
    fn occludes(&mut self, prim: u32, t_max: f32) -> bool;
}

impl<T: PrimTest> PrimTest for &mut T {
    #[inline(always)]
    fn closest(&mut self, prim: u32, t_max: f32) -> Option<f32> {
        (**self).closest(prim, t_max)
    }

    #[inline(always)]
    fn occludes(&mut self, prim: u32, t_max: f32) -> bool {
        (**self).occludes(prim, t_max)
    }
}

/// The leaf test of [`Bvh::closest_leaves`]: called for each leaf `(first, count)` the ray
/// reaches with the current t_max, it returns the new closest distance when it finds a nearer
/// hit. A trait so that an implementation can be `#[inline(always)]` in the traversal loop: a
/// closure is inlined or not at the compiler's choice, and the triangle leaves' closure was
/// once compiled out of line after a change elsewhere in the crate, which cost about 3 % on
/// mesh rays. Closures implement it ([`PrimTest`] does the same per primitive).
pub(crate) trait LeafClosest {
    /// The closest hit in the leaf below `t_max`, if any.
    fn closest(&mut self, first: u32, count: u32, t_max: f32) -> Option<f32>;
}

impl<F: FnMut(u32, u32, f32) -> Option<f32>> LeafClosest for F {
    #[inline(always)]
    fn closest(&mut self, first: u32, count: u32, t_max: f32) -> Option<f32> {
        self(first, count, t_max)
    }
}

/// The leaf test of [`Bvh::any_leaves`] (a trait for the reason given at [`LeafClosest`]).
pub(crate) trait LeafAny {
    /// True when something in the leaf is hit below `t_max`.
    fn any(&mut self, first: u32, count: u32, t_max: f32) -> bool;
}

impl<F: FnMut(u32, u32, f32) -> bool> LeafAny for F {
    #[inline(always)]
    fn any(&mut self, first: u32, count: u32, t_max: f32) -> bool {
        self(first, count, t_max)
    }
}

/// The triangle blocks of a packed hierarchy, for prefetching the leaves of an interior child
/// together with the child node. Profiles of incoherent rays show the loads of leaf blocks
/// as the largest wait (a leaf is tested as soon as its parent is, too soon for a prefetch of
/// its own to help); the child's count field flags whether it has leaves and names their
/// first block.
#[derive(Clone, Copy)]
struct LeafPrefetch {
    /// The first block (dangling when there are none: hierarchies of other primitives, whose
    /// count fields never have the flag; prefetches never fault anyway).
    base: *const Tri8,
}

impl LeafPrefetch {
    /// Cache lines prefetched: the first block (a 64-aligned [`Tri8`] is five lines), a whole
    /// leaf of up to eight triangles. With blocks of four, 3, 5 and 6 lines were within noise of
    /// each other on the incoherent rays of the generated sphere (+6 to +12 %).
    const LINES: usize = 5;

    #[inline(always)]
    fn of(bvh: &Bvh) -> Self {
        Self {
            base: bvh.leaves.as_ptr(),
        }
    }

    /// Prefetches the blocks of an interior child's own leaves, if it has any.
    #[inline(always)]
    fn prefetch(self, count: u32) {
        if count & wide::OWN_LEAVES != 0 {
            prefetch(self.base.wrapping_add((count & wide::BLOCK_BITS) as usize), Self::LINES);
        }
    }
}

/// Hints the CPU to load `lines` cache lines from `p` (no effect where unsupported; never
/// faults, whatever the address).
#[inline(always)]
pub(super) fn prefetch<T>(p: *const T, lines: usize) {
    #[cfg(target_arch = "x86_64")]
    for i in 0..lines {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        // SAFETY: prefetching is a hint; it does not access memory architecturally.
        unsafe { _mm_prefetch::<_MM_HINT_T0>((p as *const i8).wrapping_add(64 * i)) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, lines);
}

impl Bvh {
    /// Builds the hierarchy over primitives with the given boxes (empty boxes are skipped),
    /// for primitives tested one at a time.
    pub fn build(bounds: &[Aabb]) -> Self {
        Self::build_blocked(bounds, 1)
    }

    /// Builds the hierarchy for primitives tested `block` at a time
    /// ([`LEAF_TRIANGLES`](super::leaf::LEAF_TRIANGLES) for triangles that
    /// [`pack`](super::leaf::pack) gathers into blocks): the SAH costs leaves per block.
    pub fn build_blocked(bounds: &[Aabb], block: u32) -> Self {
        Self::build_blocked_with(bounds.len() as u32, |i| bounds[i as usize], block)
    }

    /// [`Bvh::build_blocked`] over primitives 0..`n` whose boxes `bounds_of` gives (called
    /// once each, in parallel, while the build's primitive references are written).
    pub fn build_blocked_with(n: u32, bounds_of: impl Fn(u32) -> Aabb + Sync, block: u32) -> Self {
        let (binary, order) = super::build::build_with(n, bounds_of, block);
        Bvh {
            nodes: super::collapse::collapse(&binary, block),
            order,
            leaves: Vec::new(),
        }
    }

    /// Number of wide nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes used by nodes, indices and triangle blocks.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node8>() + self.order.len() * 4 + std::mem::size_of_val(&self.leaves[..])
    }

    /// Bounds of everything (empty when there is nothing).
    pub fn bounds(&self) -> Aabb {
        wide::bounds(&self.nodes)
    }

    /// Closest hit: visits boxes near-to-far, calling `leaf(first, count, t_max)` for every
    /// leaf the ray reaches (its primitives are `Bvh::order[first..first + count]`, or
    /// whatever the caller packed there); `leaf` returns the new closest distance when it
    /// finds a nearer intersection, which then shrinks the search. Returns the final t_max.
    #[inline(always)]
    pub fn closest_leaves<F: FnMut(u32, u32, f32) -> Option<f32>>(&self, ray: &Ray, t_max: f32, leaf: F) -> f32 {
        self.closest_leaves_with::<false, F>(ray, t_max, move || leaf)
    }

    /// [`Bvh::closest_leaves`] with the node test chosen by `AVX2`: set it only in code
    /// compiled for AVX2 (`#[target_feature]`), called after run-time detection. The leaf
    /// test is made by `make`, called once the ray is known to enter one of the root's
    /// children (not at all for rays that miss them), so that a leaf test with per-ray setup
    /// (the triangles' shear) costs nothing for rays that miss everything.
    #[inline(always)]
    pub(crate) fn closest_leaves_with<const AVX2: bool, F: LeafClosest>(
        &self,
        ray: &Ray,
        t_max: f32,
        make: impl FnOnce() -> F,
    ) -> f32 {
        if self.nodes.is_empty() || !WideRay::traceable(ray) {
            return t_max;
        }
        let r = WideRay::new(ray);
        // The loop in integer order for almost every ray; the float order, for rays with a
        // zero direction component, out of line (inlined next to the hot loop, or chosen per
        // node, it cost as much as the integer order saves).
        if !AVX2 || r.int_order {
            return self.closest_leaves_in::<AVX2, AVX2, F>(&r, t_max, make);
        }
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `AVX2` is only set in code compiled for AVX2, after run-time detection.
            unsafe { self.closest_leaves_float_avx2(ray, t_max, make) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.closest_leaves_in::<false, false, F>(&r, t_max, make)
    }

    /// [`Bvh::closest_leaves_in`] with the AVX2 test in float order (rays with a zero
    /// direction component), out of the hot loop's way.
    #[cfg(target_arch = "x86_64")]
    #[cold]
    #[inline(never)]
    #[target_feature(enable = "avx2,fma")]
    fn closest_leaves_float_avx2<F: LeafClosest>(&self, ray: &Ray, t_max: f32, make: impl FnOnce() -> F) -> f32 {
        self.closest_leaves_in::<true, false, F>(&WideRay::new(ray), t_max, make)
    }

    /// The loop of [`Bvh::closest_leaves_with`], with the node test's order chosen by `INT`
    /// (see [`Node8::hits`]).
    ///
    /// The loop is rotated: the root's test comes before it (the leaf test is made only when
    /// that enters a child) and each visit ends with the test of the next node, its one
    /// node-test site. With the test at the loop's head and the leaf test made before it, one
    /// process alternating the two (30 rounds, 1 thread, AVX-512 build, AMD Zen 4) measured
    /// this form +6.7 % on the dragon's coherent rays (a quarter of which miss its box, and
    /// so no longer pay for the triangles' setup), +1.8 % on its incoherent rays and +0.9 %
    /// and +1.5 % on the generated sphere's (paired medians); with the leaf test still made
    /// before the root's test, the rotation alone gave +3.4 %, +0.8 %, +2.0 % and +0.3 %.
    #[inline(always)]
    fn closest_leaves_in<const AVX2: bool, const INT: bool, F: LeafClosest>(
        &self,
        r: &WideRay,
        mut t_max: f32,
        make: impl FnOnce() -> F,
    ) -> f32 {
        let blocks = LeafPrefetch::of(self);
        let mut stack = [const { MaybeUninit::<(f32, u32)>::uninit() }; STACK];
        let mut sp = 0usize;
        // SAFETY: node 0 exists (checked by the callers).
        let mut n = unsafe { self.nodes.get_unchecked(0) };
        let mut hits = n.hits::<AVX2, INT>(r, t_max);
        if hits.mask == 0 {
            return t_max;
        }
        let mut leaf = make();
        // The interior children of the node being visited (entries from k on are stale).
        let mut near = [(0.0f32, 0u32); WIDTH];
        loop {
            let NodeHits { mask, interior, t } = hits;
            // The interior children entered, each asked for now (its node and the first leaf
            // blocks at or after it) so that their cache lines load while the leaves are
            // tested and the nearest child is chosen (memory latency dominates).
            let mut bits = mask & interior;
            let mut k = 0;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                prefetch(self.nodes.as_ptr().wrapping_add(n.child[lane] as usize), 4);
                blocks.prefetch(n.count[lane]);
                near[k] = (t[lane], n.child[lane]);
                k += 1;
            }
            // Leaves are tested at once, nearest first is not needed: t_max only shrinks.
            let mut leaves = mask & !interior;
            while leaves != 0 {
                let lane = leaves.trailing_zeros() as usize;
                leaves &= leaves - 1;
                if t[lane] <= t_max {
                    if let Some(th) = leaf.closest(n.child[lane], n.count[lane], t_max) {
                        t_max = th;
                    }
                }
            }
            // Continue with the nearest child in reach; the others wait on the stack, farthest
            // deepest (entries beyond t_max are dropped when popped). One and two children,
            // the usual cases, take no sort (among equal distances the later lane goes first,
            // as the sort does).
            let node = 'next: {
                match k {
                    0 => {}
                    1 => {
                        if near[0].0 <= t_max {
                            break 'next near[0].1;
                        }
                    }
                    2 => {
                        let (a, b) = if near[0].0 < near[1].0 {
                            (near[0], near[1])
                        } else {
                            (near[1], near[0])
                        };
                        if a.0 <= t_max {
                            if b.0 <= t_max {
                                debug_assert!(sp < STACK);
                                // SAFETY: sp < STACK (see `STACK`).
                                unsafe { stack.get_unchecked_mut(sp).write(b) };
                                sp += 1;
                            }
                            break 'next a.1;
                        }
                    }
                    _ => {
                        let v = &mut near[..k];
                        for i in 1..v.len() {
                            let mut j = i;
                            while j > 0 && v[j - 1].0 < v[j].0 {
                                v.swap(j - 1, j);
                                j -= 1;
                            }
                        }
                        for &e in &v[..k - 1] {
                            debug_assert!(sp < STACK);
                            // SAFETY: sp < STACK (see `STACK`).
                            unsafe { stack.get_unchecked_mut(sp).write(e) };
                            sp += 1;
                        }
                        if near[k - 1].0 <= t_max {
                            break 'next near[k - 1].1;
                        }
                    }
                }
                // Pop the nearest pending node still in reach.
                while sp > 0 {
                    sp -= 1;
                    // SAFETY: entries below sp were written above.
                    let (te, ne) = unsafe { stack.get_unchecked(sp).assume_init() };
                    if te <= t_max {
                        break 'next ne;
                    }
                }
                return t_max;
            };
            debug_assert!((node as usize) < self.nodes.len());
            // SAFETY: every interior child index written by `collapse::collapse` is the index
            // of a node it pushed.
            n = unsafe { self.nodes.get_unchecked(node as usize) };
            hits = n.hits::<AVX2, INT>(r, t_max);
        }
    }

    /// Closest hit, one primitive at a time: [`Bvh::closest_leaves`] calling
    /// `hit.closest(prim, t_max)` for each primitive of a leaf. The whole query, `hit` included, runs in
    /// code compiled for AVX2 where the CPU has it (detected at run time): the 8-wide node test
    /// is then one register per axis instead of two SSE halves, which matters most for scenes of
    /// a few primitives, where the node tests are most of a query.
    #[inline]
    pub fn closest<F: PrimTest>(&self, ray: &Ray, t_max: f32, hit: F) -> f32 {
        // An empty hierarchy (scenes whose shapes are all rectangles, tested without one)
        // answers here, without the call into the AVX2 code.
        if self.nodes.is_empty() {
            return t_max;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if super::tri_simd::has_avx2() {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
                return unsafe { self.closest_prims_avx2(ray, t_max, hit) };
            }
        }
        self.closest_prims::<false, F>(ray, t_max, hit)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn closest_prims_avx2<F: PrimTest>(&self, ray: &Ray, t_max: f32, hit: F) -> f32 {
        self.closest_prims::<true, F>(ray, t_max, hit)
    }

    #[inline(always)]
    fn closest_prims<const AVX2: bool, F: PrimTest>(&self, ray: &Ray, t_max: f32, mut hit: F) -> f32 {
        let order = &self.order;
        let leaf = move |first: u32, count: u32, mut t_max: f32| {
            let mut found = None;
            for &prim in &order[first as usize..(first + count) as usize] {
                if let Some(th) = hit.closest(prim, t_max) {
                    t_max = th;
                    found = Some(th);
                }
            }
            found
        };
        self.closest_leaves_with::<AVX2, _>(ray, t_max, move || leaf)
    }

    /// Any hit: true as soon as `leaf(first, count, t_max)` reports an intersection in a leaf
    /// the ray reaches (shadow rays); no ordering.
    #[inline(always)]
    pub fn any_leaves<F: FnMut(u32, u32, f32) -> bool>(&self, ray: &Ray, t_max: f32, leaf: F) -> bool {
        self.any_leaves_with::<false, F>(ray, t_max, move || leaf)
    }

    /// [`Bvh::any_leaves`] with the node test chosen by `AVX2`, the leaf test made by `make`
    /// once the ray enters one of the root's children (as in [`Bvh::closest_leaves_with`]).
    #[inline(always)]
    pub(crate) fn any_leaves_with<const AVX2: bool, F: LeafAny>(
        &self,
        ray: &Ray,
        t_max: f32,
        make: impl FnOnce() -> F,
    ) -> bool {
        if self.nodes.is_empty() || !WideRay::traceable(ray) {
            return false;
        }
        let r = WideRay::new(ray);
        // As in `closest_leaves_with`.
        if !AVX2 || r.int_order {
            return self.any_leaves_in::<AVX2, AVX2, F>(&r, t_max, make);
        }
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `AVX2` is only set in code compiled for AVX2, after run-time detection.
            unsafe { self.any_leaves_float_avx2(ray, t_max, make) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.any_leaves_in::<false, false, F>(&r, t_max, make)
    }

    /// [`Bvh::any_leaves_in`] with the AVX2 test in float order, out of line.
    #[cfg(target_arch = "x86_64")]
    #[cold]
    #[inline(never)]
    #[target_feature(enable = "avx2,fma")]
    fn any_leaves_float_avx2<F: LeafAny>(&self, ray: &Ray, t_max: f32, make: impl FnOnce() -> F) -> bool {
        self.any_leaves_in::<true, false, F>(&WideRay::new(ray), t_max, make)
    }

    /// The loop of [`Bvh::any_leaves_with`], with the node test's order chosen by `INT`;
    /// rotated as [`Bvh::closest_leaves_in`] is (the root's test first, then the leaf test
    /// made, then each visit ending with the test of the next node).
    #[inline(always)]
    fn any_leaves_in<const AVX2: bool, const INT: bool, F: LeafAny>(
        &self,
        r: &WideRay,
        t_max: f32,
        make: impl FnOnce() -> F,
    ) -> bool {
        let blocks = LeafPrefetch::of(self);
        let mut stack = [const { MaybeUninit::<u32>::uninit() }; STACK];
        let mut sp = 0usize;
        // SAFETY: node 0 exists (checked by the callers).
        let mut n = unsafe { self.nodes.get_unchecked(0) };
        let mut hits = n.hits::<AVX2, INT>(r, t_max);
        if hits.mask == 0 {
            return false;
        }
        let mut leaf = make();
        loop {
            let NodeHits { mask, interior, .. } = hits;
            let mut bits = mask;
            while bits != 0 {
                let lane = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                if interior & (1 << lane) != 0 {
                    prefetch(self.nodes.as_ptr().wrapping_add(n.child[lane] as usize), 4);
                    blocks.prefetch(n.count[lane]);
                    debug_assert!(sp < STACK);
                    // SAFETY: sp < STACK (see `STACK`).
                    unsafe { stack.get_unchecked_mut(sp).write(n.child[lane]) };
                    sp += 1;
                } else if leaf.any(n.child[lane], n.count[lane], t_max) {
                    return true;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            // SAFETY: entries below the old sp were written; node indices are valid as in
            // `closest_leaves_in`.
            n = unsafe { self.nodes.get_unchecked(stack.get_unchecked(sp).assume_init() as usize) };
            hits = n.hits::<AVX2, INT>(r, t_max);
        }
    }

    /// Any hit, one primitive at a time: true as soon as `hit.occludes(prim, t_max)` reports one (in
    /// AVX2 code where the CPU has it, as [`Bvh::closest`]).
    #[inline]
    pub fn any<F: PrimTest>(&self, ray: &Ray, t_max: f32, hit: F) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if super::tri_simd::has_avx2() {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
                return unsafe { self.any_prims_avx2(ray, t_max, hit) };
            }
        }
        self.any_prims::<false, F>(ray, t_max, hit)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn any_prims_avx2<F: PrimTest>(&self, ray: &Ray, t_max: f32, hit: F) -> bool {
        self.any_prims::<true, F>(ray, t_max, hit)
    }

    #[inline(always)]
    fn any_prims<const AVX2: bool, F: PrimTest>(&self, ray: &Ray, t_max: f32, mut hit: F) -> bool {
        let order = &self.order;
        let leaf = move |first: u32, count: u32, t_max: f32| {
            order[first as usize..(first + count) as usize]
                .iter()
                .any(|&p| hit.occludes(p, t_max))
        };
        self.any_leaves_with::<AVX2, _>(ray, t_max, move || leaf)
    }
}
