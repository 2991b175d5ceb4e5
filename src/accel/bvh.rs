//! A binary bounding volume hierarchy over primitives given by their boxes, built by binned
//! SAH (Wald 2007, "On fast Construction of SAH-based Bounding Volume Hierarchies") and
//! stored as a flat array of 32-byte nodes in depth-first order (the left child follows its
//! parent; interior nodes store the index of the right child).
//!
//! The hierarchy knows nothing about what a primitive is: traversal takes a closure that
//! intersects primitive `i`, so the same code serves the scene's shapes and each mesh's
//! triangles, monomorphised (no dynamic dispatch).

use crate::math::{Aabb, Ray, Vec3A};

/// One node: a box and either two children or a range of primitives.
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

/// The hierarchy: nodes, and the primitive indices in leaf order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    /// Nodes; the root is node 0 (absent when there is no primitive).
    pub nodes: Vec<Node>,
    /// Primitive indices in the order leaves reference them.
    pub order: Vec<u32>,
}

/// A ray prepared for box tests: origin, reciprocal direction, and per-axis direction signs.
#[derive(Clone, Copy, Debug)]
pub struct RayBoxTest {
    o: Vec3A,
    inv: Vec3A,
    neg: [bool; 3],
}

impl RayBoxTest {
    /// Precomputes what every box test needs.
    #[inline]
    pub fn new(ray: &Ray) -> Self {
        let inv = ray.d.recip();
        Self {
            o: ray.o,
            inv,
            neg: [ray.d.x < 0.0, ray.d.y < 0.0, ray.d.z < 0.0],
        }
    }

    /// Entry distance into `n`'s box when the ray overlaps it within (0, t_max).
    #[inline]
    pub fn hit(&self, n: &Node, t_max: f32) -> Option<f32> {
        let (min, max) = (Vec3A::from_array(n.min), Vec3A::from_array(n.max));
        let ta = (min - self.o) * self.inv;
        let tb = (max - self.o) * self.inv;
        let t0 = ta.min(tb).max_element().max(0.0);
        // 1 + 2γ(3) keeps boxes conservative under rounding (pbrt-v4 §6.8.2).
        let t1 = ta.max(tb).min_element() * (1.0 + 2.0 * crate::math::gamma(3));
        (t0 <= t1.min(t_max)).then_some(t0)
    }
}

impl Bvh {
    /// Builds the hierarchy over primitives with the given boxes (empty boxes are skipped).
    pub fn build(bounds: &[Aabb]) -> Self {
        super::build::build(bounds)
    }

    /// Bytes used by nodes and indices.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>() + self.order.len() * 4
    }

    /// Bounds of everything (empty when there is nothing).
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, Node::bounds)
    }

    /// Closest hit: visits nodes near-to-far, calling `hit(prim, t_max)` for the primitives of
    /// every leaf the ray reaches; `hit` returns the new closest distance when it finds a
    /// nearer intersection, which then shrinks the search.
    #[inline]
    pub fn closest<F: FnMut(u32, f32) -> Option<f32>>(&self, ray: &Ray, mut t_max: f32, mut hit: F) -> f32 {
        if self.nodes.is_empty() {
            return t_max;
        }
        let test = RayBoxTest::new(ray);
        let mut stack = [0u32; 64];
        let mut sp = 0usize;
        let mut node = 0u32;
        if test.hit(&self.nodes[0], t_max).is_none() {
            return t_max;
        }
        loop {
            let n = &self.nodes[node as usize];
            if n.is_leaf() {
                let first = n.offset as usize;
                for &prim in &self.order[first..first + n.prim_count() as usize] {
                    if let Some(t) = hit(prim, t_max) {
                        t_max = t;
                    }
                }
            } else {
                // Near child first along the split axis; the far one waits on the stack.
                let (left, right) = (node + 1, n.offset);
                let (near, far) = if test.neg[n.axis()] {
                    (right, left)
                } else {
                    (left, right)
                };
                let tn = test.hit(&self.nodes[near as usize], t_max);
                let tf = test.hit(&self.nodes[far as usize], t_max);
                match (tn, tf) {
                    (Some(a), Some(b)) => {
                        let (first, second) = if b < a { (far, near) } else { (near, far) };
                        if sp < stack.len() {
                            stack[sp] = second;
                            sp += 1;
                        }
                        node = first;
                        continue;
                    }
                    (Some(_), None) => {
                        node = near;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = far;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop the next node still in reach.
            loop {
                if sp == 0 {
                    return t_max;
                }
                sp -= 1;
                node = stack[sp];
                if test.hit(&self.nodes[node as usize], t_max).is_some() {
                    break;
                }
            }
        }
    }

    /// Any hit: true as soon as `hit(prim, t_max)` reports an intersection (shadow rays).
    #[inline]
    pub fn any<F: FnMut(u32, f32) -> bool>(&self, ray: &Ray, t_max: f32, mut hit: F) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let test = RayBoxTest::new(ray);
        let mut stack = [0u32; 64];
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let index = stack[sp];
            let n = &self.nodes[index as usize];
            if test.hit(n, t_max).is_none() {
                continue;
            }
            if n.is_leaf() {
                let first = n.offset as usize;
                if self.order[first..first + n.prim_count() as usize]
                    .iter()
                    .any(|&p| hit(p, t_max))
                {
                    return true;
                }
            } else {
                // Depth is bounded by the builder (at most 60 levels), so the stack cannot overflow.
                stack[sp] = n.offset;
                stack[sp + 1] = index + 1;
                sp += 2;
            }
        }
        false
    }
}
