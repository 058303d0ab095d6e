//! Fixed workloads for instruction counting: run under valgrind's callgrind, whose counts do
//! not depend on the machine's load the way timings do.
//!
//! ```text
//! cargo bench -p ppctl-sim --bench workload --no-run     # prints the binary's path
//! valgrind --tool=callgrind <that path> control 100000
//! valgrind --tool=callgrind <that path> control 200000   # the difference / 100000: one call
//! ```
//!
//! Workloads: `law` (the proposed law with every term, `evaluate`), `control` (the same, μ and
//! ż only), `anycontrol` (`control` through [`AnyController`], as the closed loop calls it),
//! `qiu` (Qiu's law, `evaluate`), `qiucontrol` (its `control`), each repeated as many times
//! as the second argument says (default 100 000) at the point of `benches/paper.rs`; `rk4`
//! and `dopri5`, the proposed case 0–30 s as `paper::run` records it (RK4 at dt = 1e-4;
//! Dormand–Prince at rtol 1e-8). `cargo bench` runs this target with `--bench` only, and then
//! it does nothing.

#![allow(missing_docs)]

mod common;

use common::law_point;
use ppctl_core::controller::{AnyController, Controller, ProposedController, QiuController};
use ppctl_sim::integrate::{Dopri5Settings, Method};
use ppctl_sim::paper::{self, PaperCase};
use std::hint::black_box;

fn repeat_law<C: Controller<f64>>(ctrl: &C, n: usize) {
    let (x, r, z) = law_point(ctrl);
    let mut dz = [0.0; 13];
    for _ in 0..n {
        black_box(
            ctrl.evaluate(black_box(16.0), black_box(&x), black_box(r), &z, &mut dz)
                .unwrap(),
        );
    }
}

fn repeat_control<C: Controller<f64>>(ctrl: &C, n: usize) {
    let (x, r, z) = law_point(ctrl);
    let mut dz = [0.0; 13];
    for _ in 0..n {
        black_box(
            ctrl.control(black_box(16.0), black_box(&x), black_box(r), &z, &mut dz)
                .unwrap(),
        );
        black_box(&mut dz);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // `cargo bench` runs every bench target with `--bench`; do nothing then.
    let Some(which) = args.get(1).filter(|a| !a.starts_with("--")) else {
        return;
    };
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    match which.as_str() {
        "law" => repeat_law(&ProposedController::<f64>::paper(15.0).unwrap(), n),
        "control" => repeat_control(&ProposedController::<f64>::paper(15.0).unwrap(), n),
        "anycontrol" => repeat_control(
            &AnyController::from(ProposedController::paper(15.0).unwrap()),
            n,
        ),
        "qiu" => repeat_law(&QiuController::<f64>::paper(10.0).unwrap(), n),
        "qiucontrol" => repeat_control(&QiuController::<f64>::paper(10.0).unwrap(), n),
        "rk4" => {
            let s = paper::default_settings();
            let run = paper::run(PaperCase::Proposed, &s).unwrap();
            assert!(run.is_complete(), "{:?}", run.outcome);
            eprintln!("{:?}", run.stats);
        }
        "dopri5" => {
            let mut s = paper::default_settings();
            s.method = Method::Dopri5(Dopri5Settings {
                rtol: 1e-8,
                atol: 1e-10,
                ..Dopri5Settings::default()
            });
            let run = paper::run(PaperCase::Proposed, &s).unwrap();
            assert!(run.is_complete(), "{:?}", run.outcome);
            eprintln!("{:?}", run.stats);
        }
        other => panic!(
            "unknown workload {other}: law, control, anycontrol, qiu, qiucontrol, rk4, dopri5"
        ),
    }
}
