//! The closed set of scalar fields F whose zero set is an implicit surface. Convention:
//! F < 0 inside, F > 0 outside, so ∇F is the outward normal.

use super::metaballs::Metaballs;
use super::program::Program;
use super::sdf::{SdfNode, SdfPrim};
use super::volume::Volume;
use crate::math::{Aabb, Vec3A};

/// A field and everything the marcher asks of it: values, gradients, and guaranteed bounds of
/// both over boxes.
#[derive(Clone, Debug)]
pub enum Field {
    /// A user expression F(x, y, z).
    Expression(Program),
    /// A signed distance field (CSG tree).
    Sdf(SdfNode),
    /// Blobs with a threshold.
    Metaballs(Metaballs),
    /// A voxel grid's trilinear interpolant v, as F = iso − v (inside where v > iso).
    Volume {
        /// The samples.
        volume: Volume,
        /// The iso value.
        iso: f32,
    },
    /// Another field intersected with a box: max(F, d_box), so a cut-open solid gets flat caps.
    /// The maximum of two Lipschitz functions is Lipschitz with the larger constant.
    Clipped(Box<Field>, Aabb),
}

/// Signed distance to an axis-aligned box and its gradient.
#[inline]
fn box_distance(b: &Aabb, p: Vec3A) -> (f32, Vec3A) {
    SdfPrim::Box {
        half: 0.5 * b.extent(),
        r: 0.0,
    }
    .eval(p - b.center())
}

impl Field {
    /// F at a point.
    #[inline(always)]
    pub fn value(&self, p: Vec3A) -> f32 {
        match self {
            Field::Expression(prog) => prog.value(p),
            Field::Sdf(n) => n.eval(p).0,
            Field::Metaballs(m) => m.value(p),
            Field::Volume { volume, iso } => iso - volume.value(p),
            Field::Clipped(f, b) => f.value(p).max(box_distance(b, p).0),
        }
    }

    /// F and its analytic gradient at a point.
    #[inline]
    pub fn value_grad(&self, p: Vec3A) -> (f32, Vec3A) {
        match self {
            Field::Expression(prog) => prog.value_grad(p),
            Field::Sdf(n) => n.eval(p),
            Field::Metaballs(m) => m.value_grad(p),
            Field::Volume { volume, iso } => {
                let (v, g) = volume.value_grad(p);
                (iso - v, -g)
            }
            Field::Clipped(f, b) => {
                let (a, c) = (f.value_grad(p), box_distance(b, p));
                if c.0 > a.0 {
                    c
                } else {
                    a
                }
            }
        }
    }

    /// A guaranteed range (lo, hi) of F over a box: when it excludes 0, the box holds no
    /// surface and the marcher skips it.
    pub fn range(&self, b: &Aabb) -> (f32, f32) {
        match self {
            Field::Expression(prog) => {
                let r = prog.range(b);
                (r.lo as f32, r.hi as f32)
            }
            Field::Sdf(n) => {
                // 1-Lipschitz: F(box) ⊂ F(centre) ± half-diagonal.
                let r = 0.5 * b.extent().length() * (1.0 + 1e-5) + 1e-6;
                let d = n.eval(b.center()).0;
                (d - r, d + r)
            }
            Field::Metaballs(m) => m.range(b),
            Field::Volume { volume, iso } => {
                let (lo, hi) = volume.range(b.min, b.max);
                let pad = 1e-6 * (lo.abs() + hi.abs()) + 1e-7;
                (iso - hi - pad, iso - lo + pad)
            }
            Field::Clipped(f, clip) => {
                let (lo, hi) = f.range(b);
                let r = 0.5 * b.extent().length() * (1.0 + 1e-5) + 1e-6;
                let d = box_distance(clip, b.center()).0;
                (lo.max(d - r), hi.max(d + r))
            }
        }
    }

    /// A guaranteed upper bound of ‖∇F‖ over a box (may be infinite).
    pub fn gradient_bound(&self, b: &Aabb) -> f32 {
        match self {
            Field::Expression(prog) => prog.gradient_bound(b) as f32,
            Field::Sdf(_) => 1.0,
            Field::Metaballs(m) => m.gradient_bound(b),
            Field::Volume { volume, .. } => volume.grad_bound(b.min, b.max) * (1.0 + 1e-5),
            Field::Clipped(f, _) => f.gradient_bound(b).max(1.0),
        }
    }

    /// A guaranteed range [k_lo, k_hi] of the curvature uᵀ∇²F u along unit directions over a
    /// box, for the marcher's second-order steps (rounded outwards to f32); (−∞, ∞) where none is
    /// known. Expressions bound their interval Hessian; signed distances proved convex over the
    /// box ([`SdfNode::convex_over`](super::sdf::SdfNode::convex_over)) give [0, ∞) (convexity
    /// holds across their creases too, where the Hessian does not exist); a clip box, itself a
    /// convex distance, keeps a convex field convex.
    pub fn curvature(&self, b: &Aabb) -> (f32, f32) {
        match self {
            Field::Sdf(n) if n.convex_over(b.center(), 0.5 * b.extent().length()) => (0.0, f32::INFINITY),
            Field::Clipped(f, _) if f.curvature(b).0 >= 0.0 => (0.0, f32::INFINITY),
            Field::Expression(prog) => {
                let (lo, hi) = prog.curvature(b);
                let (l, h) = (lo as f32, hi as f32);
                let l = if (l as f64) > lo { l.next_down() } else { l };
                let h = if (h as f64) < hi { h.next_up() } else { h };
                (l, h)
            }
            _ => (f32::NEG_INFINITY, f32::INFINITY),
        }
    }

    /// The name used in scene files.
    pub fn kind(&self) -> &'static str {
        match self {
            Field::Expression(_) => "expression",
            Field::Sdf(_) => "sdf",
            Field::Metaballs(_) => "metaballs",
            Field::Volume { .. } => "volume",
            Field::Clipped(f, _) => f.kind(),
        }
    }
}
