//! Funnel control for a chain of order $n$: a model-free high-gain law whose gains grow as the
//! error nears the funnel's edge, in the derivative-feedback form of Berger, Lê & Reis.
//!
//! Sources: Ilchmann, Ryan & Sangwin, "Tracking with prescribed transient behaviour", ESAIM:
//! COCV 7, 2002 (relative degree one, the case $n = 1$ here); Berger, Lê & Reis, "Funnel
//! control of nonlinear systems with known strict relative degree", Automatica 87, 2018
//! (relative degree $r$; for the chain $r = n$).
//!
//! ## The law
//! Berger's form is for a symmetric funnel $|e| < \psi(t) = 1/\varphi(t)$; the scenario's
//! funnel is $h_{low}(t) < e < h_{up}(t)$. **Choice**: shift by the funnel's centre,
//! $$c(t) = \tfrac12\big(h_{up}(t) + h_{low}(t)\big),\qquad
//! \psi_0(t) = \tfrac12\big(h_{up}(t) - h_{low}(t)\big),\qquad e_0 = e - c(t),\qquad
//! \varphi_0 = 1/\psi_0,$$
//! so that $|e_0| < \psi_0 \iff h_{low} < e < h_{up}$: the funnel the law guarantees is the one
//! the run is judged by. (For a symmetric funnel, $c = 0$ and $e_0 = e$.) Then, for
//! $j = 0, \dots, n-2$,
//! $$k_j(t) = \frac{1}{1 - \varphi_j(t)^2 e_j(t)^2},\qquad e_{j+1} = \dot e_j + k_j e_j,$$
//! $$\mu = -g\,k_{n-1}\,e_{n-1},$$
//! with design funnels for the stages $j \ge 1$,
//! $\psi_j(t) = (\psi_{j,0} - \psi_{j,\infty})e^{-\lambda_j t} + \psi_{j,\infty}$,
//! $\varphi_j = 1/\psi_j$ ([`ExponentialFunnel`]). For $n = 1$ this is Ilchmann–Ryan–Sangwin's
//! $\mu = -g\,k_0 e_0$.
//!
//! ## The derivatives
//! $e_{n-1}$ holds the derivatives of $e_j$ up to order $n - 1 - j$ and those of $k_j$ and
//! $\varphi_j$ up to order $n - 2 - j$ (the $\dot k_j$ terms appear for $n \ge 3$). They are
//! computed exactly for any $n \le$ [`MAX_ORDER`] by carrying truncated Taylor series
//! ([`Jet`]) through the recursion:
//! $e_0$ as $[e_0, \dot e_0, \dots, e_0^{(n-1)}]$ with
//! $e_0^{(i)} = \xi_{i+1} - \xi_d^{(i)} - c^{(i)}(t)$; $\varphi_j$ as the reciprocal of the jet of
//! $\psi_j$, of length $\max(n - 1 - j, 1)$; then $k_j$ and $e_{j+1}$ by the jets' arithmetic.
//! The bounds' derivatives come from
//! [`ErrorTransform::bounds_derivative`](crate::funnel::ErrorTransform::bounds_derivative).
//!
//! ## What the law reads (fairness)
//! The order $n$, the measured state $\xi_1, \dots, \xi_n$, the reference $\xi_d$ and its
//! derivatives up to $\xi_d^{(n-1)}$ ([`reference_order`](Controller::reference_order)
//! $= n - 1$), the scenario's funnel with its derivatives ($c$ up to order $n - 1$, $\psi_0$ up
//! to $n - 2$), and its own design funnels. Not $f$, $d$, the dead-zone's breakpoints, nor
//! its slope $m$: [`slope`](Controller::slope) reports $m$ for the simulator, the law does not
//! divide by it (**choice**: Berger's law has no model knowledge; $g$ can absorb $1/m$).
//!
//! ## Choices
//! - **Gain $g$** (key `gain`). Berger's $u = -k_{r-1}e_{r-1}$ is $g = 1$; the theorem holds
//!   for any $g > 0$, which only rescales the plant's positive input gain. It is offered
//!   because the plant receives $m\,g\,k\,e$ through a dead-zone: in the paper's case $m = 5$
//!   and nothing passes while $|\mu| < 6$, so with $g = 1$ the gain $k_{n-1}$, which is large
//!   only near the edge, must grow until $|k_{n-1} e_{n-1}| > 6$ before the plant sees any
//!   input: $e_{n-1}$ must near its edge first.
//! - **Design funnels** exponential, one per stage $1..n-1$ (keys `psi0`, `psi_inf`,
//!   `psi_rate`, entry $j - 1$ for stage $j$). Each $e_j(0)$ must lie inside $\psi_j(0)$:
//!   [`FunnelController::with_initial_widths`] sets $\psi_{j,0}$ from the initial state.
//! - **Violations**: leaving $|\varphi_j e_j| < 1$ (NaN included) is
//!   [`CoreError::FunnelViolated`]; for $j = 0$ it reports $e$ and the scenario funnel's
//!   bounds, for $j \ge 1$ it reports $e_j$ and $\pm\psi_j$.
//! - **Recorded terms** ([`ControlOutput::terms`]): $e_0, \dots, e_{n-1}$ as `e0` … (`e0` is
//!   the centred $e_0$, the raw $e$ is in `error.e`), then $k_0, \dots, k_{n-2}$ as `k0` …
//!   ($k_{n-1}$ is in $\mu$ only). No internal state, no estimate ($\hat f$ is `None`).
//! - **Smoothness**: the law reads $c^{(n-1)}$, so $\mu$ is continuous only where the funnel
//!   is $n - 1$ times continuously differentiable. The paper's quadratic funnel is $C^1$ at
//!   $t_s$: for $n \ge 3$, $\ddot c$ jumps there and so does $\mu$ (by a bounded amount). Qiu's
//!   fractional bound has $\ddot q \to \infty$ as $t \to t_s$, which the law reads from
//!   $n = 4$ on.
//! - **Tuning** (not a choice of the law, a warning for whoever picks its parameters). In
//!   quasi-steady state $k_j e_j \approx e_{j+1}$, so a stage funnel much wider than the one
//!   before it ($\psi_{j+1} \gg \psi_j$) holds $e_j$ near its edge, where $k_j$ is large. The
//!   gains peak when an error nears its edge and the closed loop stiffens with them: an explicit
//!   integrator's step must resolve the peaks, or it steps over the edge that the exact
//!   solution never reaches (`tests/it/funnel_control.rs` shows a case).

use super::{
    check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller, Reference, Spec,
    MAX_ORDER,
};
use crate::error::positive;
use crate::funnel::{
    ErrorTransform, ExponentialFunnel, Funnel, PerformanceFunction, TransformedError,
};
use crate::jet::Jet;
use crate::{CoreError, Real, Requirement};

/// Funnel control of order $n$ (Ilchmann–Ryan–Sangwin for $n = 1$, Berger–Lê–Reis above).
/// No internal state.
///
/// | symbol | field | source |
/// |---|---|---|
/// | $n$; $h_{low}, h_{up}$, so $c$, $\psi_0 = 1/\varphi_0$; $m$ | `spec` ([`Spec`]) | the chain's relative degree; the scenario's funnel; (2.3), reported, not read |
/// | $g$ | `gain` | Berger et al.'s $u = -k_{r-1}e_{r-1}$: $g = 1$ |
/// | $\psi_{j,0}, \psi_{j,\infty}, \lambda_j$ ($j = 1..n-1$) | `psi0`, `psi_inf`, `psi_rate` at $j - 1$ | design funnels $\varphi_j = 1/\psi_j$ |
/// | $\psi_j(t)$ | `stages` at $j - 1$ | [`ExponentialFunnel`] |
///
/// Its terms ([`ControlOutput::terms`], $2n - 1$ of them), recorded under these names:
///
/// | entries | symbol | names |
/// |---|---|---|
/// | $0 .. n-1$ | $e_0, \dots, e_{n-1}$ | `e0` … `e{n-1}` |
/// | $n .. 2n-2$ | $k_0, \dots, k_{n-2}$ | `k0` … `k{n-2}` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunnelController<F> {
    spec: Spec<F>,
    gain: F,
    psi0: [F; MAX_ORDER],
    psi_inf: [F; MAX_ORDER],
    psi_rate: [F; MAX_ORDER],
    stages: [ExponentialFunnel<F>; MAX_ORDER],
}

impl<F: Real> FunnelController<F> {
    /// The law for order $n$ = `psi0.len() + 1`: gain $g$ > 0, and for each stage
    /// $j = 1..n-1$ its design funnel's $\psi_{j,0}$, $\psi_{j,\infty}$, $\lambda_j$ (all > 0)
    /// at entry $j - 1$ of `psi0`, `psi_inf`, `psi_rate`; `funnel` is the scenario's, `slope`
    /// the actuator's $m > 0$.
    pub fn new(
        gain: F,
        psi0: &[F],
        psi_inf: &[F],
        psi_rate: &[F],
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        let order = psi0.len() + 1;
        if order > MAX_ORDER {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: order as f64,
                requirement: Requirement::AtMost(MAX_ORDER),
            });
        }
        for (what, v) in [
            ("psi_inf (one per stage 1..n-1, as psi0)", psi_inf),
            ("psi_rate (one per stage 1..n-1, as psi0)", psi_rate),
        ] {
            if v.len() != order - 1 {
                return Err(CoreError::DimensionMismatch {
                    what,
                    expected: order - 1,
                    found: v.len(),
                });
            }
        }
        let gain = positive("gain", None, gain)?;
        let spec = Spec::new(order, funnel, slope)?;
        let (mut p0, mut pi, mut pr) = (
            [F::one(); MAX_ORDER],
            [F::one(); MAX_ORDER],
            [F::one(); MAX_ORDER],
        );
        for i in 0..order - 1 {
            p0[i] = positive("psi0", Some(i), psi0[i])?;
            pi[i] = positive("psi_inf", Some(i), psi_inf[i])?;
            pr[i] = positive("psi_rate", Some(i), psi_rate[i])?;
        }
        let mut stages = [ExponentialFunnel::new(F::one(), F::one(), F::one())?; MAX_ORDER];
        for i in 0..order - 1 {
            stages[i] = ExponentialFunnel::new(p0[i], pi[i], pr[i])?;
        }
        Ok(Self {
            spec,
            gain,
            psi0: p0,
            psi_inf: pi,
            psi_rate: pr,
            stages,
        })
    }

    /// A copy whose design funnels start wide enough for the initial state: stage by stage
    /// ($e_j(t_0)$ depends on $\psi_{j-1}$), $\psi_{j,0}$ is set so that
    /// $\psi_j(t_0) = \max(2|e_j(t_0)|, \psi_{j,\infty})$, hence $|\varphi_j e_j|(t_0) \le 1/2$;
    /// for $t_0 = 0$ that is $\psi_{j,0} = \max(2|e_j(0)|, \psi_{j,\infty})$. The `psi0` given
    /// to [`new`](Self::new) are replaced; $\psi_{j,\infty}$ and $\lambda_j$ are kept.
    ///
    /// Fails as [`Controller::initial_state`] does: wrong lengths, a non-finite state or
    /// reference, or $e(t_0)$ outside the scenario's funnel.
    pub fn with_initial_widths(self, t0: F, x0: &[F], r0: Reference<F>) -> Result<Self, CoreError> {
        check_initial_inputs(&self, t0, x0, r0, &[])?;
        let mut c = self;
        let err = c.spec.funnel.transform(t0, x0[0] - r0.yd)?;
        let (mut e, phi) = c.outer_stage(t0, x0, r0);
        let mut k = c.stage_gain(t0, 0, e, phi, &err)?;
        for j in 1..c.spec.order {
            e = e.derivative() + k * e;
            let i = j - 1;
            let (inf, rate) = (c.psi_inf[i], c.psi_rate[i]);
            let target = (F::lit(2.0) * e.value().abs()).max(inf);
            // ψ_j(t0) = target: undo the decay up to t0.
            let psi0 = positive("psi0", Some(i), inf + (target - inf) * (rate * t0).exp())?;
            c.psi0[i] = psi0;
            c.stages[i] = ExponentialFunnel::new(psi0, inf, rate)?;
            let phi = c.stage_phi(j, t0);
            k = c.stage_gain(t0, j, e, phi, &err)?;
        }
        Ok(c)
    }

    /// $g$.
    pub fn gain(&self) -> F {
        self.gain
    }

    /// The design funnel $\psi_j$ of stage $j = 1..n-1$.
    pub fn stage_funnel(&self, j: usize) -> Option<&ExponentialFunnel<F>> {
        (1..self.spec.order)
            .contains(&j)
            .then(|| &self.stages[j - 1])
    }

    /// The jets of $e_0$ (length $n$) and $\varphi_0$ (length $\max(n-1, 1)$).
    #[inline(always)]
    fn outer_stage(&self, t: F, x: &[F], r: Reference<F>) -> (Jet<F>, Jet<F>) {
        let n = self.spec.order;
        let half = F::lit(0.5);
        let (mut centre, mut width) = ([F::zero(); MAX_ORDER], [F::zero(); MAX_ORDER]);
        for i in 0..n {
            let (lo, up) = self.spec.funnel.bounds_derivative(t, i as u32);
            centre[i] = half * (up + lo);
            width[i] = half * (up - lo);
        }
        let e0 = Jet::from_fn(n, |i| x[i] - r.derivative(i) - centre[i]);
        let phi0 = Jet::from_fn((n - 1).max(1), |i| width[i]).recip();
        (e0, phi0)
    }

    /// The jet of $\varphi_j = 1/\psi_j$ for a stage $j \ge 1$: what $k_j$ needs, length
    /// $\max(n - 1 - j, 1)$.
    #[inline(always)]
    fn stage_phi(&self, j: usize, t: F) -> Jet<F> {
        let psi = &self.stages[j - 1];
        Jet::from_fn((self.spec.order - 1 - j).max(1), |i| {
            psi.derivative(t, i as u32)
        })
        .recip()
    }

    /// The jet of $k_j = 1/(1 - \varphi_j^2 e_j^2)$, or the violation if $|\varphi_j e_j| \ge 1$.
    /// `err` is the scenario funnel's transform, reported for $j = 0$.
    #[inline(always)]
    fn stage_gain(
        &self,
        t: F,
        j: usize,
        e: Jet<F>,
        phi: Jet<F>,
        err: &TransformedError<F>,
    ) -> Result<Jet<F>, CoreError> {
        let w = phi * e;
        // `!(a < b)` also catches NaN.
        if !(w.value().abs() < F::one()) {
            return Err(self.violation(t, j, e.value(), err));
        }
        let one = Jet::constant(F::one(), w.len());
        // (1 - w)(1 + w) rather than 1 - w²: no cancellation in the value near the edge.
        Ok(((one - w) * (one + w)).recip())
    }

    #[cold]
    fn violation(&self, t: F, j: usize, ej: F, err: &TransformedError<F>) -> CoreError {
        if j == 0 {
            CoreError::FunnelViolated {
                t: t.as_f64(),
                stage: crate::Stage::Tracking,
                error: err.e.as_f64(),
                lower: err.lower.as_f64(),
                upper: err.upper.as_f64(),
            }
        } else {
            let psi = self.stages[j - 1].derivative(t, 0).as_f64();
            CoreError::FunnelViolated {
                t: t.as_f64(),
                stage: crate::Stage::Derivative(j),
                error: ej.as_f64(),
                lower: -psi,
                upper: psi,
            }
        }
    }

    /// The recursion into `out`, on slices of the right lengths; $\mu$ may be non-finite (see
    /// [`finite_output`]).
    #[inline(always)]
    fn law(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        let n = self.spec.order;
        let err = self.spec.funnel.transform(t, x[0] - r.yd)?;
        let (mut e, mut phi) = self.outer_stage(t, x, r);
        for j in 0..n - 1 {
            let k = self.stage_gain(t, j, e, phi, &err)?;
            // e_j at terms[j], k_j at terms[n + j].
            out.terms[j] = e.value();
            out.terms[n + j] = k.value();
            e = e.derivative() + k * e;
            phi = self.stage_phi(j + 1, t);
        }
        let k = self.stage_gain(t, n - 1, e, phi, &err)?;
        out.terms[n - 1] = e.value();
        out.mu = -self.gain * k.value() * e.value();
        out.error = err;
        out.fhat = None;
        Ok(())
    }
}

impl<F: Real> Controller<F> for FunnelController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        0
    }

    /// $n - 1$: $e_0^{(n-1)}$ reads $\xi_d^{(n-1)}$.
    fn reference_order(&self) -> usize {
        self.spec.order - 1
    }

    /// No internal state: never asked.
    fn state_label(&self, _index: usize) -> (&'static str, Option<usize>) {
        ("none", None)
    }

    /// $2n - 1$: $e_0, \dots, e_{n-1}$, $k_0, \dots, k_{n-2}$.
    fn term_count(&self) -> usize {
        2 * self.spec.order - 1
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let n = self.spec.order;
        if index < n {
            ("e", Some(index))
        } else {
            ("k", Some(index - n))
        }
    }

    /// Nothing to write; checks that every $e_j(t)$ is inside its funnel, so that a run does
    /// not start outside one (see [`FunnelController::with_initial_widths`]).
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        check_initial_inputs(self, t, x, r, state)?;
        self.law(t, x, r, &mut ControlOutput::default())
    }

    /// The law after the length checks; a non-finite $\mu$ is an error. Always inlined, so
    /// that [`control`](Controller::control) drops the terms it does not return.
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
        let law = self.law(t, x, r, out);
        finite_output(law, out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::{FractionalFunnel, TanTransform};
    use crate::test_support::{close, paper_funnel};

    /// A reference whose derivatives are non-zero and distinct (the law does not know they
    /// are not those of one signal).
    fn reference() -> Reference<f64> {
        let mut r = Reference::new(0.7, -0.45);
        r.higher[0] = 0.33;
        r.higher[1] = -0.21;
        r
    }

    /// The paper's quadratic bound $a_\infty + (a_0 - a_\infty)(1 - t/t_s)^2$ and its first two
    /// derivatives, by hand.
    fn quadratic(a0: f64, a_inf: f64, t: f64) -> [f64; 3] {
        let ts = 15.0;
        let r = 1.0 - t / ts;
        [
            a_inf + (a0 - a_inf) * r * r,
            -2.0 * (a0 - a_inf) * r / ts,
            2.0 * (a0 - a_inf) / (ts * ts),
        ]
    }

    /// $c, \dot c, \ddot c$ and $\psi_0, \dot\psi_0$ of the paper's funnel at `t`.
    fn centre_and_width(t: f64) -> ([f64; 3], [f64; 2]) {
        let lo = quadratic(3.6, -0.05, t);
        let up = quadratic(6.4, 0.05, t);
        (
            [
                0.5 * (up[0] + lo[0]),
                0.5 * (up[1] + lo[1]),
                0.5 * (up[2] + lo[2]),
            ],
            [0.5 * (up[0] - lo[0]), 0.5 * (up[1] - lo[1])],
        )
    }

    /// $\psi_j(t)$ and $\dot\psi_j(t)$ of an exponential design funnel.
    fn exponential(psi0: f64, psi_inf: f64, rate: f64, t: f64) -> [f64; 2] {
        let d = (psi0 - psi_inf) * (-rate * t).exp();
        [d + psi_inf, -rate * d]
    }

    #[test]
    fn matches_a_hand_evaluation_for_n_2() {
        let (g, psi0, psi_inf, lam) = (1.7, 9.0, 0.5, 0.3);
        let c = FunnelController::new(g, &[psi0], &[psi_inf], &[lam], paper_funnel(), 5.0).unwrap();
        assert_eq!((c.order(), c.state_len(), c.reference_order()), (2, 0, 1));
        let (t, r, x) = (2.3, reference(), [4.6, 0.4]);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();

        let ([cc, cc_dot, _], [psi, psi_dot]) = centre_and_width(t);
        let e = x[0] - r.yd;
        let e0 = e - cc;
        let e0_dot = x[1] - r.yd_dot - cc_dot;
        assert!(cc_dot != 0.0 && psi_dot != 0.0, "the funnel moves at t");
        let phi0 = 1.0 / psi;
        let k0 = 1.0 / (1.0 - phi0 * phi0 * e0 * e0);
        let e1 = e0_dot + k0 * e0;
        let [psi1, _] = exponential(psi0, psi_inf, lam, t);
        let k1 = 1.0 / (1.0 - e1 * e1 / (psi1 * psi1));
        let mu = -g * k1 * e1;

        assert!((0.2..0.8).contains(&(e0 / psi).abs()) && (0.2..0.8).contains(&(e1 / psi1).abs()));
        assert!(close(out.error.e, e));
        assert!(close(out.terms[0], e0), "{} vs {e0}", out.terms[0]);
        assert!(close(out.terms[1], e1), "{} vs {e1}", out.terms[1]);
        assert!(close(out.terms[2], k0));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert_eq!(out.fhat, None);
        let labels: Vec<_> = (0..c.term_count()).map(|i| c.term_label(i)).collect();
        assert_eq!(labels, [("e", Some(0)), ("e", Some(1)), ("k", Some(0))]);
    }

    #[test]
    fn matches_a_hand_evaluation_for_n_3_with_the_gain_rates() {
        let (g, psi0, psi_inf, lam) = (0.8, [9.0, 40.0], [0.5, 1.5], [0.3, 0.6]);
        let c = FunnelController::new(g, &psi0, &psi_inf, &lam, paper_funnel(), 5.0).unwrap();
        assert_eq!((c.order(), c.reference_order()), (3, 2));
        let (t, r, x) = (2.3, reference(), [4.6, 0.4, -1.1]);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();

        let ([cc, cc_dot, cc_ddot], [psi, psi_dot]) = centre_and_width(t);
        let e0 = x[0] - r.yd - cc;
        let e0_dot = x[1] - r.yd_dot - cc_dot;
        let e0_ddot = x[2] - r.higher[0] - cc_ddot;
        let phi0 = 1.0 / psi;
        let phi0_dot = -psi_dot / (psi * psi);
        let k0 = 1.0 / (1.0 - phi0 * phi0 * e0 * e0);
        // k̇0 = k0² d/dt(φ0² e0²) = 2 k0² φ0 e0 (φ̇0 e0 + φ0 ė0).
        let k0_dot = 2.0 * k0 * k0 * phi0 * e0 * (phi0_dot * e0 + phi0 * e0_dot);
        let e1 = e0_dot + k0 * e0;
        let e1_dot = e0_ddot + k0_dot * e0 + k0 * e0_dot;
        let [psi1, _] = exponential(psi0[0], psi_inf[0], lam[0], t);
        let k1 = 1.0 / (1.0 - e1 * e1 / (psi1 * psi1));
        let e2 = e1_dot + k1 * e1;
        let [psi2, _] = exponential(psi0[1], psi_inf[1], lam[1], t);
        let k2 = 1.0 / (1.0 - e2 * e2 / (psi2 * psi2));
        let mu = -g * k2 * e2;

        assert!(k0_dot.abs() > 1e-3, "the k̇0 terms matter here");
        for (ej, psij) in [(e0, psi), (e1, psi1), (e2, psi2)] {
            assert!((0.1..0.9).contains(&(ej / psij).abs()), "{ej} in ±{psij}");
        }
        assert!(close(out.terms[0], e0));
        assert!(close(out.terms[1], e1));
        assert!(close(out.terms[2], e2), "{} vs {e2}", out.terms[2]);
        assert!(close(out.terms[3], k0));
        assert!(close(out.terms[4], k1));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
    }

    #[test]
    fn order_one_is_ilchmann_ryan_sangwin() {
        let c = FunnelController::new(2.5, &[], &[], &[], paper_funnel(), 5.0).unwrap();
        assert_eq!((c.order(), c.reference_order()), (1, 0));
        let (t, r, x) = (4.0, reference(), [3.9]);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
        let ([cc, ..], [psi, _]) = centre_and_width(t);
        let e0 = x[0] - r.yd - cc;
        let mu = -2.5 * e0 / (1.0 - e0 * e0 / (psi * psi));
        assert!(e0.abs() > 0.1 * psi);
        assert!(close(out.terms[0], e0));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
    }

    #[test]
    fn a_symmetric_funnel_is_not_shifted() {
        let q = FractionalFunnel::new(5.9, 0.05, 10.0 / 13.0, 10.0).unwrap();
        let funnel = TanTransform::new(q.into()).unwrap().into();
        let c = FunnelController::new(1.0, &[20.0], &[0.5], &[0.3], funnel, 5.0).unwrap();
        let (t, r, x) = (3.0, reference(), [2.0, 0.3]);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
        let b = q.bound(t);
        let e = x[0] - r.yd;
        let k0 = 1.0 / (1.0 - e * e / (b.value * b.value));
        let e1 = x[1] - r.yd_dot + k0 * e;
        assert!(close(out.terms[0], e));
        assert!(close(out.terms[1], e1));
    }

    #[test]
    fn rejects_bad_parameters_by_key() {
        let f = paper_funnel();
        let key = |r: Result<FunnelController<f64>, CoreError>| match r.unwrap_err() {
            CoreError::InvalidParameter { name, index, .. } => (name, index),
            other => panic!("{other:?}"),
        };
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                key(FunnelController::new(bad, &[1.0], &[0.5], &[1.0], f, 5.0)),
                ("gain", None)
            );
            assert_eq!(
                key(FunnelController::new(1.0, &[1.0], &[0.5], &[1.0], f, bad)),
                ("m", None)
            );
            assert_eq!(
                key(FunnelController::new(
                    1.0,
                    &[1.0, bad],
                    &[0.5, 0.5],
                    &[1.0, 1.0],
                    f,
                    5.0
                )),
                ("psi0", Some(1))
            );
            assert_eq!(
                key(FunnelController::new(
                    1.0,
                    &[1.0, 1.0],
                    &[bad, 0.5],
                    &[1.0, 1.0],
                    f,
                    5.0
                )),
                ("psi_inf", Some(0))
            );
            assert_eq!(
                key(FunnelController::new(
                    1.0,
                    &[1.0, 1.0],
                    &[0.5, 0.5],
                    &[1.0, bad],
                    f,
                    5.0
                )),
                ("psi_rate", Some(1))
            );
        }
        assert!(matches!(
            FunnelController::new(1.0, &[1.0], &[0.5, 0.5], &[1.0], f, 5.0),
            Err(CoreError::DimensionMismatch {
                expected: 1,
                found: 2,
                ..
            })
        ));
        assert!(matches!(
            FunnelController::new(1.0, &[1.0, 1.0], &[0.5, 0.5], &[1.0], f, 5.0),
            Err(CoreError::DimensionMismatch {
                expected: 2,
                found: 1,
                ..
            })
        ));
        let long = [1.0; MAX_ORDER];
        assert_eq!(
            key(FunnelController::new(1.0, &long, &long, &long, f, 5.0)),
            ("order", None)
        );
        let most = [1.0; MAX_ORDER - 1];
        assert!(FunnelController::new(1.0, &most, &most, &most, f, 5.0).is_ok());
    }

    #[test]
    fn leaving_a_funnel_is_reported_with_its_bounds() {
        let c = FunnelController::new(1.0, &[1.0], &[0.5], &[1.0], paper_funnel(), 5.0).unwrap();
        let r = reference();
        // Stage 0: e above h_up(0) = 6.4.
        let err = c
            .evaluate(0.0, &[r.yd + 6.5, 0.0], r, &[], &mut [])
            .unwrap_err();
        assert_eq!(
            err,
            CoreError::FunnelViolated {
                t: 0.0,
                stage: crate::Stage::Tracking,
                error: 6.5,
                lower: 3.6,
                upper: 6.4
            }
        );
        // Stage 1: e0 = 0 (mid-funnel), so e1 = ė0 = ξ2 - ẏd - ċ, outside ψ1(t).
        let t = 0.5;
        let ([cc, cc_dot, _], _) = centre_and_width(t);
        let xi2 = 3.0 + r.yd_dot + cc_dot;
        let err = c
            .evaluate(t, &[r.yd + cc, xi2], r, &[], &mut [])
            .unwrap_err();
        let [psi1, _] = exponential(1.0, 0.5, 1.0, t);
        match err {
            CoreError::FunnelViolated {
                t: te,
                stage,
                error,
                lower,
                upper,
            } => {
                assert_eq!(te, t);
                assert_eq!(stage, crate::Stage::Derivative(1));
                assert_eq!(stage.number(), 2);
                assert!((error - 3.0).abs() < 1e-12, "{error}");
                assert!(close(upper, psi1) && lower == -upper);
            }
            other => panic!("{other:?}"),
        }
        // A NaN velocity is a non-finite plant state, not a violation.
        let err = c
            .evaluate(t, &[r.yd + cc, f64::NAN], r, &[], &mut [])
            .unwrap_err();
        assert!(
            matches!(err, CoreError::NonFinite { index: 1, .. }),
            "{err:?}"
        );
        assert!(c.initial_state(t, &[r.yd + cc, xi2], r, &mut []).is_err());
        assert!(c
            .initial_state(t, &[r.yd + cc, r.yd_dot + cc_dot], r, &mut [])
            .is_ok());
    }

    #[test]
    fn initial_widths_put_every_stage_at_most_half_way_out() {
        // The paper's start: e(0) = 5, centre 5, so e0(0) = 0; a fast initial velocity.
        let r = Reference::new(0.0, 1.0);
        let x = [5.0, 4.2, -3.0, 2.0];
        let c = FunnelController::new(
            1.0,
            &[0.1; 3],
            &[0.2, 0.3, 0.4],
            &[0.5, 1.0, 2.0],
            paper_funnel(),
            5.0,
        )
        .unwrap();
        assert!(
            c.initial_state(0.0, &x, r, &mut []).is_err(),
            "ψ_j(0) = 0.1 is too narrow"
        );
        for t0 in [0.0, 1.5] {
            let w = c.with_initial_widths(t0, &x, r).unwrap();
            w.initial_state(t0, &x, r, &mut []).unwrap();
            let out = w.evaluate(t0, &x, r, &[], &mut []).unwrap();
            for j in 1..4 {
                let psi = w.stage_funnel(j).unwrap();
                let width = psi.bound(t0).value;
                let expected = (2.0 * out.terms[j].abs()).max(psi.terminal());
                assert!(
                    (width - expected).abs() < 1e-12 * expected,
                    "stage {j} at t0 = {t0}"
                );
                assert!(out.terms[j].abs() / width <= 0.5 + 1e-15);
                if t0 == 0.0 {
                    assert_eq!(psi.initial(), expected);
                }
            }
            assert!(w.stage_funnel(0).is_none() && w.stage_funnel(4).is_none());
        }
        // A stage already small stays at ψ_∞: e0(0) = 0, so e1(0) = ė0(0) = 0.1 < ψ_∞ / 2.
        let c = FunnelController::new(1.0, &[7.0], &[0.5], &[1.0], paper_funnel(), 5.0).unwrap();
        let ([_, cc_dot, _], _) = centre_and_width(0.0);
        let x = [5.0, r.yd_dot + cc_dot + 0.1];
        let w = c.with_initial_widths(0.0, &x, r).unwrap();
        assert_eq!(w.stage_funnel(1).unwrap().initial(), 0.5);
        // Outside the scenario funnel: refused.
        assert!(matches!(
            c.with_initial_widths(0.0, &[7.0, 0.0], r),
            Err(CoreError::FunnelViolated { .. })
        ));
    }
}
