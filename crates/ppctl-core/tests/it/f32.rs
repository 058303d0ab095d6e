//! The controller in single precision: the paper's `proposed` case (Section 4, $t_s = 15$),
//! closed loop and all, computed once in `f32` and once in `f64`, agrees to what single
//! precision allows.
//!
//! The loop is written here, generic over [`Real`]: the one-link manipulator (4.1), the
//! dead-zone, $d = 3\sin 2\pi t$, $\xi_d = \sin t$, and RK4 over plant and controller state
//! together, everything (time, state, stages) in the same precision, as on a microcontroller
//! without a double-precision unit.

use ppctl_core::actuator::{Actuator, DeadZone};
use ppctl_core::controller::{Controller, ProposedController, Reference};
use ppctl_core::Real;

/// Plant and controller state: $[\xi_1, \xi_2, \zeta_1, w, \hat\theta_1, \dots, \hat\theta_{11}]$.
const DIM: usize = 15;

/// $e(t)$ and $\mu(t)$ every `every` steps, widened to `f64`.
struct Trace {
    e: Vec<f64>,
    mu: Vec<f64>,
}

fn run<F: Real>(dt: f64, steps: usize, every: usize) -> Trace {
    let l = F::lit;
    let ctrl = ProposedController::<F>::paper(l(15.0)).unwrap();
    let dead_zone = DeadZone::new(l(5.0), l(6.0), l(6.0)).unwrap();
    let reference = |t: F| Reference::new(t.sin(), t.cos());
    // The closed loop's right-hand side; returns μ.
    let rhs = |t: F, y: &[F; DIM], dy: &mut [F; DIM]| -> F {
        let (x, z) = y.split_at(2);
        let mu = ctrl
            .control(t, x, reference(t), z, &mut dy[2..])
            .unwrap_or_else(|e| {
                panic!("{} at t = {}: {e}", core::any::type_name::<F>(), t.as_f64())
            });
        let d = l(3.0) * (l(2.0 * core::f64::consts::PI) * t).sin();
        dy[0] = y[1];
        dy[1] = -l(2.0) * y[1] - l(10.0) * y[0].sin() + dead_zone.output(mu) + d;
        mu
    };

    let mut y = [F::zero(); DIM];
    y[0] = l(5.0);
    y[1] = l(0.2);
    let (x, z) = y.split_at_mut(2);
    ctrl.initial_state(F::zero(), x, reference(F::zero()), z)
        .unwrap();
    let (h, half) = (l(dt), l(0.5 * dt));
    let mut trace = Trace {
        e: Vec::new(),
        mu: Vec::new(),
    };
    let (mut k1, mut k2, mut k3, mut k4, mut stage) = (
        [F::zero(); DIM],
        [F::zero(); DIM],
        [F::zero(); DIM],
        [F::zero(); DIM],
        [F::zero(); DIM],
    );
    for i in 0..steps {
        // Time from the step counter, rounded once: no drift.
        let t = l(i as f64 * dt);
        let mu = rhs(t, &y, &mut k1);
        if i % every == 0 {
            trace.e.push((y[0] - reference(t).yd).as_f64());
            trace.mu.push(mu.as_f64());
        }
        for k in 0..DIM {
            stage[k] = y[k] + half * k1[k];
        }
        rhs(t + half, &stage, &mut k2);
        for k in 0..DIM {
            stage[k] = y[k] + half * k2[k];
        }
        rhs(t + half, &stage, &mut k3);
        for k in 0..DIM {
            stage[k] = y[k] + h * k3[k];
        }
        rhs(t + h, &stage, &mut k4);
        for k in 0..DIM {
            y[k] = y[k] + h / l(6.0) * (k1[k] + l(2.0) * (k2[k] + k3[k]) + k4[k]);
        }
    }
    trace
}

/// Largest $|a - b|$ over the trace, and the largest $|b|$: the signal's scale.
fn difference_and_scale(a: &[f64], b: &[f64]) -> (f64, f64) {
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let worst = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    (worst, scale)
}

/// Unit roundoff of `f32`, $u = 2^{-24}$.
const U: f64 = f32::EPSILON as f64 / 2.0;

/// The tolerances, from single precision ($u = 2^{-24}$) and the law's own gain:
///
/// - $e$ over the run: each of the $N$ steps rounds the state to $u$ of its size, and those
///   roundings add up like a random walk through the transient: allow $4\sqrt N\,u$ of $e$'s
///   scale ($\max|e| \approx 5$, at the start).
/// - $e$ after $t_s$: the loop holds $e$ in its band and does not let rounding accumulate:
///   allow $64u$ of $e$'s scale, $2 \cdot 10^{-5}$.
/// - $\mu$: after $t_s$ the funnel is $h_{up} - h_{low} = 0.1$ wide and the law amplifies $e$ by
///   $\partial\mu/\partial e \approx \tau_1 k_1 b/m$, $b = 1/(\nu(1-\nu)(h_{up}-h_{low})) \ge 40$: $800$
///   at mid-funnel. $\mu$ cannot be more accurate than that gain times $e$'s error: allow $800$
///   times the $64u$ above, $0.016$ absolute ($1.6 \cdot 10^{-3}$ of $\mu$'s scale, about $9.6$).
fn assert_agree(dt: f64, steps: usize, every: usize) {
    let single = run::<f32>(dt, steps, every);
    let double = run::<f64>(dt, steps, every);
    let (de, e_scale) = difference_and_scale(&single.e, &double.e);
    // Samples are 0.01 s apart; t_s = 15 s.
    let after_ts = (15.0 / (dt * every as f64)).round() as usize;
    let (de_final, _) = difference_and_scale(&single.e[after_ts..], &double.e[after_ts..]);
    let (dmu, mu_scale) = difference_and_scale(&single.mu, &double.mu);
    eprintln!(
        "dt = {dt}: f32 vs f64 over 0-30 s, relative to the scale of e ({e_scale:.2}) in u: \
         e {:.1} (after t_s {:.1}); mu differs by {dmu:.2e}, {:.1e} of its scale {mu_scale:.2}",
        de / e_scale / U,
        de_final / e_scale / U,
        dmu / mu_scale
    );
    let e_tol = 4.0 * (steps as f64).sqrt() * U * e_scale;
    assert!(de <= e_tol, "e: {de:e} > {e_tol:e}");
    let final_tol = 64.0 * U * e_scale;
    assert!(
        de_final <= final_tol,
        "e after t_s: {de_final:e} > {final_tol:e}"
    );
    let mu_tol = 800.0 * final_tol;
    assert!(dmu <= mu_tol, "mu: {dmu:e} > {mu_tol:e}");
}

#[test]
fn f32_and_f64_controllers_agree_over_the_paper_case_at_1_khz() {
    // 0–30 s at dt = 1e-3, a microcontroller's rate; compared every 0.01 s.
    assert_agree(1e-3, 30_000, 10);
}

#[test]
fn f32_and_f64_controllers_agree_over_the_paper_case_at_dt_1e_4() {
    // The paper's dt: ten times the steps, each adding a ten times smaller increment.
    assert_agree(1e-4, 300_000, 100);
}
