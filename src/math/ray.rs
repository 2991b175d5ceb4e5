//! A ray x(t) = o + t·d.

use super::Vec3A;

/// A ray with origin `o` and direction `d` (not necessarily normalised; the cameras and
/// integrators in lancer always pass unit directions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin.
    pub o: Vec3A,
    /// Direction.
    pub d: Vec3A,
}

impl Ray {
    /// A ray from `o` along `d`.
    #[inline]
    pub fn new(o: Vec3A, d: Vec3A) -> Self {
        Self { o, d }
    }

    /// The point o + t·d.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3A {
        self.o + t * self.d
    }
}
