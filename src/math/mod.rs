//! Math foundations: glam re-exports, rays, bounding boxes, orthonormal frames, affine
//! transforms and the floating-point error bounds used for robust ray origins.

mod aabb;
mod erf;
mod frame;
mod offset;
mod ray;
mod transform;

pub use aabb::Aabb;
pub use erf::{erf_inv, erfc_positive, one_plus_erf, FRAC_1_SQRT_PI};
pub use frame::Frame;
pub use glam::{Affine3A, Mat3, Mat3A, Mat4, Vec2, Vec3, Vec3A, Vec4};
pub use offset::{gamma, next_float_down, next_float_up, offset_ray_origin};
pub use ray::Ray;
pub use transform::Transform;

/// π as `f32`.
pub const PI: f32 = std::f32::consts::PI;
/// 1/π as `f32`.
pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;
