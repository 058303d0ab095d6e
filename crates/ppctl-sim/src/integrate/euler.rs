//! Explicit Euler, the first-order fixed-step method.
//!
//! $$y_{n+1} = y_n + h F(t_n, y_n)$$
//!
//! Butcher tableau: $c_1 = 0$, $b_1 = 1$. Local error $O(h^2)$, global error $O(h)$.

use super::{FixedStep, OdeSystem};
use crate::SimError;

/// Explicit Euler stepper; owns its one work buffer ($F(t_n, y_n)$). It steps through
/// [`FixedStep::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Euler {
    dy: Vec<f64>,
}

impl Euler {
    /// A stepper for systems of dimension `dim`; allocates its work buffer here, once.
    pub fn new(dim: usize) -> Self {
        Self { dy: vec![0.0; dim] }
    }

    /// Dimension this stepper was built for.
    pub fn dim(&self) -> usize {
        self.dy.len()
    }
}

impl FixedStep for Euler {
    const RHS_EVALS: usize = 1;

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<(), SimError> {
        assert_eq!(y.len(), self.dim(), "state length vs stepper dimension");
        sys.rhs(t, y, &mut self.dy)?;
        for (yi, &fi) in y.iter_mut().zip(&self.dy) {
            *yi += h * fi;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::test_problems::{self, observed_order, Fault};
    use crate::integrate::Method;

    #[test]
    fn one_step_is_y_plus_h_f() {
        let mut p = test_problems::exponential_decay();
        let mut y = [2.0];
        Euler::new(1).step(&mut p, 0.0, &mut y, 0.1).unwrap();
        assert_eq!(y, [2.0 - 0.1 * 2.0]);
    }

    #[test]
    fn observed_order_is_one_on_every_problem() {
        let dts = [1e-2, 5e-3, 2.5e-3, 1.25e-3];
        for p in test_problems::smooth() {
            let order = observed_order(&p, &dts, |dt| Method::Euler { dt });
            eprintln!("euler order on {}: {order:.4}", p.name);
            assert!((order - 1.0).abs() < 0.2, "{}: order {order}", p.name);
        }
    }

    #[test]
    fn error_is_on_the_rhs_and_leaves_y_unchanged() {
        let mut p = test_problems::exponential_decay().with_fault(Fault::ErrorAfter(0.0));
        let mut y = [1.0];
        let r = Euler::new(1).step(&mut p, 0.5, &mut y, 0.1);
        assert_eq!(r, Err(test_problems::rhs_failure(0.5)));
        assert_eq!(y, [1.0]);
    }
}
