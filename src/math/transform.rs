//! Affine transforms with their inverse, for points, vectors and normals.

use super::{Affine3A, Mat3A, Vec3A};

/// An affine map and its inverse. Normals transform by the inverse transpose of the linear
/// part so that they stay perpendicular to transformed surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Object → world.
    pub m: Affine3A,
    /// World → object.
    pub inv: Affine3A,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform {
        m: Affine3A::IDENTITY,
        inv: Affine3A::IDENTITY,
    };

    /// Wraps `m`; `None` when it is not invertible (or not finite).
    pub fn new(m: Affine3A) -> Option<Self> {
        let det = m.matrix3.determinant();
        if !det.is_finite() || det.abs() < 1e-12 || !m.translation.is_finite() {
            return None;
        }
        let inv = m.inverse();
        inv.is_finite().then_some(Self { m, inv })
    }

    /// `self` followed by `next` (x ↦ next(self(x))).
    pub fn then(&self, next: &Transform) -> Transform {
        Transform {
            m: next.m * self.m,
            inv: self.inv * next.inv,
        }
    }

    /// Maps a point.
    #[inline]
    pub fn point(&self, p: Vec3A) -> Vec3A {
        self.m.transform_point3a(p)
    }

    /// Maps a direction (no translation).
    #[inline]
    pub fn vector(&self, v: Vec3A) -> Vec3A {
        self.m.transform_vector3a(v)
    }

    /// Maps a normal by the inverse transpose; the result is not normalised.
    #[inline]
    pub fn normal(&self, n: Vec3A) -> Vec3A {
        self.inv.matrix3.transpose() * n
    }

    /// Mitsuba's `look_at`: camera space +z towards `target`, +y near `up`, +x = up × z (the
    /// image's left), placed at `origin`; the matrix columns are (left, up', dir, origin) with
    /// dir = normalise(target − origin), left = normalise(up × dir), up' = dir × left.
    /// `None` when origin = target or `up` is parallel to the view direction.
    pub fn look_at(origin: Vec3A, target: Vec3A, up: Vec3A) -> Option<Transform> {
        let dir = (target - origin).try_normalize()?;
        let left = up.cross(dir).try_normalize()?;
        let new_up = dir.cross(left);
        Transform::new(Affine3A::from_mat3_translation(
            Mat3A::from_cols(left, new_up, dir).into(),
            origin.into(),
        ))
    }

    /// The linear part.
    pub fn linear(&self) -> Mat3A {
        self.m.matrix3
    }

    /// `Some(s)` when the linear part is a rotation times the uniform scale `s > 0`
    /// (a similarity), within a relative tolerance of 1e-4; reflections are allowed.
    pub fn uniform_scale(&self) -> Option<f32> {
        let l = self.m.matrix3;
        let (a, b, c) = (l.x_axis, l.y_axis, l.z_axis);
        let s = a.length();
        let tol = 1e-4 * s * s;
        let ok = ((b.length_squared() - s * s).abs() < tol)
            && ((c.length_squared() - s * s).abs() < tol)
            && a.dot(b).abs() < tol
            && a.dot(c).abs() < tol
            && b.dot(c).abs() < tol;
        ok.then_some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn normals_stay_perpendicular_under_non_uniform_scale() {
        let t = Transform::new(Affine3A::from_scale(Vec3::new(2.0, 1.0, 1.0))).unwrap();
        let tangent = Vec3A::new(1.0, -1.0, 0.0);
        let n = Vec3A::new(1.0, 1.0, 0.0);
        assert!(t.vector(tangent).dot(t.normal(n)).abs() < 1e-6);
        assert!(t.uniform_scale().is_none());
        let r = Transform::new(Affine3A::from_rotation_y(0.3) * Affine3A::from_scale(Vec3::splat(3.0)));
        assert!((r.unwrap().uniform_scale().unwrap() - 3.0).abs() < 1e-5);
        assert!(Transform::new(Affine3A::from_scale(Vec3::new(0.0, 1.0, 1.0))).is_none());
    }

    #[test]
    fn then_composes_in_order() {
        let a = Transform::new(Affine3A::from_scale(Vec3::splat(2.0))).unwrap();
        let b = Transform::new(Affine3A::from_translation(Vec3::X)).unwrap();
        let ab = a.then(&b);
        assert!((ab.point(Vec3A::ONE) - Vec3A::new(3.0, 2.0, 2.0)).length() < 1e-6);
        assert!((ab.inv.transform_point3a(Vec3A::new(3.0, 2.0, 2.0)) - Vec3A::ONE).length() < 1e-6);
    }
}
