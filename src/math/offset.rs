//! Floating-point error bounds and robust spawning of secondary rays (pbrt-v4, §6.8:
//! "Managing Rounding Error", `OffsetRayOrigin`).

use super::Vec3A;

/// γ(n) = n·ε / (1 − n·ε), the bound on the relative error of n chained f32 operations,
/// with ε = 2⁻²⁴ the unit roundoff (Higham 2002).
#[inline]
pub const fn gamma(n: i32) -> f32 {
    let e = f32::EPSILON * 0.5;
    (n as f32 * e) / (1.0 - n as f32 * e)
}

/// The next representable f32 above `v`.
#[inline]
pub fn next_float_up(v: f32) -> f32 {
    if v.is_infinite() && v > 0.0 {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// The next representable f32 below `v`.
#[inline]
pub fn next_float_down(v: f32) -> f32 {
    if v.is_infinite() && v < 0.0 {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// Offsets the surface point `p`, whose absolute error is bounded by `p_err` per axis, along
/// the geometric normal `n` to the side `w` points to, far enough that a ray leaving it in
/// direction `w` cannot re-intersect the surface it starts on. This replaces a fixed
/// `t > ε` test: the offset scales with the actual rounding error of the hit point.
#[inline]
pub fn offset_ray_origin(p: Vec3A, p_err: Vec3A, n: Vec3A, w: Vec3A) -> Vec3A {
    let d = n.abs().dot(p_err);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let po = p + offset;
    // Round away from p so the offset is not lost to rounding.
    let round = |v: f32, o: f32| {
        if o > 0.0 {
            next_float_up(v)
        } else if o < 0.0 {
            next_float_down(v)
        } else {
            v
        }
    };
    Vec3A::new(round(po.x, offset.x), round(po.y, offset.y), round(po.z, offset.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_steps_one_ulp() {
        assert!(next_float_up(1.0) > 1.0);
        assert!(next_float_down(1.0) < 1.0);
        assert_eq!(next_float_down(next_float_up(1.0)), 1.0);
        assert!(next_float_up(0.0) > 0.0);
        assert!(next_float_down(0.0) < 0.0);
        assert!(next_float_up(-1.0) > -1.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn offset_goes_to_the_side_of_w() {
        let p = Vec3A::new(1.0, 2.0, 3.0);
        let err = Vec3A::splat(1e-5);
        let n = Vec3A::Z;
        assert!(offset_ray_origin(p, err, n, Vec3A::Z).z > 3.0);
        assert!(offset_ray_origin(p, err, n, -Vec3A::Z).z < 3.0);
    }
}
