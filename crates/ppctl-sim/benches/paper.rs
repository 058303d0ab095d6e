//! Speed of the paper's `proposed` case and of one control-law evaluation.
//!
//! `cargo bench -p ppctl-sim --bench paper`

// criterion's macros define undocumented public functions.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ppctl_core::controller::{Controller, ProposedController, QiuController, Reference};
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::paper::{self, PaperCase};
use std::time::Duration;

fn control_law(c: &mut Criterion) {
    let ctrl = ProposedController::<f64>::paper(15.0).unwrap();
    let x = [0.51, 0.7];
    let r = Reference {
        yd: 0.5,
        yd_dot: 0.8,
    };
    let mut z = [0.0; 13];
    let mut dz = [0.0; 13];
    ctrl.initial_state(
        0.0,
        &[5.0, 0.2],
        Reference {
            yd: 0.0,
            yd_dot: 1.0,
        },
        &mut z,
    )
    .unwrap();
    for (j, th) in z[2..].iter_mut().enumerate() {
        *th = 0.1 * j as f64;
    }
    c.bench_function("proposed control law (n = 2, 11 rules)", |b| {
        b.iter(|| {
            black_box(
                ctrl.evaluate(black_box(16.0), black_box(&x), black_box(r), &z, &mut dz)
                    .unwrap(),
            )
        })
    });
    let qiu = QiuController::<f64>::paper(10.0).unwrap();
    let mut zq = [0.0; 13];
    qiu.initial_state(
        0.0,
        &[5.0, 0.2],
        Reference {
            yd: 0.0,
            yd_dot: 1.0,
        },
        &mut zq,
    )
    .unwrap();
    c.bench_function("qiu control law (n = 2, 11 rules)", |b| {
        b.iter(|| {
            black_box(
                qiu.evaluate(black_box(16.0), black_box(&x), black_box(r), &zq, &mut dz)
                    .unwrap(),
            )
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
    g.bench_function("dopri5 rtol=1e-8", |b| {
        let mut s = paper::default_settings();
        s.method = Method::Dopri5(Dopri5Settings {
            rtol: 1e-8,
            atol: 1e-10,
            ..Dopri5Settings::default()
        });
        b.iter(|| black_box(paper::run(PaperCase::Proposed, &s).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, control_law, whole_case);
criterion_main!(benches);
