//! Speed of one control-law evaluation and of the paper's `proposed` case.
//!
//! `cargo bench -p ppctl-sim --features bench --bench paper`
//!
//! - `proposed control law: mu and z'`: [`Controller::control`], $\mu$ and $\dot z$ given the
//!   state, $\xi_d$, $\dot\xi_d$ ($n = 2$, 11 rules), after $t_s$ and mid-funnel ($t = 5$);
//!   `every term` is [`Controller::evaluate`], which also returns the terms for recording.
//! - `proposed case 0-30 s`: [`paper::run`], the whole run with 3001 samples recorded, by RK4 at
//!   $dt = 10^{-4}$ and by Dormand–Prince at $r_{tol} = 10^{-8}$ with $a_{tol} = 10^{-10}$ and
//!   with scipy's default $a_{tol} = 10^{-6}$ (`benches/scipy_proposed.py` is the scipy side).
//!
//! `benches/handwritten.rs` compares the RK4 run with a loop hand-specialised to the case;
//! `benches/workload.rs` runs the same workloads once, for callgrind.

// criterion's macros define undocumented public functions.
#![allow(missing_docs)]

mod common;

use common::law_point;
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ppctl_core::controller::{Controller, ProposedController, QiuController};
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::paper::{self, PaperCase};
use std::time::Duration;

fn control_law(c: &mut Criterion) {
    let ctrl = ProposedController::<f64>::paper(15.0).unwrap();
    let (x, r, z) = law_point(&ctrl);
    let mut dz = [0.0; 13];
    c.bench_function("proposed control law: mu and z' (n = 2, 11 rules)", |b| {
        b.iter(|| {
            let mu = ctrl
                .control(
                    black_box(16.0),
                    black_box(&x),
                    black_box(r),
                    black_box(&z),
                    &mut dz,
                )
                .unwrap();
            black_box((mu, &mut dz));
        })
    });
    // Mid-funnel, where the bounds still move.
    c.bench_function("proposed control law: mu and z' at t = 5", |b| {
        b.iter(|| {
            let mu = ctrl
                .control(
                    black_box(5.0),
                    black_box(&[3.0, 0.7]),
                    black_box(r),
                    black_box(&z),
                    &mut dz,
                )
                .unwrap();
            black_box((mu, &mut dz));
        })
    });
    c.bench_function("proposed control law: every term (evaluate)", |b| {
        b.iter(|| {
            black_box(
                ctrl.evaluate(
                    black_box(16.0),
                    black_box(&x),
                    black_box(r),
                    black_box(&z),
                    &mut dz,
                )
                .unwrap(),
            )
        })
    });
    let qiu = QiuController::<f64>::paper(10.0).unwrap();
    let (x, r, zq) = law_point(&qiu);
    c.bench_function("qiu control law: mu and z' (n = 2, 11 rules)", |b| {
        b.iter(|| {
            let mu = qiu
                .control(
                    black_box(16.0),
                    black_box(&x),
                    black_box(r),
                    black_box(&zq),
                    &mut dz,
                )
                .unwrap();
            black_box((mu, &mut dz));
        })
    });
}

fn whole_case(c: &mut Criterion) {
    let mut g = c.benchmark_group("proposed case 0-30 s");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("rk4 dt=1e-4", |b| {
        let s = paper::default_settings();
        b.iter(|| black_box(paper::run(PaperCase::Proposed, &s).unwrap()))
    });
    // atol 1e-10 is ppctl's tight setting; 1e-6 is scipy's default, what `solve_ivp(...,
    // rtol=1e-8)` does (benches/scipy_proposed.py runs both).
    for atol in [1e-10, 1e-6] {
        g.bench_function(format!("dopri5 rtol=1e-8 atol={atol:e}"), |b| {
            let mut s = paper::default_settings();
            s.method = Method::Dopri5(Dopri5Settings {
                rtol: 1e-8,
                atol,
                ..Dopri5Settings::default()
            });
            b.iter(|| black_box(paper::run(PaperCase::Proposed, &s).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, control_law, whole_case);
criterion_main!(benches);
