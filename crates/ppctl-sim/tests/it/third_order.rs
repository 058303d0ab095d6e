//! The proposed controller is not tied to n = 2: on the built-in third-order example, with a
//! dead-zone and a disturbance, it keeps e(t) in a symmetric funnel and inside the band after t_s.

use ppctl_core::actuator::{AnyActuator, DeadZone};
use ppctl_core::controller::{Controller, ProposedController};
use ppctl_core::funnel::{ErrorTransform, LogTransform, PolynomialFunnel};
use ppctl_core::fuzzy::{GaussianBasis, RuleBase};
use ppctl_core::observer::FixedTimeObserver;
use ppctl_sim::closed_loop::{simulate, ClosedLoop, RunSettings, DEFAULT_DIVERGENCE_BOUND};
use ppctl_sim::integrate::Method;
use ppctl_sim::metrics::compute;
use ppctl_sim::plant::ThirdOrderExample;
use ppctl_sim::signal::Sinusoid;

#[test]
fn third_order_chain_stays_in_its_funnel() {
    let ts = 5.0;
    let funnel = LogTransform::general(
        PolynomialFunnel::quadratic(-1.0, -0.05, ts).unwrap().into(),
        PolynomialFunnel::quadratic(1.0, 0.05, ts).unwrap().into(),
    )
    .unwrap();
    let observer = FixedTimeObserver::new(
        5.0,
        5.0,
        47.0 / 51.0,
        55.0 / 51.0,
        0.5,
        GaussianBasis::paper(3, RuleBase::Paired).unwrap(),
    )
    .unwrap();
    let ctrl = ProposedController::new(
        &[2.0, 2.0, 2.0],
        &[50.0, 50.0],
        funnel.into(),
        observer,
        2.0,
        0.0,
    )
    .unwrap();
    let mut cl = ClosedLoop::new(
        ThirdOrderExample::default(),
        ctrl,
        Sinusoid::new(0.5, 1.0),
        Sinusoid::new(0.5, 2.0),
        AnyActuator::DeadZone(DeadZone::new(2.0, 0.5, 0.3).unwrap()),
    )
    .unwrap();
    let settings = RunSettings {
        method: Method::Rk4 { dt: 1e-4 },
        t0: 0.0,
        t_end: 20.0,
        record_interval: 0.01,
        divergence_bound: DEFAULT_DIVERGENCE_BOUND,
    };
    let run = simulate(&mut cl, &[0.3, 0.0, 0.0], &settings).unwrap();
    assert!(run.is_complete(), "{:?}", run.outcome);
    for c in ["x1", "x2", "x3", "s3", "alpha3"] {
        assert!(run.trajectory.column(c).is_some(), "column {c}");
    }
    let f = cl.controller.funnel();
    let m = compute(&run.trajectory, f.settling_time(), f.final_band()).unwrap();
    assert!(m.max_abs_error_after_ts.unwrap() < 0.05, "{m:?}");
    assert!(m.min_funnel_margin > 0.0);
}
