//! A chain of integrators whose drift $f(t, x_1..x_n)$ is a user expression.

use super::Plant;
use crate::expr::Expr;
use ppctl_core::controller::MAX_ORDER;

/// $\dot\xi_n = f(t, \xi) + u_\mu + d$ with $f$ parsed from text over the variables
/// `t, x1, …, xn`.
#[derive(Debug, Clone)]
pub struct ExpressionPlant {
    order: usize,
    f: Expr,
}

impl ExpressionPlant {
    /// A chain of order $n \le$ [`MAX_ORDER`] with drift `f` over `t, x1..xn`
    /// (use [`ExpressionPlant::variables`] to parse it).
    pub fn new(order: usize, f: Expr) -> Self {
        assert!(order <= MAX_ORDER, "order {order} exceeds {MAX_ORDER}");
        Self { order, f }
    }

    /// The variable names of an order-`n` drift: `t, x1, …, xn`.
    pub fn variables(order: usize) -> Vec<String> {
        std::iter::once("t".to_string())
            .chain((1..=order).map(|i| format!("x{i}")))
            .collect()
    }
}

/// Evaluates an expression over `[t, x1..xn]` without allocating.
#[inline]
pub fn eval_tx(e: &Expr, t: f64, x: &[f64]) -> f64 {
    let mut args = [0.0; MAX_ORDER + 1];
    args[0] = t;
    args[1..=x.len()].copy_from_slice(x);
    e.eval(&args[..=x.len()])
}

impl Plant for ExpressionPlant {
    fn order(&self) -> usize {
        self.order
    }

    #[inline]
    fn drift(&self, t: f64, x: &[f64]) -> f64 {
        eval_tx(&self.f, t, x)
    }
}
