//! The fixed-time observer (2.17)–(2.19) settles for any constant mixed disturbance: σ stops
//! moving and f̂ → f̄ (σ̇ = f̂ − f̄, (2.18)), over random f̄, plant states and gains.

use ppctl_core::fuzzy::{GaussianBasis, RuleBase};
use ppctl_core::observer::FixedTimeObserver;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn sigma_converges_for_constant_disturbances(
        fbar in -30.0f64..30.0,
        x1 in -4.0f64..4.0,
        x2 in -4.0f64..4.0,
        c in 1.0f64..10.0,
        gamma in 0.2f64..2.0,
    ) {
        let basis = GaussianBasis::paper(2, RuleBase::Paired).unwrap();
        let obs = FixedTimeObserver::new(c, c, 47.0 / 51.0, 55.0 / 51.0, gamma, basis).unwrap();
        let (mut state, mut rate) = ([0.0; 12], [0.0; 12]);
        obs.initial_state(0.0, &mut state);
        // A control that cancels f̄ holds ξ still; the observer is not told.
        let x = [x1, x2];
        let m_mu = -fbar;
        let dt = 1e-3;
        let mut history = Vec::new();
        for _ in 0..40_000 {
            let est = obs.estimate(&x, &state, &mut rate);
            rate[0] = obs.w_dot(&est, m_mu);
            for (s, r) in state.iter_mut().zip(&rate) {
                *s += dt * r;
            }
            history.push((est.sigma, est.fhat));
        }
        let (s_end, f_end) = history[history.len() - 1];
        let (s_before, _) = history[history.len() - 1001];
        prop_assert!(s_end.is_finite());
        prop_assert!((s_end - s_before).abs() < 1e-6 * (1.0 + fbar.abs()), "σ still moving: {} → {}", s_before, s_end);
        prop_assert!((f_end - fbar).abs() < 1e-4 * (1.0 + fbar.abs()), "f̂ = {} vs f̄ = {}", f_end, fbar);
    }
}
