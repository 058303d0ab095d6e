//! The one-link manipulator of Section 4, (4.1)–(4.2).
//!
//! $$J\ddot\xi + B\dot\xi + MGq\sin\xi = u_\mu + d
//! \quad\Rightarrow\quad f(\xi) = -\frac{B}{J}\xi_2 - \frac{MGq}{J}\sin\xi_1$$
//!
//! As in (4.2), the input enters $\dot\xi_2$ with unit gain (the paper's $J = 1$).

use super::Plant;
use crate::trig;

/// The one-link manipulator (4.1).
///
/// | symbol | field | Section 4 |
/// |---|---|---|
/// | $J$ | `inertia` | 1 |
/// | $B$ | `damping` | 2 |
/// | $M$ | `mass` | 1 |
/// | $G$ | `gravity` | 10 |
/// | $q$ | `length` | 1 |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneLinkManipulator {
    /// $J$.
    pub inertia: f64,
    /// $B$.
    pub damping: f64,
    /// $M$.
    pub mass: f64,
    /// $G$.
    pub gravity: f64,
    /// $q$.
    pub length: f64,
}

impl OneLinkManipulator {
    /// The paper's values: $J = 1$, $M = 1$, $B = 2$, $G = 10$, $q = 1$.
    pub fn paper() -> Self {
        Self {
            inertia: 1.0,
            damping: 2.0,
            mass: 1.0,
            gravity: 10.0,
            length: 1.0,
        }
    }
}

impl Plant for OneLinkManipulator {
    fn order(&self) -> usize {
        2
    }

    #[inline(always)]
    fn drift(&self, _t: f64, x: &[f64]) -> f64 {
        // One division, not two: (−B ξ₂ − MGq sin ξ₁)/J.
        (-self.damping * x[1] - self.mass * self.gravity * self.length * trig::sin(x[0]))
            / self.inertia
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_4_2() {
        let p = OneLinkManipulator::paper();
        let x = [0.7, -1.3];
        assert_eq!(p.drift(0.0, &x), -2.0 * x[1] - 10.0 * trig::sin(x[0]));
        assert_eq!(p.order(), 2);
    }
}
