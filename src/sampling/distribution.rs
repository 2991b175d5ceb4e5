//! Sampling discrete distributions proportional to given weights, by inverting their CDFs, in
//! one and two dimensions.

use crate::math::Vec2;

/// A piecewise-constant 1-D distribution over `n` items with probabilities ∝ weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// Normalised cumulative sums, cdf\[0\] = 0, cdf\[n\] = 1.
    cdf: Vec<f32>,
    /// Sum of the weights.
    total: f64,
}

impl Distribution1D {
    /// `None` when there is no item or every weight is zero; negative or non-finite weights
    /// count as zero.
    pub fn new(weights: &[f32]) -> Option<Self> {
        let mut cdf = Vec::with_capacity(weights.len() + 1);
        cdf.push(0.0f64);
        let mut sum = 0.0f64;
        for &w in weights {
            sum += if w.is_finite() && w > 0.0 { w as f64 } else { 0.0 };
            cdf.push(sum);
        }
        if sum.is_nan() || sum <= 0.0 || !sum.is_finite() {
            return None;
        }
        Some(Self {
            cdf: cdf.into_iter().map(|c| (c / sum) as f32).collect(),
            total: sum,
        })
    }

    /// Sum of the weights.
    pub fn total(&self) -> f64 {
        self.total
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.cdf.len() - 1
    }

    /// True when there are no items (never, for a constructed distribution).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Probability of item `i`.
    pub fn pmf(&self, i: usize) -> f32 {
        self.cdf[i + 1] - self.cdf[i]
    }

    /// Item for the uniform number `u`, and `u` rescaled to [0, 1) within that item, so it
    /// can be reused (one random number picks the item and a position inside it).
    pub fn sample(&self, u: f32) -> (usize, f32) {
        if self.cdf.len() == 2 {
            // One item (a scene's only light): the search and the rescaling are the identity
            // (cdf = [0, 1] and u ∈ [0, 1)).
            return (0, u.clamp(0.0, 1.0 - f32::EPSILON));
        }
        // The last i with cdf[i] <= u, skipping zero-probability items.
        let i = self
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(self.len() - 1);
        let (lo, hi) = (self.cdf[i], self.cdf[i + 1]);
        let du = if hi > lo {
            ((u - lo) / (hi - lo)).clamp(0.0, 1.0 - f32::EPSILON)
        } else {
            0.0
        };
        (i, du)
    }
}

/// A piecewise-constant 2-D distribution over a w × h grid on \[0,1\]² (pbrt-v4 §A.5.3):
/// a marginal distribution over rows and a conditional one within each row.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
    w: usize,
    h: usize,
}

impl Distribution2D {
    /// From row-major weights (`w * h` of them); `None` when they are all zero.
    pub fn new(weights: &[f32], w: usize, h: usize) -> Option<Self> {
        if w == 0 || h == 0 || weights.len() != w * h {
            return None;
        }
        let uniform = Distribution1D::new(&vec![1.0; w])?;
        let mut sums = Vec::with_capacity(h);
        let rows = weights
            .chunks(w)
            .map(|row| {
                let d = Distribution1D::new(row);
                sums.push(d.as_ref().map_or(0.0, |d| d.total() as f32));
                d.unwrap_or_else(|| uniform.clone())
            })
            .collect();
        Some(Self {
            rows,
            marginal: Distribution1D::new(&sums)?,
            w,
            h,
        })
    }

    /// A point of [0,1)² and its density with respect to area on the unit square.
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (y, uy) = self.marginal.sample(u.y);
        let (x, ux) = self.rows[y].sample(u.x);
        let p = Vec2::new((x as f32 + ux) / self.w as f32, (y as f32 + uy) / self.h as f32);
        (p, self.marginal.pmf(y) * self.rows[y].pmf(x) * (self.w * self.h) as f32)
    }

    /// The density at `p` ∈ \[0,1\]².
    pub fn pdf(&self, p: Vec2) -> f32 {
        let x = ((p.x * self.w as f32) as usize).min(self.w - 1);
        let y = ((p.y * self.h as f32) as usize).min(self.h - 1);
        self.marginal.pmf(y) * self.rows[y].pmf(x) * (self.w * self.h) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;

    #[test]
    fn samples_follow_the_weights() {
        let w = [1.0, 0.0, 3.0, 4.0];
        let d = Distribution1D::new(&w).unwrap();
        let mut rng = Rng::new(8, 8);
        let n = 80_000;
        let mut counts = [0.0f64; 4];
        for _ in 0..n {
            let (i, du) = d.sample(rng.uniform());
            assert!((0.0..1.0).contains(&du));
            counts[i] += 1.0;
        }
        assert_eq!(counts[1], 0.0, "zero-weight items are never chosen");
        for (i, &c) in counts.iter().enumerate() {
            let p = w[i] as f64 / 8.0;
            let sigma = (n as f64 * p * (1.0 - p)).sqrt();
            assert!((c - n as f64 * p).abs() <= 5.0 * sigma + 1e-9, "item {i}: {c}");
            assert!((d.pmf(i) as f64 - p).abs() < 1e-6);
        }
        assert!(Distribution1D::new(&[0.0, 0.0]).is_none());
        // 2-D: samples land in cells in proportion to their weights and the density agrees.
        let w2 = [1.0, 0.0, 2.0, 3.0, 0.0, 0.0];
        let d2 = Distribution2D::new(&w2, 3, 2).unwrap();
        let mut c2 = [0.0f64; 6];
        for _ in 0..n {
            let (p, pdf) = d2.sample(rng.uniform2());
            let cell = ((p.y * 2.0) as usize) * 3 + (p.x * 3.0) as usize;
            c2[cell] += 1.0;
            assert!((pdf - d2.pdf(p)).abs() < 1e-4 * pdf.max(1.0));
        }
        for (i, &c) in c2.iter().enumerate() {
            let p = w2[i] as f64 / 6.0;
            assert!((c - n as f64 * p).abs() <= 5.0 * (n as f64 * p * (1.0 - p)).sqrt() + 1e-9);
        }
        assert!(Distribution1D::new(&[]).is_none());
    }
}
