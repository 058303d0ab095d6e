//! Constructors that simplify as they build: number-only subtrees are folded with the very
//! operations evaluation uses (so folding never changes a value), and the derivative's
//! constructors drop the `0*a`, `1*a`, `a+0` its rules produce.

use super::tree::{Bin, Func, Node};

// Constructors that fold number-only subtrees with the very operations `eval` uses, so
// folding never changes a value.

pub(super) fn neg(a: Node) -> Node {
    match a {
        Node::Num(c) => Node::Num(-c),
        a => Node::Neg(Box::new(a)),
    }
}

pub(super) fn bin(op: Bin, a: Node, b: Node) -> Node {
    match (&a, &b) {
        (Node::Num(x), Node::Num(y)) => Node::Num(op.apply(*x, *y)),
        _ => Node::Bin(op, Box::new(a), Box::new(b)),
    }
}

pub(super) fn call(f: Func, a: Node) -> Node {
    match a {
        Node::Num(c) => Node::Num(f.apply(c)),
        a => Node::Call(f, Box::new(a)),
    }
}

pub(super) fn is_num(n: &Node, c: f64) -> bool {
    matches!(n, Node::Num(x) if *x == c)
}

// Simplifying constructors for derivatives: the identities below (notably `0*a = 0`) are
// exact wherever `a` is finite.

pub(super) fn s_add(a: Node, b: Node) -> Node {
    if is_num(&a, 0.0) {
        b
    } else if is_num(&b, 0.0) {
        a
    } else {
        bin(Bin::Add, a, b)
    }
}

pub(super) fn s_sub(a: Node, b: Node) -> Node {
    if is_num(&b, 0.0) {
        a
    } else if is_num(&a, 0.0) {
        s_neg(b)
    } else {
        bin(Bin::Sub, a, b)
    }
}

pub(super) fn s_neg(a: Node) -> Node {
    match a {
        Node::Neg(inner) => *inner,
        a => neg(a),
    }
}

pub(super) fn s_mul(a: Node, b: Node) -> Node {
    if is_num(&a, 0.0) || is_num(&b, 0.0) {
        return Node::Num(0.0);
    } else if is_num(&a, 1.0) {
        return b;
    } else if is_num(&b, 1.0) {
        return a;
    } else if is_num(&a, -1.0) {
        return s_neg(b);
    } else if is_num(&b, -1.0) {
        return s_neg(a);
    }
    match (a, b) {
        // Numbers first, and merged: `3*(2*a)` becomes `6*a`.
        (Node::Num(c), Node::Bin(Bin::Mul, k, x)) if matches!(*k, Node::Num(_)) => {
            let Node::Num(k) = *k else { unreachable!() };
            bin(Bin::Mul, Node::Num(c * k), *x)
        }
        (a, b @ Node::Num(_)) if !matches!(a, Node::Num(_)) => s_mul(b, a),
        (a, b) => bin(Bin::Mul, a, b),
    }
}

pub(super) fn s_div(a: Node, b: Node) -> Node {
    if is_num(&a, 0.0) {
        Node::Num(0.0)
    } else if is_num(&b, 1.0) {
        a
    } else {
        bin(Bin::Div, a, b)
    }
}

pub(super) fn s_pow(a: Node, b: Node) -> Node {
    if is_num(&b, 1.0) {
        a
    } else if is_num(&b, 0.0) {
        Node::Num(1.0)
    } else {
        bin(Bin::Pow, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_fold_and_identities_drop() {
        let x = || Node::Var(0);
        assert_eq!(
            bin(Bin::Add, Node::Num(1.0), Node::Num(2.0)),
            Node::Num(3.0)
        );
        assert_eq!(neg(Node::Num(2.0)), Node::Num(-2.0));
        assert_eq!(call(Func::Sin, Node::Num(0.0)), Node::Num(0.0));
        assert_eq!(s_add(Node::Num(0.0), x()), x());
        assert_eq!(s_sub(Node::Num(0.0), x()), neg(x()));
        assert_eq!(s_mul(Node::Num(0.0), x()), Node::Num(0.0));
        assert_eq!(s_mul(x(), Node::Num(-1.0)), neg(x()));
        assert_eq!(s_neg(neg(x())), x());
        assert_eq!(s_div(x(), Node::Num(1.0)), x());
        assert_eq!(s_pow(x(), Node::Num(0.0)), Node::Num(1.0));
        // Numbers first, and merged: `3*(x*2)` becomes `6*x`.
        let six_x = bin(Bin::Mul, Node::Num(6.0), x());
        assert_eq!(s_mul(Node::Num(3.0), s_mul(x(), Node::Num(2.0))), six_x);
    }
}
