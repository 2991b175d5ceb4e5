//! Pixel reconstruction filters.

/// The pixel filter: how samples are spread around each pixel centre. Samples are placed by
/// importance sampling the filter (see `sampling::sample_filter_offset`), so each sample
/// contributes to one pixel only and tiles never overlap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Filter {
    /// Box of radius 0.5: the pixel's own square.
    #[default]
    Box,
    /// Tent (triangle) of radius 1.
    Tent,
    /// Gaussian with σ = 0.5 truncated at radius 1.5 (as Mitsuba's `gaussian`).
    Gaussian,
}

impl Filter {
    /// Support radius of the Gaussian.
    pub const GAUSSIAN_RADIUS: f32 = 1.5;

    /// The truncated Gaussian exp(−x²/2σ²) − exp(−r²/2σ²) with σ = 0.5, clamped at zero.
    pub fn gaussian_1d(x: f32) -> f32 {
        let s2 = 2.0 * 0.25;
        let edge = (-(Self::GAUSSIAN_RADIUS * Self::GAUSSIAN_RADIUS) / s2).exp();
        ((-(x * x) / s2).exp() - edge).max(0.0)
    }

    /// The filter's name as written in scene files.
    pub fn name(&self) -> &'static str {
        match self {
            Filter::Box => "box",
            Filter::Tent => "tent",
            Filter::Gaussian => "gaussian",
        }
    }
}
