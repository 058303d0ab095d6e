//! Sampled-data simulation: the controller at a fixed rate with zero-order hold, reading
//! noisy sensors, as an embedded implementation runs it.
//!
//! At the sample instants $t_k = t_0 + k T_s$, $T_s = 1/f_s$, the controller sees the
//! measurement $\tilde\xi_k = \xi(t_k) + \eta_k$ with white Gaussian noise
//! $\eta_{k,i} \sim \mathcal N(0, \varsigma_i^2)$, computes $\mu_k$ and $\dot z_k$ from
//! [`Controller::step`] and advances its state by forward Euler; the plant (2.1) runs in
//! continuous time on the held input:
//! $$(\mu_k, \dot z_k) = \kappa(t_k, \tilde\xi_k, \xi_d(t_k), \dot\xi_d(t_k), z_k),\qquad
//! z_{k+1} = z_k + T_s \dot z_k,$$
//! $$\dot\xi_i = \xi_{i+1},\quad \dot\xi_n = f(t, \xi) + u_\mu(\mu_k) + d(t, \xi)
//! \qquad t \in [t_k, t_{k+1}).$$
//! $z_0$ comes from [`Controller::initial_state`] at $(t_0, \tilde\xi_0)$. As
//! $T_s \to 0$ with $\varsigma = 0$ the run approaches [`closed_loop::simulate`]'s, with an
//! error of order $T_s$ (Euler and the hold are both first order).
//!
//! | symbol | field | meaning |
//! |---|---|---|
//! | $f_s$, $T_s = 1/f_s$ | [`SampledSettings::rate_hz`] | controller rate |
//! | $\varsigma_i$ | [`SampledSettings::noise_std`]`[i-1]` | noise standard deviation on $\xi_i$ |
//! | — | [`SampledSettings::seed`] | seed of the noise (ChaCha8) |
//!
//! [`closed_loop::simulate`]: crate::closed_loop::simulate

use crate::closed_loop::{
    self, column_names, push_bounded, ClosedLoop, Run, RunSettings, Signals, Stop,
};
use crate::error::check_terms;
use crate::integrate::{
    check_finite, invalid, positive, rename_state, whole_multiple, Advance, Dopri5, Euler,
    FixedGrid, Method, OdeSystem, Rk4, MAX_COUNT, MULTIPLE_TOL,
};
use crate::plant::Dynamics;
use crate::record::Trajectory;
use crate::signal::{Disturbance, ReferenceSignal};
use crate::stop::StopPoll;
use crate::SimError;
use ppctl_core::actuator::Actuator;
use ppctl_core::controller::Controller;
use ppctl_core::CoreError;
use sensor::Sensor;

mod sensor;

/// How the controller is sampled and what its sensors add.
///
/// | symbol | field |
/// |---|---|
/// | $f_s = 1/T_s$ | `rate_hz` |
/// | $\varsigma_1, \dots, \varsigma_n$ | `noise_std` |
#[derive(Debug, Clone, PartialEq)]
pub struct SampledSettings {
    /// Controller rate $f_s$ in Hz; the sampling interval is $T_s = 1/f_s$.
    pub rate_hz: f64,
    /// Standard deviation $\varsigma_i$ of the additive white Gaussian noise on each measured
    /// $\xi_i$: one entry per plant state, or empty for exact measurements. A zero entry adds
    /// nothing to that state.
    pub noise_std: Vec<f64>,
    /// Seed of the noise generator: the same seed gives a bit-identical run.
    pub seed: u64,
}

impl SampledSettings {
    /// Exact measurements at `rate_hz`.
    pub fn noiseless(rate_hz: f64) -> Self {
        Self {
            rate_hz,
            noise_std: Vec::new(),
            seed: 0,
        }
    }

    /// The sampling interval $T_s = 1/f_s$.
    pub fn period(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// The columns [`simulate_sampled`] records for `controller`'s loop, of order $n$: those of
/// [`column_names`], then `x1_meas … xn_meas`.
pub fn sampled_column_names<C: Controller<f64>>(controller: &C, first: &Signals) -> Vec<String> {
    let n = controller.order();
    let mut names = column_names(controller, first);
    names.extend((1..=n).map(|i| format!("x{i}_meas")));
    names
}

/// Runs the loop as a sampled-data system at `sampled.rate_hz` from the plant state `x0`.
///
/// Each sample instant $t_k = t_0 + k T_s$ (see the [module docs](self)): measure
/// $\tilde\xi_k$, call [`Controller::step`] with $T_s$ on it, hold $\mu_k$ and integrate only
/// the plant's $n$ states over $[t_k, t_{k+1}]$ with `settings.method` (Euler and RK4 take
/// $T_s/dt$ equal steps; Dormand–Prince integrates each hold interval on its own, landing on
/// $t_{k+1}$). The run ends at the last sample instant not after `t_end`.
///
/// **Recorded** every `record_interval` at a sample instant: the columns of
/// [`sampled_column_names`]. `x1…xn`, `e` $= \xi_1 - \xi_d$, `f`, `d` and `fbar`
/// $= f + d + u_\mu - m\mu$ use the true state; `mu`, `u` are the held values; `nu`, `fhat`
/// and the law's terms (`s…`, `alpha…`, `sigma`, …) are what the controller computed from
/// the measurement, which is recorded as `x1_meas…xn_meas`.
///
/// **Noise**: a [`ChaCha8Rng`](rand_chacha::ChaCha8Rng) seeded with `seed` draws, at every sample, one
/// $\mathcal N(0, \varsigma_i^2)$ value per state in order $i = 1 \dots n$ (also for a zero
/// $\varsigma_i$, whose draw is discarded, so the noise on one state does not depend on the
/// others' settings).
///
/// **Errors**: settings are checked first and a bad one is [`SimError::InvalidSetting`]
/// naming it: `t0`, `t_end`, `rate_hz` (finite, $> 0$, $T_s \le t_{end} - t_0$),
/// `record_interval` (a whole multiple of $T_s$ within $10^{-9}$ relative), `noise_std`
/// (length $0$ or $n$, entries finite and $\ge 0$), `dt` (must divide $T_s$ within
/// $10^{-9}$ relative) or a [`Dopri5Settings`](crate::integrate::Dopri5Settings) field. A failure at $t_0$ (the measured
/// $e(0)$ outside the funnel, …) is `Err`. A later failure — the measured error leaving the
/// funnel, a non-finite value, an integrator giving up (`max_steps` counts the whole run) —
/// returns `Ok(Run)` with the error in [`Run::outcome`] and the samples recorded until
/// then, the last of them at the instant the controller refused (its true state, the funnel
/// there, and $\mu$, $u$ and the law's columns held from the sample before); a non-finite state is named by [`ClosedLoop::state_name`], and no recorded value is
/// NaN or infinite. [`Run::stats`] counts the plant integrator's work, until the failure for a run that failed.
///
/// All buffers are allocated before the first sample; the sample loop allocates only to
/// record (the trajectory's columns grow) and to name an error.
pub fn simulate_sampled<P, C, R, D>(
    cl: &mut ClosedLoop<P, C, R, D>,
    x0: &[f64],
    settings: &RunSettings,
    sampled: &SampledSettings,
) -> Result<Run, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    simulate_sampled_until(cl, x0, settings, sampled, &Stop::never())
}

/// As [`simulate_sampled`], ending early with [`SimError::Interrupted`] in [`Run::outcome`]
/// when `stop` asks (looked at every [`POLL_STEPS`](crate::POLL_STEPS) samples or plant
/// steps).
pub fn simulate_sampled_until<P, C, R, D>(
    cl: &mut ClosedLoop<P, C, R, D>,
    x0: &[f64],
    settings: &RunSettings,
    sampled: &SampledSettings,
    stop: &Stop,
) -> Result<Run, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    settings.validate()?;
    let bound = settings.divergence_bound;
    let n = cl.order();
    let schedule = Schedule::new(settings, sampled, n)?;
    let ts = schedule.ts;
    match settings.method {
        Method::Euler { dt } => {
            let hold = FixedGrid::new(Euler::new(n), hold_step(dt, ts)?);
            run(cl, x0, &schedule, sampled, hold, stop, bound)
        }
        Method::Rk4 { dt } => {
            let hold = FixedGrid::new(Rk4::new(n), hold_step(dt, ts)?);
            run(cl, x0, &schedule, sampled, hold, stop, bound)
        }
        Method::Dopri5(s) => run(cl, x0, &schedule, sampled, Dopri5::new(n, s)?, stop, bound),
    }
}

/// Checks that `dt` divides $T_s$; the step is then $T_s$ / steps exactly.
fn hold_step(dt: f64, ts: f64) -> Result<f64, SimError> {
    positive("dt", dt)?;
    let steps = whole_multiple(ts, dt).ok_or(invalid(
        "dt",
        dt,
        "must divide the sampling interval 1/rate_hz",
    ))?;
    Ok(ts / steps as f64)
}

/// The validated timing of a sampled run.
#[derive(Debug, Clone, Copy)]
struct Schedule {
    t0: f64,
    /// $T_s$.
    ts: f64,
    /// Index of the last sample instant, $t_K \le t_{end}$.
    last: u64,
    /// Samples per recorded row.
    per_record: u64,
}

impl Schedule {
    fn new(settings: &RunSettings, sampled: &SampledSettings, n: usize) -> Result<Self, SimError> {
        let RunSettings {
            t0,
            t_end,
            record_interval,
            ..
        } = *settings;
        if !t0.is_finite() {
            return Err(invalid("t0", t0, "must be finite"));
        }
        if !(t_end.is_finite() && t_end > t0) {
            return Err(invalid("t_end", t_end, "must be finite and > t0"));
        }
        let rate = sampled.rate_hz;
        if !(rate.is_finite() && rate > 0.0) {
            return Err(invalid("rate_hz", rate, "must be finite and > 0"));
        }
        let ts = sampled.period();
        let intervals = ((t_end - t0) / ts + MULTIPLE_TOL).floor();
        if intervals < 1.0 {
            return Err(invalid(
                "rate_hz",
                rate,
                "the sampling interval 1/rate_hz must not exceed t_end - t0",
            ));
        }
        if intervals > MAX_COUNT {
            return Err(invalid("rate_hz", rate, "too high: more than 2^53 samples"));
        }
        if !(record_interval.is_finite() && record_interval > 0.0) {
            return Err(invalid(
                "record_interval",
                record_interval,
                "must be finite and > 0",
            ));
        }
        let per_record = whole_multiple(record_interval, ts).ok_or(invalid(
            "record_interval",
            record_interval,
            "must be a whole multiple of 1/rate_hz",
        ))?;
        if !(sampled.noise_std.is_empty() || sampled.noise_std.len() == n) {
            return Err(invalid(
                "noise_std",
                sampled.noise_std.len() as f64,
                "length must be 0 or the plant order",
            ));
        }
        if let Some(&s) = sampled
            .noise_std
            .iter()
            .find(|s| !(s.is_finite() && **s >= 0.0))
        {
            return Err(invalid("noise_std", s, "entries must be finite and >= 0"));
        }
        Ok(Self {
            t0,
            ts,
            last: intervals as u64,
            per_record,
        })
    }

    /// $t_k = t_0 + k T_s$ from the integer counter, so the instants do not drift.
    fn time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.ts
    }
}

/// The plant's $n$ states under a held actuator output: $\dot\xi = F(t, \xi, u, d(t, \xi))$
/// ([`Dynamics::derivatives`]; for the chain, $\dot\xi_n = f + u + d$).
struct HeldPlant<'a, P, D> {
    plant: &'a mut P,
    disturbance: &'a D,
    u: f64,
}

impl<P: Dynamics, D: Disturbance> OdeSystem for HeldPlant<'_, P, D> {
    fn dim(&self) -> usize {
        self.plant.order()
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), SimError> {
        let d = self.disturbance.value(t, x);
        self.plant.derivatives(t, x, self.u, d, dx)
    }
}

/// Work buffers of the sample loop, allocated once.
struct Buffers {
    x: Vec<f64>,
    x_meas: Vec<f64>,
    z: Vec<f64>,
    rate: Vec<f64>,
    row: Vec<f64>,
}

/// One sample instant: the controller's step on the measurement, the held input's
/// consequences on the true state, for recording.
fn sample<P, C, R, D>(
    cl: &ClosedLoop<P, C, R, D>,
    t: f64,
    ts: f64,
    b: &mut Buffers,
) -> Result<Signals, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    let reference = cl.reference_at(t);
    let mut control = cl
        .controller
        .step(t, &b.x_meas, reference, &mut b.z, &mut b.rate, ts)?;
    let u = cl.actuator.output(control.mu);
    let (f, d) = plant_terms(cl, t, &b.x)?;
    check_terms(t, [("u", u)])?;
    // The recorded error is the true one; the controller's own lives on in nu and s1.
    control.error.e = b.x[0] - reference.yd;
    Ok(Signals {
        t,
        reference,
        control,
        u,
        f,
        d,
        fbar: f.map(|f| f + d + u - cl.controller.slope() * control.mu),
    })
}

/// $f$ (where the plant knows it) and $d$ at $(t, \xi)$, refusing a non-finite one by name.
fn plant_terms<P, C, R, D>(
    cl: &ClosedLoop<P, C, R, D>,
    t: f64,
    x: &[f64],
) -> Result<(Option<f64>, f64), SimError>
where
    P: Dynamics,
    D: Disturbance,
{
    let f = cl.plant.known_drift(t, x);
    let d = cl.disturbance.value(t, x);
    if let Some(f) = f {
        check_terms(t, [("f", f)])?;
    }
    check_terms(t, [("d", d)])?;
    Ok((f, d))
}

/// One recorded row: [`column_names`]'s layout with the true state and the law's first `terms`
/// terms, then the measurement.
fn row(n: usize, terms: usize, x: &[f64], x_meas: &[f64], s: &Signals, out: &mut Vec<f64>) {
    closed_loop::row(n, terms, x, s, out);
    out.extend_from_slice(x_meas);
}

/// Appends the row for `s`, refusing (by column name) any non-finite value, and stops past the
/// divergence `bound` ([`push_bounded`]).
fn record(
    n: usize,
    terms: usize,
    s: &Signals,
    b: &mut Buffers,
    trajectory: &mut Trajectory,
    bound: f64,
) -> Result<(), SimError> {
    row(n, terms, &b.x, &b.x_meas, s, &mut b.row);
    push_bounded(trajectory, s.t, &b.row, n, bound)
}

/// The sample loop with a chosen integrator for the plant between samples.
fn run<P, C, R, D, H>(
    cl: &mut ClosedLoop<P, C, R, D>,
    x0: &[f64],
    schedule: &Schedule,
    sampled: &SampledSettings,
    mut hold: H,
    stop: &Stop,
    bound: f64,
) -> Result<Run, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
    H: Advance,
{
    let n = cl.order();
    if x0.len() != n {
        return Err(CoreError::DimensionMismatch {
            what: "initial plant state",
            expected: n,
            found: x0.len(),
        }
        .into());
    }
    let plant_name = |i: usize| format!("x{}", i + 1);
    check_finite(schedule.t0, x0).map_err(|e| rename_state(e, plant_name))?;
    let mut sensor = Sensor::new(sampled)?;
    let state_len = cl.controller.state_len();
    let mut b = Buffers {
        x: x0.to_vec(),
        x_meas: vec![0.0; n],
        z: vec![0.0; state_len],
        rate: vec![0.0; state_len],
        row: Vec::new(),
    };
    let t0 = schedule.t0;
    sensor.measure(&b.x, &mut b.x_meas);
    let r0 = cl.reference_at(t0);
    cl.controller.initial_state(t0, &b.x_meas, r0, &mut b.z)?;
    let first = sample(cl, t0, schedule.ts, &mut b)?;
    let mut trajectory = Trajectory::new(sampled_column_names(&cl.controller, &first));
    let terms = cl.controller.term_count();
    b.row.reserve(trajectory.names().len());

    let mut signals = first;
    let mut poll = StopPoll::new(stop);
    let outcome = (|| {
        let mut k = 0;
        loop {
            if k > 0 {
                poll.tick(schedule.time(k))?;
            }
            if k % schedule.per_record == 0 {
                record(n, terms, &signals, &mut b, &mut trajectory, bound)?;
            }
            if k == schedule.last {
                return Ok(());
            }
            let (t_k, t_next) = (schedule.time(k), schedule.time(k + 1));
            if let Some(i) = b.z.iter().position(|v| !v.is_finite()) {
                return Err(SimError::NonFiniteState {
                    t: t_next,
                    name: cl.state_name(n + i),
                    value: b.z[i],
                });
            }
            if cl.plant.steps_itself() {
                // A co-simulation model: u and d(t_k) held over its own step.
                let d = cl.disturbance.value(t_k, &b.x);
                cl.plant.advance(t_k, schedule.ts, &mut b.x, signals.u, d)?;
            } else {
                let mut plant = HeldPlant {
                    plant: &mut cl.plant,
                    disturbance: &cl.disturbance,
                    u: signals.u,
                };
                // The input jumped at t_k: what the integrator kept was computed with the old one.
                hold.restart();
                hold.advance_to(&mut plant, t_k, &mut b.x, t_next, |_, _, t, _| poll.tick(t))
                    .map_err(|e| rename_state(e, plant_name))?;
            }
            k += 1;
            sensor.measure(&b.x, &mut b.x_meas);
            signals = match sample(cl, t_next, schedule.ts, &mut b) {
                Ok(s) => s,
                Err(e) => {
                    // The instant the controller refused is the run's last row.
                    let _ = held(cl, t_next, &b.x, &signals)
                        .and_then(|s| record(n, terms, &s, &mut b, &mut trajectory, bound));
                    return Err(e);
                }
            };
        }
    })();
    Ok(Run {
        trajectory,
        outcome,
        stats: hold.stats(),
    })
}

/// The signals at a sample instant where the controller computed nothing (it refused the
/// measurement): the true state's error, the funnel and the plant's terms at `t`; $\mu$, $u$
/// and the law's own columns held from the sample before, as the hold leaves them.
fn held<P, C, R, D>(
    cl: &ClosedLoop<P, C, R, D>,
    t: f64,
    x: &[f64],
    before: &Signals,
) -> Result<Signals, SimError>
where
    P: Dynamics,
    C: Controller<f64>,
    R: ReferenceSignal,
    D: Disturbance,
{
    use ppctl_core::funnel::ErrorTransform;
    let reference = cl.reference_at(t);
    let (lower, upper) = cl.controller.funnel().bounds_derivative(t, 0);
    let e = x[0] - reference.yd;
    let mut control = before.control;
    control.error.e = e;
    control.error.lower = lower;
    control.error.upper = upper;
    control.error.nu = (e - lower) / (upper - lower);
    let (f, d) = plant_terms(cl, t, x)?;
    Ok(Signals {
        t,
        reference,
        control,
        u: before.u,
        f,
        d,
        fbar: f.map(|f| f + d + before.u - cl.controller.slope() * control.mu),
    })
}

#[cfg(test)]
mod tests;
