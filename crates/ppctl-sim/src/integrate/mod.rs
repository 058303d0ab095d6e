//! Integrators for the whole closed-loop state: explicit Euler, classical RK4 (fixed step) and
//! adaptive Dormand–Prince 5(4) with dense output.
//!
//! All of them advance an [`OdeSystem`] $\dot y = F(t, y)$ from `t0` to `t_end` and hand the
//! state to a callback at the sample times $t_0 + k\,\Delta_s$ (exactly: fixed-step methods need
//! $\Delta_s$ to be a whole number of steps, Dormand–Prince interpolates). Work buffers are
//! allocated once, when the stepper is built; a step allocates nothing.

use crate::SimError;

/// A system $\dot y = F(t, y)$ of fixed dimension.
pub trait OdeSystem {
    /// Dimension of $y$.
    fn dim(&self) -> usize;
    /// Writes $F(t, y)$ into `dy`. An error aborts integration (or, for an adaptive method,
    /// first makes it retry with a smaller step).
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError>;
}

/// Which integrator, with its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Explicit Euler with step `dt` (order 1).
    Euler {
        /// Step size.
        dt: f64,
    },
    /// Classical fourth-order Runge–Kutta with step `dt`.
    Rk4 {
        /// Step size.
        dt: f64,
    },
    /// Dormand–Prince 5(4) with error control and dense output.
    Dopri5(Dopri5Settings),
}

/// Settings of the adaptive Dormand–Prince integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dopri5Settings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Initial step; `None` chooses one (Hairer's heuristic).
    pub h0: Option<f64>,
    /// Largest step allowed.
    pub h_max: f64,
    /// Smallest step allowed before giving up with [`SimError::StepSizeTooSmall`].
    pub h_min: f64,
    /// Most steps (accepted and rejected) before [`SimError::TooManySteps`].
    pub max_steps: usize,
}

impl Default for Dopri5Settings {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            h0: None,
            h_max: f64::INFINITY,
            h_min: 1e-12,
            max_steps: 10_000_000,
        }
    }
}

/// Counts of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}
