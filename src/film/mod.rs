//! The film: per-pixel sums of weighted radiance samples and of weights, so that renders of
//! disjoint sample ranges merge exactly; pixel filters; tone mapping and image output.

pub mod adaptive;
mod filter;
mod output;
mod tonemap;

pub use adaptive::Adaptive;
pub use filter::Filter;
pub use output::{write_exr, write_exr_with_aovs, write_image, write_png, write_png_with, ImageError};
pub use tonemap::{linear_to_srgb, tonemap_8bit, tonemap_8bit_with, ToneMap};

use crate::spectrum::Spectrum;

/// An image being accumulated: Σ w·L and Σ w per pixel, row-major, y down.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    sum: Vec<[f32; 3]>,
    weight: Vec<f32>,
    /// Samples that reached each pixel.
    count: Vec<u32>,
    /// Samples rejected because their value was NaN or infinite.
    pub rejected: u64,
    /// Σ of the values splatted onto each pixel by light tracing and Metropolis (empty until
    /// the first splat), added to the pixel's estimate divided by `splat_divisor`.
    splat: Vec<[f32; 3]>,
    /// What the splat sums are divided by: the light paths (or mutations) traced per pixel,
    /// summed like the other sums when films merge.
    pub splat_divisor: f64,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            sum: vec![[0.0; 3]; n],
            weight: vec![0.0; n],
            count: vec![0; n],
            rejected: 0,
            splat: Vec::new(),
            splat_divisor: 0.0,
        }
    }

    /// Adds `l` to the splat sum of pixel (x, y) (pbrt's `AddSplat`): light carried to the
    /// camera from another pixel's sample or by a Metropolis chain. Non-finite values are
    /// counted in `rejected` instead.
    #[inline]
    pub fn add_splat(&mut self, x: u32, y: u32, l: Spectrum) {
        if !l.is_finite() {
            self.rejected += 1;
            return;
        }
        if self.splat.is_empty() {
            self.splat = vec![[0.0; 3]; self.weight.len()];
        }
        let s = &mut self.splat[(y * self.width + x) as usize];
        s[0] += l.0.x;
        s[1] += l.0.y;
        s[2] += l.0.z;
    }

    /// True when something was splatted.
    pub fn has_splats(&self) -> bool {
        !self.splat.is_empty()
    }

    /// Adds the sample `l` with filter weight `w` to pixel (x, y). Non-finite samples never
    /// reach the image: they are counted in `rejected` instead. (Values may be negative only
    /// in AOV films, such as normals.)
    #[inline]
    pub fn add_sample(&mut self, x: u32, y: u32, l: Spectrum, w: f32) {
        let i = (y * self.width + x) as usize;
        if !(l.is_finite() && w.is_finite()) {
            self.rejected += 1;
            return;
        }
        let s = &mut self.sum[i];
        s[0] += w * l.0.x;
        s[1] += w * l.0.y;
        s[2] += w * l.0.z;
        self.weight[i] += w;
        self.count[i] += 1;
    }

    /// Adds another film's sums into this one at offset (x0, y0) (tiles, or a render of other
    /// sample indices of the same image).
    pub fn merge(&mut self, other: &Film, x0: u32, y0: u32) {
        for y in 0..other.height {
            for x in 0..other.width {
                let (dx, dy) = (x + x0, y + y0);
                if dx >= self.width || dy >= self.height {
                    continue;
                }
                let i = (dy * self.width + dx) as usize;
                let j = (y * other.width + x) as usize;
                for c in 0..3 {
                    self.sum[i][c] += other.sum[j][c];
                }
                self.weight[i] += other.weight[j];
                self.count[i] += other.count[j];
                if let Some(o) = other.splat.get(j) {
                    if self.splat.is_empty() {
                        self.splat = vec![[0.0; 3]; self.weight.len()];
                    }
                    for (d, o) in self.splat[i].iter_mut().zip(o) {
                        *d += o;
                    }
                }
            }
        }
        self.rejected += other.rejected;
        self.splat_divisor += other.splat_divisor;
    }

    /// The estimate Σ w·L / Σ w of pixel (x, y) (black where no sample landed), plus its
    /// splat sum divided by `splat_divisor`.
    pub fn pixel(&self, x: u32, y: u32) -> Spectrum {
        let i = (y * self.width + x) as usize;
        let w = self.weight[i];
        let camera = if w > 0.0 {
            Spectrum::from_array(self.sum[i]) / w
        } else {
            Spectrum::ZERO
        };
        match self.splat.get(i) {
            Some(s) if self.splat_divisor > 0.0 => {
                camera + Spectrum::from_array(*s) * (1.0 / self.splat_divisor) as f32
            }
            _ => camera,
        }
    }

    /// The sum of the filter weights of pixel (x, y)'s samples (with the box filter: its
    /// number of samples).
    pub fn weight_sum(&self, x: u32, y: u32) -> f32 {
        self.weight[(y * self.width + x) as usize]
    }

    /// The number of samples that reached pixel (x, y) (non-finite ones, dropped, not
    /// counted).
    pub fn sample_count(&self, x: u32, y: u32) -> u32 {
        self.count[(y * self.width + x) as usize]
    }

    /// A film whose pixels hold this film's sample counts (in every channel): the `spp` layer
    /// of an EXR file, which shows where adaptive sampling spent its samples.
    pub fn sample_count_image(&self) -> Film {
        let mut out = Film::new(self.width, self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                out.add_sample(x, y, Spectrum::splat(self.sample_count(x, y) as f32), 1.0);
            }
        }
        out
    }

    /// All pixels, row-major.
    pub fn pixels(&self) -> Vec<Spectrum> {
        (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .map(|(x, y)| self.pixel(x, y))
            .collect()
    }

    /// Mean radiance over the image.
    pub fn mean(&self) -> Spectrum {
        let n = (self.width * self.height).max(1) as f32;
        self.pixels().into_iter().fold(Spectrum::ZERO, |a, b| a + b) / n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_mean_merge_and_rejection() {
        let mut a = Film::new(2, 1);
        a.add_sample(0, 0, Spectrum::splat(1.0), 1.0);
        a.add_sample(0, 0, Spectrum::splat(3.0), 3.0);
        a.add_sample(1, 0, Spectrum::splat(f32::NAN), 1.0);
        a.add_sample(1, 0, Spectrum::splat(f32::INFINITY), 1.0);
        assert_eq!(a.pixel(0, 0), Spectrum::splat(2.5));
        assert_eq!(a.pixel(1, 0), Spectrum::ZERO);
        assert_eq!(a.rejected, 2);
        let mut b = Film::new(2, 1);
        b.add_sample(1, 0, Spectrum::splat(4.0), 1.0);
        let mut m = Film::new(2, 1);
        m.merge(&a, 0, 0);
        m.merge(&b, 0, 0);
        assert_eq!(m.pixel(1, 0), Spectrum::splat(4.0));
        assert_eq!(m.pixel(0, 0), Spectrum::splat(2.5));
        // Counts: the samples that reached each pixel, merged; the rejected ones are not.
        assert_eq!((m.sample_count(0, 0), m.sample_count(1, 0)), (2, 1));
        let c = m.sample_count_image();
        assert_eq!(
            (c.pixel(0, 0), c.pixel(1, 0)),
            (Spectrum::splat(2.0), Spectrum::splat(1.0))
        );
    }
}
