//! The PID baseline in closed loop: back-calculation keeps the integrator from winding up
//! under saturation, and a funnel judges the run without stopping it.
//!
//! RK4 over plant and controller state together, $[\xi_1, \dots, \xi_n, I, x_f]$, on
//! $\dot\xi_i = \xi_{i+1}$, $\dot\xi_n = f(\xi) + m\mu + d(t)$.

use crate::common::paper_funnel;

use ppctl_core::controller::{Controller, PidController, Reference};

/// A plant: $f(\xi)$, $m$, $d(t)$, the reference $\xi_d(t)$.
struct Plant<'a> {
    f: &'a dyn Fn(&[f64]) -> f64,
    m: f64,
    d: &'a dyn Fn(f64) -> f64,
    yd: &'a dyn Fn(f64) -> f64,
}

/// One sample of a run: $t$, $\xi_1$, $\xi_d$, $I$, $\mu$, $\nu$.
#[derive(Clone, Copy)]
struct Sample {
    t: f64,
    x1: f64,
    yd: f64,
    i: f64,
    mu: f64,
    nu: f64,
    lower: f64,
    upper: f64,
}

/// RK4 at `dt` over `[0, t_end]` from `x0`, every step recorded; panics if `evaluate` fails.
fn run(c: &PidController<f64>, p: &Plant, x0: &[f64], dt: f64, t_end: f64) -> Vec<Sample> {
    let n = x0.len();
    let dim = n + 2;
    let reference = |t: f64| Reference::new((p.yd)(t), 0.0);
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        let (x, z) = y.split_at(n);
        let (dx, dz) = dy.split_at_mut(n);
        let mu = c
            .control(t, x, reference(t), z, dz)
            .unwrap_or_else(|err| panic!("t = {t}: {err}"));
        dx[..n - 1].copy_from_slice(&x[1..]);
        dx[n - 1] = (p.f)(x) + p.m * mu + (p.d)(t);
    };
    let mut y = vec![0.0; dim];
    y[..n].copy_from_slice(x0);
    {
        let (x, z) = y.split_at_mut(n);
        c.initial_state(0.0, x, reference(0.0), z).unwrap();
    }
    let (mut k1, mut k2, mut k3, mut k4, mut s) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    let steps = (t_end / dt).round() as usize;
    let mut trace = Vec::with_capacity(steps + 1);
    for step in 0..=steps {
        let t = step as f64 * dt;
        let mut rate = [0.0; 2];
        let out = c
            .evaluate(t, &y[..n], reference(t), &y[n..], &mut rate)
            .unwrap();
        trace.push(Sample {
            t,
            x1: y[0],
            yd: (p.yd)(t),
            i: y[n],
            mu: out.mu,
            nu: out.error.nu,
            lower: out.error.lower,
            upper: out.error.upper,
        });
        if step == steps {
            break;
        }
        rhs(t, &y, &mut k1);
        for j in 0..dim {
            s[j] = y[j] + 0.5 * dt * k1[j];
        }
        rhs(t + 0.5 * dt, &s, &mut k2);
        for j in 0..dim {
            s[j] = y[j] + 0.5 * dt * k2[j];
        }
        rhs(t + 0.5 * dt, &s, &mut k3);
        for j in 0..dim {
            s[j] = y[j] + dt * k3[j];
        }
        rhs(t + dt, &s, &mut k4);
        for j in 0..dim {
            y[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    trace
}

/// The overshoot above a unit step, the largest $|I|$, and the final error.
fn summary(trace: &[Sample]) -> (f64, f64, f64) {
    let overshoot = trace.iter().map(|s| s.x1 - 1.0).fold(0.0, f64::max);
    let i_max = trace.iter().map(|s| s.i.abs()).fold(0.0, f64::max);
    let last = trace.last().unwrap();
    (overshoot, i_max, last.x1 - last.yd)
}

/// A unit step on a plant whose constant load $d = -1/2$ leaves only half the actuator's
/// range $|\mu| \le 1$ to accelerate with: with back-calculation the integrator stays near
/// what the load needs, without it ($T_t = 10^9$) it winds up and the output overshoots.
fn windup(n: usize, f: &dyn Fn(&[f64]) -> f64, kp: f64, ki: f64, kd: f64, t_end: f64) {
    let plant = Plant {
        f,
        m: 1.0,
        d: &|_| -0.5,
        yd: &|_| 1.0,
    };
    let x0 = vec![0.0; n];
    let pid = |tt| {
        PidController::new(
            n,
            kp,
            ki,
            kd,
            10.0,
            tt,
            Some((-1.0, 1.0)),
            paper_funnel(),
            1.0,
        )
        .unwrap()
    };
    // Åström & Hägglund's T_t = √(T_i T_d) (T_i alone for a PI).
    let (ti, td) = (kp / ki, kd / kp);
    let tt = if kd > 0.0 { (ti * td).sqrt() } else { ti };
    let with = run(&pid(tt), &plant, &x0, 1e-3, t_end);
    let without = run(&pid(1e9), &plant, &x0, 1e-3, t_end);
    let (os_with, i_with, e_with) = summary(&with);
    let (os_without, i_without, e_without) = summary(&without);
    eprintln!(
        "n = {n}: with T_t = {tt}: overshoot {os_with}, max |I| {i_with}, e(end) {e_with}; \
         without: overshoot {os_without}, max |I| {i_without}, e(end) {e_without}"
    );
    // μ saturates in both runs, so the anti-windup term had something to do.
    assert!(with.iter().any(|s| s.mu == 1.0) && without.iter().any(|s| s.mu == 1.0));
    assert!(os_with < 0.5 * os_without, "{os_with} vs {os_without}");
    // The wind-up: how far I rises above the 1/2 the load needs.
    assert!(
        i_with - 0.5 < 0.5 * (i_without - 0.5),
        "{i_with} vs {i_without}"
    );
    // With back-calculation the integrator stays within the actuator's range.
    assert!(i_with <= 1.0, "{i_with}");
    assert!(i_without > 1.5, "{i_without}");
    // Both settle on the step with I holding the load, |I| ≈ 1/2.
    assert!(e_with.abs() < 1e-3 && e_without.abs() < 1e-3);
    let i_end = with.last().unwrap().i;
    assert!((i_end - 0.5).abs() < 1e-3, "I(end) = {i_end}");
}

#[test]
fn back_calculation_limits_windup_on_a_first_order_plant() {
    windup(1, &|_| 0.0, 1.0, 2.0, 0.0, 20.0);
}

#[test]
fn back_calculation_limits_windup_on_a_second_order_plant() {
    windup(2, &|x| -x[1], 2.0, 1.0, 1.0, 40.0);
}

/// The paper's arm with a PID: the funnel is left, `evaluate` stays `Ok`, and $\nu$ says where
/// the error went.
#[test]
fn a_pid_leaves_the_paper_funnel_and_the_run_goes_on() {
    let plant = Plant {
        f: &|x| -2.0 * x[1] - 10.0 * x[0].sin(),
        m: 5.0,
        d: &|t| 3.0 * (2.0 * core::f64::consts::PI * t).sin(),
        yd: &|t| t.sin(),
    };
    let c = PidController::new(2, 4.0, 2.0, 1.0, 10.0, 1.0, None, paper_funnel(), 5.0).unwrap();
    let trace = run(&c, &plant, &[5.0, 0.2], 1e-4, 30.0);
    let outside: Vec<&Sample> = trace
        .iter()
        .filter(|s| !(s.nu > 0.0 && s.nu < 1.0))
        .collect();
    eprintln!(
        "outside for {} of {} samples, first at t = {:?}",
        outside.len(),
        trace.len(),
        outside.first().map(|s| s.t)
    );
    assert!(!outside.is_empty(), "the PID kept the funnel");
    for s in &outside {
        let e = s.x1 - s.yd;
        assert!(e <= s.lower || e >= s.upper, "t = {}", s.t);
        assert!((s.nu - (e - s.lower) / (s.upper - s.lower)).abs() < 1e-9);
    }
    // The run went to the end.
    assert_eq!(trace.last().unwrap().t, 30.0);
}
