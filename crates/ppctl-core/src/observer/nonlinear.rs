//! Qiu et al.'s nonlinear disturbance observer with a fuzzy approximator of $f$ (4.3), with the
//! corrections of `docs/method.md`.
//!
//! $$\hat d = \hat\kappa + \delta\xi_n,\qquad \dot{\hat\kappa} = -\delta(\hat\theta^T\varphi + \hat\kappa + \delta\xi_n + m\mu),\qquad \dot{\hat\theta} = s_n\varphi - \gamma\hat\theta$$
//!
//! $\hat d$ estimates $\bar d = d + \Delta\mu$ and $\hat\theta^T\varphi$ estimates $f$, so the
//! estimate of $\bar f$ is $\hat\theta^T\varphi + \hat d$.

use super::adaptive_law;
use crate::error::positive;
use crate::fuzzy::GaussianBasis;
use crate::{CoreError, Real};

/// The terms of one evaluation of Qiu's observer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NonlinearEstimate<F> {
    /// $\hat d = \hat\kappa + \delta\xi_n$.
    pub dhat: F,
    /// $\hat\theta^T\varphi(\xi)$.
    pub theta_phi: F,
    /// $\hat\theta^T\varphi + \hat d$, the estimate of $\bar f$.
    pub fhat: F,
}

/// Qiu's observer. State: `[κ̂, θ̂_1, …, θ̂_R]`.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $\delta$ | `delta` | (4.3) |
/// | $\gamma$ | `gamma` | (4.3) |
/// | $\varphi$ | `basis` | (4.4) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonlinearObserver<F> {
    delta: F,
    gamma: F,
    basis: GaussianBasis<F>,
}

impl<F: Real> NonlinearObserver<F> {
    /// Validates $\delta, \gamma > 0$.
    pub fn new(delta: F, gamma: F, basis: GaussianBasis<F>) -> Result<Self, CoreError> {
        Ok(Self {
            delta: positive("delta", None, delta)?,
            gamma: positive("gamma", None, gamma)?,
            basis,
        })
    }

    /// Length of the observer's state: $1 + R$.
    pub fn state_len(&self) -> usize {
        1 + self.basis.num_rules()
    }

    /// The fuzzy basis.
    pub fn basis(&self) -> &GaussianBasis<F> {
        &self.basis
    }

    /// Writes the initial state $[\hat\kappa_0, 0, \dots, 0]$.
    pub fn initial_state(&self, kappa0: F, state: &mut [F]) {
        state[0] = kappa0;
        state[1..].fill(F::zero());
    }

    /// $\hat d$, $\hat\theta^T\varphi$ and $\hat f$ at the plant state `x` and the observer state
    /// `[κ̂, θ̂…]`; writes $\dot{\hat\theta} = s_n\varphi - \gamma\hat\theta$ into `rate[1..]`.
    /// `rate[0]`, $\dot{\hat\kappa}$, needs $\mu$: [`kappa_dot`](Self::kappa_dot).
    #[inline]
    pub fn estimate(&self, x: &[F], s_n: F, state: &[F], rate: &mut [F]) -> NonlinearEstimate<F> {
        let (theta, theta_rate) = (&state[1..], &mut rate[1..]);
        let theta_phi = adaptive_law(&self.basis, x, theta, s_n, self.gamma, theta_rate);
        let dhat = state[0] + self.delta * x[x.len() - 1];
        NonlinearEstimate {
            dhat,
            theta_phi,
            fhat: theta_phi + dhat,
        }
    }

    /// $\dot{\hat\kappa} = -\delta(\hat\theta^T\varphi + \hat\kappa + \delta\xi_n + m\mu)
    /// = -\delta(\hat\theta^T\varphi + \hat d + m\mu)$.
    #[inline]
    pub fn kappa_dot(&self, est: &NonlinearEstimate<F>, m_mu: F) -> F {
        -self.delta * (est.theta_phi + est.dhat + m_mu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::RuleBase;

    /// With θ̂ frozen at 0 (γ large, s_n = 0) and ξ̇_n = d̄ + mμ for a constant d̄, d̂ → d̄
    /// at rate δ: the observer's defining property.
    #[test]
    fn dhat_converges_to_a_constant_disturbance() {
        let obs =
            NonlinearObserver::new(5.0, 0.5, GaussianBasis::paper(2, RuleBase::Paired).unwrap())
                .unwrap();
        let mut state = [0.0; 12];
        let mut rate = [0.0; 12];
        obs.initial_state(0.0, &mut state);
        let (dbar, m_mu, dt) = (2.5_f64, 1.0, 1e-4);
        let mut x = [0.0, 0.3];
        let mut est = NonlinearEstimate::default();
        for _ in 0..40_000 {
            est = obs.estimate(&x, 0.0, &state, &mut rate);
            rate[0] = obs.kappa_dot(&est, m_mu);
            for (s, r) in state.iter_mut().zip(&rate) {
                *s += dt * r;
            }
            x[1] += dt * (dbar + m_mu);
        }
        assert!((est.dhat - dbar).abs() < 1e-6, "d̂ = {}", est.dhat);
        assert!(NonlinearObserver::new(0.0, 0.5, *obs.basis()).is_err());
    }
}
