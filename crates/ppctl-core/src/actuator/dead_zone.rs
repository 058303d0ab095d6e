//! The actuator dead-zone (2.2) and its decomposition $u_\mu = m\mu + \Delta\mu$ (2.3)–(2.4).
//!
//! $$u_\mu = \begin{cases} m(\mu - b_r) & \mu \ge b_r\\ 0 & -b_l < \mu < b_r\\ m(\mu + b_l) & \mu \le -b_l\end{cases}
//! \qquad \Delta\mu = \begin{cases} -m b_r & \mu \ge b_r\\ -m\mu & -b_l < \mu < b_r\\ m b_l & \mu \le -b_l\end{cases}$$
//!
//! (The printed (2.2) lost the sign of the third case; `docs/method.md` §10.)

use super::Actuator;
use crate::error::positive;
use crate::{CoreError, Real, Requirement};

/// An asymmetric dead-zone with slope $m$ and breakpoints $b_r = \bar\mu \ge 0$, $b_l = \underline\mu \ge 0$.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $m$ | `slope` | (2.2) |
/// | $\bar\mu$ | `right` | (2.2) |
/// | $\underline\mu$ | `left` | (2.2) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadZone<F> {
    slope: F,
    right: F,
    left: F,
}

impl<F: Real> DeadZone<F> {
    /// A dead-zone $[-b_l, b_r]$ with slope $m > 0$ outside it.
    pub fn new(slope: F, right: F, left: F) -> Result<Self, CoreError> {
        positive("m", None, slope)?;
        for (name, v) in [("b_r", right), ("b_l", left)] {
            if !(v.is_finite() && v >= F::zero()) {
                return Err(CoreError::InvalidParameter {
                    name,
                    index: None,
                    value: v.as_f64(),
                    requirement: Requirement::NonNegative,
                });
            }
        }
        Ok(Self { slope, right, left })
    }

    /// The slope $m$ (known to the controller).
    pub fn slope(&self) -> F {
        self.slope
    }

    /// $(u_\mu, \Delta\mu)$ with $u_\mu = m\mu + \Delta\mu$ as (2.3)–(2.4) split it. $u_\mu$ is
    /// computed as that sum, so the decomposition holds exactly in floating point too (and the
    /// output is exactly 0 inside the zone).
    #[inline]
    pub fn decompose(&self, mu: F) -> (F, F) {
        let m = self.slope;
        let delta = if mu >= self.right {
            -m * self.right
        } else if mu <= -self.left {
            m * self.left
        } else {
            -m * mu
        };
        (m * mu + delta, delta)
    }
}

impl<F: Real> Actuator<F> for DeadZone<F> {
    #[inline]
    fn output(&self, mu: F) -> F {
        self.decompose(mu).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn three_cases_of_the_paper() {
        let dz = DeadZone::new(5.0, 6.0, 6.0).unwrap();
        assert_eq!(dz.output(10.0), 20.0);
        assert_eq!(dz.output(6.0), 0.0);
        assert_eq!(dz.output(3.0), 0.0);
        assert_eq!(dz.output(-6.0), 0.0);
        assert_eq!(dz.output(-10.0), -20.0);
        let asym = DeadZone::new(2.0, 1.0, 3.0).unwrap();
        assert_eq!(asym.output(-2.9), 0.0);
        assert_eq!(asym.output(-4.0), -2.0);
        assert_eq!(asym.output(1.5), 1.0);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(DeadZone::new(0.0, 1.0, 1.0).is_err());
        assert!(DeadZone::new(1.0, -1.0, 1.0).is_err());
        assert!(DeadZone::new(1.0, 1.0, f64::NAN).is_err());
    }

    proptest! {
        #[test]
        fn decomposition_holds(mu in -100.0f64..100.0, m in 0.1f64..10.0, br in 0.0f64..10.0, bl in 0.0f64..10.0) {
            let dz = DeadZone::new(m, br, bl).unwrap();
            let (u, delta) = dz.decompose(mu);
            // (2.3), exactly.
            prop_assert_eq!(u, m * mu + delta);
            // And it is the dead-zone (2.2), to rounding.
            let direct = if mu >= br { m * (mu - br) } else if mu <= -bl { m * (mu + bl) } else { 0.0 };
            prop_assert!((u - direct).abs() <= 1e-12 * (1.0 + (m * mu).abs()));
            prop_assert!(delta.abs() <= m * br.max(bl) + 1e-12);
        }

        #[test]
        fn monotone(mu in -100.0f64..100.0, dmu in 0.0f64..10.0) {
            let dz = DeadZone::new(5.0, 6.0, 2.0).unwrap();
            prop_assert!(dz.output(mu + dmu) >= dz.output(mu));
        }
    }
}
