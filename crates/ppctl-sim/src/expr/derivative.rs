//! Symbolic differentiation on the tree: the rules of the module's function table, built
//! with the simplifying constructors.

use super::simplify::{bin, call, is_num, s_add, s_div, s_mul, s_neg, s_pow, s_sub};
use super::tree::{uses_var, Bin, Func, Node};
use std::f64::consts;

/// $\partial n / \partial x_v$.
pub(super) fn diff(n: &Node, v: usize) -> Node {
    match n {
        Node::Num(_) => Node::Num(0.0),
        Node::Var(i) => Node::Num(if *i == v { 1.0 } else { 0.0 }),
        Node::Neg(a) => s_neg(diff(a, v)),
        Node::Bin(op, a, b) => {
            let (a, b) = (&**a, &**b);
            match op {
                Bin::Add => s_add(diff(a, v), diff(b, v)),
                Bin::Sub => s_sub(diff(a, v), diff(b, v)),
                Bin::Mul => s_add(s_mul(diff(a, v), b.clone()), s_mul(a.clone(), diff(b, v))),
                Bin::Div => {
                    let (da, db) = (diff(a, v), diff(b, v));
                    if is_num(&db, 0.0) {
                        s_div(da, b.clone())
                    } else {
                        // (a/b)' = (a' b - a b') / b^2
                        s_div(
                            s_sub(s_mul(da, b.clone()), s_mul(a.clone(), db)),
                            s_pow(b.clone(), Node::Num(2.0)),
                        )
                    }
                }
                Bin::Pow => diff_pow(a, b, v),
            }
        }
        Node::Call(f, a) => {
            let da = diff(a, v);
            if is_num(&da, 0.0) {
                return Node::Num(0.0);
            }
            let a = (**a).clone();
            let square = |x: Node| s_pow(x, Node::Num(2.0));
            let one_minus_square = |x: Node| s_sub(Node::Num(1.0), square(x));
            match f {
                Func::Sin => s_mul(call(Func::Cos, a), da),
                Func::Cos => s_mul(s_neg(call(Func::Sin, a)), da),
                Func::Tan => s_div(da, square(call(Func::Cos, a))),
                Func::Asin => s_div(da, call(Func::Sqrt, one_minus_square(a))),
                Func::Acos => s_neg(s_div(da, call(Func::Sqrt, one_minus_square(a)))),
                Func::Atan => s_div(da, s_add(Node::Num(1.0), square(a))),
                Func::Sinh => s_mul(call(Func::Cosh, a), da),
                Func::Cosh => s_mul(call(Func::Sinh, a), da),
                Func::Tanh => s_div(da, square(call(Func::Cosh, a))),
                Func::Exp => s_mul(call(Func::Exp, a), da),
                Func::Ln => s_div(da, a),
                Func::Log10 => s_div(da, s_mul(a, Node::Num(consts::LN_10))),
                Func::Sqrt => s_div(da, s_mul(Node::Num(2.0), call(Func::Sqrt, a))),
                Func::Abs => s_mul(call(Func::Signum, a), da),
                // Zero almost everywhere; the jump at 0 has no derivative to give.
                Func::Signum => Node::Num(0.0),
            }
        }
    }
}

/// $(a^b)'$, with the cheaper rules when the base or the exponent is constant in $x_v$.
pub(super) fn diff_pow(a: &Node, b: &Node, v: usize) -> Node {
    let power = || bin(Bin::Pow, a.clone(), b.clone());
    match (uses_var(a, v), uses_var(b, v)) {
        (false, false) => Node::Num(0.0),
        // (a^b)' = b a^(b-1) a'
        (true, false) => s_mul(
            s_mul(
                b.clone(),
                s_pow(a.clone(), s_sub(b.clone(), Node::Num(1.0))),
            ),
            diff(a, v),
        ),
        // (a^b)' = a^b ln(a) b'
        (false, true) => s_mul(s_mul(power(), call(Func::Ln, a.clone())), diff(b, v)),
        // (a^b)' = a^b (b' ln(a) + b a'/a)
        (true, true) => s_mul(
            power(),
            s_add(
                s_mul(diff(b, v), call(Func::Ln, a.clone())),
                s_div(s_mul(b.clone(), diff(a, v)), a.clone()),
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::test_support::{central_difference, close, parse};
    use proptest::prelude::*;

    const IN_T: [&str; 19] = [
        "sin(t)",
        "0.5*sin(2*t) + 0.1*t^2",
        "exp(-t)*cos(3*t)",
        "3.5",
        "pi*e",
        "tan(0.2*t)",
        "asin(0.5*sin(t)) + acos(0.3*cos(t))",
        "atan(t) - t/(1 + t^2)",
        "sinh(0.5*t)*cosh(0.3*t) - tanh(t)",
        "ln(2 + sin(t)) + log10(3 + cos(t))",
        "sqrt(1 + t^2)",
        "abs(t)*t",
        "signum(t) + t",
        "2^t",
        "(2 + sin(t))^(1 + 0.5*cos(t))",
        "(1 + t^2)^-1.5",
        "-(t - 1)^3/(2 + t^2)",
        "1/(3 + sin(t))",
        "-t^2 - -t",
    ];

    proptest! {
        #[test]
        fn derivative_matches_central_difference(t in -5.0..5.0_f64) {
            // Keep off the kinks of abs and signum.
            prop_assume!(t.abs() > 1e-3);
            for text in IN_T {
                let e = parse(text, &["t"]);
                let d = e.derivative("t").unwrap();
                let (exact, numeric) = (d.eval(&[t]), central_difference(&e, 0, &[t]));
                prop_assert!(
                    close(exact, numeric, 1e-6),
                    "{} at t={}: d/dt = {} ({}), difference quotient {}",
                    text, t, exact, d.text(), numeric
                );
                // The written derivative parses back to the same function.
                let again = parse(d.text(), &["t"]);
                prop_assert!(close(again.eval(&[t]), exact, 1e-14), "{}", d.text());
            }
            prop_assert_eq!(parse("3.5", &["t"]).derivative("t").unwrap().eval(&[t]), 0.0);
        }

        #[test]
        fn partial_derivatives_match_central_difference(
            t in -3.0..3.0_f64, x1 in -3.0..3.0_f64, x2 in -3.0..3.0_f64,
        ) {
            let cases = [
                "-2*x2 - 10*sin(x1)",
                "x1^2*exp(-t)",
                "x1*x2/(1 + t^2) - cos(x1*x2*t)",
                "(2 + x1^2)^(0.5*x2) + exp(t*x1)",
            ];
            let args = [t, x2, x1];
            for text in cases {
                let e = parse(text, &["t", "x2", "x1"]);
                for (v, name) in ["t", "x2", "x1"].iter().enumerate() {
                    let d = e.derivative(name).unwrap();
                    let (exact, numeric) = (d.eval(&args), central_difference(&e, v, &args));
                    prop_assert!(
                        close(exact, numeric, 1e-6),
                        "d({})/d{} = {} -> {} vs {}", text, name, d.text(), exact, numeric
                    );
                }
            }
        }

        #[test]
        fn second_derivative_matches_central_difference(t in -4.0..4.0_f64) {
            let e = parse("0.5*sin(2*t) + 0.1*t^2", &["t"]);
            let d = e.derivative("t").unwrap();
            let dd = d.derivative("t").unwrap();
            prop_assert!(close(dd.eval(&[t]), central_difference(&d, 0, &[t]), 1e-6));
            prop_assert!(close(dd.eval(&[t]), -2.0 * (2.0 * t).sin() + 0.2, 1e-12));
        }
    }
}
