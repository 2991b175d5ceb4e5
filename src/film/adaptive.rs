//! Adaptive sampling: which pixels still need samples. Each pixel's error is estimated from
//! the difference between its estimate I (all samples) and the estimate A of its samples of
//! even index: I − A = (B − A)/2 with B the odd samples' estimate, so for independent
//! samples E[(I − A)²] is the variance of I, and |I − A| estimates its standard error. With
//! the Sobol sampler the even half is less stratified than the whole, so the estimate is
//! conservative (it overstates I's error), as in Cycles. As in Cycles (Blender's adaptive
//! sampling, after Dammertz et al. 2010, "A Hierarchical Automatic Stopping Condition for
//! Monte Carlo Global Illumination"), the error is taken relative to √I, between absolute
//! and relative error, where the eye sees noise:
//!
//!   e = (|I_r − A_r| + |I_g − A_g| + |I_b − A_b|) / √(10⁻⁴ + I_r + I_g + I_b).
//!
//! A pixel stops once e ≤ threshold everywhere in its 3 × 3 neighbourhood (one pixel's
//! estimate from two halves is noisy; its neighbours' keep it going). Stopping on the
//! samples' own estimate biases the image slightly (a pixel whose first samples happen to
//! agree stops early), as in every renderer that samples adaptively.

use super::Film;

/// The settings of an adaptive render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    /// The error e (see the module) at which a pixel stops; Cycles' default is 0.01.
    pub threshold: f32,
    /// Samples that every pixel gets before any stops (the first pass); a power of two keeps
    /// the Sobol sampler's strata whole.
    pub min_spp: u32,
}

/// The error estimate e of every pixel (row-major) from `film` (all samples) and `half` (the
/// samples of even index); 0 where `half` has no sample.
pub fn errors(film: &Film, half: &Film) -> Vec<f32> {
    debug_assert_eq!((film.width, film.height), (half.width, half.height));
    (0..film.height)
        .flat_map(|y| (0..film.width).map(move |x| (x, y)))
        .map(|(x, y)| {
            if half.weight_sum(x, y) <= 0.0 {
                return 0.0;
            }
            let (i, a) = (film.pixel(x, y).0, half.pixel(x, y).0);
            let diff = (i - a).abs();
            (diff.x + diff.y + diff.z) / (1e-4 + (i.x + i.y + i.z).max(0.0)).sqrt()
        })
        .collect()
}

/// The pixels that go on: those of `active` with an error above `threshold` somewhere in their
/// 3 × 3 neighbourhood. A stopped pixel never starts again (its estimate no longer changes).
pub fn still_active(film: &Film, half: &Film, threshold: f32, active: &[bool]) -> Vec<bool> {
    let e = errors(film, half);
    let (w, h) = (film.width as usize, film.height as usize);
    let mut next = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !active[i] {
                continue;
            }
            let (y0, y1, x0, x1) = (
                y.saturating_sub(1),
                (y + 1).min(h - 1),
                x.saturating_sub(1),
                (x + 1).min(w - 1),
            );
            // NaN never reaches the film, so e is finite: `>` is the plain test.
            next[i] = (y0..=y1).any(|yy| (x0..=x1).any(|xx| e[yy * w + xx] > threshold));
        }
    }
    next
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::Spectrum;

    #[test]
    fn errors_measure_the_disagreement_of_the_halves() {
        let (mut film, mut half) = (Film::new(3, 1), Film::new(3, 1));
        // Pixel 0: samples 1 and 3 (I = 2, A = 1); pixel 1: 2 and 2; pixel 2: no sample.
        for (x, v) in [(0, 1.0), (0, 3.0), (1, 2.0), (1, 2.0)] {
            film.add_sample(x, 0, Spectrum::splat(v), 1.0);
        }
        half.add_sample(0, 0, Spectrum::splat(1.0), 1.0);
        half.add_sample(1, 0, Spectrum::splat(2.0), 1.0);
        let e = errors(&film, &half);
        assert!((e[0] - 3.0 / (1e-4f32 + 6.0).sqrt()).abs() < 1e-6, "{e:?}");
        assert_eq!(&e[1..], &[0.0, 0.0]);
        // Pixel 1 agrees but neighbours pixel 0: it goes on; pixel 2 stops, and so does
        // pixel 0 once stopped, whatever its error.
        assert_eq!(still_active(&film, &half, 0.5, &[true; 3]), [true, true, false]);
        assert_eq!(
            still_active(&film, &half, 0.5, &[false, true, true]),
            [false, true, false]
        );
        assert_eq!(still_active(&film, &half, 2.0, &[true; 3]), [false; 3]);
    }
}
