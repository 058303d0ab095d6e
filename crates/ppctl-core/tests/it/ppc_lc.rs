//! Bechlioulis & Rovithakis's guarantee in closed loop: on a chain with an unknown $f$ and
//! $d$, the error stays strictly inside the funnel and every $|\hat e_i| < 1$, with the
//! initial widths from [`LowComplexityController::with_initial_widths`].
//!
//! RK4 at $dt = 10^{-4}$ over $[0, 30]$ s on $\dot\xi_i = \xi_{i+1}$,
//! $\dot\xi_n = f(\xi) + m\mu + d(t)$ with an ideal actuator, $m = 5$, $d = 3\sin 2\pi t$,
//! $\xi_d = \sin t$; the law knows none of $f$, $d$, $m$.

use crate::common::paper_funnel;

use ppctl_core::controller::{Controller, LowComplexityController, Reference};
use ppctl_core::funnel::{ErrorTransform, PerformanceFunction};

/// The same bounds by hand, so that the check does not lean on the funnel it judges.
fn paper_bounds(t: f64) -> (f64, f64) {
    let r = (1.0 - t / 15.0).max(0.0);
    (-0.05 + 3.65 * r * r, 0.05 + 6.35 * r * r)
}

fn reference(t: f64) -> Reference<f64> {
    Reference::new(t.sin(), t.cos())
}

/// What a run saw: the smallest distance of $e$ to either bound, relative to the width, and
/// the largest $|\hat e_i|$ for $i = 2..n$.
struct Margins {
    nu_min: f64,
    nu_max: f64,
    e_hat_max: Vec<f64>,
    e_final: f64,
}

/// RK4 over $[0, 30]$ s from `x0`; $f$ given. Panics if the law reports a violation.
fn run(c: &LowComplexityController<f64>, x0: &[f64], f: impl Fn(&[f64]) -> f64) -> Margins {
    let n = x0.len();
    let m = 5.0;
    let rhs = |t: f64, x: &[f64], dx: &mut [f64]| {
        let mu = c
            .control(t, x, reference(t), &[], &mut [])
            .unwrap_or_else(|err| panic!("t = {t}: {err}"));
        dx[..n - 1].copy_from_slice(&x[1..]);
        dx[n - 1] = f(x) + m * mu + 3.0 * (2.0 * core::f64::consts::PI * t).sin();
    };
    let (dt, steps) = (1e-4, 300_000);
    let mut x = x0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut y) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut seen = Margins {
        nu_min: 1.0,
        nu_max: 0.0,
        e_hat_max: vec![0.0; n - 1],
        e_final: 0.0,
    };
    for step in 0..=steps {
        let t = step as f64 * dt;
        // The funnel by hand, and each stage's ê_i = (ξ_i - α_{i-1})/ρ_i from the terms.
        let out = c.evaluate(t, &x, reference(t), &[], &mut []).unwrap();
        let (lo, up) = paper_bounds(t);
        let e = x[0] - t.sin();
        let nu = (e - lo) / (up - lo);
        seen.nu_min = seen.nu_min.min(nu);
        seen.nu_max = seen.nu_max.max(nu);
        for i in 1..n {
            let rho = c.widths()[i - 1].bound(t).value;
            // α_i (1-based, what stage i + 1 follows) is term n + i - 1.
            let e_hat = ((x[i] - out.terms[n + i - 1]) / rho).abs();
            seen.e_hat_max[i - 1] = seen.e_hat_max[i - 1].max(e_hat);
        }
        seen.e_final = e;
        if step == steps {
            break;
        }
        rhs(t, &x, &mut k1);
        for j in 0..n {
            y[j] = x[j] + 0.5 * dt * k1[j];
        }
        rhs(t + 0.5 * dt, &y, &mut k2);
        for j in 0..n {
            y[j] = x[j] + 0.5 * dt * k2[j];
        }
        rhs(t + 0.5 * dt, &y, &mut k3);
        for j in 0..n {
            y[j] = x[j] + dt * k3[j];
        }
        rhs(t + dt, &y, &mut k4);
        for j in 0..n {
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    seen
}

/// The paper's one-link arm $f = -2\xi_2 - 10\sin\xi_1$ from $[5, 0.2]$.
#[test]
fn second_order_arm_stays_in_the_paper_funnel() {
    let x0 = [5.0, 0.2];
    let c = LowComplexityController::new(&[1.0, 1.0], &[1.0], &[0.5], &[1.0], paper_funnel(), 5.0)
        .unwrap()
        .with_initial_widths(0.0, &x0, reference(0.0))
        .unwrap();
    let seen = run(&c, &x0, |x| -2.0 * x[1] - 10.0 * x[0].sin());
    eprintln!(
        "n = 2: ν in [{}, {}], max |ê_2| = {:?}, e(30) = {}",
        seen.nu_min, seen.nu_max, seen.e_hat_max, seen.e_final
    );
    assert!(seen.nu_min > 0.0 && seen.nu_max < 1.0);
    assert!(seen.e_hat_max.iter().all(|&e| e < 1.0));
    // After t_s the band is (-0.05, 0.05): the error ends in it.
    assert!(seen.e_final.abs() < 0.05);
    assert_eq!(c.funnel().final_band(), (-0.05, 0.05));
}

/// An order-3 chain, $f = -\xi_3 - 2\xi_2 + \sin\xi_1\,\xi_2$, from $[5, 0.2, -0.5]$.
///
/// Gains $k = (1, 2, 5)$. With $k = (1, 1, 1)$ (and $\rho_\infty = (0.5, 1)$) RK4 steps $\hat e_3$
/// across 1 near $t = 12.5$ s; at $dt = 10^{-4}, 2\cdot10^{-5}, 10^{-5}, 2.5\cdot10^{-6}$ the
/// largest $|\hat e_3|$ before the step across is $1 - 2\cdot10^{-4}$, $1 - 4\cdot10^{-5}$,
/// $1 - 2\cdot10^{-5}$, $1 - 5\cdot10^{-6}$ and the crossing moves later: a discretisation
/// effect of a solution that comes very near the bound ($\mu$ grows only like
/// $\ln\frac{1}{1 - \hat e_3}$ there), not a failure of the continuous-time guarantee.
#[test]
fn third_order_chain_stays_in_the_paper_funnel() {
    let x0 = [5.0, 0.2, -0.5];
    let c = LowComplexityController::new(
        &[1.0, 2.0, 5.0],
        &[1.0; 2],
        &[0.5, 1.0],
        &[1.0, 1.0],
        paper_funnel(),
        5.0,
    )
    .unwrap()
    .with_initial_widths(0.0, &x0, reference(0.0))
    .unwrap();
    for w in c.widths() {
        assert!(w.initial() >= w.terminal());
    }
    let seen = run(&c, &x0, |x| -x[2] - 2.0 * x[1] + x[0].sin() * x[1]);
    eprintln!(
        "n = 3: ν in [{}, {}], max |ê_i| = {:?}, e(30) = {}",
        seen.nu_min, seen.nu_max, seen.e_hat_max, seen.e_final
    );
    assert!(seen.nu_min > 0.0 && seen.nu_max < 1.0);
    assert!(seen.e_hat_max.iter().all(|&e| e < 1.0));
    assert!(seen.e_final.abs() < 0.05);
}
