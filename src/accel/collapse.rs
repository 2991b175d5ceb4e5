//! The binary build tree collapsed into 8-wide nodes ([`Node8`]) with the least SAH cost, by
//! dynamic programming (Ylitie, Karras & Laine 2017, "Efficient Incoherent Ray Traversal on
//! GPUs Through Compressed Wide BVHs", §3.1).
//!
//! A wide node's children are a cut of the binary subtree below it: at most eight binary
//! nodes, each either a leaf or the root of a wide node of its own. For every binary node n
//! and every i = 1..=8, C(n, i) is the least cost of n's subtree as at most i such roots:
//! - C(n, 1) = A(n)·c_leaf·⌈N/B⌉ for a leaf, A(n)·c_node + D(n, 8) otherwise,
//! - C(n, i) = min(C(n, 1), D(n, i)) for i ≥ 2,
//! - D(n, i) = min over k = 1..i−1 of C(left, k) + C(right, i − k),
//!
//! with A the surface area, N the primitives under n and B the block size (primitives tested
//! at once). Only binary leaves can be leaves: the build splits no node of at most B
//! primitives, so every interior node has more than one leaf test's worth. Costs are in units
//! of one block test, with the build's node cost (`build::TRAVERSAL_COST`) for a wide node.
//! A subtree with L < 8 leaves has C(n, i) = C(n, L) for i ≥ L, which spares most of the
//! work near the leaves. Only the choices are stored per node (9 bytes); the costs go up the
//! recursion.
//!
//! It replaced the greedy collapse of Wald et al. 2008 (open the largest interior child until
//! there are eight). Measured on the `bench-trace` ray sets with both builds tracing at the
//! same time, one thread each on the two cores (`bench/trace-ab.sh`, medians of 4 rounds):
//! the generated sphere of level 7 +6 % coherent and +4 % incoherent, the Stanford dragon
//! +4 % and +6 %; callgrind counts 3.3 % fewer instructions per coherent ray (level-6 sphere)
//! and 1.6 % fewer per incoherent one (dragon); 14 % fewer nodes. It takes about 11 ms of the
//! generated sphere's 0.25 s build on 2 threads (3 ms solving, 8 ms filling the nodes).

use super::build::TRAVERSAL_COST;
use super::bvh::Node;
use super::wide::{Node8, INTERIOR, WIDTH};
use crate::math::Vec3A;
use std::mem::MaybeUninit;

/// Cost of testing one block of primitives (the build's unit).
const BLOCK_COST: f32 = 1.0;

/// Subtrees of more binary nodes than this are solved in parallel.
const PARALLEL_NODES: usize = 8 * 1024;

/// The dynamic program's decisions for one binary node (what the wide tree is made from; the
/// costs themselves are only needed by the parent and travel up the recursion).
#[derive(Clone, Copy, Debug)]
struct Choice {
    /// For each i: 0 when n itself is the one root, else k, the roots taken from the left
    /// child (i − k from the right).
    split: [u8; WIDTH],
    /// The split of the eight children of n as a wide node (k from the left).
    wide: u8,
}

/// C(n, i) for i = 1..=8 at index i − 1, and the leaves under n (at most 8: beyond, more
/// roots change nothing).
#[derive(Clone, Copy, Debug)]
struct Costs {
    cost: [f32; WIDTH],
    leaves: u8,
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
    out.reserve(binary.len() / 4 + 1);
    super::huge_pages::advise(&mut out);
    out.push(Node8::empty());
    if binary[0].is_leaf() {
        // Everything in one leaf: a root with one leaf child.
        set_child(&mut out[0], 0, &binary[0], binary[0].offset, binary[0].prim_count());
        return out;
    }
    let dp = solved(binary, block.max(1));
    fill(binary, &dp, 0, 0, &mut out);
    out
}

/// The choices of every binary node, written once each (no zero-filled array first).
fn solved(binary: &[Node], block: u32) -> Vec<Choice> {
    let mut dp = Vec::with_capacity(binary.len());
    solve(binary, 0, &mut dp.spare_capacity_mut()[..binary.len()], block);
    // SAFETY: `solve` writes the choice of every node of the subtree it is given, and node 0's
    // subtree is the whole tree.
    unsafe { dp.set_len(binary.len()) };
    dp
}

/// Solves the subtree of binary node `base`, writing its choices `dp` (the subtree's nodes
/// are `base..base + dp.len()`, depth-first: the left child follows its parent, the right
/// child's subtree comes after the left one's), and returns the costs of `base`.
fn solve(binary: &[Node], base: usize, dp: &mut [MaybeUninit<Choice>], block: u32) -> Costs {
    let n = &binary[base];
    let a = area(n);
    if n.is_leaf() {
        dp[0].write(Choice {
            split: [0; WIDTH],
            wide: 0,
        });
        let c = a * BLOCK_COST * n.prim_count().div_ceil(block) as f32;
        return Costs {
            cost: [c; WIDTH],
            leaves: 1,
        };
    }
    let r = n.offset as usize - base;
    let (me, rest) = dp.split_at_mut(1);
    let (left, right) = rest.split_at_mut(r - 1);
    let (l, r) = if left.len() + right.len() > PARALLEL_NODES {
        rayon::join(
            || solve(binary, base + 1, left, block),
            || solve(binary, base + r, right, block),
        )
    } else {
        (
            solve(binary, base + 1, left, block),
            solve(binary, base + r, right, block),
        )
    };
    // D(n, i), the best k for i roots: k ≤ l.leaves and i − k ≤ r.leaves suffice (more
    // roots than leaves cost the same as as many roots as leaves), so also i ≤ their sum.
    let split = |i: usize| {
        let i = i.min(l.leaves as usize + r.leaves as usize);
        let mut best = (f32::INFINITY, 0u8);
        for k in i.saturating_sub(r.leaves as usize).max(1)..=(i - 1).min(l.leaves as usize) {
            let c = l.cost[k - 1] + r.cost[i - k - 1];
            if c < best.0 {
                best = (c, k as u8);
            }
        }
        best
    };
    let leaves = (l.leaves + r.leaves).min(WIDTH as u8);
    let (d8, wide) = split(WIDTH);
    let c1 = a * TRAVERSAL_COST + d8;
    let mut costs = Costs {
        cost: [c1; WIDTH],
        leaves,
    };
    let mut choice = Choice {
        split: [0; WIDTH],
        wide,
    };
    // i roots for i up to the leaves under n; beyond, the same as for that many.
    let top = leaves as usize;
    for i in 2..=top {
        let (c, k) = if i == WIDTH { (d8, wide) } else { split(i) };
        if c < c1 {
            costs.cost[i - 1] = c;
            choice.split[i - 1] = k;
        }
    }
    for i in top + 1..=WIDTH {
        costs.cost[i - 1] = costs.cost[top - 1];
        choice.split[i - 1] = choice.split[top - 1];
    }
    me[0].write(choice);
    costs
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
fn cut(binary: &[Node], dp: &[Choice], n: usize, i: usize, roots: &mut [usize; WIDTH], k: &mut usize) {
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
/// below it (fixed arrays, no allocation per node). Serial: filling subtrees in parallel and
/// splicing them took as long on 2 threads (8.3–8.7 ms for the generated sphere's 34,521
/// nodes) and 1.7 × as long on one (13.5–14.4 against 8.1–8.3 ms).
fn fill(binary: &[Node], dp: &[Choice], b: usize, w: usize, out: &mut Vec<Node8>) {
    let k = dp[b].wide as usize;
    let mut roots = [0usize; WIDTH];
    let mut n = 0;
    cut(binary, dp, b + 1, k, &mut roots, &mut n);
    cut(binary, dp, binary[b].offset as usize, WIDTH - k, &mut roots, &mut n);
    let mut pending = [(0usize, 0usize); WIDTH];
    let mut np = 0;
    for (lane, &c) in roots[..n].iter().enumerate() {
        let node = &binary[c];
        if node.is_leaf() {
            set_child(&mut out[w], lane, node, node.offset, node.prim_count());
        } else {
            let idx = out.len();
            out.push(Node8::empty());
            set_child(&mut out[w], lane, &binary[c], idx as u32, INTERIOR);
            pending[np] = (c, idx);
            np += 1;
        }
    }
    for &(c, idx) in &pending[..np] {
        fill(binary, dp, c, idx, out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::wide::EMPTY;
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
            a * TRAVERSAL_COST as f64 + wide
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
                    // One leaf under a root node.
                    area(&binary[0]) as f64 * (TRAVERSAL_COST + BLOCK_COST * n.div_ceil(block as usize) as f32) as f64
                } else {
                    best(&binary, 0, block, &mut vec![None; binary.len()])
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

    /// The tree does not depend on the thread count (the dynamic program splits its work
    /// over subtrees of more than `PARALLEL_NODES` nodes).
    #[test]
    fn the_collapse_is_the_same_on_any_number_of_threads() {
        let (binary, _) = super::super::build::build(&boxes(8, 60_000, 0.05), 1);
        assert!(binary.len() > 4 * PARALLEL_NODES, "{} nodes", binary.len());
        let on = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| collapse(&binary, 1))
        };
        assert_eq!(on(1), on(2));
    }
}
