//! A built-in third-order example: a damped chain with a bounded, state-coupled nonlinearity.
//!
//! $$f(\xi) = -a_1\sin\xi_1 - a_2\xi_2 - a_3\xi_3 + b\cos(\xi_1\xi_2)$$
//!
//! It shows the proposed controller at $n = 3$: two command filters, $s_1, s_2, s_3$.

use super::Plant;
use crate::trig;

/// The third-order example.
///
/// | symbol | field | default |
/// |---|---|---|
/// | $a_1$ | `a1` | 2 |
/// | $a_2$ | `a2` | 3 |
/// | $a_3$ | `a3` | 1 |
/// | $b$ | `b` | 0.5 |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThirdOrderExample {
    /// $a_1$.
    pub a1: f64,
    /// $a_2$.
    pub a2: f64,
    /// $a_3$.
    pub a3: f64,
    /// $b$.
    pub b: f64,
}

impl Default for ThirdOrderExample {
    fn default() -> Self {
        Self {
            a1: 2.0,
            a2: 3.0,
            a3: 1.0,
            b: 0.5,
        }
    }
}

impl Plant for ThirdOrderExample {
    fn order(&self) -> usize {
        3
    }

    #[inline]
    fn drift(&self, _t: f64, x: &[f64]) -> f64 {
        -self.a1 * trig::sin(x[0]) - self.a2 * x[1] - self.a3 * x[2]
            + self.b * trig::cos(x[0] * x[1])
    }
}
