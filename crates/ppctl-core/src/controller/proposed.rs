//! The proposed controller (3.1)–(3.7): log-type funnel, command-filtered backstepping, and
//! the fixed-time observer (2.17)–(2.19), for any order $n \ge 2$.
//!
//! $$\bar\xi_2 = -k_1 s_1 - c + \dot\xi_d,\qquad \dot\zeta_1 = -\tau_1(\zeta_1 - \bar\xi_2)\tag{3.1–3.2}$$
//! $$s_i = \xi_i - \zeta_{i-1},\quad \bar\xi_{i+1} = -k_i s_i + \dot\zeta_{i-1} - s_{i-1},\quad \dot\zeta_i = -\tau_i(\zeta_i - \bar\xi_{i+1}),\quad i = 2..n-1\tag{3.3–3.5}$$
//! $$s_n = \xi_n - \zeta_{n-1} + \sigma,\qquad \mu = \frac{-k_n s_n - \hat f + \dot\zeta_{n-1} - s_{n-1}}{m}\tag{3.6–3.7}$$

use super::{
    check_initial_inputs, check_lengths, command_filters, finite_output, ControlOutput, Controller,
    Reference, Spec, MAX_ORDER,
};
use crate::error::{finite, positive};
use crate::filter::FirstOrderFilter;
use crate::funnel::{ErrorTransform, Funnel, LogTransform};
use crate::fuzzy::{GaussianBasis, RuleBase};
use crate::observer::FixedTimeObserver;
use crate::{CoreError, Real, Requirement};

/// The proposed controller. State: `[ζ_1, …, ζ_{n−1}, w, θ̂_1, …, θ̂_R]`.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $n$, $h_{low}, h_{up}$ and (2.11), $m$ | `spec` ([`Spec`]) | (2.1), (2.10)–(2.12), (2.3), (3.7) |
/// | $k_1, \dots, k_n$ | `k` | (3.1), (3.4), (3.7) |
/// | $\tau_1, \dots, \tau_{n-1}$ | `filters` | (3.2), (3.5) |
/// | $c_1, c_2, p_1, q_1, \gamma, \varphi$ | `observer` | (2.17)–(2.19) |
/// | $w(0)$ | `w0` | Section 4: 0 |
///
/// Its terms ([`ControlOutput::terms`], $2n$ of them), recorded under these names:
///
/// | entries | symbol | names | equation |
/// |---|---|---|---|
/// | $0 .. n-1$ | $s_1, \dots, s_n$ | `s1` … `sn` | (2.11), (3.3), (3.6) |
/// | $n .. 2n-2$ | $\bar\xi_2, \dots, \bar\xi_n$ | `alpha2` … `alphan` | (3.1), (3.4) |
/// | $2n - 1$ | $\sigma = w - \xi_n$ | `sigma` | (2.17) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProposedController<F> {
    spec: Spec<F>,
    k: [F; MAX_ORDER],
    filters: [FirstOrderFilter<F>; MAX_ORDER],
    observer: FixedTimeObserver<F>,
    w0: F,
}

impl<F: Real> ProposedController<F> {
    /// Builds the controller for order $n$ = `k.len()`; `tau` has $n - 1$ entries and the
    /// observer's basis takes the $n$ states as inputs.
    pub fn new(
        k: &[F],
        tau: &[F],
        funnel: Funnel<F>,
        observer: FixedTimeObserver<F>,
        slope: F,
        w0: F,
    ) -> Result<Self, CoreError> {
        let order = k.len();
        if order < 2 {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: order as f64,
                requirement: Requirement::AtLeastTwo,
            });
        }
        if order > MAX_ORDER {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: order as f64,
                requirement: Requirement::AtMost(MAX_ORDER),
            });
        }
        if tau.len() != order - 1 {
            return Err(CoreError::DimensionMismatch {
                what: "tau (one per command filter, n - 1)",
                expected: order - 1,
                found: tau.len(),
            });
        }
        if observer.basis().inputs() != order {
            return Err(CoreError::DimensionMismatch {
                what: "fuzzy basis inputs (one per plant state)",
                expected: order,
                found: observer.basis().inputs(),
            });
        }
        let mut gains = [F::one(); MAX_ORDER];
        for (i, &ki) in k.iter().enumerate() {
            gains[i] = positive("k", Some(i), ki)?;
        }
        Ok(Self {
            k: gains,
            filters: command_filters(tau)?,
            observer,
            spec: Spec::new(order, funnel, slope)?,
            w0: finite("w0", None, w0)?,
        })
    }

    /// The paper's (4.5) for the one-link manipulator, with preset time `ts`:
    /// $k_1 = k_2 = 5$, $\tau_1 = 20$, $h_{up} = h(t; 6.4, 0.05, t_s)$, $h_{low} = h(t; 3.6, -0.05, t_s)$,
    /// $c_1 = c_2 = 5$, $p_1 = 47/51$, $q_1 = 55/51$, $\gamma = 0.5$, 11 paired rules (4.4), $m = 5$, $w(0) = 0$.
    pub fn paper(ts: F) -> Result<Self, CoreError> {
        let l = F::lit;
        let funnel = LogTransform::paper(ts)?;
        let observer = FixedTimeObserver::new(
            l(5.0),
            l(5.0),
            l(47.0 / 51.0),
            l(55.0 / 51.0),
            l(0.5),
            GaussianBasis::paper(2, RuleBase::Paired)?,
        )?;
        Self::new(
            &[l(5.0), l(5.0)],
            &[l(20.0)],
            funnel.into(),
            observer,
            l(5.0),
            F::zero(),
        )
    }

    /// The observer.
    pub fn observer(&self) -> &FixedTimeObserver<F> {
        &self.observer
    }

    /// The backstepping chain (3.1)–(3.5) at the filter states `zeta`: $s_1, \dots, s_{n-1}$
    /// and the virtual controls $\bar\xi_2, \dots, \bar\xi_n$ into `out.terms` (the layout
    /// of the type's table), the filters' rates $\dot\zeta_1, \dots, \dot\zeta_{n-1}$ into
    /// `zeta_rate`. Index $i - 1$ of `zeta` and `zeta_rate` holds the paper's subscript $i$.
    #[inline(always)]
    fn backstep(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        zeta: &[F],
        zeta_rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        let n = x.len();
        // (2.11)-(2.12): s_1 and the known part c of its derivative.
        let e = self.spec.funnel.transform(t, x[0] - r.yd)?;
        out.error = e;
        // s_i at terms[i - 1], ξ̄_i at terms[n + i - 2].
        let terms = &mut out.terms;
        terms[0] = e.s;
        // (3.1): ξ̄_2 = -k_1 s_1 - c + ξ̇_d.
        let mut xi_bar = -self.k[0] * e.s - e.c + r.yd_dot;
        for i in 1..n {
            // (3.2), (3.5): ζ_i follows ξ̄_{i+1}.
            terms[n + i - 1] = xi_bar;
            zeta_rate[i - 1] = self.filters[i - 1].rate(zeta[i - 1], xi_bar);
            if i + 1 < n {
                // (3.3)-(3.4): s_{i+1} = ξ_{i+1} - ζ_i, ξ̄_{i+2} = -k_{i+1} s_{i+1} + ζ̇_i - s_i.
                terms[i] = x[i] - zeta[i - 1];
                xi_bar = -self.k[i] * terms[i] + zeta_rate[i - 1] - terms[i - 1];
            }
        }
        Ok(())
    }

    /// (3.1)–(3.7) into `out` and the rates of the whole internal state into `rate`, for the
    /// order $n$ = `x.len()`, on slices of the right lengths; $\mu$ may be non-finite (see
    /// [`finite_output`]).
    #[inline(always)]
    fn law(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        let n = x.len();
        let (zeta, obs_state) = state.split_at(n - 1);
        let (zeta_rate, obs_rate) = rate.split_at_mut(n - 1);
        self.backstep(t, x, r, zeta, zeta_rate, out)?;
        // (2.17), (2.19): σ, f̂ and θ̂'s rates.
        let est = self.observer.estimate(x, obs_state, obs_rate);
        // (3.6): s_n = ξ_n - ζ_{n-1} + σ.
        let s_n = x[n - 1] - zeta[n - 2] + est.sigma;
        // (3.7): μ = (-k_n s_n - f̂ + ζ̇_{n-1} - s_{n-1}) / m.
        let m = self.spec.slope;
        let mu = (-self.k[n - 1] * s_n - est.fhat + zeta_rate[n - 2] - out.terms[n - 2]) / m;
        obs_rate[0] = self.observer.w_dot(&est, m * mu);
        out.terms[n - 1] = s_n;
        out.terms[2 * n - 1] = est.sigma;
        out.mu = mu;
        out.fhat = Some(est.fhat);
        Ok(())
    }

    /// [`law`](Self::law) for any order, out of line and into an output of its own: its
    /// run-time indices into `out` would otherwise keep the caller's output in memory for
    /// $n = 2$ as well.
    #[inline(never)]
    fn law_any_order(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> (Result<(), CoreError>, ControlOutput<F>) {
        let mut out = ControlOutput::default();
        let law = self.law(t, x, r, state, rate, &mut out);
        (law, out)
    }
}

impl<F: Real> Controller<F> for ProposedController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        self.spec.order - 1 + self.observer.state_len()
    }

    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let filters = self.spec.order - 1;
        if index < filters {
            ("zeta", Some(index + 1))
        } else if index == filters {
            ("w", None)
        } else {
            ("theta", Some(index - filters))
        }
    }

    /// $2n$: $s_1, \dots, s_n$, $\bar\xi_2, \dots, \bar\xi_n$, $\sigma$.
    fn term_count(&self) -> usize {
        2 * self.spec.order
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let n = self.spec.order;
        if index < n {
            ("s", Some(index + 1))
        } else if index < 2 * n - 1 {
            ("alpha", Some(index - n + 2))
        } else {
            ("sigma", None)
        }
    }

    /// Each filter starts on its input, $\zeta_i(0) = \bar\xi_{i+1}(0)$, so $\dot\zeta_i(0) = 0$;
    /// $\bar\xi_{i+1}$ depends on $\zeta_1, \dots, \zeta_{i-1}$ only, so they are set in order.
    /// The observer starts at $[w_0, 0, \dots, 0]$.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        let n = self.spec.order;
        let filters = n - 1;
        let (mut zeta, mut zeta_rate) = ([F::zero(); MAX_ORDER], [F::zero(); MAX_ORDER]);
        let mut out = ControlOutput::default();
        for i in 0..filters {
            self.backstep(t, x, r, &zeta, &mut zeta_rate, &mut out)?;
            // ξ̄_{i+2}.
            zeta[i] = out.terms[n + i];
        }
        let (zeta_state, obs) = state.split_at_mut(filters);
        zeta_state.copy_from_slice(&zeta[..filters]);
        self.observer.initial_state(self.w0, obs);
        Ok(())
    }

    /// The law (3.1)–(3.7) after the length checks; a non-finite $\mu$ is an error.
    /// Always inlined, so that [`control`](Controller::control) drops the terms it does not
    /// return.
    #[inline(always)]
    fn evaluate_into(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        check_lengths(self.spec.order, self.state_len(), x, state, Some(rate))?;
        let law = if self.spec.order == 2 {
            // The paper's order: every trip count and index known, so `out` can live in
            // registers and `control` drops the terms it does not return.
            self.law(t, &x[..2], r, state, rate, out)
        } else {
            let (law, own) = self.law_any_order(t, x, r, state, rate);
            *out = own;
            law
        };
        finite_output(law, out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::PolynomialFunnel;
    use crate::fuzzy::test_support::direct_paired;
    use crate::Quantity;

    fn paper_state(c: &ProposedController<f64>) -> ([f64; 2], Reference<f64>, [f64; 13]) {
        let x = [5.0, 0.2];
        let r = Reference::new(0.0, 1.0);
        let mut z = [0.0; 13];
        c.initial_state(0.0, &x, r, &mut z).unwrap();
        (x, r, z)
    }

    #[test]
    fn initial_state_puts_filters_on_their_inputs() {
        let c = ProposedController::paper(15.0).unwrap();
        assert_eq!(c.state_len(), 1 + 1 + 11);
        let (x, r, z) = paper_state(&c);
        let mut rate = [0.0; 13];
        let out = c.evaluate(0.0, &x, r, &z, &mut rate).unwrap();
        assert_eq!(rate[0], 0.0, "ζ̇_1(0) = 0");
        assert!(out.terms[0].abs() < 1e-15, "e(0) = 5 is mid-funnel");
        // ξ̄_2(0) = -k1·0 - c(0) + ξ̇_d(0), c = -ḣ_low - ν(ḣ_up - ḣ_low).
        let hl_dot = 2.0 * (-0.05 - 3.6) / 15.0;
        let hu_dot = 2.0 * (0.05 - 6.4) / 15.0;
        let c0 = -hl_dot - 0.5 * (hu_dot - hl_dot);
        assert!((z[0] - (-c0 + 1.0)).abs() < 1e-14);
        // σ(0) = w(0) - ξ_2(0) = -0.2; s_2 = ξ_2 - ζ_1 + σ.
        assert_eq!(out.terms[3], -0.2);
        assert!((out.terms[1] - (0.2 - z[0] - 0.2)).abs() < 1e-15);
    }

    #[test]
    fn control_matches_a_hand_evaluation_of_4_5() {
        let c = ProposedController::paper(15.0).unwrap();
        let (x, r, mut z) = paper_state(&c);
        // Move the internal state off its initial point so every term is non-trivial.
        z[0] += 0.3;
        z[1] = 0.1;
        for (j, th) in z[2..].iter_mut().enumerate() {
            *th = 0.05 * j as f64 - 0.2;
        }
        let t = 1.3;
        let x = [x[0] - 0.7, x[1] + 0.4];
        let mut rate = [0.0; 13];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();

        let (l0, l2, l1) = (3.6, (3.6 + 0.05) / 225.0, 2.0 * (-0.05 - 3.6) / 15.0);
        let (k0, k2, k1) = (6.4, (6.4 - 0.05) / 225.0, 2.0 * (0.05 - 6.4) / 15.0);
        let h_low = l2 * t * t + l1 * t + l0;
        let h_up = k2 * t * t + k1 * t + k0;
        let (hl_dot, hu_dot) = (2.0 * l2 * t + l1, 2.0 * k2 * t + k1);
        let e = x[0] - r.yd;
        let nu = (e - h_low) / (h_up - h_low);
        let s1 = (nu / (1.0 - nu)).ln();
        let j = h_low * hu_dot - hl_dot * h_up - e * (hu_dot - hl_dot);
        let cc = j / (h_up - h_low);
        let xi2_bar = -5.0 * s1 + r.yd_dot - cc;
        let zeta_dot = -20.0 * (z[0] - xi2_bar);
        let sigma = z[1] - x[1];
        let phi = direct_paired(&x);
        let theta_phi: f64 = phi.iter().zip(&z[2..]).map(|(p, th)| p * th).sum();
        let sg = |a: f64| sigma.signum() * sigma.abs().powf(a);
        let fhat = -5.0 * sg(47.0 / 51.0) - 5.0 * sg(55.0 / 51.0) - 0.5 * sigma + theta_phi;
        let s2 = x[1] - z[0] + sigma;
        let mu = (-5.0 * s2 - fhat + zeta_dot - s1) / 5.0;

        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * (1.0 + b.abs());
        // [s1, s2, ξ̄2, σ].
        assert!(close(out.terms[0], s1));
        assert!(close(out.terms[2], xi2_bar));
        assert!(close(rate[0], zeta_dot));
        assert!(close(out.fhat.unwrap(), fhat));
        assert!(close(out.terms[1], s2));
        assert_eq!(out.terms[3], sigma);
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert!(close(rate[1], fhat + 5.0 * mu));
        for l in 0..11 {
            assert!(close(rate[2 + l], -sigma * phi[l] - 0.5 * z[2 + l]));
        }
    }

    /// A controller of order `k.len()` in the funnel $\pm h(t; 2, 0.1, 5)$, observer gains
    /// (2, 3, 0.5, 1.5, 0.5), the paper's paired rules, slope 2.
    fn symmetric_funnel_controller(k: &[f64], tau: &[f64], w0: f64) -> ProposedController<f64> {
        let funnel = LogTransform::general(
            PolynomialFunnel::quadratic(-2.0, -0.1, 5.0).unwrap().into(),
            PolynomialFunnel::quadratic(2.0, 0.1, 5.0).unwrap().into(),
        )
        .unwrap();
        let obs = FixedTimeObserver::new(
            2.0,
            3.0,
            0.5,
            1.5,
            0.5,
            GaussianBasis::paper(k.len(), RuleBase::Paired).unwrap(),
        )
        .unwrap();
        ProposedController::new(k, tau, funnel.into(), obs, 2.0, w0).unwrap()
    }

    /// (3.1)–(3.7) for n = 3 evaluated by hand at a state off the initial point, where every
    /// filter moves (ζ̇_1, ζ̇_2 ≠ 0), so the ζ̇_{i-1} term of (3.4) counts.
    #[test]
    fn third_order_law_matches_a_hand_evaluation() {
        let c = symmetric_funnel_controller(&[2.0, 3.0, 4.0], &[10.0, 15.0], 0.0);
        let (t, x) = (1.7, [0.5, -0.2, 0.3]);
        let r = Reference::new(0.1, 0.4);
        let mut z = [0.0; 14];
        z[..3].copy_from_slice(&[0.9, -0.6, 0.45]);
        for (j, th) in z[3..].iter_mut().enumerate() {
            *th = 0.03 * j as f64 - 0.1;
        }
        let mut rate = [0.0; 14];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();

        // The funnel ±h, h = 1.9 (1 - t/5)² + 0.1 (2.10).
        let h = 1.9 * (1.0 - t / 5.0).powi(2) + 0.1;
        let h_dot = -2.0 * 1.9 * (1.0 - t / 5.0) / 5.0;
        let e = x[0] - r.yd;
        let nu = (e + h) / (2.0 * h);
        let s1 = (nu / (1.0 - nu)).ln();
        // c = J / (h_up - h_low), J = h_low ḣ_up - ḣ_low h_up - e (ḣ_up - ḣ_low) = -2 e ḣ.
        let cc = -2.0 * e * h_dot / (2.0 * h);
        let xi2_bar = -2.0 * s1 - cc + r.yd_dot;
        let zeta1_dot = -10.0 * (z[0] - xi2_bar);
        let s2 = x[1] - z[0];
        let xi3_bar = -3.0 * s2 + zeta1_dot - s1;
        let zeta2_dot = -15.0 * (z[1] - xi3_bar);
        let sigma = z[2] - x[2];
        let phi = direct_paired(&x);
        let theta_phi: f64 = phi.iter().zip(&z[3..]).map(|(p, th)| p * th).sum();
        let fhat = -2.0 * sigma.sqrt() - 3.0 * sigma.powf(1.5) - 0.5 * sigma + theta_phi;
        let s3 = x[2] - z[1] + sigma;
        let mu = (-4.0 * s3 - fhat + zeta2_dot - s2) / 2.0;

        assert!(zeta1_dot.abs() > 0.1 && zeta2_dot.abs() > 0.1 && sigma > 0.0);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * (1.0 + b.abs());
        // [s1, s2, s3, ξ̄2, ξ̄3, σ].
        assert!(close(out.terms[0], s1));
        assert!(close(out.terms[3], xi2_bar));
        assert!(close(rate[0], zeta1_dot));
        assert!(close(out.terms[1], s2));
        assert!(close(out.terms[4], xi3_bar));
        assert!(close(rate[1], zeta2_dot));
        assert!(close(out.fhat.unwrap(), fhat));
        assert!(close(out.terms[2], s3));
        assert_eq!(out.terms[5], sigma);
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert!(close(rate[2], fhat + 2.0 * mu));
        for l in 0..11 {
            assert!(close(rate[3 + l], -sigma * phi[l] - 0.5 * z[3 + l]));
        }
        let mut rate_control = [0.0; 14];
        assert_eq!(c.control(t, &x, r, &z, &mut rate_control).unwrap(), out.mu);
        assert_eq!(rate_control, rate);
    }

    /// `evaluate_into` runs n = 2 with the order a constant; it must give what the law for any
    /// order gives, bit for bit, every term.
    #[test]
    fn the_second_order_path_equals_the_any_order_law() {
        let c = ProposedController::paper(15.0).unwrap();
        let (x, r, mut z) = paper_state(&c);
        for (j, zj) in z.iter_mut().enumerate() {
            *zj += 0.01 * (j as f64 + 1.0);
        }
        for t in [0.5, 4.0, 20.0] {
            // The error at 30% of the funnel's width at t.
            let (lo, up) = c.funnel().bounds(t);
            let x = [r.yd + lo.value + 0.3 * (up.value - lo.value), x[1]];
            let (mut rate, mut rate_any) = ([0.0; 13], [0.0; 13]);
            let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();
            let (law, out_any) = c.law_any_order(t, &x, r, &z, &mut rate_any);
            law.unwrap();
            assert_eq!(out, out_any, "t = {t}");
            assert_eq!(
                rate.map(f64::to_bits),
                rate_any.map(f64::to_bits),
                "t = {t}"
            );
        }
    }

    #[test]
    fn third_order_chain_follows_3_3_to_3_7() {
        let c = symmetric_funnel_controller(&[2.0, 3.0, 4.0], &[10.0, 15.0], 0.0);
        assert_eq!(c.state_len(), 2 + 1 + 11);
        let x = [0.5_f64, -0.2, 0.3];
        let r = Reference::new(0.1, 0.4);
        let mut z = [0.0; 14];
        c.initial_state(0.0, &x, r, &mut z).unwrap();
        let mut rate = [0.0; 14];
        let out = c.evaluate(0.0, &x, r, &z, &mut rate).unwrap();
        assert_eq!(
            &rate[..2],
            &[0.0, 0.0],
            "both filters start on their inputs"
        );
        // (3.4) with ζ̇_1(0) = 0: ξ̄_3 = -k_2 s_2 - s_1.
        let s2 = x[1] - z[0];
        assert!((out.terms[1] - s2).abs() < 1e-15);
        assert!((z[1] - (-3.0 * s2 - out.terms[0])).abs() < 1e-14);
        // (3.6)-(3.7).
        let s3 = x[2] - z[1] + out.terms[5];
        assert!((out.terms[2] - s3).abs() < 1e-15);
        let mu = (-4.0 * s3 - out.fhat.unwrap() + 0.0 - s2) / 2.0;
        assert!((out.mu - mu).abs() < 1e-13);
    }

    /// The terms are named as the trajectory has always named them: `s1..sn`, `alpha2..alphan`,
    /// `sigma`.
    #[test]
    fn terms_are_named_s_alpha_sigma() {
        let label = |c: &ProposedController<f64>| -> Vec<_> {
            (0..c.term_count()).map(|i| c.term_label(i)).collect()
        };
        let c = ProposedController::paper(15.0).unwrap();
        assert_eq!(
            label(&c),
            [
                ("s", Some(1)),
                ("s", Some(2)),
                ("alpha", Some(2)),
                ("sigma", None)
            ]
        );
        let c = symmetric_funnel_controller(&[2.0, 3.0, 4.0], &[10.0, 15.0], 0.0);
        assert_eq!(
            label(&c),
            [
                ("s", Some(1)),
                ("s", Some(2)),
                ("s", Some(3)),
                ("alpha", Some(2)),
                ("alpha", Some(3)),
                ("sigma", None)
            ]
        );
    }

    #[test]
    fn constructor_names_the_bad_parameter() {
        let good = ProposedController::<f64>::paper(15.0).unwrap();
        let f = *good.funnel();
        let o = *good.observer();
        let err = ProposedController::new(&[5.0, -1.0], &[20.0], f, o, 5.0, 0.0).unwrap_err();
        assert!(matches!(
            err,
            CoreError::InvalidParameter {
                name: "k",
                index: Some(1),
                ..
            }
        ));
        let err = ProposedController::new(&[5.0, 5.0], &[0.0], f, o, 5.0, 0.0).unwrap_err();
        assert!(matches!(
            err,
            CoreError::InvalidParameter {
                name: "tau",
                index: Some(0),
                ..
            }
        ));
        assert!(ProposedController::new(&[5.0], &[], f, o, 5.0, 0.0).is_err());
        assert!(ProposedController::new(&[5.0, 5.0, 5.0], &[1.0, 1.0], f, o, 5.0, 0.0).is_err());
        assert!(ProposedController::new(&[5.0, 5.0], &[20.0], f, o, 0.0, 0.0).is_err());
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let c = ProposedController::paper(15.0).unwrap();
        let (x, r, z) = paper_state(&c);
        let mut rate = [0.0; 13];
        let err = c
            .evaluate(0.0, &[f64::NAN, 0.0], r, &z, &mut rate)
            .unwrap_err();
        assert!(matches!(
            err,
            CoreError::NonFinite {
                quantity: Quantity::PlantState,
                index: 0,
                ..
            }
        ));
        let err = c.evaluate(0.0, &[7.0, 0.0], r, &z, &mut rate).unwrap_err();
        assert!(matches!(err, CoreError::FunnelViolated { .. }));
        assert!(c.evaluate(0.0, &x, r, &z[..12], &mut rate[..12]).is_err());
        assert!(c.evaluate(0.0, &x[..1], r, &z, &mut rate).is_err());
    }

    #[test]
    fn step_advances_by_forward_euler() {
        let c = ProposedController::paper(15.0).unwrap();
        let (x, r, z0) = paper_state(&c);
        let mut z = z0;
        let mut rate = [0.0; 13];
        c.step(0.0, &x, r, &mut z, &mut rate, 1e-3).unwrap();
        for i in 0..13 {
            assert_eq!(z[i], z0[i] + 1e-3 * rate[i]);
        }
    }
}
