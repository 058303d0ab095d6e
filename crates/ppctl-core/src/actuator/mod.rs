//! Actuator nonlinearities between the controller's $\mu$ and the plant's $u_\mu$: the
//! dead-zone (2.2)–(2.4) and saturation.

mod dead_zone;
mod saturation;

pub use dead_zone::DeadZone;
pub use saturation::Saturation;

use crate::Real;

/// A static actuator map $\mu \mapsto u_\mu$.
pub trait Actuator<F: Real> {
    /// The actuator output $u_\mu$ for the command $\mu$.
    fn output(&self, mu: F) -> F;
}

/// Any actuator, chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyActuator<F> {
    /// $u_\mu = \mu$.
    Ideal,
    /// (2.2).
    DeadZone(DeadZone<F>),
    /// $u_\mu = \operatorname{clamp}(\mu, u_{min}, u_{max})$.
    Saturation(Saturation<F>),
}

impl<F: Real> Actuator<F> for AnyActuator<F> {
    #[inline]
    fn output(&self, mu: F) -> F {
        match self {
            AnyActuator::Ideal => mu,
            AnyActuator::DeadZone(d) => d.output(mu),
            AnyActuator::Saturation(s) => s.output(mu),
        }
    }
}
