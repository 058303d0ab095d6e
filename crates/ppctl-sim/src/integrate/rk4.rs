//! The classical fourth-order Runge–Kutta method, fixed step.
//!
//! $$k_1 = F(t_n, y_n),\quad k_2 = F(t_n + \tfrac h2, y_n + \tfrac h2 k_1),\quad
//! k_3 = F(t_n + \tfrac h2, y_n + \tfrac h2 k_2),\quad k_4 = F(t_n + h, y_n + h k_3)$$
//! $$y_{n+1} = y_n + \tfrac h6 (k_1 + 2k_2 + 2k_3 + k_4)$$
//!
//! Butcher tableau (Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.1.2, left); rows are
//! $a_{ij}$, the last row $b_j$:
//!
//! | $c_i$ | $j = 1$ | $j = 2$ | $j = 3$ | $j = 4$ |
//! |---|---|---|---|---|
//! | $0$ | | | | |
//! | $\frac12$ | $\frac12$ | | | |
//! | $\frac12$ | $0$ | $\frac12$ | | |
//! | $1$ | $0$ | $0$ | $1$ | |
//! | $b_j$ | $\frac16$ | $\frac13$ | $\frac13$ | $\frac16$ |
//!
//! Global error $O(h^4)$.

use super::{axpy, FixedStep, OdeSystem};
use crate::SimError;

/// Classical RK4 stepper; owns its four stage buffers and one stage state. It steps through
/// [`FixedStep::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// A stepper for systems of dimension `dim`; allocates its work buffers here, once.
    pub fn new(dim: usize) -> Self {
        Self {
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            stage: vec![0.0; dim],
        }
    }

    /// Dimension this stepper was built for.
    pub fn dim(&self) -> usize {
        self.k1.len()
    }
}

impl FixedStep for Rk4 {
    const RHS_EVALS: usize = 4;

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<(), SimError> {
        assert_eq!(y.len(), self.dim(), "state length vs stepper dimension");
        let n = y.len();
        let Self {
            k1,
            k2,
            k3,
            k4,
            stage,
        } = self;
        // Cut to one length up front: the loops below need no bounds checks.
        let (y, k1, k2, k3, k4, stage) = (
            &mut y[..n],
            &mut k1[..n],
            &mut k2[..n],
            &mut k3[..n],
            &mut k4[..n],
            &mut stage[..n],
        );
        let half = 0.5 * h;
        sys.rhs(t, y, k1)?;
        axpy(stage, y, half, k1);
        sys.rhs(t + half, stage, k2)?;
        axpy(stage, y, half, k2);
        sys.rhs(t + half, stage, k3)?;
        axpy(stage, y, h, k3);
        sys.rhs(t + h, stage, k4)?;
        let sixth = h / 6.0;
        for i in 0..n {
            y[i] += sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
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
    fn one_step_matches_the_taylor_polynomial_on_linear_decay() {
        // For y' = -y one RK4 step multiplies by 1 - h + h²/2 - h³/6 + h⁴/24 exactly.
        let mut p = test_problems::exponential_decay();
        let h: f64 = 0.1;
        let mut y = [1.0];
        Rk4::new(1).step(&mut p, 0.0, &mut y, h).unwrap();
        let taylor = 1.0 - h + h * h / 2.0 - h.powi(3) / 6.0 + h.powi(4) / 24.0;
        assert!((y[0] - taylor).abs() < 1e-15);
    }

    #[test]
    fn observed_order_is_four_on_every_problem() {
        let dts = [0.1, 0.05, 0.025, 0.0125];
        for p in test_problems::smooth() {
            let order = observed_order(&p, &dts, |dt| Method::Rk4 { dt });
            eprintln!("rk4 order on {}: {order:.4}", p.name);
            assert!((order - 4.0).abs() < 0.2, "{}: order {order}", p.name);
        }
    }

    #[test]
    fn error_on_a_later_stage_leaves_y_unchanged() {
        // Fails for t > 0.58: only the last stage, at t + h, of a step from 0.5 hits it.
        let mut p = test_problems::exponential_decay().with_fault(Fault::ErrorAfter(0.58));
        let mut y = [1.0];
        let r = Rk4::new(1).step(&mut p, 0.5, &mut y, 0.1);
        assert_eq!(r, Err(test_problems::rhs_failure(0.5 + 0.1)));
        assert_eq!(y, [1.0]);
    }
}
