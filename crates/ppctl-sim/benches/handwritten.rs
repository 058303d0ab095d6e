//! What the general code costs over a loop hand-specialised to one case: the paper's
//! `proposed` case (Section 4, $t_s = 15$), RK4 at $dt = 10^{-4}$ over 0–30 s.
//!
//! `cargo bench -p ppctl-sim --features bench --bench handwritten`
//!
//! The hand loop is fused into one function: $n = 2$, 11 paired rules, the paper's numbers as
//! constants, no traits, no checks, no recording, and what depends on $t$ alone (reference,
//! disturbance, funnel bounds) computed once per distinct time, the end of a step reused as
//! the start of the next. It uses the same algorithms as the library (the basis by one
//! exponential and its geometric ladder, $|\sigma|^{q_1} = |\sigma|^2/|\sigma|^{p_1}$ as
//! $p_1 + q_1 = 2$, $s_1$ from one division), so the comparison measures the cost of the
//! general code's structure, not of a different method.
//!
//! Before benchmarking, the binary checks that the hand loop and the general code
//! (`ClosedLoop` + `integrate`) reach the same final state to $10^{-9}$, and stops if not; then
//! it times the variants interleaved (ratios steadier on a shared machine), then criterion.

#![allow(missing_docs)]

mod common;

use criterion::{black_box, Criterion};
use ppctl_sim::integrate::{integrate, Method};
use ppctl_sim::paper::{self, PaperCase, INITIAL_STATE};
use ppctl_sim::trig;
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// State: $[\xi_1, \xi_2, \zeta_1, w, \hat\theta_1, \dots, \hat\theta_{11}]$.
const DIM: usize = 15;
const DT: f64 = 1e-4;
const STEPS: usize = 300_000;
const TS: f64 = 15.0;

/// Funnel (4.5): $h = a_\infty + (a_0 - a_\infty)(1 - t/t_s)^2$ for each bound.
const LOW: (f64, f64) = (3.6, -0.05);
const UP: (f64, f64) = (6.4, 0.05);
/// $p_1 = 47/51$; $q_1 = 55/51 = 2 - p_1$.
const P1: f64 = 47.0 / 51.0;

/// What depends on $t$ alone.
#[derive(Clone, Copy)]
struct AtTime {
    yd: f64,
    yd_dot: f64,
    d: f64,
    lo: f64,
    lo_rate: f64,
    up: f64,
    up_rate: f64,
}

fn bound(t: f64, (a0, a_inf): (f64, f64)) -> (f64, f64) {
    if t >= TS {
        return (a_inf, 0.0);
    }
    let r = 1.0 - t / TS;
    let d = a0 - a_inf;
    (a_inf + d * r * r, -d * 2.0 * r / TS)
}

fn at_time(t: f64) -> AtTime {
    let (s, c) = trig::sin_cos(t);
    let (lo, lo_rate) = bound(t, LOW);
    let (up, up_rate) = bound(t, UP);
    AtTime {
        yd: s,
        yd_dot: c,
        d: 3.0 * trig::sin(2.0 * PI * t),
        lo,
        lo_rate,
        up,
        up_rate,
    }
}

/// $s_1$ and $c$ of (2.11)–(2.12), then $\bar\xi_2$ of (3.1).
fn virtual_control(a: &AtTime, x1: f64) -> (f64, f64) {
    let width = a.up - a.lo;
    let e = x1 - a.yd;
    let nu = (e - a.lo) / width;
    let s1 = ((e - a.lo) / (a.up - e)).ln();
    let c = -a.lo_rate - nu * (a.up_rate - a.lo_rate);
    (s1, -5.0 * s1 - c + a.yd_dot)
}

/// The whole closed loop's right-hand side.
#[inline(always)]
fn rhs(a: &AtTime, y: &[f64; DIM], dy: &mut [f64; DIM]) {
    let (x1, x2, zeta, w) = (y[0], y[1], y[2], y[3]);
    let (s1, alpha) = virtual_control(a, x1);
    let zeta_rate = -20.0 * (zeta - alpha);

    // φ: centres j - 5, width 1, so E_j is quadratic in j with C = -1, q = e^{-2}.
    let j = ((0.5 * (x1 + x2) + 5.0).clamp(0.0, 10.0) + 0.5) as usize;
    let v = (x1 - (j as f64 - 5.0)) + (x2 - (j as f64 - 5.0));
    // Weights w_j ∝ φ_j, with Σ w and Σ θ w taken as they are made; φ = w / Σ w.
    let theta = &y[4..];
    let mut phi = [0.0; 11];
    phi[j] = 1.0;
    let (mut total, mut theta_w) = (1.0, theta[j]);
    let q = (-2.0f64).exp();
    let up = (v - 1.0).exp();
    let (mut ratio, mut weight) = (up, 1.0);
    for (p, th) in phi[j + 1..].iter_mut().zip(&theta[j + 1..]) {
        weight *= ratio;
        *p = weight;
        total += weight;
        theta_w += th * weight;
        ratio *= q;
    }
    // e^{-v-1} = q / e^{v-1}.
    let (mut ratio, mut weight) = (q / up, 1.0);
    for (p, th) in phi[..j].iter_mut().rev().zip(theta[..j].iter().rev()) {
        weight *= ratio;
        *p = weight;
        total += weight;
        theta_w += th * weight;
        ratio *= q;
    }
    let scale = 1.0 / total;
    let theta_phi = theta_w * scale;

    let sigma = w - x2;
    let (sp, sq) = if sigma == 0.0 {
        (0.0, 0.0)
    } else {
        let a = sigma.abs();
        let ap = (P1 * a.ln()).exp();
        (ap.copysign(sigma), (a * (a / ap)).copysign(sigma))
    };
    let fhat = -5.0 * sp - 5.0 * sq - 0.5 * sigma + theta_phi;
    let s2 = x2 - zeta + sigma;
    let mu = (-5.0 * s2 - fhat + zeta_rate - s1) / 5.0;
    let u = if mu >= 6.0 {
        5.0 * (mu - 6.0)
    } else if mu <= -6.0 {
        5.0 * (mu + 6.0)
    } else {
        0.0
    };

    dy[0] = x2;
    dy[1] = -2.0 * x2 - 10.0 * trig::sin(x1) + u + a.d;
    dy[2] = zeta_rate;
    dy[3] = fhat + 5.0 * mu;
    let c = -sigma * scale;
    for ((r, p), th) in dy[4..].iter_mut().zip(&phi).zip(theta) {
        *r = c * p - 0.5 * th;
    }
}

/// The hand-specialised RK4 loop; returns the state at 30 s.
fn hand_loop() -> [f64; DIM] {
    let mut y = [0.0; DIM];
    y[0] = INITIAL_STATE[0];
    y[1] = INITIAL_STATE[1];
    let mut start = at_time(0.0);
    y[2] = virtual_control(&start, y[0]).1;
    let (mut k1, mut k2, mut k3, mut k4, mut stage) =
        ([0.0; DIM], [0.0; DIM], [0.0; DIM], [0.0; DIM], [0.0; DIM]);
    let h = DT;
    for i in 0..STEPS {
        let t = i as f64 * DT;
        let mid = at_time(t + 0.5 * h);
        let end = at_time((i + 1) as f64 * DT);
        rhs(&start, &y, &mut k1);
        for k in 0..DIM {
            stage[k] = y[k] + 0.5 * h * k1[k];
        }
        rhs(&mid, &stage, &mut k2);
        for k in 0..DIM {
            stage[k] = y[k] + 0.5 * h * k2[k];
        }
        rhs(&mid, &stage, &mut k3);
        for k in 0..DIM {
            stage[k] = y[k] + h * k3[k];
        }
        rhs(&end, &stage, &mut k4);
        for k in 0..DIM {
            y[k] += h / 6.0 * (k1[k] + 2.0 * (k2[k] + k3[k]) + k4[k]);
        }
        start = end;
    }
    y
}

/// The general code on the same case: [`ClosedLoop`] through [`integrate`], sampling only the
/// end points (no recording).
fn general_loop() -> Vec<f64> {
    let mut cl = PaperCase::Proposed.closed_loop();
    let y0 = cl.initial_state(0.0, &INITIAL_STATE).unwrap();
    let mut last = Vec::new();
    integrate(
        Method::Rk4 { dt: DT },
        &mut cl,
        0.0,
        &y0,
        30.0,
        30.0,
        |_, y, _| {
            last.clear();
            last.extend_from_slice(y);
            Ok(())
        },
    )
    .unwrap();
    last
}

/// Stops unless both reach the same state: the comparison below is between equal work.
fn check_same_result() {
    let (hand, general) = (hand_loop(), general_loop());
    let worst = hand
        .iter()
        .zip(&general)
        .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
        .fold(0.0, f64::max);
    eprintln!("hand loop vs general code, final state: largest difference {worst:.1e} (relative to 1 + |y|)");
    assert!(
        worst <= 1e-9,
        "the hand loop computes something else: {worst:e}"
    );
}

/// Alternates the three variants for `rounds` rounds (every other round in reverse) and prints
/// the fastest run of each and the ratios: on a shared machine, whose speed drifts over seconds,
/// this comparison is steadier than criterion's one-group-after-another (round by round the
/// three see the same machine).
fn interleaved(rounds: usize) {
    let time = |f: &dyn Fn()| {
        let start = Instant::now();
        f();
        start.elapsed().as_secs_f64() * 1e3
    };
    let settings = paper::default_settings();
    let variants: [(&str, &dyn Fn()); 3] = [
        ("hand-specialised loop", &|| {
            black_box(hand_loop());
        }),
        ("general, no recording", &|| {
            black_box(general_loop());
        }),
        ("general, paper::run", &|| {
            black_box(paper::run(PaperCase::Proposed, &settings).unwrap());
        }),
    ];
    let mut ms = vec![Vec::new(); 3];
    let clock_before = common::clock_ghz();
    for round in 0..rounds {
        // Every other round in reverse order: no variant always runs just after the same one.
        for i in 0..variants.len() {
            let v = if round % 2 == 0 {
                i
            } else {
                variants.len() - 1 - i
            };
            ms[v].push(time(variants[v].1));
        }
    }
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    eprintln!(
        "interleaved, {rounds} rounds (fastest run); clock {clock_before:.2} GHz before, {:.2} after \
         (a chain of dependent 1-cycle operations: see benches/common)",
        common::clock_ghz()
    );
    for (v, (name, _)) in variants.iter().enumerate() {
        let pairwise: Vec<f64> = ms[v].iter().zip(&ms[0]).map(|(g, h)| g / h).collect();
        eprintln!(
            "  {name:<24} {:7.1} ms   / hand: {:.3} (fastest), {:.3} (median round)",
            min(&ms[v]),
            min(&ms[v]) / min(&ms[0]),
            median(pairwise)
        );
    }
}

fn main() {
    // One run of either loop alone, for a profiler: `handwritten hand` or `handwritten general`.
    match std::env::args().nth(1).as_deref() {
        Some("hand") => {
            black_box(hand_loop());
            return;
        }
        Some("general") => {
            black_box(general_loop());
            return;
        }
        _ => {}
    }
    check_same_result();
    // `cargo bench` passes --bench; `cargo test --features bench --benches` runs only the check
    // and one pass.
    if std::env::args().any(|a| a == "--bench") {
        // 30 rounds by default: on a shared machine the fastest of fewer runs still varies by
        // ±10% from one invocation to the next. `PPCTL_BENCH_ROUNDS=N` for another count.
        let rounds = match std::env::var("PPCTL_BENCH_ROUNDS") {
            Ok(v) => v
                .parse()
                .ok()
                .filter(|&n: &usize| n > 0)
                .unwrap_or_else(|| panic!("PPCTL_BENCH_ROUNDS={v:?}: expected a positive count")),
            Err(_) => 30,
        };
        interleaved(rounds);
    }
    let mut c = Criterion::default().configure_from_args();
    let mut g = c.benchmark_group("proposed case rk4 dt=1e-4 0-30 s");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("hand-specialised loop", |b| {
        b.iter(|| black_box(hand_loop()))
    });
    g.bench_function("general: ClosedLoop + integrate, no recording", |b| {
        b.iter(|| black_box(general_loop()))
    });
    g.bench_function("general: paper::run, 3001 samples recorded", |b| {
        let s = paper::default_settings();
        b.iter(|| black_box(paper::run(PaperCase::Proposed, &s).unwrap()))
    });
    g.finish();
    c.final_summary();
}
