//! Linear ADRC in closed loop and its bandwidth parameterisation: the observer's gains are the
//! coefficients of $(s + \omega_o)^{n+1}$, the error feedback's those of $(s + \omega_c)^n$, and
//! on a chain with a constant disturbance the extended state converges to it while the
//! tracking error vanishes.

use ppctl_core::controller::{AdrcController, Controller, Reference, MAX_ORDER};
use ppctl_core::funnel::{Funnel, LogTransform, PolynomialFunnel};

fn funnel() -> Funnel<f64> {
    LogTransform::general(
        PolynomialFunnel::quadratic(-2.0, -0.05, 5.0)
            .unwrap()
            .into(),
        PolynomialFunnel::quadratic(2.0, 0.05, 5.0).unwrap().into(),
    )
    .unwrap()
    .into()
}

/// The coefficients of $(s + a)^k$ by falling powers, multiplied out factor by factor.
fn expand(k: usize, a: f64) -> Vec<f64> {
    let mut p = vec![1.0];
    for _ in 0..k {
        let mut q = p.clone();
        q.push(0.0);
        for (j, c) in p.iter().enumerate() {
            q[j + 1] += a * c;
        }
        p = q;
    }
    p
}

/// A reference whose derivatives up to `n` are `values`.
fn reference_with(values: &[f64]) -> Reference<f64> {
    let mut r = Reference::new(values[0], values[1]);
    r.higher[..values.len() - 2].copy_from_slice(&values[2..]);
    r
}

/// With the observer's error $\tilde z = z - (\xi, \bar f)$, $\dot{\tilde z} = (A - \beta c^T)\tilde z$
/// (A the shift, $c = e_1$) has the characteristic polynomial $s^{n+1} + \sum \beta_i s^{n+1-i}$:
/// it is $(s + \omega_o)^{n+1}$ iff $\beta_i$ is its $i$-th coefficient. Read $\beta$ off the
/// rates at an innovation $z_1 - y = 1$ with $u_0 = z_{n+1} = 0$ ($\dot z_i = z_{i+1} - \beta_i$,
/// $z_{i+1} = 0$), and $\kappa$ off $b_0\mu = -\kappa_j$ at $z_j - \xi_d^{(j-1)} = 1$.
#[test]
fn gains_are_the_coefficients_of_the_repeated_root_polynomials() {
    let (wc, wo, m) = (1.3, 4.7, 2.0);
    for n in 1..=MAX_ORDER {
        let c = AdrcController::new(n, wc, wo, funnel(), m).unwrap();
        let (poly_o, poly_c) = (expand(n + 1, wo), expand(n, wc));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        let mut rate = vec![0.0; n + 1];

        // z_1 = ξ_d = 1, y = 0: innovation 1, every tracking error and z_{n+1} zero.
        let mut z = vec![0.0; n + 1];
        z[0] = 1.0;
        let mut refs = vec![0.0; n + 1];
        refs[0] = 1.0;
        let out = c
            .evaluate(0.5, &vec![0.0; n], reference_with(&refs), &z, &mut rate)
            .unwrap();
        assert_eq!(out.mu, 0.0);
        for i in 1..=n + 1 {
            assert!(close(-rate[i - 1], poly_o[i]), "n = {n}: β_{i}");
        }

        // z_j - ξ_d^{(j-1)} = 1 alone, no innovation (z_1 = y): b_0 μ = -κ_j, κ_j the
        // coefficient of s^{j-1} in (s + ω_c)^n.
        for j in 1..=n {
            let mut z = vec![0.0; n + 1];
            z[j - 1] = 1.0;
            let mut x = vec![0.0; n];
            x[0] = z[0];
            let out = c
                .evaluate(0.5, &x, reference_with(&vec![0.0; n + 1]), &z, &mut rate)
                .unwrap();
            assert!(close(-m * out.mu, poly_c[n - j + 1]), "n = {n}: κ_{j}");
        }
    }
}

/// The chain $\xi^{(n)} = \bar f + m\mu$ with a constant $\bar f = 1.5$ ($f = 0$, no dead-zone),
/// $\xi_d = \sin t$, RK4 at `dt` over plant and observer. Returns the largest $|e|$ and
/// $|z_{n+1} - \bar f|$ over $[t_0, t_0 + 2\pi]$ (a whole period of the reference).
fn constant_disturbance_run(n: usize, wc: f64, wo: f64, t0: f64, dt: f64) -> (f64, f64) {
    let (m, fbar) = (2.0, 1.5);
    let c = AdrcController::new(n, wc, wo, funnel(), m).unwrap();
    let reference = |t: f64| {
        let d: Vec<f64> = (0..=n)
            .map(|k| (t + k as f64 * core::f64::consts::FRAC_PI_2).sin())
            .collect();
        reference_with(&d)
    };
    let rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
        let (x, z) = y.split_at(n);
        let mu = c
            .control(t, x, reference(t), z, &mut dy[n..])
            .unwrap_or_else(|e| panic!("t = {t}: {e}"));
        dy[..n - 1].copy_from_slice(&x[1..]);
        dy[n - 1] = fbar + m * mu;
    };
    // e(0) = 0.5, ė(0) = -1: off the reference in every derivative the law feeds back.
    let mut y = vec![0.0; 2 * n + 1];
    y[0] = 0.5;
    let (x0, z0) = y.split_at_mut(n);
    c.initial_state(0.0, x0, reference(0.0), z0).unwrap();
    let steps = ((t0 + 2.0 * core::f64::consts::PI) / dt).round() as usize;
    let (mut k1, mut k2, mut k3, mut k4) = (y.clone(), y.clone(), y.clone(), y.clone());
    let mut stage = y.clone();
    let (mut e_max, mut f_max) = (0.0f64, 0.0f64);
    for step in 0..steps {
        let t = step as f64 * dt;
        if t >= t0 {
            e_max = e_max.max((y[0] - t.sin()).abs());
            f_max = f_max.max((y[2 * n] - fbar).abs());
        }
        rhs(t, &y, &mut k1);
        for i in 0..y.len() {
            stage[i] = y[i] + 0.5 * dt * k1[i];
        }
        rhs(t + 0.5 * dt, &stage, &mut k2);
        for i in 0..y.len() {
            stage[i] = y[i] + 0.5 * dt * k2[i];
        }
        rhs(t + 0.5 * dt, &stage, &mut k3);
        for i in 0..y.len() {
            stage[i] = y[i] + dt * k3[i];
        }
        rhs(t + dt, &stage, &mut k4);
        for i in 0..y.len() {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    (e_max, f_max)
}

/// With $b_0 = m$ and $\bar f$ constant the loop is linear and autonomous in the errors: the
/// observer's error decays with all $n + 1$ poles at $-\omega_o$, independently of the
/// tracking error, which has $n$ poles at $-\omega_c$ and is driven by it. So both errors
/// vanish, the slowest mode being $t^{n-1}e^{-\omega_c t}$.
///
/// Tolerance, from the window's start $t_0 = 20$ with $\omega_c = 2$, $\omega_o = 10$:
/// - exact transient: the slowest mode, $C(\omega_c t_0)^{n-1}e^{-\omega_c t_0}/(n-1)!$ with
///   $C$ of the size of the initial errors ($|e^{(k)}(0)| \le 1$, $|\bar f| = 1.5$), is below
///   $2 \cdot 40^2 e^{-40}/2 < 10^{-14}$; the observer's modes, $e^{-\omega_o t_0}$, far below;
/// - RK4: its local error, $dt^5/120$ times the fifth derivative of the forced solution (of
///   order 1: $\sin t$, with $z \approx \xi$), kept over the error's memory $1/\omega_c$, is
///   $\approx 10^{-17}/(2\cdot10^{-3}) = 5\cdot10^{-15}$;
/// - rounding: the innovation is rounded at $10^{-16}$ and multiplied by up to
///   $\beta_{n+1} = \omega_o^{n+1} = 10^4$, so $\approx 10^{-15}$ per step in $z$, at most
///   $5\cdot10^{-13}$ over $1/\omega_c$ (500 steps).
///
/// So both errors should sit near $10^{-13}$; $10^{-10}$ leaves a factor of 200 over the sum of
/// the three, while an estimate off by any meaningful amount, or a wrong gain, fails.
#[test]
fn extended_state_converges_to_a_constant_disturbance() {
    for n in [2, 3] {
        let (e_max, f_max) = constant_disturbance_run(n, 2.0, 10.0, 20.0, 1e-3);
        assert!(
            e_max < 1e-10,
            "n = {n}: max |e| = {e_max:e} over the last period"
        );
        assert!(f_max < 1e-10, "n = {n}: max |z_n+1 - f̄| = {f_max:e}");
        // And the transient is really there to decay: early on the estimate has not settled.
        let (_, f_early) = constant_disturbance_run(n, 2.0, 10.0, 0.0, 1e-3);
        assert!(f_early > 1.0, "n = {n}: z_n+1(0) = 0 is 1.5 off");
    }
}
