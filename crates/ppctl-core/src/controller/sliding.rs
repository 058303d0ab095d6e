//! Sliding-mode control on the surface $s = (d/dt + \lambda)^{n-1} e$: the boundary-layer law
//! ([`SlidingModeController`]) and the super-twisting algorithm ([`SuperTwistingController`]).
//!
//! Slotine & Li, *Applied Nonlinear Control*, Prentice Hall 1991, ch. 7; Levant, "Sliding order
//! and sliding accuracy in sliding mode control", IJC 58(6), 1993; Moreno & Osorio, "A Lyapunov
//! approach to second-order sliding mode controllers and observers", CDC 2008.
//!
//! With $e^{(k)} = \xi_{k+1} - \xi_d^{(k)}$ from the measured state, the surface and the
//! equivalent control of the nominal chain ($f = d = 0$, $u_\mu = b_0\mu$) are
//! $$s = \sum_{i=0}^{n-1}\binom{n-1}{i}\lambda^i e^{(n-1-i)},\qquad
//! \mu_{eq} = \frac{1}{b_0}\Big(\xi_d^{(n)} - \sum_{i=1}^{n-1}\binom{n-1}{i}\lambda^i e^{(n-i)}\Big),$$
//! so that $\mu = \mu_{eq} + w/b_0$ gives $\dot s = \bar f + w$ with the mixed disturbance
//! $\bar f = f + \Delta\mu + d$ ($b_0 = m$). The switching term $w$ is
//! $$w = -K\,\mathrm{sat}(s/\Phi)\quad\text{(boundary layer, `smc`)},$$
//! $$w = -k_1|s|^{1/2}\operatorname{sign}(s) + v,\quad \dot v = -k_2\operatorname{sign}(s)
//! \quad\text{(super-twisting, `sta`)},$$
//! $\mathrm{sat}$ the unit saturation, $\operatorname{sign}(0) = 0$.
//!
//! - `smc`: with $K \ge \sup|\bar f| + \eta$, $s$ enters the layer $|s| \le \Phi$ within
//!   $(|s(0)| - \Phi)/\eta$ and stays; $e$ is $s$ through $(p + \lambda)^{-(n-1)}$, whose
//!   impulse response is positive with integral $\lambda^{-(n-1)}$, so
//!   $|e| \le \Phi/\lambda^{n-1}$ asymptotically (Slotine & Li §7.2).
//! - `sta`: for $|\dot{\bar f}| \le L$ the common choice is $k_1 = 1.5\sqrt L$, $k_2 = 1.1L$
//!   (Levant); $s = \dot s = 0$ is then reached in finite time and $v = -\bar f$ on it.
//!
//! **What the laws read** (the baselines' fairness rule): $n$, $b_0 = m$, the reference and its
//! derivatives up to $\xi_d^{(n)}$, and the measured state $\xi$. Not $f$, $d$, the dead-zone's
//! breakpoints, nor the funnel (it only judges the run: [`ControlOutput::error`] is
//! [`ErrorTransform::position`]). Neither law estimates $\bar f$ as such: `fhat` is `None`.
//!
//! **Choices** the standard forms leave open:
//! - **choice** $v(0) = 0$: the super-twisting integrator starts with no disturbance
//!   compensated (the law knows none).
//! - **choice** the recorded terms ([`ControlOutput::terms`]): $s$ as `surface`; $w$ as
//!   `switching`, the switching term in units of $\dot\xi_n$: on the surface its average is
//!   $-\bar f$ (the equivalent-control principle), and $\mu_{eq} = \mu - w/b_0$.
//! - $\mathrm{sat}(s/\Phi)$ is computed as $s/\max(\Phi, |s|)$, equal for finite $s$ and NaN for
//!   a non-finite one, so a bad measurement still shows in $\mu$.

use super::adrc::{checked_order, repeated_root};
use super::{
    check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller, Reference, Spec,
    MAX_ORDER,
};
use crate::error::positive;
use crate::funnel::{ErrorTransform, Funnel};
use crate::sig::sig;
use crate::{CoreError, Real};

/// The surface $s = (d/dt + \lambda)^{n-1}e$ and the equivalent control, shared by both laws,
/// for $n$ = `x.len()`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Surface<F> {
    lambda: F,
    /// $\binom{n-1}{i}\lambda^i$ at index $i$, $i = 0..n-1$.
    c: [F; MAX_ORDER],
}

impl<F: Real> Surface<F> {
    /// Order $1 \le n \le$ [`MAX_ORDER`], $\lambda > 0$ (`lambda`).
    fn new(n: usize, lambda: F) -> Result<Self, CoreError> {
        checked_order(n)?;
        let lambda = positive("lambda", None, lambda)?;
        let mut c = [F::zero(); MAX_ORDER];
        c[..n].copy_from_slice(&repeated_root(n - 1, lambda)[..n]);
        Ok(Self { lambda, c })
    }

    /// $e^{(k)} = \xi_{k+1} - \xi_d^{(k)}$.
    #[inline(always)]
    fn error(x: &[F], r: Reference<F>, k: usize) -> F {
        x[k] - r.derivative(k)
    }

    /// $s = \sum_{i=0}^{n-1}\binom{n-1}{i}\lambda^i e^{(n-1-i)}$.
    #[inline(always)]
    fn value(&self, x: &[F], r: Reference<F>) -> F {
        let n = x.len();
        (0..n).fold(F::zero(), |s, i| {
            s + self.c[i] * Self::error(x, r, n - 1 - i)
        })
    }

    /// $b_0\mu_{eq} = \xi_d^{(n)} - \sum_{i=1}^{n-1}\binom{n-1}{i}\lambda^i e^{(n-i)}$: the
    /// $\dot\xi_n$ that holds $\dot s = 0$ on the nominal chain.
    #[inline(always)]
    fn equivalent(&self, x: &[F], r: Reference<F>) -> F {
        let n = x.len();
        (1..n).fold(r.derivative(n), |u, i| {
            u - self.c[i] * Self::error(x, r, n - i)
        })
    }
}

/// The recorded terms common to both laws: $s$ and $w$ at `terms[0]`, `terms[1]`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn record<F: Real>(
    funnel: &Funnel<F>,
    t: F,
    x: &[F],
    r: Reference<F>,
    s: F,
    w: F,
    mu: F,
    out: &mut ControlOutput<F>,
) {
    out.mu = mu;
    out.error = funnel.position(t, x[0] - r.yd);
    out.terms[0] = s;
    out.terms[1] = w;
}

/// The terms of both laws: 2.
const TERM_COUNT: usize = 2;

/// The names of both laws' terms.
fn term_label(index: usize) -> (&'static str, Option<usize>) {
    match index {
        0 => ("surface", None),
        _ => ("switching", None),
    }
}

/// Boundary-layer sliding-mode control, $\mu = \mu_{eq} - (K/b_0)\,\mathrm{sat}(s/\Phi)$. No
/// internal state.
///
/// | symbol | field | scenario key (error name) |
/// |---|---|---|
/// | $n$, the funnel (judges only), $b_0 = m$ | `spec` ([`Spec`]) | the plant's order, `funnel`, `slope` (`m`) |
/// | $\lambda$ | `surface` | `lambda` |
/// | $K$ | `gain` | `gain` |
/// | $\Phi$ | `boundary` | `boundary` |
///
/// Its terms ([`ControlOutput::terms`]), recorded under these names:
///
/// | entry | symbol | name |
/// |---|---|---|
/// | 0 | $s$ | `surface` |
/// | 1 | $w = -K\,\mathrm{sat}(s/\Phi)$ | `switching` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeController<F> {
    spec: Spec<F>,
    surface: Surface<F>,
    gain: F,
    boundary: F,
}

impl<F: Real> SlidingModeController<F> {
    /// Builds the law for order $1 \le n \le$ [`MAX_ORDER`] with $\lambda, K, \Phi > 0$
    /// (`lambda`, `gain`, `boundary`) and $b_0 = m > 0$ (`m`).
    pub fn new(
        n: usize,
        lambda: F,
        gain: F,
        boundary: F,
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        Ok(Self {
            surface: Surface::new(n, lambda)?,
            gain: positive("gain", None, gain)?,
            boundary: positive("boundary", None, boundary)?,
            spec: Spec::new(n, funnel, slope)?,
        })
    }

    /// The surface's $\lambda$.
    pub fn lambda(&self) -> F {
        self.surface.lambda
    }
}

impl<F: Real> Controller<F> for SlidingModeController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        0
    }

    /// $\xi_d^{(n)}$, in $\mu_{eq}$.
    fn reference_order(&self) -> usize {
        self.spec.order
    }

    /// No state: never asked.
    fn state_label(&self, _index: usize) -> (&'static str, Option<usize>) {
        ("", None)
    }

    /// $s$, $w$.
    fn term_count(&self) -> usize {
        TERM_COUNT
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        term_label(index)
    }

    /// Nothing to set; the inputs are checked.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)
    }

    /// The law after the length checks; a non-finite $\mu$ is an error.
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
        check_lengths(self.spec.order, 0, x, state, Some(rate))?;
        let s = self.surface.value(x, r);
        // sat(s/Φ) = s / max(Φ, |s|): ±1 exactly outside the layer, NaN for a non-finite s
        // (max ignores a NaN), so every input reaches μ as `diagnose` assumes.
        let w = -self.gain * (s / self.boundary.max(s.abs()));
        let mu = (self.surface.equivalent(x, r) + w) / self.spec.slope;
        record(&self.spec.funnel, t, x, r, s, w, mu, out);
        finite_output(Ok(()), mu, t, x, r, state)
    }
}

/// The super-twisting algorithm, $\mu = \mu_{eq} + (-k_1|s|^{1/2}\operatorname{sign}s + v)/b_0$,
/// $\dot v = -k_2\operatorname{sign}s$. State: `[v]`.
///
/// Levant's common choice for $|\dot{\bar f}| \le L$: $k_1 = 1.5\sqrt L$, $k_2 = 1.1L$.
///
/// | symbol | field | scenario key (error name) |
/// |---|---|---|
/// | $n$, the funnel (judges only), $b_0 = m$ | `spec` ([`Spec`]) | the plant's order, `funnel`, `slope` (`m`) |
/// | $\lambda$ | `surface` | `lambda` |
/// | $k_1$ | `k1` | `k1` |
/// | $k_2$ | `k2` | `k2` |
///
/// Its terms ([`ControlOutput::terms`]), recorded under these names:
///
/// | entry | symbol | name |
/// |---|---|---|
/// | 0 | $s$ | `surface` |
/// | 1 | $w = -k_1\lvert s\rvert^{1/2}\operatorname{sign}(s) + v$ | `switching` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuperTwistingController<F> {
    spec: Spec<F>,
    surface: Surface<F>,
    k1: F,
    k2: F,
}

impl<F: Real> SuperTwistingController<F> {
    /// Builds the law for order $1 \le n \le$ [`MAX_ORDER`] with $\lambda, k_1, k_2 > 0$
    /// (`lambda`, `k1`, `k2`) and $b_0 = m > 0$ (`m`).
    pub fn new(
        n: usize,
        lambda: F,
        k1: F,
        k2: F,
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        Ok(Self {
            surface: Surface::new(n, lambda)?,
            k1: positive("k1", None, k1)?,
            k2: positive("k2", None, k2)?,
            spec: Spec::new(n, funnel, slope)?,
        })
    }

    /// The surface's $\lambda$.
    pub fn lambda(&self) -> F {
        self.surface.lambda
    }
}

impl<F: Real> Controller<F> for SuperTwistingController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        1
    }

    /// $\xi_d^{(n)}$, in $\mu_{eq}$.
    fn reference_order(&self) -> usize {
        self.spec.order
    }

    fn state_label(&self, _index: usize) -> (&'static str, Option<usize>) {
        ("v", None)
    }

    /// $s$, $w$.
    fn term_count(&self) -> usize {
        TERM_COUNT
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        term_label(index)
    }

    /// $v(0) = 0$.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        state[0] = F::zero();
        Ok(())
    }

    /// The law after the length checks; a non-finite $\mu$ is an error.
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
        check_lengths(self.spec.order, 1, x, state, Some(rate))?;
        let s = self.surface.value(x, r);
        let w = -self.k1 * sig(s, F::lit(0.5)) + state[0];
        // sig^0 is the sign with sign(0) = 0: on the surface v holds still.
        rate[0] = -self.k2 * sig(s, F::zero());
        let mu = (self.surface.equivalent(x, r) + w) / self.spec.slope;
        record(&self.spec.funnel, t, x, r, s, w, mu, out);
        finite_output(Ok(()), mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::{LogTransform, PolynomialFunnel};
    use crate::test_support::close;
    use crate::Quantity;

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

    /// n = 2: s = ė + λe, b0 μ_eq = ξ̈_d − λė.
    fn second_order_terms(lambda: f64, x: [f64; 2]) -> (f64, f64) {
        let (e, de) = (x[0] - 0.2, x[1] - -0.5);
        (de + lambda * e, 0.9 - lambda * de)
    }

    /// n = 3: s = ë + 2λė + λ²e, b0 μ_eq = ξ_d''' − 2λë − λ²ė.
    fn third_order_terms(lambda: f64, x: [f64; 3]) -> (f64, f64) {
        let (e, de, dde) = (x[0] - 0.2, x[1] - -0.5, x[2] - 0.9);
        (
            dde + 2.0 * lambda * de + lambda * lambda * e,
            -1.3 - 2.0 * lambda * dde - lambda * lambda * de,
        )
    }

    #[test]
    fn boundary_layer_law_matches_a_hand_evaluation_inside_the_layer() {
        let (lambda, k, phi, m) = (1.5, 4.0, 0.8, 2.5);
        let c = SlidingModeController::new(2, lambda, k, phi, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (0, 2));
        let x = [0.45, -0.65];
        let out = c.evaluate(0.7, &x, reference(), &[], &mut []).unwrap();
        let (s, u_eq) = second_order_terms(lambda, x);
        assert!(s.abs() < phi && s != 0.0, "inside the layer: s = {s}");
        let w = -k * s / phi;
        assert!(close(out.terms[0], s));
        assert!(close(out.terms[1], w));
        assert!(
            close(out.mu, (u_eq + w) / m),
            "{} vs {}",
            out.mu,
            (u_eq + w) / m
        );
        assert_eq!(out.fhat, None);
        assert!(close(out.error.e, 0.45 - 0.2));
    }

    #[test]
    fn boundary_layer_law_matches_a_hand_evaluation_outside_the_layer() {
        let (lambda, k, phi, m) = (1.7, 3.0, 0.2, 1.5);
        let c = SlidingModeController::new(3, lambda, k, phi, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (0, 3));
        for x in [[0.45, 0.15, -0.8], [-0.4, -0.9, 1.6]] {
            let out = c.evaluate(1.3, &x, reference(), &[], &mut []).unwrap();
            let (s, u_eq) = third_order_terms(lambda, x);
            assert!(s.abs() > phi, "outside the layer: s = {s}");
            let w = -k * s.signum();
            assert!(close(out.terms[0], s));
            assert!(close(out.terms[1], w));
            assert!(
                close(out.mu, (u_eq + w) / m),
                "{} vs {}",
                out.mu,
                (u_eq + w) / m
            );
        }
    }

    #[test]
    fn super_twisting_matches_a_hand_evaluation() {
        let (lambda, k1, k2, m) = (1.5, 3.0, 4.4, 2.5);
        let c = SuperTwistingController::new(2, lambda, k1, k2, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (1, 2));
        let (x, v) = ([0.45, -0.65], -0.35);
        let mut rate = [0.0];
        let out = c.evaluate(0.7, &x, reference(), &[v], &mut rate).unwrap();
        let (s, u_eq) = second_order_terms(lambda, x);
        let w = -k1 * s.abs().sqrt() * s.signum() + v;
        assert!(close(out.terms[0], s));
        assert!(close(out.terms[1], w));
        assert!(close(out.mu, (u_eq + w) / m));
        assert_eq!(rate[0], -k2 * s.signum());
        assert_eq!(out.fhat, None);
    }

    #[test]
    fn third_order_super_twisting_matches_a_hand_evaluation() {
        let (lambda, k1, k2, m) = (1.7, 2.2, 3.1, 1.5);
        let c = SuperTwistingController::new(3, lambda, k1, k2, funnel(), m).unwrap();
        assert_eq!((c.state_len(), c.reference_order()), (1, 3));
        for (x, v) in [([0.45, 0.15, -0.8], 0.6), ([-0.4, -0.9, 1.6], -0.25)] {
            let mut rate = [0.0];
            let out = c.evaluate(1.3, &x, reference(), &[v], &mut rate).unwrap();
            let (s, u_eq) = third_order_terms(lambda, x);
            let w = -k1 * s.abs().sqrt() * s.signum() + v;
            assert!(close(out.terms[0], s));
            assert!(close(out.terms[1], w));
            assert!(
                close(out.mu, (u_eq + w) / m),
                "{} vs {}",
                out.mu,
                (u_eq + w) / m
            );
            assert_eq!(rate[0], -k2 * s.signum());
        }
    }

    /// On the surface (s = 0 exactly) sign(0) = 0: v holds still and μ = μ_eq + v/b0.
    #[test]
    fn super_twisting_integrator_rests_on_the_surface() {
        let c = SuperTwistingController::new(2, 2.0, 3.0, 4.4, funnel(), 2.0).unwrap();
        // s = ė + 2e = 0 with e = 0.25, ė = -0.5.
        let x = [0.2 + 0.25, -0.5 - 0.5];
        let mut rate = [1.0];
        let out = c.evaluate(0.7, &x, reference(), &[0.3], &mut rate).unwrap();
        assert_eq!(out.terms[0], 0.0);
        assert_eq!(rate[0], 0.0);
        assert!(close(out.mu, (0.9 - 2.0 * -0.5 + 0.3) / 2.0));
        let mut z = [7.0];
        c.initial_state(0.0, &x, reference(), &mut z).unwrap();
        assert_eq!(z, [0.0]);
        assert_eq!(c.state_label(0), ("v", None));
    }

    #[test]
    fn first_order_surface_is_the_error() {
        let r = Reference::new(0.2, -0.5);
        let c = SlidingModeController::new(1, 2.0, 3.0, 0.5, funnel(), 2.0).unwrap();
        let out = c.evaluate(0.4, &[0.3], r, &[], &mut []).unwrap();
        assert!(close(out.terms[0], 0.1));
        assert!(close(out.mu, (-0.5 - 3.0 * 0.1 / 0.5) / 2.0));
        assert!(close(out.terms[1], -3.0 * 0.1 / 0.5), "w");
        assert_eq!(
            (c.term_label(0), c.term_label(1)),
            (("surface", None), ("switching", None))
        );
        let c = SuperTwistingController::new(1, 2.0, 3.0, 4.0, funnel(), 2.0).unwrap();
        let out = c.evaluate(0.4, &[0.3], r, &[0.2], &mut [0.0]).unwrap();
        assert!(close(out.mu, (-0.5 - 3.0 * 0.1f64.sqrt() + 0.2) / 2.0));
    }

    fn key<C>(r: Result<C, CoreError>) -> &'static str {
        match r.err().unwrap() {
            CoreError::InvalidParameter { name, .. } => name,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let f = funnel();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                key(SlidingModeController::new(2, bad, 3.0, 0.1, f, 1.0)),
                "lambda"
            );
            assert_eq!(
                key(SlidingModeController::new(2, 2.0, bad, 0.1, f, 1.0)),
                "gain"
            );
            assert_eq!(
                key(SlidingModeController::new(2, 2.0, 3.0, bad, f, 1.0)),
                "boundary"
            );
            assert_eq!(
                key(SlidingModeController::new(2, 2.0, 3.0, 0.1, f, bad)),
                "m"
            );
            assert_eq!(
                key(SuperTwistingController::new(2, bad, 3.0, 4.4, f, 1.0)),
                "lambda"
            );
            assert_eq!(
                key(SuperTwistingController::new(2, 2.0, bad, 4.4, f, 1.0)),
                "k1"
            );
            assert_eq!(
                key(SuperTwistingController::new(2, 2.0, 3.0, bad, f, 1.0)),
                "k2"
            );
            assert_eq!(
                key(SuperTwistingController::new(2, 2.0, 3.0, 4.4, f, bad)),
                "m"
            );
        }
        for n in [0, MAX_ORDER + 1] {
            assert_eq!(
                key(SlidingModeController::new(n, 2.0, 3.0, 0.1, f, 1.0)),
                "order"
            );
            assert_eq!(
                key(SuperTwistingController::new(n, 2.0, 3.0, 4.4, f, 1.0)),
                "order"
            );
        }
        assert!(SlidingModeController::new(MAX_ORDER, 2.0, 3.0, 0.1, f, 1.0).is_ok());
        assert!(SuperTwistingController::new(MAX_ORDER, 2.0, 3.0, 4.4, f, 1.0).is_ok());
    }

    /// Both laws check their inputs only after the fact; a NaN or an infinity in any input,
    /// even one that reaches μ only through the saturation, is named as checking first would.
    #[test]
    fn non_finite_inputs_are_named_as_if_checked_first() {
        let smc = SlidingModeController::new(3, 1.7, 3.0, 0.2, funnel(), 1.5).unwrap();
        let sta = SuperTwistingController::new(3, 1.7, 2.2, 3.1, funnel(), 1.5).unwrap();
        let (x, r, v) = ([0.45, 0.15, -0.8], reference(), 0.6);
        let named = |quantity, index| CoreError::NonFinite {
            t: 1.3,
            quantity,
            index,
        };
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..3 {
                let mut xb = x;
                xb[i] = bad;
                let want = named(Quantity::PlantState, i);
                assert_eq!(smc.evaluate(1.3, &xb, r, &[], &mut []), Err(want));
                let got = sta.evaluate(1.3, &xb, r, &[bad], &mut [0.0]);
                assert_eq!(got, Err(want), "x[{i}] = {bad}");
            }
            for k in 0..=3 {
                let mut rb = r;
                match k {
                    0 => rb.yd = bad,
                    1 => rb.yd_dot = bad,
                    k => rb.higher[k - 2] = bad,
                }
                let want = named(Quantity::Reference, k);
                assert_eq!(smc.evaluate(1.3, &x, rb, &[], &mut []), Err(want));
                assert_eq!(sta.evaluate(1.3, &x, rb, &[v], &mut [0.0]), Err(want));
            }
            let want = named(Quantity::ControllerState, 0);
            assert_eq!(sta.evaluate(1.3, &x, r, &[bad], &mut [0.0]), Err(want));
        }
    }
}
