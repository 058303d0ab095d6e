//! The sampled loop's tests: against the continuous loop, its schedule, its refusals.

use super::*;
use crate::closed_loop::{simulate, DEFAULT_DIVERGENCE_BOUND};
use crate::integrate::Dopri5Settings;
use crate::paper::{PaperCase, INITIAL_STATE};
use crate::plant::{IntegratorChain, OneLinkManipulator};
use crate::signal::{NoDisturbance, Sinusoid};
use crate::test_support::max_abs_diff;
use ppctl_core::actuator::AnyActuator;
use ppctl_core::controller::{AnyController, ProposedController};
use proptest::prelude::*;

/// RK4 at 10 steps per sample of a 1 kHz controller, 0–`t_end`, a row every 10 ms.
fn settings(t_end: f64) -> RunSettings {
    RunSettings {
        method: Method::Rk4 { dt: 1e-4 },
        t0: 0.0,
        t_end,
        record_interval: 0.01,
        divergence_bound: DEFAULT_DIVERGENCE_BOUND,
    }
}

fn noisy(seed: u64) -> SampledSettings {
    SampledSettings {
        rate_hz: 1000.0,
        noise_std: vec![1e-3, 1e-2],
        seed,
    }
}

fn run(settings: &RunSettings, sampled: &SampledSettings) -> Run {
    let mut cl = PaperCase::Proposed.closed_loop();
    simulate_sampled(&mut cl, &INITIAL_STATE, settings, sampled).unwrap()
}

fn bits(tr: &Trajectory) -> Vec<Vec<u64>> {
    tr.names()
        .iter()
        .map(|c| tr.column(c).unwrap().iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn records_the_loop_columns_then_the_measurement() {
    let run = run(&settings(0.5), &SampledSettings::noiseless(1000.0));
    assert!(run.is_complete(), "{:?}", run.outcome);
    let tr = &run.trajectory;
    let mut cl = PaperCase::Proposed.closed_loop();
    let y0 = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
    let first = cl.signals(0.0, &y0).unwrap();
    let mut expected = column_names(&cl.controller, &first);
    expected.extend(["x1_meas".to_string(), "x2_meas".to_string()]);
    assert_eq!(tr.names(), expected.as_slice());
    assert_eq!(tr.len(), 51);
    for (k, &t) in tr.t().iter().enumerate() {
        assert!((t - 0.01 * k as f64).abs() < 1e-12, "{k}: {t}");
    }
    // Exact measurements: the controller saw the true state.
    assert_eq!(tr.column("x1_meas"), tr.column("x1"));
    assert_eq!(tr.column("x2_meas"), tr.column("x2"));
    assert_eq!(tr.row(0).nth(1), Some(INITIAL_STATE[0]));
}

#[test]
fn e_and_fbar_come_from_the_true_state() {
    let run = run(&settings(1.0), &noisy(3));
    let tr = &run.trajectory;
    let col = |c| tr.column(c).unwrap();
    let m = PaperCase::Proposed.controller().slope();
    for i in 0..tr.len() {
        assert_eq!(col("e")[i], col("x1")[i] - col("yd")[i]);
        let fbar = col("f")[i] + col("d")[i] + col("u")[i] - m * col("mu")[i];
        assert_eq!(col("fbar")[i], fbar);
    }
    assert_ne!(col("x1_meas"), col("x1"));
}

#[test]
fn the_same_seed_repeats_bit_for_bit_and_another_differs() {
    let s = settings(2.0);
    let a = run(&s, &noisy(7));
    let b = run(&s, &noisy(7));
    assert!(a.is_complete() && b.is_complete());
    assert_eq!(bits(&a.trajectory), bits(&b.trajectory));
    let c = run(&s, &noisy(8));
    let col = |r: &Run, name| r.trajectory.column(name).unwrap().to_vec();
    assert_ne!(col(&a, "x1_meas"), col(&c, "x1_meas"));
    assert_ne!(col(&a, "x1"), col(&c, "x1"));
}

#[test]
fn zero_deviation_is_the_noiseless_run_bit_for_bit() {
    let s = settings(2.0);
    let exact = run(&s, &SampledSettings::noiseless(1000.0));
    let zero = SampledSettings {
        noise_std: vec![0.0, 0.0],
        seed: 42,
        ..noisy(0)
    };
    assert_eq!(bits(&exact.trajectory), bits(&run(&s, &zero).trajectory));
}

#[test]
fn dormand_prince_and_rk4_hold_intervals_agree() {
    let exact = SampledSettings::noiseless(1000.0);
    let rk4 = run(&settings(2.0), &exact);
    let dopri = run(
        &RunSettings {
            method: Method::Dopri5(Dopri5Settings::default()),
            ..settings(2.0)
        },
        &exact,
    );
    assert!(dopri.is_complete(), "{:?}", dopri.outcome);
    let x1 = |r: &Run| r.trajectory.column("x1").unwrap().to_vec();
    let diff = max_abs_diff(&x1(&rk4), &x1(&dopri));
    assert!(diff < 1e-9, "{diff}");
    // At least one step per hold interval, none across an input jump.
    assert!(dopri.stats.steps >= 2000, "{:?}", dopri.stats);
    assert_eq!(rk4.stats.steps, 20_000);
    assert_eq!(rk4.stats.rhs_evals, 80_000);
}

#[test]
fn a_fast_controller_approaches_the_continuous_loop() {
    let s = settings(1.0);
    let cont = simulate(&mut PaperCase::Proposed.closed_loop(), &INITIAL_STATE, &s).unwrap();
    let x1 = cont.trajectory.column("x1").unwrap();
    let err = |rate| {
        let r = run(&s, &SampledSettings::noiseless(rate));
        max_abs_diff(r.trajectory.column("x1").unwrap(), x1)
    };
    let (slow, fast) = (err(1000.0), err(10_000.0));
    assert!(fast < slow / 5.0 && fast < 1e-4, "{slow} {fast}");
}

#[test]
fn the_run_ends_at_the_last_sample_before_t_end() {
    let s = RunSettings {
        record_interval: 1e-3,
        ..settings(0.1025)
    };
    let tr = run(
        &RunSettings {
            method: Method::Euler { dt: 1e-3 },
            ..s
        },
        &SampledSettings::noiseless(1000.0),
    )
    .trajectory;
    assert_eq!(tr.len(), 103);
    assert!((tr.t().last().unwrap() - 0.102).abs() < 1e-12);
}

#[test]
fn invalid_settings_are_refused_by_name() {
    let ok = (settings(1.0), noisy(0));
    let with = |f: &dyn Fn(&mut RunSettings, &mut SampledSettings)| {
        let (mut s, mut z) = ok.clone();
        f(&mut s, &mut z);
        (s, z)
    };
    let cases: Vec<((RunSettings, SampledSettings), &str)> = vec![
        (with(&|_, z| z.rate_hz = 0.0), "rate_hz"),
        (with(&|_, z| z.rate_hz = -1000.0), "rate_hz"),
        (with(&|_, z| z.rate_hz = f64::NAN), "rate_hz"),
        (with(&|_, z| z.rate_hz = f64::INFINITY), "rate_hz"),
        // T_s = 2 s > t_end - t0.
        (with(&|_, z| z.rate_hz = 0.5), "rate_hz"),
        (with(&|s, _| s.record_interval = 0.0105), "record_interval"),
        (with(&|s, _| s.record_interval = 5e-4), "record_interval"),
        (with(&|s, _| s.record_interval = 0.0), "record_interval"),
        (
            with(&|s, _| s.record_interval = f64::NAN),
            "record_interval",
        ),
        (with(&|_, z| z.noise_std = vec![1e-3]), "noise_std"),
        (with(&|_, z| z.noise_std = vec![0.0; 3]), "noise_std"),
        (with(&|_, z| z.noise_std = vec![-1e-3, 0.0]), "noise_std"),
        (with(&|_, z| z.noise_std = vec![0.0, f64::NAN]), "noise_std"),
        (
            with(&|_, z| z.noise_std = vec![f64::INFINITY, 0.0]),
            "noise_std",
        ),
        (with(&|s, _| s.t0 = f64::NAN), "t0"),
        (with(&|s, _| s.t_end = 0.0), "t_end"),
        (with(&|s, _| s.t_end = f64::INFINITY), "t_end"),
        (with(&|s, _| s.method = Method::Rk4 { dt: 3e-4 }), "dt"),
        (with(&|s, _| s.method = Method::Euler { dt: 2e-3 }), "dt"),
        (with(&|s, _| s.method = Method::Rk4 { dt: 0.0 }), "dt"),
        (
            with(&|s, _| s.method = Method::Euler { dt: f64::NAN }),
            "dt",
        ),
        (
            with(&|s, _| {
                s.method = Method::Dopri5(Dopri5Settings {
                    rtol: 0.0,
                    ..Dopri5Settings::default()
                })
            }),
            "rtol",
        ),
    ];
    for ((s, z), expected) in cases {
        let mut cl = PaperCase::Proposed.closed_loop();
        match simulate_sampled(&mut cl, &INITIAL_STATE, &s, &z) {
            Err(SimError::InvalidSetting { name, .. }) if name == expected => {}
            other => panic!("{s:?} {z:?}: {other:?}, want {expected}"),
        }
    }
    // Whole multiples within rounding are accepted: 1/3 kHz sampling, 0.01 s rows.
    let (s, mut z) = ok.clone();
    z.rate_hz = 3000.0;
    let s = RunSettings {
        method: Method::Dopri5(Dopri5Settings::default()),
        t_end: 0.1,
        ..s
    };
    assert_eq!(run(&s, &z).trajectory.len(), 11);
}

#[test]
fn a_wrong_initial_state_is_refused() {
    let mut cl = PaperCase::Proposed.closed_loop();
    let s = settings(1.0);
    let z = SampledSettings::noiseless(1000.0);
    assert!(matches!(
        simulate_sampled(&mut cl, &[1.0], &s, &z),
        Err(SimError::Core(CoreError::DimensionMismatch { .. }))
    ));
    assert!(matches!(
        simulate_sampled(&mut cl, &[f64::NAN, 0.0], &s, &z),
        Err(SimError::NonFiniteState { ref name, .. }) if name == "x1"
    ));
    // e(0) = 10 lies outside the funnel (3.6, 6.4): nothing to run.
    assert!(matches!(
        simulate_sampled(&mut cl, &[10.0, 0.0], &s, &z),
        Err(SimError::Core(CoreError::FunnelViolated { .. }))
    ));
}

#[test]
fn noise_wider_than_the_funnel_stops_the_run_and_keeps_the_samples() {
    // 0.3 rad of sensor noise against a funnel that narrows to ±0.05 by t_s = 15 s.
    let s = SampledSettings {
        noise_std: vec![0.3, 0.0],
        ..noisy(1)
    };
    let run = run(&settings(15.0), &s);
    let Err(SimError::Core(CoreError::FunnelViolated {
        t,
        error,
        lower,
        upper,
        ..
    })) = run.outcome
    else {
        panic!("expected a funnel violation, got {:?}", run.outcome);
    };
    assert!(t > 0.0 && t < 15.0, "{t}");
    assert!(!(error > lower && error < upper));
    let tr = &run.trajectory;
    // The last row is the instant the controller refused: its measurement is the one
    // outside, and the funnel there is the one it was judged by.
    assert!(tr.len() > 1 && *tr.t().last().unwrap() == t);
    let last = tr.len() - 1;
    let measured = tr.column("x1_meas").unwrap()[last] - tr.column("yd").unwrap()[last];
    assert!((measured - error).abs() < 1e-12, "{measured} vs {error}");
    assert_eq!(tr.column("lower").unwrap()[last], lower);
    assert_eq!(tr.column("upper").unwrap()[last], upper);
    for name in tr.names() {
        assert!(tr.column(name).unwrap().iter().all(|v| v.is_finite()));
    }
    assert!(
        run.stats.steps > 0,
        "the plant's steps until then are counted"
    );
}

fn chain(f: impl Fn(f64, &[f64]) -> f64 + Send + Sync + 'static) -> impl FnMut(Method) -> Run {
    let f = std::sync::Arc::new(f);
    move |method| {
        let f = f.clone();
        let mut cl = ClosedLoop::new(
            IntegratorChain::new(2, move |t, x| f(t, x)),
            ProposedController::paper(15.0).unwrap(),
            Sinusoid::new(1.0, 1.0),
            NoDisturbance,
            AnyActuator::Ideal,
        )
        .unwrap();
        let s = RunSettings {
            method,
            ..settings(3.0)
        };
        simulate_sampled(
            &mut cl,
            &INITIAL_STATE,
            &s,
            &SampledSettings::noiseless(1000.0),
        )
        .unwrap()
    }
}

fn methods() -> [Method; 3] {
    [
        Method::Euler { dt: 1e-4 },
        Method::Rk4 { dt: 1e-4 },
        Method::Dopri5(Dopri5Settings::default()),
    ]
}

#[test]
fn a_non_finite_drift_is_named() {
    let mut run = chain(|t, x| if t > 1.0 { f64::NAN } else { -x[1] });
    for method in methods() {
        let r = run(method);
        match r.outcome {
            Err(SimError::NonFiniteState { t, ref name, .. }) => {
                assert!(t > 1.0 && t <= 1.001 + 1e-12, "{method:?}: t = {t}");
                assert_eq!(name, "f", "{method:?}");
            }
            ref other => panic!("{method:?}: expected NonFiniteState, got {other:?}"),
        }
        assert!(*r.trajectory.t().last().unwrap() <= 1.0);
    }
}

#[test]
fn an_overflowing_state_is_named() {
    // f = f64::MAX is finite, but the weighted sum of the stages overflows.
    let mut run = chain(|t, x| if t > 1.0 { f64::MAX } else { -x[1] });
    for method in [
        Method::Rk4 { dt: 1e-4 },
        Method::Dopri5(Dopri5Settings::default()),
    ] {
        match run(method).outcome {
            Err(SimError::NonFiniteState { t, ref name, value }) => {
                assert!(t > 1.0 && t <= 1.001 + 1e-12, "{method:?}: t = {t}");
                // RK4's sum overflows in xi_2; Dormand–Prince, shrinking its step
                // towards h_min, may find either entry infinite first.
                match method {
                    Method::Rk4 { .. } => assert_eq!(name, "x2"),
                    _ => assert!(name == "x1" || name == "x2", "{name}"),
                }
                assert!(!value.is_finite());
            }
            ref other => panic!("{method:?}: expected NonFiniteState, got {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn rows_fall_on_whole_samples(
        rate in 200u32..5000,
        per_record in 1u64..6,
        steps in 1u32..4,
        tail in 0.0f64..0.99,
    ) {
        let ts = 1.0 / rate as f64;
        let samples = 100.0 + tail;
        let s = RunSettings {
            method: Method::Rk4 { dt: ts / steps as f64 },
            t0: 0.0,
            t_end: samples * ts,
            record_interval: per_record as f64 * ts,
            divergence_bound: DEFAULT_DIVERGENCE_BOUND,
        };
        let r = run(&s, &SampledSettings::noiseless(rate as f64));
        prop_assert!(r.is_complete());
        let t = r.trajectory.t();
        prop_assert_eq!(t.len() as u64, 100 / per_record + 1);
        for (j, &tj) in t.iter().enumerate() {
            prop_assert_eq!(tj, (j as u64 * per_record) as f64 * ts);
        }
    }
}

/// The unstable chain $\ddot\xi = 4\xi_1$ under a PID with a weak actuator (±0.5), as the
/// continuous loop's tests run it: its error grows as $e^{2t}$.
fn runaway(
) -> ClosedLoop<IntegratorChain, ppctl_core::controller::PidController<f64>, Sinusoid, NoDisturbance>
{
    let paper = PaperCase::Proposed.closed_loop();
    let funnel = *paper.controller.funnel();
    ClosedLoop::new(
        IntegratorChain::new(2, |_, x| 4.0 * x[0]),
        ppctl_core::controller::PidController::new(2, 1.0, 0.0, 1.0, 10.0, 1.0, None, funnel, 5.0)
            .unwrap(),
        Sinusoid::new(0.0, 1.0),
        NoDisturbance,
        AnyActuator::Saturation(ppctl_core::actuator::Saturation::new(-0.5, 0.5).unwrap()),
    )
    .unwrap()
}

#[test]
fn a_sampled_run_that_passes_its_divergence_bound_stops_there_as_diverged() {
    let s = RunSettings {
        divergence_bound: 1e6,
        ..settings(30.0)
    };
    let run = simulate_sampled(
        &mut runaway(),
        &[1.0, 0.0],
        &s,
        &SampledSettings::noiseless(1000.0),
    )
    .unwrap();
    let Err(SimError::Diverged {
        t, ref name, value, ..
    }) = run.outcome
    else {
        panic!("expected Diverged, got {:?}", run.outcome);
    };
    // As in the continuous loop: μ ≈ −3 x1 passes 1e6 first, near 6.8 s.
    assert!((6.5..7.25).contains(&t), "t = {t}");
    assert_eq!(name, "mu");
    assert!(value.abs() > 1e6);
    assert_eq!(
        run.trajectory.t().last(),
        Some(&t),
        "the row that passed is the last"
    );
}

#[test]
fn a_stop_cuts_a_sampled_run_between_its_recorded_rows() {
    // One recorded interval over the whole run.
    let stop = Stop {
        deadline: Some(std::time::Instant::now()),
        cancel: None,
    };
    let s = RunSettings {
        record_interval: 30.0,
        ..settings(30.0)
    };
    let mut cl = PaperCase::Proposed.closed_loop();
    let run = simulate_sampled_until(
        &mut cl,
        &INITIAL_STATE,
        &s,
        &SampledSettings::noiseless(1000.0),
        &stop,
    )
    .unwrap();
    match run.outcome {
        Err(SimError::Interrupted { t, why }) => {
            assert!(t < 0.1, "cut at t = {t}");
            assert_eq!(why, "over its time limit");
        }
        ref other => panic!("expected Interrupted, got {other:?}"),
    }
}

/// A constant disturbance.
struct Constant(f64);

impl Disturbance for Constant {
    fn value(&self, _: f64, _: &[f64]) -> f64 {
        self.0
    }
}

/// The paper's plant as a model whose equations the loop does not see: the same ξ̇, no f.
struct Opaque(OneLinkManipulator);

impl Dynamics for Opaque {
    fn order(&self) -> usize {
        2
    }
    fn known_drift(&self, _: f64, _: &[f64]) -> Option<f64> {
        None
    }
    fn derivatives(
        &mut self,
        t: f64,
        x: &[f64],
        u: f64,
        d: f64,
        dx: &mut [f64],
    ) -> Result<(), SimError> {
        self.0.derivatives(t, x, u, d, dx)
    }
}

/// The paper's plant as a co-simulation model: it steps itself with classical RK4 at `h`
/// over each hold, `u` and `d` held, as a plant FMU's `doStep` does.
struct SelfStepping {
    plant: OneLinkManipulator,
    h: f64,
}

impl Dynamics for SelfStepping {
    fn order(&self) -> usize {
        2
    }
    fn known_drift(&self, _: f64, _: &[f64]) -> Option<f64> {
        None
    }
    fn derivatives(
        &mut self,
        _: f64,
        _: &[f64],
        _: f64,
        _: f64,
        _: &mut [f64],
    ) -> Result<(), SimError> {
        unreachable!("a self-stepping plant is never integrated")
    }
    fn steps_itself(&self) -> bool {
        true
    }
    fn advance(&mut self, t: f64, h: f64, x: &mut [f64], u: f64, d: f64) -> Result<(), SimError> {
        let steps = (h / self.h).round() as usize;
        let dt = h / steps as f64;
        let mut rhs = |t: f64, x: &[f64]| {
            let mut dx = [0.0; 2];
            self.plant.derivatives(t, x, u, d, &mut dx).map(|()| dx)
        };
        for k in 0..steps {
            let tk = t + k as f64 * dt;
            let k1 = rhs(tk, x)?;
            let x2 = [x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]];
            let k2 = rhs(tk + 0.5 * dt, &x2)?;
            let x3 = [x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]];
            let k3 = rhs(tk + 0.5 * dt, &x3)?;
            let x4 = [x[0] + dt * k3[0], x[1] + dt * k3[1]];
            let k4 = rhs(tk + dt, &x4)?;
            for i in 0..2 {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        Ok(())
    }
}

fn paper_loop<P: Dynamics>(plant: P) -> ClosedLoop<P, AnyController<f64>, Sinusoid, Constant> {
    ClosedLoop::new(
        plant,
        PaperCase::Proposed.controller(),
        Sinusoid::new(1.0, 1.0),
        // A constant d: a co-simulation model holds d(t_k) over the step, the loop's
        // integrator evaluates d(t) at its stages; they agree for a constant.
        Constant(0.7),
        PaperCase::Proposed.closed_loop().actuator,
    )
    .unwrap()
}

#[test]
fn a_plant_whose_f_is_unknown_runs_without_the_f_and_fbar_columns() {
    let s = settings(2.0);
    let sampled = SampledSettings::noiseless(1000.0);
    let known = simulate_sampled(
        &mut paper_loop(OneLinkManipulator::paper()),
        &INITIAL_STATE,
        &s,
        &sampled,
    )
    .unwrap();
    let opaque = simulate_sampled(
        &mut paper_loop(Opaque(OneLinkManipulator::paper())),
        &INITIAL_STATE,
        &s,
        &sampled,
    )
    .unwrap();
    assert!(opaque.is_complete(), "{:?}", opaque.outcome);
    let names = opaque.trajectory.names();
    assert!(!names.iter().any(|c| c == "f" || c == "fbar"), "{names:?}");
    // Every other column is the same, bit for bit.
    for c in names {
        assert_eq!(
            opaque.trajectory.column(c),
            known.trajectory.column(c),
            "{c}"
        );
    }
    assert_eq!(names.len() + 2, known.trajectory.names().len());
    // Continuous too.
    let cont = simulate(
        &mut paper_loop(Opaque(OneLinkManipulator::paper())),
        &INITIAL_STATE,
        &s,
    )
    .unwrap();
    let cont_known = simulate(
        &mut paper_loop(OneLinkManipulator::paper()),
        &INITIAL_STATE,
        &s,
    )
    .unwrap();
    assert_eq!(
        cont.trajectory.column("x1"),
        cont_known.trajectory.column("x1")
    );
    assert!(cont.trajectory.column("fbar").is_none());
}

#[test]
fn a_self_stepping_plant_equals_the_sampled_loop_integrating_it_with_the_same_steps() {
    // The loop's RK4 at dt = 1e-4 under a 1 kHz hold against a model stepping itself with RK4
    // at h = 1e-4 over each 1 ms: the same arithmetic in a different order of calls.
    let s = settings(3.0);
    let sampled = SampledSettings::noiseless(1000.0);
    let integrated = simulate_sampled(
        &mut paper_loop(Opaque(OneLinkManipulator::paper())),
        &INITIAL_STATE,
        &s,
        &sampled,
    )
    .unwrap();
    let stepped = simulate_sampled(
        &mut paper_loop(SelfStepping {
            plant: OneLinkManipulator::paper(),
            h: 1e-4,
        }),
        &INITIAL_STATE,
        &s,
        &sampled,
    )
    .unwrap();
    assert!(stepped.is_complete(), "{:?}", stepped.outcome);
    for c in ["x1", "x2", "mu", "u", "e"] {
        let diff = max_abs_diff(
            stepped.trajectory.column(c).unwrap(),
            integrated.trajectory.column(c).unwrap(),
        );
        assert!(diff < 1e-9, "{c}: {diff:e}");
    }
    // In the continuous loop it is refused: it has no derivatives to integrate.
    let err = simulate(
        &mut paper_loop(SelfStepping {
            plant: OneLinkManipulator::paper(),
            h: 1e-4,
        }),
        &INITIAL_STATE,
        &s,
    )
    .unwrap_err();
    assert!(matches!(err, SimError::NeedsSampling), "{err}");
}
