//! Sliding-mode laws in closed loop on the nominal chain $\xi^{(n)} = m\mu + d(t)$ ($f = 0$, no
//! dead-zone, $b_0 = m$), $\xi_d = \sin t$, forward Euler at a fixed step (the laws are
//! discontinuous, or nearly so). With the reference's derivatives exact the surface obeys
//! $\dot s = d(t) + w$, $w$ the switching term, up to Euler's $O(h^2)$ per step.

use ppctl_core::controller::{
    Controller, Reference, SlidingModeController, SuperTwistingController,
};
use ppctl_core::funnel::{Funnel, LogTransform, PolynomialFunnel};

const M: f64 = 2.0;
const LAMBDA: f64 = 2.0;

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

/// $d(t) = 2\sin 2t$: $\sup|d| = 2$, $\sup|\dot d| = L = 4$.
fn disturbance(t: f64) -> f64 {
    2.0 * (2.0 * t).sin()
}
const D_BOUND: f64 = 2.0;
const L: f64 = 4.0;

/// $\xi_d = \sin t$ and its derivatives up to $n$.
fn reference(n: usize, t: f64) -> Reference<f64> {
    let d = |k: usize| (t + k as f64 * core::f64::consts::FRAC_PI_2).sin();
    let mut r = Reference::new(d(0), d(1));
    for k in 2..=n {
        r.higher[k - 2] = d(k);
    }
    r
}

/// The plant's initial state with $e(0) = 1/\lambda^{n-1}$ and every other $e^{(k)}(0) = 0$, so
/// $s(0) = 1$.
fn initial_state(n: usize) -> Vec<f64> {
    let r = reference(n, 0.0);
    let mut x: Vec<f64> = (0..n).map(|k| r.derivative(k)).collect();
    x[0] += 1.0 / LAMBDA.powi(n as i32 - 1);
    x
}

/// $(t, s, e)$ at every step of a forward-Euler run of `c` over $[0, T]$.
fn run<C: Controller<f64>>(c: &C, h: f64, end: f64) -> Vec<(f64, f64, f64)> {
    let n = c.order();
    let mut x = initial_state(n);
    let mut z = vec![0.0; c.state_len()];
    c.initial_state(0.0, &x, reference(n, 0.0), &mut z).unwrap();
    let mut rate = vec![0.0; z.len()];
    let steps = (end / h).round() as usize;
    let mut trace = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * h;
        let r = reference(n, t);
        let out = c
            .evaluate(t, &x, r, &z, &mut rate)
            .unwrap_or_else(|e| panic!("t = {t}: {e}"));
        // The surface s is term 0.
        trace.push((t, out.terms[0], out.error.e));
        let top = M * out.mu + disturbance(t);
        for i in 0..n - 1 {
            x[i] += h * x[i + 1];
        }
        x[n - 1] += h * top;
        for (zi, dz) in z.iter_mut().zip(&rate) {
            *zi += h * dz;
        }
    }
    trace
}

/// The boundary-layer law with $K = 3 > \sup|d| + \eta$, $\eta = 1$, $\Phi = 0.05$.
///
/// - Reaching: outside the layer $s\dot s \le -\eta|s|$, so $s$ enters $|s| \le \Phi$ by
///   $(s(0) - \Phi)/\eta = 0.95$; Euler adds at most $(h^2/2)(1 + \lambda)^{n-1}$ per step
///   (the reference's derivatives are sampled, not integrated), a relative $10^{-3}$ here,
///   and one step for the sampling.
/// - Staying: inside, $s_{k+1} = (1 - hK/\Phi)s_k + h\,d_k + O(h^2)$ with $hK/\Phi < 1$, so
///   $|s_{k+1}| \le \Phi - h(K - \sup|d|) + O(h^2) < \Phi$ from $|s_k| \le \Phi$: the layer is
///   invariant for the discrete loop too.
/// - Accuracy: $e = (p + \lambda)^{-(n-1)}s$, a kernel $\ge 0$ with integral $\lambda^{-(n-1)}$,
///   so $|e| \le \Phi/\lambda^{n-1}$ once $e$'s own transient has died. Margin: in the layer
///   $\dot s = d - (K/\Phi)s$, so $|s|$ settles to $\le \Phi\sup|d|/K = \tfrac23\Phi$ within
///   $10\Phi/K$; a third of the bound is left for $e$'s transient, which from
///   $t_r + 10/\lambda$ on is below $(1 + 10)^{n-2}e^{-10}|e(t_r)| < 10^{-3}$ of it, and for
///   Euler's $O(h)$. The bound is asserted with no allowance beyond that third.
#[test]
fn boundary_layer_is_reached_and_bounds_the_error() {
    let (k, phi, eta, h) = (3.0, 0.05, 1.0, 1e-4);
    assert!(k >= D_BOUND + eta);
    for n in [2, 3] {
        let c = SlidingModeController::new(n, LAMBDA, k, phi, funnel(), M).unwrap();
        let trace = run(&c, h, 15.0);
        assert!((trace[0].1 - 1.0).abs() < 1e-12);
        let entry = trace.iter().position(|p| p.1.abs() <= phi).unwrap();
        let t_r = trace[entry].0;
        let euler = 0.5 * h * (1.0 + LAMBDA).powi(n as i32 - 1);
        let bound = (1.0 - phi) / (eta - euler) + h;
        assert!(t_r <= bound, "n = {n}: entered at {t_r}, bound {bound}");
        let s_after = trace[entry..].iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        assert!(
            s_after <= phi,
            "n = {n}: |s| reached {s_after} after entering the layer"
        );
        let e_bound = phi / LAMBDA.powi(n as i32 - 1);
        let e_after = trace
            .iter()
            .filter(|p| p.0 >= t_r + 10.0 / LAMBDA)
            .map(|p| p.2.abs())
            .fold(0.0, f64::max);
        assert!(
            e_after <= e_bound,
            "n = {n}: |e| = {e_after} > Φ/λ^(n-1) = {e_bound}"
        );
    }
}

/// Where the worst-case trajectory of the normalised super-twisting loop
/// $\dot\sigma = -\alpha|\sigma|^{1/2}\operatorname{sign}\sigma + r$,
/// $\dot r = -\beta\operatorname{sign}\sigma + \delta$, $|\delta| \le 1$, started at
/// $(\sigma_0 \ge 0, r_0)$, next meets $\sigma = 0$: the value $q^* = -r$ there.
///
/// In $\sigma > 0$, $\dot r \le -(\beta - 1) < 0$, so $q = -r$ can parametrise the path:
/// $d\sigma/dq = N/(\beta - \delta)$ with $N = -q - \alpha\sqrt\sigma = \dot\sigma$. The
/// largest right-hand side over $\delta$, $g = N/(\beta - 1)$ if $N > 0$ else $N/(\beta + 1)$,
/// is non-increasing in $\sigma$, so by comparison every admissible path lies below the one of
/// $d\sigma/dq = g$ and meets $\sigma = 0$ no later in $q$ (Levant's majorant, made exact).
/// RK4 in $q$; the returned value is rounded up by $10^{-6}$, well above the integration
/// error at this step (halving it moves the result by less than $10^{-8}$).
fn worst_case_crossing(alpha: f64, beta: f64, sigma0: f64, r0: f64) -> f64 {
    let g = |q: f64, s: f64| {
        let n = -q - alpha * s.max(0.0).sqrt();
        if n > 0.0 {
            n / (beta - 1.0)
        } else {
            n / (beta + 1.0)
        }
    };
    let (mut q, mut s, dq) = (-r0, sigma0, 1e-5);
    loop {
        let k1 = g(q, s);
        let k2 = g(q + dq / 2.0, s + dq / 2.0 * k1);
        let k3 = g(q + dq / 2.0, s + dq / 2.0 * k2);
        let k4 = g(q + dq, s + dq * k3);
        let next = s + dq / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if next <= 0.0 {
            return q + dq * s / (s - next) + 1e-6;
        }
        s = next;
        q += dq;
    }
}

/// The super-twisting law with Levant's gains for $L = 4$: $k_1 = 1.5\sqrt L = 3$,
/// $k_2 = 1.1 L = 4.4$. With $\rho = v + d$ the loop is $\dot s = -k_1|s|^{1/2}\operatorname{sign}s + \rho$,
/// $\dot\rho = -k_2\operatorname{sign}s + \dot d$; scaling $s = L\sigma$, $\rho = Lr$ gives the
/// normalised loop of [`worst_case_crossing`] with $\alpha = 1.5$, $\beta = 1.1$, time unchanged.
///
/// Reaching-time bound: each excursion into $\sigma \gtrless 0$ ends at $|r_{i+1}| \le Q|r_i|$
/// with $Q$ = `worst_case_crossing(α, β, 0, 1)` $\approx 0.537$ (homogeneity: $\sigma$ scales as
/// $r^2$), which is $< 1$: the setting converges (as Seeber & Horn, Automatica 84, 2017, proved
/// by other means). $|\dot r| \ge \beta - 1$ throughout, so an excursion lasts at most
/// $(|r_i| + |r_{i+1}|)/(\beta - 1)$. From $s(0) = 1$, $\rho(0) = d(0) = 0$ the first one ends at
/// $|r_1| \le R_1$ = `worst_case_crossing(α, β, 1/L, 0)`, after at most $R_1/(\beta - 1)$; the
/// rest sum to at most $R_1(1 + Q)/((1 - Q)(\beta - 1))$. So $s = 0$ by
/// $T = 2R_1/((1 - Q)(\beta - 1)) \approx 27.7$ for the continuous loop, whatever $\dot d$ does.
///
/// Euler at step $h$: the loop's sampled accuracy is $|s| = O(h^2)$ (Levant 1993, 2-sliding:
/// the rescaling $s = Lh^2\tilde s$, $\rho = Lh\tilde\rho$ turns the sampled loop into a map
/// that does not depend on $h$, up to the reference's $O(h^2)$ sampling). The constant is that
/// map's, not derived here: it is measured at about 6 for both orders and both steps, and 10
/// is asserted, from $T$ on (which also bounds the reaching time: the last sample above it
/// precedes $T$), at $h = 10^{-4}$ and $h/4$; that it is the map's constant, not a tuned
/// tolerance, is what the second assertion checks: the largest $|s|$ after $T$ falls by more
/// than 8 when $h$ is quartered (16 for exact $O(h^2)$; 4 would be $O(h)$).
#[test]
fn super_twisting_reaches_the_surface_in_finite_time() {
    let (alpha, beta) = (1.5, 1.1);
    let (k1, k2) = (alpha * L.sqrt(), beta * L);
    let q = worst_case_crossing(alpha, beta, 0.0, 1.0);
    assert!(q < 1.0, "Q = {q}");
    let r1 = worst_case_crossing(alpha, beta, 1.0 / L, 0.0);
    let t_bound = 2.0 * r1 / ((1.0 - q) * (beta - 1.0));
    for n in [2, 3] {
        let c = SuperTwistingController::new(n, LAMBDA, k1, k2, funnel(), M).unwrap();
        let mut worst = Vec::new();
        for h in [1e-4, 2.5e-5] {
            let trace = run(&c, h, t_bound + 3.0);
            assert!((trace[0].1 - 1.0).abs() < 1e-12);
            let threshold = 10.0 * L * h * h;
            let last_out = trace.iter().rposition(|p| p.1.abs() > threshold).unwrap();
            let t_reached = trace[last_out].0 + h;
            assert!(
                t_reached <= t_bound,
                "n = {n}, h = {h}: |s| ≤ {threshold:e} only from {t_reached} on, bound {t_bound}"
            );
            let s_max = trace
                .iter()
                .filter(|p| p.0 >= t_bound)
                .map(|p| p.1.abs())
                .fold(0.0, f64::max);
            worst.push(s_max);
        }
        assert!(
            worst[0] > 8.0 * worst[1],
            "n = {n}: max |s| {:e} at h, {:e} at h/4: not O(h²)",
            worst[0],
            worst[1]
        );
    }
}
