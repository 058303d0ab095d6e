//! Writing a tree back as text (for derivatives); parsing the text gives the same tree.

use super::tree::{Bin, Node};

/// Binding strength as the parser sees it: sums 1, products 2, signs 3, powers 4, atoms 5.
pub(super) fn strength(n: &Node) -> u8 {
    match n {
        Node::Num(c) if c.is_finite() && c.is_sign_negative() => 3,
        Node::Num(_) | Node::Var(_) | Node::Call(..) => 5,
        Node::Neg(_) => 3,
        Node::Bin(Bin::Add | Bin::Sub, ..) => 1,
        Node::Bin(Bin::Mul | Bin::Div, ..) => 2,
        Node::Bin(Bin::Pow, ..) => 4,
    }
}

/// Writes `n`, in parentheses unless it binds at least as strongly as `min`.
pub(super) fn write_node(n: &Node, vars: &[String], min: u8, out: &mut String) {
    if strength(n) < min {
        out.push('(');
        write_node(n, vars, 0, out);
        out.push(')');
        return;
    }
    match n {
        Node::Num(c) => write_num(*c, out),
        Node::Var(i) => out.push_str(&vars[*i]),
        Node::Neg(a) => {
            out.push('-');
            write_node(a, vars, 4, out);
        }
        Node::Bin(op, a, b) => {
            // Left-associative operators need a stronger right operand; `^` the reverse.
            let (left, right) = match op {
                Bin::Add | Bin::Sub => (1, 2),
                Bin::Mul | Bin::Div => (2, 3),
                Bin::Pow => (5, 3),
            };
            write_node(a, vars, left, out);
            out.push_str(op.symbol());
            write_node(b, vars, right, out);
        }
        Node::Call(f, a) => {
            out.push_str(f.name());
            out.push('(');
            write_node(a, vars, 0, out);
            out.push(')');
        }
    }
}

/// Shortest text that parses back to exactly `c`.
pub(super) fn write_num(c: f64, out: &mut String) {
    use std::fmt::Write;
    let _ = if c.is_nan() {
        write!(out, "(0/0)")
    } else if c.is_infinite() {
        write!(out, "({}1/0)", if c < 0.0 { "-" } else { "" })
    } else if c == 0.0 || (1e-4..1e16).contains(&c.abs()) {
        write!(out, "{c}")
    } else {
        write!(out, "{c:e}")
    };
}

#[cfg(test)]
mod tests {
    use crate::expr::test_support::parse;

    #[test]
    fn derivative_texts_are_readable() {
        let d = |text: &str| parse(text, &["t"]).derivative("t").unwrap();
        assert_eq!(d("sin(t)").text(), "cos(t)");
        assert_eq!(d("3*t^2 + 7").text(), "6*t");
        assert_eq!(d("exp(-t)").text(), "-exp(-t)");
        assert_eq!(d("t*sin(t)").text(), "sin(t) + t*cos(t)");
        assert_eq!(d("1/t").text(), "-1/t^2");
        assert_eq!(d("4").text(), "0");
    }
}
