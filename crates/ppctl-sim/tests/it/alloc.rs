//! No heap allocation in a control step or an integrator step: counted by a global allocator
//! (`allocation_counter`), on the paper's closed loop.

use allocation_counter::measure;
use ppctl_core::controller::{Controller, ProposedController, QiuController, Reference};
use ppctl_core::funnel::ErrorTransform;
use ppctl_sim::integrate::{Dopri5, Dopri5Settings, FixedStep, OdeSystem, Rk4, StepOutcome};
use ppctl_sim::paper::{PaperCase, INITIAL_STATE};

/// Evaluates `ctrl` along a few states (both the terms and μ alone) and returns the
/// allocations made.
fn control_allocations<C: Controller<f64>>(ctrl: &C) -> u64 {
    let r0 = Reference::new(0.0, 1.0);
    let mut z = [0.0; 13];
    ctrl.initial_state(0.0, &INITIAL_STATE, r0, &mut z).unwrap();
    let mut rate = [0.0; 13];
    let info = measure(|| {
        for k in 0..100 {
            let t = 0.05 * f64::from(k);
            let r = Reference::new(t.sin(), t.cos());
            // e inside the funnel, off its middle.
            let (lo, up) = ctrl.funnel().bounds(t);
            let x = [r.yd + 0.3 * lo.value + 0.7 * up.value, 0.2];
            let out = ctrl.evaluate(t, &x, r, &z, &mut rate).unwrap();
            let mu = ctrl.control(t, &x, r, &z, &mut rate).unwrap();
            assert_eq!(out.mu, mu);
            ctrl.step(t, &x, r, &mut z, &mut rate, 1e-3).unwrap();
        }
    });
    info.count_total
}

#[test]
fn a_control_step_does_not_allocate() {
    assert_eq!(
        control_allocations(&ProposedController::paper(15.0).unwrap()),
        0
    );
    assert_eq!(control_allocations(&QiuController::paper(10.0).unwrap()), 0);
}

#[test]
fn an_rk4_step_of_the_closed_loop_does_not_allocate() {
    let mut cl = PaperCase::Proposed.closed_loop();
    let mut y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
    // Built (and so allocated) outside the measurement, as the integrator driver does.
    let mut rk4 = Rk4::new(cl.dim());
    let h = 1e-4;
    let info = measure(|| {
        for i in 0..1000 {
            rk4.step(&mut cl, f64::from(i) * h, &mut y, h).unwrap();
        }
    });
    assert_eq!(info.count_total, 0);
    assert!(y.iter().all(|v| v.is_finite()));
}

#[test]
fn a_dopri5_step_of_the_closed_loop_does_not_allocate() {
    let mut cl = PaperCase::Proposed.closed_loop();
    let mut y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
    let mut dopri = Dopri5::new(cl.dim(), Dopri5Settings::default()).unwrap();
    let (mut t, mut h) = (0.0, 1e-3);
    let mut sample = vec![0.0; cl.dim()];
    let mut accepted = 0;
    let info = measure(|| {
        // Accepted and rejected steps, and dense output in each accepted one.
        for _ in 0..300 {
            match dopri.step(&mut cl, t, &mut y, h).unwrap() {
                StepOutcome::Accepted { h_next } => {
                    dopri.dense_output(t + 0.5 * h, &mut sample);
                    t += h;
                    h = h_next;
                    accepted += 1;
                }
                StepOutcome::Rejected { h_next } => h = h_next,
            }
        }
    });
    assert_eq!(info.count_total, 0);
    assert!(accepted > 100 && t > 0.0, "{accepted} steps to t = {t}");
}

#[test]
fn recording_a_sample_of_the_loop_does_not_allocate() {
    let mut cl = PaperCase::Proposed.closed_loop();
    let y = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
    let info = measure(|| {
        for k in 0..100 {
            let s = cl.signals(0.01 * f64::from(k), &y).unwrap();
            assert!(s.control.mu.is_finite());
        }
    });
    assert_eq!(info.count_total, 0);
}

#[test]
fn the_counter_sees_an_allocation() {
    // Guards the tests above: the counting allocator is installed and counts.
    let info = measure(|| {
        std::hint::black_box(vec![0.0_f64; 16]);
    });
    assert_eq!(info.count_total, 1);
}
