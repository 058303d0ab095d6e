//! The closed loop as one ODE — plant (2.1), actuator, reference, disturbance and controller
//! state integrated together — and the runner that records it.
//!
//! With $y = [\xi_1, \dots, \xi_n, z]$ ($z$ the controller's internal state):
//! $$\dot\xi_i = \xi_{i+1},\quad \dot\xi_n = f(t,\xi) + u_\mu(\mu) + d(t,\xi),\quad \dot z = Z(t, \xi, \xi_d, \dot\xi_d, z)$$
//! where $\mu$ and $Z$ come from [`Controller::evaluate`].

use crate::integrate::{integrate, IntegrationStats, Method, OdeSystem};
use crate::plant::Plant;
use crate::record::Trajectory;
use crate::signal::{Disturbance, ReferenceSignal};
use crate::SimError;
use ppctl_core::actuator::{Actuator, AnyActuator};
use ppctl_core::controller::{ControlOutput, Controller, Reference};
use ppctl_core::CoreError;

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
    /// Plant drift $f(t, \xi)$.
    pub f: f64,
    /// Disturbance $d(t, \xi)$.
    pub d: f64,
    /// The mixed disturbance as the controller sees it, $\bar f = \dot\xi_n - m\mu = f + \Delta\mu + d$ (2.5).
    pub fbar: f64,
}

/// Plant, controller, reference, disturbance and actuator wired together.
///
/// The loop remembers what depends on $t$ alone — $\xi_d$, $\dot\xi_d$, and $d$ when
/// [`Disturbance::depends_on_state`] is false — at the last two times it was evaluated, so
/// each is computed once per distinct time: RK4's two middle stages share $t + h/2$, a fixed
/// step ends exactly where the next begins ([`integrate`]), Dormand–Prince's last two stages
/// share $t + h$ and its first reuses the last.
/// [`simulate`] starts every run with [`forget_time_signals`](Self::forget_time_signals); call
/// it yourself after replacing `reference` or `disturbance` between runs of your own.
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
    scratch: Vec<f64>,
    memo: [AtTime; 2],
    /// Slot of `memo` to overwrite next.
    memo_next: usize,
    /// `disturbance.depends_on_state()`, read once.
    d_on_state: bool,
}

/// The time-only signals of the loop at one time.
#[derive(Debug, Clone, Copy)]
struct AtTime {
    t: f64,
    reference: Reference<f64>,
    /// $d(t)$, when it does not depend on the state.
    d: f64,
}

/// Never matches a time (NaN compares unequal to everything).
const NO_TIME: AtTime = AtTime {
    t: f64::NAN,
    reference: Reference {
        yd: f64::NAN,
        yd_dot: f64::NAN,
    },
    d: f64::NAN,
};

impl<P, C, R, D> ClosedLoop<P, C, R, D>
where
    P: Plant,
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
        let d_on_state = disturbance.depends_on_state();
        Ok(Self {
            plant,
            controller,
            reference,
            disturbance,
            actuator,
            order,
            scratch,
            memo: [NO_TIME; 2],
            memo_next: 0,
            d_on_state,
        })
    }

    /// Forgets the remembered reference and disturbance values (and re-reads
    /// [`Disturbance::depends_on_state`]): needed only after changing `reference` or
    /// `disturbance` in place.
    pub fn forget_time_signals(&mut self) {
        self.memo = [NO_TIME; 2];
        self.d_on_state = self.disturbance.depends_on_state();
    }

    /// $\xi_d$, $\dot\xi_d$ and $d$ at $(t, x)$, from memory when $t$ is one of the last two
    /// times and $d$ depends on $t$ alone.
    #[inline(always)]
    fn time_signals(&mut self, t: f64, x: &[f64]) -> (Reference<f64>, f64) {
        let at = match self.memo.iter().find(|m| m.t == t) {
            Some(m) => *m,
            None => self.remember_time(t, x),
        };
        let d = if self.d_on_state {
            self.disturbance.value(t, x)
        } else {
            at.d
        };
        (at.reference, d)
    }

    /// The time-only signals at a time not in memory, which replace the older of the two
    /// remembered. Out of line: the lookup before it is inlined into every stage of a step.
    #[inline(never)]
    fn remember_time(&mut self, t: f64, x: &[f64]) -> AtTime {
        let at = AtTime {
            t,
            reference: self.reference.reference(t),
            d: if self.d_on_state {
                f64::NAN
            } else {
                self.disturbance.value(t, x)
            },
        };
        self.memo[self.memo_next] = at;
        self.memo_next ^= 1;
        at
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
        let r = self.reference.reference(t0);
        self.controller
            .initial_state(t0, x0, r, &mut y[self.order..])?;
        Ok(y)
    }

    /// Name of closed-loop state entry `i`: `x1…xn`, then the controller's (`zeta1`, `w`, `theta3`, …).
    pub fn state_name(&self, i: usize) -> String {
        if i < self.order {
            format!("x{}", i + 1)
        } else {
            match self.controller.state_label(i - self.order) {
                (sym, Some(k)) => format!("{sym}{k}"),
                (sym, None) => sym.to_string(),
            }
        }
    }

    /// Names the first non-finite of $f$, $d$, $u_\mu$ before its NaN spreads into the state.
    #[inline]
    fn check_terms(t: f64, f: f64, d: f64, u: f64) -> Result<(), SimError> {
        if (f + d + u).is_finite() {
            return Ok(());
        }
        check_terms_slow(t, f, d, u)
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
        let f = self.plant.drift(t, x);
        Self::check_terms(t, f, d, u)?;
        Ok(Signals {
            t,
            reference,
            control,
            u,
            f,
            d,
            fbar: f + d + u - self.controller.slope() * control.mu,
        })
    }
}

/// [`SimError::NonFiniteState`] for the first non-finite of `f`, `d`, `u`, if any.
#[cold]
fn check_terms_slow(t: f64, f: f64, d: f64, u: f64) -> Result<(), SimError> {
    for (name, value) in [("f", f), ("d", d), ("u", u)] {
        if !value.is_finite() {
            return Err(SimError::NonFiniteState {
                t,
                name: name.into(),
                value,
            });
        }
    }
    Ok(())
}

impl<P, C, R, D> OdeSystem for ClosedLoop<P, C, R, D>
where
    P: Plant,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    fn dim(&self) -> usize {
        self.order + self.controller.state_len()
    }

    /// Always inlined, into every stage of RK4 (in each of its copies by state length,
    /// `integrate/const_len.rs`) and Euler; Dormand–Prince calls it through a function of its
    /// own. Called out of line, each evaluation paid for its prologue, its arguments and
    /// the spills around it, and LLVM left the manipulator's drift and the step's finite check
    /// out of line too. Inlined, with those two as well, the paper's RK4 loop went from
    /// 1359 M to 1280 M instructions (callgrind), at the cost of a larger binary (`ppctl`'s
    /// code 3.6 MB → 4.4 MB) and a longer release build (107 s → 177 s).
    #[inline(always)]
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
        let n = self.order;
        let (x, z) = y.split_at(n);
        let (dx, dz) = dy.split_at_mut(n);
        let (reference, d) = self.time_signals(t, x);
        let mu = self.controller.control(t, x, reference, z, dz)?;
        let u = self.actuator.output(mu);
        let f = self.plant.drift(t, x);
        Self::check_terms(t, f, d, u)?;
        // ξ̇_i = ξ_{i+1}. For the small orders element by element: a copy of unknown length is
        // a call to memcpy, which costs more than the copy.
        match (&mut dx[..n - 1], &x[1..]) {
            ([d1], [x2]) => *d1 = *x2,
            ([d1, d2], [x2, x3]) => (*d1, *d2) = (*x2, *x3),
            (dx, x) => dx.copy_from_slice(x),
        }
        dx[n - 1] = f + u + d;
        Ok(())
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
}

/// A finished (or stopped) simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Everything recorded, up to the end or to the last sample before a failure.
    pub trajectory: Trajectory,
    /// `Ok` if the run reached `t_end`; the error that stopped it otherwise.
    pub outcome: Result<(), SimError>,
    /// Integrator counts (zero if it stopped early).
    pub stats: IntegrationStats,
}

impl Run {
    /// Whether the run reached its end time.
    pub fn is_complete(&self) -> bool {
        self.outcome.is_ok()
    }
}

/// The recorded columns for a loop of order `n`. The first columns are fixed:
/// `t, x1..xn, yd, e, lower, upper, mu, u, fbar, fhat`; then `yd_dot, nu, f, d, s1..sn`,
/// `alpha2..alphan` and `sigma` (proposed) or `dhat` (Qiu).
pub fn column_names(n: usize, first: &Signals) -> Vec<String> {
    let mut names = vec!["t".to_string()];
    names.extend((1..=n).map(|i| format!("x{i}")));
    for s in [
        "yd", "e", "lower", "upper", "mu", "u", "fbar", "fhat", "yd_dot", "nu", "f", "d",
    ] {
        names.push(s.into());
    }
    names.extend((1..=n).map(|i| format!("s{i}")));
    names.extend((2..=n).map(|i| format!("alpha{i}")));
    if first.control.sigma.is_some() {
        names.push("sigma".into());
    }
    if first.control.dhat.is_some() {
        names.push("dhat".into());
    }
    names
}

/// The recorded row of [`column_names`] for state `y` (its first `n` entries) and signals `s`.
pub(crate) fn row(n: usize, y: &[f64], s: &Signals, out: &mut Vec<f64>) {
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
        s.fbar,
        c.fhat,
        s.reference.yd_dot,
        c.error.nu,
        s.f,
        s.d,
    ]);
    out.extend_from_slice(&c.s[..n]);
    out.extend_from_slice(&c.virtual_control[..n - 1]);
    out.extend(c.sigma);
    out.extend(c.dhat);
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
    P: Plant,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    let n = cl.order();
    cl.forget_time_signals();
    let y0 = cl.initial_state(settings.t0, x0)?;
    let first = cl.signals(settings.t0, &y0)?;
    let names = column_names(n, &first);
    let mut trajectory = Trajectory::new(names);
    // Room for the samples up front: the columns are not reallocated while the run records
    // (Dormand–Prince run of the paper: 64.8 M -> 64.3 M instructions).
    trajectory.reserve(expected_samples(settings));
    let mut buf = Vec::with_capacity(trajectory.names().len());
    let result = integrate(
        settings.method,
        cl,
        settings.t0,
        &y0,
        settings.t_end,
        settings.record_interval,
        |t, y, cl| {
            let s = cl.signals(t, y)?;
            row(n, y, &s, &mut buf);
            if let Some(i) = buf.iter().position(|v| !v.is_finite()) {
                return Err(SimError::NonFiniteState {
                    t,
                    name: trajectory.names()[i].clone(),
                    value: buf[i],
                });
            }
            trajectory.push(&buf);
            Ok(())
        },
    );
    let (outcome, stats) = match result {
        Ok(stats) => (Ok(()), stats),
        Err(SimError::NonFiniteState { t, name, value }) => {
            // The integrator names entries y[i]; give them the loop's own names.
            let name = name
                .strip_prefix("y[")
                .and_then(|s| s.strip_suffix(']'))
                .and_then(|i| i.parse::<usize>().ok())
                .map_or(name.clone(), |i| cl.state_name(i));
            (
                Err(SimError::NonFiniteState { t, name, value }),
                IntegrationStats::default(),
            )
        }
        Err(e) => (Err(e), IntegrationStats::default()),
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
    use ppctl_core::controller::{AnyController, ProposedController, QiuController};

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
        }) = err
        else {
            panic!("expected a funnel violation, got {err:?}");
        };
        assert!(t > 0.0 && t < 30.0);
        assert!(!(error > lower && error < upper));
        let tr = &run.trajectory;
        assert!(tr.len() > 1);
        assert!(*tr.t().last().unwrap() <= t);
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

    #[test]
    fn state_names_follow_the_controller_layout() {
        let cl = PaperCase::Proposed.closed_loop();
        let names: Vec<String> = (0..5).map(|i| cl.state_name(i)).collect();
        assert_eq!(names, ["x1", "x2", "zeta1", "w", "theta1"]);
        let cl = PaperCase::Qiu.closed_loop();
        assert_eq!(cl.state_name(3), "kappa");
        assert_eq!(cl.state_name(14), "theta11");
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

    /// The right-hand side from the parts of `cl`, without its memory of past times: the
    /// reference and the disturbance evaluated afresh.
    fn fresh_rhs<P: Plant, R: ReferenceSignal, D: Disturbance>(
        cl: &ClosedLoop<P, AnyController<f64>, R, D>,
        t: f64,
        y: &[f64],
    ) -> Vec<f64> {
        let (x, z) = y.split_at(2);
        let mut dy = vec![0.0; y.len()];
        let r = cl.reference.reference(t);
        let mu = cl.controller.control(t, x, r, z, &mut dy[2..]).unwrap();
        dy[0] = x[1];
        dy[1] = cl.plant.drift(t, x) + cl.actuator.output(mu) + cl.disturbance.value(t, x);
        dy
    }

    #[test]
    fn remembered_time_signals_give_the_fresh_right_hand_side_bit_for_bit() {
        // Times revisited in the pattern of RK4's stages and out of it, with other states at
        // a remembered time.
        for case in [PaperCase::Proposed, PaperCase::Qiu] {
            let mut cl = case.closed_loop();
            let y0 = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
            let mut dy = vec![0.0; y0.len()];
            let times = [0.0, 0.05, 0.05, 0.1, 0.1, 0.15, 0.0, 0.1, 0.2, 0.1];
            for (k, &t) in times.iter().enumerate() {
                let mut y = y0.clone();
                y[0] += 1e-3 * k as f64;
                y[1] -= 2e-3 * k as f64;
                cl.rhs(t, &y, &mut dy).unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&dy),
                    bits(&fresh_rhs(&cl, t, &y)),
                    "{case:?} at t = {t}"
                );
            }
        }
    }

    #[test]
    fn a_replaced_reference_is_seen_after_forgetting() {
        let mut cl = PaperCase::Proposed.closed_loop();
        let y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
        let mut dy = vec![0.0; y.len()];
        cl.rhs(0.1, &y, &mut dy).unwrap();
        let before = dy.clone();
        cl.reference = Sinusoid::new(0.5, 1.0);
        cl.forget_time_signals();
        cl.rhs(0.1, &y, &mut dy).unwrap();
        assert_eq!(dy, fresh_rhs(&cl, 0.1, &y));
        assert_ne!(dy, before, "the reference changed the law");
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
        assert!((s.fbar - (s.f + delta + s.d)).abs() < 1e-12);
    }
}
