//! The checks the FMI 2.0 and the 3.0 FMU pass alike, on the numbers and on the time events:
//! each is a test of `duffing.rs` and of `duffing3.rs`, which add what only their version has.

use ppctl_fmi_import::{Fmu, ModelExchange};

use crate::common::*;

/// The derivatives at a few points against the formula; states, outputs and the absence of
/// events on the way.
pub fn model_exchange_derivatives_are_the_duffing_equations(fmu: &Fmu) {
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    assert_eq!(me.number_of_states(), 2);
    assert_eq!(me.number_of_event_indicators(), 0);
    let mut x0 = [0.0; 2];
    me.get_continuous_states(&mut x0).unwrap();
    assert_eq!(x0, [1.0, 0.0], "the start values of x1, x2");
    for (t, x, u, d) in [
        (0.0, [1.0, 0.0], 0.0, 0.0),
        (0.1, [0.5, -2.0], 0.2, -0.1),
        (2.5, [-1.3, 0.7], -3.0, 0.5),
    ] {
        me.set_time(t).unwrap();
        me.set_continuous_states(&x).unwrap();
        me.set_real(&[U, D], &[u, d]).unwrap();
        let mut dx = [0.0; 2];
        me.get_derivatives(&mut dx).unwrap();
        // By hand: x2' = -0.3 x2 + x1 - x1^3 + u + d.
        let expected = [x[1], -0.3 * x[1] + x[0] - x[0].powi(3) + u + d];
        for i in 0..2 {
            assert!(
                close(dx[i], expected[i], 1e-15),
                "t = {t}: {dx:?} vs {expected:?}"
            );
        }
        let mut y = [0.0; 2];
        me.get_real(&[X1, X2], &mut y).unwrap();
        assert_eq!(y, x);
        assert!(!me.completed_integrator_step().unwrap());
        let mut z = [0.0; 0];
        me.get_event_indicators(&mut z).unwrap();
    }
    assert_eq!(me.time(), 2.5);
    assert_eq!(me.next_time_event(), None);
}

/// Parameters and states given at instantiation, and a tunable parameter set later, take
/// effect; the instance, for what a version checks after.
pub fn parameters_and_initial_states_given_at_instantiation_take_effect(
    fmu: &Fmu,
) -> ModelExchange {
    let p = [0.7, 2.0, 0.5];
    let start = [
        (DELTA, p[0]),
        (ALPHA, p[1]),
        (BETA, p[2]),
        (X1, 0.25),
        (X2, -0.5),
    ];
    let mut me = fmu.model_exchange("me", &start, &at0()).unwrap();
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.25, -0.5]);
    let mut dx = [0.0; 2];
    me.get_derivatives(&mut dx).unwrap();
    let expected = f(p, x, 0.0);
    assert!(close(dx[1], expected[1], 1e-15), "{dx:?} vs {expected:?}");
    // A tunable parameter set later takes effect too.
    me.set_real(&[DELTA], &[0.0]).unwrap();
    me.get_derivatives(&mut dx).unwrap();
    assert!(close(dx[1], f([0.0, 2.0, 0.5], x, 0.0)[1], 1e-15));
    let mut read = [0.0];
    me.get_real(&[DELTA], &mut read).unwrap();
    assert_eq!(read, [0.0]);
    me
}

/// 300 communication steps at each of four (internal step, communication step) pairs against
/// the reference RK4, u varying.
pub fn co_simulation_steps_are_rk4_at_the_internal_step(fmu: &Fmu) {
    for (h, step) in [(1e-4, 1e-3), (1e-4, 3.3e-4), (5e-4, 1e-3), (1e-2, 1e-3)] {
        let p = [0.2, -1.0, 1.5];
        let start = [(DELTA, p[0]), (ALPHA, p[1]), (BETA, p[2]), (H, h)];
        let mut cs = fmu.co_simulation("cs", &start, &at0()).unwrap();
        let mut x = [1.0, 0.0];
        let mut t: f64 = 0.0;
        for k in 0..300 {
            let u = (3.0 * t).sin();
            cs.set_real(&[U], &[u]).unwrap();
            cs.do_step(t, step).unwrap();
            x = rk4_step(p, x, u, step, h);
            t = (k + 1) as f64 * step;
            let mut y = [0.0; 2];
            cs.get_real(&[X1, X2], &mut y).unwrap();
            for i in 0..2 {
                assert!(
                    close(y[i], x[i], 1e-12),
                    "h = {h}, step = {step}, t = {t}: {y:?} vs {x:?}"
                );
            }
        }
        // The end of the last step: its start plus its length.
        assert_eq!(cs.time(), 299.0 * step + step);
    }
}

/// The kick at `t_kick`: announced at instantiation, then handled, changing x2.
pub fn a_time_event_is_announced_and_handled(fmu: &Fmu) {
    let mut me = fmu.model_exchange("me", &[(T_KICK, 0.5)], &at0()).unwrap();
    assert_eq!(me.next_time_event(), Some(0.5));
    me.set_time(0.5).unwrap();
    me.set_continuous_states(&[0.1, 0.2]).unwrap();
    let info = me.handle_event().unwrap();
    assert!(info.values_of_continuous_states_changed);
    assert_eq!(info.next_time_event, None);
    assert_eq!(me.next_time_event(), None);
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.1, 1.2]);
}
