//! Affine 4 × 4 matrices in `f64` for the importers: the transform stacks of pbrt and the
//! light placements of Mitsuba are composed here exactly before they are written as lancer
//! `matrix` steps.

/// A row-major 4 × 4 matrix (points are columns: p' = M p).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct M4(pub [[f64; 4]; 4]);

impl M4 {
    /// The identity.
    pub const ID: M4 = M4([[1., 0., 0., 0.], [0., 1., 0., 0.], [0., 0., 1., 0.], [0., 0., 0., 1.]]);

    /// A translation.
    pub fn translate(t: [f64; 3]) -> M4 {
        let mut m = M4::ID;
        (0..3).for_each(|i| m.0[i][3] = t[i]);
        m
    }

    /// A scale per axis.
    pub fn scale(s: [f64; 3]) -> M4 {
        let mut m = M4::ID;
        (0..3).for_each(|i| m.0[i][i] = s[i]);
        m
    }

    /// A right-handed rotation by `deg` degrees about `axis` (Rodrigues), or `None` for a
    /// zero axis.
    pub fn rotate(axis: [f64; 3], deg: f64) -> Option<M4> {
        let a = normalize(axis)?;
        let (s, c) = deg.to_radians().sin_cos();
        let t = 1.0 - c;
        let [x, y, z] = a;
        Some(M4([
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0.],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0.],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0.],
            [0., 0., 0., 1.],
        ]))
    }

    /// The frame at `origin` whose +z looks at `target` and whose +y is near `up`, with
    /// +x = up × z (Mitsuba's `lookat`, a camera → world map), or `None` when degenerate.
    pub fn look_at(origin: [f64; 3], target: [f64; 3], up: [f64; 3]) -> Option<M4> {
        let z = normalize(sub(target, origin))?;
        let x = normalize(cross(up, z))?;
        let y = cross(z, x);
        Some(M4([
            [x[0], y[0], z[0], origin[0]],
            [x[1], y[1], z[1], origin[1]],
            [x[2], y[2], z[2], origin[2]],
            [0., 0., 0., 1.],
        ]))
    }

    /// self · o.
    pub fn mul(&self, o: &M4) -> M4 {
        let mut r = [[0.0; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..4).map(|k| self.0[i][k] * o.0[k][j]).sum();
            }
        }
        M4(r)
    }

    /// The transpose.
    pub fn transpose(&self) -> M4 {
        let mut r = [[0.0; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.0[j][i];
            }
        }
        M4(r)
    }

    /// The inverse (Gauss-Jordan with partial pivoting), or `None` when singular.
    pub fn inverse(&self) -> Option<M4> {
        let mut a = self.0;
        let mut inv = M4::ID.0;
        for col in 0..4 {
            let p = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
            if a[p][col].abs() < 1e-300 || !a[p][col].is_finite() {
                return None;
            }
            a.swap(col, p);
            inv.swap(col, p);
            let d = a[col][col];
            for k in 0..4 {
                a[col][k] /= d;
                inv[col][k] /= d;
            }
            for r in 0..4 {
                if r != col {
                    let f = a[r][col];
                    for k in 0..4 {
                        a[r][k] -= f * a[col][k];
                        inv[r][k] -= f * inv[col][k];
                    }
                }
            }
        }
        Some(M4(inv))
    }

    /// M p for a point.
    pub fn point(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.0;
        let w = m[3][0] * p[0] + m[3][1] * p[1] + m[3][2] * p[2] + m[3][3];
        let f = |i: usize| (m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3]) / w;
        [f(0), f(1), f(2)]
    }

    /// M v for a vector (no translation).
    pub fn vector(&self, v: [f64; 3]) -> [f64; 3] {
        let m = &self.0;
        let f = |i: usize| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
        [f(0), f(1), f(2)]
    }

    /// Whether the last row is (0, 0, 0, 1).
    pub fn is_affine(&self) -> bool {
        self.0[3] == [0.0, 0.0, 0.0, 1.0]
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().flatten().all(|v| v.is_finite())
    }

    /// The determinant of the upper-left 3 × 3 block (negative: the transform mirrors).
    pub fn det3(&self) -> f64 {
        let m = &self.0;
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }
}

/// a − b.
pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a × b.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// a / |a|, or `None` for a zero or non-finite vector.
pub fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    (l > 0.0 && l.is_finite()).then(|| [a[0] / l, a[1] / l, a[2] / l])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &M4, b: &M4) -> bool {
        a.0.iter()
            .flatten()
            .zip(b.0.iter().flatten())
            .all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn inverse_and_composition() {
        let m = M4::translate([1., 2., 3.])
            .mul(&M4::rotate([0., 1., 1.], 33.).unwrap())
            .mul(&M4::scale([2., -1., 0.5]));
        assert!(close(&m.mul(&m.inverse().unwrap()), &M4::ID));
        assert!(m.det3() < 0.0);
        assert!(M4::scale([1., 0., 1.]).inverse().is_none());
    }

    #[test]
    fn rotation_is_right_handed_and_look_at_frames() {
        let r = M4::rotate([0., 0., 1.], 90.).unwrap();
        let p = r.point([1., 0., 0.]);
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.).abs() < 1e-12);
        let l = M4::look_at([0., 0., 5.], [0., 0., 0.], [0., 1., 0.]).unwrap();
        assert_eq!(l.point([0., 0., 0.]), [0., 0., 5.]);
        let z = l.vector([0., 0., 1.]);
        assert!((z[2] + 1.).abs() < 1e-12);
        let x = l.vector([1., 0., 0.]);
        assert!((x[0] + 1.).abs() < 1e-12, "{x:?}");
    }
}
