//! The fixed-time disturbance observer (2.17) with the fuzzy adaptive law (2.19).
//!
//! $$\sigma = w - \xi_n,\qquad \hat f = -c_1\operatorname{sig}^{p_1}(\sigma) - c_2\operatorname{sig}^{q_1}(\sigma) - \tfrac12\sigma + \hat\theta^T\varphi(\xi)$$
//! $$\dot w = \hat f + m\mu,\qquad \dot{\hat\theta} = -\sigma\varphi(\xi) - \gamma\hat\theta$$
//!
//! so that $\dot\sigma = \hat f - \bar f$ (2.18): $\sigma$ is the estimation error of $\bar f$.

use super::adaptive_law;
use crate::error::positive;
use crate::fuzzy::GaussianBasis;
use crate::sig::{sig_pair, sig_pair_reflected};
use crate::{CoreError, Real, Requirement};

/// The terms of one observer evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FixedTimeEstimate<F> {
    /// $\sigma = w - \xi_n$.
    pub sigma: F,
    /// $\hat f$, the estimate of $\bar f$.
    pub fhat: F,
    /// $\hat\theta^T\varphi(\xi)$.
    pub theta_phi: F,
}

/// The fixed-time observer (2.17)–(2.19). State: `[w, θ̂_1, …, θ̂_R]`.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $c_1, c_2$ | `c1`, `c2` | (2.17) |
/// | $p_1 = w_1/w_2 \in (0,1)$ | `p1` | (2.17) |
/// | $q_1 = w_3/w_4 > 1$ | `q1` | (2.17) |
/// | $\gamma$ | `gamma` | (2.19) |
/// | $\varphi$ | `basis` | (2.16), (4.4) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedTimeObserver<F> {
    c1: F,
    c2: F,
    p1: F,
    q1: F,
    gamma: F,
    basis: GaussianBasis<F>,
    /// $p_1 + q_1 = 2$ (to rounding), so the pair costs one exponential
    /// ([`sig_pair_reflected`]).
    reflected: bool,
}

impl<F: Real> FixedTimeObserver<F> {
    /// Validates $c_1, c_2, \gamma > 0$, $p_1 \in (0, 1)$, $q_1 > 1$.
    ///
    /// The paper asks $p_1, q_1$ to be ratios of odd integers so that $\sigma^{p_1}$ is real;
    /// [`sig`](crate::sig::sig) makes any real exponent well defined, so that is not required.
    pub fn new(
        c1: F,
        c2: F,
        p1: F,
        q1: F,
        gamma: F,
        basis: GaussianBasis<F>,
    ) -> Result<Self, CoreError> {
        positive("c1", None, c1)?;
        positive("c2", None, c2)?;
        positive("gamma", None, gamma)?;
        if !(p1 > F::zero() && p1 < F::one()) {
            return Err(CoreError::InvalidParameter {
                name: "p1",
                index: None,
                value: p1.as_f64(),
                requirement: Requirement::OpenUnitInterval,
            });
        }
        if !(q1 > F::one() && q1.is_finite()) {
            return Err(CoreError::InvalidParameter {
                name: "q1",
                index: None,
                value: q1.as_f64(),
                requirement: Requirement::GreaterThanOne,
            });
        }
        let two = F::lit(2.0);
        Ok(Self {
            c1,
            c2,
            p1,
            q1,
            gamma,
            basis,
            reflected: (p1 + q1 - two).abs() <= two * two * F::epsilon(),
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

    /// Writes the initial state $[w_0, 0, \dots, 0]$.
    pub fn initial_state(&self, w0: F, state: &mut [F]) {
        state[0] = w0;
        state[1..].fill(F::zero());
    }

    /// $\sigma$, $\hat f$ and $\hat\theta^T\varphi$ of (2.17) at the plant state `x` and the
    /// observer state `[w, θ̂…]`; writes $\dot{\hat\theta} = -\sigma\varphi - \gamma\hat\theta$
    /// (2.19) into `rate[1..]`. `rate[0]`, $\dot w$, needs $\mu$: [`w_dot`](Self::w_dot).
    #[inline(always)]
    pub fn estimate(&self, x: &[F], state: &[F], rate: &mut [F]) -> FixedTimeEstimate<F> {
        let sigma = state[0] - x[x.len() - 1];
        let (theta, theta_rate) = (&state[1..], &mut rate[1..]);
        let theta_phi = adaptive_law(&self.basis, x, theta, -sigma, self.gamma, theta_rate);
        let (sp, sq) = if self.reflected {
            sig_pair_reflected(sigma, self.p1)
        } else {
            sig_pair(sigma, self.p1, self.q1)
        };
        FixedTimeEstimate {
            sigma,
            fhat: -self.c1 * sp - self.c2 * sq - F::lit(0.5) * sigma + theta_phi,
            theta_phi,
        }
    }

    /// $\dot w = \hat f + m\mu$ (2.17).
    #[inline(always)]
    pub fn w_dot(&self, est: &FixedTimeEstimate<F>, m_mu: F) -> F {
        est.fhat + m_mu
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::RuleBase;

    fn paper() -> FixedTimeObserver<f64> {
        FixedTimeObserver::new(
            5.0,
            5.0,
            47.0 / 51.0,
            55.0 / 51.0,
            0.5,
            GaussianBasis::paper(2, RuleBase::Paired).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn rejects_bad_exponents() {
        let b = GaussianBasis::paper(2, RuleBase::Paired).unwrap();
        assert!(FixedTimeObserver::new(5.0, 5.0, 1.0, 1.1, 0.5, b).is_err());
        assert!(FixedTimeObserver::new(5.0, 5.0, 0.5, 1.0, 0.5, b).is_err());
        assert!(FixedTimeObserver::new(5.0, 0.0, 0.5, 1.5, 0.5, b).is_err());
        let err = FixedTimeObserver::new(5.0, 5.0, 1.2, 1.5, 0.5, b).unwrap_err();
        assert!(matches!(
            err,
            CoreError::InvalidParameter { name: "p1", .. }
        ));
    }

    #[test]
    fn reflected_exponents_take_one_exponential_and_agree() {
        let b = GaussianBasis::paper(2, RuleBase::Paired).unwrap();
        let fast = paper();
        assert!(fast.reflected, "47/51 + 55/51 = 2");
        let mut slow = fast;
        slow.reflected = false;
        assert!(
            !FixedTimeObserver::new(5.0, 5.0, 0.5, 1.7, 0.5, b)
                .unwrap()
                .reflected
        );
        let f32_paper = FixedTimeObserver::<f32>::new(
            5.0,
            5.0,
            47.0 / 51.0,
            55.0 / 51.0,
            0.5,
            GaussianBasis::paper(2, RuleBase::Paired).unwrap(),
        );
        assert!(f32_paper.unwrap().reflected);
        let mut state = [0.0; 12];
        let mut rate = [0.0; 12];
        // ξ_2 = 0, so σ = w exactly, tiny ones included.
        for sigma in [-3.7, -1e-9, 2e-300, 0.4, 1e6] {
            state[0] = sigma;
            let a = fast.estimate(&[0.1, 0.0], &state, &mut rate).fhat;
            let b = slow.estimate(&[0.1, 0.0], &state, &mut rate).fhat;
            assert!((a - b).abs() <= 1e-14 * b.abs(), "σ = {sigma}: {a} vs {b}");
        }
    }

    /// (2.18): with ξ_n driven by f̄ + mμ and w by (2.17), σ̇ = f̂ − f̄. For a constant f̄ the
    /// observer settles: σ stops moving (to a small offset set by the leakage γ) and f̂ → f̄.
    #[test]
    fn sigma_converges_for_a_constant_disturbance() {
        let obs = paper();
        let mut state = [0.0; 12];
        let mut rate = [0.0; 12];
        obs.initial_state(0.0, &mut state);
        // A control that cancels f̄ keeps ξ (and so φ) still; the observer does not know that.
        let (fbar, m_mu) = (3.0, -3.0);
        let mut x = [0.4, -0.7];
        let dt = 1e-4;
        let mut est = FixedTimeEstimate::default();
        let mut sigma_at_29s = f64::NAN;
        for i in 0..300_000 {
            est = obs.estimate(&x, &state, &mut rate);
            rate[0] = obs.w_dot(&est, m_mu);
            for (s, r) in state.iter_mut().zip(&rate) {
                *s += dt * r;
            }
            x[1] += dt * (fbar + m_mu);
            if i == 290_000 {
                sigma_at_29s = est.sigma;
            }
        }
        assert!(
            (est.sigma - sigma_at_29s).abs() < 1e-6,
            "σ still moving: {sigma_at_29s} → {}",
            est.sigma
        );
        assert!(est.sigma.abs() < fbar / 5.0, "σ = {}", est.sigma);
        assert!((est.fhat - fbar).abs() < 1e-4, "f̂ = {}", est.fhat);
    }
}
