//! A bounding volume hierarchy over primitives given by their boxes: built as a binary tree by
//! binned SAH (Wald 2007, "On fast Construction of SAH-based Bounding Volume Hierarchies",
//! `build.rs`), whose 32-byte nodes are stored depth-first (the left child follows its parent;
//! interior nodes store the index of the right child), then collapsed into 4-wide nodes
//! (`wide.rs`) that traversal tests four boxes at a time, near-to-far, with a shrinking t_max.
//!
//! The hierarchy knows nothing about what a primitive is: traversal takes a closure that
//! intersects primitive `i`, so the same code serves the scene's shapes and each mesh's
//! triangles, monomorphised (no dynamic dispatch).

use super::wide::{self, Node4, WideRay, EMPTY};
use crate::math::{Aabb, Ray, Vec3A};

/// One node of the binary build tree: a box and either two children or a range of primitives.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Node {
    /// Box lower corner.
    pub min: [f32; 3],
    /// Leaf: first primitive in [`Bvh::order`]. Interior: index of the right child.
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

/// The hierarchy: 4-wide nodes, and the primitive indices in leaf order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    /// Wide nodes; the root is node 0 (absent when there is no primitive).
    pub nodes: Vec<Node4>,
    /// Primitive indices in the order leaves reference them.
    pub order: Vec<u32>,
}

/// Entries of the traversal stack: each wide node visited pushes at most three more than it
/// pops, and the binary build tree is at most 60 deep, so 3·60 + 1 entries suffice.
const STACK: usize = 192;

impl Bvh {
    /// Builds the hierarchy over primitives with the given boxes (empty boxes are skipped).
    pub fn build(bounds: &[Aabb]) -> Self {
        let (binary, order) = super::build::build(bounds);
        Bvh {
            nodes: wide::collapse(&binary),
            order,
        }
    }

    /// Bytes used by nodes and indices.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node4>() + self.order.len() * 4
    }

    /// Bounds of everything (empty when there is nothing).
    pub fn bounds(&self) -> Aabb {
        wide::bounds(&self.nodes)
    }

    /// Closest hit: visits boxes near-to-far, calling `hit(prim, t_max)` for the primitives of
    /// every leaf the ray reaches; `hit` returns the new closest distance when it finds a
    /// nearer intersection, which then shrinks the search. Returns the final t_max.
    #[inline]
    #[allow(clippy::needless_range_loop)] // lanes index several parallel arrays
    pub fn closest<F: FnMut(u32, f32) -> Option<f32>>(&self, ray: &Ray, mut t_max: f32, mut hit: F) -> f32 {
        if self.nodes.is_empty() {
            return t_max;
        }
        let r = WideRay::new(ray);
        let mut stack = [(0.0f32, 0u32); STACK];
        let mut sp = 0usize;
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            let t = n.intersect(&r, t_max);
            // Leaves are tested at once; interior children that the ray enters are collected.
            let mut near = [(0.0f32, 0u32); 4];
            let mut k = 0;
            for lane in 0..4 {
                if t[lane] == f32::INFINITY {
                    continue;
                }
                let count = n.count[lane];
                if count == 0 {
                    near[k] = (t[lane], n.child[lane]);
                    k += 1;
                } else if count != EMPTY && t[lane] <= t_max {
                    let first = n.child[lane] as usize;
                    for &prim in &self.order[first..first + count as usize] {
                        if let Some(th) = hit(prim, t_max) {
                            t_max = th;
                        }
                    }
                }
            }
            // Continue with the nearest child; the others wait on the stack, farthest deepest.
            if k > 1 {
                let v = &mut near[..k];
                for i in 1..v.len() {
                    let mut j = i;
                    while j > 0 && v[j - 1].0 < v[j].0 {
                        v.swap(j - 1, j);
                        j -= 1;
                    }
                }
                for &e in &v[..k - 1] {
                    stack[sp] = e;
                    sp += 1;
                }
            }
            if k > 0 && near[k - 1].0 <= t_max {
                node = near[k - 1].1;
                continue;
            }
            // Pop the nearest pending node still in reach.
            loop {
                if sp == 0 {
                    return t_max;
                }
                sp -= 1;
                if stack[sp].0 <= t_max {
                    break;
                }
            }
            node = stack[sp].1;
        }
    }

    /// Any hit: true as soon as `hit(prim, t_max)` reports an intersection (shadow rays).
    #[inline]
    #[allow(clippy::needless_range_loop)] // lanes index several parallel arrays
    pub fn any<F: FnMut(u32, f32) -> bool>(&self, ray: &Ray, t_max: f32, mut hit: F) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let r = WideRay::new(ray);
        let mut stack = [0u32; STACK];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let n = &self.nodes[stack[sp] as usize];
            let t = n.intersect(&r, t_max);
            for lane in 0..4 {
                if t[lane] == f32::INFINITY {
                    continue;
                }
                let count = n.count[lane];
                if count == 0 {
                    stack[sp] = n.child[lane];
                    sp += 1;
                } else if count != EMPTY {
                    let first = n.child[lane] as usize;
                    if self.order[first..first + count as usize].iter().any(|&p| hit(p, t_max)) {
                        return true;
                    }
                }
            }
        }
        false
    }
}
