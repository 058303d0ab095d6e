//! The simulator's error type, wrapping the core's.

use ppctl_core::{CoreError, Time};

/// What can stop a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The controller refused (funnel violated, non-finite input, …).
    #[error(transparent)]
    Core(#[from] CoreError),
    /// The closed-loop state became NaN or infinite.
    #[error("non-finite state at t = {}: {name} = {value}", Time(*.t))]
    NonFiniteState {
        /// Time of the step that produced it.
        t: f64,
        /// Name of the state entry (`x1`, `zeta1`, `w`, `theta3`, …).
        name: String,
        /// The value.
        value: f64,
    },
    /// The adaptive step size fell below its minimum.
    #[error("step size {h} fell below the minimum {h_min} at t = {}", Time(*.t))]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// Step size attempted.
        h: f64,
        /// The minimum allowed.
        h_min: f64,
    },
    /// The adaptive integrator took more steps than allowed.
    #[error("step limit of {max_steps} reached at t = {}", Time(*.t))]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// A plant state, the control or the tracking error passed the run's divergence bound
    /// ([`RunSettings::divergence_bound`](crate::closed_loop::RunSettings::divergence_bound)):
    /// the loop diverged, and going on would only grow the numbers.
    #[error("diverged at t = {}: {name} = {value:.4e} passed the divergence bound ±{bound:e}", Time(*.t))]
    Diverged {
        /// The recorded sample where it did.
        t: f64,
        /// The signal (`x1..xn`, `e`, `mu`, `u`).
        name: String,
        /// Its value.
        value: f64,
        /// The bound it passed.
        bound: f64,
    },
    /// The run was asked to end before its end ([`Stop`](crate::closed_loop::Stop)): past its
    /// deadline, or cancelled by another thread.
    #[error("cut at t = {}: {why}", Time(*.t))]
    Interrupted {
        /// The recorded sample it was cut at.
        t: f64,
        /// Why: the time limit, or a cancellation.
        why: &'static str,
    },
    /// A plant model of its own (an FMU) failed in a call, with what it said.
    #[error("the plant model failed at t = {}: {message}", Time(*.t))]
    PlantModel {
        /// Time of the call.
        t: f64,
        /// The call, its status and the model's log.
        message: String,
    },
    /// A plant that advances itself over a hold interval (a co-simulation model) was given to
    /// the continuous loop.
    #[error("the plant steps itself (a co-simulation model): it runs only in the sampled loop, at a controller rate")]
    NeedsSampling,
    /// A simulation setting is out of range.
    #[error("invalid setting {name} = {value}: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        reason: &'static str,
    },
}

impl SimError {
    /// The time the error happened at, if it has one (a setting's error has none).
    pub fn time(&self) -> Option<f64> {
        match *self {
            SimError::Core(CoreError::FunnelViolated { t, .. })
            | SimError::Core(CoreError::NonFinite { t, .. })
            | SimError::NonFiniteState { t, .. }
            | SimError::StepSizeTooSmall { t, .. }
            | SimError::TooManySteps { t, .. }
            | SimError::Diverged { t, .. }
            | SimError::Interrupted { t, .. } => Some(t),
            _ => None,
        }
    }
}

/// [`SimError::NonFiniteState`] for the first non-finite of the named terms (`f`, `d`, `u`),
/// before its NaN spreads into the state: for a [`Dynamics`](crate::plant::Dynamics) of one's own.
pub fn check_terms<const N: usize>(
    t: f64,
    terms: [(&'static str, f64); N],
) -> Result<(), SimError> {
    match terms.iter().find(|(_, value)| !value.is_finite()) {
        None => Ok(()),
        Some(&(name, value)) => Err(SimError::NonFiniteState {
            t,
            name: name.into(),
            value,
        }),
    }
}
