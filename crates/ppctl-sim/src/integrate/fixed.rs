//! Fixed-step methods ([`Euler`](super::Euler), [`Rk4`](super::Rk4)) and the loop that advances
//! them over a span in equal steps.

use super::{check_finite, Advance, IntegrationStats, OdeSystem};
use crate::SimError;

/// A one-step method whose step size the caller chooses ([`Euler`](super::Euler),
/// [`Rk4`](super::Rk4)).
pub trait FixedStep {
    /// Right-hand-side evaluations per step.
    const RHS_EVALS: usize;

    /// Advances `y` in place from `t` to `t + h`, allocating nothing. On error (the right-hand
    /// side's, returned as is) `y` is unchanged.
    ///
    /// # Panics
    /// If `y` does not have the stepper's dimension.
    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<(), SimError>;
}

/// A fixed-step method with its step `dt` and its counts.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedGrid<M> {
    stepper: M,
    dt: f64,
    stats: IntegrationStats,
}

impl<M: FixedStep> FixedGrid<M> {
    /// `stepper` in steps of `dt` (which the caller has checked to be finite and $> 0$).
    pub fn new(stepper: M, dt: f64) -> Self {
        Self {
            stepper,
            dt,
            stats: IntegrationStats::default(),
        }
    }
}

impl<M: FixedStep> Advance for FixedGrid<M> {
    /// $N = \mathrm{round}((t_{end} - t)/dt)$ steps (at least one): step $i$ goes from
    /// $t_i = t + i \cdot dt$ to $t_{i+1}$ (and $t_N = t_{end}$), times from an integer
    /// counter, so they do not drift, and the end of one step is bit for bit the start of the
    /// next.
    fn advance_to<S, F>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &mut [f64],
        t_end: f64,
        mut after_step: F,
    ) -> Result<(), SimError>
    where
        S: OdeSystem,
        F: FnMut(&mut Self, &mut S, f64, &[f64]) -> Result<(), SimError>,
    {
        let dt = self.dt;
        let steps = ((t_end - t) / dt).round().max(1.0) as u64;
        let time = |i: u64| if i == steps { t_end } else { t + i as f64 * dt };
        let mut t_i = t;
        for i in 1..=steps {
            let t_next = time(i);
            self.stepper.step(sys, t_i, y, t_next - t_i)?;
            self.stats.steps += 1;
            self.stats.rhs_evals += M::RHS_EVALS;
            check_finite(t_next, y)?;
            after_step(self, sys, t_next, y)?;
            t_i = t_next;
        }
        Ok(())
    }

    fn stats(&self) -> IntegrationStats {
        self.stats
    }
}
