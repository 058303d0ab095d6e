//! The closed loop as one ODE — plant (2.1), actuator, reference, disturbance and controller
//! state integrated together — and the runner that records it.
//!
//! With $y = [\xi_1, \dots, \xi_n, z]$ ($z$ the controller's internal state):
//! $$\dot\xi_i = \xi_{i+1},\quad \dot\xi_n = f(t,\xi) + u_\mu(\mu) + d(t,\xi),\quad \dot z = Z(t, \xi, \xi_d, \dot\xi_d, z)$$
//! where $\mu$ and $Z$ come from [`Controller::evaluate`].

use crate::error::check_terms;
use crate::integrate::{integrate_until, rename_state, IntegrationStats, Method, OdeSystem};
use crate::plant::Dynamics;
use crate::record::Trajectory;
use crate::signal::{Disturbance, ReferenceSignal};
use crate::SimError;
use ppctl_core::actuator::{Actuator, AnyActuator};
use ppctl_core::controller::{ControlOutput, Controller, Reference};
use ppctl_core::CoreError;

mod last_time;
mod verdict;
pub use crate::stop::Stop;
use last_time::LastTime;
pub use verdict::{Outcome, Verdict, Violation};

/// Everything one evaluation of the loop produces, for recording.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Signals {
    /// Time.
    pub t: f64,
    /// $\xi_d$, $\dot\xi_d$.
    pub reference: Reference<f64>,
    /// The controller's output and terms.
    pub control: ControlOutput<f64>,
    /// Actuator output $u_\mu$.
    pub u: f64,
    /// Plant drift $f(t, \xi)$, where the plant knows it ([`Dynamics::known_drift`]).
    pub f: Option<f64>,
    /// Disturbance $d(t, \xi)$.
    pub d: f64,
    /// The mixed disturbance as the controller sees it, $\bar f = \dot\xi_n - m\mu = f + \Delta\mu + d$ (2.5),
    /// where $f$ is known.
    pub fbar: Option<f64>,
}

/// Plant, controller, reference, disturbance and actuator wired together.
///
/// The right-hand side takes the reference $\xi_d$, $\dot\xi_d$, and $d$ when
/// [`Disturbance::depends_on_state`] is false, from the last time it was evaluated at if $t$ is
/// that time (see `last_time.rs`). [`simulate`] starts every run with
/// [`forget_time_signals`](Self::forget_time_signals); call it yourself after replacing
/// `reference` or `disturbance` between runs of your own.
pub struct ClosedLoop<P, C, R, D> {
    /// The plant.
    pub plant: P,
    /// The controller.
    pub controller: C,
    /// The reference $\xi_d$.
    pub reference: R,
    /// The disturbance $d$.
    pub disturbance: D,
    /// The actuator between $\mu$ and $u_\mu$.
    pub actuator: AnyActuator<f64>,
    order: usize,
    /// The highest derivative of $\xi_d$ the controller reads.
    reference_order: usize,
    scratch: Vec<f64>,
    last_time: LastTime,
}

impl<P, C, R, D> ClosedLoop<P, C, R, D>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    /// Wires the loop; the controller must be built for the plant's order.
    pub fn new(
        plant: P,
        controller: C,
        reference: R,
        disturbance: D,
        actuator: AnyActuator<f64>,
    ) -> Result<Self, SimError> {
        let order = plant.order();
        if controller.order() != order {
            return Err(CoreError::DimensionMismatch {
                what: "controller order vs plant order",
                expected: order,
                found: controller.order(),
            }
            .into());
        }
        let scratch = vec![0.0; controller.state_len()];
        let reference_order = controller.reference_order();
        Ok(Self {
            plant,
            controller,
            reference,
            disturbance,
            actuator,
            order,
            reference_order,
            scratch,
            last_time: LastTime::none(),
        })
    }

    /// Forgets the remembered reference and disturbance values: needed only after changing
    /// `reference` or `disturbance` in place.
    pub fn forget_time_signals(&mut self) {
        self.last_time = LastTime::none();
    }

    /// $\xi_d$ and the derivatives the controller reads, at `t`.
    pub fn reference_at(&self, t: f64) -> Reference<f64> {
        self.reference.reference(t, self.reference_order)
    }

    /// The reference and $d$ at $(t, x)$.
    fn time_signals(&self, t: f64, x: &[f64]) -> (Reference<f64>, f64) {
        (self.reference_at(t), self.disturbance.value(t, x))
    }

    /// Plant order $n$.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The closed-loop state $[\xi(0), z(0)]$ for the plant's initial state `x0`.
    pub fn initial_state(&self, t0: f64, x0: &[f64]) -> Result<Vec<f64>, SimError> {
        if x0.len() != self.order {
            return Err(CoreError::DimensionMismatch {
                what: "initial plant state",
                expected: self.order,
                found: x0.len(),
            }
            .into());
        }
        let mut y = vec![0.0; self.order + self.controller.state_len()];
        y[..self.order].copy_from_slice(x0);
        let r = self.reference_at(t0);
        self.controller
            .initial_state(t0, x0, r, &mut y[self.order..])?;
        Ok(y)
    }

    /// Name of closed-loop state entry `i`: `x1…xn`, then the controller's (`zeta1`, `w`, `theta3`, …).
    pub fn state_name(&self, i: usize) -> String {
        if i < self.order {
            format!("x{}", i + 1)
        } else {
            label_name(self.controller.state_label(i - self.order))
        }
    }

    /// The loop's signals at $(t, y)$, for recording.
    pub fn signals(&mut self, t: f64, y: &[f64]) -> Result<Signals, SimError> {
        let n = self.order;
        let (x, z) = y.split_at(n);
        let (reference, d) = self.time_signals(t, x);
        let mut scratch = core::mem::take(&mut self.scratch);
        let control = self.controller.evaluate(t, x, reference, z, &mut scratch);
        self.scratch = scratch;
        let control = control?;
        let u = self.actuator.output(control.mu);
        let f = self.plant.known_drift(t, x);
        if let Some(f) = f {
            check_terms(t, [("f", f)])?;
        }
        check_terms(t, [("d", d), ("u", u)])?;
        Ok(Signals {
            t,
            reference,
            control,
            u,
            f,
            d,
            fbar: f.map(|f| f + d + u - self.controller.slope() * control.mu),
        })
    }
}

/// A controller's (symbol, subscript) label as one name: `("zeta", Some(1))` is `zeta1`.
fn label_name((symbol, index): (&str, Option<usize>)) -> String {
    match index {
        Some(k) => format!("{symbol}{k}"),
        None => symbol.to_string(),
    }
}

impl<P, C, R, D> OdeSystem for ClosedLoop<P, C, R, D>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    fn dim(&self) -> usize {
        self.order + self.controller.state_len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        let n = self.order;
        let (x, z) = y.split_at(n);
        let (dx, dz) = dy.split_at_mut(n);
        let (reference, d) = self.last_time.signals(
            &self.reference,
            &self.disturbance,
            self.reference_order,
            t,
            x,
        );
        let mu = self.controller.control(t, x, reference, z, dz)?;
        let u = self.actuator.output(mu);
        self.plant.derivatives(t, x, u, d, dx)
    }
}

/// How to run a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// The integrator.
    pub method: Method,
    /// Start time.
    pub t0: f64,
    /// End time.
    pub t_end: f64,
    /// Interval between recorded samples.
    pub record_interval: f64,
    /// A recorded plant state, $e$, $\mu$ or $u_\mu$ past this in magnitude stops the run
    /// with [`SimError::Diverged`]; [`DEFAULT_DIVERGENCE_BOUND`] unless a scenario says.
    pub divergence_bound: f64,
}

/// The default of [`RunSettings::divergence_bound`]: far above any signal of a loop that works
/// in any unit a user picks, and far below where the numbers stop meaning anything (a run that
/// diverges passes it within a few samples and would go on to $10^{80}$ and beyond).
pub const DEFAULT_DIVERGENCE_BOUND: f64 = 1e9;

impl RunSettings {
    /// Checks what the integrator does not: the divergence bound, $> 0$ (`inf` never stops).
    pub(crate) fn validate(&self) -> Result<(), SimError> {
        if !(self.divergence_bound > 0.0) {
            return Err(crate::integrate::invalid(
                "divergence_bound",
                self.divergence_bound,
                "must be > 0",
            ));
        }
        Ok(())
    }
}

/// A finished (or stopped) simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Everything recorded: every `record_interval` up to the end, or, for a run that
    /// stopped, up to the instant it stopped (sampled) or the last accepted step before it
    /// (continuous), recorded as a last row off the grid.
    pub trajectory: Trajectory,
    /// `Ok` if the run reached `t_end`; the error that stopped it otherwise.
    pub outcome: Result<(), SimError>,
    /// Integrator counts, up to where it stopped for a run that stopped early.
    pub stats: IntegrationStats,
}

impl Run {
    /// Whether the run reached its end time.
    pub fn is_complete(&self) -> bool {
        self.outcome.is_ok()
    }
}

/// The recorded columns for `controller`'s loop, of order $n$. The first columns are every
/// law's: `t, x1..xn, yd, e, lower, upper, mu, u`, then `fbar` if the plant knows its $f$
/// and `fhat` if the controller estimates $\bar f$ (as `first` shows), then `yd_dot, nu`,
/// `f` if known, and `d`. Then the law's own terms
/// ([`ControlOutput::terms`]), named by [`Controller::term_label`]: `s1..sn`,
/// `alpha2..alphan` and `sigma` for the proposed law, `s1, s2, alpha2, dhat` for Qiu's, each
/// baseline's in its type's table.
pub fn column_names<C: Controller<f64>>(controller: &C, first: &Signals) -> Vec<String> {
    let n = controller.order();
    let mut names = vec!["t".to_string()];
    names.extend((1..=n).map(|i| format!("x{i}")));
    for s in ["yd", "e", "lower", "upper", "mu", "u"] {
        names.push(s.into());
    }
    if first.fbar.is_some() {
        names.push("fbar".into());
    }
    if first.control.fhat.is_some() {
        names.push("fhat".into());
    }
    names.extend(["yd_dot".into(), "nu".into()]);
    if first.f.is_some() {
        names.push("f".into());
    }
    names.push("d".into());
    names.extend((0..controller.term_count()).map(|i| label_name(controller.term_label(i))));
    names
}

/// The recorded row of [`column_names`] for state `y` (its first `n` entries) and signals `s`,
/// with the law's first `terms` terms ([`Controller::term_count`]).
pub(crate) fn row(n: usize, terms: usize, y: &[f64], s: &Signals, out: &mut Vec<f64>) {
    out.clear();
    out.push(s.t);
    out.extend_from_slice(&y[..n]);
    let c = &s.control;
    out.extend_from_slice(&[
        s.reference.yd,
        c.error.e,
        c.error.lower,
        c.error.upper,
        c.mu,
        s.u,
    ]);
    out.extend(s.fbar);
    out.extend(c.fhat);
    out.extend_from_slice(&[s.reference.yd_dot, c.error.nu]);
    out.extend(s.f);
    out.push(s.d);
    out.extend_from_slice(&c.terms[..terms]);
}

/// Appends `row`, a [`row`] of a loop of order `n`, to `trajectory`, refusing (by column
/// name) any non-finite value; then stops with [`SimError::Diverged`] if a plant state, $e$,
/// $\mu$ or $u_\mu$ is past `bound` in magnitude (the row is kept: it shows the value).
pub(crate) fn push_bounded(
    trajectory: &mut Trajectory,
    t: f64,
    row: &[f64],
    n: usize,
    bound: f64,
) -> Result<(), SimError> {
    push_finite(trajectory, t, row)?;
    let mut watched = (1..=n).chain([n + 2, n + 5, n + 6]);
    match watched.find(|&i| row[i].abs() > bound) {
        None => Ok(()),
        Some(i) => Err(SimError::Diverged {
            t,
            name: trajectory.names()[i].clone(),
            value: row[i],
            bound,
        }),
    }
}

/// Appends `row` to `trajectory`, refusing (by column name) any non-finite value.
pub(crate) fn push_finite(
    trajectory: &mut Trajectory,
    t: f64,
    row: &[f64],
) -> Result<(), SimError> {
    if let Some(i) = row.iter().position(|v| !v.is_finite()) {
        return Err(SimError::NonFiniteState {
            t,
            name: trajectory.names()[i].clone(),
            value: row[i],
        });
    }
    trajectory.push(row);
    Ok(())
}

/// Most rows [`simulate`] reserves before a run: 20 MB for the paper's 25 columns.
const MAX_RESERVED_ROWS: usize = 100_000;

/// The samples a run of `settings` records (one more, for rounding), to reserve room for; at
/// most [`MAX_RESERVED_ROWS`], so that a run that stops early has not taken much more memory
/// than it used, and 0 for settings `integrate` refuses (it names them).
fn expected_samples(settings: &RunSettings) -> usize {
    let intervals = (settings.t_end - settings.t0) / settings.record_interval;
    if intervals.is_finite() && intervals >= 0.0 {
        (intervals as usize)
            .saturating_add(2)
            .min(MAX_RESERVED_ROWS)
    } else {
        0
    }
}

/// Integrates the loop from `x0` and records every `record_interval`.
///
/// Errors before the first step (bad settings, $e(0)$ outside the funnel) are `Err`. A run
/// that fails later returns `Ok(Run)` with the failure in [`Run::outcome`] and the samples
/// recorded until then; no recorded value is ever NaN or infinite.
pub fn simulate<P, C, R, D>(
    cl: &mut ClosedLoop<P, C, R, D>,
    x0: &[f64],
    settings: &RunSettings,
) -> Result<Run, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    simulate_until(cl, x0, settings, &Stop::never())
}

/// As [`simulate`], ending early with [`SimError::Interrupted`] in [`Run::outcome`] when
/// `stop` asks (looked at every [`POLL_STEPS`](crate::POLL_STEPS) steps).
pub fn simulate_until<P, C, R, D>(
    cl: &mut ClosedLoop<P, C, R, D>,
    x0: &[f64],
    settings: &RunSettings,
    stop: &Stop,
) -> Result<Run, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    settings.validate()?;
    if cl.plant.steps_itself() {
        return Err(SimError::NeedsSampling);
    }
    let n = cl.order();
    cl.forget_time_signals();
    let y0 = cl.initial_state(settings.t0, x0)?;
    let first = cl.signals(settings.t0, &y0)?;
    let names = column_names(&cl.controller, &first);
    let terms = cl.controller.term_count();
    let mut trajectory = Trajectory::new(names);
    // Room for the samples up front: the columns are not reallocated while the run records.
    trajectory.reserve(expected_samples(settings));
    let mut buf = Vec::with_capacity(trajectory.names().len());
    let result = integrate_until(
        settings.method,
        cl,
        settings.t0,
        &y0,
        settings.t_end,
        settings.record_interval,
        stop,
        |t, y, cl| {
            let s = cl.signals(t, y)?;
            row(n, terms, y, &s, &mut buf);
            push_bounded(&mut trajectory, t, &buf, n, settings.divergence_bound)
        },
    );
    let (outcome, stats) = match result {
        Ok(stats) => (Ok(()), stats),
        Err(stopped) => {
            // The state the run got to, if it is past the last sample and the law can still
            // be evaluated there: a run that stops is recorded as near its end as it got. A run
            // that diverged has its last row already, the sample that passed the bound.
            let last = trajectory.t().last().copied();
            let diverged = matches!(stopped.error, SimError::Diverged { .. });
            if !diverged && last.is_some_and(|t| stopped.t > t) {
                if let Ok(s) = cl.signals(stopped.t, &stopped.y) {
                    row(n, terms, &stopped.y, &s, &mut buf);
                    let _ = push_finite(&mut trajectory, stopped.t, &buf);
                }
            }
            // The integrator names entries y[i]; give them the loop's own names.
            let error = rename_state(stopped.error, |i| cl.state_name(i));
            (Err(error), stopped.stats)
        }
    };
    Ok(Run {
        trajectory,
        outcome,
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::{self, PaperCase, INITIAL_STATE};
    use crate::plant::{IntegratorChain, OneLinkManipulator};
    use crate::signal::{NoDisturbance, Sinusoid};
    use ppctl_core::actuator::Saturation;
    use ppctl_core::controller::{
        AdrcController, AnyController, BarrierLyapunovController, FunnelController,
        LowComplexityController, PidController, ProposedController, QiuController,
        SlidingModeController, SuperTwistingController, KINDS,
    };
    use ppctl_core::fuzzy::{GaussianBasis, RuleBase};
    use ppctl_core::observer::FixedTimeObserver;

    fn short() -> RunSettings {
        RunSettings {
            t_end: 3.0,
            ..paper::default_settings()
        }
    }

    #[test]
    fn the_reserved_rows_hold_every_sample_and_stay_bounded() {
        let s = short();
        let run = simulate(&mut PaperCase::Proposed.closed_loop(), &INITIAL_STATE, &s).unwrap();
        assert_eq!(run.trajectory.len(), 301);
        assert!((run.trajectory.len()..run.trajectory.len() + 2).contains(&expected_samples(&s)));
        let tiny = RunSettings {
            record_interval: 1e-9,
            ..s
        };
        assert_eq!(expected_samples(&tiny), MAX_RESERVED_ROWS);
        for (t_end, record_interval) in [
            (f64::NAN, 0.01),
            (3.0, f64::NAN),
            (-1.0, 0.01),
            (3.0, 0.0),
            (f64::INFINITY, 0.01),
        ] {
            let bad = RunSettings {
                t_end,
                record_interval,
                ..s
            };
            assert_eq!(
                expected_samples(&bad),
                0,
                "t_end {t_end}, interval {record_interval}"
            );
        }
    }

    #[test]
    fn a_weak_actuator_leaves_the_funnel_and_the_samples_are_kept() {
        // Saturated at ±1 the actuator cannot hold the link against gravity (MGq = 10).
        let mut cl = ClosedLoop::new(
            OneLinkManipulator::paper(),
            ProposedController::paper(15.0).unwrap(),
            Sinusoid::new(1.0, 1.0),
            Sinusoid::new(3.0, 2.0 * std::f64::consts::PI),
            AnyActuator::Saturation(Saturation::new(-1.0, 1.0).unwrap()),
        )
        .unwrap();
        let run = simulate(&mut cl, &INITIAL_STATE, &paper::default_settings()).unwrap();
        let err = run.outcome.clone().unwrap_err();
        let SimError::Core(CoreError::FunnelViolated {
            t,
            error,
            lower,
            upper,
            ..
        }) = err
        else {
            panic!("expected a funnel violation, got {err:?}");
        };
        assert!(t > 0.0 && t < 30.0);
        assert!(!(error > lower && error < upper));
        let tr = &run.trajectory;
        assert!(tr.len() > 1);
        // The last row is the last accepted step, within one step (RK4, dt = 1e-4) of the
        // violation, off the 0.01 s grid, with e at its bound to within that step.
        let last = tr.len() - 1;
        assert!(t - tr.t()[last] <= 1e-4 && tr.t()[last] > tr.t()[last - 1] + 1e-3);
        let (e, lo, up) = (
            tr.column("e").unwrap(),
            tr.column("lower").unwrap(),
            tr.column("upper").unwrap(),
        );
        let d = (e[last] - lo[last]).min(up[last] - e[last]);
        assert!(d.abs() < 1e-4, "distance at the last row {d}");
        assert!(run.stats.steps > 0, "the work done is counted");
        let v = run.verdict();
        assert_eq!(v.outcome, Outcome::Stopped);
        assert_eq!(
            (v.stage, v.funnel_left_at, v.ended_at),
            (Some(1), Some(t), Some(t))
        );
        assert!(v.violation.unwrap().distance() <= 0.0);
        for name in tr.names() {
            assert!(
                tr.column(name).unwrap().iter().all(|v| v.is_finite()),
                "{name}"
            );
        }
    }

    #[test]
    fn a_non_finite_plant_stops_the_run_naming_the_state() {
        let plant = IntegratorChain::new(2, |t, x| if t > 1.0 { f64::NAN } else { -x[1] });
        let mut cl = ClosedLoop::new(
            plant,
            ProposedController::paper(15.0).unwrap(),
            Sinusoid::new(1.0, 1.0),
            NoDisturbance,
            AnyActuator::Ideal,
        )
        .unwrap();
        let run = simulate(&mut cl, &INITIAL_STATE, &short()).unwrap();
        match run.outcome {
            Err(SimError::NonFiniteState { t, ref name, .. }) => {
                assert!(t > 1.0 && t < 1.0 + 1e-4, "t = {t}");
                assert_eq!(name, "f");
            }
            ref other => panic!("expected NonFiniteState, got {other:?}"),
        }
        assert!(run.trajectory.t().last().unwrap() <= &1.0);
    }

    /// An unstable chain $\ddot\xi = 4\xi_1$ that a PID with a weak actuator (±0.5) cannot
    /// hold: the error grows as $e^{2t}$ and the law runs on, as a law without a funnel does.
    fn runaway() -> ClosedLoop<IntegratorChain, PidController<f64>, Sinusoid, NoDisturbance> {
        let paper = PaperCase::Proposed.closed_loop();
        let funnel = *paper.controller.funnel();
        ClosedLoop::new(
            IntegratorChain::new(2, |_, x| 4.0 * x[0]),
            PidController::new(2, 1.0, 0.0, 1.0, 10.0, 1.0, None, funnel, 5.0).unwrap(),
            Sinusoid::new(0.0, 1.0),
            NoDisturbance,
            AnyActuator::Saturation(Saturation::new(-0.5, 0.5).unwrap()),
        )
        .unwrap()
    }

    #[test]
    fn a_run_that_passes_its_divergence_bound_stops_there_as_diverged() {
        let s = RunSettings {
            t_end: 30.0,
            divergence_bound: 1e6,
            ..paper::default_settings()
        };
        let run = simulate(&mut runaway(), &[1.0, 0.0], &s).unwrap();
        let Err(SimError::Diverged {
            t,
            ref name,
            value,
            bound,
        }) = run.outcome
        else {
            panic!("expected Diverged, got {:?}", run.outcome);
        };
        // x1 ≈ cosh(2t) would pass 1e6 near t = ln(2e6)/2 = 7.25 s; the law's command
        // μ = −(k_p e + k_d ė) ≈ −3 x1 (ė ≈ 2 x1) passes it first, near 6.7 s.
        assert!((6.5..7.25).contains(&t), "t = {t}, {name} = {value}");
        assert_eq!((name.as_str(), bound), ("mu", 1e6));
        assert!(value.abs() > 1e6 && value.abs() < 1.1e6, "{value}");
        // The row that passed is kept, as the run's last.
        assert_eq!(run.trajectory.t().last(), Some(&t));
        let verdict = run.verdict();
        assert_eq!(verdict.outcome, Outcome::Failed);
        assert!(verdict.diverged && verdict.describe().ends_with("(diverged)"));
        let message = run.outcome.unwrap_err().to_string();
        assert!(
            message.starts_with("diverged at t = 6.")
                && message.contains("mu = -1.0188e6 passed the divergence bound ±1e6"),
            "{message}"
        );
        // Without a bound the same loop runs on, to numbers that mean nothing.
        let unbounded = RunSettings {
            divergence_bound: f64::INFINITY,
            ..s
        };
        let run = simulate(&mut runaway(), &[1.0, 0.0], &unbounded).unwrap();
        assert!(run.outcome.is_ok());
        assert!(run.trajectory.column("x1").unwrap().last().unwrap().abs() > 1e20);
    }

    #[test]
    fn a_divergence_bound_must_be_positive() {
        for bad in [0.0, -1.0, f64::NAN] {
            let s = RunSettings {
                divergence_bound: bad,
                ..short()
            };
            let err = simulate(&mut runaway(), &[1.0, 0.0], &s).unwrap_err();
            assert!(
                matches!(
                    err,
                    SimError::InvalidSetting {
                        name: "divergence_bound",
                        ..
                    }
                ),
                "{bad}: {err:?}"
            );
        }
    }

    #[test]
    fn a_stop_cuts_a_run_between_sparse_samples() {
        // One recorded interval over the whole run: a stop looked at only when a sample is due
        // would let it run to the end.
        let stop = Stop {
            deadline: Some(std::time::Instant::now()),
            cancel: None,
        };
        for method in [Method::Rk4 { dt: 1e-4 }, Method::Dopri5(Default::default())] {
            let s = RunSettings {
                method,
                record_interval: 30.0,
                ..paper::default_settings()
            };
            let run = simulate_until(
                &mut PaperCase::Proposed.closed_loop(),
                &INITIAL_STATE,
                &s,
                &stop,
            )
            .unwrap();
            match run.outcome {
                Err(SimError::Interrupted { t, why }) => {
                    assert!(t < 0.1, "{method:?}: cut at t = {t}");
                    assert_eq!(why, "over its time limit");
                }
                ref other => panic!("{method:?}: expected Interrupted, got {other:?}"),
            }
        }
    }

    #[test]
    fn state_names_follow_the_controller_layout() {
        let cl = PaperCase::Proposed.closed_loop();
        let names: Vec<String> = (0..5).map(|i| cl.state_name(i)).collect();
        assert_eq!(names, ["x1", "x2", "zeta1", "w", "theta1"]);
        let cl = PaperCase::Qiu.closed_loop();
        assert_eq!(cl.state_name(3), "kappa");
        assert_eq!(cl.state_name(14), "theta11");
    }

    /// The paper's laws record the columns they always have, by name and in order.
    #[test]
    fn the_paper_cases_record_their_columns() {
        let names = |case: PaperCase| {
            let mut cl = case.closed_loop();
            let y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
            let first = cl.signals(0.0, &y).unwrap();
            column_names(&cl.controller, &first).join(",")
        };
        let every_law = "t,x1,x2,yd,e,lower,upper,mu,u,fbar,fhat,yd_dot,nu,f,d";
        assert_eq!(
            names(PaperCase::Proposed),
            format!("{every_law},s1,s2,alpha2,sigma")
        );
        assert_eq!(
            names(PaperCase::Qiu),
            format!("{every_law},s1,s2,alpha2,dhat")
        );
    }

    /// No law names a term as another term or as a column every law has, for n = 1..4.
    #[test]
    fn every_kind_names_each_column_once() {
        let funnel = *ProposedController::paper(15.0).unwrap().funnel();
        let first = Signals {
            t: 0.0,
            reference: Reference::new(0.0, 0.0),
            control: ControlOutput {
                fhat: Some(0.0),
                ..ControlOutput::default()
            },
            u: 0.0,
            f: Some(0.0),
            d: 0.0,
            fbar: Some(0.0),
        };
        let mut kinds_seen = Vec::new();
        for n in 1..=4 {
            let (ones, stages) = (vec![1.0; n], vec![1.0; n - 1]);
            let mut laws: Vec<AnyController<f64>> = vec![
                LowComplexityController::new(&ones, &stages, &stages, &stages, funnel, 5.0)
                    .unwrap()
                    .into(),
                FunnelController::new(1.0, &stages, &stages, &stages, funnel, 5.0)
                    .unwrap()
                    .into(),
                AdrcController::new(n, 1.0, 5.0, funnel, 5.0)
                    .unwrap()
                    .into(),
                SlidingModeController::new(n, 1.0, 1.0, 0.1, funnel, 5.0)
                    .unwrap()
                    .into(),
                SuperTwistingController::new(n, 1.0, 1.0, 1.0, funnel, 5.0)
                    .unwrap()
                    .into(),
                PidController::new(n, 1.0, 1.0, 1.0, 10.0, 1.0, None, funnel, 5.0)
                    .unwrap()
                    .into(),
                BarrierLyapunovController::new(&ones, 2, 1.0, 0.1, funnel, 5.0)
                    .unwrap()
                    .into(),
            ];
            if n >= 2 {
                let basis = GaussianBasis::paper(n, RuleBase::Paired).unwrap();
                let observer = FixedTimeObserver::new(5.0, 5.0, 0.9, 1.1, 0.5, basis).unwrap();
                let proposed =
                    ProposedController::new(&ones, &stages, funnel, observer, 5.0, 0.0).unwrap();
                laws.push(proposed.into());
            }
            if n == 2 {
                laws.push(QiuController::paper(10.0).unwrap().into());
            }
            for c in laws {
                let names = column_names(&c, &first);
                assert_eq!(names.len(), 13 + n + c.term_count(), "{} n = {n}", c.kind());
                for (i, name) in names.iter().enumerate() {
                    assert!(
                        !names[..i].contains(name),
                        "{} n = {n}: {name} twice",
                        c.kind()
                    );
                }
                kinds_seen.push(c.kind());
            }
        }
        assert!(KINDS.iter().all(|k| kinds_seen.contains(k)));
    }

    #[test]
    fn orders_must_match() {
        let plant = IntegratorChain::new(3, |_, _| 0.0);
        let r = ClosedLoop::new(
            plant,
            QiuController::paper(10.0).unwrap(),
            Sinusoid::new(1.0, 1.0),
            NoDisturbance,
            AnyActuator::Ideal,
        );
        assert!(r.is_err());
    }

    #[test]
    fn fbar_is_f_plus_dead_zone_error_plus_d() {
        let mut cl = PaperCase::Proposed.closed_loop();
        let y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
        let s = cl.signals(0.37, &y).unwrap();
        let AnyActuator::DeadZone(dz) = cl.actuator else {
            panic!("paper uses a dead-zone")
        };
        let (u, delta) = dz.decompose(s.control.mu);
        assert_eq!(s.u, u);
        assert!((s.fbar.unwrap() - (s.f.unwrap() + delta + s.d)).abs() < 1e-12);
    }
}
