//! Compilation of the tree to code for an accumulator machine, operands ordered by
//! Sethi–Ullman numbering so that the stack stays shallow.

use super::tree::{Bin, Func, Node};

/// Integer exponents compiled to `powi` (exact enough, and much faster than `powf`).
const MAX_POWI: f64 = 16.0;

/// A number or a variable: an operand that needs no stack slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Leaf {
    Num(f64),
    Var(usize),
}

impl Leaf {
    pub(super) fn of(n: &Node) -> Option<Leaf> {
        match n {
            Node::Num(c) => Some(Leaf::Num(*c)),
            Node::Var(i) => Some(Leaf::Var(*i)),
            _ => None,
        }
    }
}

/// Instructions of an accumulator machine: `acc` is the top of the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Op {
    /// Pushes `acc`, then loads the leaf into it.
    Push(Leaf),
    Neg,
    Call(Func),
    Powi(i32),
    /// `acc = popped op acc` (the left operand was computed first).
    Bin(Bin),
    /// `acc = acc op popped` (the right operand was computed first).
    BinRev(Bin),
    /// `acc = acc op leaf`.
    BinLeaf(Bin, Leaf),
    /// `acc = leaf op acc`.
    LeafBin(Bin, Leaf),
}

pub(super) fn small_integer(n: &Node) -> Option<i32> {
    match n {
        Node::Num(c) if c.fract() == 0.0 && c.abs() <= MAX_POWI => Some(*c as i32),
        _ => None,
    }
}

/// Code for `n` and the stack slots it needs, `acc` included (its Sethi–Ullman number, where
/// a leaf operand of a binary operator costs no slot).
pub(super) fn compile(n: &Node) -> (Vec<Op>, usize) {
    let unary = |a: &Node, op: Op| {
        let (mut code, need) = compile(a);
        code.push(op);
        (code, need)
    };
    match n {
        Node::Num(c) => (vec![Op::Push(Leaf::Num(*c))], 1),
        Node::Var(i) => (vec![Op::Push(Leaf::Var(*i))], 1),
        Node::Neg(a) => unary(a, Op::Neg),
        Node::Call(f, a) => unary(a, Op::Call(*f)),
        Node::Bin(op, a, b) => {
            if let (Bin::Pow, Some(k)) = (op, small_integer(b)) {
                return unary(a, Op::Powi(k));
            }
            if let Some(leaf) = Leaf::of(b) {
                return unary(a, Op::BinLeaf(*op, leaf));
            }
            if let Some(leaf) = Leaf::of(a) {
                return unary(b, Op::LeafBin(*op, leaf));
            }
            let (mut first, need_a) = compile(a);
            let (mut second, need_b) = compile(b);
            let need = if need_a == need_b {
                need_a + 1
            } else {
                need_a.max(need_b)
            };
            if need_a >= need_b {
                first.append(&mut second);
                first.push(Op::Bin(*op));
                (first, need)
            } else {
                second.append(&mut first);
                second.push(Op::BinRev(*op));
                (second, need)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::test_support::{grid, parse, same, walk, TXX};

    #[test]
    fn deep_stacks_evaluate_like_the_tree() {
        // A balanced tree of non-leaf operands of height k needs k + 1 slots.
        fn balanced(k: usize, i: &mut usize) -> String {
            if k == 0 {
                *i += 1;
                return format!("sin({}*x1 + t)", *i);
            }
            let op = ["-", "/", "*", "+", "^"][k % 5];
            format!("({} {op} {})", balanced(k - 1, i), balanced(k - 1, i))
        }
        for k in [0, 2, 3, 4, 6, 7, 8, 10] {
            let e = parse(&balanced(k, &mut 0), &TXX);
            assert_eq!(e.need, k + 1);
            for [t, x1, x2] in grid() {
                let args = [0.1 * t, 0.2 * x1, x2];
                assert!(same(e.eval(&args), walk(&e.tree, &args)), "k = {k}");
            }
        }
    }
}
