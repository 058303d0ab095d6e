//! Bechlioulis & Rovithakis's low-complexity prescribed-performance controller: a chain of
//! static laws, one per state, each keeping its own normalised error inside $(-1, 1)$.
//!
//! Following C. P. Bechlioulis and G. A. Rovithakis, "A low-complexity global
//! approximation-free control scheme with prescribed performance for unknown pure feedback
//! systems", *Automatica* 50(4), 2014, on the chain $\dot\xi_i = \xi_{i+1}$,
//! $\dot\xi_n = f + u_\mu + d$:
//! $$s_1 = T_{\mathcal F}(t, e),\qquad \alpha_1 = -k_1 s_1$$
//! $$\hat e_i = \frac{\xi_i - \alpha_{i-1}}{\rho_i(t)},\quad
//! \alpha_i = -k_i\,T(\hat e_i),\quad T(s) = \ln\frac{1+s}{1-s},\qquad i = 2..n$$
//! $$\rho_i(t) = (\rho_{i,0} - \rho_{i,\infty})e^{-l_i t} + \rho_{i,\infty},\qquad \mu = \alpha_n$$
//!
//! **Stage 1 (choice).** The first stage uses the scenario's funnel $\mathcal F$, so the
//! law's guarantee is the funnel the run is judged by: $s_1$ is the funnel's transformed error
//! ([`ErrorTransform::transform`]). For the log transform of the asymmetric funnel
//! $h_{low} < e < h_{up}$, with $\nu = (e - h_{low})/(h_{up} - h_{low})$ and
//! $\hat e_1 = 2\nu - 1 \in (-1, 1)$,
//! $$T(\hat e_1) = \ln\frac{1 + 2\nu - 1}{1 - 2\nu + 1} = \ln\frac{\nu}{1-\nu} = s_1,$$
//! exactly BR's stage 1 with their bounds $\pm\rho_1$ (or the asymmetric
//! $-\underline M\rho_1 < e < \overline M\rho_1$) replaced by $h_{low}, h_{up}$. For the tan transform
//! of $|e| < q(t)$, $s_1 = \tan(\pi\hat e_1/2)$ with $\hat e_1 = e/q$: the tan analogue of $T$
//! (odd, increasing, $(-1, 1) \to \mathbb R$), not $T$ itself.
//!
//! **Input gain (choice).** $\mu = \alpha_n$, as BR's $u = \alpha_n$: no division by $m$. BR
//! need only the sign of the input gain; the gain $k_n$ absorbs its size.
//!
//! **What the law reads (fairness).** $\xi_1, \dots, \xi_n$, $\xi_d$ (not $\dot\xi_d$: the
//! reference's derivatives enter only through $\dot e$, which the law never forms), $t$, the
//! funnel, and its own performance functions $\rho_2, \dots, \rho_n$. Not $f$, $d$, $m$ or the
//! dead-zone. No internal state, no observer, no approximator.
//!
//! **Initial widths.** The theorem needs $|\hat e_i(0)| < 1$ for every $i \ge 2$ (and $e(0)$
//! inside the funnel). [`LowComplexityController::with_initial_widths`] sets each
//! $\rho_{i,0}$ so that $|\hat e_i(0)| \le 1/2$: $\rho_{i,0} = \max(2|\xi_i(0) - \alpha_{i-1}(0)|,
//! \rho_{i,\infty})$ at $t_0 = 0$, stage by stage, since $\alpha_{i-1}(0)$ depends on
//! $\rho_{i-1,0}$ (meant as the default when a scenario gives no `rho0`). Leaving $|\hat e_i| < 1$ is [`CoreError::FunnelViolated`] with the stage's
//! $\xi_i - \alpha_{i-1}$ and $\pm\rho_i$, as leaving the funnel is for $e$.
//!
//! **Bounds on $\rho$ (choice).** $\rho_{i,0}, \rho_{i,\infty}, l_i > 0$; $\rho_{i,0} <
//! \rho_{i,\infty}$ (a widening bound) is allowed, as the proof needs only $\rho_i$ positive,
//! bounded and with a bounded rate.

use super::{
    check_initial_inputs, check_lengths, finite_output, ControlOutput, Controller, Reference, Spec,
    MAX_ORDER,
};
use crate::error::positive;
use crate::funnel::{ErrorTransform, ExponentialFunnel, Funnel, PerformanceFunction};
use crate::{CoreError, Real, Requirement};

/// The low-complexity PPC controller. No internal state.
///
/// | symbol | field | BR 2014 / scenario key |
/// |---|---|---|
/// | $n$, $h_{low}, h_{up}$ (or $q$) and its transform, $m$ | `spec` ([`Spec`]) | $\rho_1$, $T(\hat e_1)$ / the scenario's funnel; $m$ not read by the law / `slope` |
/// | $k_1, \dots, k_n$ | `k` | $k_i$ / `k` |
/// | $\rho_2, \dots, \rho_n$ ($\rho_{i,0}, \rho_{i,\infty}, l_i$) | `widths` | $\rho_i(t)$ / `rho0`, `rho_inf`, `rho_rate` |
/// | $l_2, \dots, l_n$ | `rates` | $l_i$ / `rho_rate` (kept to rebuild a $\rho_i$) |
///
/// `mu` $= \alpha_n$, `fhat` `None`. Its terms ([`ControlOutput::terms`], $2n - 1$ of
/// them), recorded under these names, with $s_i = T(\hat e_i)$ for $i \ge 2$:
///
/// | entries | symbol | names |
/// |---|---|---|
/// | $0 .. n-1$ | $s_1$ (the funnel's transformed error), $s_2, \dots, s_n$ | `s1` … `sn` |
/// | $n .. 2n-2$ | $\alpha_1, \dots, \alpha_{n-1}$ | `alpha1` … `alpha{n-1}` |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowComplexityController<F> {
    spec: Spec<F>,
    k: [F; MAX_ORDER],
    /// `widths[i - 2]` is $\rho_i$.
    widths: [ExponentialFunnel<F>; MAX_ORDER],
    rates: [F; MAX_ORDER],
}

/// BR's $T(s) = \ln\frac{1+s}{1-s}$ for $|s| < 1$.
#[inline(always)]
fn log_transform<F: Real>(s: F) -> F {
    ((F::one() + s) / (F::one() - s)).ln()
}

impl<F: Real> LowComplexityController<F> {
    /// The controller of order $n$ = `k.len()` (1..=[`MAX_ORDER`]); `rho0`, `rho_inf` and
    /// `rho_rate` have one entry per stage $i = 2..n$ (entry $i - 2$). Every entry must be
    /// finite and $> 0$, as must `slope`; a bad one is named by its key and index.
    pub fn new(
        k: &[F],
        rho0: &[F],
        rho_inf: &[F],
        rho_rate: &[F],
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
        for (what, v) in [
            ("rho0 (one per stage 2..n, n - 1)", rho0),
            ("rho_inf (one per stage 2..n, n - 1)", rho_inf),
            ("rho_rate (one per stage 2..n, n - 1)", rho_rate),
        ] {
            if v.len() != order - 1 {
                return Err(CoreError::DimensionMismatch {
                    what,
                    expected: order - 1,
                    found: v.len(),
                });
            }
        }
        let mut gains = [F::one(); MAX_ORDER];
        for (i, &ki) in k.iter().enumerate() {
            gains[i] = positive("k", Some(i), ki)?;
        }
        let mut widths = [ExponentialFunnel::new(F::one(), F::one(), F::one())?; MAX_ORDER];
        let mut rates = [F::one(); MAX_ORDER];
        for j in 0..order - 1 {
            let r0 = positive("rho0", Some(j), rho0[j])?;
            let ri = positive("rho_inf", Some(j), rho_inf[j])?;
            rates[j] = positive("rho_rate", Some(j), rho_rate[j])?;
            widths[j] = ExponentialFunnel::new(r0, ri, rates[j])?;
        }
        Ok(Self {
            spec: Spec::new(order, funnel, slope)?,
            k: gains,
            widths,
            rates,
        })
    }

    /// A copy whose initial widths put every $|\hat e_i(t_0)| \le 1/2$, for the plant state
    /// `x0` and reference `r0` at `t0`; the rest ($k$, $\rho_{i,\infty}$, $l_i$, the funnel)
    /// is kept.
    ///
    /// Stage by stage, in order, since $\alpha_{i-1}(t_0)$ depends on $\rho_{i-1,0}$:
    /// $\rho_i(t_0) = \max(2|\xi_i(t_0) - \alpha_{i-1}(t_0)|, \rho_{i,\infty})$, that is
    /// $\rho_{i,0} = \rho_{i,\infty} + (\rho_i(t_0) - \rho_{i,\infty})e^{l_i t_0}$; at $t_0 = 0$
    /// this is $\rho_{i,0} = \max(2|\xi_i(0) - \alpha_{i-1}(0)|, \rho_{i,\infty})$. If rounding
    /// leaves the computed $\rho_i(t_0)$ a hair short, $\rho_{i,0}$ is raised until the law's own
    /// $|\hat e_i(t_0)|$ is at most $1/2$.
    ///
    /// Errors: the inputs' lengths or finiteness as [`Controller::initial_state`];
    /// [`CoreError::FunnelViolated`] if $e(t_0)$ is outside the funnel; `rho0` named if a
    /// width needed is not finite.
    pub fn with_initial_widths(self, t0: F, x0: &[F], r0: Reference<F>) -> Result<Self, CoreError> {
        check_initial_inputs(&self, t0, x0, r0, &[])?;
        let mut c = self;
        let half = F::lit(0.5);
        let mut alpha = -c.k[0] * c.spec.funnel.transform(t0, x0[0] - r0.yd)?.s;
        for i in 1..c.spec.order {
            let j = i - 1;
            let z = x0[i] - alpha;
            let rho_inf = c.widths[j].terminal();
            let target = (F::lit(2.0) * z.abs()).max(rho_inf);
            let mut rho0 = rho_inf + (target - rho_inf) * (c.rates[j] * t0).exp();
            let mut nudge = F::epsilon();
            loop {
                let width =
                    ExponentialFunnel::new(positive("rho0", Some(j), rho0)?, rho_inf, c.rates[j])?;
                c.widths[j] = width;
                if (z / width.bound(t0).value).abs() <= half {
                    break;
                }
                // Doubling steps: ends within a few turns, or at an infinite ρ_{i,0} (an error).
                rho0 = rho0 * (F::one() + nudge);
                nudge = nudge + nudge;
            }
            alpha = -c.k[i] * log_transform(c.normalised(t0, i, z)?);
        }
        Ok(c)
    }

    /// The performance functions $\rho_2, \dots, \rho_n$ (entry $i - 2$ is $\rho_i$): after
    /// [`with_initial_widths`](Self::with_initial_widths), their `initial()` are the
    /// $\rho_{i,0}$ chosen.
    pub fn widths(&self) -> &[ExponentialFunnel<F>] {
        &self.widths[..self.spec.order - 1]
    }

    /// The gains $k_1, \dots, k_n$.
    pub fn gains(&self) -> &[F] {
        &self.k[..self.spec.order]
    }

    /// $\hat e_i = z/\rho_i(t)$ for stage $i + 1$ (array index `i` $\ge 1$), with
    /// $z = \xi_i - \alpha_{i-1}$; [`CoreError::FunnelViolated`] unless $|\hat e_i| < 1$.
    #[inline(always)]
    fn normalised(&self, t: F, i: usize, z: F) -> Result<F, CoreError> {
        let rho = self.widths[i - 1].bound(t).value;
        let e_hat = z / rho;
        // `!(a < b)` also catches NaN.
        if !(e_hat.abs() < F::one()) {
            return Err(CoreError::FunnelViolated {
                t: t.as_f64(),
                stage: crate::Stage::Virtual(i + 1),
                error: z.as_f64(),
                lower: -rho.as_f64(),
                upper: rho.as_f64(),
            });
        }
        Ok(e_hat)
    }

    /// The chain of stages into `out`, for the order $n$ = `x.len()`; $\mu$ may be
    /// non-finite (see [`finite_output`]). Array index $i - 1$ holds BR's subscript $i$ (of
    /// $s_i$ in `terms`, of $\alpha_i$ in `terms[n..]`).
    #[inline(always)]
    fn law(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError> {
        let n = x.len();
        let e = self.spec.funnel.transform(t, x[0] - r.yd)?;
        out.error = e;
        out.terms[0] = e.s;
        let mut alpha = -self.k[0] * e.s;
        for i in 1..n {
            out.terms[n + i - 1] = alpha;
            let s = log_transform(self.normalised(t, i, x[i] - alpha)?);
            out.terms[i] = s;
            alpha = -self.k[i] * s;
        }
        out.mu = alpha;
        Ok(())
    }
}

/// [`Controller::slope`] is $m$, which the law does not read ($\mu = \alpha_n$).
impl<F: Real> Controller<F> for LowComplexityController<F> {
    fn spec(&self) -> &Spec<F> {
        &self.spec
    }

    fn state_len(&self) -> usize {
        0
    }

    /// $\xi_d$ only.
    fn reference_order(&self) -> usize {
        0
    }

    /// No internal state: never asked for a valid index.
    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        ("z", Some(index + 1))
    }

    /// $2n - 1$: $s_1, \dots, s_n$, $\alpha_1, \dots, \alpha_{n-1}$.
    fn term_count(&self) -> usize {
        2 * self.spec.order - 1
    }

    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        let n = self.spec.order;
        if index < n {
            ("s", Some(index + 1))
        } else {
            ("alpha", Some(index - n + 1))
        }
    }

    /// Nothing to write; checks that $e(t_0)$ is inside the funnel and every
    /// $|\hat e_i(t_0)| < 1$, so that a run that cannot start says so here.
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

    /// The chain after the checks; a non-finite $\mu$ is an error. The law does not read
    /// $\dot\xi_d$ or beyond, so a non-finite one would not reach $\mu$: the reference (and
    /// plant state) are checked first, so that it is still an error, as the trait says.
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
        check_initial_inputs(self, t, x, r, state)?;
        let law = self.law(t, x, r, out);
        finite_output(law, out.mu, t, x, r, state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::{FractionalFunnel, TanTransform};
    use crate::test_support::{close_or_small as close, paper_funnel};
    use crate::Quantity;

    /// The paper's bounds at `t < 15`, by hand.
    fn paper_bounds(t: f64) -> (f64, f64) {
        let r = 1.0 - t / 15.0;
        (-0.05 + 3.65 * r * r, 0.05 + 6.35 * r * r)
    }

    /// BR's stage 1 on the asymmetric funnel: $T(\hat e_1)$, $\hat e_1 = 2\nu - 1$.
    fn stage_one(t: f64, e: f64) -> f64 {
        let (lo, up) = paper_bounds(t);
        let e1 = 2.0 * (e - lo) / (up - lo) - 1.0;
        ((1.0 + e1) / (1.0 - e1)).ln()
    }

    fn t_of(s: f64) -> f64 {
        ((1.0 + s) / (1.0 - s)).ln()
    }

    fn rho(t: f64, r0: f64, ri: f64, l: f64) -> f64 {
        (r0 - ri) * (-l * t).exp() + ri
    }

    #[test]
    fn second_order_law_matches_a_hand_evaluation() {
        let c =
            LowComplexityController::new(&[1.5, 2.5], &[3.0], &[0.2], &[0.7], paper_funnel(), 5.0)
                .unwrap();
        assert_eq!((c.order(), c.state_len(), c.reference_order()), (2, 0, 0));
        let t: f64 = 1.3;
        let x = [4.3, 2.0];
        let r = Reference::new(t.sin(), t.cos());
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();

        let s1 = stage_one(t, x[0] - r.yd);
        let alpha1 = -1.5 * s1;
        let e2 = (x[1] - alpha1) / rho(t, 3.0, 0.2, 0.7);
        let mu = -2.5 * t_of(e2);
        // Every term away from zero, ê_2 well inside.
        assert!(
            s1.abs() > 0.5 && e2.abs() > 0.2 && e2.abs() < 0.9,
            "{s1} {e2}"
        );
        // [s1, s2, α1].
        assert!(close(out.terms[0], s1), "{} vs {s1}", out.terms[0]);
        assert!(close(out.error.s, s1));
        assert!(close(out.terms[2], alpha1));
        assert!(close(out.terms[1], t_of(e2)));
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
        assert_eq!(out.fhat, None);
        assert_eq!(c.control(t, &x, r, &[], &mut []).unwrap(), out.mu);
    }

    #[test]
    fn third_order_law_matches_a_hand_evaluation() {
        let c = LowComplexityController::new(
            &[1.5, 2.0, 3.0],
            &[3.0, 4.0],
            &[0.2, 0.3],
            &[0.7, 0.5],
            paper_funnel(),
            5.0,
        )
        .unwrap();
        let t: f64 = 1.3;
        let x = [4.3, 2.0, 1.0];
        let r = Reference::new(t.sin(), t.cos());
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();

        let s1 = stage_one(t, x[0] - r.yd);
        let alpha1 = -1.5 * s1;
        let e2 = (x[1] - alpha1) / rho(t, 3.0, 0.2, 0.7);
        let alpha2 = -2.0 * t_of(e2);
        let e3 = (x[2] - alpha2) / rho(t, 4.0, 0.3, 0.5);
        let mu = -3.0 * t_of(e3);
        assert!(
            e2.abs() > 0.2 && e3.abs() > 0.2 && e3.abs() < 0.9,
            "{e2} {e3}"
        );
        // [s1, s2, s3, α1, α2].
        assert!(close(out.terms[0], s1));
        assert!(close(out.terms[3], alpha1));
        assert!(close(out.terms[1], t_of(e2)));
        assert!(close(out.terms[4], alpha2));
        assert!(close(out.terms[2], t_of(e3)));
        let labels: Vec<_> = (0..c.term_count()).map(|i| c.term_label(i)).collect();
        assert_eq!(
            labels,
            [
                ("s", Some(1)),
                ("s", Some(2)),
                ("s", Some(3)),
                ("alpha", Some(1)),
                ("alpha", Some(2))
            ]
        );
        assert!(close(out.mu, mu), "{} vs {mu}", out.mu);
    }

    /// With the tan funnel $|e| < q$ stage 1 is $\tan(\pi e/(2q))$; $n = 1$ is
    /// $\mu = -k_1 s_1$.
    #[test]
    fn first_order_on_the_tan_funnel() {
        let q = FractionalFunnel::new(2.0, 0.1, 0.5, 4.0).unwrap();
        let funnel = TanTransform::new(q.into()).unwrap().into();
        let c = LowComplexityController::new(&[3.0], &[], &[], &[], funnel, 2.0).unwrap();
        let (t, x) = (1.1, [0.9]);
        let r = Reference::new(0.2, -0.4);
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
        let varpi = 2.0f64.sqrt() / (0.5 * 4.0);
        let qt = (2.0f64.sqrt() - 0.5 * varpi * t).powi(2) + 0.1;
        let s1 = (core::f64::consts::FRAC_PI_2 * 0.7 / qt).tan();
        assert!(close(out.terms[0], s1));
        assert!(close(out.mu, -3.0 * s1));
        assert_eq!((c.term_count(), c.term_label(0)), (1, ("s", Some(1))));
    }

    #[test]
    fn rejects_bad_parameters() {
        let f = paper_funnel();
        let named = |r: Result<LowComplexityController<f64>, CoreError>, key, at| match r {
            Err(CoreError::InvalidParameter { name, index, .. }) => {
                assert_eq!((name, index), (key, at))
            }
            other => panic!("{key}: {other:?}"),
        };
        let new = |k: &[f64], r0: &[f64], ri: &[f64], l: &[f64], m| {
            LowComplexityController::new(k, r0, ri, l, f, m)
        };
        named(new(&[1.0, 0.0], &[1.0], &[0.1], &[1.0], 5.0), "k", Some(1));
        named(new(&[-1.0, 1.0], &[1.0], &[0.1], &[1.0], 5.0), "k", Some(0));
        named(
            new(&[1.0, f64::NAN], &[1.0], &[0.1], &[1.0], 5.0),
            "k",
            Some(1),
        );
        let k3 = [1.0, 1.0, 1.0];
        named(
            new(&k3, &[1.0, 0.0], &[0.1, 0.1], &[1.0; 2], 5.0),
            "rho0",
            Some(1),
        );
        named(
            new(&k3, &[1.0; 2], &[-0.1, 0.1], &[1.0; 2], 5.0),
            "rho_inf",
            Some(0),
        );
        named(
            new(&k3, &[1.0; 2], &[0.1, 0.1], &[1.0, f64::NAN], 5.0),
            "rho_rate",
            Some(1),
        );
        named(
            new(&k3, &[1.0; 2], &[0.1; 2], &[1.0, f64::INFINITY], 5.0),
            "rho_rate",
            Some(1),
        );
        named(new(&[1.0, 1.0], &[1.0], &[0.1], &[1.0], 0.0), "m", None);
        named(new(&[], &[], &[], &[], 5.0), "order", None);
        named(
            new(&[1.0; 9], &[1.0; 8], &[0.1; 8], &[1.0; 8], 5.0),
            "order",
            None,
        );
        for (r0, ri, l) in [
            (&[1.0][..], &[0.1, 0.1][..], &[1.0, 1.0][..]),
            (&[1.0, 1.0], &[0.1], &[1.0, 1.0]),
            (&[1.0, 1.0], &[0.1, 0.1], &[1.0, 1.0, 1.0]),
        ] {
            assert!(matches!(
                new(&k3, r0, ri, l, 5.0),
                Err(CoreError::DimensionMismatch { expected: 2, .. })
            ));
        }
        assert!(new(&[1.0], &[], &[], &[], 5.0).is_ok());
    }

    #[test]
    fn leaving_a_stage_bound_is_a_typed_error() {
        let c = LowComplexityController::new(
            &[1.5, 2.0, 3.0],
            &[3.0, 4.0],
            &[0.2, 0.3],
            &[0.7, 0.5],
            paper_funnel(),
            5.0,
        )
        .unwrap();
        let t: f64 = 1.3;
        let r = Reference::new(t.sin(), t.cos());
        let x = [4.3, 2.0, 1.0];
        let out = c.evaluate(t, &x, r, &[], &mut []).unwrap();
        let (alpha1, alpha2) = (out.terms[3], out.terms[4]);
        let (rho2, rho3) = (rho(t, 3.0, 0.2, 0.7), rho(t, 4.0, 0.3, 0.5));
        let violated = |err: CoreError, z: f64, rho: f64, i: usize| match err {
            CoreError::FunnelViolated {
                t: at,
                stage,
                error,
                lower,
                upper,
            } => {
                assert_eq!(at, t);
                assert_eq!(stage, crate::Stage::Virtual(i));
                assert!(close(error, z) && close(lower, -rho) && close(upper, rho));
                // The message names the stage's quantity and its bound, not e.
                let text = err.to_string();
                assert!(
                    text.contains(&format!("ξ{i} − α{} = ", i - 1))
                        && text.contains(&format!("±ρ{i}")),
                    "{text}"
                );
            }
            other => panic!("{other:?}"),
        };
        // ê_2 just past +1, and at -1 itself (which the law cannot transform).
        for z in [1.0001 * rho2, -rho2] {
            let err = c
                .evaluate(t, &[x[0], alpha1 + z, x[2]], r, &[], &mut [])
                .unwrap_err();
            violated(err, z, rho2, 2);
        }
        // ê_3 past -1 with stage 2 untouched.
        let z = -1.2 * rho3;
        let err = c
            .evaluate(t, &[x[0], x[1], alpha2 + z], r, &[], &mut [])
            .unwrap_err();
        violated(err, z, rho3, 3);
        // Stage 1 outside the scenario's funnel.
        let (_, up) = paper_bounds(t);
        let err = c
            .evaluate(t, &[r.yd + up + 0.01, x[1], x[2]], r, &[], &mut [])
            .unwrap_err();
        assert!(matches!(err, CoreError::FunnelViolated { .. }));
        assert!(c
            .initial_state(t, &[x[0], alpha1 + 2.0 * rho2, x[2]], r, &mut [])
            .is_err());
        // A NaN is named as the input it is, not as a stage violation.
        let err = c
            .evaluate(t, &[x[0], f64::NAN, x[2]], r, &[], &mut [])
            .unwrap_err();
        assert_eq!(
            err,
            CoreError::NonFinite {
                t,
                quantity: Quantity::PlantState,
                index: 1
            }
        );
        // ξ̇_d is not read, yet a non-finite one is still an error.
        let bad = Reference::new(r.yd, f64::NAN);
        let err = c.evaluate(t, &x, bad, &[], &mut []).unwrap_err();
        assert_eq!(
            err,
            CoreError::NonFinite {
                t,
                quantity: Quantity::Reference,
                index: 1
            }
        );
    }

    /// $\rho_{i,0} = \max(2|\xi_i(0) - \alpha_{i-1}(0)|, \rho_{i,\infty})$, in stage order, and the
    /// law's own $|\hat e_i(0)| \le 1/2$.
    #[test]
    fn initial_widths_halve_every_normalised_error() {
        let k = [1.5, 2.0, 3.0, 0.8];
        let rho_inf = [0.2, 0.3, 50.0];
        let rates = [0.7, 0.5, 1.0];
        let c = LowComplexityController::new(&k, &[1.0; 3], &rho_inf, &rates, paper_funnel(), 5.0)
            .unwrap();
        let x0 = [5.0, 0.2, -7.3, 0.4];
        let r0 = Reference::new(0.0, 1.0);
        // With ρ_{2,0} = 1, ê_2(0) = 0.2 - α_1(0), α_1(0) = 0: fine; stage 3 is far outside.
        assert!(c.evaluate(0.0, &x0, r0, &[], &mut []).is_err());
        let w = c.with_initial_widths(0.0, &x0, r0).unwrap();
        let out = w.evaluate(0.0, &x0, r0, &[], &mut []).unwrap();

        // By hand, in order: each α uses the ρ_{i,0} just chosen.
        let alpha1 = -1.5 * stage_one(0.0, 5.0);
        let rho2 = f64::max(2.0 * (0.2 - alpha1).abs(), 0.2);
        let alpha2 = -2.0 * t_of((0.2 - alpha1) / rho2);
        let rho3 = f64::max(2.0 * (-7.3 - alpha2).abs(), 0.3);
        let alpha3 = -3.0 * t_of((-7.3 - alpha2) / rho3);
        let rho4 = f64::max(2.0 * (0.4 - alpha3).abs(), 50.0);
        let expected = [rho2, rho3, rho4];
        // Stage 4's floor ρ_∞ = 50 is above 2|z|: ê_4 well below 1/2.
        assert_eq!(rho4, 50.0);
        for (j, width) in w.widths().iter().enumerate() {
            assert!(close(width.initial(), expected[j]), "rho0[{j}]");
            assert_eq!(width.terminal(), rho_inf[j]);
        }
        // ρ_{3,0} is not what the old ρ_{2,0} = 1 would have given: the order matters.
        let alpha2_old = -2.0 * t_of(0.2 - alpha1);
        assert!((2.0 * (-7.3 - alpha2_old).abs() - rho3).abs() > 0.1);
        // The law's own ê_i(0) = (ξ_i - α_{i-1})/ρ_i(0), as it computes them.
        let mut alpha_prev = out.error.s * -1.5;
        for i in 1..4 {
            assert_eq!(alpha_prev, out.terms[4 + i - 1], "α_{i}");
            let e_hat = (x0[i] - alpha_prev) / w.widths()[i - 1].bound(0.0).value;
            assert!(e_hat.abs() <= 0.5, "ê_{}(0) = {e_hat}", i + 1);
            if i < 3 {
                assert!(e_hat.abs() > 0.5 - 1e-12, "ê_{}(0) = {e_hat}", i + 1);
            }
            alpha_prev = -k[i] * t_of(e_hat);
        }
        assert!(close(out.mu, alpha_prev));
    }

    /// At $t_0 > 0$ the width at $t_0$ is what is set, so $|\hat e_i(t_0)| \le 1/2$ still.
    #[test]
    fn initial_widths_at_a_later_start() {
        let c = LowComplexityController::new(
            &[1.0, 1.0, 1.0],
            &[1.0; 2],
            &[0.1; 2],
            &[0.9, 2.0],
            paper_funnel(),
            5.0,
        )
        .unwrap();
        let t0: f64 = 2.5;
        let r0 = Reference::new(t0.sin(), t0.cos());
        let (lo, up) = paper_bounds(t0);
        let x0 = [r0.yd + 0.6 * lo + 0.4 * up, 3.0, -4.0];
        let w = c.with_initial_widths(t0, &x0, r0).unwrap();
        let out = w.evaluate(t0, &x0, r0, &[], &mut []).unwrap();
        for i in 1..3 {
            let rho = w.widths()[i - 1].bound(t0).value;
            let e_hat = (x0[i] - out.terms[3 + i - 1]) / rho;
            assert!(e_hat.abs() <= 0.5 && e_hat.abs() > 0.5 - 1e-12, "{e_hat}");
            assert!(w.widths()[i - 1].initial() > rho);
        }
        // Outside the funnel at t0: no widths can help.
        let x_out = [r0.yd + up + 0.1, 3.0, -4.0];
        assert!(matches!(
            c.with_initial_widths(t0, &x_out, r0),
            Err(CoreError::FunnelViolated { .. })
        ));
        assert!(c.with_initial_widths(t0, &x0[..2], r0).is_err());
    }
}
