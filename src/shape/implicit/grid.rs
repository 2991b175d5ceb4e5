//! A uniform grid of cells over the surface's bounds, each holding a guaranteed bound of ‖∇F‖
//! (its Lipschitz constant) or a mark that F has no root in it. Built in parallel; walked
//! front to back with the 3-D DDA of Amanatides & Woo (1987).
//!
//! This is the "refined over sub-boxes" bound: one global constant over the whole box is
//! as large as the steepest corner of the field, while per-cell constants let the marcher take
//! long steps wherever the field is flat, and skip cells that hold no surface altogether.

use super::field::Field;
use crate::math::{Aabb, Ray, Vec3A};
use rayon::prelude::*;

/// Marks a cell where F has no root.
pub const EMPTY: f32 = -1.0;

/// What a cell's visitor tells the walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Visit<R> {
    /// Go on to the next non-empty cell.
    Next,
    /// Stop the walk with this result.
    Stop(R),
    /// The ray is root-free up to this t (beyond the cell): resume the walk there.
    Resume(f32),
}

/// Cells per side of a block, the coarser level whose looser bounds allow steps across cells.
pub const BLOCK: u32 = 4;

/// Cells per axis along the longest side by default.
pub const DEFAULT_RESOLUTION: u32 = 32;

/// The cell grid.
#[derive(Clone, Debug)]
pub struct CellGrid {
    /// The box the cells tile.
    pub bounds: Aabb,
    /// Cells per axis.
    pub res: [u32; 3],
    cell: Vec3A,
    inv_cell: Vec3A,
    /// Per cell (x fastest): the bound of ‖∇F‖, or [`EMPTY`].
    pub lipschitz: Vec<f32>,
    /// Per cell: the range [k_lo, k_hi] of the curvature uᵀ∇²F u over unit directions ((−∞, ∞)
    /// where unknown or unbounded).
    pub curvature: Vec<(f32, f32)>,
    /// Blocks of [`BLOCK`]³ cells per axis.
    pub block_res: [u32; 3],
    /// Per block (x fastest): the bound of ‖∇F‖ and the curvature range over the block's box.
    pub block_bounds: Vec<(f32, (f32, f32))>,
    /// Per cell: the Chebyshev distance in cells to the nearest cell that may hold surface (0 for
    /// those, capped at 255), so a walk in an empty cell at distance k skips the (2k − 1)³ block
    /// of empty cells around it in one step (Cohen & Sheffer 1994, "proximity clouds").
    skip: Vec<u8>,
}

/// The box of element `i` (x fastest) of a grid of `res` elements of edge `size` from
/// `bounds.min`, clipped to `bounds` (the last blocks of a block grid may stick out).
fn box_of(i: usize, res: [u32; 3], bounds: Aabb, size: Vec3A) -> Aabb {
    let (rx, ry) = (res[0] as usize, res[1] as usize);
    let idx = Vec3A::new((i % rx) as f32, ((i / rx) % ry) as f32, (i / (rx * ry)) as f32);
    let lo = bounds.min + idx * size;
    Aabb::from_points(lo, (lo + size).min(bounds.max))
}

/// Chebyshev (L∞) distance transform of the non-empty cells, separable: along x, then the
/// running result along y and z with d(i) = min over j of max(|i − j|, d_prev(j)).
fn chebyshev_distances(lipschitz: &[f32], res: [u32; 3]) -> Vec<u8> {
    let (nx, ny, nz) = (res[0] as usize, res[1] as usize, res[2] as usize);
    let big = 255u32;
    let mut d: Vec<u32> = lipschitz.iter().map(|&l| if l == EMPTY { big } else { 0 }).collect();
    let idx = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
    let mut line = Vec::new();
    for axis in 0..3 {
        let (n, others) = match axis {
            0 => (nx, [(ny, 1), (nz, 2)]),
            1 => (ny, [(nx, 0), (nz, 2)]),
            _ => (nz, [(nx, 0), (ny, 1)]),
        };
        for a in 0..others[0].0 {
            for b in 0..others[1].0 {
                let at = |i: usize| {
                    let mut c = [0usize; 3];
                    c[axis] = i;
                    c[others[0].1] = a;
                    c[others[1].1] = b;
                    idx(c[0], c[1], c[2])
                };
                line.clear();
                line.extend((0..n).map(|i| d[at(i)]));
                for i in 0..n {
                    let best = (0..n).map(|j| (i.abs_diff(j) as u32).max(line[j])).min().unwrap_or(big);
                    d[at(i)] = best.min(big);
                }
            }
        }
    }
    d.into_iter().map(|v| v as u8).collect()
}

impl CellGrid {
    /// Bounds F and ‖∇F‖ in every cell of a grid with `longest` cells along the longest side.
    pub fn build(field: &Field, bounds: Aabb, longest: u32) -> CellGrid {
        let ext = bounds.extent();
        let m = ext.max_element();
        let res = [0, 1, 2].map(|i| ((longest as f32 * ext[i] / m).ceil() as u32).clamp(1, longest));
        let cell = ext / Vec3A::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let n = (res[0] * res[1] * res[2]) as usize;
        let bounds_per_cell: Vec<(f32, (f32, f32))> = (0..n)
            .into_par_iter()
            .map(|i| {
                let b = box_of(i, res, bounds, cell);
                let (flo, fhi) = field.range(&b);
                if flo > 0.0 || fhi < 0.0 {
                    (EMPTY, (f32::NEG_INFINITY, f32::INFINITY))
                } else {
                    (field.gradient_bound(&b), field.curvature(&b))
                }
            })
            .collect();
        let (lipschitz, curvature): (Vec<f32>, Vec<(f32, f32)>) = bounds_per_cell.into_iter().unzip();
        let skip = chebyshev_distances(&lipschitz, res);
        let block_res = res.map(|r| r.div_ceil(BLOCK));
        let nb = (block_res[0] * block_res[1] * block_res[2]) as usize;
        let block_size = cell * BLOCK as f32;
        let block_bounds = (0..nb)
            .into_par_iter()
            .map(|i| {
                let b = box_of(i, block_res, bounds, block_size);
                (field.gradient_bound(&b), field.curvature(&b))
            })
            .collect();
        CellGrid {
            bounds,
            res,
            cell,
            inv_cell: cell.recip(),
            lipschitz,
            curvature,
            block_res,
            block_bounds,
            skip,
        }
    }

    /// The box around the cells that may hold surface (empty when none do): rays are clipped
    /// to it before walking.
    pub fn surface_bounds(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        for (i, &l) in self.lipschitz.iter().enumerate() {
            if l != EMPTY {
                b = b.union(&box_of(i, self.res, self.bounds, self.cell));
            }
        }
        b
    }

    /// The block holding point `p` (clamped into the grid): its box, its bound of ‖∇F‖ and its
    /// curvature range.
    #[inline]
    pub fn block_at(&self, p: Vec3A) -> (Aabb, f32, (f32, f32)) {
        let size = self.cell * BLOCK as f32;
        let q = (p - self.bounds.min) / size;
        let i = [0, 1, 2].map(|a| (q[a] as i32).clamp(0, self.block_res[a] as i32 - 1) as u32);
        let lo = self.bounds.min + Vec3A::new(i[0] as f32, i[1] as f32, i[2] as f32) * size;
        let (l, h) = self.block_bounds[(i[0] + self.block_res[0] * (i[1] + self.block_res[1] * i[2])) as usize];
        (Aabb::from_points(lo, (lo + size).min(self.bounds.max)), l, h)
    }

    /// The shortest edge of a cell.
    pub fn min_cell(&self) -> f32 {
        self.cell.min_element()
    }

    /// Cells that may hold surface.
    pub fn surface_cells(&self) -> usize {
        self.lipschitz.iter().filter(|&&l| l != EMPTY).count()
    }

    /// The largest finite bound over all cells (the global Lipschitz constant) and the number of
    /// surface cells whose bound is infinite.
    pub fn max_bound(&self) -> (f32, usize) {
        let finite = self
            .lipschitz
            .iter()
            .filter(|l| l.is_finite())
            .fold(0.0f32, |a, &l| a.max(l));
        (finite, self.lipschitz.iter().filter(|l| !l.is_finite()).count())
    }

    /// Calls `visit(t_enter, t_exit, gradient bound, curvature range)` for every non-empty cell the ray crosses within
    /// [t0, t1], front to back, until it breaks. The per-axis state lives in scalars (not arrays
    /// indexed by the axis), which keeps the loop in registers.
    #[inline]
    pub fn walk<R>(
        &self,
        ray: &Ray,
        t0: f32,
        t1: f32,
        mut visit: impl FnMut(f32, f32, f32, (f32, f32)) -> Visit<R>,
    ) -> Option<R> {
        let res = [self.res[0] as i32, self.res[1] as i32, self.res[2] as i32];
        let (rx, rxy) = (res[0], res[0] * res[1]);
        let mut step = [0i32; 3];
        let mut delta = [f32::INFINITY; 3];
        for a in 0..3 {
            let d = ray.d[a];
            if d > 0.0 {
                step[a] = 1;
                delta[a] = self.cell[a] / d;
            } else if d < 0.0 {
                step[a] = -1;
                delta[a] = -self.cell[a] / d;
            }
        }
        let mut t = t0;
        // Each pass of the outer loop (re)starts the DDA at t: at the start, and after a skip.
        loop {
            let p = (ray.at(t) - self.bounds.min) * self.inv_cell;
            let mut idx = [0i32; 3];
            let mut t_next = [f32::INFINITY; 3];
            for a in 0..3 {
                // Truncation is floor here: p ≥ 0 up to rounding, and the clamp absorbs the rest (and NaN → 0).
                let i = (p[a] as i32).clamp(0, res[a] - 1);
                idx[a] = i;
                let next = if step[a] > 0 { i + 1 } else { i };
                if step[a] != 0 {
                    t_next[a] = (self.bounds.min[a] + next as f32 * self.cell[a] - ray.o[a]) / ray.d[a];
                }
            }
            let [mut ix, mut iy, mut iz] = idx;
            let [mut tx, mut ty, mut tz] = t_next;
            let mut may_skip = false;
            loop {
                let c = (ix + iy * rx + iz * rxy) as usize;
                let l = self.lipschitz[c];
                let k = self.skip[c] as i32;
                if may_skip && k >= 3 {
                    // Leave the block of cells within k − 1 of this one: all empty.
                    let r = k - 1;
                    let exit = |a: usize, i: i32| {
                        let face = if step[a] > 0 { i + r + 1 } else { i - r };
                        if step[a] == 0 {
                            f32::INFINITY
                        } else {
                            (self.bounds.min[a] + face as f32 * self.cell[a] - ray.o[a]) / ray.d[a]
                        }
                    };
                    let tj = exit(0, ix).min(exit(1, iy)).min(exit(2, iz));
                    if tj >= t1 {
                        return None;
                    }
                    if tj > t {
                        t = tj;
                        break;
                    }
                }
                may_skip = true;
                let axis = if tx <= ty && tx <= tz {
                    0
                } else if ty <= tz {
                    1
                } else {
                    2
                };
                let t_axis = match axis {
                    0 => tx,
                    1 => ty,
                    _ => tz,
                };
                let mut t_exit = if t_axis < t1 { t_axis } else { t1 };
                if t_exit < t {
                    t_exit = t;
                }
                if l != EMPTY {
                    match visit(t, t_exit, l, self.curvature[c]) {
                        Visit::Next => {}
                        Visit::Stop(r) => return Some(r),
                        Visit::Resume(tr) => {
                            if tr >= t1 {
                                return None;
                            }
                            if tr > t_exit {
                                t = tr;
                                break;
                            }
                        }
                    }
                }
                if t_exit >= t1 {
                    return None;
                }
                match axis {
                    0 => {
                        ix += step[0];
                        if ix < 0 || ix >= res[0] {
                            return None;
                        }
                        tx += delta[0];
                    }
                    1 => {
                        iy += step[1];
                        if iy < 0 || iy >= res[1] {
                            return None;
                        }
                        ty += delta[1];
                    }
                    _ => {
                        iz += step[2];
                        if iz < 0 || iz >= res[2] {
                            return None;
                        }
                        tz += delta[2];
                    }
                }
                t = t_exit;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::metaballs::{Ball, Metaballs};
    use super::*;

    fn grid_with(cells: impl Fn(usize) -> f32) -> CellGrid {
        let f = Field::Metaballs(Metaballs {
            balls: vec![Ball {
                center: Vec3A::ZERO,
                radius: 100.0,
                strength: 1.0,
            }],
            threshold: 0.5,
        });
        let b = Aabb::from_points(Vec3A::splat(-1.0), Vec3A::splat(1.0));
        let mut g = CellGrid::build(&f, b, 16);
        for (i, l) in g.lipschitz.iter_mut().enumerate() {
            *l = cells(i);
        }
        g.skip = chebyshev_distances(&g.lipschitz, g.res);
        g
    }

    /// With every cell non-empty the walk tiles the ray's segment with contiguous cells.
    #[test]
    fn walk_visits_cells_in_order_and_covers_the_segment() {
        let g = grid_with(|_| 1.0);
        let mut rng = crate::sampling::Rng::new(5, 5);
        for _ in 0..200 {
            let o = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - Vec3A::splat(2.0);
            let d = (Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3A::splat(0.5)).normalize();
            let ray = Ray::new(o, d);
            let Some((t0, t1)) = g.bounds.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let (mut last, mut covered) = (t0, 0.0);
            g.walk::<()>(&ray, t0, t1, |a, e, _, _| {
                assert!((a - last).abs() < 1e-5, "cells are contiguous");
                assert!(e >= a);
                covered += e - a;
                last = e;
                Visit::Next
            });
            assert!((covered - (t1 - t0)).abs() < 1e-4, "{covered} vs {}", t1 - t0);
        }
    }

    /// On a sparse grid, the walk with its empty-space skips reports exactly the non-empty cells
    /// that fine sampling of the ray finds, in order.
    #[test]
    fn skipping_never_misses_a_cell() {
        let mut rng = crate::sampling::Rng::new(8, 1);
        let occupied: Vec<bool> = (0..16 * 16 * 16).map(|_| rng.uniform() < 0.01).collect();
        // Each non-empty cell reports its own index as its "bound".
        let g = grid_with(|i| if occupied[i] { i as f32 } else { EMPTY });
        assert!(g.skip.iter().any(|&k| k >= 3), "the test must exercise skips");
        let cell_of = |p: Vec3A| {
            let q = ((p - g.bounds.min) * g.inv_cell)
                .floor()
                .clamp(Vec3A::ZERO, Vec3A::splat(15.0));
            q.x as usize + 16 * (q.y as usize + 16 * q.z as usize)
        };
        for _ in 0..300 {
            let o = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0 - Vec3A::splat(2.0);
            let d = (Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) - Vec3A::splat(0.5)).normalize();
            let ray = Ray::new(o, d);
            let Some((t0, t1)) = g.bounds.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            let mut walked = Vec::new();
            g.walk::<()>(&ray, t0, t1, |_, _, l, _| {
                walked.push(l as usize);
                Visit::Next
            });
            let mut sampled: Vec<usize> = Vec::new();
            let n = 20_000;
            for k in 0..n {
                let c = cell_of(ray.at(t0 + (t1 - t0) * (k as f32 + 0.5) / n as f32));
                if occupied[c] && sampled.last() != Some(&c) {
                    sampled.push(c);
                }
            }
            // Fine sampling may miss a cell the ray only grazes; the walk must hold all it found.
            let mut it = walked.iter();
            for c in &sampled {
                assert!(
                    it.any(|w| w == c),
                    "cell {c} missing from {walked:?} (sampled {sampled:?})"
                );
            }
        }
    }
}
