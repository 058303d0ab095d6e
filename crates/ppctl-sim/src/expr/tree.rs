//! The expression tree and its operators: what the parser builds, the derivative rewrites,
//! the printer writes and the compiler translates.

use crate::trig;

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Node {
    Num(f64),
    /// Index into the variable list.
    Var(usize),
    Neg(Box<Node>),
    Bin(Bin, Box<Node>, Box<Node>),
    Call(Func, Box<Node>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl Bin {
    #[inline(always)]
    pub(super) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => a.powf(b),
        }
    }

    pub(super) fn symbol(self) -> &'static str {
        match self {
            Bin::Add => " + ",
            Bin::Sub => " - ",
            Bin::Mul => "*",
            Bin::Div => "/",
            Bin::Pow => "^",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Log10,
    Sqrt,
    Abs,
    Signum,
}

pub(super) const FUNCS: [(&str, Func); 15] = [
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("asin", Func::Asin),
    ("acos", Func::Acos),
    ("atan", Func::Atan),
    ("sinh", Func::Sinh),
    ("cosh", Func::Cosh),
    ("tanh", Func::Tanh),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("log10", Func::Log10),
    ("sqrt", Func::Sqrt),
    ("abs", Func::Abs),
    ("signum", Func::Signum),
];

impl Func {
    pub(super) fn lookup(name: &str) -> Option<Func> {
        FUNCS.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
    }

    pub(super) fn name(self) -> &'static str {
        FUNCS
            .iter()
            .find(|(_, f)| *f == self)
            .map_or("?", |&(n, _)| n)
    }

    #[inline(always)]
    pub(super) fn apply(self, a: f64) -> f64 {
        match self {
            Func::Sin => trig::sin(a),
            Func::Cos => trig::cos(a),
            Func::Tan => a.tan(),
            Func::Asin => a.asin(),
            Func::Acos => a.acos(),
            Func::Atan => a.atan(),
            Func::Sinh => a.sinh(),
            Func::Cosh => a.cosh(),
            Func::Tanh => a.tanh(),
            Func::Exp => a.exp(),
            Func::Ln => a.ln(),
            Func::Log10 => a.log10(),
            Func::Sqrt => a.sqrt(),
            Func::Abs => a.abs(),
            Func::Signum => sign(a),
        }
    }
}

/// −1, 0 or 1, and NaN for NaN: the sign of analysis, not `f64::signum` (which gives 1 at 0).
pub(super) fn sign(a: f64) -> f64 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else {
        a
    }
}

pub(super) fn depth(n: &Node) -> usize {
    match n {
        Node::Num(_) | Node::Var(_) => 1,
        Node::Neg(a) | Node::Call(_, a) => 1 + depth(a),
        Node::Bin(_, a, b) => 1 + depth(a).max(depth(b)),
    }
}

pub(super) fn mark_used(n: &Node, used: &mut [bool]) {
    match n {
        Node::Num(_) => {}
        Node::Var(i) => used[*i] = true,
        Node::Neg(a) | Node::Call(_, a) => mark_used(a, used),
        Node::Bin(_, a, b) => {
            mark_used(a, used);
            mark_used(b, used);
        }
    }
}

pub(super) fn uses_var(n: &Node, v: usize) -> bool {
    match n {
        Node::Num(_) => false,
        Node::Var(i) => *i == v,
        Node::Neg(a) | Node::Call(_, a) => uses_var(a, v),
        Node::Bin(_, a, b) => uses_var(a, v) || uses_var(b, v),
    }
}
