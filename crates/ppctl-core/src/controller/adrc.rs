//! Linear active disturbance rejection control (ADRC): an extended state observer of order
//! $n + 1$ estimates the chain's states and its total disturbance, which the law cancels.
//!
//! Gao, "Scaling and bandwidth-parameterization based controller tuning", ACC 2003; Han, "From
//! PID to active disturbance rejection control", IEEE TIE 56(3), 2009. On the measured output
//! $y = \xi_1$, with $b_0$ the nominal input gain:
//! $$\dot z_i = z_{i+1} - \beta_i (z_1 - y)\ (i < n),\qquad
//! \dot z_n = z_{n+1} - \beta_n (z_1 - y) + b_0\mu,\qquad
//! \dot z_{n+1} = -\beta_{n+1}(z_1 - y)$$
//! $$\mu = \frac{u_0 - z_{n+1}}{b_0},\qquad
//! u_0 = \xi_d^{(n)} - \sum_{i=1}^{n} \kappa_i \big(z_i - \xi_d^{(i-1)}\big)$$
//! with the bandwidth parameterisation
//! $$\beta_i = \binom{n+1}{i}\omega_o^i,\qquad \kappa_i = \binom{n}{i-1}\omega_c^{\,n-i+1}$$
//! ($n = 2$: $\beta = (3\omega_o, 3\omega_o^2, \omega_o^3)$, $\kappa_1 = \omega_c^2$,
//! $\kappa_2 = 2\omega_c$). Writing the plant as $\dot\xi_n = \bar f + b_0\mu$ with the total
//! disturbance $\bar f = f + \Delta\mu + d$ ($b_0 = m$, the dead-zone's slope), the observer's
//! error $z - (\xi, \bar f)$ has the characteristic polynomial
//! $s^{n+1} + \beta_1 s^n + \dots + \beta_{n+1} = (s + \omega_o)^{n+1}$, and once
//! $z \approx (\xi, \bar f)$ the tracking error obeys
//! $e^{(n)} + \kappa_n e^{(n-1)} + \dots + \kappa_1 e = 0$, whose polynomial is
//! $(s + \omega_c)^n$. Gao's rule of thumb: $\omega_o \approx 3$–$10\,\omega_c$.
//!
//! **What the law reads** (the baselines' fairness rule): $n$, $b_0 = m$, the
//! reference and its derivatives up to $\xi_d^{(n)}$, and $y = \xi_1$ of the measured state.
//! Not $f$, $d$, the dead-zone's breakpoints, nor the funnel (it only judges the run:
//! [`ControlOutput::error`] is [`ErrorTransform::position`]).
//!
//! **Choices** the standard form leaves open:
//! - **choice** $z(0) = (\xi_1(0), \dots, \xi_n(0), 0)$: the observer starts on the measured
//!   state, with no disturbance estimated. Started elsewhere, its error
//!   $(z_1 - \xi_1)(0)$ is amplified by $\beta_{i}$ (up to $\omega_o^{n+1}$) into the
//!   well-known peaking of $z$ and so of $\mu$; the state is measured, so starting on it reads
//!   nothing the fairness rule forbids.
//! - **choice** the observer is driven by the commanded $b_0\mu$, not by the actuator's output
//!   $u_\mu$, which the law does not know: the dead-zone's $\Delta\mu$ is part of what
//!   $z_{n+1}$ estimates, so [`ControlOutput::fhat`] is $z_{n+1}$, the estimate of $\bar f$.
//! - **choice** only $y = \xi_1$ enters the observer, as in Gao's and Han's form, although the
//!   whole state is measured; $\xi_2, \dots, \xi_n$ are read only at the start.
//! - The error feedback acts on $z_i - \xi_d^{(i-1)}$ with the feedforward $\xi_d^{(n)}$ (the
//!   tracking form of the law), so [`reference_order`](Controller::reference_order) is $n$.
//!
//! The terms recorded ([`ControlOutput::terms`]): $\hat e^{(i)} = z_{i+1} - \xi_d^{(i)}$ for
//! $i = 0..n-1$ as `ehat0` …, the tracking error and its derivatives as the observer sees them;
//! $u_0$ as `u0`, the desired $\xi_n$-rate before the disturbance is cancelled. `fhat` is
//! $z_{n+1}$.

use super::{
    check_finite, check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller,
    Reference, Spec, MAX_ORDER,
};
use crate::error::positive;
use crate::funnel::{ErrorTransform, Funnel};
use crate::{CoreError, Quantity, Real, Requirement};

/// Linear ADRC for a chain of order $n$. State: `[z_1, …, z_{n+1}]`.
///
/// | symbol | field | scenario key (error name) |
/// |---|---|---|
/// | $n$, the funnel (judges only), $b_0 = m$ | `spec` ([`Spec`]) | the plant's order, `funnel`, `slope` (`m`) |
/// | $\omega_c$ and $\kappa_1, \dots, \kappa_n$ | `omega_c`, `kappa` | `omega_c` |
/// | $\omega_o$ and $\beta_1, \dots, \beta_{n+1}$ | `omega_o`, `beta` | `omega_o` |
///
/// Its terms ([`ControlOutput::terms`], $n + 1$ of them), recorded under these names:
///
/// | entries | symbol | names |
/// |---|---|---|
/// | $0 .. n-1$ | $\hat e^{(i)} = z_{i+1} - \xi_d^{(i)}$, $i = 0..n-1$ | `ehat0` … `ehat{n-1}` |
/// | $n$ | $u_0$ | `u0` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdrcController<F> {
    spec: Spec<F>,
    omega_c: F,
    omega_o: F,
    /// $\kappa_i$ at index $i - 1$.
    kappa: [F; MAX_ORDER],
    /// $\beta_i$ at index $i - 1$.
    beta: [F; MAX_ORDER + 1],
}

/// The coefficients of $(p + a)^k$ by falling powers of $p$: entry $j$ is
/// $\binom{k}{j} a^j$ for $j = 0..=k$, zero beyond. Every baseline whose poles all sit at
/// $-a$ (ADRC's observer and error feedback, the sliding surface) is tuned by these.
pub(super) fn repeated_root<F: Real>(k: usize, a: F) -> [F; MAX_ORDER + 2] {
    let mut c = [F::zero(); MAX_ORDER + 2];
    c[0] = F::one();
    for j in 0..k {
        // C(k, j+1) a^{j+1} = C(k, j) a^j · a (k - j)/(j + 1).
        c[j + 1] = c[j] * a * F::lit((k - j) as f64) / F::lit((j + 1) as f64);
    }
    c
}

/// Accepts a plant order $1 \le n \le$ [`MAX_ORDER`], reported as `order`.
pub(super) fn checked_order(n: usize) -> Result<usize, CoreError> {
    if (1..=MAX_ORDER).contains(&n) {
        Ok(n)
    } else {
        Err(CoreError::InvalidParameter {
            name: "order",
            index: None,
            value: n as f64,
            requirement: Requirement::Between(1.0, MAX_ORDER as f64),
        })
    }
}

impl<F: Real> AdrcController<F> {
    /// Builds the law for order $1 \le n \le$ [`MAX_ORDER`] with $\omega_c, \omega_o > 0$
    /// (`omega_c`, `omega_o`) and $b_0 = m > 0$ (`m`).
    pub fn new(
        n: usize,
        omega_c: F,
        omega_o: F,
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        let order = checked_order(n)?;
        let omega_c = positive("omega_c", None, omega_c)?;
        let omega_o = positive("omega_o", None, omega_o)?;
        let spec = Spec::new(order, funnel, slope)?;
        let (c, o) = (repeated_root(n, omega_c), repeated_root(n + 1, omega_o));
        let mut kappa = [F::zero(); MAX_ORDER];
        let mut beta = [F::zero(); MAX_ORDER + 1];
        for i in 1..=n {
            // κ_i multiplies e^{(i-1)}: the coefficient of p^{i-1} in (p + ω_c)^n.
            kappa[i - 1] = c[n - i + 1];
        }
        // β_i is the coefficient of p^{n+1-i} in (p + ω_o)^{n+1}.
        beta[..=n].copy_from_slice(&o[1..=n + 1]);
        Ok(Self {
            spec,
            omega_c,
            omega_o,
            kappa,
            beta,
        })
    }

    /// The controller bandwidth $\omega_c$.
    pub fn omega_c(&self) -> F {
        self.omega_c
    }

    /// The observer bandwidth $\omega_o$.
    pub fn omega_o(&self) -> F {
        self.omega_o
    }

    /// The law into `out` and the observer's rates into `rate`, on slices of the right
    /// lengths; $\mu$ may be non-finite (see [`finite_output`]).
    #[inline(always)]
    fn law(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        z: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) {
        let n = self.spec.order;
        let b0 = self.spec.slope;
        let total = z[n];
        let mut u0 = r.derivative(n);
        for i in 0..n {
            let error = z[i] - r.derivative(i);
            out.terms[i] = error;
            u0 = u0 - self.kappa[i] * error;
        }
        let mu = (u0 - total) / b0;
        let innovation = z[0] - x[0];
        for i in 0..n {
            rate[i] = z[i + 1] - self.beta[i] * innovation;
        }
        rate[n - 1] = rate[n - 1] + b0 * mu;
        rate[n] = -self.beta[n] * innovation;

        out.mu = mu;
        out.error = self.spec.funnel.position(t, x[0] - r.yd);
        out.fhat = Some(total);
        out.terms[n] = u0;
    }
}

impl<F: Real> Controller<F> for AdrcController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        self.spec.order + 1
    }

    /// $\xi_d^{(n)}$, the feedforward of $u_0$.
    fn reference_order(&self) -> usize {
        self.spec.order
    }

    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        ("z", Some(index + 1))
    }

    /// $n + 1$: $\hat e^{(0)}, \dots, \hat e^{(n-1)}$, $u_0$.
    fn term_count(&self) -> usize {
        self.spec.order + 1
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        if index < self.spec.order {
            ("ehat", Some(index))
        } else {
            ("u0", None)
        }
    }

    /// $z(0) = (\xi_1(0), \dots, \xi_n(0), 0)$: the observer starts on the measured state
    /// (no peaking), with no disturbance estimated.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        let n = self.spec.order;
        state[..n].copy_from_slice(x);
        state[n] = F::zero();
        Ok(())
    }

    /// The law after the length checks; a non-finite input or $\mu$ is an error.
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
        // μ reads the observer, not the measurement (y enters only the observer's rates), so a
        // non-finite y would not show in μ: it is checked first, as `diagnose` would name it.
        check_finite(t, x, Quantity::PlantState)?;
        self.law(t, x, r, state, rate, out);
        finite_output(Ok(()), out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::{LogTransform, PolynomialFunnel};
    use crate::test_support::close;

    fn funnel() -> Funnel<f64> {
        LogTransform::general(
            PolynomialFunnel::quadratic(-2.0, -0.1, 5.0).unwrap().into(),
            PolynomialFunnel::quadratic(2.0, 0.1, 5.0).unwrap().into(),
        )
        .unwrap()
        .into()
    }

    /// A reference with every derivative up to 3 non-zero and distinct.
    fn reference() -> Reference<f64> {
        let mut r = Reference::new(0.2, -0.5);
        r.higher[0] = 0.9;
        r.higher[1] = -1.3;
        r
    }

    #[test]
    fn second_order_matches_a_hand_evaluation() {
        let (wc, wo, m) = (3.0, 7.0, 1.5);
        let c = AdrcController::new(2, wc, wo, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (3, 2));
        let (t, x, r) = (0.7, [0.4, -0.3], reference());
        let z = [0.35, -0.1, 0.6];
        let mut rate = [0.0; 3];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();

        let (k1, k2) = (wc * wc, 2.0 * wc);
        let (b1, b2, b3) = (3.0 * wo, 3.0 * wo * wo, wo * wo * wo);
        let u0 = 0.9 - k1 * (0.35 - 0.2) - k2 * (-0.1 - -0.5);
        let mu = (u0 - 0.6) / m;
        let eps = 0.35 - 0.4;
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert!(close(rate[0], -0.1 - b1 * eps));
        assert!(close(rate[1], 0.6 - b2 * eps + m * mu));
        assert!(close(rate[2], -b3 * eps));
        // [ê, ê', u0].
        assert!(close(out.terms[0], 0.35 - 0.2));
        assert!(close(out.terms[1], -0.1 - -0.5));
        assert!(close(out.terms[2], u0));
        let labels: Vec<_> = (0..c.term_count()).map(|i| c.term_label(i)).collect();
        assert_eq!(labels, [("ehat", Some(0)), ("ehat", Some(1)), ("u0", None)]);
        assert_eq!(out.fhat, Some(0.6));
        assert!(close(out.error.e, 0.4 - 0.2));
        assert_eq!(out.error.s, 0.0, "the funnel is not used, only judges");
    }

    #[test]
    fn third_order_matches_a_hand_evaluation() {
        let (wc, wo, m) = (1.7, 6.0, 2.5);
        let c = AdrcController::new(3, wc, wo, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (4, 3));
        let (t, x, r) = (1.3, [0.45, 0.15, -0.8], reference());
        let z = [0.5, 0.25, -0.6, -1.1];
        let mut rate = [0.0; 4];
        let out = c.evaluate(t, &x, r, &z, &mut rate).unwrap();

        let (k1, k2, k3) = (wc.powi(3), 3.0 * wc * wc, 3.0 * wc);
        let (b1, b2, b3, b4) = (4.0 * wo, 6.0 * wo.powi(2), 4.0 * wo.powi(3), wo.powi(4));
        let u0 = -1.3 - k1 * (0.5 - 0.2) - k2 * (0.25 - -0.5) - k3 * (-0.6 - 0.9);
        let mu = (u0 - -1.1) / m;
        let eps = 0.5 - 0.45;
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert!(close(rate[0], 0.25 - b1 * eps));
        assert!(close(rate[1], -0.6 - b2 * eps));
        assert!(close(rate[2], -1.1 - b3 * eps + m * mu));
        assert!(close(rate[3], -b4 * eps));
        for (i, want) in [0.5 - 0.2, 0.25 - -0.5, -0.6 - 0.9].into_iter().enumerate() {
            assert!(close(out.terms[i], want), "ê^({i})");
        }
        assert!(close(out.terms[3], u0));
        assert_eq!(out.terms[4], 0.0);
        assert_eq!(out.fhat, Some(-1.1));
    }

    #[test]
    fn starts_on_the_measured_state_without_a_disturbance_estimate() {
        let c = AdrcController::new(3, 2.0, 10.0, funnel(), 1.0).unwrap();
        let x = [0.3, -0.2, 0.7];
        let mut z = [9.0; 4];
        c.initial_state(0.0, &x, reference(), &mut z).unwrap();
        assert_eq!(z, [0.3, -0.2, 0.7, 0.0]);
        let labels: Vec<_> = (0..4).map(|i| c.state_label(i)).collect();
        assert_eq!(
            labels,
            [
                ("z", Some(1)),
                ("z", Some(2)),
                ("z", Some(3)),
                ("z", Some(4))
            ]
        );
        // On the measured state the innovation is zero: z_i moves as the model says.
        let mut rate = [0.0; 4];
        let out = c.evaluate(0.0, &x, reference(), &z, &mut rate).unwrap();
        assert_eq!(rate[..2], [-0.2, 0.7]);
        assert!(close(rate[2], out.mu));
        assert_eq!(rate[3], 0.0);
    }

    #[test]
    fn first_order_works() {
        let c = AdrcController::new(1, 2.0, 8.0, funnel(), 4.0).unwrap();
        let r = Reference::new(0.2, -0.5);
        let mut rate = [0.0; 2];
        let out = c.evaluate(0.4, &[0.1], r, &[0.3, 0.5], &mut rate).unwrap();
        // κ_1 = ω_c, β = (2ω_o, ω_o²).
        assert!(close(out.mu, (-0.5 - 2.0 * (0.3 - 0.2) - 0.5) / 4.0));
        assert!(close(rate[0], 0.5 - 16.0 * 0.2 + 4.0 * out.mu));
        assert!(close(rate[1], -64.0 * 0.2));
        assert!(close(out.terms[1], -0.5 - 2.0 * (0.3 - 0.2)), "u0");
        assert_eq!(c.term_count(), 2);
    }

    #[test]
    fn rejects_bad_parameters() {
        let f = funnel();
        let key = |r: Result<AdrcController<f64>, CoreError>| match r.unwrap_err() {
            CoreError::InvalidParameter { name, .. } => name,
            other => panic!("{other:?}"),
        };
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(key(AdrcController::new(2, bad, 10.0, f, 1.0)), "omega_c");
            assert_eq!(key(AdrcController::new(2, 2.0, bad, f, 1.0)), "omega_o");
            assert_eq!(key(AdrcController::new(2, 2.0, 10.0, f, bad)), "m");
        }
        for n in [0, MAX_ORDER + 1] {
            assert_eq!(
                AdrcController::new(n, 2.0, 10.0, f, 1.0).unwrap_err(),
                CoreError::InvalidParameter {
                    name: "order",
                    index: None,
                    value: n as f64,
                    requirement: Requirement::Between(1.0, MAX_ORDER as f64),
                }
            );
        }
        assert!(AdrcController::new(MAX_ORDER, 2.0, 10.0, f, 1.0).is_ok());
    }

    /// μ does not read y, so a non-finite measurement is checked before the law; every input
    /// is still named as checking first would: plant state, reference, controller state.
    #[test]
    fn non_finite_inputs_are_named_as_if_checked_first() {
        let c = AdrcController::new(2, 3.0, 7.0, funnel(), 1.5).unwrap();
        let (x, r, z) = ([0.4, -0.3], reference(), [0.35, -0.1, 0.6]);
        let mut rate = [0.0; 3];
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..2 {
                let (mut xb, mut zb) = (x, z);
                xb[i] = bad;
                zb[0] = bad;
                let err = c.evaluate(0.7, &xb, r, &zb, &mut rate).unwrap_err();
                let want = CoreError::NonFinite {
                    t: 0.7,
                    quantity: Quantity::PlantState,
                    index: i,
                };
                assert_eq!(err, want);
            }
            for k in 0..=2 {
                let mut rb = r;
                match k {
                    0 => rb.yd = bad,
                    1 => rb.yd_dot = bad,
                    _ => rb.higher[0] = bad,
                }
                let mut zb = z;
                zb[2] = bad;
                let err = c.evaluate(0.7, &x, rb, &zb, &mut rate).unwrap_err();
                let want = CoreError::NonFinite {
                    t: 0.7,
                    quantity: Quantity::Reference,
                    index: k,
                };
                assert_eq!(err, want);
            }
            for i in 0..3 {
                let mut zb = z;
                zb[i] = bad;
                let err = c.evaluate(0.7, &x, r, &zb, &mut rate).unwrap_err();
                let want = CoreError::NonFinite {
                    t: 0.7,
                    quantity: Quantity::ControllerState,
                    index: i,
                };
                assert_eq!(err, want);
            }
        }
    }
}
