//! Barrier-Lyapunov-function backstepping for a time-varying asymmetric output constraint: the
//! funnel enters the law as a barrier that grows without bound at its edges, so a bounded
//! Lyapunov function is a kept funnel.
//!
//! Sources: K. P. Tee, B. Ren and S. S. Ge, "Control of nonlinear systems with time-varying
//! output constraints", *Automatica* 47(11), 2011 (the time-varying barrier, TRG below);
//! K. P. Tee, S. S. Ge and E. H. Tay, "Barrier Lyapunov functions for the control of
//! output-constrained nonlinear systems", *Automatica* 45(4), 2009 (the asymmetric barrier and
//! its exponent $p$, TGT). The plant is ppctl's chain $\dot\xi_i = \xi_{i+1}$ ($i < n$),
//! $\dot\xi_n = f + u_\mu + d$ with $u_\mu = D(\mu) \approx b_0\mu$, $b_0 = m$.
//!
//! ## The constraint and the target
//! TRG bound the output by $\underline k_c(t) < \xi_1 < \overline k_c(t)$ and write the error
//! $z_1 = \xi_1 - \xi_d$ in $-k_a < z_1 < k_b$, $k_a = \xi_d - \underline k_c$,
//! $k_b = \overline k_c - \xi_d$; the reference must lie inside ($k_a, k_b > 0$). Here the
//! constraint is the scenario's funnel $h_{low}(t) < e < h_{up}(t)$ on $e = \xi_1 - \xi_d$, so
//! TRG's $k_a = -h_{low}$, $k_b = h_{up}$. The paper's funnel does not hold $e = 0$ until
//! $t \approx 13.2$ s ($h_{low}(0) = 3.6$), so $k_a < 0$ there and TRG's law is undefined.
//! **Choice**: the law steers $e$ to the target
//! $$c(t) = h_{low}(t) + \nu^*\,w(t),\qquad w = h_{up} - h_{low},\qquad
//! \nu^* = \frac{-l_\infty}{u_\infty - l_\infty},$$
//! the point that divides the funnel as $e = 0$ divides its final band $(l_\infty, u_\infty)$
//! (which must hold 0). With $z_1 = e - c$,
//! $$k_a = c - h_{low} = \nu^* w,\qquad k_b = h_{up} - c = (1 - \nu^*)\,w,\qquad
//! -k_a < z_1 < k_b \iff h_{low} < e < h_{up}:$$
//! the barrier is the funnel itself. Where the funnel is proportional to its final band (a
//! symmetric $|e| < q(t)$, or $-\underline M\rho < e < \overline M\rho$), $c \equiv 0$ and this is
//! TRG's law with their $k_a, k_b$. In the paper's funnel ($\nu^* = 1/2$) $c$ is its centre,
//! $5(1 - t/15)^2$ before $t_s$, and $0$ after.
//!
//! ## The law
//! TGT's asymmetric barrier with $q(z_1) = 1$ for $z_1 > 0$, else 0, and an integer $p \ge 1$:
//! $$V_1 = \frac{q}{2p}\ln\frac{k_b^{2p}}{k_b^{2p} - z_1^{2p}}
//!       + \frac{1-q}{2p}\ln\frac{k_a^{2p}}{k_a^{2p} - z_1^{2p}}$$
//! ($p = 1$: $V_1 = \tfrac12\ln\frac{k_b^2}{k_b^2 - z_1^2}$ for $z_1 > 0$). Let $\kappa = k_b$ if
//! $z_1 > 0$, else $k_a$: the distance from the target to the edge $z_1$ heads for. Both have
//! the rate $\dot\kappa/\kappa = \dot w/w$, so
//! $$\dot V_1 = g_1\Big(\dot z_1 - \frac{\dot w}{w}z_1\Big),\qquad
//! g_1 = \frac{z_1^{2p-1}}{\kappa^{2p} - z_1^{2p}} = \frac{\zeta^{2p-1}}{\kappa(1 - \zeta^{2p})},
//! \quad \zeta = z_1/\kappa \in (-1, 1).$$
//! With $\alpha_0 = \xi_d + c$ and $z_i = \xi_i - \alpha_{i-1}$:
//! $$\alpha_1 = \dot\alpha_0 - \Big(k_1 - \frac{\dot w}{w}\Big)z_1,\qquad
//! \alpha_2 = \dot\alpha_1 - g_1 - k_2 z_2,\qquad
//! \alpha_i = \dot\alpha_{i-1} - z_{i-1} - k_i z_i\quad (3 \le i \le n),$$
//! $$\mu = \frac{1}{b_0}\Big(\alpha_n - K\,\mathrm{sat}(z_n/\Phi)\Big)$$
//! ($\alpha_n$ is not a virtual control but the $\dot\xi_n$ the nominal chain is asked for; for
//! $n = 1$, $\mu = (\alpha_1 - K\mathrm{sat}(z_1/\Phi))/b_0$). **Choice**: TRG's $\alpha_1$
//! dominates the bounds' rates, $-(k_1 + \bar k_1)z_1$ with
//! $\bar k_1 = \sqrt{(\dot k_a/k_a)^2 + (\dot k_b/k_b)^2 + \beta}$, because their two branches
//! move at different rates; with the target above both move at $\dot w/w$, and the law cancels
//! it: $\zeta$ then obeys $\dot\zeta = -k_1\zeta + z_2/\kappa$, the funnel's shrinking costs no
//! gain, and there is no $\beta$.
//!
//! ## How it copes without $f$
//! The fairness rule gives it no $f$, $d$ or breakpoints: $\mu$ is the law of the nominal chain
//! ($f = d = 0$, $u_\mu = b_0\mu$), and everything else is the mixed disturbance
//! $\bar f = f + d + (u_\mu - b_0\mu)$, which enters the last stage:
//! $\dot z_n = \bar f + \alpha_n - K\mathrm{sat}(z_n/\Phi) - \dot\alpha_{n-1}$ (for $n \ge 2$). The
//! robust gain $K$ on that stage plays the role of sliding mode's switching gain. With
//! $V = V_1 + \tfrac12\sum_{i \ge 2} z_i^2$ every coupling term cancels,
//! $$\dot V = -k_1 z_1 g_1 - \sum_{i=2}^{n} k_i z_i^2 + z_n\big(\bar f - K\mathrm{sat}(z_n/\Phi)\big),$$
//! and $z_1 g_1 \ge 2p V_1$ (from $\ln\frac{1}{1-x} \le \frac{x}{1-x}$). If $|\bar f| \le \bar F \le K$
//! the last term is at most $\bar F^2\Phi/(4K)$, so $\dot V \le -\lambda V + \bar F^2\Phi/(4K)$
//! with $\lambda = \min(2pk_1, 2k_2, \dots, 2k_n)$: $V$ stays below
//! $\max(V(0), \bar F^2\Phi/(4K\lambda))$. If $K < \bar F$, Young's inequality,
//! $z_n\bar f \le \tfrac{k_n}{2}z_n^2 + \bar F^2/(2k_n)$, still keeps $V$ below
//! $\max(V(0), \bar F^2/(2k_n\lambda'))$, $\lambda' = \min(2pk_1, 2k_2, \dots, k_n)$. Either
//! way $V \le \bar V$, and $V_1 \to \infty$ at the edges: $e$ never leaves the funnel, whatever
//! the bounded $\bar f$ (the dead-zone's gap included), and $|\zeta| \le
//! (1 - e^{-2p\bar V})^{1/2p} < 1$ throughout; the gains set only how close it comes. ($\bar F$
//! bounds $\bar f$ along the run: $f$ is a function of a state the barrier keeps bounded, the
//! usual semi-global reading.) This holds for the exact continuous loop; sampling and noise
//! can still take $e$ out, and then the run stops, as for ppc-lc and funnel control: the
//! barrier has no value outside.
//!
//! ## The derivatives
//! $\dot\alpha_{i-1}$ is computed exactly, as funnel control computes its $\dot e_j$: each
//! quantity is a truncated Taylor series in $t$ ([`Jet`]), with $\dot\xi_i = \xi_{i+1}$ for
//! $i < n$, so $\alpha_{i-1}$, a function of $t, \xi_1, \dots, \xi_{i-1}$, has its derivatives
//! from $\xi_2, \dots, \xi_i$ alone and never needs $f$. **Choice**: exact derivatives rather
//! than command filters (dynamic surface control): the law stays TRG's, with no filter states,
//! no filter bandwidths to tune, and no filter error to bound; and the one mechanism serves
//! both laws that differentiate the funnel. Jets of length $n$ hold $z_1$,
//! $\dot\alpha_0$, $\dot w/w$, $\kappa$ and $g_1$; $\alpha_i$ and $z_{i+1}$ are of length
//! $n - i$ (the last derivative of each is the next one's value). The law reads the funnel's
//! derivatives up to order $n$ and $\xi_d^{(n)}$
//! ([`reference_order`](Controller::reference_order) $= n$).
//!
//! ## What the law reads (fairness)
//! The order $n$, the measured state $\xi$, $\xi_d, \dots, \xi_d^{(n)}$, the scenario's funnel
//! with its derivatives and its final band, and $b_0 = m$. Not $f$, $d$ or the dead-zone's
//! breakpoints. No internal state, no estimate (`fhat` is `None`).
//!
//! ## Choices
//! - **$p$** (key `p`): TGT take $2p \ge n$ so that $g_1$, whose branches at $z_1 = 0$ differ
//!   from the $(2p-1)$-th derivative on, is $n - 2$ times differentiable, as $\mu$ needs; a
//!   smaller $p$ only makes $\mu$ jump when $z_1$ changes sign, and only if $k_a \ne k_b$
//!   ($\nu^* \ne 1/2$).
//! - **$\mathrm{sat}$** is sliding mode's, $z/\max(\Phi, |z|)$ (a NaN still reaches $\mu$);
//!   $K = 0$ removes the robust term.
//! - **Leaving the funnel** (NaN included) is [`CoreError::FunnelViolated`] for the tracking
//!   error, with $e$ and the funnel's bounds. No inner stage is constrained.
//! - **Smoothness**: the law reads $h^{(n)}$, so $\mu$ is continuous where the funnel is $n$
//!   times continuously differentiable. The paper's quadratic funnel is $C^1$ at $t_s$: there
//!   $\ddot c$ and $\ddot w$ jump, and so (for $n = 2$) does $\mu$, by
//!   $-(\ddot c + z_1\ddot w/w)/b_0$ of just before $t_s$ (a bounded amount: $-0.0098$ at
//!   $z_1 = 0.02$ on the paper's case). A polynomial funnel of order $m = n + 1$ (the key
//!   `controller.funnel.order`) is $C^n$, and removes the jump; the default order stays the
//!   one the other laws need, since `compare` judges every law by one funnel. Qiu's
//!   fractional bound has unbounded derivatives at $t_s$ from some order on.

use super::{
    check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller, Reference, Spec,
    MAX_ORDER,
};
use crate::error::positive;
use crate::funnel::{ErrorTransform, Funnel, TransformedError};
use crate::jet::Jet;
use crate::{CoreError, Real, Requirement};

/// Barrier-Lyapunov-function backstepping (Tee, Ren & Ge 2011; Tee, Ge & Tay 2009). No internal
/// state.
///
/// | symbol | field | TRG / TGT / scenario key |
/// |---|---|---|
/// | $n$; $h_{low}, h_{up}$ (so $w$, $c$, $k_a$, $k_b$); $b_0 = m$ | `spec` ([`Spec`]) | the output constraint / the scenario's funnel / `slope` |
/// | $\nu^*$ | `split` | the target's place in the funnel, from the final band |
/// | $k_1, \dots, k_n$ | `k` | $k_i$ of $\alpha_i$ / `k` |
/// | $p$ | `p` | TGT's exponent of the barrier / `p` |
/// | $K$ | `gain` | the last stage's robust gain / `gain` |
/// | $\Phi$ | `boundary` | its boundary layer / `boundary` |
///
/// Its terms ([`ControlOutput::terms`], $2n$ of them), recorded under these names:
///
/// | entries | symbol | names |
/// |---|---|---|
/// | $0 .. n-1$ | $z_1 = e - c, z_2, \dots, z_n$ | `z1` … `zn` |
/// | $n .. 2n-2$ | $\alpha_1, \dots, \alpha_{n-1}$ | `alpha1` … `alpha{n-1}` |
/// | $2n - 1$ | $-K\,\mathrm{sat}(z_n/\Phi)$, in units of $\dot\xi_n$ | `switching` |
///
/// The target is $c = e - z_1$ (`error.e` less `z1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierLyapunovController<F> {
    spec: Spec<F>,
    split: F,
    k: [F; MAX_ORDER],
    p: u32,
    gain: F,
    boundary: F,
}

impl<F: Real> BarrierLyapunovController<F> {
    /// The law of order $n$ = `k.len()` (1..=[`MAX_ORDER`]), every $k_i > 0$ (`k`), the
    /// barrier's exponent $1 \le p \le$ [`MAX_ORDER`] (`p`), the robust gain $K \ge 0$ (`gain`)
    /// and its layer $\Phi > 0$ (`boundary`); `funnel` is the scenario's, whose final band
    /// $(l_\infty, u_\infty)$ must hold 0 (`l_a` < 0, `k_a` > 0, as the funnel names them), and
    /// `slope` is $b_0 = m > 0$.
    pub fn new(
        k: &[F],
        p: u32,
        gain: F,
        boundary: F,
        funnel: Funnel<F>,
        slope: F,
    ) -> Result<Self, CoreError> {
        let order = k.len();
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: order as f64,
                requirement: Requirement::Between(1.0, MAX_ORDER as f64),
            });
        }
        let mut gains = [F::one(); MAX_ORDER];
        for (i, &ki) in k.iter().enumerate() {
            gains[i] = positive("k", Some(i), ki)?;
        }
        if !(1..=MAX_ORDER as u32).contains(&p) {
            return Err(CoreError::InvalidParameter {
                name: "p",
                index: None,
                value: f64::from(p),
                requirement: Requirement::Between(1.0, MAX_ORDER as f64),
            });
        }
        if !(gain.is_finite() && gain >= F::zero()) {
            return Err(CoreError::InvalidParameter {
                name: "gain",
                index: None,
                value: gain.as_f64(),
                requirement: Requirement::NonNegative,
            });
        }
        let boundary = positive("boundary", None, boundary)?;
        let (lo, up) = funnel.final_band();
        for (ok, name, value, requirement) in [
            (lo < F::zero(), "l_a", lo, Requirement::LessThan("0")),
            (up > F::zero(), "k_a", up, Requirement::GreaterThan("0")),
        ] {
            if !ok {
                return Err(CoreError::InvalidParameter {
                    name,
                    index: None,
                    value: value.as_f64(),
                    requirement,
                });
            }
        }
        Ok(Self {
            spec: Spec::new(order, funnel, slope)?,
            split: -lo / (up - lo),
            k: gains,
            p,
            gain,
            boundary,
        })
    }

    /// The gains $k_1, \dots, k_n$.
    pub fn gains(&self) -> &[F] {
        &self.k[..self.spec.order]
    }

    /// $\nu^*$: where the target lies in the funnel, $c = h_{low} + \nu^*(h_{up} - h_{low})$.
    pub fn split(&self) -> F {
        self.split
    }

    /// $c(t)$, the error the law steers to, and $w(t)$: their derivatives $0..=n$ at `t`
    /// (entries beyond $n$ zero).
    #[inline(always)]
    fn target_and_width(&self, t: F) -> ([F; MAX_ORDER + 1], [F; MAX_ORDER + 1]) {
        let (mut c, mut w) = ([F::zero(); MAX_ORDER + 1], [F::zero(); MAX_ORDER + 1]);
        for k in 0..=self.spec.order {
            let (lo, up) = self.spec.funnel.bounds_derivative(t, k as u32);
            w[k] = up - lo;
            c[k] = lo + self.split * w[k];
        }
        (c, w)
    }

    /// The jet of $g_1 = \zeta^{2p-1}/(\kappa(1 - \zeta^{2p}))$, with $1 - \zeta^{2p}$ as
    /// $(1 - \zeta)(1 + \zeta)\sum_{j<p}\zeta^{2j}$: no cancellation near the edge.
    #[inline(always)]
    fn barrier_gradient(&self, zeta: Jet<F>, kappa: Jet<F>) -> Jet<F> {
        let len = zeta.len();
        let one = Jet::constant(F::one(), len);
        let square = zeta * zeta;
        let (mut odd, mut sum, mut even) = (zeta, one, one);
        for _ in 1..self.p {
            odd = odd * square;
            even = even * square;
            sum = sum + even;
        }
        odd * (kappa * (one - zeta) * (one + zeta) * sum).recip()
    }

    #[cold]
    fn violation(t: F, err: &TransformedError<F>) -> CoreError {
        CoreError::FunnelViolated {
            t: t.as_f64(),
            stage: crate::Stage::Tracking,
            error: err.e.as_f64(),
            lower: err.lower.as_f64(),
            upper: err.upper.as_f64(),
        }
    }

    /// The stages into `out`, on slices of the right lengths; $\mu$ may be non-finite (see
    /// [`finite_output`]). Array index $i - 1$ holds subscript $i$.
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
        out.error = err;
        let (c, w) = self.target_and_width(t);
        // Stage 1: z1 = e - c with ż1 = ξ2 - ξ̇d - ċ, and so on up to z1^(n-1).
        let z1 = Jet::from_fn(n, |k| x[k] - r.derivative(k) - c[k]);
        let alpha0_dot = Jet::from_fn(n, |k| r.derivative(k + 1) + c[k + 1]);
        let width = Jet::from_fn(n, |k| w[k]);
        let rate = Jet::from_fn(n, |k| w[k + 1]) * width.recip();
        let side = if z1.value() > F::zero() {
            F::one() - self.split
        } else {
            self.split
        };
        let kappa = width.scale(side);
        let zeta = z1 * kappa.recip();
        // `!(a < b)` also catches NaN; the transform has checked e, this the rounding of ζ.
        if !(zeta.value().abs() < F::one()) {
            return Err(Self::violation(t, &err));
        }
        let k1 = Jet::constant(self.k[0], n);
        let mut alpha = alpha0_dot + (rate - k1) * z1;
        let mut z = z1;
        // ψ_{i-1}, the coupling α_i cancels: g1 for i = 2, z_{i-1} beyond.
        let mut coupling = self.barrier_gradient(zeta, kappa);
        out.terms[0] = z1.value();
        for i in 2..=n {
            out.terms[n + i - 2] = alpha.value();
            let state = Jet::from_fn(n + 1 - i, |k| x[i - 1 + k]);
            let zi = state - alpha;
            out.terms[i - 1] = zi.value();
            alpha = alpha.derivative() - coupling - zi.scale(self.k[i - 1]);
            coupling = zi;
            z = zi;
        }
        let zn = z.value();
        let switching = -self.gain * zn / self.boundary.max(zn.abs());
        out.terms[2 * n - 1] = switching;
        out.mu = (alpha.value() + switching) / self.spec.slope;
        out.fhat = None;
        Ok(())
    }
}

/// [`Controller::slope`] is $b_0 = m$, which $\mu$ divides by.
impl<F: Real> Controller<F> for BarrierLyapunovController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        0
    }

    /// $n$: $\alpha_{n-1}^{(1)}$ holds $\alpha_0^{(n)}$, so $\xi_d^{(n)}$.
    fn reference_order(&self) -> usize {
        self.spec.order
    }

    /// No internal state: never asked.
    fn state_label(&self, _index: usize) -> (&'static str, Option<usize>) {
        ("none", None)
    }

    /// $2n$: $z_1, \dots, z_n$, $\alpha_1, \dots, \alpha_{n-1}$, the switching term.
    fn term_count(&self) -> usize {
        2 * self.spec.order
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let n = self.spec.order;
        if index < n {
            ("z", Some(index + 1))
        } else if index < 2 * n - 1 {
            ("alpha", Some(index - n + 1))
        } else {
            ("switching", None)
        }
    }

    /// Nothing to write; checks that $e(t_0)$ is inside the funnel, so that a run that cannot
    /// start says so here.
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
    use crate::funnel::{
        FractionalFunnel, LogTransform, PerformanceFunction, PolynomialFunnel, TanTransform,
    };
    use crate::test_support::{close, close_or_small, paper_funnel};
    use crate::Quantity;
    use proptest::prelude::*;

    /// A reference whose derivatives are non-zero and distinct.
    fn reference() -> Reference<f64> {
        let mut r = Reference::new(0.7, -0.45);
        r.higher[0] = 0.33;
        r.higher[1] = -0.21;
        r
    }

    /// The quadratic bound $a_\infty + (a_0 - a_\infty)(1 - t/t_s)^2$ and its first two
    /// derivatives, by hand, for $t < t_s$ (the third is zero).
    fn quadratic(a0: f64, a_inf: f64, ts: f64, t: f64) -> [f64; 3] {
        let r = 1.0 - t / ts;
        [
            a_inf + (a0 - a_inf) * r * r,
            -2.0 * (a0 - a_inf) * r / ts,
            2.0 * (a0 - a_inf) / (ts * ts),
        ]
    }

    /// A funnel whose final band $(-0.02, 0.08)$ puts the target at $\nu^* = 0.2$: the two
    /// sides of the barrier differ.
    fn lopsided() -> Funnel<f64> {
        LogTransform::general(
            PolynomialFunnel::quadratic(-1.0, -0.02, 10.0)
                .unwrap()
                .into(),
            PolynomialFunnel::quadratic(3.0, 0.08, 10.0).unwrap().into(),
        )
        .unwrap()
        .into()
    }

    /// $c$ and $w$ with their first two derivatives for quadratic bounds `lo`, `up`, by hand.
    fn target_and_width(lo: [f64; 3], up: [f64; 3], split: f64) -> ([f64; 3], [f64; 3]) {
        let w = [up[0] - lo[0], up[1] - lo[1], up[2] - lo[2]];
        (
            [
                lo[0] + split * w[0],
                lo[1] + split * w[1],
                lo[2] + split * w[2],
            ],
            w,
        )
    }

    /// $\mathrm{sat}(z/\Phi)$.
    fn sat(z: f64, phi: f64) -> f64 {
        (z / phi).clamp(-1.0, 1.0)
    }

    #[test]
    fn second_order_law_matches_a_hand_evaluation() {
        let (k1, k2, gain, phi, m) = (1.3, 2.1, 4.0, 0.5, 5.0);
        let c = BarrierLyapunovController::new(&[k1, k2], 1, gain, phi, paper_funnel(), m).unwrap();
        assert_eq!((c.order(), c.state_len(), c.reference_order()), (2, 0, 2));
        assert_eq!(c.split(), 0.5);
        let (t, r) = (2.3, reference());
        let lo = quadratic(3.6, -0.05, 15.0, t);
        let up = quadratic(6.4, 0.05, 15.0, t);
        let ([c0, c1, c2], [w0, w1, w2]) = target_and_width(lo, up, 0.5);
        // Above the target and below it; x2 puts z2 inside the layer once, outside once.
        for (x1, x2) in [(r.yd + c0 + 0.6, 0.4), (r.yd + c0 - 0.5, -3.0)] {
            let out = c.evaluate(t, &[x1, x2], r, &[], &mut []).unwrap();
            let z1 = x1 - r.yd - c0;
            let z1_dot = x2 - r.yd_dot - c1;
            let kappa = 0.5 * w0;
            let rate = w1 / w0;
            let rate_dot = w2 / w0 - rate * rate;
            let alpha1 = r.yd_dot + c1 + (rate - k1) * z1;
            let alpha1_dot = r.higher[0] + c2 + rate_dot * z1 + (rate - k1) * z1_dot;
            let g1 = z1 / (kappa * kappa - z1 * z1);
            let z2 = x2 - alpha1;
            let switching = -gain * sat(z2, phi);
            let mu = (alpha1_dot - g1 - k2 * z2 + switching) / m;

            assert!((0.2..0.8).contains(&(z1 / kappa).abs()), "{z1} of {kappa}");
            assert!(close(out.error.e, x1 - r.yd));
            assert!(close(out.terms[0], z1), "{} vs {z1}", out.terms[0]);
            assert!(close(out.terms[1], z2), "{} vs {z2}", out.terms[1]);
            assert!(close(out.terms[2], alpha1), "{} vs {alpha1}", out.terms[2]);
            assert!(close(out.terms[3], switching));
            assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
            assert_eq!(out.fhat, None);
            assert_eq!(c.control(t, &[x1, x2], r, &[], &mut []).unwrap(), out.mu);
        }
        let labels: Vec<_> = (0..c.term_count()).map(|i| c.term_label(i)).collect();
        assert_eq!(
            labels,
            [
                ("z", Some(1)),
                ("z", Some(2)),
                ("alpha", Some(1)),
                ("switching", None)
            ]
        );
    }

    /// The rustdoc's smoothness claim: on the paper's quadratic funnel ($C^1$ at $t_s$) $\mu$
    /// jumps at $t_s$ by $-(\ddot c + z_1\ddot w/w)/b_0$ of just before (both vanish after);
    /// on cubic bounds ($C^2$, as $n = 2$ reads $h^{(2)}$) it is continuous.
    #[test]
    fn mu_jumps_at_ts_only_where_the_funnel_is_not_n_times_differentiable() {
        let (k, gain, phi, m, ts) = ([1.3, 2.1], 4.0, 0.5, 5.0, 15.0);
        let r = reference();
        let cubic: Funnel<f64> = LogTransform::new(
            PolynomialFunnel::new(3.6, -0.05, ts, 3).unwrap().into(),
            PolynomialFunnel::new(6.4, 0.05, ts, 3).unwrap().into(),
        )
        .unwrap()
        .into();
        let jump = |funnel: Funnel<f64>, x: [f64; 2]| {
            let c = BarrierLyapunovController::new(&k, 1, gain, phi, funnel, m).unwrap();
            let mu = |t: f64| c.evaluate(t, &x, r, &[], &mut []).unwrap().mu;
            let eps = 1e-9;
            mu(ts + eps) - mu(ts - eps)
        };
        // At t_s the target is 0 and w = 0.1; z1 = 0.02 inside the band, z2 in the layer.
        let x = [r.yd + 0.02, r.yd_dot - 0.1];
        let before = |a0: f64, a_inf: f64| quadratic(a0, a_inf, ts, ts - 1e-9);
        let ([_, _, c2], [w0, _, w2]) =
            target_and_width(before(3.6, -0.05), before(6.4, 0.05), 0.5);
        let z1 = 0.02;
        let by_hand = -(c2 + z1 * w2 / w0) / m;
        let quadratic_jump = jump(paper_funnel(), x);
        assert!(by_hand.abs() > 1e-3, "{by_hand}");
        assert!(
            (quadratic_jump - by_hand).abs() < 1e-6 * by_hand.abs(),
            "{quadratic_jump} vs {by_hand}"
        );
        let cubic_jump = jump(cubic, x);
        assert!(cubic_jump.abs() < 1e-6, "{cubic_jump}");
    }

    /// $n = 3$, $p = 2$, on a funnel with $\nu^* = 0.2$, on both sides of the target:
    /// $\ddot\alpha_1$, $\dot g_1$ and $\dot\alpha_2$ written out.
    #[test]
    fn third_order_asymmetric_law_matches_a_hand_evaluation() {
        let (k, gain, phi, m) = ([0.9, 1.7, 2.6], 3.0, 0.2, 2.0);
        let c = BarrierLyapunovController::new(&k, 2, gain, phi, lopsided(), m).unwrap();
        assert_eq!(c.reference_order(), 3);
        assert!(close(c.split(), 0.2));
        let (t, r) = (1.7, reference());
        let lo = quadratic(-1.0, -0.02, 10.0, t);
        let up = quadratic(3.0, 0.08, 10.0, t);
        let ([c0, c1, c2], [w0, w1, w2]) = target_and_width(lo, up, 0.2);
        // z1 > 0 (κ = 0.8 w) and z1 < 0 (κ = 0.2 w).
        for (z1, side) in [(0.9, 0.8), (-0.2, 0.2)] {
            let x = [r.yd + c0 + z1, 0.3, -0.7];
            let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
            let z1_dot = x[1] - r.yd_dot - c1;
            let z1_ddot = x[2] - r.higher[0] - c2;
            let (kappa, kappa_dot) = (side * w0, side * w1);
            let rate = w1 / w0;
            let rate_dot = w2 / w0 - rate * rate;
            // d/dt (ẅ/w − (ẇ/w)²) with w''' = 0.
            let rate_ddot = -w2 * w1 / (w0 * w0) - 2.0 * rate * rate_dot;
            let alpha1 = r.yd_dot + c1 + (rate - k[0]) * z1;
            let alpha1_dot = r.higher[0] + c2 + rate_dot * z1 + (rate - k[0]) * z1_dot;
            let alpha1_ddot =
                r.higher[1] + rate_ddot * z1 + 2.0 * rate_dot * z1_dot + (rate - k[0]) * z1_ddot;
            // g = z³/(κ⁴ − z⁴), differentiated through z1 and κ.
            let d = kappa.powi(4) - z1.powi(4);
            let g1 = z1.powi(3) / d;
            let dg_dz = (3.0 * z1 * z1 * d + 4.0 * z1.powi(6)) / (d * d);
            let dg_dkappa = -4.0 * z1.powi(3) * kappa.powi(3) / (d * d);
            let g1_dot = dg_dz * z1_dot + dg_dkappa * kappa_dot;
            let z2 = x[1] - alpha1;
            let z2_dot = x[2] - alpha1_dot;
            let alpha2 = alpha1_dot - g1 - k[1] * z2;
            let alpha2_dot = alpha1_ddot - g1_dot - k[1] * z2_dot;
            let z3 = x[2] - alpha2;
            let switching = -gain * sat(z3, phi);
            let mu = (alpha2_dot - z2 - k[2] * z3 + switching) / m;

            assert!((0.2..0.8).contains(&(z1 / kappa).abs()), "{z1} of {kappa}");
            assert!(
                g1_dot.abs() > 1e-2 && rate_ddot != 0.0,
                "the rates matter here"
            );
            // [z1, z2, z3, α1, α2, switching].
            for (i, v) in [z1, z2, z3, alpha1, alpha2, switching]
                .into_iter()
                .enumerate()
            {
                assert!(
                    close_or_small(out.terms[i], v),
                    "term {i}: {} vs {v}",
                    out.terms[i]
                );
            }
            assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        }
    }

    /// On a symmetric funnel the target is 0, so $z_1 = e$; $n = 1$ is
    /// $\mu = (\dot\xi_d + (\dot q/q - k_1)e - K\mathrm{sat}(e/\Phi))/b_0$.
    #[test]
    fn first_order_on_the_tan_funnel() {
        let q = FractionalFunnel::new(2.0, 0.1, 0.5, 4.0).unwrap();
        let funnel = TanTransform::new(q.into()).unwrap().into();
        let c = BarrierLyapunovController::new(&[3.0], 1, 1.5, 0.1, funnel, 2.0).unwrap();
        let (t, x) = (1.1, [0.9]);
        let r = Reference::new(0.2, -0.4);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
        let b = q.bound(t);
        let e = x[0] - r.yd;
        let mu = (r.yd_dot + (b.rate / b.value - 3.0) * e - 1.5 * sat(e, 0.1)) / 2.0;
        assert!(close(out.terms[0], e));
        assert!(close(out.terms[1], -1.5));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert_eq!(c.term_count(), 2);
    }

    /// $-a\rho < e < b\rho$ is TRG's own case: the target is 0 throughout.
    #[test]
    fn a_proportional_funnel_targets_zero_error() {
        let funnel: Funnel<f64> = LogTransform::general(
            PolynomialFunnel::quadratic(-1.0, -0.02, 10.0)
                .unwrap()
                .into(),
            PolynomialFunnel::quadratic(2.0, 0.04, 10.0).unwrap().into(),
        )
        .unwrap()
        .into();
        let c = BarrierLyapunovController::new(&[1.0, 1.0], 1, 0.0, 1.0, funnel, 1.0).unwrap();
        let r = reference();
        for t in [0.0, 3.0, 9.9, 12.0] {
            let x = [r.yd + 0.01, 0.2];
            let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
            assert!(close_or_small(out.terms[0], out.error.e), "t = {t}");
        }
    }

    #[test]
    fn rejects_bad_parameters_by_key() {
        let f = paper_funnel();
        let key = |r: Result<BarrierLyapunovController<f64>, CoreError>| match r.unwrap_err() {
            CoreError::InvalidParameter { name, index, .. } => (name, index),
            other => panic!("{other:?}"),
        };
        let new =
            |k: &[f64], p, gain, phi, m| BarrierLyapunovController::new(k, p, gain, phi, f, m);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(key(new(&[1.0, bad], 1, 1.0, 1.0, 5.0)), ("k", Some(1)));
            assert_eq!(key(new(&[1.0, 1.0], 1, 1.0, bad, 5.0)), ("boundary", None));
            assert_eq!(key(new(&[1.0, 1.0], 1, 1.0, 1.0, bad)), ("m", None));
        }
        for bad in [-1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(key(new(&[1.0, 1.0], 1, bad, 1.0, 5.0)), ("gain", None));
        }
        assert!(new(&[1.0, 1.0], 1, 0.0, 1.0, 5.0).is_ok());
        for p in [0, MAX_ORDER as u32 + 1] {
            assert_eq!(key(new(&[1.0, 1.0], p, 1.0, 1.0, 5.0)), ("p", None));
        }
        assert_eq!(key(new(&[], 1, 1.0, 1.0, 5.0)), ("order", None));
        assert_eq!(
            key(new(&[1.0; MAX_ORDER + 1], 1, 1.0, 1.0, 5.0)),
            ("order", None)
        );
        assert!(new(&[1.0; MAX_ORDER], MAX_ORDER as u32, 1.0, 1.0, 5.0).is_ok());
        // A final band above 0 or below it: no target inside the funnel reaches e = 0.
        let band = |l_inf: f64, u_inf: f64| -> Funnel<f64> {
            LogTransform::general(
                PolynomialFunnel::quadratic(-1.0, l_inf, 5.0)
                    .unwrap()
                    .into(),
                PolynomialFunnel::quadratic(1.0, u_inf, 5.0).unwrap().into(),
            )
            .unwrap()
            .into()
        };
        let on = |f| {
            key(BarrierLyapunovController::new(
                &[1.0, 1.0],
                1,
                1.0,
                1.0,
                f,
                5.0,
            ))
        };
        assert_eq!(on(band(0.01, 0.05)), ("l_a", None));
        assert_eq!(on(band(-0.05, -0.01)), ("k_a", None));
    }

    #[test]
    fn leaving_the_funnel_is_the_tracking_stage_and_a_nan_is_named() {
        let c =
            BarrierLyapunovController::new(&[1.0, 1.0], 1, 1.0, 1.0, paper_funnel(), 5.0).unwrap();
        let r = reference();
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
        // On the edge itself the barrier is infinite: refused too.
        assert!(c
            .evaluate(0.0, &[r.yd + 3.6, 0.0], r, &[], &mut [])
            .is_err());
        assert!(c
            .initial_state(0.0, &[r.yd + 3.0, 0.0], r, &mut [])
            .is_err());
        assert!(c.initial_state(0.0, &[r.yd + 5.0, 0.0], r, &mut []).is_ok());
        let err = c
            .evaluate(0.0, &[f64::NAN, 0.0], r, &[], &mut [])
            .unwrap_err();
        assert_eq!(
            err,
            CoreError::NonFinite {
                t: 0.0,
                quantity: Quantity::PlantState,
                index: 0
            }
        );
        let mut bad = r;
        bad.higher[0] = f64::INFINITY;
        let err = c
            .evaluate(0.0, &[r.yd + 5.0, 0.0], bad, &[], &mut [])
            .unwrap_err();
        assert_eq!(
            err,
            CoreError::NonFinite {
                t: 0.0,
                quantity: Quantity::Reference,
                index: 2
            }
        );
    }

    /// $V = V_1 + \frac12\sum_{i\ge2} z_i^2$ of the law's own $z_i$ at `(t, x)`, with $V_1$ by
    /// its formula.
    fn lyapunov(c: &BarrierLyapunovController<f64>, p: i32, t: f64, x: &[f64]) -> f64 {
        let r = chain_reference(t);
        let out = c.evaluate(t, x, r, &[], &mut []).unwrap();
        let (lo, up) = c.funnel().bounds(t);
        let w = up.value - lo.value;
        let z1 = out.terms[0];
        let kappa = w * if z1 > 0.0 { 1.0 - c.split() } else { c.split() };
        let v1 = (kappa.powi(2 * p) / (kappa.powi(2 * p) - z1.powi(2 * p))).ln() / f64::from(2 * p);
        v1 + out.terms[1..x.len()]
            .iter()
            .map(|z| 0.5 * z * z)
            .sum::<f64>()
    }

    /// $\xi_d = \sin t$ and its derivatives.
    fn chain_reference(t: f64) -> Reference<f64> {
        let mut r = Reference::new(t.sin(), t.cos());
        for (k, h) in r.higher.iter_mut().enumerate() {
            *h = (t + (k + 2) as f64 * core::f64::consts::FRAC_PI_2).sin();
        }
        r
    }

    proptest! {
        /// Along the nominal chain ($\bar f = 0$, $\dot\xi_n = b_0\mu$), every coupling cancels:
        /// $\dot V = -k_1z_1g_1 - \sum_{i\ge2}k_iz_i^2 + z_n w$ with $w$ the switching term, by
        /// a central difference of $V$ along the flow. This holds only if each
        /// $\dot\alpha_{i-1}$ is the true derivative.
        #[test]
        fn the_lyapunov_rate_of_the_nominal_loop_is_the_rustdocs(
            n in 2usize..=4,
            p in 1i32..=2,
            t in 0.2f64..9.5,
            nu in 0.15f64..0.85,
            rest in proptest::collection::vec(-1.0f64..1.0, 3),
            k in proptest::collection::vec(0.3f64..3.0, 4),
        ) {
            let (gain, phi, m) = (2.0, 0.3, 2.0);
            let c = BarrierLyapunovController::new(&k[..n], p as u32, gain, phi, lopsided(), m)
                .unwrap();
            let r = chain_reference(t);
            let (lo, up) = c.funnel().bounds(t);
            let mut x = vec![r.yd + lo.value + nu * (up.value - lo.value)];
            x.extend_from_slice(&rest[..n - 1]);
            let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
            let z1 = out.terms[0];
            prop_assume!(z1.abs() > 1e-3);
            let mut flow: Vec<f64> = x[1..].to_vec();
            flow.push(m * out.mu);
            let h = 1e-6;
            let shifted = |s: f64| -> Vec<f64> {
                x.iter().zip(&flow).map(|(xi, fi)| xi + s * h * fi).collect()
            };
            let v_dot = (lyapunov(&c, p, t + h, &shifted(1.0))
                - lyapunov(&c, p, t - h, &shifted(-1.0)))
                / (2.0 * h);
            let kappa = (up.value - lo.value) * if z1 > 0.0 { 1.0 - c.split() } else { c.split() };
            let g1 = z1.powi(2 * p - 1) / (kappa.powi(2 * p) - z1.powi(2 * p));
            let zn = out.terms[n - 1];
            let expected = -k[0] * z1 * g1
                - (2..=n).map(|i| k[i - 1] * out.terms[i - 1].powi(2)).sum::<f64>()
                + zn * out.terms[2 * n - 1];
            let scale = 1.0 + (k[0] * z1 * g1).abs() + expected.abs();
            prop_assert!((v_dot - expected).abs() < 1e-5 * scale, "{} vs {}", v_dot, expected);
        }
    }
}
