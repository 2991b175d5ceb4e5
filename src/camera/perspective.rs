//! Pinhole perspective camera.

use crate::math::{Ray, Transform, Vec2, Vec3A};

/// A pinhole camera: all rays leave the camera origin.
#[derive(Clone, Debug, PartialEq)]
pub struct Perspective {
    /// Camera → world.
    pub to_world: Transform,
    /// tan(fov/2) along the image's x and y.
    pub tan_half: Vec2,
}

impl Perspective {
    /// The camera-space direction through film position `film` ∈ \[0,1\]².
    #[inline]
    pub fn camera_direction(&self, film: Vec2) -> Vec3A {
        let sx = 2.0 * film.x - 1.0;
        let sy = 1.0 - 2.0 * film.y;
        // +x in camera space is the image's left (Mitsuba convention).
        Vec3A::new(-sx * self.tan_half.x, sy * self.tan_half.y, 1.0)
    }

    /// The primary ray through `film`.
    #[inline]
    pub fn generate_ray(&self, film: Vec2) -> Ray {
        let d = self.to_world.vector(self.camera_direction(film)).normalize();
        Ray::new(self.to_world.point(Vec3A::ZERO), d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{tan_half_extents, FovAxis};
    #[test]
    fn centre_and_corners() {
        let cam = Perspective {
            to_world: Transform::look_at(Vec3A::new(0.0, 0.0, 3.9), Vec3A::ZERO, Vec3A::Y).unwrap(),
            tan_half: tan_half_extents(90.0, FovAxis::X, 200, 100),
        };
        let r = cam.generate_ray(Vec2::splat(0.5));
        assert!((r.d - Vec3A::new(0.0, 0.0, -1.0)).length() < 1e-6);
        assert!((r.o - Vec3A::new(0.0, 0.0, 3.9)).length() < 1e-6);
        // Right edge of the image: 45° to the right (+x in world); top edge: atan(0.5) up.
        let r = cam.generate_ray(Vec2::new(1.0, 0.5));
        assert!((r.d - Vec3A::new(1.0, 0.0, -1.0).normalize()).length() < 1e-6);
        let r = cam.generate_ray(Vec2::new(0.5, 0.0));
        assert!((r.d - Vec3A::new(0.0, 0.5, -1.0).normalize()).length() < 1e-6);
    }
}
