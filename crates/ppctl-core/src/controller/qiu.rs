//! Qiu et al.'s finite-time funnel controller with a nonlinear disturbance observer, as the
//! paper restates it in (4.3), with the corrections of `docs/method.md`, for $n = 2$.
//!
//! With $\dot s_1 = b(\xi_2 - \dot\xi_d + c)$ from the tan-type transformation
//! ($b = \pi(1+s_1^2)/(2q)$, $c = -(2\dot q/\pi)\arctan s_1$):
//! $$\bar\xi_2 = -\frac{c_1}{b}\operatorname{sig}^{2\eta-1}(s_1) - b\,s_1 + \dot\xi_d - c$$
//! $$s_2 = \xi_2 - \zeta_1,\quad \dot\zeta_1 = -\tau_1(\zeta_1 - \bar\xi_2),\quad
//! \mu = \frac{-c_2\operatorname{sig}^{2\eta-1}(s_2) - \tfrac32 s_2 - \hat\theta^T\varphi - \hat d + \dot\zeta_1}{m}$$
//!
//! With $\eta = 1/2$ the power is 0 and $\operatorname{sig}^0$ is the sign function: the chatter
//! of Fig. 6(a).

use super::{
    check_initial_inputs, check_lengths, command_filters, finite_output, ControlOutput, Controller,
    Reference, Spec,
};
use crate::error::{finite, positive};
use crate::filter::FirstOrderFilter;
use crate::funnel::{ErrorTransform, FractionalFunnel, Funnel, TanTransform};
use crate::fuzzy::{GaussianBasis, RuleBase};
use crate::observer::NonlinearObserver;
use crate::sig::sig;
use crate::{CoreError, Real, Requirement};

/// Qiu's controller (4.3). State: `[ζ_1, κ̂, θ̂_1, …, θ̂_R]`.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $n = 2$, $q(t)$ and $\tan$, $m$ | `spec` ([`Spec`]) | (4.3), (2.3) |
/// | $c_1, c_2$ | `c1`, `c2` | (4.3) |
/// | $\eta$ | `eta` | (4.3), $\eta \in [1/2, 1]$ |
/// | $\tau_1$ | `filter` | (4.3) |
/// | $\delta, \gamma, \varphi$ | `observer` | (4.3), (4.4) |
/// | $\hat\kappa(0)$ | `kappa0` | Section 4: 0 |
///
/// Its terms ([`ControlOutput::terms`]), recorded under these names:
///
/// | entry | symbol | name |
/// |---|---|---|
/// | 0, 1 | $s_1 = \tan\frac{\pi e}{2q}$, $s_2 = \xi_2 - \zeta_1$ | `s1`, `s2` |
/// | 2 | $\bar\xi_2$ | `alpha2` |
/// | 3 | $\hat d$ | `dhat` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QiuController<F> {
    spec: Spec<F>,
    c1: F,
    c2: F,
    eta: F,
    filter: FirstOrderFilter<F>,
    observer: NonlinearObserver<F>,
    kappa0: F,
}

impl<F: Real> QiuController<F> {
    /// Validates $c_1, c_2, m > 0$, $\eta \in [1/2, 1]$, and a basis over the 2 states.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        c1: F,
        c2: F,
        eta: F,
        tau1: F,
        funnel: Funnel<F>,
        observer: NonlinearObserver<F>,
        slope: F,
        kappa0: F,
    ) -> Result<Self, CoreError> {
        if !(eta >= F::lit(0.5) && eta <= F::one()) {
            return Err(CoreError::InvalidParameter {
                name: "eta",
                index: None,
                value: eta.as_f64(),
                requirement: Requirement::Between(0.5, 1.0),
            });
        }
        if observer.basis().inputs() != 2 {
            return Err(CoreError::DimensionMismatch {
                what: "fuzzy basis inputs (Qiu's controller is for n = 2)",
                expected: 2,
                found: observer.basis().inputs(),
            });
        }
        Ok(Self {
            c1: positive("c1", None, c1)?,
            c2: positive("c2", None, c2)?,
            eta,
            filter: command_filters(&[tau1])?[0],
            observer,
            spec: Spec::new(2, funnel, slope)?,
            kappa0: finite("kappa0", None, kappa0)?,
        })
    }

    /// The paper's (4.3) parameters with preset time `ts` (10 in the paper): $l = 10/13$,
    /// $q_0 = 5.9$, $q_\infty = 0.05$ (**choice**), $\eta = 1/2$, $c_1 = c_2 = 5$, $\tau_1 = 20$,
    /// $\delta = 5$, $\gamma = 0.5$, 11 paired rules, $m = 5$, $\hat\kappa(0) = 0$.
    pub fn paper(ts: F) -> Result<Self, CoreError> {
        let l = F::lit;
        let funnel =
            TanTransform::new(FractionalFunnel::new(l(5.9), l(0.05), l(10.0 / 13.0), ts)?.into())?;
        let observer =
            NonlinearObserver::new(l(5.0), l(0.5), GaussianBasis::paper(2, RuleBase::Paired)?)?;
        Self::new(
            l(5.0),
            l(5.0),
            l(0.5),
            l(20.0),
            funnel.into(),
            observer,
            l(5.0),
            F::zero(),
        )
    }

    /// The power $2\eta - 1$ of both $\operatorname{sig}$ terms.
    fn power(&self) -> F {
        F::lit(2.0) * self.eta - F::one()
    }

    /// $\bar\xi_2$ for the transformed error.
    fn virtual_control(&self, s1: F, b: F, c: F, yd_dot: F) -> F {
        -self.c1 * sig(s1, self.power()) / b - b * s1 + yd_dot - c
    }

    /// (4.3) into `out` and the rates of the internal state into `rate`, on slices of the right
    /// lengths; $\mu$ may be non-finite (see [`finite_output`]).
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
        let e = self.spec.funnel.transform(t, x[0] - r.yd)?;
        let xi2_bar = self.virtual_control(e.s, e.b, e.c, r.yd_dot);
        let zeta = state[0];
        let zeta_rate = self.filter.rate(zeta, xi2_bar);
        rate[0] = zeta_rate;
        let s2 = x[1] - zeta;
        let est = self.observer.estimate(x, s2, &state[1..], &mut rate[1..]);
        let m = self.spec.slope;
        let mu = (-self.c2 * sig(s2, self.power()) - F::lit(1.5) * s2 - est.theta_phi - est.dhat
            + zeta_rate)
            / m;
        rate[1] = self.observer.kappa_dot(&est, m * mu);

        out.mu = mu;
        out.error = e;
        out.fhat = Some(est.fhat);
        out.terms[0] = e.s;
        out.terms[1] = s2;
        out.terms[2] = xi2_bar;
        out.terms[3] = est.dhat;
        Ok(())
    }
}

impl<F: Real> Controller<F> for QiuController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        1 + self.observer.state_len()
    }

    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        match index {
            0 => ("zeta", Some(1)),
            1 => ("kappa", None),
            i => ("theta", Some(i - 1)),
        }
    }

    /// $s_1, s_2, \bar\xi_2, \hat d$.
    fn term_count(&self) -> usize {
        4
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        match index {
            0 => ("s", Some(1)),
            1 => ("s", Some(2)),
            2 => ("alpha", Some(2)),
            _ => ("dhat", None),
        }
    }

    /// The filter starts on its input, $\zeta_1(0) = \bar\xi_2(0)$; the observer at
    /// $[\hat\kappa_0, 0, \dots, 0]$.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        let e = self.spec.funnel.transform(t, x[0] - r.yd)?;
        state[0] = self.virtual_control(e.s, e.b, e.c, r.yd_dot);
        self.observer.initial_state(self.kappa0, &mut state[1..]);
        Ok(())
    }

    /// The law (4.3) after the length checks; a non-finite $\mu$ is an error.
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
        check_lengths(2, self.state_len(), x, state, Some(rate))?;
        let law = self.law(t, &x[..2], r, state, rate, out);
        finite_output(law, out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fuzzy::test_support::direct_paired;

    #[test]
    fn matches_a_hand_evaluation_of_4_3() {
        let c = QiuController::paper(10.0).unwrap();
        assert_eq!(c.state_len(), 13);
        let r = Reference::new(0.3f64.sin(), 0.3f64.cos());
        let x = [2.0, -1.0];
        let mut z = [0.0; 13];
        c.initial_state(0.3, &x, r, &mut z).unwrap();
        z[0] += 0.25;
        z[1] = -0.4;
        for (j, th) in z[2..].iter_mut().enumerate() {
            *th = 0.1 * j as f64 - 0.5;
        }
        let t = 0.3;
        let mut rate = [0.0; 13];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();

        let (q0, qi, l, ts) = (5.9f64, 0.05, 10.0 / 13.0, 10.0);
        let varpi = q0.powf(l) / (l * ts);
        let q = (q0.powf(l) - l * varpi * t).powf(1.0 / l) + qi;
        let q_dot = -varpi * (q0.powf(l) - l * varpi * t).powf(1.0 / l - 1.0);
        let pi = core::f64::consts::PI;
        let e = x[0] - r.yd;
        let s1 = (pi * e / (2.0 * q)).tan();
        let xi2_bar = -(2.0 * q / (pi * (1.0 + s1 * s1))) * 5.0 * s1.signum()
            - (pi * (1.0 + s1 * s1) / (2.0 * q)) * s1
            + r.yd_dot
            + (2.0 * q_dot / pi) * s1.atan();
        let zeta_dot = -20.0 * (z[0] - xi2_bar);
        let s2 = x[1] - z[0];
        let phi = direct_paired(&x);
        let theta_phi: f64 = phi.iter().zip(&z[2..]).map(|(p, th)| p * th).sum();
        let dhat = z[1] + 5.0 * x[1];
        let mu = (-5.0 * s2.signum() - 1.5 * s2 - theta_phi - dhat + zeta_dot) / 5.0;
        let kappa_dot = -5.0 * (theta_phi + z[1] + 5.0 * x[1] + 5.0 * mu);

        let close = |a: f64, b: f64| (a - b).abs() < 1e-11 * (1.0 + b.abs());
        // [s1, s2, ξ̄2, d̂].
        assert!(close(out.terms[0], s1));
        assert!(close(out.terms[1], s2));
        assert!(
            close(out.terms[2], xi2_bar),
            "{} vs {xi2_bar}",
            out.terms[2]
        );
        assert!(close(out.terms[3], dhat));
        assert!(close(rate[0], zeta_dot));
        assert!(close(out.mu, mu));
        assert!(close(rate[1], kappa_dot));
        assert!(close(out.fhat.unwrap(), theta_phi + dhat));
        for k in 0..11 {
            assert!(close(rate[2 + k], s2 * phi[k] - 0.5 * z[2 + k]));
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let good = QiuController::<f64>::paper(10.0).unwrap();
        let (f, o) = (good.spec.funnel, good.observer);
        assert!(QiuController::new(5.0, 5.0, 0.4, 20.0, f, o, 5.0, 0.0).is_err());
        assert!(QiuController::new(5.0, 5.0, 0.5, -1.0, f, o, 5.0, 0.0).is_err());
        assert!(QiuController::new(0.0, 5.0, 0.5, 20.0, f, o, 5.0, 0.0).is_err());
        assert!(QiuController::paper(0.0).is_err());
    }
}
