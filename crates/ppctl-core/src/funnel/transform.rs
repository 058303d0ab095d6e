//! Error transformations: from a constrained tracking error to an unconstrained $s_1$ with
//! $\dot s_1 = b\,(\xi_2 - \dot\xi_d + c)$.
//!
//! | type | equation | funnel |
//! |---|---|---|
//! | [`LogTransform`] | (2.11), (2.12) | asymmetric $h_{low} < e < h_{up}$ |
//! | [`TanTransform`] | Qiu (4.3), `docs/method.md` §8 | symmetric $-q < e < q$ |
//!
//! Both return the same [`TransformedError`], so any controller can use either.

use super::{Performance, PerformanceFunction, PolynomialFunnel};
use crate::{CoreError, Real, Requirement};

/// The transformed error and the terms of its derivative, $\dot s_1 = b(\xi_2 - \dot\xi_d + c)$.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TransformedError<F> {
    /// Tracking error $e = \xi_1 - \xi_d$.
    pub e: F,
    /// Lower bound at $t$.
    pub lower: F,
    /// Upper bound at $t$.
    pub upper: F,
    /// Normalised position $\nu = (e - lower)/(upper - lower) \in (0, 1)$.
    pub nu: F,
    /// Transformed error $s_1$.
    pub s: F,
    /// Gain $b > 0$ of (2.12).
    pub b: F,
    /// Offset $c$ of (2.12).
    pub c: F,
}

/// A transformation of the funnel constraint, (2.11)–(2.12).
pub trait ErrorTransform<F: Real> {
    /// $s_1$, $b$, $c$ for the error `e` at time `t`; [`CoreError::FunnelViolated`] if `e`
    /// is not strictly inside the funnel.
    fn transform(&self, t: F, e: F) -> Result<TransformedError<F>, CoreError>;
    /// Lower and upper bound at `t`, with their rates.
    fn bounds(&self, t: F) -> (super::Bound<F>, super::Bound<F>);
    /// The `k`-th time derivatives of the lower and upper bound at `t` (`k = 0`: the bounds),
    /// for laws that differentiate the funnel more than once.
    fn bounds_derivative(&self, t: F, k: u32) -> (F, F);
    /// The final band $(\lim h_{low}, \lim h_{up})$.
    fn final_band(&self) -> (F, F);
    /// The preset time by which the funnel reaches its final band, if finite.
    fn settling_time(&self) -> Option<F>;

    /// Where `e` lies relative to the funnel at `t`, without transforming it: $e$, the bounds
    /// and $\nu$ (outside $(0, 1)$ when $e$ is outside), with $s_1 = b = c = 0$. For the laws
    /// that do not use the funnel but are judged by it.
    fn position(&self, t: F, e: F) -> TransformedError<F> {
        let (lo, up) = self.bounds(t);
        TransformedError {
            e,
            lower: lo.value,
            upper: up.value,
            nu: (e - lo.value) / (up.value - lo.value),
            ..TransformedError::default()
        }
    }
}

fn violated<F: Real>(t: F, e: F, lower: F, upper: F) -> CoreError {
    CoreError::FunnelViolated {
        t: t.as_f64(),
        stage: crate::Stage::Tracking,
        error: e.as_f64(),
        lower: lower.as_f64(),
        upper: upper.as_f64(),
    }
}

/// The log-type transformation (2.11)–(2.12) for an asymmetric funnel.
///
/// $$\nu = \frac{e - h_{low}}{h_{up} - h_{low}},\quad s_1 = \ln\frac{\nu}{1-\nu},\quad
/// b = \frac{1}{\nu(1-\nu)(h_{up}-h_{low})},\quad c = \frac{J}{h_{up} - h_{low}}$$
/// $$J = h_{low}\dot h_{up} - \dot h_{low} h_{up} - e(\dot h_{up} - \dot h_{low})$$
///
/// ($J$ re-derived in `docs/method.md` §10; equivalently $c = -\dot h_{low} - \nu(\dot h_{up} - \dot h_{low})$.)
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $h(t; l_0, l_a, t^s)$ | `lower` | (2.10) |
/// | $h(t; k_0, k_a, t^s)$ | `upper` | (2.10) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogTransform<F> {
    lower: Performance<F>,
    upper: Performance<F>,
}

impl<F: Real> LogTransform<F> {
    /// The paper's funnel (2.10): both bounds decrease (Definition 2.1), with
    /// $l_a < l_0 < k_0$ and $l_a < k_a < k_0$.
    pub fn new(lower: Performance<F>, upper: Performance<F>) -> Result<Self, CoreError> {
        let (l0, la) = (lower.initial(), lower.terminal());
        let (k0, ka) = (upper.initial(), upper.terminal());
        let rules = [
            (la < l0, "l_a", la, "l_0"),
            (l0 < k0, "l_0", l0, "k_0"),
            (la < ka, "l_a", la, "k_a"),
            (ka < k0, "k_a", ka, "k_0"),
        ];
        for (ok, name, value, other) in rules {
            if !ok {
                return Err(CoreError::InvalidParameter {
                    name,
                    index: None,
                    value: value.as_f64(),
                    requirement: Requirement::LessThan(other),
                });
            }
        }
        Self::general(lower, upper)
    }

    /// The paper's funnel (2.10) of Section 4 with preset time `ts`:
    /// $h(t; 3.6, -0.05, t_s) < e < h(t; 6.4, 0.05, t_s)$, quadratic (2.8).
    pub fn paper(ts: F) -> Result<Self, CoreError> {
        let l = F::lit;
        Self::new(
            PolynomialFunnel::quadratic(l(3.6), l(-0.05), ts)?.into(),
            PolynomialFunnel::quadratic(l(6.4), l(0.05), ts)?.into(),
        )
    }

    /// Any funnel with $h_{low} < h_{up}$ at the start and in the limit; each bound may rise
    /// or fall, e.g. a symmetric funnel $-h(t) < e < h(t)$ (beyond the paper's Definition 2.1).
    /// Bounds that cross in between are caught at run time as [`CoreError::FunnelViolated`].
    pub fn general(lower: Performance<F>, upper: Performance<F>) -> Result<Self, CoreError> {
        if !(lower.initial() < upper.initial()) {
            return Err(CoreError::InvalidParameter {
                name: "l_0",
                index: None,
                value: lower.initial().as_f64(),
                requirement: Requirement::LessThan("k_0"),
            });
        }
        if !(lower.terminal() < upper.terminal()) {
            return Err(CoreError::InvalidParameter {
                name: "l_a",
                index: None,
                value: lower.terminal().as_f64(),
                requirement: Requirement::LessThan("k_a"),
            });
        }
        Ok(Self { lower, upper })
    }
}

impl<F: Real> ErrorTransform<F> for LogTransform<F> {
    #[inline(always)]
    fn transform(&self, t: F, e: F) -> Result<TransformedError<F>, CoreError> {
        let lo = self.lower.bound(t);
        let up = self.upper.bound(t);
        let width = up.value - lo.value;
        let nu = (e - lo.value) / width;
        // `!(a < b)` also catches NaN.
        if !(nu > F::zero() && nu < F::one() && width > F::zero()) {
            return Err(violated(t, e, lo.value, up.value));
        }
        let one_minus = F::one() - nu;
        // ν/(1-ν) = (e - h_low)/(h_up - e): a division beside ν's, not after it.
        let s = ((e - lo.value) / (up.value - e)).ln();
        if !s.is_finite() {
            return Err(violated(t, e, lo.value, up.value));
        }
        Ok(TransformedError {
            e,
            lower: lo.value,
            upper: up.value,
            nu,
            s,
            b: F::one() / (nu * one_minus * width),
            c: -lo.rate - nu * (up.rate - lo.rate),
        })
    }

    fn bounds(&self, t: F) -> (super::Bound<F>, super::Bound<F>) {
        (self.lower.bound(t), self.upper.bound(t))
    }

    fn bounds_derivative(&self, t: F, k: u32) -> (F, F) {
        (self.lower.derivative(t, k), self.upper.derivative(t, k))
    }

    fn final_band(&self) -> (F, F) {
        (self.lower.terminal(), self.upper.terminal())
    }

    fn settling_time(&self) -> Option<F> {
        match (self.lower.settling_time(), self.upper.settling_time()) {
            (Some(a), Some(b)) => Some(a.max(b)),
            _ => None,
        }
    }
}

/// Qiu's tan-type transformation for the symmetric funnel $|e| < q(t)$ (`docs/method.md` §8).
///
/// $$s_1 = \tan\frac{\pi e}{2q},\qquad \dot s_1 = \frac{\pi(1+s_1^2)}{2q}\Big(\xi_2 - \dot\xi_d - \frac{2\dot q}{\pi}\arctan s_1\Big)$$
///
/// so $b = \pi(1+s_1^2)/(2q)$ and $c = -(2\dot q/\pi)\arctan s_1$.
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $q(t)$ | `bound` | (4.3) |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TanTransform<F> {
    bound: Performance<F>,
}

impl<F: Real> TanTransform<F> {
    /// The funnel $-q(t) < e < q(t)$; requires $q_\infty > 0$.
    pub fn new(bound: Performance<F>) -> Result<Self, CoreError> {
        if !(bound.terminal() > F::zero()) {
            return Err(CoreError::InvalidParameter {
                name: "q_inf",
                index: None,
                value: bound.terminal().as_f64(),
                requirement: Requirement::Positive,
            });
        }
        Ok(Self { bound })
    }
}

impl<F: Real> ErrorTransform<F> for TanTransform<F> {
    #[inline(always)]
    fn transform(&self, t: F, e: F) -> Result<TransformedError<F>, CoreError> {
        let q = self.bound.bound(t);
        let ratio = e / q.value;
        if !(ratio.abs() < F::one() && q.value > F::zero()) {
            return Err(violated(t, e, -q.value, q.value));
        }
        let half_pi = F::FRAC_PI_2();
        let s = (half_pi * ratio).tan();
        if !s.is_finite() {
            return Err(violated(t, e, -q.value, q.value));
        }
        let one_plus = F::one() + s * s;
        Ok(TransformedError {
            e,
            lower: -q.value,
            upper: q.value,
            nu: (ratio + F::one()) / F::lit(2.0),
            s,
            b: half_pi * one_plus / q.value,
            // (2 q̇ / π) arctan s = q̇ e / q exactly, without the round trip through tan.
            c: -q.rate * ratio,
        })
    }

    fn bounds(&self, t: F) -> (super::Bound<F>, super::Bound<F>) {
        let q = self.bound.bound(t);
        (
            super::Bound {
                value: -q.value,
                rate: -q.rate,
            },
            q,
        )
    }

    /// $(-q^{(k)}, q^{(k)})$.
    fn bounds_derivative(&self, t: F, k: u32) -> (F, F) {
        let q = self.bound.derivative(t, k);
        (-q, q)
    }

    fn final_band(&self) -> (F, F) {
        let q = self.bound.terminal();
        (-q, q)
    }

    fn settling_time(&self) -> Option<F> {
        self.bound.settling_time()
    }
}

/// Either transformation, chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Funnel<F> {
    /// Asymmetric funnel, log-type transformation (the proposed method).
    Log(LogTransform<F>),
    /// Symmetric funnel, tan-type transformation (Qiu's baseline).
    Tan(TanTransform<F>),
}

impl<F: Real> ErrorTransform<F> for Funnel<F> {
    #[inline(always)]
    fn transform(&self, t: F, e: F) -> Result<TransformedError<F>, CoreError> {
        match self {
            Funnel::Log(f) => f.transform(t, e),
            Funnel::Tan(f) => f.transform(t, e),
        }
    }
    fn bounds(&self, t: F) -> (super::Bound<F>, super::Bound<F>) {
        match self {
            Funnel::Log(f) => f.bounds(t),
            Funnel::Tan(f) => f.bounds(t),
        }
    }
    fn bounds_derivative(&self, t: F, k: u32) -> (F, F) {
        match self {
            Funnel::Log(f) => f.bounds_derivative(t, k),
            Funnel::Tan(f) => f.bounds_derivative(t, k),
        }
    }
    fn final_band(&self) -> (F, F) {
        match self {
            Funnel::Log(f) => f.final_band(),
            Funnel::Tan(f) => f.final_band(),
        }
    }
    fn settling_time(&self) -> Option<F> {
        match self {
            Funnel::Log(f) => f.settling_time(),
            Funnel::Tan(f) => f.settling_time(),
        }
    }
}

impl<F> From<LogTransform<F>> for Funnel<F> {
    fn from(f: LogTransform<F>) -> Self {
        Funnel::Log(f)
    }
}
impl<F> From<TanTransform<F>> for Funnel<F> {
    fn from(f: TanTransform<F>) -> Self {
        Funnel::Tan(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::{FractionalFunnel, PolynomialFunnel};
    use proptest::prelude::*;

    fn paper_log(ts: f64) -> LogTransform<f64> {
        LogTransform::new(
            PolynomialFunnel::quadratic(3.6, -0.05, ts).unwrap().into(),
            PolynomialFunnel::quadratic(6.4, 0.05, ts).unwrap().into(),
        )
        .unwrap()
    }

    fn paper_tan() -> TanTransform<f64> {
        TanTransform::new(
            FractionalFunnel::new(5.9, 0.05, 10.0 / 13.0, 10.0)
                .unwrap()
                .into(),
        )
        .unwrap()
    }

    #[test]
    fn initial_error_of_the_paper_sits_mid_funnel() {
        let tr = paper_log(15.0).transform(0.0, 5.0).unwrap();
        assert!((tr.nu - 0.5).abs() < 1e-15);
        assert!(tr.s.abs() < 1e-15);
    }

    #[test]
    fn c_equals_the_j_form_of_the_paper() {
        let f = paper_log(15.0);
        for (t, e) in [(0.0, 5.0), (3.0, 3.0), (10.0, 0.5), (14.0, 0.01)] {
            let tr = f.transform(t, e).unwrap();
            let (lo, up) = f.bounds(t);
            let j = lo.value * up.rate - lo.rate * up.value - e * (up.rate - lo.rate);
            let c = j / (up.value - lo.value);
            assert!((tr.c - c).abs() < 1e-12, "t = {t}");
        }
    }

    #[test]
    fn leaving_the_funnel_is_a_typed_error() {
        let f = paper_log(15.0);
        let err = f.transform(0.0, 6.4).unwrap_err();
        assert_eq!(
            err,
            CoreError::FunnelViolated {
                t: 0.0,
                stage: crate::Stage::Tracking,
                error: 6.4,
                lower: 3.6,
                upper: 6.4
            }
        );
        assert!(f.transform(20.0, -0.06).is_err());
        assert!(f.transform(20.0, f64::NAN).is_err());
        assert!(paper_tan().transform(0.0, 5.95).is_err());
        assert!(paper_tan().transform(30.0, -0.05).is_err());
    }

    #[test]
    fn log_transform_rejects_crossed_bounds() {
        let lower = PolynomialFunnel::quadratic(3.6, -0.05, 15.0).unwrap();
        let upper = PolynomialFunnel::quadratic(3.0, 0.05, 15.0).unwrap();
        assert!(LogTransform::new(lower.into(), upper.into()).is_err());
        let upper = PolynomialFunnel::quadratic(6.4, -0.06, 15.0).unwrap();
        assert!(LogTransform::new(lower.into(), upper.into()).is_err());
        // A symmetric, narrowing funnel breaks the paper's l_a < l_0 but is a valid funnel.
        let lower = PolynomialFunnel::quadratic(-2.0, -0.1, 5.0).unwrap();
        let upper = PolynomialFunnel::quadratic(2.0, 0.1, 5.0).unwrap();
        let err = LogTransform::new(lower.into(), upper.into()).unwrap_err();
        assert!(matches!(
            err,
            CoreError::InvalidParameter { name: "l_a", .. }
        ));
        assert!(LogTransform::general(lower.into(), upper.into()).is_ok());
    }

    /// $\dot s_1$ from (2.12) against a central difference along $e(t) = e_0 + v t$.
    fn check_sdot(
        f: &impl ErrorTransform<f64>,
        t: f64,
        e: f64,
        v: f64,
    ) -> Result<(), TestCaseError> {
        let tr = f.transform(t, e).unwrap();
        let h = 1e-6;
        let sp = f.transform(t + h, e + v * h).unwrap().s;
        let sm = f.transform(t - h, e - v * h).unwrap().s;
        let fd = (sp - sm) / (2.0 * h);
        // ξ2 - ξ̇d = ė = v
        let analytic = tr.b * (v + tr.c);
        prop_assert!(
            (fd - analytic).abs() < 1e-5 * (1.0 + analytic.abs()),
            "t = {t}, e = {e}: fd {fd} vs (2.12) {analytic}"
        );
        Ok(())
    }

    /// `bounds_derivative(t, k)` against `bounds` for `k = 0, 1` and against a central
    /// difference of order `k - 1` up to `k_max`.
    fn check_bounds_derivative(
        f: &impl ErrorTransform<f64>,
        t: f64,
        k_max: u32,
    ) -> Result<(), TestCaseError> {
        let (lo, up) = f.bounds(t);
        prop_assert_eq!(f.bounds_derivative(t, 0), (lo.value, up.value));
        let (dl, du) = f.bounds_derivative(t, 1);
        prop_assert!((dl - lo.rate).abs() < 1e-12 * (1.0 + lo.rate.abs()));
        prop_assert!((du - up.rate).abs() < 1e-12 * (1.0 + up.rate.abs()));
        let h = 1e-5;
        for k in 1..=k_max {
            let (lp, upp) = f.bounds_derivative(t + h, k - 1);
            let (lm, upm) = f.bounds_derivative(t - h, k - 1);
            let (l, u) = f.bounds_derivative(t, k);
            for (exact, fd) in [(l, (lp - lm) / (2.0 * h)), (u, (upp - upm) / (2.0 * h))] {
                prop_assert!(
                    (exact - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                    "k = {}, t = {}: {} vs central difference {}",
                    k,
                    t,
                    exact,
                    fd
                );
            }
        }
        Ok(())
    }

    #[test]
    fn tan_bounds_derivative_is_antisymmetric() {
        let f = paper_tan();
        for k in 0..4 {
            let (l, u) = f.bounds_derivative(3.0, k);
            assert_eq!(l, -u);
            assert!(u != 0.0, "k = {k}");
        }
    }

    proptest! {
        #[test]
        fn bounds_derivatives_match_finite_differences(t in 0.0f64..30.0) {
            prop_assume!((t - 15.0).abs() > 1e-3 && (t - 10.0).abs() > 1e-3);
            check_bounds_derivative(&paper_log(15.0), t, 3)?;
            check_bounds_derivative(&Funnel::from(paper_log(15.0)), t, 3)?;
            // q̈ grows without bound towards t_s: stay clear of it.
            prop_assume!(!(9.0..=10.0).contains(&t));
            check_bounds_derivative(&paper_tan(), t, 3)?;
            check_bounds_derivative(&Funnel::from(paper_tan()), t, 3)?;
        }

        #[test]
        fn log_sdot_matches_finite_difference(t in 0.01f64..14.9, nu in 0.05f64..0.95, v in -3.0f64..3.0) {
            let f = paper_log(15.0);
            let (lo, up) = f.bounds(t);
            let e = lo.value + nu * (up.value - lo.value);
            check_sdot(&f, t, e, v)?;
        }

        #[test]
        fn tan_sdot_matches_finite_difference(t in 0.01f64..9.9, r in -0.9f64..0.9, v in -3.0f64..3.0) {
            let f = paper_tan();
            let (_, up) = f.bounds(t);
            check_sdot(&f, t, r * up.value, v)?;
        }

        #[test]
        fn log_transform_inverts(t in 0.0f64..30.0, nu in 0.001f64..0.999) {
            // Remark 2.2: ν = e^s / (1 + e^s).
            let f = paper_log(3.0);
            let (lo, up) = f.bounds(t);
            let e = lo.value + nu * (up.value - lo.value);
            let tr = f.transform(t, e).unwrap();
            let back = tr.s.exp() / (1.0 + tr.s.exp());
            prop_assert!((back - nu).abs() < 1e-9);
            prop_assert!(tr.b > 0.0);
        }

        #[test]
        fn tan_transform_inverts(t in 0.0f64..30.0, r in -0.999f64..0.999) {
            let f = paper_tan();
            let (_, up) = f.bounds(t);
            let e = r * up.value;
            let tr = f.transform(t, e).unwrap();
            let back = 2.0 * up.value * tr.s.atan() / core::f64::consts::PI;
            prop_assert!((back - e).abs() < 1e-9 * (1.0 + e.abs()));
        }
    }
}
