//! Signed distance fields: primitives and constructive solid geometry (Hart 1996, "Sphere
//! tracing"; the primitive formulas as collected by Quílez, "distance functions"). Every node
//! returns the distance and its exact gradient. Every node is 1-Lipschitz (union and
//! intersection are min and max, difference is max(a, −b), the polynomial smooth union has
//! gradient h∇a + (1−h)∇b), and transforms are limited to rotations, uniform scales and
//! translations, which keep distances exact up to the scale factor. So L = 1 and
//! Lipschitz marching is sphere tracing.

use crate::math::{Affine3A, Mat3A, Vec3A};

/// A primitive in its own frame (centred at the origin; axis-symmetric ones around +y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SdfPrim {
    /// Sphere of radius `r`.
    Sphere {
        /// Radius.
        r: f32,
    },
    /// Box with half edge lengths `half`, corners rounded by `r` (0 = sharp).
    Box {
        /// Half edge lengths.
        half: Vec3A,
        /// Rounding radius (≤ the smallest half edge).
        r: f32,
    },
    /// Torus around the y axis: ring radius `major`, tube radius `minor`.
    Torus {
        /// Ring radius.
        major: f32,
        /// Tube radius.
        minor: f32,
    },
    /// Capped cylinder along y: radius `r`, from y = −`half_h` to `half_h`.
    Cylinder {
        /// Radius.
        r: f32,
        /// Half height.
        half_h: f32,
    },
    /// Capsule along y: the points within `r` of the segment y ∈ [−`half_h`, `half_h`].
    Capsule {
        /// Radius.
        r: f32,
        /// Half length of the axis segment.
        half_h: f32,
    },
}

/// A rigid motion with uniform scale: world = scale · rot · local + translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdfTransform {
    /// World → local.
    pub to_local: Affine3A,
    /// The rotation part (local → world, orthonormal).
    pub rot: Mat3A,
    /// The uniform scale.
    pub scale: f32,
}

/// What a node combines.
#[derive(Clone, Debug, PartialEq)]
pub enum SdfKind {
    /// A primitive.
    Prim(SdfPrim),
    /// min of the children.
    Union(Vec<SdfNode>),
    /// max of the children.
    Intersection(Vec<SdfNode>),
    /// The first child minus all the others: max(a, −b, −c, …).
    Difference(Vec<SdfNode>),
    /// Polynomial smooth minimum with blend radius `k`, folded over the children.
    SmoothUnion(f32, Vec<SdfNode>),
}

/// A node of the CSG tree with its optional transform.
#[derive(Clone, Debug, PartialEq)]
pub struct SdfNode {
    /// Placement of the node (applied before its children's).
    pub xf: Option<SdfTransform>,
    /// The operation or primitive.
    pub kind: SdfKind,
}

fn sign(v: f32) -> f32 {
    if v < 0.0 {
        -1.0
    } else {
        1.0
    }
}

fn unit_or(v: Vec3A, len: f32, fallback: Vec3A) -> Vec3A {
    if len > 0.0 {
        v / len
    } else {
        fallback
    }
}

impl SdfPrim {
    /// Distance and gradient in the primitive's frame.
    pub fn eval(&self, p: Vec3A) -> (f32, Vec3A) {
        match *self {
            SdfPrim::Sphere { r } => {
                let len = p.length();
                (len - r, unit_or(p, len, Vec3A::Y))
            }
            SdfPrim::Box { half, r } => {
                let q = p.abs() - (half - Vec3A::splat(r));
                let s = Vec3A::new(sign(p.x), sign(p.y), sign(p.z));
                let m = q.max_element();
                if m > 0.0 {
                    let o = q.max(Vec3A::ZERO);
                    let len = o.length();
                    (len - r, s * o / len)
                } else {
                    let axis = if q.x >= q.y && q.x >= q.z {
                        0
                    } else if q.y >= q.z {
                        1
                    } else {
                        2
                    };
                    (m - r, Vec3A::AXES[axis] * s[axis])
                }
            }
            SdfPrim::Torus { major, minor } => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                let radial = if rho > 0.0 {
                    Vec3A::new(p.x / rho, 0.0, p.z / rho)
                } else {
                    Vec3A::X
                };
                let (qx, qy) = (rho - major, p.y);
                let len = (qx * qx + qy * qy).sqrt();
                let g = if len > 0.0 {
                    (radial * qx + Vec3A::Y * qy) / len
                } else {
                    Vec3A::Y
                };
                (len - minor, g)
            }
            SdfPrim::Cylinder { r, half_h } => {
                let rho = (p.x * p.x + p.z * p.z).sqrt();
                let radial = if rho > 0.0 {
                    Vec3A::new(p.x / rho, 0.0, p.z / rho)
                } else {
                    Vec3A::X
                };
                let vertical = Vec3A::Y * sign(p.y);
                let (dx, dy) = (rho - r, p.y.abs() - half_h);
                if dx > 0.0 || dy > 0.0 {
                    let (ox, oy) = (dx.max(0.0), dy.max(0.0));
                    let len = (ox * ox + oy * oy).sqrt();
                    (len, (radial * ox + vertical * oy) / len)
                } else if dx > dy {
                    (dx, radial)
                } else {
                    (dy, vertical)
                }
            }
            SdfPrim::Capsule { r, half_h } => {
                let w = p - Vec3A::Y * p.y.clamp(-half_h, half_h);
                let len = w.length();
                (len - r, unit_or(w, len, Vec3A::X))
            }
        }
    }
}

impl SdfNode {
    /// Signed distance (negative inside) and its gradient at world point `p`.
    pub fn eval(&self, p: Vec3A) -> (f32, Vec3A) {
        let Some(xf) = &self.xf else {
            return self.eval_local(p);
        };
        let (d, g) = self.eval_local(xf.to_local.transform_point3a(p));
        (d * xf.scale, xf.rot * g)
    }

    fn eval_local(&self, p: Vec3A) -> (f32, Vec3A) {
        match &self.kind {
            SdfKind::Prim(prim) => prim.eval(p),
            SdfKind::Union(c) => fold(c, p, |a, b| if b.0 < a.0 { b } else { a }),
            SdfKind::Intersection(c) => fold(c, p, |a, b| if b.0 > a.0 { b } else { a }),
            SdfKind::Difference(c) => {
                let first = c[0].eval(p);
                c[1..].iter().fold(first, |a, n| {
                    let (d, g) = n.eval(p);
                    if -d > a.0 {
                        (-d, -g)
                    } else {
                        a
                    }
                })
            }
            SdfKind::SmoothUnion(k, c) => fold(c, p, |(a, ga), (b, gb)| {
                // h = clamp(½ + ½(b − a)/k); d = mix(b, a, h) − k·h·(1 − h); ∇d = h∇a + (1−h)∇b.
                let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
                (b + (a - b) * h - k * h * (1.0 - h), ga * h + gb * (1.0 - h))
            }),
        }
    }
}

impl SdfNode {
    /// True when the node's field is proved convex over the ball (`centre`, `radius`) (world
    /// units): the signed distance of a convex set is convex (sphere, box, rounded box, capped
    /// cylinder, capsule; not the torus), a rigid motion with uniform scale keeps it so, and so
    /// does an intersection (a max of convex functions). Elsewhere in the tree the ball must lie
    /// where one child decides the value: each node is 1-Lipschitz, so over the ball a child
    /// ranges within its value at the centre ± the radius, and a union (or smooth union, with a
    /// margin of the blend radius and the n·k/4 the folded blends may subtract) whose other
    /// children stay above one child's range equals that child there; a difference is convex
    /// where no subtracted child can reach the max. The marcher then bounds F along a ray from
    /// below by its tangent, F(t + s) ≥ F(t) + F′(t)·s.
    pub fn convex_over(&self, centre: Vec3A, radius: f32) -> bool {
        match &self.xf {
            None => self.convex_local(centre, radius),
            Some(xf) => self.convex_local(xf.to_local.transform_point3a(centre), radius / xf.scale),
        }
    }

    fn convex_local(&self, c: Vec3A, r: f32) -> bool {
        // Each child's range over the ball, padded for the rounding of its evaluation.
        let r = r * (1.0 + 1e-5) + 1e-6;
        let d = |n: &SdfNode| n.eval(c).0;
        match &self.kind {
            SdfKind::Prim(p) => !matches!(p, SdfPrim::Torus { .. }),
            SdfKind::Union(ch) => sole_minimum(ch, c, r, 0.0),
            SdfKind::SmoothUnion(k, ch) => sole_minimum(ch, c, r, k * (1.0 + 0.25 * ch.len() as f32)),
            SdfKind::Intersection(ch) => {
                let lo_max = ch.iter().map(|n| d(n) - r).fold(f32::NEG_INFINITY, f32::max);
                ch.iter().filter(|n| d(n) + r >= lo_max).all(|n| n.convex_over(c, r))
            }
            SdfKind::Difference(ch) => {
                // max(a, −b, …) is a alone where every −b stays below a's range.
                let lo_a = d(&ch[0]) - r;
                ch[1..].iter().all(|n| -d(n) + r < lo_a) && ch[0].convex_over(c, r)
            }
        }
    }
}

/// A union over a ball is convex when one child stays at least `margin` below every other one
/// over the whole ball (so it alone is the value there) and is convex there itself.
fn sole_minimum(ch: &[SdfNode], c: Vec3A, r: f32, margin: f32) -> bool {
    let d: Vec<f32> = ch.iter().map(|n| n.eval(c).0).collect();
    let Some((w, &dw)) = d.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) else {
        return false;
    };
    d.iter().enumerate().all(|(i, &di)| i == w || di - r >= dw + r + margin) && ch[w].convex_over(c, r)
}

fn fold(c: &[SdfNode], p: Vec3A, op: impl Fn((f32, Vec3A), (f32, Vec3A)) -> (f32, Vec3A)) -> (f32, Vec3A) {
    let first = c[0].eval(p);
    c[1..].iter().fold(first, |a, n| op(a, n.eval(p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prim(p: SdfPrim) -> SdfNode {
        SdfNode {
            xf: None,
            kind: SdfKind::Prim(p),
        }
    }

    /// The gradient of each node matches central differences of its value, and each node is
    /// 1-Lipschitz on random pairs of points.
    #[test]
    fn gradients_are_exact_and_nodes_1_lipschitz() {
        let shapes = [
            prim(SdfPrim::Sphere { r: 0.6 }),
            prim(SdfPrim::Box {
                half: Vec3A::new(0.3, 0.5, 0.2),
                r: 0.0,
            }),
            prim(SdfPrim::Box {
                half: Vec3A::new(0.3, 0.5, 0.2),
                r: 0.1,
            }),
            prim(SdfPrim::Torus { major: 0.6, minor: 0.2 }),
            prim(SdfPrim::Cylinder { r: 0.4, half_h: 0.5 }),
            prim(SdfPrim::Capsule { r: 0.3, half_h: 0.4 }),
            SdfNode {
                xf: Some(SdfTransform {
                    to_local: Affine3A::from_scale_rotation_translation(
                        glam::Vec3::splat(2.0),
                        glam::Quat::from_rotation_z(0.7),
                        glam::Vec3::new(0.3, 0.0, 0.1),
                    )
                    .inverse(),
                    rot: Mat3A::from_rotation_z(0.7),
                    scale: 2.0,
                }),
                kind: SdfKind::SmoothUnion(
                    0.1,
                    vec![
                        prim(SdfPrim::Sphere { r: 0.3 }),
                        prim(SdfPrim::Torus { major: 0.3, minor: 0.1 }),
                    ],
                ),
            },
            SdfNode {
                xf: None,
                kind: SdfKind::Difference(vec![
                    prim(SdfPrim::Box {
                        half: Vec3A::splat(0.5),
                        r: 0.0,
                    }),
                    prim(SdfPrim::Sphere { r: 0.6 }),
                ]),
            },
        ];
        let mut rng = crate::sampling::Rng::new(3, 1);
        let mut pt = || Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.4 - Vec3A::splat(1.2);
        for s in &shapes {
            for _ in 0..500 {
                let (p, q) = (pt(), pt());
                let ((dp, g), (dq, _)) = (s.eval(p), s.eval(q));
                assert!(
                    (dp - dq).abs() <= (p - q).length() * 1.0001 + 1e-6,
                    "{s:?} is not 1-Lipschitz"
                );
                let h = 1e-3;
                let fd = Vec3A::new(
                    s.eval(p + Vec3A::X * h).0 - s.eval(p - Vec3A::X * h).0,
                    s.eval(p + Vec3A::Y * h).0 - s.eval(p - Vec3A::Y * h).0,
                    s.eval(p + Vec3A::Z * h).0 - s.eval(p - Vec3A::Z * h).0,
                ) / (2.0 * h);
                // Creases (where the gradient jumps) lie within h of few samples: allow those.
                if (fd - g).length() > 2e-2 {
                    let near_crease = (fd.length() - 1.0).abs() > 1e-2;
                    assert!(near_crease, "{s:?} at {p}: {g} vs {fd}");
                }
            }
        }
    }

    fn at(x: f32, y: f32, z: f32, node: SdfNode) -> SdfNode {
        SdfNode {
            xf: Some(SdfTransform {
                to_local: Affine3A::from_translation(glam::Vec3::new(-x, -y, -z)),
                rot: Mat3A::IDENTITY,
                scale: 1.0,
            }),
            kind: SdfKind::Union(vec![node]),
        }
    }

    /// Where `convex_over` says so, F is convex on the ball: the midpoint of every sampled chord
    /// lies below the chord (F(½(a + b)) ≤ ½(F(a) + F(b))); and the cases it must tell apart.
    #[test]
    fn convexity_is_proved_only_where_it_holds() {
        let sphere = |r| prim(SdfPrim::Sphere { r });
        let cube = prim(SdfPrim::Box {
            half: Vec3A::splat(0.5),
            r: 0.05,
        });
        let union = SdfNode {
            xf: None,
            kind: SdfKind::Union(vec![at(-0.6, 0.0, 0.0, sphere(0.4)), at(0.6, 0.0, 0.0, sphere(0.4))]),
        };
        let blend = SdfNode {
            xf: None,
            kind: SdfKind::SmoothUnion(
                0.2,
                vec![at(-0.6, 0.0, 0.0, sphere(0.4)), at(0.6, 0.0, 0.0, sphere(0.4))],
            ),
        };
        let carved = SdfNode {
            xf: None,
            kind: SdfKind::Difference(vec![cube.clone(), at(0.5, 0.5, 0.5, sphere(0.3))]),
        };
        let torus = prim(SdfPrim::Torus { major: 0.6, minor: 0.2 });
        assert!(sphere(0.5).convex_over(Vec3A::ZERO, 10.0));
        assert!(!torus.convex_over(Vec3A::new(0.6, 0.0, 0.0), 0.01));
        assert!(union.convex_over(Vec3A::new(-0.9, 0.0, 0.0), 0.1));
        assert!(!union.convex_over(Vec3A::ZERO, 0.1), "both spheres may be nearest");
        assert!(blend.convex_over(Vec3A::new(-1.0, 0.0, 0.0), 0.05));
        assert!(
            !blend.convex_over(Vec3A::new(0.0, 0.3, 0.0), 0.05),
            "the blend is not convex"
        );
        assert!(carved.convex_over(Vec3A::new(-0.5, -0.5, 0.0), 0.1));
        assert!(
            !carved.convex_over(Vec3A::new(0.3, 0.3, 0.5), 0.1),
            "near the carved hole"
        );
        let mut rng = crate::sampling::Rng::new(4, 4);
        let mut proved = 0;
        for node in [&union, &blend, &carved, &cube] {
            for _ in 0..400 {
                let c = Vec3A::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.4 - Vec3A::splat(1.2);
                let r = 0.02 + 0.2 * rng.uniform();
                if !node.convex_over(c, r) {
                    continue;
                }
                proved += 1;
                for _ in 0..20 {
                    let mut pt = || {
                        let u = crate::sampling::square_to_uniform_sphere(rng.uniform2());
                        c + u * r * rng.uniform()
                    };
                    let (a, b) = (pt(), pt());
                    let mid = node.eval(0.5 * (a + b)).0;
                    let chord = 0.5 * (node.eval(a).0 + node.eval(b).0);
                    assert!(
                        mid <= chord + 1e-5,
                        "{node:?} over ({c}, {r}): not convex between {a} and {b}"
                    );
                }
            }
        }
        assert!(proved > 300, "only {proved} balls proved convex");
    }

    #[test]
    fn primitive_distances_are_the_textbook_ones() {
        let b = SdfPrim::Box {
            half: Vec3A::splat(0.5),
            r: 0.0,
        };
        assert!((b.eval(Vec3A::new(1.5, 0.0, 0.0)).0 - 1.0).abs() < 1e-6);
        assert!((b.eval(Vec3A::new(1.5, 1.5, 0.0)).0 - 2f32.sqrt()).abs() < 1e-6);
        assert!((b.eval(Vec3A::ZERO).0 + 0.5).abs() < 1e-6);
        let t = SdfPrim::Torus {
            major: 1.0,
            minor: 0.25,
        };
        assert!((t.eval(Vec3A::new(1.0, 0.0, 0.0)).0 + 0.25).abs() < 1e-6);
        assert!((t.eval(Vec3A::ZERO).0 - 0.75).abs() < 1e-6);
        let c = SdfPrim::Cylinder { r: 0.5, half_h: 1.0 };
        assert!((c.eval(Vec3A::new(0.0, 2.0, 0.0)).0 - 1.0).abs() < 1e-6);
        assert!((c.eval(Vec3A::new(1.0, 0.0, 0.0)).0 - 0.5).abs() < 1e-6);
    }
}
