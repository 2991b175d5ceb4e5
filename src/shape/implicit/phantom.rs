//! The modified 3-D Shepp–Logan head phantom, a standard test volume for the voxel-volume shape.
//!
//! Ellipsoid table as in Schabel's `phantom3d` ("Modified Shepp-Logan", Toft's contrast; checked against the
//! published MATLAB source and the TIGRE copy): columns A (additive density), semi-axes a, b, c, centre x0, y0, z0
//! and Euler angles φ, θ, ψ in degrees.
//!
//! Rotation convention (z-x-z Euler angles, as in `phantom3d`): a point p is inside ellipsoid e when
//! `q = R (p − centre)` satisfies `(q_x/a)² + (q_y/b)² + (q_z/c)² ≤ 1`, with the passive rotation
//! `R = Rz(ψ) · Rx(θ) · Rz(φ)`, i.e.
//! ```text
//! R = [  cψ cφ − cθ sφ sψ    cψ sφ + cθ cφ sψ   sψ sθ ]
//!     [ −sψ cφ − cθ sφ cψ   −sψ sφ + cθ cφ cψ   cψ sθ ]
//!     [       sθ sφ               −sθ cφ          cθ  ]
//! ```
//! (`phantom3d` rotates p itself and then subtracts the centre; we rotate about each ellipsoid's own centre, as
//! most later implementations do. Only the two ventricles are rotated; θ = 0, so each is turned about z by
//! φ + ψ (−8° for the right one, 28° for the left one, as the table gives), and the two conventions move their
//! centres by up to ~0.1 of the unit head.)

/// One row of the ellipsoid table: `[A, a, b, c, x0, y0, z0, φ°, θ°, ψ°]`.
type Ellipsoid = [f64; 10];

/// The modified Shepp–Logan ellipsoids (Toft's contrast).
const MODIFIED_SHEPP_LOGAN: [Ellipsoid; 10] = [
    [1.0, 0.6900, 0.920, 0.810, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-0.8, 0.6624, 0.874, 0.780, 0.0, -0.0184, 0.0, 0.0, 0.0, 0.0],
    [-0.2, 0.1100, 0.310, 0.220, 0.22, 0.0, 0.0, -18.0, 0.0, 10.0],
    [-0.2, 0.1600, 0.410, 0.280, -0.22, 0.0, 0.0, 18.0, 0.0, 10.0],
    [0.1, 0.2100, 0.250, 0.410, 0.0, 0.35, -0.15, 0.0, 0.0, 0.0],
    [0.1, 0.0460, 0.046, 0.050, 0.0, 0.1, 0.25, 0.0, 0.0, 0.0],
    [0.1, 0.0460, 0.046, 0.050, 0.0, -0.1, 0.25, 0.0, 0.0, 0.0],
    [0.1, 0.0460, 0.023, 0.050, -0.08, -0.605, 0.0, 0.0, 0.0, 0.0],
    [0.1, 0.0230, 0.023, 0.020, 0.0, -0.606, 0.0, 0.0, 0.0, 0.0],
    [0.1, 0.0230, 0.046, 0.020, 0.06, -0.605, 0.0, 0.0, 0.0, 0.0],
];

/// An ellipsoid prepared for point tests: density, inverse semi-axes, centre, rotation rows and the half
/// extents of its world-axis-aligned bounding box.
struct Prepared {
    density: f64,
    inv_axes: [f64; 3],
    centre: [f64; 3],
    rot: [[f64; 3]; 3],
    half: [f64; 3],
}

impl Prepared {
    /// Whether the bounding box, grown by a small margin, contains coordinate `v` on `axis`.
    fn spans(&self, axis: usize, v: f64) -> bool {
        (v - self.centre[axis]).abs() <= self.half[axis] + 1e-9
    }
}

fn prepare(e: &Ellipsoid) -> Prepared {
    let [phi, theta, psi] = [e[7], e[8], e[9]].map(f64::to_radians);
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let rot = [
        [cp * cf - ct * sf * sp, cp * sf + ct * cf * sp, sp * st],
        [-sp * cf - ct * sf * cp, -sp * sf + ct * cf * cp, cp * st],
        [st * sf, -st * cf, ct],
    ];
    // p − centre = Rᵀ diag(a, b, c) u with |u| ≤ 1, so the half extent along world axis i is ‖row i of Rᵀ diag‖.
    let axes = [e[1], e[2], e[3]];
    let half = [0, 1, 2].map(|i| (0..3).map(|j| (rot[j][i] * axes[j]).powi(2)).sum::<f64>().sqrt());
    Prepared {
        density: e[0],
        inv_axes: axes.map(|a| 1.0 / a),
        centre: [e[4], e[5], e[6]],
        rot,
        half,
    }
}

/// Unclamped sum of the densities of the ellipsoids containing p (boundary included).
fn density_sum<'a>(ellipsoids: impl IntoIterator<Item = &'a Prepared>, p: [f64; 3]) -> f64 {
    let mut sum = 0.0;
    for e in ellipsoids {
        let d = [p[0] - e.centre[0], p[1] - e.centre[1], p[2] - e.centre[2]];
        let mut r2 = 0.0;
        for (row, inv) in e.rot.iter().zip(e.inv_axes) {
            let q = (row[0] * d[0] + row[1] * d[1] + row[2] * d[2]) * inv;
            r2 += q * q;
        }
        if r2 <= 1.0 {
            sum += e.density;
        }
    }
    sum
}

/// Phantom density at a point of [-1, 1]³: the ellipsoid densities summed and clamped to [0, 1].
fn density<'a>(ellipsoids: impl IntoIterator<Item = &'a Prepared>, p: [f64; 3]) -> f32 {
    density_sum(ellipsoids, p).clamp(0.0, 1.0) as f32
}

/// The modified 3-D Shepp–Logan head phantom (Toft's contrast): densities of ten ellipsoids
/// summed, sampled on an n×n×n grid over [-1,1]³. Returns the samples (x fastest) in [0, 1] range
/// (skull 1.0, brain ~0.2, ventricles ~0, small tumours ~0.3).
///
/// Sample (i, j, k) lies at `(-1 + 2i/(n-1), -1 + 2j/(n-1), -1 + 2k/(n-1))` (so the grid matches a
/// `Volume` with min = −1, max = 1); the sum is clamped to [0, 1]. `n < 2` gives `n³` samples at the centre.
pub fn shepp_logan(n: usize) -> Vec<f32> {
    let ellipsoids: Vec<Prepared> = MODIFIED_SHEPP_LOGAN.iter().map(prepare).collect();
    let coord = |i: usize| {
        if n < 2 {
            0.0
        } else {
            -1.0 + 2.0 * i as f64 / (n - 1) as f64
        }
    };
    let mut out = Vec::with_capacity(n * n * n);
    // Per row, only the ellipsoids whose bounding box meets the row (and then the sample) are tested.
    let mut row: Vec<&Prepared> = Vec::with_capacity(ellipsoids.len());
    for k in 0..n {
        let z = coord(k);
        for j in 0..n {
            let y = coord(j);
            row.clear();
            row.extend(ellipsoids.iter().filter(|e| e.spans(1, y) && e.spans(2, z)));
            for i in 0..n {
                let x = coord(i);
                out.push(density(row.iter().copied().filter(|e| e.spans(0, x)), [x, y, z]));
            }
        }
    }
    out
}

/// The phantom as a scanner would record it: each sample is the mean density over its voxel
/// (the cube of one grid spacing around the node), estimated from `sub`³ evenly spaced points, so
/// boundaries get partial-volume values and iso-surfaces come out smooth instead of stair-stepped.
/// `sub = 1` is [`shepp_logan`].
pub fn shepp_logan_averaged(n: usize, sub: usize) -> Vec<f32> {
    let sub = sub.max(1);
    if n < 2 || sub == 1 {
        return shepp_logan(n);
    }
    let ellipsoids: Vec<Prepared> = MODIFIED_SHEPP_LOGAN.iter().map(prepare).collect();
    let h = 2.0 / (n - 1) as f64;
    let offsets: Vec<f64> = (0..sub).map(|s| ((s as f64 + 0.5) / sub as f64 - 0.5) * h).collect();
    let inv = 1.0 / (sub * sub * sub) as f64;
    let mut out = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let c = [-1.0 + i as f64 * h, -1.0 + j as f64 * h, -1.0 + k as f64 * h];
                let mut sum = 0.0;
                for dz in &offsets {
                    for dy in &offsets {
                        for dx in &offsets {
                            sum += density(&ellipsoids, [c[0] + dx, c[1] + dy, c[2] + dz]) as f64;
                        }
                    }
                }
                out.push((sum * inv) as f32);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averaging_keeps_the_interiors_and_softens_the_edges() {
        let (a, b) = (shepp_logan(16), shepp_logan_averaged(16, 3));
        assert_eq!(a.len(), b.len());
        // The centre (brain, far from any edge) keeps its density.
        let c = 8 + 16 * (8 + 16 * 8);
        assert!((a[c] - b[c]).abs() < 1e-6);
        // Some samples near boundaries take values strictly between the tissue densities.
        assert!(b.iter().any(|&v| v > 0.3 && v < 0.9));
        assert!(b.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    fn at(p: [f64; 3]) -> f32 {
        let e: Vec<Prepared> = MODIFIED_SHEPP_LOGAN.iter().map(prepare).collect();
        density(&e, p)
    }

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-6
    }

    #[test]
    fn densities_from_the_table() {
        // brain at the centre: 1 − 0.8
        assert!(close(at([0.0, 0.0, 0.0]), 0.2));
        // skull: inside ellipsoid 1, outside ellipsoid 2 (y = 0.9 > 0.874 − 0.0184)
        assert!(close(at([0.0, 0.9, 0.0]), 1.0));
        assert!(close(at([0.0, -0.91, 0.0]), 1.0));
        assert!(close(at([0.0, 0.0, 0.8]), 1.0));
        // ventricles: 1 − 0.8 − 0.2
        assert!(close(at([0.22, 0.0, 0.0]), 0.0));
        assert!(close(at([-0.22, 0.0, 0.0]), 0.0));
        assert!(close(at([-0.22, 0.2, 0.0]), 0.0)); // the left one, turned by 28°
                                                    // tumours: 0.2 + 0.1
        assert!(close(at([0.0, 0.35, -0.15]), 0.3));
        assert!(close(at([0.0, 0.1, 0.25]), 0.3));
        assert!(close(at([0.0, -0.1, 0.25]), 0.3));
        assert!(close(at([-0.08, -0.605, 0.0]), 0.3));
        assert!(close(at([0.06, -0.605, 0.0]), 0.3));
        assert!(close(at([0.0, -0.606, 0.0]), 0.3));
        // outside the head
        assert_eq!(at([0.0, 0.0, 0.95]), 0.0);
        assert_eq!(at([0.75, 0.0, 0.0]), 0.0);
        assert_eq!(at([1.0, 1.0, 1.0]), 0.0);
        // the unclamped sum of the ventricle is ~0 up to rounding
        let e: Vec<Prepared> = MODIFIED_SHEPP_LOGAN.iter().map(prepare).collect();
        assert!(density_sum(&e, [0.22, 0.0, 0.0]).abs() < 1e-12);
    }

    #[test]
    fn ventricle_rotation_follows_the_convention() {
        // The right ventricle (φ = −18°, θ = 0, ψ = 10°) is R = Rz(α) with α = −8°: R maps the world direction
        // (−sin α, cos α, 0) onto its local y axis (the long one, b = 0.31).
        let t = (-8.0f64).to_radians();
        let e = prepare(&MODIFIED_SHEPP_LOGAN[2]);
        let dir = [-t.sin(), t.cos(), 0.0];
        let q: Vec<f64> = e
            .rot
            .iter()
            .map(|r| r[0] * dir[0] + r[1] * dir[1] + r[2] * dir[2])
            .collect();
        assert!(
            q[0].abs() < 1e-12 && (q[1] - 1.0).abs() < 1e-12 && q[2].abs() < 1e-12,
            "{q:?}"
        );
        // 0.3 along that axis from the centre is still inside (0.3 < 0.31); 0.3 across it (a = 0.11) is not
        assert!(close(at([0.22 + 0.3 * dir[0], 0.3 * dir[1], 0.0]), 0.0));
        assert!(close(at([0.22 + 0.3 * dir[1], -0.3 * dir[0], 0.0]), 0.2));
    }

    #[test]
    fn culling_matches_brute_force() {
        let n = 41;
        let v = shepp_logan(n);
        let e: Vec<Prepared> = MODIFIED_SHEPP_LOGAN.iter().map(prepare).collect();
        let c = |i: usize| -1.0 + 2.0 * i as f64 / (n - 1) as f64;
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    assert_eq!(
                        v[i + n * (j + n * k)],
                        density(&e, [c(i), c(j), c(k)]),
                        "at {i},{j},{k}"
                    );
                }
            }
        }
        // the bounding boxes hold their ellipsoids: points on the surface along random directions
        let mut s = 0x2545_f491_4f6c_dd1du64;
        for e in &e {
            for _ in 0..200 {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let u = [0, 1, 2].map(|b| ((s >> (b * 21)) & 0x1f_ffff) as f64 / 1_048_576.0 - 1.0);
                let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt().max(1e-9);
                // p = centre + Rᵀ diag(axes) u/|u|
                let w = [0, 1, 2].map(|j| u[j] / len / e.inv_axes[j]);
                let p = [0, 1, 2].map(|i| e.centre[i] + (0..3).map(|j| e.rot[j][i] * w[j]).sum::<f64>());
                assert!((0..3).all(|a| e.spans(a, p[a])), "{p:?}");
            }
        }
    }

    #[test]
    fn sampled_grid() {
        // n = 21: nodes every 0.1, so the centre, the skull at y = ±0.9 and the outside corner are nodes
        let n = 21;
        let v = shepp_logan(n);
        assert_eq!(v.len(), n * n * n);
        assert!(v.iter().all(|&d| (0.0..=1.0).contains(&d)));
        let idx = |i: usize, j: usize, k: usize| i + n * (j + n * k);
        assert!(close(v[idx(10, 10, 10)], 0.2)); // (0, 0, 0)
        assert!(close(v[idx(10, 19, 10)], 1.0)); // (0, 0.9, 0)
        assert!(close(v[idx(10, 1, 10)], 1.0)); // (0, -0.9, 0)
        assert_eq!(v[idx(0, 0, 0)], 0.0);
        assert_eq!(v[idx(20, 10, 10)], 0.0); // (1, 0, 0)
                                             // x fastest: (0.1, 0, 0) is brain and (0, 0.1, 0.25) a tumour, away from the ventricles
        assert!(close(v[idx(11, 10, 10)], 0.2));
        // roughly a third of the cube is head
        let head = v.iter().filter(|&&d| d > 0.0).count() as f64 / v.len() as f64;
        assert!((0.2..0.4).contains(&head), "{head}");
    }
}
