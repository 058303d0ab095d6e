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
//!
//! The loops ([`closed_loop`](crate::closed_loop), [`sampled`](crate::sampled)) drive a
//! [`Dynamics`]: every [`Plant`] is one, as the chain (2.1) with its $f$. A model whose
//! equations ppctl does not see, such as a plant FMU, implements [`Dynamics`] itself: its
//! $\dot\xi$ for a given $u_\mu$ and $d$, no $f$, and, for a co-simulation model, its own step
//! over a hold interval.

mod chain;
mod expression;
mod one_link;
mod third_order;

pub use chain::IntegratorChain;
pub use expression::eval_tx;
pub use expression::ExpressionPlant;
pub use one_link::OneLinkManipulator;
pub use third_order::ThirdOrderExample;

use crate::error::check_terms;
use crate::SimError;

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

/// A plant as the loops drive it: $\dot\xi = F(t, \xi, u_\mu, d)$ with $\xi \in \mathbb R^n$.
///
/// For a [`Plant`] (the blanket implementation), $F$ is the chain (2.1) and $f$ is known.
pub trait Dynamics {
    /// The order $n$: the number of states $\xi_1 \dots \xi_n$ the controller measures.
    fn order(&self) -> usize;

    /// $f(t, \xi)$ of (2.1) where the plant knows it, recorded as `f` and used for
    /// $\bar f = f + d + u_\mu - m\mu$; `None` for a model whose equations are not seen (the
    /// columns `f` and `fbar` are then absent).
    fn known_drift(&self, t: f64, x: &[f64]) -> Option<f64>;

    /// $\dot\xi$ into `dx` at $(t, \xi)$ with actuator output `u` and disturbance `d`,
    /// refusing a non-finite term by name before it spreads into the state.
    fn derivatives(
        &mut self,
        t: f64,
        x: &[f64],
        u: f64,
        d: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError>;

    /// Whether the plant advances itself over a hold interval ([`advance`](Self::advance)),
    /// as a co-simulation model does: it then runs only in the sampled loop.
    fn steps_itself(&self) -> bool {
        false
    }

    /// For a plant that [`steps_itself`](Self::steps_itself): $\xi$ from $t$ to $t + h$ with
    /// `u` and `d` held, in place. The others are integrated from
    /// [`derivatives`](Self::derivatives) and never called here.
    fn advance(&mut self, t: f64, h: f64, x: &mut [f64], u: f64, d: f64) -> Result<(), SimError> {
        let _ = (h, x, u, d);
        Err(SimError::PlantModel {
            t,
            message: "this plant does not step itself: integrate its derivatives".into(),
        })
    }
}

impl<P: Plant> Dynamics for P {
    fn order(&self) -> usize {
        Plant::order(self)
    }

    #[inline]
    fn known_drift(&self, t: f64, x: &[f64]) -> Option<f64> {
        Some(self.drift(t, x))
    }

    /// $\dot\xi_i = \xi_{i+1}$, $\dot\xi_n = f + u_\mu + d$.
    #[inline]
    fn derivatives(
        &mut self,
        t: f64,
        x: &[f64],
        u: f64,
        d: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        let n = x.len();
        let f = self.drift(t, x);
        check_terms(t, [("f", f), ("d", d), ("u", u)])?;
        dx[..n - 1].copy_from_slice(&x[1..]);
        dx[n - 1] = f + u + d;
        Ok(())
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
            AnyPlant::OneLink(p) => Plant::order(p),
            AnyPlant::ThirdOrder(p) => Plant::order(p),
            AnyPlant::Expression(p) => Plant::order(p),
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
