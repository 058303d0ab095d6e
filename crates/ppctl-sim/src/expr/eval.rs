//! The accumulator machine that runs compiled code: allocation-free, its stack a local array.

use super::compile::{Leaf, Op};

impl Leaf {
    #[inline(always)]
    fn value(self, args: &[f64]) -> f64 {
        match self {
            Leaf::Num(c) => c,
            Leaf::Var(i) => args[i],
        }
    }
}

/// Runs `code` on the arguments `args` with `N` slots, `N` a power of two at least the slots
/// the code needs.
#[inline(always)]
pub(super) fn run<const N: usize>(code: &[Op], args: &[f64]) -> f64 {
    // The top of the stack lives in `acc`; the values below it in `spill[..depth]`.
    let mut acc = 0.0_f64;
    let mut spill = [0.0_f64; N];
    let mut depth = 0;
    for op in code.iter() {
        // Masking is a no-op (compilation proved depth < N) that drops bounds checks.
        match *op {
            Op::Push(leaf) => {
                spill[depth & (N - 1)] = acc;
                depth += 1;
                acc = leaf.value(args);
            }
            Op::Neg => acc = -acc,
            Op::Call(f) => acc = f.apply(acc),
            Op::Powi(k) => acc = acc.powi(k),
            Op::Bin(b) => {
                depth -= 1;
                acc = b.apply(spill[depth & (N - 1)], acc);
            }
            Op::BinRev(b) => {
                depth -= 1;
                acc = b.apply(acc, spill[depth & (N - 1)]);
            }
            Op::BinLeaf(b, leaf) => acc = b.apply(acc, leaf.value(args)),
            Op::LeafBin(b, leaf) => acc = b.apply(leaf.value(args), acc),
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use crate::expr::test_support::{parse, TXX};
    use crate::expr::Expr;
    use std::hint::black_box;

    #[test]
    fn division_by_zero_evaluates_to_a_non_finite_value() {
        let e = parse("1/(t-t)", &["t"]);
        assert!(!e.eval(&[0.7]).is_finite());
        assert!(parse("0/(t-t)", &["t"]).eval(&[1.0]).is_nan());
        assert!(parse("ln(t)", &["t"]).eval(&[-1.0]).is_nan());
        assert_eq!(parse("1/0", &["t"]).eval(&[0.0]), f64::INFINITY);
    }

    #[test]
    fn eval_does_not_allocate() {
        // The counting allocator is live in this binary: parsing allocates.
        let parsing = allocation_counter::measure(|| {
            black_box(Expr::parse("sin(t)", &["t"]).unwrap());
        });
        assert!(parsing.count_total > 0);
        let cases: [(&str, &[&str]); 3] = [
            ("-2*x2 - 10*sin(x1)", &TXX),
            ("3*sin(2*pi*t)", &["t"]),
            ("x1^2*exp(-t) + (x2 - (t - (x1 - (x2 - (t*x1)))))^2.5", &TXX),
        ];
        for (text, vars) in cases {
            let e = parse(text, vars);
            let d = e.derivative("t").unwrap();
            let args = [0.3, -1.2, 2.0];
            let info = allocation_counter::measure(|| {
                for _ in 0..1000 {
                    black_box(e.eval(black_box(&args)));
                    black_box(d.eval(black_box(&args)));
                }
            });
            assert_eq!(info.count_total, 0, "{text}");
        }
    }
}
