//! Plants of the form (2.1): $\dot\xi_i = \xi_{i+1}$ ($i < n$), $\dot\xi_n = f(t, \xi) + u_\mu + d(t, \xi)$.
//!
//! A [`Plant`] supplies the order $n$ and the unknown nonlinearity $f$; the disturbance $d$
//! and the actuator are separate pieces of the closed loop.
//!
//! | type | system |
//! |---|---|
//! | [`OneLinkManipulator`] | (4.1)–(4.2), Section 4 |
//! | [`IntegratorChain`] | any order, $f$ supplied by the caller |
//! | [`ThirdOrderExample`] | a built-in third-order chain with a bounded nonlinearity |
//! | [`ExpressionPlant`] | any order, $f$ an expression from a scenario file |
//! | [`AnyPlant`] | one of the above, chosen at run time |

mod chain;
mod expression;
mod one_link;
mod third_order;

pub use chain::IntegratorChain;
pub use expression::eval_tx;
pub use expression::ExpressionPlant;
pub use one_link::OneLinkManipulator;
pub use third_order::ThirdOrderExample;

/// A chain of integrators with an unknown drift $f(t, \xi)$ in its last equation.
pub trait Plant {
    /// The order $n$.
    fn order(&self) -> usize;
    /// $f(t, \xi)$ of (2.1).
    fn drift(&self, t: f64, x: &[f64]) -> f64;
}

impl<P: Plant + ?Sized> Plant for Box<P> {
    fn order(&self) -> usize {
        (**self).order()
    }
    fn drift(&self, t: f64, x: &[f64]) -> f64 {
        (**self).drift(t, x)
    }
}

/// Any plant, chosen at run time (a scenario file names one).
#[derive(Debug, Clone)]
pub enum AnyPlant {
    /// (4.1).
    OneLink(OneLinkManipulator),
    /// The third-order example.
    ThirdOrder(ThirdOrderExample),
    /// $f$ from an expression.
    Expression(ExpressionPlant),
}

impl Plant for AnyPlant {
    fn order(&self) -> usize {
        match self {
            AnyPlant::OneLink(p) => p.order(),
            AnyPlant::ThirdOrder(p) => p.order(),
            AnyPlant::Expression(p) => p.order(),
        }
    }

    #[inline]
    fn drift(&self, t: f64, x: &[f64]) -> f64 {
        match self {
            AnyPlant::OneLink(p) => p.drift(t, x),
            AnyPlant::ThirdOrder(p) => p.drift(t, x),
            AnyPlant::Expression(p) => p.drift(t, x),
        }
    }
}
