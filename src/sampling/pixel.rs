//! Where inside a pixel each camera sample goes: stratified jitter and pixel-filter sampling.

use crate::math::Vec2;

/// Stratified ("jittered") position in [0,1)² of sample `index` out of `count`: the square is
/// cut into an nx × ny grid with nx = ⌈√count⌉, ny = ⌈count / nx⌉, sample `index` takes cell
/// `index` and `u` jitters it inside the cell. With a square count every cell is used once.
pub fn stratum_jitter(index: u32, count: u32, u: Vec2) -> Vec2 {
    let count = count.max(1);
    let nx = (count as f32).sqrt().ceil() as u32;
    let ny = count.div_ceil(nx);
    let i = index % (nx * ny);
    let (cx, cy) = (i % nx, i / nx);
    Vec2::new(
        ((cx as f32 + u.x) / nx as f32).min(1.0 - f32::EPSILON),
        ((cy as f32 + u.y) / ny as f32).min(1.0 - f32::EPSILON),
    )
}

/// Maps a uniform sample `u` ∈ [0,1)² to an offset from the pixel centre distributed over the
/// filter's support, returning `(offset, weight)`. Box and tent are sampled exactly (weight 1);
/// the Gaussian (σ = 0.5, radius 1.5, as Mitsuba) is sampled uniformly over its support and
/// weighted by its value, so the film's weighted mean is the filtered estimate
/// (pbrt-v4 §8.8 "filter importance sampling").
pub fn sample_filter_offset(filter: crate::film::Filter, u: Vec2) -> (Vec2, f32) {
    use crate::film::Filter;
    match filter {
        Filter::Box => (u - Vec2::splat(0.5), 1.0),
        Filter::Tent => (
            Vec2::new(
                crate::sampling::square_to_tent(u.x),
                crate::sampling::square_to_tent(u.y),
            ),
            1.0,
        ),
        Filter::Gaussian => {
            let r = Filter::GAUSSIAN_RADIUS;
            let o = (u * 2.0 - Vec2::ONE) * r;
            (o, Filter::gaussian_1d(o.x) * Filter::gaussian_1d(o.y))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_counts_fill_every_stratum_once() {
        let mut seen = [false; 16];
        for i in 0..16 {
            let p = stratum_jitter(i, 16, Vec2::splat(0.5));
            let cell = (p.x * 4.0) as usize + 4 * (p.y * 4.0) as usize;
            assert!(!seen[cell]);
            seen[cell] = true;
        }
        assert!(seen.iter().all(|&s| s));
        let p = stratum_jitter(0, 1, Vec2::new(0.25, 0.75));
        assert_eq!(p, Vec2::new(0.25, 0.75));
    }
}
