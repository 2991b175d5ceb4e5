//! The marcher: one ray's walk along an implicit surface's field up to the first sign change
//! (fixed steps, or Lipschitz and second-order steps through the cell grid), with the step
//! bounds it relies on.

use super::grid::Visit;
use super::march::crosses;
use super::{GradientMethod, ImplicitSurface, MAX_EVALS, RELAXATION};
use crate::math::Ray;

/// A bracketed root: (t_a, F(t_a), t_b, F(t_b)) with a sign change between.
pub type Bracket = (f32, f32, f32, f32);

/// The longest s for which F keeps its sign on (t, t + s), from F and F′ = dF/dt at t and a range
/// [c_lo, c_hi] ∋ F″ over the segment (Taylor's theorem with the remainder bounded): for F ≥ 0,
/// F(t + s) ≥ F + F′s + ½c_lo·s², for F < 0, F(t + s) ≤ F + F′s + ½c_hi·s². The step is the first
/// positive root of that parabola: with φ = |F|, φ′ = sign(F)·F′ and c = c_lo (F ≥ 0) or −c_hi,
/// s = 2φ / (−φ′ + √(φ′² − 2cφ)), and ∞ where the parabola never reaches 0 (a convex bound on a
/// ray that leaves the surface or passes it by). Exact for quadrics (c_lo = c_hi = F″); with
/// c_lo = −M, c_hi = M (M ≥ ‖∇²F‖‖d‖²) it is the plain second-order step. 0 for NaN input.
///
/// Computed in f64: the formula is homogeneous in F, so a field scaled by 1e±30 has the same
/// steps, while in f32 its φ′² would underflow (or overflow) and the step come out too long.
#[inline]
pub fn curvature_step(f: f32, df: f32, c_lo: f32, c_hi: f32) -> f32 {
    let (phi, dphi, c) = if f >= 0.0 { (f, df, c_lo) } else { (-f, -df, -c_hi) };
    let (phi, dphi, c) = (phi as f64, dphi as f64, c as f64);
    if phi.is_nan() || phi <= 0.0 {
        return 0.0;
    }
    let s = if c < 0.0 {
        let root = (dphi * dphi - 2.0 * c * phi).sqrt();
        // Both forms are the same root; each is the one without cancellation for its sign of φ′.
        if dphi >= 0.0 {
            (dphi + root) / -c
        } else {
            2.0 * phi / (root - dphi)
        }
    } else if dphi >= 0.0 {
        // Convex (or linear) bound on a ray moving away: the parabola only grows.
        f64::INFINITY
    } else if c == 0.0 {
        phi / -dphi
    } else {
        // Shrinking the curvature by a relative 1e-5 keeps rounding in the discriminant from
        // proving a grazing ray's short chord root-free.
        let disc = dphi * dphi - 2.0 * c * (1.0 - 1e-5) * phi;
        if disc < 0.0 {
            f64::INFINITY
        } else {
            2.0 * phi / (disc.sqrt() - dphi)
        }
    };
    if s.is_nan() {
        0.0
    } else {
        // Rounded down to f32, so the step never grows past the f64 root.
        let r = s as f32;
        if r as f64 > s {
            r.next_down()
        } else {
            r
        }
    }
}

/// Most steps of the convex prelude before the cell walk takes over.
const CONVEX_STEPS: u32 = 8;

/// One ray's march state: the surface, the ray, and what the march has spent and seen.
pub(super) struct Marcher<'a> {
    pub(super) s: &'a ImplicitSurface,
    pub(super) ray: &'a Ray,
    /// 1/‖d‖: converts differences in t into distances.
    pub(super) inv_dl: f32,
    /// Shortest step (in t) whose difference quotient counts as a gradient witness: shorter ones
    /// are dominated by the rounding of F.
    pub(super) min_witness_dt: f32,
    pub(super) evals: u32,
    pub(super) seen: f32,
}
impl Marcher<'_> {
    #[inline]
    pub(super) fn f(&mut self, t: f32) -> f32 {
        self.evals += 1;
        self.s.field.value(self.ray.at(t))
    }

    /// F and dF/dt.
    #[inline]
    pub(super) fn fd(&mut self, t: f32) -> (f32, f32) {
        match self.s.settings.gradient {
            GradientMethod::Analytic => {
                self.evals += 1;
                let (v, g) = self.s.field.value_grad(self.ray.at(t));
                (v, g.dot(self.ray.d))
            }
            GradientMethod::FiniteDifference => {
                let h = self.s.fd_step / self.ray.d.length();
                let v = self.f(t);
                let d = (self.f(t + h) - self.f(t - h)) / (2.0 * h);
                (v, d)
            }
        }
    }

    /// A lower bound of max‖∇F‖ from two samples dt apart (by the mean value theorem), taken
    /// only over steps long enough for rounding not to matter.
    #[inline]
    fn witness(&mut self, fa: f32, fb: f32, dt: f32) {
        if dt < self.min_witness_dt {
            return;
        }
        // Compared by multiplication: the division runs only when the witness grows.
        let df = (fb - fa).abs() * self.inv_dl;
        if df > self.seen * dt {
            let g = df / dt;
            if g.is_finite() {
                self.seen = g;
            }
        }
    }

    /// Equal steps of `step` world units from t0 to t1 (the course's sign-change detection).
    pub(super) fn bracket_fixed(&mut self, t0: f32, t1: f32, step: f32) -> Option<Bracket> {
        let dt = step / self.ray.d.length();
        let (mut t, mut fa) = (t0, self.f(t0));
        loop {
            let tn = (t + dt).min(t1);
            if tn <= t {
                return None;
            }
            let fb = self.f(tn);
            self.witness(fa, fb, tn - t);
            if crosses(fa, fb) {
                return Some((t, fa, tn, fb));
            }
            if tn >= t1 || self.evals > MAX_EVALS {
                return None;
            }
            (t, fa) = (tn, fb);
        }
    }

    /// Where F is convex over the whole march box (its curvature range there has k_lo ≥ 0, and
    /// gradients are analytic), steps with the box's own bounds before any cell is walked: the
    /// longer of |F|/L and the [`curvature_step`], which for a quadric jumps from the box's entry
    /// straight to the root, and proves a miss (or a ray leaving the surface) with a single
    /// evaluation. `Ok` is the march's answer; `Err(t, F, F′)` is where the cell walk takes over,
    /// once a step gets shorter than a quarter cell.
    fn convex_prelude(&mut self, t0: f32, t1: f32, tol_t: f32) -> Result<Option<Bracket>, (f32, f32, f32)> {
        let s = self.s;
        let dl = self.ray.d.length();
        let dl2 = dl * dl;
        let (c_lo, c_hi) = (s.box_curvature.0 * dl2, s.box_curvature.1 * dl2);
        let inv_l = 1.0 / (s.box_lipschitz * dl);
        let short = 0.25 * s.grid.min_cell() / dl;
        let (mut t, (mut fa, mut ga)) = (t0, self.fd(t0));
        for _ in 0..CONVEX_STEPS {
            let mut step = curvature_step(fa, ga, c_lo, c_hi);
            if inv_l.is_finite() && fa.is_finite() {
                step = step.max(fa.abs() * inv_l);
            }
            if t + step >= t1 {
                return Ok(None);
            }
            if step < short {
                if step < tol_t {
                    // At the surface up to rounding: one step of the tolerance decides.
                    let tn = t + tol_t;
                    let fb = self.f(tn);
                    if crosses(fa, fb) {
                        return Ok(Some((t, fa, tn, fb)));
                    }
                }
                break;
            }
            let tn = t + step;
            let (fb, gb) = self.fd(tn);
            // No gradient witness here: these steps cross empty cells too, while the warnings
            // compare witnesses with the bound over the cells that may hold surface.
            if crosses(fa, fb) {
                return Ok(Some((t, fa, tn, fb)));
            }
            (t, fa, ga) = (tn, fb, gb);
        }
        Err((t, fa, ga))
    }

    /// Lipschitz steps through the non-empty cells (after the [`convex_prelude`](Self::convex_prelude)
    /// where it applies). Where the cell also bounds the curvature of F (and gradients are
    /// analytic), each step is the longer of |F|/L and the [`curvature_step`], both safe.
    /// Otherwise the steps are over-relaxed after Keinert et al. 2014
    /// ("Enhanced sphere tracing"): try ω·|F|/L with ω = [`RELAXATION`]; the segment skipped is
    /// root-free when the two balls |F(tᵢ)|/L and |F(tᵢ₊₁)|/L cover it, otherwise fall back to the
    /// safe step |F|/L and stop relaxing for this ray. A sign change is only trusted on a
    /// covered step, so the first root is never skipped when L is a true bound.
    pub(super) fn bracket_lipschitz(&mut self, t0: f32, t1: f32) -> Option<Bracket> {
        let s = self.s;
        let ray = self.ray;
        let dl = ray.d.length();
        let dl2 = dl * dl;
        let tol_t = s.settings.tolerance / dl;
        let user = s.settings.lipschitz;
        // The last sample of the previous cell: t, F and, when known, F′.
        let mut cache: Option<(f32, f32, Option<f32>)> = None;
        let mut relax = RELAXATION;
        let second_order = s.settings.second_order && s.settings.gradient == GradientMethod::Analytic;
        let mut t0 = t0;
        if second_order && s.box_curvature.0 >= 0.0 {
            match self.convex_prelude(t0, t1, tol_t) {
                Ok(bracket) => return bracket,
                Err((t, f, g)) => {
                    t0 = t;
                    cache = Some((t, f, Some(g)));
                }
            }
        }
        s.grid
            .walk(ray, t0, t1, |ta, tb, cell_l, cell_k| {
                // A user bound caps lancer's own (both are upper bounds: the smaller is the better).
                let l = match user {
                    Some(u) => u.min(cell_l),
                    None => cell_l,
                } * dl;
                let inv_l = 1.0 / l;
                let bounded = l.is_finite() && l > 0.0;
                let fallback = ((tb - ta) / 32.0).max(tol_t);
                // Where the cell bounds the curvature (per unit t: k‖d‖²), the first step from the
                // cell's entry is the longer of |F|/L and the second-order step; the rest are
                // first-order (near the surface both are short, and F alone is cheaper than F, F′).
                let (c_lo, c_hi) = (cell_k.0 * dl2, cell_k.1 * dl2);
                let (mut t, mut fa) = if second_order && (c_lo.is_finite() || c_hi.is_finite()) {
                    let (fa, ga) = match cache {
                        Some((tc, fc, Some(gc))) if tc == ta => (fc, gc),
                        _ => self.fd(ta),
                    };
                    let lipschitz = if bounded && fa.is_finite() {
                        fa.abs() * inv_l
                    } else {
                        fallback
                    };
                    let cell_step = lipschitz.max(curvature_step(fa, ga, c_lo, c_hi)).max(tol_t);
                    // The block's looser bounds may allow a step past this cell, up to the block's
                    // exit (all of the segment then lies in the block they hold for).
                    if ta + cell_step >= tb {
                        let (bb, bl, bk) = s.grid.block_at(ray.at(0.5 * (ta + tb)));
                        let lb = match user {
                            Some(u) => u.min(bl),
                            None => bl,
                        } * dl;
                        let (b_lo, b_hi) = (bk.0 * dl2, bk.1 * dl2);
                        let finite = b_lo.is_finite() || b_hi.is_finite();
                        if let (true, Some((_, t_exit))) = (finite, bb.intersect(ray, t1)) {
                            let room = (t_exit - ta) * (1.0 - 1e-5);
                            let sb = (fa.abs() / lb).max(curvature_step(fa, ga, b_lo, b_hi)).min(room);
                            if ta + sb > tb {
                                let tn = ta + sb;
                                let (fb, gb) = self.fd(tn);
                                self.witness(fa, fb, sb);
                                if crosses(fa, fb) {
                                    return Visit::Stop(Some((ta, fa, tn, fb)));
                                }
                                cache = Some((tn, fb, Some(gb)));
                                return Visit::Resume(tn);
                            }
                        }
                    }
                    let tn = (ta + cell_step).min(tb);
                    if tn <= ta {
                        cache = None;
                        return Visit::Next;
                    }
                    // At the cell's exit F′ is wanted too: the next cell starts from it.
                    let (fb, gb) = if tn >= tb {
                        let (f, g) = self.fd(tn);
                        (f, Some(g))
                    } else {
                        (self.f(tn), None)
                    };
                    self.witness(fa, fb, tn - ta);
                    if crosses(fa, fb) {
                        return Visit::Stop(Some((ta, fa, tn, fb)));
                    }
                    if tn >= tb {
                        cache = Some((tn, fb, gb));
                        return Visit::Next;
                    }
                    (tn, fb)
                } else {
                    match cache {
                        Some((tc, fc, _)) if tc == ta => (tc, fc),
                        _ => (ta, self.f(ta)),
                    }
                };
                loop {
                    let safe = if bounded && fa.is_finite() {
                        fa.abs() * inv_l
                    } else {
                        fallback
                    };
                    let mut tn = (t + (relax * safe).max(tol_t)).min(tb);
                    if tn <= t {
                        cache = None;
                        return Visit::Next;
                    }
                    let mut fb = self.f(tn);
                    if relax > 1.01 && bounded && tn - t > safe.max(tol_t) && (fa.abs() + fb.abs()) * inv_l < tn - t {
                        // The balls do not cover the step: take the safe one instead.
                        relax = 1.0 + 0.5 * (relax - 1.0);
                        tn = (t + safe.max(tol_t)).min(tb);
                        fb = self.f(tn);
                    }
                    self.witness(fa, fb, tn - t);
                    if crosses(fa, fb) {
                        return Visit::Stop(Some((t, fa, tn, fb)));
                    }
                    if self.evals > MAX_EVALS {
                        return Visit::Stop(None);
                    }
                    if tn >= tb {
                        cache = Some((tn, fb, None));
                        return Visit::Next;
                    }
                    (t, fa) = (tn, fb);
                }
            })
            .flatten()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Aabb, Vec3A};
    use crate::sampling::Rng;
    use crate::shape::implicit::{expr, program::Program, Field, ImplicitSettings};
    use std::collections::HashMap;

    /// For F(t) = a·t² + b·t + c with the exact curvature (c_lo = c_hi = 2a) the step is the
    /// first positive root, or ∞ when there is none.
    #[test]
    fn curvature_steps_are_exact_for_quadratics() {
        let mut rng = Rng::new(3, 4);
        for _ in 0..10_000 {
            let [a, b, c] = [0, 1, 2].map(|_| (rng.uniform() - 0.5) * 8.0);
            let s = curvature_step(c, b, 2.0 * a, 2.0 * a);
            let disc = (b * b - 4.0 * a * c) as f64;
            let roots: Vec<f64> = if disc < 0.0 {
                vec![]
            } else {
                // The stable pair: q = −(b + sign(b)√disc)/2, roots q/a and c/q.
                let (a, b, c) = (a as f64, b as f64, c as f64);
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                [q / a, c / q].into_iter().filter(|&r| r > 0.0).collect()
            };
            match roots.iter().cloned().reduce(f64::min) {
                None => assert!(s.is_infinite() || s > 1e4, "a {a} b {b} c {c}: no root, step {s}"),
                Some(r) => assert!(
                    (s as f64 - r).abs() <= 1e-3 * r.max(1e-3) && s as f64 <= r * (1.0 + 1e-5) + 1e-6,
                    "a {a} b {b} c {c}: root {r}, step {s}"
                ),
            }
        }
    }

    /// Whatever the bounds, a step never passes a sign change of a function whose second
    /// derivative lies in them: F(t) = p·t + q + r·sin(w·t) has F″ ∈ [−r·w², r·w²] (widened at
    /// random), sampled finely over the step.
    #[test]
    fn curvature_steps_never_pass_a_root() {
        let mut rng = Rng::new(8, 1);
        for _ in 0..2000 {
            let [p, q, r, w] = [0, 1, 2, 3].map(|_| (rng.uniform() - 0.5) * 4.0);
            let f = |t: f32| p * t + q + r * (w * t).sin();
            let df = |t: f32| p + r * w * (w * t).cos();
            let k = (r * w * w).abs();
            let (lo, hi) = (-k - rng.uniform(), k + rng.uniform());
            let s = curvature_step(f(0.0), df(0.0), lo, hi).min(100.0);
            let n = 2000;
            for i in 1..n {
                let t = s * i as f32 / n as f32;
                assert!(
                    !crate::shape::implicit::march::crosses(f(0.0), f(t)) || (t - s).abs() < 1e-3 * s.max(1.0),
                    "p {p} q {q} r {r} w {w} [{lo}, {hi}]: sign change at {t} before the step {s}"
                );
            }
        }
        // Homogeneous in F: a field scaled by 1e±30 has the same steps (in f32, φ′² would
        // underflow or overflow).
        for (f, df, lo, hi) in [
            (0.3f32, -1.0f32, 1.0f32, 1.0f32),
            (0.3, 0.5, -1.0, 3.0),
            (-0.2, -0.7, -2.0, 2.0),
        ] {
            let s = curvature_step(f, df, lo, hi);
            for k in [1e-30f32, 1e30] {
                let sk = curvature_step(f * k, df * k, lo * k, hi * k);
                assert!((sk - s).abs() <= 1e-5 * s, "scale {k}: {sk} against {s}");
            }
        }
        assert_eq!(curvature_step(f32::NAN, 1.0, -1.0, 1.0), 0.0);
        assert_eq!(curvature_step(0.0, 1.0, -1.0, 1.0), 0.0);
        assert_eq!(curvature_step(1.0, 1.0, f32::NEG_INFINITY, f32::INFINITY), 0.0);
    }

    fn sphere(tolerance: f32, lipschitz: Option<f32>) -> ImplicitSurface {
        let e = expr::parse("x^2 + y^2 + z^2 - 1", &HashMap::new()).unwrap();
        let settings = ImplicitSettings {
            tolerance,
            lipschitz,
            ..ImplicitSettings::default()
        };
        ImplicitSurface::new(
            Field::Expression(Program::compile(&e).unwrap()),
            Aabb::from_points(Vec3A::splat(-1.2), Vec3A::splat(1.2)),
            settings,
        )
    }

    /// The sphere is convex: a ray that passes it by, or leaves it, is settled by one evaluation,
    /// and one that hits takes a handful.
    #[test]
    fn the_convex_prelude_settles_sphere_rays_in_few_evaluations() {
        let s = sphere(1e-5, None);
        let miss = s.march(&Ray::new(Vec3A::new(-3.0, 1.05, 0.0), Vec3A::X), f32::INFINITY, false);
        assert_eq!((miss.hit, miss.evals), (None, 1));
        let leave = s.march(
            &Ray::new(Vec3A::new(0.0, 1.0 + 2e-5, 0.0), Vec3A::new(0.3, 1.0, 0.2)),
            f32::INFINITY,
            true,
        );
        assert_eq!((leave.hit, leave.evals), (None, 1));
        let hit = s.march(&Ray::new(Vec3A::new(0.2, 0.1, 4.0), -Vec3A::Z), f32::INFINITY, false);
        let (t, _) = hit.hit.expect("a hit");
        assert!((t - (4.0 - (1.0f32 - 0.05).sqrt())).abs() < 2e-5, "t {t}");
        assert!(hit.evals <= 5, "{} evaluations", hit.evals);
    }

    /// Grazing rays: hit or miss as the analytic sphere says, except within 1e-4 of tangency
    /// (the march's tolerance), at impact parameters spread around the silhouette; also with a
    /// user bound far too low (0.5 against the true 4.2), which the long steps must not trust.
    #[test]
    fn grazing_rays_hit_and_miss_like_the_analytic_sphere() {
        for (i, s) in [sphere(1e-5, None), sphere(1e-5, Some(0.5))].iter().enumerate() {
            grazing_rays_on(s, 11 + i as u64);
        }
    }

    fn grazing_rays_on(s: &ImplicitSurface, seed: u64) {
        let mut rng = Rng::new(seed, 12);
        for _ in 0..20_000 {
            let b = 0.99 + 0.02 * rng.uniform();
            if (b - 1.0).abs() < 1e-4 {
                continue;
            }
            let phi = rng.uniform() * std::f32::consts::TAU;
            let o = Vec3A::new(b * phi.cos(), b * phi.sin(), 5.0);
            let m = s.march(&Ray::new(o, -Vec3A::Z), f32::INFINITY, false);
            assert_eq!(m.hit.is_some(), b < 1.0, "impact parameter {b}: {m:?}");
        }
    }
}
