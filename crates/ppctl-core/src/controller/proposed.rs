//! The proposed controller (3.1)–(3.7): log-type funnel, command-filtered backstepping, and
//! the fixed-time observer (2.17)–(2.19), for any order $n \ge 2$.
//!
//! $$\bar\xi_2 = -k_1 s_1 - c + \dot\xi_d,\qquad \dot\zeta_1 = -\tau_1(\zeta_1 - \bar\xi_2)\tag{3.1–3.2}$$
//! $$s_i = \xi_i - \zeta_{i-1},\quad \bar\xi_{i+1} = -k_i s_i + \dot\zeta_{i-1} - s_{i-1},\quad \dot\zeta_i = -\tau_i(\zeta_i - \bar\xi_{i+1}),\quad i = 2..n-1\tag{3.3–3.5}$$
//! $$s_n = \xi_n - \zeta_{n-1} + \sigma,\qquad \mu = \frac{-k_n s_n - \hat f + \dot\zeta_{n-1} - s_{n-1}}{m}\tag{3.6–3.7}$$

use super::{
    check_finite, check_lengths, checked_law, ControlOutput, Controller, Reference, UncheckedLaw,
    MAX_ORDER,
};
use crate::error::{finite, positive};
use crate::filter::FirstOrderFilter;
use crate::funnel::{ErrorTransform, Funnel, LogTransform, PolynomialFunnel};
use crate::fuzzy::{GaussianBasis, RuleBase};
use crate::observer::FixedTimeObserver;
use crate::{CoreError, Quantity, Real, Requirement};

/// The proposed controller. State: `[ζ_1, …, ζ_{n−1}, w, θ̂_1, …, θ̂_R]`.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $k_1, \dots, k_n$ | `k` | (3.1), (3.4), (3.7) |
/// | $\tau_1, \dots, \tau_{n-1}$ | `filters` | (3.2), (3.5) |
/// | $h_{low}, h_{up}$ and (2.11) | `funnel` | (2.10)–(2.12) |
/// | $c_1, c_2, p_1, q_1, \gamma, \varphi$ | `observer` | (2.17)–(2.19) |
/// | $m$ | `slope` | (2.3), (3.7) |
/// | $w(0)$ | `w0` | Section 4: 0 |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProposedController<F> {
    order: usize,
    k: [F; MAX_ORDER],
    filters: [FirstOrderFilter<F>; MAX_ORDER],
    funnel: Funnel<F>,
    observer: FixedTimeObserver<F>,
    slope: F,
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
        let mut filters = [FirstOrderFilter::new(F::one())?; MAX_ORDER];
        for (i, &ti) in tau.iter().enumerate() {
            filters[i] = FirstOrderFilter::new(ti).map_err(|e| match e {
                CoreError::InvalidParameter {
                    value, requirement, ..
                } => CoreError::InvalidParameter {
                    name: "tau",
                    index: Some(i),
                    value,
                    requirement,
                },
                other => other,
            })?;
        }
        Ok(Self {
            order,
            k: gains,
            filters,
            funnel,
            observer,
            slope: positive("m", None, slope)?,
            w0: finite("w0", None, w0)?,
        })
    }

    /// The paper's (4.5) for the one-link manipulator, with preset time `ts`:
    /// $k_1 = k_2 = 5$, $\tau_1 = 20$, $h_{up} = h(t; 6.4, 0.05, t_s)$, $h_{low} = h(t; 3.6, -0.05, t_s)$,
    /// $c_1 = c_2 = 5$, $p_1 = 47/51$, $q_1 = 55/51$, $\gamma = 0.5$, 11 paired rules (4.4), $m = 5$, $w(0) = 0$.
    pub fn paper(ts: F) -> Result<Self, CoreError> {
        let l = F::lit;
        let funnel = LogTransform::new(
            PolynomialFunnel::quadratic(l(3.6), l(-0.05), ts)?.into(),
            PolynomialFunnel::quadratic(l(6.4), l(0.05), ts)?.into(),
        )?;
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

    /// Offset of $w$ in the state: after the $n-1$ filters.
    fn observer_offset(&self) -> usize {
        self.order - 1
    }

    /// The backstepping chain (3.1)–(3.5) for order $n$ = `x.len()` with the filter states
    /// `zeta`, their rates into `zeta_rate`; returns $(s_{n-1}, \dot\zeta_{n-1})$ for
    /// (3.6)–(3.7). With `None` each $\zeta_i$ sits on its input, so that $\dot\zeta_i = 0$: the
    /// initial state of (3.2), (3.5).
    #[inline(always)]
    fn chain(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        zeta: Option<&[F]>,
        zeta_rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(F, F), CoreError> {
        let n = x.len();
        let tr = self.funnel.transform(t, x[0] - r.yd)?;
        out.error = tr;
        out.s[0] = tr.s;
        // The terms are kept in locals: `out` is only written, so `control` drops it whole.
        let (mut s_prev, mut dz) = (tr.s, F::zero());
        let mut alpha = -self.k[0] * tr.s - tr.c + r.yd_dot;
        for i in 1..n {
            // α is ξ̄_{i+1}; ζ_i (index i-1) filters it.
            out.virtual_control[i - 1] = alpha;
            let zeta_i = zeta.map_or(alpha, |z| z[i - 1]);
            dz = self.filters[i - 1].rate(zeta_i, alpha);
            zeta_rate[i - 1] = dz;
            out.zeta_rate[i - 1] = dz;
            if i < n - 1 {
                let si = x[i] - zeta_i;
                out.s[i] = si;
                alpha = -self.k[i] * si + dz - s_prev;
                s_prev = si;
            }
        }
        Ok((s_prev, dz))
    }

    /// [`law`](Self::law) for $n \ge 3$ ($n = 3$ with the order a constant), out of line and
    /// into an output of its own: see [`UncheckedLaw::write`].
    #[inline(never)]
    fn law_above_two(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> (Result<(), CoreError>, ControlOutput<F>) {
        let mut own = ControlOutput::default();
        let outcome = match self.order {
            3 => self.law(t, &x[..3], r, state, rate, &mut own),
            _ => self.law(t, x, r, state, rate, &mut own),
        };
        (outcome, own)
    }

    /// (3.1)–(3.7) and the observer's rates for order $n$ = `x.len()`, on inputs of the right
    /// lengths; `out.mu` may be non-finite, and non-finite inputs are not checked (see
    /// [`diagnose`](super::diagnose)).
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
        let off = n - 1;
        let (zeta, obs_state) = state.split_at(off);
        let (zeta_rate, obs_rate) = rate.split_at_mut(off);
        let (s_prev, dz) = self.chain(t, x, r, Some(zeta), zeta_rate, out)?;

        let est = self.observer.estimate(x, obs_state, obs_rate);
        let sn = x[n - 1] - zeta[n - 2] + est.sigma;
        out.s[n - 1] = sn;
        let mu = (-self.k[n - 1] * sn - est.fhat + dz - s_prev) / self.slope;
        self.observer
            .rates(&est, self.slope * mu, obs_state, obs_rate);
        out.mu = mu;
        out.fhat = est.fhat;
        out.theta_phi = est.theta_phi;
        out.sigma = Some(est.sigma);
        Ok(())
    }
}

impl<F: Real> Controller<F> for ProposedController<F> {
    fn order(&self) -> usize {
        self.order
    }

    fn state_len(&self) -> usize {
        self.order - 1 + self.observer.state_len()
    }

    fn funnel(&self) -> &Funnel<F> {
        &self.funnel
    }

    fn slope(&self) -> F {
        self.slope
    }

    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let off = self.observer_offset();
        if index < off {
            ("zeta", Some(index + 1))
        } else if index == off {
            ("w", None)
        } else {
            ("theta", Some(index - off))
        }
    }

    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_lengths(self.order, self.state_len(), x, state, None)?;
        check_finite(t, x, Quantity::PlantState)?;
        check_finite(t, &[r.yd, r.yd_dot], Quantity::Reference)?;
        let off = self.observer_offset();
        let mut out = ControlOutput::default();
        let mut zeta_rate = [F::zero(); MAX_ORDER];
        self.chain(t, x, r, None, &mut zeta_rate[..off], &mut out)?;
        let (zeta, obs) = state.split_at_mut(off);
        zeta.copy_from_slice(&out.virtual_control[..off]);
        self.observer.initial_state(self.w0, obs);
        Ok(())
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
        checked_law(self, t, x, r, state, rate)
    }

    #[inline]
    fn control(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<F, CoreError> {
        checked_law(self, t, x, r, state, rate).map(|out| out.mu)
    }
}

impl<F: Real> UncheckedLaw<F> for ProposedController<F> {
    #[inline(always)]
    fn lengths(&self) -> (usize, usize) {
        (self.order, self.state_len())
    }

    /// [`law`](Self::law) with the order as a constant for $n = 2, 3$: its loops (and the
    /// basis's over the inputs) then have constant trip counts and unroll. $n = 2$, the paper's
    /// case, inline; the others out of line ([`law_above_two`](Self::law_above_two)).
    #[inline(always)]
    fn write(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        if self.order == 2 {
            return self.law(t, &x[..2], r, state, rate, out);
        }
        // The other orders into an output of their own, copied whole. Inline, and into `out`,
        // their loops would index `out`'s arrays at run time (n = 3 too, in `chain`'s loop),
        // which keeps `out` in memory for n = 2 as well, where every index is a constant and
        // the terms `control` does not return are otherwise removed: 623 instructions per
        // `control` against 596 this way, `evaluate` 839 against 771 (callgrind).
        let (outcome, own) = self.law_above_two(t, x, r, state, rate);
        *out = own;
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_state(c: &ProposedController<f64>) -> ([f64; 2], Reference<f64>, [f64; 13]) {
        let x = [5.0, 0.2];
        let r = Reference {
            yd: 0.0,
            yd_dot: 1.0,
        };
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
        assert!(out.s[0].abs() < 1e-15, "e(0) = 5 is mid-funnel");
        // ξ̄_2(0) = -k1·0 - c(0) + ξ̇_d(0), c = -ḣ_low - ν(ḣ_up - ḣ_low).
        let hl_dot = 2.0 * (-0.05 - 3.6) / 15.0;
        let hu_dot = 2.0 * (0.05 - 6.4) / 15.0;
        let c0 = -hl_dot - 0.5 * (hu_dot - hl_dot);
        assert!((z[0] - (-c0 + 1.0)).abs() < 1e-14);
        // σ(0) = w(0) - ξ_2(0) = -0.2; s_2 = ξ_2 - ζ_1 + σ.
        assert_eq!(out.sigma, Some(-0.2));
        assert!((out.s[1] - (0.2 - z[0] - 0.2)).abs() < 1e-15);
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

        let hl = |t: f64| {
            (
                -0.05,
                3.6,
                (3.6 + 0.05) / 225.0,
                2.0 * (-0.05 - 3.6) / 15.0,
                t,
            )
        };
        let (_, l0, l2, l1, _) = hl(t);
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
        let mut w = [0.0; 11];
        for (l, wl) in w.iter_mut().enumerate() {
            let l = (l + 1) as f64;
            *wl = x
                .iter()
                .map(|&v| (-(v + 6.0 - l).powi(2) / 2.0).exp())
                .product();
        }
        let sw: f64 = w.iter().sum();
        let theta_phi: f64 = w.iter().zip(&z[2..]).map(|(a, b)| a / sw * b).sum();
        let sg = |a: f64| sigma.signum() * sigma.abs().powf(a);
        let fhat = -5.0 * sg(47.0 / 51.0) - 5.0 * sg(55.0 / 51.0) - 0.5 * sigma + theta_phi;
        let s2 = x[1] - z[0] + sigma;
        let mu = (-5.0 * s2 - fhat + zeta_dot - s1) / 5.0;

        let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * (1.0 + b.abs());
        assert!(close(out.s[0], s1));
        assert!(close(out.virtual_control[0], xi2_bar));
        assert!(close(rate[0], zeta_dot));
        assert!(close(out.fhat, fhat));
        assert!(close(out.s[1], s2));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert!(close(rate[1], fhat + 5.0 * mu));
        for l in 0..11 {
            assert!(close(rate[2 + l], -sigma * w[l] / sw - 0.5 * z[2 + l]));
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

    /// `write`'s arms (n = 2 inline, n = 3 with the order a constant, out of line, and
    /// the run-time order) give what the run-time-length `law` gives, bit for bit, every term.
    #[test]
    fn every_order_dispatch_matches_the_run_time_law_bit_for_bit() {
        for n in 2..=5 {
            let k: Vec<f64> = (0..n).map(|i| 2.0 + i as f64).collect();
            let tau: Vec<f64> = (1..n).map(|i| 5.0 * (i + 1) as f64).collect();
            let c = symmetric_funnel_controller(&k, &tau, 0.1);
            let x: Vec<f64> = (0..n).map(|i| 0.3 - 0.17 * i as f64).collect();
            let r = Reference {
                yd: 0.25,
                yd_dot: 0.4,
            };
            let len = c.state_len();
            let mut z = vec![0.0; len];
            c.initial_state(0.0, &x, r, &mut z).unwrap();
            // Off the initial point: filters off their inputs, weights off zero.
            for (j, zj) in z.iter_mut().enumerate() {
                *zj += 0.01 * (j as f64 + 1.0);
            }
            for t in [0.5, 4.0] {
                let mut rate = vec![0.0; len];
                let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();
                let mut rate_law = vec![0.0; len];
                let mut out_law = ControlOutput::default();
                c.law(t, &x, r, &z, &mut rate_law, &mut out_law).unwrap();
                assert_eq!(out, out_law, "n = {n}, t = {t}");
                assert_eq!(
                    rate.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    rate_law.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "n = {n}, t = {t}"
                );
                let mut rate_control = vec![0.0; len];
                let mu = c.control(t, &x, r, &z, &mut rate_control).unwrap();
                assert_eq!(mu.to_bits(), out_law.mu.to_bits(), "n = {n}, t = {t}");
                assert_eq!(rate_control, rate_law, "n = {n}, t = {t}");
                assert!(
                    out.s[..n].iter().all(|s| *s != 0.0),
                    "n = {n}: every s_i set"
                );
            }
        }
    }

    #[test]
    fn third_order_chain_follows_3_3_to_3_7() {
        let c = symmetric_funnel_controller(&[2.0, 3.0, 4.0], &[10.0, 15.0], 0.0);
        assert_eq!(c.state_len(), 2 + 1 + 11);
        let x = [0.5_f64, -0.2, 0.3];
        let r = Reference {
            yd: 0.1,
            yd_dot: 0.4,
        };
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
        assert!((out.s[1] - s2).abs() < 1e-15);
        assert!((z[1] - (-3.0 * s2 - out.s[0])).abs() < 1e-14);
        // (3.6)-(3.7).
        let s3 = x[2] - z[1] + out.sigma.unwrap();
        assert!((out.s[2] - s3).abs() < 1e-15);
        let mu = (-4.0 * s3 - out.fhat + 0.0 - s2) / 2.0;
        assert!((out.mu - mu).abs() < 1e-13);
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
