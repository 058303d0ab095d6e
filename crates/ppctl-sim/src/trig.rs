//! $\sin$ and $\cos$ for the plants and signals: [`libm`]'s (a port of musl's), not the
//! platform's.
//!
//! The one-link manipulator takes $\sin\xi_1$ at every evaluation of the loop, and the paper's
//! reference and disturbance a $\sin$/$\cos$ pair and a $\sin$ at every new time. glibc's `sin`
//! and `sincos` save and restore the rounding mode on each call; musl's do not, and are cheaper
//! (`docs/performance-sim-removals.md`). Both are within an ulp of the true value.
//!
//! Being plain Rust arithmetic, the same code gives the same bits on every platform with IEEE
//! `f64` arithmetic (x86-64, AArch64), which the platforms' own libraries do not promise.

/// $\sin x$.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// $\cos x$.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// $(\sin x, \cos x)$ from one argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within an ulp or two of the platform's, over the arguments a run meets and far beyond.
    #[test]
    fn agree_with_the_platform_to_an_ulp() {
        let ulp = |a: f64, b: f64| (a - b).abs() / (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON);
        let mut worst: f64 = 0.0;
        for i in 0..200_001 {
            let x = -1e3 + 1e-2 * i as f64;
            let (s, c) = sin_cos(x);
            // Near a zero of sin or cos a relative error means nothing: compare absolutely there.
            for (got, want) in [
                (sin(x), x.sin()),
                (cos(x), x.cos()),
                (s, x.sin()),
                (c, x.cos()),
            ] {
                if want.abs() > 1e-3 {
                    worst = worst.max(ulp(got, want));
                } else {
                    assert!((got - want).abs() <= 2.0 * f64::EPSILON, "x = {x}");
                }
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        assert!(sin(f64::NAN).is_nan() && cos(f64::INFINITY).is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
