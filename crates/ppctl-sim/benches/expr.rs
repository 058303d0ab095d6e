//! Speed of a user expression's evaluation against the same formula written in Rust.
//!
//! `cargo bench -p ppctl-sim --features bench --bench expr`
//!
//! - `expr eval`: [`Expr::eval`] of the drift `-2*x2 - 10*sin(x1)` of the paper's manipulator;
//! - `native`: the same drift as a Rust expression, the floor an interpreter is measured by;
//! - `expr eval, derivative`: its partial derivative in `x1`, compiled the same way.

// criterion's macros define undocumented public functions.
#![allow(missing_docs)]

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ppctl_sim::expr::Expr;
use ppctl_sim::trig;

fn eval(c: &mut Criterion) {
    let vars = ["t", "x1", "x2"];
    let f = Expr::parse("-2*x2 - 10*sin(x1)", &vars).unwrap();
    let df = f.derivative("x1").unwrap();
    let args = [0.0, 0.37, 0.5];
    c.bench_function("expr eval: -2*x2 - 10*sin(x1)", |b| {
        b.iter(|| f.eval(black_box(&args)))
    });
    c.bench_function("native: -2*x2 - 10*sin(x1)", |b| {
        b.iter(|| {
            let [_, x1, x2] = black_box(args);
            -2.0 * x2 - 10.0 * trig::sin(x1)
        })
    });
    c.bench_function("expr eval, derivative in x1", |b| {
        b.iter(|| df.eval(black_box(&args)))
    });
}

criterion_group!(benches, eval);
criterion_main!(benches);
