//! What the stages' tests share: the variable list, a parse that panics with the message,
//! tolerances, a grid of points, the tree evaluated directly and a difference quotient.

use super::compile::small_integer;
use super::tree::{Bin, Node};
use super::Expr;

pub(super) const TXX: [&str; 3] = ["t", "x1", "x2"];

pub(super) fn parse(text: &str, vars: &[&str]) -> Expr {
    Expr::parse(text, vars).unwrap_or_else(|e| panic!("{e}"))
}

pub(super) fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Equal, or both NaN.
pub(super) fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

pub(super) fn grid() -> Vec<[f64; 3]> {
    let values = [-2.7, -1.0, -0.3, 0.0, 0.45, 1.0, 2.2, 3.9];
    let mut points = Vec::new();
    for &t in &values {
        for &x1 in &values {
            for &x2 in &values {
                points.push([t, x1, x2]);
            }
        }
    }
    points
}

/// The tree evaluated directly: what the compiled code must reproduce.
pub(super) fn walk(n: &Node, args: &[f64]) -> f64 {
    match n {
        Node::Num(c) => *c,
        Node::Var(i) => args[*i],
        Node::Neg(a) => -walk(a, args),
        Node::Call(f, a) => f.apply(walk(a, args)),
        Node::Bin(Bin::Pow, a, b) if small_integer(b).is_some() => {
            walk(a, args).powi(small_integer(b).unwrap_or(0))
        }
        Node::Bin(op, a, b) => op.apply(walk(a, args), walk(b, args)),
    }
}

/// Central difference of `e` in variable `v` at `args`.
pub(super) fn central_difference(e: &Expr, v: usize, args: &[f64]) -> f64 {
    let h = 1e-6 * (1.0 + args[v].abs());
    let (mut up, mut down) = (args.to_vec(), args.to_vec());
    up[v] += h;
    down[v] -= h;
    (e.eval(&up) - e.eval(&down)) / (2.0 * h)
}
