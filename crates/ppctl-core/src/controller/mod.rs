//! Controllers: the proposed backstepping design (3.1)–(3.7) and Qiu et al.'s baseline (4.3).
//!
//! A controller's internal state (command filters, observer, fuzzy weights) lives in a slice
//! the caller owns, so the simulator integrates it together with the plant as one system;
//! [`Controller::evaluate`] gives $\mu$, the terms that made it, and the state's derivative.
//! [`Controller::step`] advances the internal state by one sampling interval for an
//! embedded loop.

mod proposed;
mod qiu;

pub use proposed::ProposedController;
pub use qiu::QiuController;

use crate::funnel::{Funnel, TransformedError};
use crate::{CoreError, Quantity, Real};

/// Highest plant order a controller supports (fixed so that nothing is allocated).
pub const MAX_ORDER: usize = crate::fuzzy::MAX_INPUTS;

/// The reference $\xi_d(t)$ and its derivative: all the controllers need of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference<F> {
    /// $\xi_d(t)$.
    pub yd: F,
    /// $\dot\xi_d(t)$.
    pub yd_dot: F,
}

/// The control and every term that made it, ready to record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput<F> {
    /// The dead-zone input $\mu$ (3.7) / (4.3).
    pub mu: F,
    /// $e$, the funnel bounds, $\nu$, $s_1$, $b$, $c$.
    pub error: TransformedError<F>,
    /// $s_1, \dots, s_n$ in `s[0..n]`.
    pub s: [F; MAX_ORDER],
    /// Virtual controls $\bar\xi_2, \dots, \bar\xi_n$ in `virtual_control[0..n-1]`.
    pub virtual_control: [F; MAX_ORDER],
    /// Filtered derivatives $\dot\zeta_1, \dots, \dot\zeta_{n-1}$ in `zeta_rate[0..n-1]`.
    pub zeta_rate: [F; MAX_ORDER],
    /// The estimate of the mixed disturbance $\bar f$: $\hat f$ (proposed) or $\hat\theta^T\varphi + \hat d$ (Qiu).
    pub fhat: F,
    /// $\hat\theta^T\varphi(\xi)$.
    pub theta_phi: F,
    /// The proposed observer's $\sigma = w - \xi_n$; `None` for Qiu's.
    pub sigma: Option<F>,
    /// Qiu's $\hat d$; `None` for the proposed method.
    pub dhat: Option<F>,
}

/// A feedback law $\mu = \kappa(t, \xi, \xi_d, \dot\xi_d, z)$ with internal state $z$.
pub trait Controller<F: Real> {
    /// Plant order $n$ it is built for.
    fn order(&self) -> usize;
    /// Length of the internal state $z$.
    fn state_len(&self) -> usize;
    /// The funnel the error must stay in.
    fn funnel(&self) -> &Funnel<F>;
    /// The actuator slope $m$ the law divides by.
    fn slope(&self) -> F;
    /// Writes $z(0)$: filters start on their inputs, so every $\dot\zeta(0) = 0$.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError>;
    /// $\mu$ with its terms, and $\dot z$ into `rate`.
    fn evaluate(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<ControlOutput<F>, CoreError>;

    /// A name for entry `index` of the internal state, as (symbol, subscript): `("zeta", Some(1))`
    /// for $\zeta_1$, `("w", None)` for $w$, `("theta", Some(3))` for $\hat\theta_3$.
    fn state_label(&self, index: usize) -> (&'static str, Option<usize>);

    /// One sampled-data step: evaluates at `t`, then advances `state` by `dt` (forward Euler,
    /// the controller's own dynamics only). `rate` is scratch of length [`state_len`](Self::state_len).
    fn step(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
        rate: &mut [F],
        dt: F,
    ) -> Result<ControlOutput<F>, CoreError> {
        let out = self.evaluate(t, x, r, state, rate)?;
        for (z, &dz) in state.iter_mut().zip(rate.iter()) {
            *z = *z + dt * dz;
        }
        Ok(out)
    }
}

/// Rejects a NaN or infinite entry, naming which.
pub(crate) fn check_finite<F: Real>(t: F, v: &[F], quantity: Quantity) -> Result<(), CoreError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite {
            t: t.as_f64(),
            quantity,
            index,
        }),
    }
}

/// Checks the sizes of the slices handed to a controller.
pub(crate) fn check_lengths<F: Real>(
    order: usize,
    state_len: usize,
    x: &[F],
    state: &[F],
    rate: Option<&[F]>,
) -> Result<(), CoreError> {
    if x.len() != order {
        return Err(CoreError::DimensionMismatch {
            what: "plant state",
            expected: order,
            found: x.len(),
        });
    }
    if state.len() != state_len {
        return Err(CoreError::DimensionMismatch {
            what: "controller state",
            expected: state_len,
            found: state.len(),
        });
    }
    if let Some(rate) = rate {
        if rate.len() != state_len {
            return Err(CoreError::DimensionMismatch {
                what: "controller state rate",
                expected: state_len,
                found: rate.len(),
            });
        }
    }
    Ok(())
}

/// Either controller, chosen at run time (a scenario file names one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyController<F> {
    /// (3.1)–(3.7).
    Proposed(ProposedController<F>),
    /// Qiu's (4.3).
    Qiu(QiuController<F>),
}

impl<F> From<ProposedController<F>> for AnyController<F> {
    fn from(c: ProposedController<F>) -> Self {
        AnyController::Proposed(c)
    }
}

impl<F> From<QiuController<F>> for AnyController<F> {
    fn from(c: QiuController<F>) -> Self {
        AnyController::Qiu(c)
    }
}

impl<F: Real> Controller<F> for AnyController<F> {
    fn order(&self) -> usize {
        match self {
            AnyController::Proposed(c) => c.order(),
            AnyController::Qiu(c) => c.order(),
        }
    }
    fn state_len(&self) -> usize {
        match self {
            AnyController::Proposed(c) => c.state_len(),
            AnyController::Qiu(c) => c.state_len(),
        }
    }
    fn funnel(&self) -> &Funnel<F> {
        match self {
            AnyController::Proposed(c) => c.funnel(),
            AnyController::Qiu(c) => c.funnel(),
        }
    }
    fn slope(&self) -> F {
        match self {
            AnyController::Proposed(c) => c.slope(),
            AnyController::Qiu(c) => c.slope(),
        }
    }
    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        match self {
            AnyController::Proposed(c) => c.state_label(index),
            AnyController::Qiu(c) => c.state_label(index),
        }
    }
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        match self {
            AnyController::Proposed(c) => c.initial_state(t, x, r, state),
            AnyController::Qiu(c) => c.initial_state(t, x, r, state),
        }
    }
    #[inline]
    fn evaluate(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<ControlOutput<F>, CoreError> {
        match self {
            AnyController::Proposed(c) => c.evaluate(t, x, r, state, rate),
            AnyController::Qiu(c) => c.evaluate(t, x, r, state, rate),
        }
    }
}
