//! The first-order command filter (2.7): $\dot\zeta = -\tau(\zeta - \alpha)$, $\zeta(0) = \alpha(0)$.
//!
//! Used by the backstepping controllers (3.2), (3.5) to avoid differentiating the virtual
//! controls: $\dot\zeta$ stands in for $\dot\alpha$.

use crate::error::positive;
use crate::{CoreError, Real};

/// A first-order low-pass filter with bandwidth $\tau$.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $\tau$ | `tau` | (2.7), (3.2), (3.5) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstOrderFilter<F> {
    tau: F,
}

impl<F: Real> FirstOrderFilter<F> {
    /// A filter with $\tau > 0$.
    pub fn new(tau: F) -> Result<Self, CoreError> {
        Ok(Self {
            tau: positive("tau", None, tau)?,
        })
    }

    /// $\dot\zeta = -\tau(\zeta - \alpha)$.
    #[inline]
    pub fn rate(&self, zeta: F, alpha: F) -> F {
        -self.tau * (zeta - alpha)
    }

    /// The bandwidth $\tau$.
    pub fn tau(&self) -> F {
        self.tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_a_constant_exponentially() {
        // ζ(t) = α + (ζ0 - α) e^{-τt}; integrate with small Euler steps and compare.
        let f = FirstOrderFilter::new(20.0).unwrap();
        let (alpha, mut z, dt) = (1.5, 0.0, 1e-6);
        for _ in 0..100_000 {
            z += dt * f.rate(z, alpha);
        }
        let exact = alpha + (0.0 - alpha) * (-20.0 * 0.1_f64).exp();
        assert!((z - exact).abs() < 1e-5);
        assert_eq!(f.rate(alpha, alpha), 0.0);
        assert!(FirstOrderFilter::new(0.0).is_err());
    }
}
