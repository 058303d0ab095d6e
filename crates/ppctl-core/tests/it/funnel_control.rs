//! Funnel control in closed loop: on chains of order 2 and 3 with an unknown drift, a
//! disturbance and an ideal actuator $u = m\mu$, the error stays strictly inside the paper's
//! funnel and every stage $e_j$ inside its design funnel, $|\varphi_j e_j| < 1$, for 30 s:
//! what Berger, Lê & Reis's theorem guarantees, with Berger's gain $g = 1$.
//!
//! The loop is a fixed-step RK4 on $\dot\xi_i = \xi_{i+1}$, $\dot\xi_n = f(\xi) + m\mu + d(t)$,
//! $f = -2\xi_n - 10\sin\xi_1$, $d = 3\sin 2\pi t$, $m = 5$, $\xi_d = \sin t$, from
//! $\xi(0) = [5, 0.2, 0, …]$; the controller knows none of $f$, $d$. Each case runs at two
//! step sizes, $10^{-4}$ and half that, which must agree: the property is the solution's, not
//! the integrator's. (It must be resolved: the gains peak when the error nears an edge, and the
//! loop stiffens with them. With a design funnel 40 times the final $\psi_0$, $\psi_1 \equiv 2$
//! for $n = 2$, $k_1$ peaks near 80 after $t_s$ and RK4 at $10^{-4}$ overshoots the edge at
//! $t \approx 16.1$ s, while $3\cdot10^{-5}$ and $10^{-5}$ agree and stay inside.)

use crate::common::paper_funnel;

use ppctl_core::controller::{Controller, FunnelController, Reference};
use ppctl_core::funnel::{ErrorTransform, PerformanceFunction};

const M: f64 = 5.0;
const T_END: f64 = 30.0;

/// $\xi_d = \sin t$ with its derivatives up to order `n - 1`.
fn reference(t: f64, n: usize) -> Reference<f64> {
    let mut r = Reference::new(t.sin(), t.cos());
    for k in 2..n {
        r.higher[k - 2] = (t + k as f64 * core::f64::consts::FRAC_PI_2).sin();
    }
    r
}

/// The chain's right-hand side under the controller; panics (failing the test) if the law
/// refuses the state, which it does when any $e_j$ leaves its funnel.
fn rhs<const N: usize>(c: &FunnelController<f64>, t: f64, x: &[f64; N]) -> [f64; N] {
    let mu = c
        .control(t, x, reference(t, N), &[], &mut [])
        .unwrap_or_else(|e| panic!("n = {N}, t = {t}: {e}"));
    let f = -2.0 * x[N - 1] - 10.0 * x[0].sin();
    let d = 3.0 * (2.0 * core::f64::consts::PI * t).sin();
    let mut dx = [0.0; N];
    dx[..N - 1].copy_from_slice(&x[1..]);
    dx[N - 1] = f + M * mu + d;
    dx
}

fn add<const N: usize>(x: &[f64; N], dx: &[f64; N], h: f64) -> [f64; N] {
    core::array::from_fn(|k| x[k] + h * dx[k])
}

/// RK4 from `x0` over $[0, 30]$ with step `dt`, asserting at every step that $e$ is strictly
/// inside the scenario's funnel and each $e_j$ inside $\pm\psi_j$. Returns the final state
/// and the largest $|\varphi_j e_j|$ of each stage.
fn run<const N: usize>(c: &FunnelController<f64>, x0: [f64; N], dt: f64) -> ([f64; N], [f64; N]) {
    let mut x = x0;
    let mut worst = [0.0; N];
    let steps = (T_END / dt).round() as usize;
    for i in 0..=steps {
        let t = i as f64 * dt;
        let out = c.evaluate(t, &x, reference(t, N), &[], &mut []).unwrap();
        let (lo, up) = c.funnel().bounds(t);
        let e = x[0] - t.sin();
        assert!(
            lo.value < e && e < up.value,
            "t = {t}: e = {e} outside ({}, {})",
            lo.value,
            up.value
        );
        for j in 0..N {
            let psi = match j {
                0 => 0.5 * (up.value - lo.value),
                j => c.stage_funnel(j).unwrap().bound(t).value,
            };
            // e_j is term j.
            let w = (out.terms[j] / psi).abs();
            assert!(w < 1.0, "t = {t}: |φ_{j} e_{j}| = {w}");
            worst[j] = f64::max(worst[j], w);
        }
        if i == steps {
            break;
        }
        let k1 = rhs(c, t, &x);
        let k2 = rhs(c, t + 0.5 * dt, &add(&x, &k1, 0.5 * dt));
        let k3 = rhs(c, t + 0.5 * dt, &add(&x, &k2, 0.5 * dt));
        let k4 = rhs(c, t + dt, &add(&x, &k3, dt));
        for k in 0..N {
            x[k] += dt / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
        }
    }
    (x, worst)
}

/// Both step sizes keep every funnel, and end in the same state.
fn check_resolved<const N: usize>(c: &FunnelController<f64>, x0: [f64; N]) {
    let (end, worst) = run(c, x0, 1e-4);
    let (end_half, _) = run(c, x0, 5e-5);
    eprintln!("n = {N}: max |φ_j e_j| = {worst:?}, ξ(30) = {end:?} vs {end_half:?}");
    for k in 0..N {
        assert!(
            (end[k] - end_half[k]).abs() < 1e-8 * (1.0 + end_half[k].abs()),
            "ξ_{}(30): {} at dt = 1e-4, {} at 5e-5",
            k + 1,
            end[k],
            end_half[k]
        );
    }
}

#[test]
fn order_two_keeps_every_stage_inside_its_funnel() {
    let x0 = [5.0, 0.2];
    let c = FunnelController::new(1.0, &[1.0], &[0.5], &[1.0], paper_funnel(), M)
        .unwrap()
        .with_initial_widths(0.0, &x0, reference(0.0, 2))
        .unwrap();
    check_resolved(&c, x0);
}

#[test]
fn order_three_keeps_every_stage_inside_its_funnel() {
    let x0 = [5.0, 0.2, 0.0];
    let c = FunnelController::new(1.0, &[1.0; 2], &[0.5, 1.0], &[1.0; 2], paper_funnel(), M)
        .unwrap()
        .with_initial_widths(0.0, &x0, reference(0.0, 3))
        .unwrap();
    check_resolved(&c, x0);
}
