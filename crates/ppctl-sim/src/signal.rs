//! Signals of the closed loop that the plant does not own: the reference $\xi_d(t)$ with
//! $\dot\xi_d(t)$, and the external disturbance $d(t, \xi)$.

use crate::expr::Expr;
use crate::trig;
use ppctl_core::controller::Reference;

/// A reference trajectory and its derivative.
pub trait ReferenceSignal {
    /// $\xi_d(t)$ and $\dot\xi_d(t)$.
    fn reference(&self, t: f64) -> Reference<f64>;
}

/// An external disturbance $d(t, \xi)$ entering $\dot\xi_n$.
pub trait Disturbance {
    /// $d(t, \xi)$.
    fn value(&self, t: f64, x: &[f64]) -> f64;
    /// Whether $d$ depends on $t$ only (then it can be evaluated once per distinct time).
    fn depends_on_state(&self) -> bool {
        true
    }
}

/// $\xi_d = A\sin(\omega t + \phi) + c$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// $A$.
    pub amplitude: f64,
    /// $\omega$ (rad/s).
    pub omega: f64,
    /// $\phi$ (rad).
    pub phase: f64,
    /// $c$.
    pub offset: f64,
}

impl Sinusoid {
    /// $A\sin(\omega t)$.
    pub fn new(amplitude: f64, omega: f64) -> Self {
        Self {
            amplitude,
            omega,
            phase: 0.0,
            offset: 0.0,
        }
    }

    /// Its value at `t`.
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.amplitude * trig::sin(self.omega * t + self.phase) + self.offset
    }
}

impl ReferenceSignal for Sinusoid {
    #[inline]
    fn reference(&self, t: f64) -> Reference<f64> {
        let (s, c) = trig::sin_cos(self.omega * t + self.phase);
        Reference {
            yd: self.amplitude * s + self.offset,
            yd_dot: self.amplitude * self.omega * c,
        }
    }
}

impl Disturbance for Sinusoid {
    #[inline]
    fn value(&self, t: f64, _x: &[f64]) -> f64 {
        self.at(t)
    }
    fn depends_on_state(&self) -> bool {
        false
    }
}

/// No disturbance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoDisturbance;

impl Disturbance for NoDisturbance {
    fn value(&self, _t: f64, _x: &[f64]) -> f64 {
        0.0
    }
    fn depends_on_state(&self) -> bool {
        false
    }
}

impl<D: Disturbance + ?Sized> Disturbance for Box<D> {
    fn value(&self, t: f64, x: &[f64]) -> f64 {
        (**self).value(t, x)
    }
    fn depends_on_state(&self) -> bool {
        (**self).depends_on_state()
    }
}

impl<R: ReferenceSignal + ?Sized> ReferenceSignal for Box<R> {
    fn reference(&self, t: f64) -> Reference<f64> {
        (**self).reference(t)
    }
}

/// A reference $\xi_d(t)$ given as an expression of `t`; $\dot\xi_d$ is its symbolic derivative.
#[derive(Debug, Clone)]
pub struct ExpressionReference {
    yd: Expr,
    yd_dot: Expr,
}

impl ExpressionReference {
    /// From $\xi_d$ and its derivative, both over the single variable `t`.
    pub fn new(yd: Expr, yd_dot: Expr) -> Self {
        Self { yd, yd_dot }
    }
}

impl ReferenceSignal for ExpressionReference {
    #[inline]
    fn reference(&self, t: f64) -> Reference<f64> {
        Reference {
            yd: self.yd.eval(&[t]),
            yd_dot: self.yd_dot.eval(&[t]),
        }
    }
}

/// A disturbance $d(t, x_1..x_n)$ given as an expression.
#[derive(Debug, Clone)]
pub struct ExpressionDisturbance {
    d: Expr,
    uses_state: bool,
}

impl ExpressionDisturbance {
    /// From an expression over `t, x1..xn`.
    pub fn new(d: Expr) -> Self {
        let uses_state = d.vars().iter().any(|v| v != "t" && d.uses(v));
        Self { d, uses_state }
    }
}

impl Disturbance for ExpressionDisturbance {
    #[inline]
    fn value(&self, t: f64, x: &[f64]) -> f64 {
        crate::plant::eval_tx(&self.d, t, x)
    }
    fn depends_on_state(&self) -> bool {
        self.uses_state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sinusoid_derivative_matches_finite_difference() {
        let s = Sinusoid {
            amplitude: 1.5,
            omega: 2.0,
            phase: 0.3,
            offset: -0.2,
        };
        for t in [0.0, 0.7, 3.1] {
            let h = 1e-6;
            let fd = (s.at(t + h) - s.at(t - h)) / (2.0 * h);
            assert!((s.reference(t).yd_dot - fd).abs() < 1e-8);
            assert_eq!(s.reference(t).yd, s.at(t));
        }
    }
}
