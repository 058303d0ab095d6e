//! A chain of integrators of any order with a caller-supplied $f(t, \xi)$.

use super::Plant;

/// A drift $f(t, \xi)$ given as a closure.
pub type DriftFn = Box<dyn Fn(f64, &[f64]) -> f64 + Send + Sync>;

/// $\dot\xi_i = \xi_{i+1}$, $\dot\xi_n = f(t, \xi) + u_\mu + d$ with $f$ given as a closure.
pub struct IntegratorChain {
    order: usize,
    f: DriftFn,
}

impl IntegratorChain {
    /// A chain of order `order >= 1` with drift `f(t, ξ)`.
    pub fn new(order: usize, f: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static) -> Self {
        Self {
            order,
            f: Box::new(f),
        }
    }
}

impl core::fmt::Debug for IntegratorChain {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("IntegratorChain")
            .field("order", &self.order)
            .finish_non_exhaustive()
    }
}

impl Plant for IntegratorChain {
    fn order(&self) -> usize {
        self.order
    }

    #[inline]
    fn drift(&self, t: f64, x: &[f64]) -> f64 {
        (self.f)(t, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::OneLinkManipulator;

    #[test]
    fn closure_drift_reproduces_the_manipulator() {
        let chain = IntegratorChain::new(2, |_t, x| -2.0 * x[1] - 10.0 * crate::trig::sin(x[0]));
        let p = OneLinkManipulator::paper();
        for x in [[0.1, 0.2], [-3.0, 4.0]] {
            assert_eq!(chain.drift(1.0, &x), p.drift(1.0, &x));
        }
        assert_eq!(chain.order(), 2);
    }
}
