//! Controllers: the proposed backstepping design (3.1)–(3.7), Qiu et al.'s baseline (4.3),
//! and the baselines a control engineer would pick instead.
//!
//! | type | kind | law |
//! |---|---|---|
//! | [`ProposedController`] | `proposed` | (3.1)–(3.7): backstepping, log funnel, fixed-time observer |
//! | [`QiuController`] | `qiu` | (4.3): tan funnel, nonlinear observer |
//! | [`LowComplexityController`] | `ppc-lc` | Bechlioulis & Rovithakis 2014, approximation-free PPC |
//! | [`FunnelController`] | `funnel` | Ilchmann, Ryan & Sangwin 2002; Berger, Lê & Reis 2018 |
//! | [`AdrcController`] | `adrc` | Gao 2003: linear ADRC with an extended state observer |
//! | [`SlidingModeController`] | `smc` | Slotine & Li 1991: sliding mode, boundary layer |
//! | [`SuperTwistingController`] | `sta` | Levant 1993: super-twisting |
//! | [`PidController`] | `pid` | Åström & Hägglund 2006: filtered derivative, anti-windup |
//! | [`BarrierLyapunovController`] | `blf` | Tee, Ren & Ge 2011: backstepping on a barrier Lyapunov function |
//!
//! A controller's internal state (command filters, observer, fuzzy weights) lives in a slice
//! the caller owns, so the simulator integrates it together with the plant as one system;
//! [`Controller::evaluate`] gives $\mu$, the terms that made it, and the state's derivative.
//! [`Controller::step`] advances the internal state by one sampling interval for an
//! embedded loop.
//!
//! What every law is built for, the order $n$, the funnel and the slope $m$, is one [`Spec`]
//! in each. What every law returns, $\mu$, the error and $\hat f$, are fields of
//! [`ControlOutput`]; the terms that are a law's own are [`ControlOutput::terms`], named by
//! [`Controller::term_label`] (each type's doc has the table), and recorded under those names.

mod adrc;
mod blf;
mod funnel_control;
mod pid;
mod ppc_lc;
mod proposed;
mod qiu;
mod sliding;

pub use adrc::AdrcController;
pub use blf::BarrierLyapunovController;
pub use funnel_control::FunnelController;
pub use pid::PidController;
pub use ppc_lc::LowComplexityController;
pub use proposed::ProposedController;
pub use qiu::QiuController;
pub use sliding::{SlidingModeController, SuperTwistingController};

use crate::error::positive;
use crate::filter::FirstOrderFilter;
use crate::funnel::{Funnel, TransformedError};
use crate::{CoreError, Quantity, Real, Requirement};

/// Highest plant order a controller supports (fixed so that nothing is allocated).
pub const MAX_ORDER: usize = crate::fuzzy::MAX_INPUTS;

/// The reference $\xi_d(t)$ and its derivatives: $\xi_d$ and $\dot\xi_d$, which every law reads,
/// and the higher ones up to [`Controller::reference_order`], which some baselines read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference<F> {
    /// $\xi_d(t)$.
    pub yd: F,
    /// $\dot\xi_d(t)$.
    pub yd_dot: F,
    /// $\xi_d^{(2)}, \dots, \xi_d^{(n)}$ in `higher[0..n-1]`, up to the controller's
    /// [`reference_order`](Controller::reference_order); zero beyond it.
    pub higher: [F; MAX_ORDER - 1],
}

impl<F: Real> Reference<F> {
    /// $\xi_d$ and $\dot\xi_d$, with every higher derivative zero: all the paper's laws read.
    pub fn new(yd: F, yd_dot: F) -> Self {
        Self {
            yd,
            yd_dot,
            higher: [F::zero(); MAX_ORDER - 1],
        }
    }

    /// $\xi_d^{(k)}$ for $k \le$ [`MAX_ORDER`] ($k = 0$ is $\xi_d$).
    #[inline(always)]
    pub fn derivative(&self, k: usize) -> F {
        match k {
            0 => self.yd,
            1 => self.yd_dot,
            k => self.higher[k - 2],
        }
    }

    /// The first non-finite derivative, by its order $k$.
    fn first_non_finite(&self) -> Option<usize> {
        (0..=MAX_ORDER).find(|&k| !self.derivative(k).is_finite())
    }
}

/// Most law-specific terms a [`ControlOutput`] holds: the proposed law's $2n$ for
/// $n =$ [`MAX_ORDER`].
pub const MAX_TERMS: usize = 2 * MAX_ORDER;

/// What every law is built for: the plant order $n$, the funnel, and the actuator's slope $m$.
///
/// The funnel is the one the error must stay in (the funnel-based laws transform $e$ by it)
/// or is judged by (the others report [`ErrorTransform::position`]); $m$ is the nominal input
/// gain $b_0$ of the laws that divide by it, and the simulator's
/// $\bar f = \dot\xi_n - m\mu$ (2.5) for every law. A controller returns its own from
/// [`Controller::spec`], which gives [`Controller::order`], [`Controller::funnel`] and
/// [`Controller::slope`].
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $n$ | `order` | (2.1) |
/// | $h_{low}, h_{up}$ (or $q$) and the transformation | `funnel` | (2.10)–(2.12), (4.3) |
/// | $m$ | `slope` | (2.3) |
///
/// [`ErrorTransform::position`]: crate::funnel::ErrorTransform::position
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec<F> {
    order: usize,
    funnel: Funnel<F>,
    slope: F,
}

impl<F: Real> Spec<F> {
    /// Accepts $1 \le n \le$ [`MAX_ORDER`] (reported as `order`) and $m > 0$ (as `m`). Each
    /// law checks its own range of $n$ first, so only $m$ is reported from here.
    pub fn new(order: usize, funnel: Funnel<F>, slope: F) -> Result<Self, CoreError> {
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(CoreError::InvalidParameter {
                name: "order",
                index: None,
                value: order as f64,
                requirement: Requirement::Between(1.0, MAX_ORDER as f64),
            });
        }
        Ok(Self {
            order,
            funnel,
            slope: positive("m", None, slope)?,
        })
    }
}

/// The control and every term that made it, ready to record.
///
/// What every law has is a field of its own; the terms that are the law's own (the proposed
/// law's $s_i$, $\bar\xi_{i+1}$ and $\sigma$, a PID's three actions, …) are in `terms`, in
/// the order and under the names the controller gives by [`Controller::term_label`].
///
/// | symbol | field | equation |
/// |---|---|---|
/// | $\mu$ | `mu` | (3.7), (4.3); each baseline's law |
/// | $e$, $h_{low}$, $h_{up}$, $\nu$, $s_1$, $b$, $c$ | `error` | (2.10)–(2.12) |
/// | $\hat f$, the estimate of $\bar f$ (2.5) | `fhat` | (2.19); $\hat\theta^T\varphi + \hat d$ (4.3) |
/// | the law's own terms | `terms[..term_count]` | each type's table |
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput<F> {
    /// The dead-zone input $\mu$ (3.7) / (4.3).
    pub mu: F,
    /// $e$, the funnel bounds, $\nu$, $s_1$, $b$, $c$.
    pub error: TransformedError<F>,
    /// The estimate of the mixed disturbance $\bar f$: $\hat f$ (proposed),
    /// $\hat\theta^T\varphi + \hat d$ (Qiu), the extended state (ADRC); `None` for a law
    /// that estimates nothing.
    pub fhat: Option<F>,
    /// The law's own terms in `terms[..term_count]` ([`Controller::term_count`]), entry `i`
    /// named by [`Controller::term_label`]`(i)`; zero beyond in what
    /// [`evaluate`](Controller::evaluate) returns.
    pub terms: [F; MAX_TERMS],
}

/// A feedback law $\mu = \kappa(t, \xi, \xi_d, \dot\xi_d, z)$ with internal state $z$.
pub trait Controller<F: Real> {
    /// The order, funnel and slope it is built for.
    fn spec(&self) -> &Spec<F>;
    /// Plant order $n$ it is built for.
    fn order(&self) -> usize {
        self.spec().order
    }
    /// The funnel the error must stay in (or, for a law that does not use one, is judged by).
    fn funnel(&self) -> &Funnel<F> {
        &self.spec().funnel
    }
    /// The actuator slope $m$.
    fn slope(&self) -> F {
        self.spec().slope
    }
    /// Length of the internal state $z$.
    fn state_len(&self) -> usize;
    /// The highest derivative of $\xi_d$ the law reads: the caller fills [`Reference`] up to
    /// it. 1 ($\dot\xi_d$) for the paper's laws.
    fn reference_order(&self) -> usize {
        1
    }
    /// Writes $z(0)$: filters start on their inputs, so every $\dot\zeta(0) = 0$.
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError>;
    /// The control law: $\mu$ with its terms into `out`, and $\dot z$ into `rate`. A non-finite
    /// input or $\mu$ is an error, as is leaving the funnel; `out` is then unspecified.
    fn evaluate_into(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
        out: &mut ControlOutput<F>,
    ) -> Result<(), CoreError>;

    /// $\mu$ with its terms, and $\dot z$ into `rate`.
    #[inline]
    fn evaluate(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<ControlOutput<F>, CoreError> {
        let mut out = ControlOutput::default();
        self.evaluate_into(t, x, r, state, rate, &mut out)?;
        Ok(out)
    }

    /// $\mu$ alone, and $\dot z$ into `rate`: what an integrator needs of
    /// [`evaluate`](Self::evaluate), with the same errors.
    #[inline(always)]
    fn control(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<F, CoreError> {
        // Inlined with the law into the caller, `out` stays local and the terms only `evaluate`
        // returns are dropped by the compiler.
        let mut out = ControlOutput::default();
        self.evaluate_into(t, x, r, state, rate, &mut out)?;
        Ok(out.mu)
    }

    /// A name for entry `index` of the internal state, as (symbol, subscript): `("zeta", Some(1))`
    /// for $\zeta_1$, `("w", None)` for $w$, `("theta", Some(3))` for $\hat\theta_3$.
    fn state_label(&self, index: usize) -> (&'static str, Option<usize>);

    /// How many of [`ControlOutput::terms`] the law fills (at most [`MAX_TERMS`]).
    fn term_count(&self) -> usize;

    /// A name for entry `index` of [`ControlOutput::terms`], as (symbol, subscript), as
    /// [`state_label`](Self::state_label): `("s", Some(1))` for $s_1$, `("sigma", None)` for
    /// $\sigma$. The simulator records the terms as columns named so (`s1`, `sigma`); every
    /// name differs from the others and from the columns every law has.
    fn term_label(&self, index: usize) -> (&'static str, Option<usize>);

    /// One sampled-data step: evaluates at `t`, then advances `state` by `dt` (forward Euler,
    /// the controller's own dynamics only). `rate` is scratch of length [`state_len`](Self::state_len).
    fn step(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
        rate: &mut [F],
        dt: F,
    ) -> Result<ControlOutput<F>, CoreError> {
        let out = self.evaluate(t, x, r, state, rate)?;
        for (z, &dz) in state.iter_mut().zip(rate.iter()) {
            *z = *z + dt * dz;
        }
        Ok(out)
    }
}

/// The command filters of (3.2), (3.5) (or Qiu's one), one per entry of `tau`; a bad
/// bandwidth is reported as `tau[i]`.
pub(crate) fn command_filters<F: Real>(
    tau: &[F],
) -> Result<[FirstOrderFilter<F>; MAX_ORDER], CoreError> {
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
    Ok(filters)
}

/// Rejects a NaN or infinite entry, naming which.
pub(crate) fn check_finite<F: Real>(t: F, v: &[F], quantity: Quantity) -> Result<(), CoreError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite {
            t: t.as_f64(),
            quantity,
            index,
        }),
    }
}

/// What `initial_state` checks: the slices' lengths, a finite plant state and reference.
pub(crate) fn check_initial_inputs<F: Real>(
    c: &impl Controller<F>,
    t: F,
    x: &[F],
    r: Reference<F>,
    state: &[F],
) -> Result<(), CoreError> {
    check_lengths(c.order(), c.state_len(), x, state, None)?;
    check_finite(t, x, Quantity::PlantState)?;
    check_reference(t, r)
}

/// Rejects a NaN or infinite derivative of the reference, naming its order.
fn check_reference<F: Real>(t: F, r: Reference<F>) -> Result<(), CoreError> {
    match r.first_non_finite() {
        None => Ok(()),
        Some(index) => Err(CoreError::NonFinite {
            t: t.as_f64(),
            quantity: Quantity::Reference,
            index,
        }),
    }
}

/// `law`'s outcome if it succeeded with a finite $\mu$; else the error ([`diagnose`]).
#[inline(always)]
pub(crate) fn finite_output<F: Real>(
    law: Result<(), CoreError>,
    mu: F,
    t: F,
    x: &[F],
    r: Reference<F>,
    state: &[F],
) -> Result<(), CoreError> {
    match law {
        Ok(()) if mu.is_finite() => Ok(()),
        failed => Err(diagnose(t, x, r, state, failed.err())),
    }
}

/// The error of a control step that failed (`failure`) or gave a non-finite $\mu$ (`None`).
///
/// A non-finite input takes precedence, checked in the order plant state, reference,
/// controller state; then `failure`; else [`CoreError::NonFinite`] for $\mu$. The laws check
/// their inputs only here, after the fact: every input reaches $\mu$ through sums and products
/// (none only through a comparison or a saturating function), so a NaN or infinite input never
/// gives a finite $\mu$, and the result is what checking first would have returned.
#[cold]
pub(crate) fn diagnose<F: Real>(
    t: F,
    x: &[F],
    r: Reference<F>,
    state: &[F],
    failure: Option<CoreError>,
) -> CoreError {
    check_finite(t, x, Quantity::PlantState)
        .and(check_reference(t, r))
        .and(check_finite(t, state, Quantity::ControllerState))
        .err()
        .or(failure)
        .unwrap_or(CoreError::NonFinite {
            t: t.as_f64(),
            quantity: Quantity::Control,
            index: 0,
        })
}

/// Checks the sizes of the slices handed to a controller.
pub(crate) fn check_lengths<F: Real>(
    order: usize,
    state_len: usize,
    x: &[F],
    state: &[F],
    rate: Option<&[F]>,
) -> Result<(), CoreError> {
    if x.len() != order {
        return Err(CoreError::DimensionMismatch {
            what: "plant state",
            expected: order,
            found: x.len(),
        });
    }
    if state.len() != state_len {
        return Err(CoreError::DimensionMismatch {
            what: "controller state",
            expected: state_len,
            found: state.len(),
        });
    }
    if let Some(rate) = rate {
        if rate.len() != state_len {
            return Err(CoreError::DimensionMismatch {
                what: "controller state rate",
                expected: state_len,
                found: rate.len(),
            });
        }
    }
    Ok(())
}

/// [`AnyController`], the `each!` match over its variants, the `From` impls, [`KINDS`] and
/// [`AnyController::kind`], all from one list of `Variant(Type) = "kind"` with the variant's
/// doc: a kind is one line of it. (`$d` passes a `$` to the inner macro's own variables.)
macro_rules! any_controller {
    ($d:tt $($(#[$doc:meta])* $variant:ident($ty:ident) = $kind:literal),* $(,)?) => {
        /// Any of the controllers, chosen at run time (a scenario file names one).
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum AnyController<F> {
            $($(#[$doc])* $variant($ty<F>),)*
        }

        /// `$body` with `$c` bound to the controller inside whichever variant `$any` holds.
        macro_rules! each {
            ($d any:expr, $d c:ident => $d body:expr) => {
                match $d any {
                    $(AnyController::$variant($d c) => $d body,)*
                }
            };
        }

        $(impl<F> From<$ty<F>> for AnyController<F> {
            fn from(c: $ty<F>) -> Self {
                AnyController::$variant(c)
            }
        })*

        /// Every kind [`AnyController`] holds, by the name a scenario gives it (`kind = "…"`),
        /// in the order of its variants.
        pub const KINDS: &[&str] = &[$($kind),*];

        impl<F> AnyController<F> {
            /// The name of the kind held, one of [`KINDS`].
            pub fn kind(&self) -> &'static str {
                match self {
                    $(AnyController::$variant(_) => $kind,)*
                }
            }
        }
    };
}

any_controller!($
    /// (3.1)–(3.7).
    Proposed(ProposedController) = "proposed",
    /// Qiu's (4.3).
    Qiu(QiuController) = "qiu",
    /// Low-complexity prescribed performance control.
    PpcLc(LowComplexityController) = "ppc-lc",
    /// Funnel control.
    Funnel(FunnelController) = "funnel",
    /// Linear active disturbance rejection control.
    Adrc(AdrcController) = "adrc",
    /// Sliding mode with a boundary layer.
    Smc(SlidingModeController) = "smc",
    /// The super-twisting algorithm.
    Sta(SuperTwistingController) = "sta",
    /// PID with a filtered derivative and anti-windup.
    Pid(PidController) = "pid",
    /// Barrier-Lyapunov-function backstepping.
    Blf(BarrierLyapunovController) = "blf",
);

impl<F: Real> Controller<F> for AnyController<F> {
    fn spec(&self) -> &Spec<F> {
        each!(self, c => c.spec())
    }
    fn state_len(&self) -> usize {
        each!(self, c => c.state_len())
    }
    fn reference_order(&self) -> usize {
        each!(self, c => c.reference_order())
    }
    fn state_label(&self, index: usize) -> (&'static str, Option<usize>) {
        each!(self, c => c.state_label(index))
    }
    fn term_count(&self) -> usize {
        each!(self, c => c.term_count())
    }
    fn term_label(&self, index: usize) -> (&'static str, Option<usize>) {
        each!(self, c => c.term_label(index))
    }
    fn initial_state(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &mut [F],
    ) -> Result<(), CoreError> {
        each!(self, c => c.initial_state(t, x, r, state))
    }
    // Always inline, as each controller's own: `control` keeps `out` local only if the whole
    // law is inlined into it.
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
        each!(self, c => c.evaluate_into(t, x, r, state, rate, out))
    }
    // Each arm's own `control`, so that each keeps its own `out` local: through the default,
    // one `out` for all the laws would live in memory for the ones not inlined.
    #[inline(always)]
    fn control(
        &self,
        t: F,
        x: &[F],
        r: Reference<F>,
        state: &[F],
        rate: &mut [F],
    ) -> Result<F, CoreError> {
        each!(self, c => c.control(t, x, r, state, rate))
    }
}

impl<F: Real> AnyController<F> {
    /// The inner widths fitted to the initial state, for the laws that have them
    /// ([`LowComplexityController::with_initial_widths`]'s $\rho_{i,0}$,
    /// [`FunnelController::with_initial_widths`]'s $\psi_{j,0}$: twice each stage's error at
    /// $t_0$); every other law as it is.
    pub fn with_initial_widths(self, t0: F, x0: &[F], r0: Reference<F>) -> Result<Self, CoreError> {
        Ok(match self {
            AnyController::PpcLc(c) => c.with_initial_widths(t0, x0, r0)?.into(),
            AnyController::Funnel(c) => c.with_initial_widths(t0, x0, r0)?.into(),
            other => other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::funnel::ErrorTransform;
    use proptest::prelude::*;

    /// A controller of `kind` for n = 2, with parameters near the paper case's defaults.
    fn example(kind: &str) -> AnyController<f64> {
        let proposed = ProposedController::paper(15.0).unwrap();
        let f = *proposed.funnel();
        match kind {
            "proposed" => proposed.into(),
            "qiu" => QiuController::paper(10.0).unwrap().into(),
            "ppc-lc" => LowComplexityController::new(&[5.0, 5.0], &[40.0], &[2.0], &[0.5], f, 5.0)
                .unwrap()
                .into(),
            "funnel" => FunnelController::new(2.0, &[40.0], &[0.5], &[0.5], f, 5.0)
                .unwrap()
                .into(),
            "adrc" => AdrcController::new(2, 1.9, 9.5, f, 5.0).unwrap().into(),
            "smc" => SlidingModeController::new(2, 1.0, 50.0, 0.05, f, 5.0)
                .unwrap()
                .into(),
            "sta" => SuperTwistingController::new(2, 1.0, 10.0, 50.0, f, 5.0)
                .unwrap()
                .into(),
            "pid" => PidController::new(2, 2.0, 1.2, 1.1, 10.0, 1.0, Some((-20.0, 20.0)), f, 5.0)
                .unwrap()
                .into(),
            "blf" => BarrierLyapunovController::new(&[5.0, 5.0], 1, 46.8, 0.05, f, 5.0)
                .unwrap()
                .into(),
            other => panic!("no example of the kind {other}"),
        }
    }

    /// One controller of every kind, in the order of [`KINDS`].
    fn every_kind() -> Vec<AnyController<f64>> {
        KINDS.iter().map(|kind| example(kind)).collect()
    }

    #[test]
    fn every_kind_is_its_own() {
        for (c, &kind) in every_kind().iter().zip(KINDS) {
            assert_eq!(c.kind(), kind);
        }
    }

    /// Each law fills at most [`MAX_TERMS`] terms, names each once, and leaves the rest zero.
    #[test]
    fn terms_are_named_once_each_and_zero_beyond_their_count() {
        for c in every_kind() {
            let count = c.term_count();
            assert!(count <= MAX_TERMS, "{}", c.kind());
            let names: Vec<String> = (0..count)
                .map(|i| match c.term_label(i) {
                    (sym, Some(k)) => format!("{sym}{k}"),
                    (sym, None) => sym.to_string(),
                })
                .collect();
            for (i, name) in names.iter().enumerate() {
                assert!(!names[..i].contains(name), "{}: {name} twice", c.kind());
            }
            let x = [5.0, 0.2];
            let r = Reference::new(0.0, 1.0);
            let (mut z, mut rate) = ([0.0; 13], [0.0; 13]);
            let n = c.state_len();
            c.initial_state(0.0, &x, r, &mut z[..n]).unwrap();
            let out = c.evaluate(0.0, &x, r, &z[..n], &mut rate[..n]).unwrap();
            assert!(out.terms[count..].iter().all(|&v| v == 0.0), "{}", c.kind());
        }
    }

    /// A point for `c` at `t` with the error inside the funnel, as `[x1, x2, ξ_d, ξ̇_d, ξ̈_d, z]`
    /// in one vector, `z` cut to the controller's state length.
    fn point(c: &AnyController<f64>, t: f64, nu: f64, x2: f64, z: &[f64]) -> Vec<f64> {
        let (lo, up) = c.funnel().bounds(t);
        let (yd, yd_dot) = (t.sin(), t.cos());
        let x1 = yd + lo.value + nu * (up.value - lo.value);
        let mut p = vec![x1, x2, yd, yd_dot, -yd];
        p.extend_from_slice(&z[..c.state_len()]);
        p
    }

    /// The plant state, reference and controller state of a point.
    fn parts(p: &[f64]) -> (&[f64], Reference<f64>, &[f64]) {
        let mut r = Reference::new(p[2], p[3]);
        r.higher[0] = p[4];
        (&p[..2], r, &p[5..])
    }

    /// What checking every input first returns: the first non-finite one, in the order
    /// plant state, reference, controller state.
    fn checked_first(t: f64, p: &[f64]) -> Option<CoreError> {
        let (quantity, index) = match p.iter().position(|v| !v.is_finite())? {
            i @ 0..=1 => (Quantity::PlantState, i),
            i @ 2..=4 => (Quantity::Reference, i - 2),
            i => (Quantity::ControllerState, i - 5),
        };
        Some(CoreError::NonFinite { t, quantity, index })
    }

    proptest! {
        /// A NaN or an infinity in any input a law reads (the plant state, the reference up to
        /// its order, its own state) is reported exactly as checking every input first would,
        /// for every kind: the paper's laws check only after the fact ([`diagnose`]).
        #[test]
        fn non_finite_inputs_are_named_as_if_checked_first(
            kind in 0..KINDS.len(),
            t in 0.0f64..30.0,
            nu in 0.05f64..0.95,
            x2 in -3.0f64..3.0,
            z in proptest::collection::vec(-3.0f64..3.0, 13),
            bad in proptest::collection::vec(
                (0usize..18, prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]),
                1..4,
            ),
        ) {
            let c = every_kind()[kind];
            let mut p = point(&c, t, nu, x2, &z);
            // Only the derivatives of ξ_d the law reads (ξ̇_d always): the rest are unused.
            let read = |i: usize| i != 4 || c.reference_order() >= 2;
            for &(i, v) in &bad {
                if i < p.len() && read(i) {
                    p[i] = v;
                }
            }
            prop_assume!(p.iter().any(|v| !v.is_finite()));
            let expected = checked_first(t, &p).unwrap();
            let (x, r, state) = parts(&p);
            let mut rate = [0.0; 13];
            let rate = &mut rate[..c.state_len()];
            prop_assert_eq!(c.evaluate(t, x, r, state, rate).unwrap_err(), expected);
            prop_assert_eq!(c.control(t, x, r, state, rate).unwrap_err(), expected);
        }

        /// On finite inputs `control` is `evaluate`'s μ and rates, bit for bit (or the same
        /// error, where a law that needs the funnel finds an inner stage outside it).
        #[test]
        fn control_is_evaluate_without_the_terms(
            kind in 0..KINDS.len(),
            t in 0.0f64..30.0,
            nu in 0.05f64..0.95,
            x2 in -3.0f64..3.0,
            z in proptest::collection::vec(-3.0f64..3.0, 13),
        ) {
            let c = every_kind()[kind];
            let p = point(&c, t, nu, x2, &z);
            let (x, r, state) = parts(&p);
            let (mut a, mut b) = ([0.0; 13], [0.0; 13]);
            let n = c.state_len();
            let out = c.evaluate(t, x, r, state, &mut a[..n]);
            let mu = c.control(t, x, r, state, &mut b[..n]);
            prop_assert_eq!(out.map(|o| o.mu.to_bits()), mu.map(f64::to_bits));
            prop_assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
        }
    }
}
