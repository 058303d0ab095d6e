//! Actuator saturation $u_\mu = \min(\max(\mu, u_{min}), u_{max})$.

use super::Actuator;
use crate::{CoreError, Real, Requirement};

/// Saturation to $[u_{min}, u_{max}]$.
///
/// | symbol | field |
/// |---|---|
/// | $u_{min}$ | `min` |
/// | $u_{max}$ | `max` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation<F> {
    min: F,
    max: F,
}

impl<F: Real> Saturation<F> {
    /// Limits $u_{min} < u_{max}$, both finite.
    pub fn new(min: F, max: F) -> Result<Self, CoreError> {
        crate::error::finite("u_min", None, min)?;
        crate::error::finite("u_max", None, max)?;
        if !(min < max) {
            return Err(CoreError::InvalidParameter {
                name: "u_min",
                index: None,
                value: min.as_f64(),
                requirement: Requirement::LessThan("u_max"),
            });
        }
        Ok(Self { min, max })
    }
}

impl<F: Real> Actuator<F> for Saturation<F> {
    #[inline]
    fn output(&self, mu: F) -> F {
        mu.max(self.min).min(self.max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamps() {
        let s = Saturation::new(-2.0, 3.0).unwrap();
        assert_eq!(s.output(-5.0), -2.0);
        assert_eq!(s.output(1.0), 1.0);
        assert_eq!(s.output(7.0), 3.0);
        assert!(Saturation::new(1.0, 1.0).is_err());
    }
}
