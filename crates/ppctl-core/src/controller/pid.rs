//! A PID controller on the output error with a filtered derivative and back-calculation
//! anti-windup: the baseline a practitioner tunes first.
//!
//! Following K. J. Åström and T. Hägglund, *Advanced PID Control*, ISA, 2006, §3.5 (the
//! derivative filter) and §13 (back-calculation), on the error $\varepsilon = -e = \xi_d - \xi_1$:
//! $$v = K_p\varepsilon + I + D,\qquad \mu = \operatorname{sat}(v),\qquad
//! \dot I = K_i\varepsilon + \frac{\operatorname{sat}(v) - v}{T_t}$$
//! $$D = \frac{K_d\,s}{1 + sT_f}\,\varepsilon,\qquad T_f = \frac{T_d}{N},\quad T_d = \frac{K_d}{K_p},$$
//! realised with one filter state $x_f$:
//! $$\dot x_f = \frac{\varepsilon - x_f}{T_f},\qquad D = K_d\,\frac{\varepsilon - x_f}{T_f} = K_pN(\varepsilon - x_f).$$
//! $\operatorname{sat}$ clamps to $[\mu_{min}, \mu_{max}]$ when limits are given and is the
//! identity otherwise; then $\operatorname{sat}(v) - v = 0$ and the anti-windup term vanishes.
//! Åström & Hägglund's rule of thumb for the tracking time is $T_t = \sqrt{T_iT_d}$,
//! $T_i = K_p/K_i$.
//!
//! **What the law reads (fairness).** $\xi_1$ and $\xi_d$ only: no $\dot\xi_d$, no other
//! state, no funnel, no $m$, $f$, $d$ or dead-zone. The funnel only judges the run: the error is
//! reported with [`ErrorTransform::position`], so leaving the funnel is not an error here.
//!
//! **Choices.**
//! - **Input gain:** $\mu = \operatorname{sat}(v)$, no division by $m$: the gains are in units
//!   of $\mu$ and absorb the input gain; $m$ is kept for [`Controller::slope`] only.
//! - **No derivative action** ($K_d = 0$): $D = 0$ and $1/T_f$ is taken as 0, so $x_f$ stays
//!   where it started (integrated, harmlessly, with rate 0). $K_d > 0$ requires $K_p > 0$
//!   ($T_d = K_d/K_p$).
//! - **Start:** $I(0) = 0$ and $x_f(0) = \varepsilon(0)$, so $D(0) = 0$: no derivative kick at
//!   the start.
//! - **Derivative on the error**, not on the measurement alone (the standard form above).
//! - **Outputs** ([`ControlOutput::terms`]): the three actions $P = K_p\varepsilon$, $I$, $D$
//!   as `p_term`, `i_term`, `d_term` (not `d`, the disturbance's column), and the unsaturated
//!   output $v$ as `v`; `fhat` is `None`.
//! - **Any order** $n \ge 1$: PID feeds back the output error only.

use super::{
    check_finite, check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller,
    Reference, Spec, MAX_ORDER,
};
use crate::error::{finite, positive};
use crate::funnel::{ErrorTransform, Funnel};
use crate::{CoreError, Quantity, Real, Requirement};

/// The PID controller. State: `[I, x_f]`.
///
/// | symbol | field | Åström & Hägglund / scenario key |
/// |---|---|---|
/// | $K_p$ | `kp` | §3.5 / `kp` |
/// | $K_i$ | `ki` | §3.5 / `ki` |
/// | $K_d$ | `kd` | §3.5 / `kd` |
/// | $N$ | `filter` | §3.5, $T_f = T_d/N$ / `filter` |
/// | $T_t$ | `tt` | §13 / `tt` |
/// | $\mu_{min}, \mu_{max}$ | `limits` | §13 / `mu_min`, `mu_max` |
/// | $K_d/T_f = K_pN$ | `d_gain` | §3.5 (0 if $K_d = 0$) |
/// | $1/T_f$ | `filter_rate` | §3.5 (0 if $K_d = 0$) |
/// | $n$, the scenario's funnel, $m$ | `spec` ([`Spec`]) | the plant's order; judges the run only; not read by the law / `slope` |
///
/// Its terms ([`ControlOutput::terms`]), recorded under these names:
///
/// | entry | symbol | name |
/// |---|---|---|
/// | 0 | $P = K_p\varepsilon$ | `p_term` |
/// | 1 | $I$ | `i_term` |
/// | 2 | $D = K_pN(\varepsilon - x_f)$ | `d_term` |
/// | 3 | $v = P + I + D$ | `v` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidController<F> {
    spec: Spec<F>,
    kp: F,
    ki: F,
    kd: F,
    filter: F,
    tt: F,
    limits: Option<(F, F)>,
    d_gain: F,
    filter_rate: F,
}

/// Checks that `value` is finite and not negative.
fn non_negative<F: Real>(name: &'static str, value: F) -> Result<F, CoreError> {
    if value.is_finite() && value >= F::zero() {
        Ok(value)
    } else {
        Err(CoreError::InvalidParameter {
            name,
            index: None,
            value: value.as_f64(),
            requirement: Requirement::NonNegative,
        })
    }
}

impl<F: Real> PidController<F> {
    /// The PID for a chain of order `n` (1..=[`MAX_ORDER`]): $K_p, K_i, K_d \ge 0$ (and
    /// $K_p > 0$ if $K_d > 0$), $N > 0$, $T_t > 0$, `limits` $(\mu_{min}, \mu_{max})$ finite
    /// with $\mu_{min} < \mu_{max}$, $m > 0$; a bad one is named by its scenario key.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        n: usize,
        kp: F,
        ki: F,
        kd: F,
        filter: F,
        tt: F,
        limits: Option<(F, F)>,
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        if !(1..=MAX_ORDER).contains(&n) {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: n as f64,
                requirement: Requirement::Between(1.0, MAX_ORDER as f64),
            });
        }
        let kp = non_negative("kp", kp)?;
        let ki = non_negative("ki", ki)?;
        let kd = non_negative("kd", kd)?;
        let filter = positive("filter", None, filter)?;
        let tt = positive("tt", None, tt)?;
        let (d_gain, filter_rate) = if kd > F::zero() {
            positive("kp", None, kp)?;
            (kp * filter, kp * filter / kd)
        } else {
            (F::zero(), F::zero())
        };
        if let Some((lo, hi)) = limits {
            finite("mu_min", None, lo)?;
            finite("mu_max", None, hi)?;
            if !(lo < hi) {
                return Err(CoreError::InvalidParameter {
                    name: "mu_min",
                    index: None,
                    value: lo.as_f64(),
                    requirement: Requirement::LessThan("mu_max"),
                });
            }
        }
        Ok(Self {
            spec: Spec::new(n, funnel, slope)?,
            kp,
            ki,
            kd,
            filter,
            tt,
            limits,
            d_gain,
            filter_rate,
        })
    }

    /// $(K_p, K_i, K_d)$.
    pub fn gains(&self) -> (F, F, F) {
        (self.kp, self.ki, self.kd)
    }

    /// $N$ and $T_t$.
    pub fn filter_and_tracking_time(&self) -> (F, F) {
        (self.filter, self.tt)
    }

    /// $(\mu_{min}, \mu_{max})$, if $\mu$ is saturated.
    pub fn limits(&self) -> Option<(F, F)> {
        self.limits
    }

    /// $\operatorname{sat}(v)$; a NaN stays NaN (comparisons, not `min`/`max`, which would
    /// hide it).
    #[inline(always)]
    fn saturate(&self, v: F) -> F {
        match self.limits {
            Some((lo, _)) if v < lo => lo,
            Some((_, hi)) if v > hi => hi,
            _ => v,
        }
    }

    /// The law into `out` and $[\dot I, \dot x_f]$ into `rate`, on slices of the right
    /// lengths.
    #[inline(always)]
    fn law(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) {
        let e = x[0] - r.yd;
        let eps = -e;
        let (i, xf) = (state[0], state[1]);
        // §3.5: D = K_d s/(1 + s T_f) ε = (K_d/T_f)(ε - x_f).
        let p = self.kp * eps;
        let d = self.d_gain * (eps - xf);
        let v = p + i + d;
        let mu = self.saturate(v);
        // §13: back-calculation; (sat(v) - v) is exactly 0 while unsaturated.
        rate[0] = self.ki * eps + (mu - v) / self.tt;
        rate[1] = self.filter_rate * (eps - xf);

        out.mu = mu;
        out.error = self.spec.funnel.position(t, e);
        out.terms[..4].copy_from_slice(&[p, i, d, v]);
    }
}

/// [`Controller::slope`] is $m$, which the law does not read.
impl<F: Real> Controller<F> for PidController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        2
    }

    /// $\xi_d$ only.
    fn reference_order(&self) -> usize {
        0
    }

    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        match index {
            0 => ("i", None),
            _ => ("xf", None),
        }
    }

    /// $P$, $I$, $D$, $v$.
    fn term_count(&self) -> usize {
        4
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        match index {
            0 => ("p_term", None),
            1 => ("i_term", None),
            2 => ("d_term", None),
            _ => ("v", None),
        }
    }

    /// $I(0) = 0$, $x_f(0) = \varepsilon(0)$: no derivative kick.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        state[0] = F::zero();
        state[1] = r.yd - x[0];
        Ok(())
    }

    /// The law after the checks. It reads only $\xi_1$ and $\xi_d$, and clamps $v$, so a
    /// non-finite input need not reach $\mu$: every input is checked first, in the order
    /// plant state, reference, controller state, so that it is an error as the trait says.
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
        check_lengths(self.spec.order, 2, x, state, Some(rate))?;
        check_initial_inputs(self, t, x, r, state)?;
        check_finite(t, state, Quantity::ControllerState)?;
        self.law(t, x, r, state, rate, out);
        finite_output(Ok(()), out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::test_support::{close_or_small as close, paper_funnel};

    /// Åström & Hägglund's equations, written from the definitions: μ, v, D, İ, ẋ_f.
    #[allow(clippy::too_many_arguments)]
    fn by_hand(
        kp: f64,
        ki: f64,
        kd: f64,
        n_filter: f64,
        tt: f64,
        limits: Option<(f64, f64)>,
        eps: f64,
        i: f64,
        xf: f64,
    ) -> [f64; 5] {
        let td = kd / kp;
        let tf = td / n_filter;
        let d = kd * (eps - xf) / tf;
        let v = kp * eps + i + d;
        let mu = match limits {
            Some((lo, hi)) => v.clamp(lo, hi),
            None => v,
        };
        [mu, v, d, ki * eps + (mu - v) / tt, (eps - xf) / tf]
    }

    /// Hand evaluations for n = 2 and n = 3, with the upper limit, the lower limit and no limit
    /// active, and without limits, so the back-calculation term is checked both ways.
    #[test]
    fn matches_a_hand_evaluation() {
        let (kp, ki, kd, nf, tt) = (2.0, 1.5, 0.4, 10.0, 0.8);
        let limits = Some((-5.0, 4.0));
        let t = 0.7;
        let mut r = Reference::new(1.2, 0.5);
        r.higher[0] = -0.3;
        let xs: [&[f64]; 2] = [&[0.3, -0.8], &[0.3, -0.8, 0.45]];
        // v = 10.4 (above), 3.4 (inside), -5.9 (below) for ε = 0.9.
        let states = [[0.6, 0.5], [-0.4, 0.8], [-1.7, 1.2]];
        for x in xs {
            let n = x.len();
            for lim in [limits, None] {
                let c =
                    PidController::new(n, kp, ki, kd, nf, tt, lim, paper_funnel(), 5.0).unwrap();
                assert_eq!((c.order(), c.state_len(), c.reference_order()), (n, 2, 0));
                for z in states {
                    let mut rate = [0.0; 2];
                    let out = c.evaluate(t, x, r, &z, &mut rate).unwrap();
                    let eps = r.yd - x[0];
                    let [mu, v, d, i_dot, xf_dot] =
                        by_hand(kp, ki, kd, nf, tt, lim, eps, z[0], z[1]);
                    let what = format!("n = {n}, limits {lim:?}, z = {z:?}");
                    assert!(close(out.mu, mu), "{what}: μ {} vs {mu}", out.mu);
                    assert!(close(rate[0], i_dot), "{what}: İ {} vs {i_dot}", rate[0]);
                    assert!(close(rate[1], xf_dot), "{what}");
                    assert!(close(out.terms[0], kp * eps));
                    assert_eq!(out.terms[1], z[0]);
                    assert!(close(out.terms[2], d));
                    assert!(close(out.terms[3], v));
                    assert_eq!(out.fhat, None);
                    if lim.is_none() {
                        assert_eq!(rate[0], ki * eps, "no limits, no anti-windup term");
                    }
                    if lim.is_some() && !(-5.0..=4.0).contains(&v) {
                        // The back-calculation term is there and pulls I towards the limit.
                        assert!((rate[0] - ki * eps).abs() > 1.0, "{what}");
                        assert_eq!(out.mu, v.clamp(-5.0, 4.0));
                    }
                }
            }
        }
    }

    /// $K_d = 0$ gives $D = 0$ with $x_f$ at rest, for n = 1 as for any order.
    #[test]
    fn first_order_without_derivative_action() {
        let c = PidController::new(1, 2.0, 1.5, 0.0, 10.0, 0.8, None, paper_funnel(), 5.0).unwrap();
        let (t, x, r, z) = (0.7, [0.3], Reference::new(1.2, 0.5), [0.6, -3.0]);
        let mut rate = [0.0; 2];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();
        let eps = r.yd - x[0];
        assert!(close(out.mu, 2.0 * eps + 0.6));
        assert_eq!(rate, [1.5 * eps, 0.0]);
        assert_eq!(out.terms[..4], [2.0 * eps, 0.6, 0.0, 2.0 * eps + 0.6]);
        let labels: Vec<_> = (0..c.term_count()).map(|i| c.term_label(i)).collect();
        assert_eq!(
            labels,
            [
                ("p_term", None),
                ("i_term", None),
                ("d_term", None),
                ("v", None)
            ]
        );
        assert_eq!(c.state_label(0), ("i", None));
        assert_eq!(c.state_label(1), ("xf", None));
    }

    #[test]
    fn starts_without_a_derivative_kick() {
        let c = PidController::new(2, 2.0, 1.5, 0.4, 10.0, 0.8, None, paper_funnel(), 5.0).unwrap();
        let (x, r) = ([5.0, 0.2], Reference::new(0.0, 1.0));
        let mut z = [9.0; 2];
        c.initial_state(0.0, &x, r, &mut z).unwrap();
        assert_eq!(z, [0.0, -5.0]);
        let mut rate = [0.0; 2];
        let out = c.evaluate(0.0, &x, r, &z, &mut rate).unwrap();
        assert_eq!(out.terms[2], 0.0, "D(0) = 0");
        assert_eq!(out.mu, 2.0 * -5.0);
        assert_eq!(rate[1], 0.0);
    }

    #[test]
    fn rejects_bad_parameters() {
        let f = paper_funnel();
        let named = |r: Result<PidController<f64>, CoreError>, key: &str| match r {
            Err(CoreError::InvalidParameter {
                name, index: None, ..
            }) => assert_eq!(name, key),
            other => panic!("{key}: {other:?}"),
        };
        let lim = Some((-1.0, 1.0));
        let new =
            |n, kp, ki, kd, nf, tt, lim, m| PidController::new(n, kp, ki, kd, nf, tt, lim, f, m);
        named(new(2, -1.0, 1.0, 0.0, 10.0, 1.0, lim, 5.0), "kp");
        named(new(2, f64::NAN, 1.0, 0.0, 10.0, 1.0, lim, 5.0), "kp");
        named(new(2, 0.0, 1.0, 0.5, 10.0, 1.0, lim, 5.0), "kp");
        named(new(2, 1.0, -0.1, 0.5, 10.0, 1.0, lim, 5.0), "ki");
        named(new(2, 1.0, 1.0, -0.5, 10.0, 1.0, lim, 5.0), "kd");
        named(new(2, 1.0, 1.0, f64::INFINITY, 10.0, 1.0, lim, 5.0), "kd");
        named(new(2, 1.0, 1.0, 0.5, 0.0, 1.0, lim, 5.0), "filter");
        named(new(2, 1.0, 1.0, 0.5, 10.0, 0.0, lim, 5.0), "tt");
        named(new(2, 1.0, 1.0, 0.5, 10.0, f64::NAN, lim, 5.0), "tt");
        named(
            new(2, 1.0, 1.0, 0.5, 10.0, 1.0, Some((1.0, 1.0)), 5.0),
            "mu_min",
        );
        named(
            new(2, 1.0, 1.0, 0.5, 10.0, 1.0, Some((2.0, 1.0)), 5.0),
            "mu_min",
        );
        named(
            new(
                2,
                1.0,
                1.0,
                0.5,
                10.0,
                1.0,
                Some((f64::NEG_INFINITY, 1.0)),
                5.0,
            ),
            "mu_min",
        );
        named(
            new(2, 1.0, 1.0, 0.5, 10.0, 1.0, Some((-1.0, f64::NAN)), 5.0),
            "mu_max",
        );
        named(new(2, 1.0, 1.0, 0.5, 10.0, 1.0, lim, -5.0), "m");
        named(new(0, 1.0, 1.0, 0.5, 10.0, 1.0, lim, 5.0), "order");
        named(
            new(MAX_ORDER + 1, 1.0, 1.0, 0.5, 10.0, 1.0, lim, 5.0),
            "order",
        );
        // Zero gains are allowed: a pure I or pure P controller.
        assert!(new(2, 0.0, 1.0, 0.0, 10.0, 1.0, None, 5.0).is_ok());
        assert!(new(MAX_ORDER, 1.0, 0.0, 0.0, 10.0, 1.0, lim, 5.0).is_ok());
    }

    /// The funnel judges, it does not stop: outside it, `evaluate` is `Ok` with $\nu > 1$.
    #[test]
    fn leaving_the_funnel_is_not_an_error() {
        let c = PidController::new(2, 2.0, 1.5, 0.4, 10.0, 0.8, None, paper_funnel(), 5.0).unwrap();
        let (x, r) = ([7.0, 0.2], Reference::new(0.0, 1.0));
        let mut rate = [0.0; 2];
        let out = c.evaluate(0.0, &x, r, &[0.0, -7.0], &mut rate).unwrap();
        assert!((out.error.nu - (7.0 - 3.6) / 2.8).abs() < 1e-15 && out.error.nu > 1.0);
        assert_eq!(
            (out.error.lower, out.error.upper, out.error.e),
            (3.6, 6.4, 7.0)
        );
    }

    /// Every input is checked, though the law reads only ξ_1, ξ_d and the state, and clamps.
    #[test]
    fn non_finite_inputs_are_errors() {
        let c = PidController::new(
            2,
            2.0,
            1.5,
            0.0,
            10.0,
            0.8,
            Some((-1.0, 1.0)),
            paper_funnel(),
            5.0,
        )
        .unwrap();
        let (x, r, z) = ([5.0, 0.2], Reference::new(0.0, 1.0), [0.1, -5.0]);
        let mut rate = [0.0; 2];
        let err = |x: &[f64], r, z: &[f64]| {
            let mut rate = [0.0; 2];
            match c.evaluate(0.0, x, r, z, &mut rate).unwrap_err() {
                CoreError::NonFinite {
                    quantity, index, ..
                } => (quantity, index),
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(err(&[5.0, f64::NAN], r, &z), (Quantity::PlantState, 1));
        assert_eq!(
            err(&x, Reference::new(0.0, f64::INFINITY), &z),
            (Quantity::Reference, 1)
        );
        assert_eq!(
            err(&x, r, &[f64::INFINITY, -5.0]),
            (Quantity::ControllerState, 0)
        );
        assert_eq!(err(&x, r, &[0.1, f64::NAN]), (Quantity::ControllerState, 1));
        assert!(c.evaluate(0.0, &x, r, &z, &mut rate).is_ok());
        assert!(c.evaluate(0.0, &x, r, &z[..1], &mut rate[..1]).is_err());
    }
}
