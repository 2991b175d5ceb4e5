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

/// Where a path's random numbers come from: a camera sample's [`Sampler`], or the primary
/// sample vector of a Metropolis chain. Code generic over it is monomorphised (no `dyn`).
pub trait PathSampler {
    /// The next number in [0, 1).
    fn uniform(&mut self) -> f32;
    /// The next pair of numbers in [0, 1)².
    fn uniform2(&mut self) -> crate::math::Vec2;
    /// Moves to the start of the next set of four numbers (nothing when already there), so
    /// that the next two pairs are each a 2D point of a stratified sequence.
    fn align4(&mut self);
    /// Moves on to dimension `dim` (never back: dimensions already read stay behind), so that
    /// a decision reads the same dimensions in every sample of a pixel (its strata) whatever
    /// the earlier decisions read. Samplers without dimensions (Metropolis streams) ignore it.
    fn seek(&mut self, dim: u32);
}

impl PathSampler for Sampler {
    #[inline]
    fn uniform(&mut self) -> f32 {
        Sampler::uniform(self)
    }
    #[inline]
    fn uniform2(&mut self) -> crate::math::Vec2 {
        Sampler::uniform2(self)
    }
    #[inline]
    fn align4(&mut self) {
        Sampler::align4(self)
    }
    #[inline]
    fn seek(&mut self, dim: u32) {
        Sampler::seek(self, dim)
    }
}
