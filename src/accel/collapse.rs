//! The binary build tree collapsed into 8-wide nodes ([`Node8`]) with the least SAH cost, by
//! dynamic programming (Ylitie, Karras & Laine 2017, "Efficient Incoherent Ray Traversal on
//! GPUs Through Compressed Wide BVHs", §3.1).
//!
//! A wide node's children are a cut of the binary subtree below it: at most eight binary
//! nodes, each either a leaf or the root of a wide node of its own. For every binary node n
//! and every i = 1..=8, C(n, i) is the least cost of n's subtree as at most i such roots:
//! - C(n, 1) = min(A(n)·c_leaf·⌈N/B⌉ if n can be one leaf, A(n)·c_node + D(n, 8)),
//! - C(n, i) = min(C(n, 1), D(n, i)) for i ≥ 2,
//! - D(n, i) = min over k = 1..i−1 of C(left, k) + C(right, i − k),
//!
//! with A the surface area, N the primitives under n and B the block size (primitives tested
//! at once). A binary leaf is always one leaf; an interior node with at most B primitives may
//! become one (its primitives are contiguous in the build's order). Costs are in units of
//! one block test, with the build's node cost (`build::TRAVERSAL_COST`) for a wide node.
//! It replaced the greedy collapse of Wald et al. 2008 (open the largest interior child until
//! there are eight). Measured on the `bench-trace` ray sets with both builds tracing at the
//! same time, one thread each on the two cores (`bench/trace-ab.sh`, medians of 4 rounds):
//! the generated sphere of level 7 +6 % coherent and +4 % incoherent, the Stanford dragon
//! +4 % and +6 %; callgrind counts 3.3 % fewer instructions per coherent ray (level-6 sphere)
//! and 1.6 % fewer per incoherent one (dragon); 14 % fewer nodes; builds about 2 % longer.

use super::build::TRAVERSAL_COST;
use super::bvh::Node;
use super::wide::{Node8, EMPTY, INTERIOR, WIDTH};
use crate::math::Vec3A;

/// Cost of testing one block of primitives (the build's unit).
const BLOCK_COST: f32 = 1.0;

/// Subtrees of more binary nodes than this are solved in parallel.
const PARALLEL_NODES: usize = 8 * 1024;

/// Wide-tree depths whose children's subtrees are filled in parallel (up to 8 and 64
/// subtrees; below, the work per subtree is too small to share).
const PARALLEL_DEPTHS: u32 = 2;

/// The dynamic program's answer for one binary node.
#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    /// C(n, i) at index i − 1.
    cost: [f32; WIDTH],
    /// For each i: 0 when n itself is the one root, else k, the roots taken from the left
    /// child (i − k from the right).
    split: [u8; WIDTH],
    /// The split of the eight children of n as a wide node (k from the left).
    wide: u8,
    /// n as one root is a leaf (else a wide node).
    leaf: bool,
    /// First primitive of n's subtree in the build's order, and how many there are.
    first: u32,
    count: u32,
}

fn area(n: &Node) -> f32 {
    let d = (Vec3A::from_array(n.max) - Vec3A::from_array(n.min)).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Collapses `binary` (root at 0, stored depth-first) into wide nodes (root at 0) of least
/// SAH cost, for primitives tested `block` at a time.
pub fn collapse(binary: &[Node], block: u32) -> Vec<Node8> {
    let mut out = Vec::new();
    if binary.is_empty() {
        return out;
    }
    let mut dp = vec![Entry::default(); binary.len()];
    solve(binary, 0, &mut dp, block.max(1));
    out.reserve(binary.len() / 4 + 1);
    out.push(Node8::empty());
    if dp[0].leaf {
        // Everything in one leaf: a root with one leaf child.
        set_child(&mut out[0], 0, &binary[0], dp[0].first, dp[0].count);
    } else {
        fill(binary, &dp, 0, 0, 0, &mut out);
    }
    out
}

/// Solves the subtree of binary node `base`, whose entries are `dp` (the subtree's nodes are
/// `base..base + dp.len()`, depth-first: the left child follows its parent, the right
/// child's subtree comes after the left one's).
fn solve(binary: &[Node], base: usize, dp: &mut [Entry], block: u32) {
    let n = &binary[base];
    let a = area(n);
    if n.is_leaf() {
        let c = a * BLOCK_COST * n.prim_count().div_ceil(block) as f32;
        dp[0] = Entry {
            cost: [c; WIDTH],
            split: [0; WIDTH],
            wide: 0,
            leaf: true,
            first: n.offset,
            count: n.prim_count(),
        };
        return;
    }
    let r = n.offset as usize - base;
    let (me, rest) = dp.split_at_mut(1);
    let (left, right) = rest.split_at_mut(r - 1);
    if left.len() + right.len() > PARALLEL_NODES {
        rayon::join(
            || solve(binary, base + 1, left, block),
            || solve(binary, base + r, right, block),
        );
    } else {
        solve(binary, base + 1, left, block);
        solve(binary, base + r, right, block);
    }
    let (l, r) = (&left[0], &right[0]);
    // D(n, i): the best k for i roots.
    let split = |i: usize| {
        let mut best = (f32::INFINITY, 0u8);
        for k in 1..i {
            let c = l.cost[k - 1] + r.cost[i - k - 1];
            if c < best.0 {
                best = (c, k as u8);
            }
        }
        best
    };
    let (d8, wide) = split(WIDTH);
    let count = l.count + r.count;
    let mut c1 = a * TRAVERSAL_COST + d8;
    let mut leaf = false;
    if count <= block {
        let c = a * BLOCK_COST;
        if c <= c1 {
            (c1, leaf) = (c, true);
        }
    }
    let mut e = Entry {
        cost: [c1; WIDTH],
        split: [0; WIDTH],
        wide,
        leaf,
        first: l.first,
        count,
    };
    for i in 2..=WIDTH {
        let (c, k) = split(i);
        if c < c1 {
            e.cost[i - 1] = c;
            e.split[i - 1] = k;
        }
    }
    me[0] = e;
}

fn set_child(w: &mut Node8, lane: usize, n: &Node, child: u32, count: u32) {
    for axis in 0..3 {
        w.min[axis][lane] = n.min[axis];
        w.max[axis][lane] = n.max[axis];
    }
    w.child[lane] = child;
    w.count[lane] = count;
}

/// Appends to `roots` the (at most `i`) roots of the cut chosen for binary node `n`.
fn cut(binary: &[Node], dp: &[Entry], n: usize, i: usize, roots: &mut [usize; WIDTH], k: &mut usize) {
    let s = dp[n].split[i - 1] as usize;
    if s == 0 {
        roots[*k] = n;
        *k += 1;
    } else {
        cut(binary, dp, n + 1, s, roots, k);
        cut(binary, dp, binary[n].offset as usize, i - s, roots, k);
    }
}

/// Fills wide node `w` from binary node `b` (chosen as a wide node), then the wide nodes
/// below it (fixed arrays, no allocation per node).
fn fill(binary: &[Node], dp: &[Entry], b: usize, w: usize, depth: u32, out: &mut Vec<Node8>) {
    let k = dp[b].wide as usize;
    let mut roots = [0usize; WIDTH];
    let mut n = 0;
    cut(binary, dp, b + 1, k, &mut roots, &mut n);
    cut(binary, dp, binary[b].offset as usize, WIDTH - k, &mut roots, &mut n);
    let mut pending = [(0usize, 0usize); WIDTH];
    let mut np = 0;
    for (lane, &c) in roots[..n].iter().enumerate() {
        let e = &dp[c];
        if e.leaf {
            set_child(&mut out[w], lane, &binary[c], e.first, e.count);
        } else {
            let idx = out.len();
            out.push(Node8::empty());
            set_child(&mut out[w], lane, &binary[c], idx as u32, INTERIOR);
            pending[np] = (c, idx);
            np += 1;
        }
    }
    if depth >= PARALLEL_DEPTHS {
        for &(c, idx) in &pending[..np] {
            fill(binary, dp, c, idx, depth + 1, out);
        }
        return;
    }
    // Near the root: each child's subtree on its own (in parallel), then spliced in order. Its
    // root replaces the placeholder at `idx`, the rest is appended; the result is the tree
    // the serial recursion builds, with the subtrees in the same order.
    use rayon::prelude::*;
    let subs: Vec<Vec<Node8>> = pending[..np]
        .par_iter()
        .map(|&(c, _)| {
            let mut sub = vec![Node8::empty()];
            fill(binary, dp, c, 0, depth + 1, &mut sub);
            sub
        })
        .collect();
    for (&(_, idx), sub) in pending[..np].iter().zip(subs) {
        // Sub-node j ≥ 1 lands at base + j − 1 (no child points at the sub-root, j = 0).
        let base = out.len() as u32;
        for (j, mut node) in sub.into_iter().enumerate() {
            for lane in 0..WIDTH {
                if node.count[lane] != EMPTY && node.count[lane] & INTERIOR != 0 {
                    node.child[lane] += base - 1;
                }
            }
            if j == 0 {
                out[idx] = node;
            } else {
                out.push(node);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Aabb;
    use crate::sampling::Rng;

    fn boxes(seed: u64, n: usize, size: f32) -> Vec<Aabb> {
        let mut rng = Rng::new(seed, 3);
        (0..n)
            .map(|_| {
                let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 10.0;
                let e = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * size;
                Aabb { min: c, max: c + e }
            })
            .collect()
    }

    /// The SAH cost of a wide tree, summed from its nodes.
    fn tree_cost(binary: &[Node], wide: &[Node8], block: u32) -> f64 {
        let lane_area = |n: &Node8, l: usize| {
            let d = [0, 1, 2].map(|a| (n.max[a][l] - n.min[a][l]).max(0.0) as f64);
            d[0] * d[1] + d[1] * d[2] + d[2] * d[0]
        };
        let mut c = area(&binary[0]) as f64 * TRAVERSAL_COST as f64;
        for n in wide {
            for l in 0..WIDTH {
                if n.count[l] == EMPTY {
                    continue;
                }
                c += if n.count[l] & INTERIOR != 0 {
                    lane_area(n, l) * TRAVERSAL_COST as f64
                } else {
                    lane_area(n, l) * BLOCK_COST as f64 * n.count[l].div_ceil(block) as f64
                };
            }
        }
        c
    }

    /// Every cut of the subtree of `n` into at most `max` roots.
    fn cuts(binary: &[Node], n: usize, max: usize) -> Vec<Vec<usize>> {
        let mut all = vec![vec![n]];
        if binary[n].is_leaf() || max < 2 {
            return all;
        }
        for cl in cuts(binary, n + 1, max - 1) {
            for cr in cuts(binary, binary[n].offset as usize, max - cl.len()) {
                all.push([cl.clone(), cr].concat());
            }
        }
        all
    }

    fn prims(binary: &[Node], n: usize) -> u32 {
        if binary[n].is_leaf() {
            binary[n].prim_count()
        } else {
            prims(binary, n + 1) + prims(binary, binary[n].offset as usize)
        }
    }

    /// The least cost of the subtree of `n` as one root, by trying every cut.
    fn best(binary: &[Node], n: usize, block: u32, memo: &mut Vec<Option<f64>>) -> f64 {
        if let Some(c) = memo[n] {
            return c;
        }
        let a = area(&binary[n]) as f64;
        let node = &binary[n];
        let c = if node.is_leaf() {
            a * BLOCK_COST as f64 * node.prim_count().div_ceil(block) as f64
        } else {
            let mut wide = f64::INFINITY;
            for cl in cuts(binary, n + 1, WIDTH - 1) {
                for cr in cuts(binary, node.offset as usize, WIDTH - cl.len()) {
                    let s: f64 = cl.iter().chain(&cr).map(|&x| best(binary, x, block, memo)).sum();
                    wide = wide.min(s);
                }
            }
            let mut c = a * TRAVERSAL_COST as f64 + wide;
            if prims(binary, n) <= block {
                c = c.min(a * BLOCK_COST as f64);
            }
            c
        };
        memo[n] = Some(c);
        c
    }

    /// The collapse reaches the least cost that trying every possible wide tree finds, and
    /// its leaves hold every primitive exactly once.
    #[test]
    fn the_collapse_has_the_least_sah_cost() {
        for seed in 0..40u64 {
            for block in [1u32, 4, 8] {
                let n = 3 + (seed as usize * 7) % 60;
                let (binary, order) = super::super::build::build(&boxes(seed, n, 0.5 + seed as f32 * 0.1), block);
                let wide = collapse(&binary, block);
                let got = tree_cost(&binary, &wide, block);
                let want = if binary.len() == 1 {
                    area(&binary[0]) as f64 * (TRAVERSAL_COST + BLOCK_COST * n.div_ceil(block as usize) as f32) as f64
                } else {
                    best(&binary, 0, block, &mut vec![None; binary.len()])
                        + if binary.len() > 1 && wide[0].count.iter().filter(|&&c| c != EMPTY).count() == 1 {
                            // The whole tree as one leaf under a root node.
                            area(&binary[0]) as f64 * TRAVERSAL_COST as f64
                        } else {
                            0.0
                        }
                };
                assert!(
                    (got - want).abs() <= 1e-5 * want,
                    "seed {seed}, block {block}: {got} against {want}"
                );
                let mut seen = vec![0u32; order.len()];
                for w in &wide {
                    for l in 0..WIDTH {
                        if w.count[l] != EMPTY && w.count[l] & INTERIOR == 0 {
                            assert!(w.count[l] <= block.max(8));
                            for p in w.child[l]..w.child[l] + w.count[l] {
                                seen[p as usize] += 1;
                            }
                        }
                    }
                }
                assert!(seen.iter().all(|&s| s == 1), "seed {seed}, block {block}");
            }
        }
    }

    /// The parallel fill near the root gives exactly the serial recursion's nodes.
    #[test]
    fn parallel_fill_matches_the_serial_one() {
        let (binary, _) = super::super::build::build(&boxes(8, 20_000, 0.05), 4);
        let parallel = collapse(&binary, 4);
        let mut dp = vec![Entry::default(); binary.len()];
        solve(&binary, 0, &mut dp, 4);
        let mut serial = vec![Node8::empty()];
        fill(&binary, &dp, 0, 0, PARALLEL_DEPTHS, &mut serial);
        assert!(parallel.len() > 500);
        assert_eq!(parallel, serial);
    }
}
