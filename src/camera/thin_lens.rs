//! Thin-lens camera: depth of field by sampling the aperture (pbrt-v4 §5.2.3).

use super::Perspective;
use crate::math::{Ray, Vec2, Vec3A};
use crate::sampling::square_to_disk_concentric;

/// A thin lens of radius `aperture_radius` focused at `focus_distance` along the view axis:
/// every ray through a film point passes through the same point of the plane of focus.
#[derive(Clone, Debug, PartialEq)]
pub struct ThinLens {
    /// The pinhole camera at the lens centre.
    pub pinhole: Perspective,
    /// Lens radius (world units).
    pub aperture_radius: f32,
    /// Distance to the plane in focus, along camera +z.
    pub focus_distance: f32,
}

impl ThinLens {
    /// The ray from a point on the lens through the in-focus point of `film`.
    #[inline]
    pub fn generate_ray(&self, film: Vec2, lens: Vec2) -> Ray {
        let dir = self.pinhole.camera_direction(film);
        let focus = dir * self.focus_distance;
        let l = square_to_disk_concentric(lens) * self.aperture_radius;
        let o = Vec3A::new(l.x, l.y, 0.0);
        let t = &self.pinhole.to_world;
        Ray::new(t.point(o), t.vector(focus - o).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Transform;

    #[test]
    fn rays_converge_on_the_focal_plane() {
        let cam = ThinLens {
            pinhole: Perspective {
                to_world: Transform::IDENTITY,
                tan_half: Vec2::splat(0.5),
            },
            aperture_radius: 0.2,
            focus_distance: 4.0,
        };
        let film = Vec2::new(0.3, 0.7);
        let a = cam.generate_ray(film, Vec2::new(0.1, 0.9));
        let b = cam.generate_ray(film, Vec2::new(0.8, 0.2));
        let pa = a.at((4.0 - a.o.z) / a.d.z);
        let pb = b.at((4.0 - b.o.z) / b.d.z);
        assert!((pa - pb).length() < 1e-5);
        assert!((a.o - b.o).length() > 0.01);
    }
}
