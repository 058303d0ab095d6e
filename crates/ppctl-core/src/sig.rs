//! The signed power $\operatorname{sig}^a(x) = \operatorname{sign}(x)\,|x|^a$ of (2.17) and (4.3).
//!
//! For $a = w_1/w_2$ a ratio of odd integers this is the real odd root the paper writes as
//! $x^{a}$; for $a = 0$ it is the sign function (Qiu's $\eta = 1/2$). `sign(0) = 0` always,
//! so $\operatorname{sig}^0(0) = 0$ rather than $0^0 = 1$.

use crate::Real;

/// $\operatorname{sig}^a(x) = \operatorname{sign}(x)|x|^a$, with $\operatorname{sig}^a(0) = 0$.
#[inline]
pub fn sig<F: Real>(x: F, a: F) -> F {
    if x == F::zero() {
        F::zero()
    } else if a == F::zero() {
        x.signum()
    } else {
        x.signum() * x.abs().powf(a)
    }
}

/// Both $\operatorname{sig}^{p}(x)$ and $\operatorname{sig}^{q}(x)$ from one $\ln|x|$: the
/// observer (2.17) needs the pair at every step.
#[inline]
pub fn sig_pair<F: Real>(x: F, p: F, q: F) -> (F, F) {
    if x == F::zero() {
        return (F::zero(), F::zero());
    }
    let ln = x.abs().ln();
    ((p * ln).exp().copysign(x), (q * ln).exp().copysign(x))
}

/// $\operatorname{sig}^{p}(x)$ and $\operatorname{sig}^{2-p}(x)$ from one $\ln|x|$ and one
/// exponential, as $|x|^{2-p} = |x| \cdot |x| / |x|^p$: the observer's pair when
/// $p_1 + q_1 = 2$, as in the paper's (4.5), $47/51 + 55/51$. Each factor of the product is at
/// most $|x|^{2-p}$'s size, so it overflows or underflows only where that does.
#[inline]
pub fn sig_pair_reflected<F: Real>(x: F, p: F) -> (F, F) {
    if x == F::zero() {
        return (F::zero(), F::zero());
    }
    let a = x.abs();
    let ap = (p * a.ln()).exp();
    (ap.copysign(x), (a * (a / ap)).copysign(x))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn zero_maps_to_zero_for_every_power() {
        for a in [0.0, 0.5, 47.0 / 51.0, 1.0, 55.0 / 51.0, 3.0] {
            assert_eq!(sig(0.0_f64, a), 0.0);
            assert_eq!(sig_pair(0.0_f64, a, a + 1.0), (0.0, 0.0));
            assert_eq!(sig_pair_reflected(0.0_f64, a), (0.0, 0.0));
        }
    }

    #[test]
    fn power_zero_is_sign() {
        assert_eq!(sig(-3.0_f64, 0.0), -1.0);
        assert_eq!(sig(1e-300_f64, 0.0), 1.0);
    }

    #[test]
    fn odd_root_of_negative() {
        // (-8)^(1/3) as the real cube root.
        assert!((sig(-8.0_f64, 1.0 / 3.0) + 2.0).abs() < 1e-14);
    }

    proptest! {
        #[test]
        fn odd(x in -1e6f64..1e6, a in 0.0f64..3.0) {
            prop_assert_eq!(sig(-x, a), -sig(x, a));
        }

        #[test]
        fn monotone(x in -1e3f64..1e3, dx in 1e-9f64..1e3, a in 0.0f64..3.0) {
            prop_assert!(sig(x + dx, a) >= sig(x, a));
        }

        #[test]
        fn pair_matches_single(x in -1e3f64..1e3, p in 0.01f64..1.0, q in 1.0f64..3.0) {
            let (sp, sq) = sig_pair(x, p, q);
            let tol = |v: f64| 1e-12 * (1.0 + v.abs());
            prop_assert!((sp - sig(x, p)).abs() <= tol(sp));
            prop_assert!((sq - sig(x, q)).abs() <= tol(sq));
        }

        #[test]
        fn reflected_pair_matches_two_sigs(x in -1e3f64..1e3, p in 0.01f64..1.0, scale in -200i32..200) {
            let x = x * 10f64.powi(scale);
            let (sp, sq) = sig_pair_reflected(x, p);
            let q = 2.0 - p;
            // Relative, where the exact value is a normal number: |x|^a is exp(a ln|x|), so
            // each side carries a relative rounding error of about ε·|a ln|x|| (ε = 2^-52),
            // which at |x| = 1e200 is some 1e-13; a few of those bound their difference.
            let close = |a: f64, b: f64, power: f64| {
                let bound = 8.0 * f64::EPSILON * (1.0 + (power * x.abs().ln()).abs());
                !b.is_normal() || (a - b).abs() <= bound * b.abs()
            };
            prop_assert!(close(sp, sig(x, p), p), "{} vs {}", sp, sig(x, p));
            prop_assert!(close(sq, sig(x, q), q), "{} vs {}", sq, sig(x, q));
            prop_assert_eq!(sig_pair_reflected(-x, p), (-sp, -sq));
        }
    }
}
