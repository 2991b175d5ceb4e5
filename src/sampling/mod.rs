//! Random numbers and the warps that turn uniform samples into distributions over pixels,
//! disks, cones and triangles, each with its pdf.

mod distribution;
mod pixel;
mod rng;
mod sampler;
mod sobol;
mod spherical_rectangle;
mod warp;

pub use distribution::{Distribution1D, Distribution2D};
pub use pixel::{sample_filter_offset, stratum_jitter};
pub use rng::{hash_u64, Rng};
pub use sampler::{permute, Sampler, SamplerKind};
pub use spherical_rectangle::SphericalRectangle;
pub use warp::{
    square_to_cone, square_to_cone_pdf, square_to_cosine_hemisphere, square_to_disk_concentric, square_to_tent,
    square_to_triangle, square_to_uniform_sphere,
};
