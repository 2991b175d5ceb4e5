//! The camera as a sensor of importance, for light tracing and bidirectional methods
//! (Veach 1997 §4.5; pbrt-v3 §16.1.1, `PerspectiveCamera::We`, `Pdf_We` and `Sample_Wi`).
//!
//! Importance is normalised so that it integrates to one over the film and the lens:
//! `We = 1 / (A · A_lens · cos⁴θ)`, where `A = 4·tan(fov_x/2)·tan(fov_y/2)` is the film's
//! area on the plane at distance 1, `A_lens = π r²` the lens's (1 for a pinhole) and θ the
//! angle between the ray and the view axis. The camera generates rays with the matching
//! densities: the lens point by area (`1/A_lens`) and the direction by solid angle
//! (`1/(A cos³θ)`, a uniform film position seen from the lens).

use super::{Camera, Perspective};
use crate::math::{Ray, Vec2, Vec3A, PI};
use crate::sampling::square_to_disk_concentric;

/// The camera seen from a point: the result of [`Camera::sample_wi`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSample {
    /// Unit direction from the reference point towards the lens point.
    pub wi: Vec3A,
    /// The point on the lens (the camera's origin for a pinhole).
    pub p_lens: Vec3A,
    /// Distance from the reference point to `p_lens`.
    pub dist: f32,
    /// Importance `We` carried back along `-wi`.
    pub we: f32,
    /// Solid-angle density of `wi` at the reference point.
    pub pdf: f32,
    /// The film position in \[0,1\]² (x right, y down) the ray lands on.
    pub film: Vec2,
}

impl Camera {
    fn pinhole(&self) -> &Perspective {
        match self {
            Camera::Perspective(c) => c,
            Camera::ThinLens(c) => &c.pinhole,
        }
    }

    /// Lens radius and focus distance (0 and 1 for a pinhole).
    fn lens(&self) -> (f32, f32) {
        match self {
            Camera::Perspective(_) => (0.0, 1.0),
            Camera::ThinLens(c) => (c.aperture_radius, c.focus_distance),
        }
    }

    /// Area of the lens, 1 for a pinhole (whose position is a delta).
    fn lens_area(&self) -> f32 {
        let r = self.lens().0;
        if r > 0.0 {
            PI * r * r
        } else {
            1.0
        }
    }

    /// Area of the film on the plane at distance 1.
    fn film_area(&self) -> f32 {
        let t = self.pinhole().tan_half;
        4.0 * t.x * t.y
    }

    /// The unit view axis in world space.
    pub fn forward(&self) -> Vec3A {
        self.pinhole().to_world.vector(Vec3A::Z).normalize()
    }

    /// For a ray leaving the lens at `ray.o` along `ray.d` (world space), the cosine with the
    /// view axis and the film position it came through; `None` when it points backwards or
    /// misses the film.
    fn film_position(&self, ray: &Ray) -> Option<(f32, Vec2)> {
        let c = self.pinhole();
        let d = c.to_world.inv.transform_vector3a(ray.d);
        let o = c.to_world.inv.transform_point3a(ray.o);
        let len = d.length();
        if (len.is_nan() || len <= 0.0) || d.z <= 0.0 {
            return None;
        }
        let cos = d.z / len;
        let focus = self.lens().1;
        // Where the ray crosses the plane in focus, then back to the plane at distance 1.
        let pf = o + d * (focus / d.z);
        let (x, y) = (pf.x / focus, pf.y / focus);
        // camera_direction: x = -(2 fx − 1)·tan_x, y = (1 − 2 fy)·tan_y.
        let film = Vec2::new(0.5 * (1.0 - x / c.tan_half.x), 0.5 * (1.0 - y / c.tan_half.y));
        ((0.0..1.0).contains(&film.x) && (0.0..1.0).contains(&film.y)).then_some((cos, film))
    }

    /// Importance `We` emitted along `ray` (leaving a lens point) and the film position it
    /// reaches; `None` outside the field of view.
    pub fn we(&self, ray: &Ray) -> Option<(f32, Vec2)> {
        let (cos, film) = self.film_position(ray)?;
        let c2 = cos * cos;
        Some((1.0 / (self.film_area() * self.lens_area() * c2 * c2), film))
    }

    /// The densities with which [`Camera::generate_ray`] (film position uniform, lens point
    /// uniform) produces `ray`: per unit lens area (1 for a pinhole) and per unit solid angle
    /// `1/(A cos³θ)`; zeros outside the field of view.
    pub fn pdf_we(&self, ray: &Ray) -> (f32, f32) {
        match self.film_position(ray) {
            Some((cos, _)) => (1.0 / self.lens_area(), 1.0 / (self.film_area() * cos * cos * cos)),
            None => (0.0, 0.0),
        }
    }

    /// A point on the lens seen from `p` (`u` places it on a thin lens's aperture), with the
    /// importance it sends towards `p` and the solid-angle density of the direction,
    /// `dist² / (|cos θ_lens| · A_lens)`; `None` when `p` is outside the field of view.
    pub fn sample_wi(&self, p: Vec3A, u: Vec2) -> Option<CameraSample> {
        let c = self.pinhole();
        let (r, _) = self.lens();
        let l = square_to_disk_concentric(u) * r;
        let p_lens = c.to_world.point(Vec3A::new(l.x, l.y, 0.0));
        let d = p_lens - p;
        let dist = d.length();
        if (dist.is_nan() || dist <= 0.0) || !dist.is_finite() {
            return None;
        }
        let wi = d / dist;
        let (we, film) = self.we(&Ray::new(p_lens, -wi))?;
        let cos = self.forward().dot(wi).abs();
        if cos == 0.0 {
            return None;
        }
        Some(CameraSample {
            wi,
            p_lens,
            dist,
            we,
            pdf: dist * dist / (cos * self.lens_area()),
            film,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{tan_half_extents, FovAxis, ThinLens};
    use crate::math::Transform;
    use crate::sampling::Rng;

    fn pinhole() -> Perspective {
        Perspective {
            to_world: Transform::look_at(Vec3A::new(0.3, 1.0, 4.0), Vec3A::new(0.0, 0.5, 0.0), Vec3A::Y).unwrap(),
            tan_half: tan_half_extents(40.0, FovAxis::X, 160, 90),
        }
    }

    fn cameras() -> [Camera; 2] {
        [
            Camera::Perspective(pinhole()),
            Camera::ThinLens(ThinLens {
                pinhole: pinhole(),
                aperture_radius: 0.15,
                focus_distance: 3.0,
            }),
        ]
    }

    #[test]
    fn generated_rays_map_back_to_their_film_position() {
        let mut rng = Rng::new(1, 2);
        for cam in cameras() {
            for _ in 0..1000 {
                let film = rng.uniform2();
                let ray = cam.generate_ray(film, rng.uniform2());
                let (_, back) = cam.we(&ray).expect("inside the film");
                assert!((back - film).length() < 1e-4, "{film} → {back}");
            }
        }
    }

    /// ∫ We cos θ dω dA over the lens and the directions is 1 (importance normalised to the
    /// film): estimated by sampling the directions uniformly on the sphere.
    #[test]
    fn importance_integrates_to_one() {
        let mut rng = Rng::new(5, 6);
        for cam in cameras() {
            let fwd = cam.forward();
            let n = 400_000;
            let mut sum = 0.0f64;
            for _ in 0..n {
                let d = crate::sampling::square_to_uniform_sphere(rng.uniform2());
                let (r, _) = cam.lens();
                let l = square_to_disk_concentric(rng.uniform2()) * r;
                let o = cam.pinhole().to_world.point(Vec3A::new(l.x, l.y, 0.0));
                if let Some((we, _)) = cam.we(&Ray::new(o, d)) {
                    // Lens area sampled uniformly: the lens integral is A_lens × mean.
                    sum += (we * d.dot(fwd) * 4.0 * PI * cam.lens_area()) as f64;
                }
            }
            let mean = sum / n as f64;
            assert!((mean - 1.0).abs() < 0.02, "{mean}");
        }
    }

    /// The direction density of pdf_we integrates to one over the field of view, and
    /// `sample_wi`'s density agrees with the lens area density converted to solid angle.
    #[test]
    fn densities_are_normalised_and_consistent() {
        let mut rng = Rng::new(8, 9);
        for cam in cameras() {
            let n = 400_000;
            let mut sum = 0.0f64;
            let o = cam.pinhole().to_world.point(Vec3A::ZERO);
            for _ in 0..n {
                let d = crate::sampling::square_to_uniform_sphere(rng.uniform2());
                sum += (cam.pdf_we(&Ray::new(o, d)).1 * 4.0 * PI) as f64;
            }
            assert!((sum / n as f64 - 1.0).abs() < 0.02, "{}", sum / n as f64);
            let p = Vec3A::new(0.1, 0.4, 0.2);
            let s = cam.sample_wi(p, Vec2::new(0.3, 0.6)).expect("visible");
            let ray = Ray::new(s.p_lens, -s.wi);
            let (pdf_pos, _) = cam.pdf_we(&ray);
            let cos = cam.forward().dot(s.wi).abs();
            assert!((s.pdf - pdf_pos * s.dist * s.dist / cos).abs() < 1e-3 * s.pdf);
            assert!((s.we - cam.we(&ray).unwrap().0).abs() < 1e-5 * s.we);
        }
    }
}
