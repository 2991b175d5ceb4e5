//! Cameras: generate primary rays from film positions (backward ray tracing).
//!
//! Camera space follows Mitsuba: the camera looks along +z, +y is up and +x points to the
//! image's left, so `to_world` matrices and `look_at` transforms port from Mitsuba scenes.

mod importance;
mod perspective;
mod thin_lens;

pub use importance::CameraSample;
pub use perspective::Perspective;
pub use thin_lens::ThinLens;

use crate::math::{Ray, Vec2};

/// Which image axis the field of view is measured along.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// The smaller of the two image dimensions (Mitsuba's default).
    Smaller,
    /// The larger of the two.
    Larger,
}

/// tan(fov/2) along x and y for an image of `width` × `height`.
pub fn tan_half_extents(fov_deg: f32, axis: FovAxis, width: u32, height: u32) -> Vec2 {
    let t = (0.5 * fov_deg.to_radians()).tan();
    let aspect = width as f32 / height as f32;
    let along_x = match axis {
        FovAxis::X => true,
        FovAxis::Y => false,
        FovAxis::Smaller => width <= height,
        FovAxis::Larger => width >= height,
    };
    if along_x {
        Vec2::new(t, t / aspect)
    } else {
        Vec2::new(t * aspect, t)
    }
}

/// The closed set of cameras.
#[derive(Clone, Debug, PartialEq)]
pub enum Camera {
    /// Pinhole perspective camera.
    Perspective(Perspective),
    /// Thin-lens camera with depth of field.
    ThinLens(ThinLens),
}

impl Camera {
    /// The primary ray through `film`, a position in \[0,1\]² of the image (x right, y down),
    /// with `lens` ∈ [0,1)² choosing the point on the aperture. Directions are unit length.
    #[inline]
    pub fn generate_ray(&self, film: Vec2, lens: Vec2) -> Ray {
        match self {
            Camera::Perspective(c) => c.generate_ray(film),
            Camera::ThinLens(c) => c.generate_ray(film, lens),
        }
    }
}
