//! The paper's proposed loop run as a digital controller: it converges to the continuous loop
//! at first order in the sampling interval, survives 1 kHz with noisy sensors, and its sample
//! loop allocates nothing.

use ppctl_core::controller::Controller;
use ppctl_core::funnel::ErrorTransform;
use ppctl_sim::closed_loop::{simulate, RunSettings, DEFAULT_DIVERGENCE_BOUND};
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::metrics::compute;
use ppctl_sim::paper::{self, PaperCase, INITIAL_STATE};
use ppctl_sim::sampled::{simulate_sampled, SampledSettings};
use ppctl_sim::test_support::max_abs_diff;

#[test]
fn the_sampled_loop_converges_to_the_continuous_one_at_first_order() {
    // dt = 1e-5 divides every T_s below, so the plant is integrated as accurately as the
    // continuous reference and what remains is the controller's Euler step and the hold.
    let s = RunSettings {
        method: Method::Rk4 { dt: 1e-5 },
        t0: 0.0,
        t_end: 5.0,
        record_interval: 0.01,
        divergence_bound: DEFAULT_DIVERGENCE_BOUND,
    };
    let cont = simulate(&mut PaperCase::Proposed.closed_loop(), &INITIAL_STATE, &s).unwrap();
    assert!(cont.is_complete());
    let x1 = cont.trajectory.column("x1").unwrap();
    let rates = [500.0, 2000.0, 10_000.0, 50_000.0];
    let errors: Vec<f64> = rates
        .iter()
        .map(|&rate| {
            let mut cl = PaperCase::Proposed.closed_loop();
            let run = simulate_sampled(
                &mut cl,
                &INITIAL_STATE,
                &s,
                &SampledSettings::noiseless(rate),
            )
            .unwrap();
            assert!(run.is_complete(), "{rate} Hz: {:?}", run.outcome);
            max_abs_diff(run.trajectory.column("x1").unwrap(), x1)
        })
        .collect();
    for (i, w) in errors.windows(2).enumerate() {
        let order = (w[0] / w[1]).ln() / (rates[i + 1] / rates[i]).ln();
        eprintln!(
            "{} Hz -> {} Hz: max|x1 - x1_cont| {:.3e} -> {:.3e}, order {order:.3}",
            rates[i],
            rates[i + 1],
            w[0],
            w[1]
        );
        assert!(w[1] < w[0], "not decreasing: {errors:?}");
        assert!((0.7..1.5).contains(&order), "order {order}: {errors:?}");
    }
    // Measured 8.27e-6 (about 0.41 T_s).
    assert!(errors[3] < 2e-5, "{errors:?}");
}

#[test]
fn one_kilohertz_with_noisy_sensors_completes_the_paper_case() {
    let sampled = SampledSettings {
        rate_hz: 1000.0,
        noise_std: vec![1e-3, 1e-2],
        seed: 2024,
    };
    let mut cl = PaperCase::Proposed.closed_loop();
    let run = simulate_sampled(
        &mut cl,
        &INITIAL_STATE,
        &paper::default_settings(),
        &sampled,
    )
    .unwrap();
    assert!(run.is_complete(), "{:?}", run.outcome);
    let tr = &run.trajectory;
    assert_eq!(tr.len(), 3001);
    let funnel = PaperCase::Proposed.controller();
    let funnel = funnel.funnel();
    // `e` is the true error; the controller only kept the measured one inside.
    let m = compute(tr, funnel.settling_time(), funnel.final_band()).unwrap();
    eprintln!("1 kHz, noise (1e-3, 1e-2): {m:?}");
    let e = tr.column("e").unwrap();
    let (lower, upper) = (tr.column("lower").unwrap(), tr.column("upper").unwrap());
    let margin = (0..tr.len())
        .map(|i| (e[i] - lower[i]).min(upper[i] - e[i]))
        .fold(f64::INFINITY, f64::min);
    let after_ts = tr
        .t()
        .iter()
        .zip(e)
        .filter(|(t, _)| **t >= 15.0)
        .map(|(_, e)| e.abs())
        .fold(0.0, f64::max);
    eprintln!("true e: funnel margin {margin:.4}, max |e| after t_s {after_ts:.4}");
    // Measured: margin 0.032, max |e| after t_s 0.018 (continuous: 0.0324, 0.0176).
    assert!(margin > 0.0);
    assert!(after_ts < 0.05);
}

#[test]
fn the_sample_loop_does_not_allocate() {
    // Two rows either way, so the recording allocates the same; only the number of samples
    // differs (500 against 2000).
    let count = |t_end: f64, method: Method| {
        let s = RunSettings {
            method,
            t0: 0.0,
            t_end,
            record_interval: t_end,
            divergence_bound: DEFAULT_DIVERGENCE_BOUND,
        };
        let sampled = SampledSettings {
            rate_hz: 1000.0,
            noise_std: vec![1e-3, 1e-2],
            seed: 1,
        };
        let mut cl = PaperCase::Proposed.closed_loop();
        let info = allocation_counter::measure(|| {
            let run = simulate_sampled(&mut cl, &INITIAL_STATE, &s, &sampled).unwrap();
            assert!(run.is_complete() && run.trajectory.len() == 2);
        });
        info.count_total
    };
    for method in [
        Method::Euler { dt: 1e-3 },
        Method::Rk4 { dt: 1e-4 },
        Method::Dopri5(Dopri5Settings::default()),
    ] {
        let (short, long) = (count(0.5, method), count(2.0, method));
        assert!(short > 0, "the counter is not counting");
        assert_eq!(short, long, "{method:?}: {short} vs {long} allocations");
    }
}
