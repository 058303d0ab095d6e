//! The paper's Section 4, end to end: the claims of its figures and the reference values of an
//! independent implementation (`docs/method.md` §12), checked with tolerances (not bit-exact
//! trajectories).

use ppctl_core::controller::Controller;
use ppctl_core::funnel::ErrorTransform;
use ppctl_sim::closed_loop::{simulate, Run, RunSettings};
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::metrics::{compute, Metrics};
use ppctl_sim::paper::{self, PaperCase};

fn run_with(case: PaperCase, settings: &RunSettings) -> (Run, Metrics) {
    let run = paper::run(case, settings).unwrap();
    assert!(run.is_complete(), "{}: {:?}", case.name(), run.outcome);
    let c = case.controller();
    let m = compute(
        &run.trajectory,
        c.funnel().settling_time(),
        c.funnel().final_band(),
    )
    .unwrap();
    (run, m)
}

fn run(case: PaperCase) -> (Run, Metrics) {
    run_with(case, &paper::default_settings())
}

#[test]
fn proposed_reproduces_section_4() {
    let (run, m) = run(PaperCase::Proposed);
    let tr = &run.trajectory;
    // 0..30 s every 0.01 s, the required columns present.
    assert_eq!(tr.len(), 3001);
    for c in [
        "t", "x1", "x2", "yd", "e", "lower", "upper", "mu", "u", "fbar", "fhat",
    ] {
        assert!(tr.column(c).is_some(), "column {c}");
    }
    assert!((tr.t()[3000] - 30.0).abs() < 1e-12);
    // e(0) = 5 mid-funnel; never leaves; inside the band after t_s.
    assert!(tr.column("s1").unwrap()[0].abs() < 1e-12);
    let e_max = m.max_abs_error_after_ts.unwrap();
    assert!(e_max < 0.05, "max |e| after t_s = {e_max}");
    // docs/method.md §12: 0.01763 and 0.0324 from an independent implementation.
    assert!(
        (e_max - 0.01763).abs() < 2e-4,
        "max |e| after t_s = {e_max}"
    );
    assert!(
        (m.min_funnel_distance - 0.0324).abs() < 5e-4,
        "{}",
        m.min_funnel_distance
    );
    assert!(m.settling_time.unwrap() <= 15.0);
}

#[test]
fn proposed_with_ts3_enters_the_band_by_3s() {
    let (_, m) = run(PaperCase::ProposedTs3);
    let e_max = m.max_abs_error_after_ts.unwrap();
    assert!(
        (e_max - 0.01763).abs() < 2e-4,
        "max |e| after t_s = {e_max}"
    );
    assert!(m.settling_time.unwrap() <= 3.0);
}

#[test]
fn qiu_stays_in_its_funnel_and_chatters() {
    let (_, q) = run(PaperCase::Qiu);
    let (_, p) = run(PaperCase::Proposed);
    let e_max = q.max_abs_error_after_ts.unwrap();
    assert!(e_max < 0.05, "{e_max}");
    // §10: ≈ 0.006.
    assert!((e_max - 0.006).abs() < 1.5e-3, "{e_max}");
    let ratio = q.control_total_variation / p.control_total_variation;
    assert!(ratio > 100.0, "total variation ratio {ratio}");
    assert!(p.disturbance_rms_error.unwrap() < q.disturbance_rms_error.unwrap());
}

/// RK4 has converged at dt = 1e-4 on the proposed loop: halving the step moves the plant's
/// trajectory (x1, x2, e) by less than 1e-6. Signals with high gain in the state after t_s
/// (μ, u, f̄, f̂ — the funnel is 0.1 wide there, and the dead-zone's kinks cost RK4 its
/// order where μ crosses ±6) move more, but by less than 1e-4.
#[test]
fn halving_dt_changes_the_proposed_trajectory_by_less_than_1e_6() {
    let (a, _) = run(PaperCase::Proposed);
    let mut half = paper::default_settings();
    half.method = Method::Rk4 { dt: 5e-5 };
    let (b, _) = run_with(PaperCase::Proposed, &half);
    let largest_change = |name: &str| {
        let (ca, cb) = (
            a.trajectory.column(name).unwrap(),
            b.trajectory.column(name).unwrap(),
        );
        ca.iter()
            .zip(cb)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    for name in ["x1", "x2", "e"] {
        let d = largest_change(name);
        assert!(d < 1e-6, "{name} changes by {d}");
    }
    for name in a.trajectory.names() {
        let d = largest_change(name);
        assert!(d < 1e-4, "{name} changes by {d}");
    }
}

/// Dormand–Prince at a tight tolerance agrees with RK4 on the smooth proposed loop.
#[test]
fn dopri5_agrees_with_rk4_on_the_proposed_case() {
    let (a, _) = run(PaperCase::Proposed);
    let mut s = paper::default_settings();
    s.method = Method::Dopri5(Dopri5Settings {
        rtol: 1e-8,
        atol: 1e-10,
        ..Dopri5Settings::default()
    });
    let (b, _) = run_with(PaperCase::Proposed, &s);
    let (ea, eb) = (
        a.trajectory.column("x1").unwrap(),
        b.trajectory.column("x1").unwrap(),
    );
    let worst = ea
        .iter()
        .zip(eb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "x1 differs by {worst}");
    assert!(b.stats.steps < 100_000, "{} steps", b.stats.steps);
}

#[test]
fn an_initial_error_outside_the_funnel_is_refused() {
    let mut cl = PaperCase::Proposed.closed_loop();
    let err = simulate(&mut cl, &[7.0, 0.0], &paper::default_settings()).unwrap_err();
    assert!(err.to_string().contains("funnel violated"), "{err}");
}
