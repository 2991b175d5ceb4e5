//! Root finders along a ray, F(t) = F(o + t·d): the marchers that bracket the first sign
//! change, and the refiners that narrow the bracket down to the tolerance.
//!
//! - Fixed step: evaluate at t₀ + kΔ and stop at the first sign change. Finds every feature
//!   thicker than Δ, and may step over thinner ones.
//! - Lipschitz step (Hart 1996): with L ≥ max‖∇F‖, no root lies within |F(x)|/L of x, so the step
//!   tᵢ₊₁ = tᵢ + |F(tᵢ)| / (L‖d‖) never crosses the surface; near it the step is held at the
//!   tolerance, and the crossing is then bracketed.
//! - Bisection halves the bracket per evaluation (linear convergence, ratio ½).
//! - Newton t − F/F′ converges quadratically near a simple root; a step leaving the bracket is
//!   replaced by bisection, so it can never diverge (Press et al., *Numerical Recipes*, `rtsafe`).
//!
//! The functions take their randomness-free inputs as closures so tests can watch them converge.

/// True when F changes sign between two samples (a NaN never counts as a crossing).
#[inline]
pub fn crosses(fa: f32, fb: f32) -> bool {
    (fa < 0.0 && fb >= 0.0) || (fa >= 0.0 && fb < 0.0)
}

/// Bisection of the bracket [a, b] (F(a) = `fa`, F(b) of the other sign) down to a width of
/// `tol`; returns the midpoint, half the final width and the evaluations made. `trace` sees
/// every new estimate.
#[inline]
pub fn bisect(
    mut f: impl FnMut(f32) -> f32,
    mut a: f32,
    fa: f32,
    mut b: f32,
    tol: f32,
    mut trace: impl FnMut(f32),
) -> (f32, f32, u32) {
    let neg_a = fa < 0.0;
    let mut evals = 0;
    while b - a > tol && evals < 64 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m);
        evals += 1;
        if (fm < 0.0) == neg_a {
            a = m;
        } else {
            b = m;
        }
        trace(0.5 * (a + b));
    }
    (0.5 * (a + b), 0.5 * (b - a), evals)
}

/// Safeguarded Newton on the bracket [a, b]: `fd(t)` returns F(t) and F′(t). Starts at the
/// regula falsi point of the bracket; stops when the step is below `tol`. Returns the root,
/// the last step (its error estimate) and the evaluations made.
#[inline]
pub fn newton(
    mut fd: impl FnMut(f32) -> (f32, f32),
    mut a: f32,
    fa: f32,
    mut b: f32,
    fb: f32,
    tol: f32,
    mut trace: impl FnMut(f32),
) -> (f32, f32, u32) {
    if b - a <= tol {
        // Already bracketed to the tolerance (Lipschitz marching's last steps often are).
        return (0.5 * (a + b), 0.5 * (b - a), 0);
    }
    let neg_a = fa < 0.0;
    let mut t = if fb != fa {
        a - fa * (b - a) / (fb - fa)
    } else {
        0.5 * (a + b)
    };
    if !(t > a && t < b) {
        t = 0.5 * (a + b);
    }
    let mut evals = 0;
    let mut last_step = b - a;
    while evals < 48 {
        let (ft, dft) = fd(t);
        evals += 1;
        if ft == 0.0 {
            return (t, 0.0, evals);
        }
        if (ft < 0.0) == neg_a {
            a = t;
        } else {
            b = t;
        }
        let mut tn = t - ft / dft;
        if !(tn > a && tn < b) {
            tn = 0.5 * (a + b);
        }
        trace(tn);
        last_step = (tn - t).abs();
        t = tn;
        if last_step <= tol || b - a <= tol {
            break;
        }
    }
    (t, last_step, evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The course's orders of convergence, on F(t) = t² − 2 over [1, 2]: bisection's error
    /// halves per step (linear), Newton's next error is C·e² (quadratic).
    #[test]
    fn bisection_is_linear_and_newton_quadratic() {
        let root = 2f64.sqrt();
        let mut errs = Vec::new();
        bisect(
            |t| t * t - 2.0,
            1.0,
            -1.0,
            2.0,
            1e-6,
            |t| errs.push((t as f64 - root).abs()),
        );
        assert!(errs.len() >= 18, "{errs:?}");
        // The mean contraction per step over 18 steps is ½ (individual steps vary).
        let ratio = (errs[17] / errs[0]).powf(1.0 / 17.0);
        assert!((ratio - 0.5).abs() < 0.08, "bisection ratio {ratio}");

        let mut errs = Vec::new();
        let (t, _, evals) = newton(
            |t| (t * t - 2.0, 2.0 * t),
            1.0,
            -1.0,
            2.0,
            2.0,
            1e-6,
            |t| errs.push((t as f64 - root).abs()),
        );
        assert!((t as f64 - root).abs() < 1e-6);
        assert!(evals <= 6, "newton took {evals} evaluations");
        // e₁ ≈ 2.4e-3, e₂ ≈ 2e-6: each error is about C·(previous)² with C = 1/(2√2).
        for w in errs.windows(2).take(2) {
            if w[1] > 1e-7 {
                let c = w[1] / (w[0] * w[0]);
                assert!(c > 0.1 && c < 1.0, "newton e_next/e² = {c} from {errs:?}");
            }
        }
        assert!(errs[1] < 1e-5 && errs[0] < 1e-2, "{errs:?}");
    }

    #[test]
    fn newton_stays_in_the_bracket_where_it_would_diverge() {
        // atan has a simple root at 0 but plain Newton from t = 1.5 diverges.
        let (t, _, _) = newton(
            |t| (t.atan(), 1.0 / (1.0 + t * t)),
            -1.0,
            -0.785,
            1.5,
            0.98,
            1e-6,
            |_| {},
        );
        assert!(t.abs() < 1e-5, "{t}");
    }

    #[test]
    fn crossings() {
        assert!(crosses(-1.0, 0.0) && crosses(1.0, -1.0) && !crosses(1.0, 2.0));
        assert!(!crosses(f32::NAN, 1.0) && !crosses(1.0, f32::NAN));
    }
}
