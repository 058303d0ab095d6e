//! User expressions such as the drift $f(t, x_1, \dots, x_n)$, the disturbance $d(t, x)$ and the
//! reference $y_d(t)$: parsed once, differentiated symbolically, evaluated without allocating.
//!
//! The reference text `3*sin(2*pi*t)`, for instance, becomes
//!
//! $$y_d(t) = 3\sin(2\pi t), \qquad \dot y_d(t) = \frac{\partial y_d}{\partial t}(t) = 6\pi\cos(2\pi t).$$
//!
//! ```
//! use ppctl_sim::expr::Expr;
//!
//! // Variables are given in our order; `eval` takes its arguments in that order.
//! let f = Expr::parse("-2*x2 - 10*sin(x1)", &["t", "x1", "x2"])?;
//! assert_eq!(f.eval(&[0.0, 0.0, 1.0]), -2.0);
//!
//! let yd = Expr::parse("3*sin(2*pi*t)", &["t"])?;
//! let yd_dot = yd.derivative("t")?;
//! assert!((yd_dot.eval(&[0.0]) - 6.0 * std::f64::consts::PI).abs() < 1e-12);
//!
//! let err = Expr::parse("sin(t) + x3", &["t", "x1", "x2"]).unwrap_err();
//! assert_eq!(
//!     err.to_string(),
//!     "in `sin(t) + x3`: unknown variable `x3` at column 10 (allowed: t, x1, x2)"
//! );
//! # Ok::<(), ppctl_sim::expr::ExprError>(())
//! ```
//!
//! # Syntax
//!
//! Whitespace may stand between any two tokens. Columns in error messages count characters
//! from 1.
//!
//! | write | meaning | notes |
//! |---|---|---|
//! | `2`, `0.5`, `.5`, `1e-3`, `2.5E+4` | a number | |
//! | `t`, `x1`, `x2`, … | a variable | only the names allowed where the expression is used; any other name is an error naming it and its column |
//! | `pi`, `e` | $\pi$, Euler's $e$ | a variable of the same name wins: with variables `t, e`, `e` is the variable (`2e3` stays the number 2000) |
//! | `a + b`, `a - b` | sum, difference | lowest precedence, left to right: `a - b - c` is $(a-b)-c$ |
//! | `a * b`, `a / b` | product, quotient | left to right; the `*` is required: `2t`, `2 sin(t)` are errors |
//! | `-a`, `+a` | sign | binds looser than `^`: `-t^2` is $-(t^2)$; `2^-t` is $2^{-t}$ |
//! | `a ^ b` | power $a^b$ | binds tightest, right to left: `2^3^2` is $2^9$; `**` is an error |
//! | `(a)` | grouping | |
//! | `sin(a)`, … | a function of one argument (below) | parentheses required: `sin t` is an error |
//!
//! | function | meaning | derivative used by [`Expr::derivative`] |
//! |---|---|---|
//! | `sin(a)`, `cos(a)`, `tan(a)` | trigonometric, radians | $\cos a$, $-\sin a$, $1/\cos^2 a$ |
//! | `asin(a)`, `acos(a)`, `atan(a)` | inverse trigonometric | $1/\sqrt{1-a^2}$, $-1/\sqrt{1-a^2}$, $1/(1+a^2)$ |
//! | `sinh(a)`, `cosh(a)`, `tanh(a)` | hyperbolic | $\cosh a$, $\sinh a$, $1/\cosh^2 a$ |
//! | `exp(a)` | $e^a$ | $e^a$ |
//! | `ln(a)` | natural logarithm | $1/a$ |
//! | `log10(a)` | base-10 logarithm | $1/(a \ln 10)$ |
//! | `sqrt(a)` | square root | $1/(2\sqrt a)$ |
//! | `abs(a)` | $\lvert a \rvert$ | $\operatorname{signum}(a)$ |
//! | `signum(a)` | $-1$, $0$ or $1$; **0 at 0** (unlike Rust's `f64::signum`) | $0$ |
//!
//! `log` is refused as ambiguous: write `ln` or `log10`. Evaluation never fails: outside a
//! function's domain, or on division by zero (`1/(t-t)`), the value is NaN or infinite, and
//! callers check [`f64::is_finite`].
//!
//! # Evaluation
//!
//! Parsing builds a tree (folding subtrees made only of numbers) and compiles it to code for
//! an accumulator machine: the top of the stack is a local, the values below it a local array
//! of at most 32. A number or variable operand of a binary operator is fused into the
//! instruction; other operands are ordered by Sethi–Ullman numbering (the one needing the
//! deeper stack goes first, with a reversed operator where order matters), so $n$ leaves need
//! at most $\log_2 n + 1$ slots and every expression fits. [`Expr::eval`] thus allocates
//! nothing, and [`Expr`] is `Send + Sync` with no interior mutability. Derivatives are taken
//! on the tree and compiled the same way.

// Why not a crate: exmex 0.21 (the well-kept one that differentiates) reads `-t^2` as `(-t)^2` and
// `2^3^2` as `(2^3)^2`, rejects `1e-3`, reports no error positions, numbers variables
// alphabetically, and its evaluation allocates beyond 32 nodes.

use crate::trig;
use std::f64::consts;
use std::fmt;

/// Slots of the evaluation stack; Sethi–Ullman ordering needs $\log_2(\text{leaves}) + 1$.
const STACK: usize = 32;
/// Deepest tree a parsed text may give (guards the recursive passes against stack overflow).
const MAX_PARSED_DEPTH: usize = 200;
/// Deepest tree a derivative may give; derivatives grow a tree by a small factor.
const MAX_DERIVED_DEPTH: usize = 2000;
/// Integer exponents compiled to `powi` (exact enough, and much faster than `powf`).
const MAX_POWI: f64 = 16.0;

/// An error in an expression's text, or a derivative that cannot be taken.
///
/// Displays as ``in `text`: message``, e.g.
/// ``in `sin(t) + x3`: unknown variable `x3` at column 10 (allowed: t, x1, x2)``.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("in `{text}`: {message}")]
pub struct ExprError {
    /// The expression as given.
    pub text: String,
    /// 1-based column (counted in characters) where the problem is, when there is one.
    pub position: Option<usize>,
    /// What is wrong, with the column and what is allowed there where useful.
    pub message: String,
}

/// A parsed expression over a fixed list of variables, ready to evaluate and differentiate.
///
/// | method | what |
/// |---|---|
/// | [`parse`](Expr::parse) | text and variable list → expression, or an error with its column |
/// | [`eval`](Expr::eval) | value at arguments given in the order of the variable list; allocation-free |
/// | [`derivative`](Expr::derivative) | symbolic $\partial/\partial v$ over the same variable list |
/// | [`uses`](Expr::uses) | whether a variable occurs |
#[derive(Clone)]
pub struct Expr {
    text: String,
    vars: Vec<String>,
    tree: Node,
    code: Box<[Op]>,
    /// Stack slots the code needs, at most [`STACK`].
    need: usize,
    used: Box<[bool]>,
}

impl Expr {
    /// Parses `text` over the variables `vars`, in the order [`eval`](Expr::eval) will take
    /// their values.
    ///
    /// The text may use any subset of `vars`. See the [module documentation](self) for the
    /// syntax.
    ///
    /// # Errors
    ///
    /// An [`ExprError`] with the 1-based column for an unknown variable or function, an
    /// unexpected character, a missing operand or operator, an unbalanced parenthesis or a
    /// nesting deeper than 200; without a column for empty text or an invalid `vars`
    /// (a name that is not letters, digits and `_`, or a name listed twice).
    pub fn parse(text: &str, vars: &[&str]) -> Result<Expr, ExprError> {
        let vars: Vec<String> = vars.iter().map(|v| v.to_string()).collect();
        check_var_list(text, &vars)?;
        let tokens = lex(text)?;
        if tokens.is_empty() {
            return Err(error(text, None, "empty expression".to_string()));
        }
        let mut parser = Parser {
            text,
            tokens,
            next: 0,
            vars: &vars,
            nesting: 0,
        };
        let (tree, _) = parser.expr()?;
        parser.finish()?;
        Expr::build(text.to_string(), vars, tree)
    }

    /// Evaluates the expression; `args[i]` is the value of the `i`-th variable given to
    /// [`parse`](Expr::parse). Extra trailing values are ignored. Does not allocate.
    ///
    /// # Panics
    ///
    /// If `args` is shorter than the variable list.
    #[inline]
    pub fn eval(&self, args: &[f64]) -> f64 {
        assert!(
            args.len() >= self.vars.len(),
            "Expr::eval: {} values for the {} variables of `{}`",
            args.len(),
            self.vars.len(),
            self.text
        );
        // Zeroing the scratch array is a good part of a short evaluation: size it to fit.
        if self.need <= 4 {
            self.run::<4>(args)
        } else if self.need <= 8 {
            self.run::<8>(args)
        } else {
            self.run::<STACK>(args)
        }
    }

    /// Runs the code with `N` ≥ `self.need` slots, `N` a power of two.
    #[inline(always)]
    fn run<const N: usize>(&self, args: &[f64]) -> f64 {
        // The top of the stack lives in `acc`; the values below it in `spill[..depth]`.
        let mut acc = 0.0_f64;
        let mut spill = [0.0_f64; N];
        let mut depth = 0;
        for op in self.code.iter() {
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

    /// The symbolic partial derivative with respect to `var`, over the same variable list.
    ///
    /// Its [`text`](Expr::text) is the derivative written in the same syntax, lightly
    /// simplified (`0*a`, `1*a`, `a+0` and number-only subtrees are folded).
    ///
    /// # Errors
    ///
    /// If `var` is not in the variable list, or the derivative's tree would be deeper than
    /// 2000 (repeated differentiation of a long expression).
    pub fn derivative(&self, var: &str) -> Result<Expr, ExprError> {
        let Some(v) = self.vars.iter().position(|name| name == var) else {
            return Err(error(
                &self.text,
                None,
                format!(
                    "cannot differentiate with respect to `{var}`, which is not a variable \
                     (variables: {})",
                    list_or_none(&self.vars)
                ),
            ));
        };
        let tree = diff(&self.tree, v);
        if depth(&tree) > MAX_DERIVED_DEPTH {
            return Err(error(
                &self.text,
                None,
                format!(
                    "the derivative with respect to `{var}` is nested deeper than \
                     {MAX_DERIVED_DEPTH}"
                ),
            ));
        }
        let mut text = String::new();
        write_node(&tree, &self.vars, 0, &mut text);
        Expr::build(text, self.vars.clone(), tree)
    }

    /// The text: as given to [`parse`](Expr::parse), or written out by
    /// [`derivative`](Expr::derivative).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The variable list, in the order [`eval`](Expr::eval) takes values.
    pub fn vars(&self) -> &[String] {
        &self.vars
    }

    /// Whether `var` occurs in the expression (`false` for a name not in the list).
    pub fn uses(&self, var: &str) -> bool {
        self.vars
            .iter()
            .position(|name| name == var)
            .is_some_and(|i| self.used[i])
    }

    fn build(text: String, vars: Vec<String>, tree: Node) -> Result<Expr, ExprError> {
        let (code, need) = compile(&tree);
        if need > STACK {
            // Needs more than 2^31 leaves: unreachable in memory, refused rather than assumed.
            return Err(error(
                &text,
                None,
                format!("the expression needs {need} stack slots (at most {STACK})"),
            ));
        }
        let mut used = vec![false; vars.len()].into_boxed_slice();
        mark_used(&tree, &mut used);
        Ok(Expr {
            text,
            vars,
            tree,
            code: code.into_boxed_slice(),
            need,
            used,
        })
    }
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Expr")
            .field("text", &self.text)
            .field("vars", &self.vars)
            .finish_non_exhaustive()
    }
}

/// Writes the [`text`](Expr::text).
impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

fn error(text: &str, position: Option<usize>, message: String) -> ExprError {
    ExprError {
        text: text.to_string(),
        position,
        message,
    }
}

fn list_or_none(vars: &[String]) -> String {
    if vars.is_empty() {
        "none".to_string()
    } else {
        vars.join(", ")
    }
}

fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn check_var_list(text: &str, vars: &[String]) -> Result<(), ExprError> {
    for (i, v) in vars.iter().enumerate() {
        if !is_name(v) {
            return Err(error(
                text,
                None,
                format!(
                    "invalid variable list: `{v}` is not a name (letters, digits and `_`, \
                     not starting with a digit)"
                ),
            ));
        }
        if vars[..i].contains(v) {
            return Err(error(
                text,
                None,
                format!("invalid variable list: `{v}` is listed twice"),
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Tree and operators

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Num(f64),
    /// Index into the variable list.
    Var(usize),
    Neg(Box<Node>),
    Bin(Bin, Box<Node>, Box<Node>),
    Call(Func, Box<Node>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl Bin {
    #[inline(always)]
    fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => a.powf(b),
        }
    }

    fn symbol(self) -> &'static str {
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
enum Func {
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

const FUNCS: [(&str, Func); 15] = [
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
    fn lookup(name: &str) -> Option<Func> {
        FUNCS.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
    }

    fn name(self) -> &'static str {
        FUNCS
            .iter()
            .find(|(_, f)| *f == self)
            .map_or("?", |&(n, _)| n)
    }

    #[inline(always)]
    fn apply(self, a: f64) -> f64 {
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
fn sign(a: f64) -> f64 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else {
        a
    }
}

fn depth(n: &Node) -> usize {
    match n {
        Node::Num(_) | Node::Var(_) => 1,
        Node::Neg(a) | Node::Call(_, a) => 1 + depth(a),
        Node::Bin(_, a, b) => 1 + depth(a).max(depth(b)),
    }
}

fn mark_used(n: &Node, used: &mut [bool]) {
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

fn uses_var(n: &Node, v: usize) -> bool {
    match n {
        Node::Num(_) => false,
        Node::Var(i) => *i == v,
        Node::Neg(a) | Node::Call(_, a) => uses_var(a, v),
        Node::Bin(_, a, b) => uses_var(a, v) || uses_var(b, v),
    }
}

// Constructors that fold number-only subtrees with the very operations `eval` uses, so
// folding never changes a value.

fn neg(a: Node) -> Node {
    match a {
        Node::Num(c) => Node::Num(-c),
        a => Node::Neg(Box::new(a)),
    }
}

fn bin(op: Bin, a: Node, b: Node) -> Node {
    match (&a, &b) {
        (Node::Num(x), Node::Num(y)) => Node::Num(op.apply(*x, *y)),
        _ => Node::Bin(op, Box::new(a), Box::new(b)),
    }
}

fn call(f: Func, a: Node) -> Node {
    match a {
        Node::Num(c) => Node::Num(f.apply(c)),
        a => Node::Call(f, Box::new(a)),
    }
}

// ---------------------------------------------------------------------------------------------
// Lexer and parser

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open,
    Close,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    /// 1-based column of the first character.
    col: usize,
    /// The characters as written, for messages.
    src: String,
}

fn lex(text: &str) -> Result<Vec<Token>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let start = i;
        let digit_at = |k: usize| chars.get(k).is_some_and(char::is_ascii_digit);
        let tok = if c.is_whitespace() {
            i += 1;
            continue;
        } else if c.is_ascii_digit() || (c == '.' && digit_at(i + 1)) {
            while digit_at(i) {
                i += 1;
            }
            if chars.get(i) == Some(&'.') {
                i += 1;
                while digit_at(i) {
                    i += 1;
                }
            }
            // An exponent only when digits follow, so that `2e` stays `2` then the name `e`.
            if matches!(chars.get(i), Some('e' | 'E')) {
                if digit_at(i + 1) {
                    i += 1;
                } else if matches!(chars.get(i + 1), Some('+' | '-')) && digit_at(i + 2) {
                    i += 2;
                }
                while digit_at(i) {
                    i += 1;
                }
            }
            let src: String = chars[start..i].iter().collect();
            match src.parse::<f64>() {
                Ok(x) if x.is_finite() => Tok::Num(x),
                _ => {
                    return Err(error(
                        text,
                        Some(start + 1),
                        format!("number `{src}` at column {} is too large", start + 1),
                    ))
                }
            }
        } else if c.is_ascii_alphabetic() || c == '_' {
            while chars
                .get(i)
                .is_some_and(|c| c.is_ascii_alphanumeric() || *c == '_')
            {
                i += 1;
            }
            Tok::Name(chars[start..i].iter().collect())
        } else {
            i += 1;
            match c {
                '+' => Tok::Plus,
                '-' => Tok::Minus,
                '*' => Tok::Star,
                '/' => Tok::Slash,
                '^' => Tok::Caret,
                '(' => Tok::Open,
                ')' => Tok::Close,
                _ => {
                    let hint = match c {
                        ',' => " (functions take one argument)",
                        'π' => " (write `pi`)",
                        _ => "",
                    };
                    return Err(error(
                        text,
                        Some(start + 1),
                        format!("unexpected character `{c}` at column {}{hint}", start + 1),
                    ));
                }
            }
        };
        tokens.push(Token {
            tok,
            col: start + 1,
            src: chars[start..i].iter().collect(),
        });
    }
    Ok(tokens)
}

/// Recursive descent; each parse function returns the tree and its depth.
struct Parser<'a> {
    text: &'a str,
    tokens: Vec<Token>,
    next: usize,
    vars: &'a [String],
    /// Depth of recursion through `unary`, which every nesting passes.
    nesting: usize,
}

type Parsed = Result<(Node, usize), ExprError>;

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.tokens.get(self.next).map(|t| &t.tok)
    }

    fn fail(&self, col: usize, message: String) -> ExprError {
        error(self.text, Some(col), message)
    }

    fn too_deep(&self, col: usize) -> ExprError {
        self.fail(
            col,
            format!("expression nested deeper than {MAX_PARSED_DEPTH} at column {col}"),
        )
    }

    /// Joins `a op b`, refusing trees deeper than the recursive passes are allowed to walk.
    fn join(&self, op: Bin, a: (Node, usize), b: (Node, usize), col: usize) -> Parsed {
        let d = 1 + a.1.max(b.1);
        if d > MAX_PARSED_DEPTH {
            return Err(self.too_deep(col));
        }
        Ok((bin(op, a.0, b.0), d))
    }

    /// `expr := term (('+' | '-') term)*`
    fn expr(&mut self) -> Parsed {
        let mut lhs = self.term()?;
        while let Some(op @ (Tok::Plus | Tok::Minus)) = self.peek() {
            let op = if *op == Tok::Plus { Bin::Add } else { Bin::Sub };
            let col = self.tokens[self.next].col;
            self.next += 1;
            let rhs = self.term()?;
            lhs = self.join(op, lhs, rhs, col)?;
        }
        Ok(lhs)
    }

    /// `term := unary (('*' | '/') unary)*`
    fn term(&mut self) -> Parsed {
        let mut lhs = self.unary()?;
        while let Some(op @ (Tok::Star | Tok::Slash)) = self.peek() {
            let op = if *op == Tok::Star { Bin::Mul } else { Bin::Div };
            let col = self.tokens[self.next].col;
            self.next += 1;
            if op == Bin::Mul && self.peek() == Some(&Tok::Star) {
                return Err(self.fail(
                    col,
                    format!("`**` at column {col} is not an operator (write powers with `^`)"),
                ));
            }
            let rhs = self.unary()?;
            lhs = self.join(op, lhs, rhs, col)?;
        }
        Ok(lhs)
    }

    /// `unary := ('-' | '+') unary | power`
    fn unary(&mut self) -> Parsed {
        let col = self.tokens.get(self.next).map_or(0, |t| t.col);
        self.nesting += 1;
        if self.nesting > MAX_PARSED_DEPTH {
            return Err(self.too_deep(col));
        }
        let parsed = match self.peek() {
            Some(Tok::Minus) => {
                self.next += 1;
                let (a, d) = self.unary()?;
                if d + 1 > MAX_PARSED_DEPTH {
                    return Err(self.too_deep(col));
                }
                Ok((neg(a), d + 1))
            }
            Some(Tok::Plus) => {
                self.next += 1;
                self.unary()
            }
            _ => self.power(),
        };
        self.nesting -= 1;
        parsed
    }

    /// `power := primary ('^' unary)?`, so `^` is right-associative and `2^-1` is allowed.
    fn power(&mut self) -> Parsed {
        let base = self.primary()?;
        if self.peek() == Some(&Tok::Caret) {
            let col = self.tokens[self.next].col;
            self.next += 1;
            let exponent = self.unary()?;
            return self.join(Bin::Pow, base, exponent, col);
        }
        Ok(base)
    }

    /// `primary := number | name | function '(' expr ')' | '(' expr ')'`
    fn primary(&mut self) -> Parsed {
        let Some(token) = self.tokens.get(self.next).cloned() else {
            // Only reached right after an operator or `(`: say which one dangles.
            let last = &self.tokens[self.next - 1];
            return Err(if last.tok == Tok::Open {
                self.fail(last.col, format!("unclosed `(` at column {}", last.col))
            } else {
                self.fail(
                    last.col,
                    format!("`{}` at column {} has no right operand", last.src, last.col),
                )
            });
        };
        let col = token.col;
        self.next += 1;
        match token.tok {
            Tok::Num(x) => Ok((Node::Num(x), 1)),
            Tok::Open => {
                if self.peek() == Some(&Tok::Close) {
                    return Err(self.fail(col, format!("empty parentheses at column {col}")));
                }
                let inner = self.expr()?;
                self.close(col)?;
                Ok(inner)
            }
            Tok::Name(name) => self.name(&name, col),
            _ => Err(self.fail(
                col,
                format!(
                    "expected a number, variable, function or `(` at column {col}, found `{}`",
                    token.src
                ),
            )),
        }
    }

    fn name(&mut self, name: &str, col: usize) -> Parsed {
        let called = self.peek() == Some(&Tok::Open);
        let func = Func::lookup(name);
        if let (true, Some(f)) = (called, func) {
            let open = self.tokens[self.next].col;
            self.next += 1;
            if self.peek() == Some(&Tok::Close) {
                return Err(self.fail(open, format!("`{name}` at column {col} needs an argument")));
            }
            let (arg, d) = self.expr()?;
            self.close(open)?;
            return Ok((call(f, arg), d + 1));
        }
        if let Some(i) = self.vars.iter().position(|v| v == name) {
            return Ok((Node::Var(i), 1));
        }
        match name {
            "pi" => return Ok((Node::Num(consts::PI), 1)),
            "e" => return Ok((Node::Num(consts::E), 1)),
            _ => {}
        }
        let message = if func.is_some() {
            format!("function `{name}` at column {col} needs parentheses: `{name}(…)`")
        } else if name == "log" {
            format!("`log` at column {col} is ambiguous: write `ln` or `log10`")
        } else if called {
            let names: Vec<&str> = FUNCS.iter().map(|&(n, _)| n).collect();
            format!(
                "unknown function `{name}` at column {col} (functions: {})",
                names.join(", ")
            )
        } else {
            format!(
                "unknown variable `{name}` at column {col} (allowed: {})",
                list_or_none(self.vars)
            )
        };
        Err(self.fail(col, message))
    }

    /// Expects the `)` matching the `(` at column `open`.
    fn close(&mut self, open: usize) -> Result<(), ExprError> {
        match self.tokens.get(self.next) {
            Some(t) if t.tok == Tok::Close => {
                self.next += 1;
                Ok(())
            }
            Some(t) => Err(self.unexpected(t, " or `)`")),
            None => Err(self.fail(open, format!("unclosed `(` at column {open}"))),
        }
    }

    /// Everything must have been consumed by the top-level `expr`.
    fn finish(&self) -> Result<(), ExprError> {
        match self.tokens.get(self.next) {
            None => Ok(()),
            Some(t) if t.tok == Tok::Close => {
                Err(self.fail(t.col, format!("unmatched `)` at column {}", t.col)))
            }
            Some(t) => Err(self.unexpected(t, "")),
        }
    }

    /// An operand where an operator (or `alternative`) was expected.
    fn unexpected(&self, t: &Token, alternative: &str) -> ExprError {
        let hint = match t.tok {
            Tok::Num(_) | Tok::Name(_) | Tok::Open => " (write `*` for multiplication)",
            _ => "",
        };
        self.fail(
            t.col,
            format!(
                "expected an operator{alternative} at column {}, found `{}`{hint}",
                t.col, t.src
            ),
        )
    }
}

// ---------------------------------------------------------------------------------------------
// Differentiation

fn is_num(n: &Node, c: f64) -> bool {
    matches!(n, Node::Num(x) if *x == c)
}

// Simplifying constructors for derivatives: the identities below (notably `0*a = 0`) are
// exact wherever `a` is finite.

fn s_add(a: Node, b: Node) -> Node {
    if is_num(&a, 0.0) {
        b
    } else if is_num(&b, 0.0) {
        a
    } else {
        bin(Bin::Add, a, b)
    }
}

fn s_sub(a: Node, b: Node) -> Node {
    if is_num(&b, 0.0) {
        a
    } else if is_num(&a, 0.0) {
        s_neg(b)
    } else {
        bin(Bin::Sub, a, b)
    }
}

fn s_neg(a: Node) -> Node {
    match a {
        Node::Neg(inner) => *inner,
        a => neg(a),
    }
}

fn s_mul(a: Node, b: Node) -> Node {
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

fn s_div(a: Node, b: Node) -> Node {
    if is_num(&a, 0.0) {
        Node::Num(0.0)
    } else if is_num(&b, 1.0) {
        a
    } else {
        bin(Bin::Div, a, b)
    }
}

fn s_pow(a: Node, b: Node) -> Node {
    if is_num(&b, 1.0) {
        a
    } else if is_num(&b, 0.0) {
        Node::Num(1.0)
    } else {
        bin(Bin::Pow, a, b)
    }
}

/// $\partial n / \partial x_v$.
fn diff(n: &Node, v: usize) -> Node {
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
fn diff_pow(a: &Node, b: &Node, v: usize) -> Node {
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

// ---------------------------------------------------------------------------------------------
// Writing a tree back as text (for derivatives); parsing the text gives the same tree.

/// Binding strength as the parser sees it: sums 1, products 2, signs 3, powers 4, atoms 5.
fn strength(n: &Node) -> u8 {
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
fn write_node(n: &Node, vars: &[String], min: u8, out: &mut String) {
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
fn write_num(c: f64, out: &mut String) {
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

// ---------------------------------------------------------------------------------------------
// Compilation to postfix code

/// A number or a variable: an operand that needs no stack slot.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Leaf {
    Num(f64),
    Var(usize),
}

impl Leaf {
    fn of(n: &Node) -> Option<Leaf> {
        match n {
            Node::Num(c) => Some(Leaf::Num(*c)),
            Node::Var(i) => Some(Leaf::Var(*i)),
            _ => None,
        }
    }

    #[inline(always)]
    fn value(self, args: &[f64]) -> f64 {
        match self {
            Leaf::Num(c) => c,
            Leaf::Var(i) => args[i],
        }
    }
}

/// Instructions of an accumulator machine: `acc` is the top of the stack.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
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

fn small_integer(n: &Node) -> Option<i32> {
    match n {
        Node::Num(c) if c.fract() == 0.0 && c.abs() <= MAX_POWI => Some(*c as i32),
        _ => None,
    }
}

/// Code for `n` and the stack slots it needs, `acc` included (its Sethi–Ullman number, where
/// a leaf operand of a binary operator costs no slot).
fn compile(n: &Node) -> (Vec<Op>, usize) {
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
    use super::*;
    use proptest::prelude::*;
    use std::hint::black_box;

    const TXX: [&str; 3] = ["t", "x1", "x2"];

    fn parse(text: &str, vars: &[&str]) -> Expr {
        Expr::parse(text, vars).unwrap_or_else(|e| panic!("{e}"))
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    fn grid() -> Vec<[f64; 3]> {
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

    type Reference = fn(f64, f64, f64) -> f64;

    #[test]
    fn eval_matches_rust_closures() {
        let cases: [(&str, Reference); 12] = [
            ("-2*x2 - 10*sin(x1)", |_, x1, x2| {
                -2.0 * x2 - 10.0 * trig::sin(x1)
            }),
            ("3*sin(2*pi*t)", |t, _, _| {
                3.0 * trig::sin(2.0 * consts::PI * t)
            }),
            ("x1^2*exp(-t)", |t, x1, _| x1.powi(2) * (-t).exp()),
            ("sin(cos(x1) + exp(-t^2)) / (1 + x2^2)", |t, x1, x2| {
                trig::sin(trig::cos(x1) + (-(t * t)).exp()) / (1.0 + x2 * x2)
            }),
            ("sqrt(abs(x1)) - tanh(x2)*cosh(0.1*t)", |t, x1, x2| {
                x1.abs().sqrt() - x2.tanh() * (0.1 * t).cosh()
            }),
            ("atan(x1) + asin(x2/5) - acos(t/4)", |t, x1, x2| {
                x1.atan() + (x2 / 5.0).asin() - (t / 4.0).acos()
            }),
            ("ln(1 + x1^2) + log10(2 + sinh(x2)^2)", |_, x1, x2| {
                (1.0 + x1 * x1).ln() + (2.0 + x2.sinh().powi(2)).log10()
            }),
            ("tan(0.3*x1) * signum(x2) - e^t", |t, x1, x2| {
                (0.3 * x1).tan() * sign(x2) - consts::E.powf(t)
            }),
            ("1 - t - x1 - x2", |t, x1, x2| 1.0 - t - x1 - x2),
            ("x1 / x2 / 2.5e-1", |_, x1, x2| x1 / x2 / 0.25),
            ("2^x1^2 - (x2 - t)^3", |t, x1, x2| {
                2f64.powf(x1 * x1) - (x2 - t).powi(3)
            }),
            ("- -x1 * -x2 + +t", |t, x1, x2| x1 * -x2 + t),
        ];
        for (text, reference) in cases {
            let e = parse(text, &TXX);
            for [t, x1, x2] in grid() {
                let (got, want) = (e.eval(&[t, x1, x2]), reference(t, x1, x2));
                assert!(
                    got == want || close(got, want, 1e-13) || (got.is_nan() && want.is_nan()),
                    "{text} at t={t}, x1={x1}, x2={x2}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn arguments_follow_the_given_order_not_the_alphabet() {
        let e = parse("x1 - 10*x2 + 100*t", &["t", "x2", "x1"]);
        // t = 1, x2 = 2, x1 = 3
        assert_eq!(e.eval(&[1.0, 2.0, 3.0]), 3.0 - 20.0 + 100.0);
        let e = parse("-2*x2 - 10*sin(x1)", &["t", "x2", "x1"]);
        for [t, x2, x1] in grid() {
            assert_eq!(e.eval(&[t, x2, x1]), -2.0 * x2 - 10.0 * trig::sin(x1));
        }
    }

    #[test]
    fn precedence_and_literals() {
        let at = |text: &str, t: f64| parse(text, &["t"]).eval(&[t]);
        assert_eq!(at("-t^2", 3.0), -9.0);
        assert_eq!(at("-2^2", 0.0), -4.0);
        assert_eq!(at("(-2)^2", 0.0), 4.0);
        assert_eq!(at("2^3^2", 0.0), 512.0);
        assert_eq!(at("2^-t", 1.0), 0.5);
        assert_eq!(at("2*-t", 3.0), -6.0);
        assert_eq!(at("1 - 2 - 3", 0.0), -4.0);
        assert_eq!(at("8 / 4 / 2", 0.0), 1.0);
        assert_eq!(at("1 + 2*3^2", 0.0), 19.0);
        assert_eq!(
            at("1e-3 + 2.5E+2 + .5 + 3.", 0.0),
            0.001 + 250.0 + 0.5 + 3.0
        );
        assert_eq!(at("\t t *\n 2 ", 1.5), 3.0);
        assert_eq!(at("pi", 0.0), consts::PI);
        assert_eq!(at("e", 0.0), consts::E);
        assert_eq!(at("signum(t)", 0.0), 0.0);
        assert_eq!(at("signum(t)", -0.2), -1.0);
    }

    #[test]
    fn a_variable_shadows_a_constant() {
        let e = parse("e*t + pi", &["t", "e"]);
        assert_eq!(e.eval(&[3.0, 2.0]), 6.0 + consts::PI);
        assert!(e.uses("e"));
    }

    #[test]
    fn uses_reports_occurring_variables() {
        let e = parse("3*sin(x1) + 0*x2", &TXX);
        assert!(!e.uses("t"));
        assert!(e.uses("x1"));
        assert!(e.uses("x2"), "a variable multiplied by zero still occurs");
        assert!(!e.uses("x9"));
        assert_eq!(e.vars(), ["t", "x1", "x2"]);
        assert_eq!(e.text(), "3*sin(x1) + 0*x2");
        let d = e.derivative("x1").unwrap();
        assert!(d.uses("x1") && !d.uses("x2") && !d.uses("t"));
        let c = parse("2", &TXX);
        assert!(TXX.iter().all(|v| !c.uses(v)));
        assert_eq!(c.eval(&[0.0; 3]), 2.0);
    }

    /// The tree evaluated directly: what the compiled code must reproduce.
    fn walk(n: &Node, args: &[f64]) -> f64 {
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

    fn same(a: f64, b: f64) -> bool {
        a == b || (a.is_nan() && b.is_nan())
    }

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

    #[test]
    fn division_by_zero_evaluates_to_a_non_finite_value() {
        let e = parse("1/(t-t)", &["t"]);
        assert!(!e.eval(&[0.7]).is_finite());
        assert!(parse("0/(t-t)", &["t"]).eval(&[1.0]).is_nan());
        assert!(parse("ln(t)", &["t"]).eval(&[-1.0]).is_nan());
        assert_eq!(parse("1/0", &["t"]).eval(&[0.0]), f64::INFINITY);
    }

    #[test]
    fn expr_is_send_sync_clone_debug() {
        fn check<T: Send + Sync + Clone + fmt::Debug>() {}
        check::<Expr>();
        let e = parse("t", &["t"]);
        assert_eq!(
            format!("{:?}", e.clone()),
            "Expr { text: \"t\", vars: [\"t\"], .. }"
        );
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

    #[test]
    fn error_names_unknown_variable_and_column() {
        let err = Expr::parse("sin(t) + x3", &TXX).unwrap_err();
        assert_eq!(err.position, Some(10));
        assert_eq!(err.text, "sin(t) + x3");
        assert_eq!(
            err.to_string(),
            "in `sin(t) + x3`: unknown variable `x3` at column 10 (allowed: t, x1, x2)"
        );
        // Columns count characters, not bytes (U+00A0 is a two-byte space).
        let err = Expr::parse("\u{a0}\u{a0}y", &["t"]).unwrap_err();
        assert_eq!(err.position, Some(3));
        assert!(err.message.contains("`y`"), "{err}");
        let err = Expr::parse("x1", &[]).unwrap_err();
        assert!(err.message.contains("allowed: none"), "{err}");
    }

    #[test]
    fn syntax_errors_have_positions() {
        let cases: [(&str, Option<usize>, &str); 17] = [
            ("sin(t", Some(4), "unclosed `(`"),
            ("t +", Some(3), "`+` at column 3 has no right operand"),
            ("", None, "empty expression"),
            ("   ", None, "empty expression"),
            ("2**t", Some(2), "`**`"),
            ("(t", Some(1), "unclosed `(`"),
            ("t)", Some(2), "unmatched `)`"),
            ("2t", Some(2), "write `*` for multiplication"),
            ("sin t", Some(1), "needs parentheses"),
            ("foo(t)", Some(1), "unknown function `foo`"),
            ("log(t)", Some(1), "`ln` or `log10`"),
            ("t + $", Some(5), "unexpected character `$`"),
            ("sin()", Some(4), "needs an argument"),
            ("()", Some(1), "empty parentheses"),
            ("t * / 2", Some(5), "found `/`"),
            ("sin(t t)", Some(7), "expected an operator or `)`"),
            ("1e999", Some(1), "too large"),
        ];
        for (text, position, needle) in cases {
            let err = Expr::parse(text, &["t"]).expect_err(text);
            assert_eq!(err.position, position, "{text}: {err}");
            assert!(err.message.contains(needle), "{text}: {err}");
            assert!(err.to_string().starts_with(&format!("in `{text}`: ")));
        }
    }

    #[test]
    fn invalid_variable_lists_are_refused() {
        assert!(Expr::parse("t", &["t", "t"]).is_err());
        assert!(Expr::parse("t", &["t", "x 1"]).is_err());
        assert!(Expr::parse("t", &["t", "1x"]).is_err());
        assert!(Expr::parse("t", &["t", ""]).is_err());
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let n = 100_000;
        let texts = [
            format!("{}t{}", "(".repeat(n), ")".repeat(n)),
            format!("{}t", "-".repeat(n)),
            format!("{}t", "t+".repeat(n)),
            format!("{}2", "2^".repeat(n)),
            format!("{}t{}", "sin(".repeat(n), ")".repeat(n)),
        ];
        for text in texts {
            let err = Expr::parse(&text, &["t"]).unwrap_err();
            assert!(err.message.contains("nested deeper"), "{}", err.message);
        }
        // Long but reasonable expressions are fine.
        let sum = format!("{}t", "t+".repeat(150));
        assert_eq!(parse(&sum, &["t"]).eval(&[1.0]), 151.0);
    }

    #[test]
    fn derivative_of_an_unknown_variable_is_an_error() {
        let err = parse("t", &["t"]).derivative("x1").unwrap_err();
        assert!(err.message.contains("`x1`") && err.message.contains("variables: t"));
    }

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

    /// Central difference of `e` in variable `v` at `args`.
    fn central_difference(e: &Expr, v: usize, args: &[f64]) -> f64 {
        let h = 1e-6 * (1.0 + args[v].abs());
        let (mut up, mut down) = (args.to_vec(), args.to_vec());
        up[v] += h;
        down[v] -= h;
        (e.eval(&up) - e.eval(&down)) / (2.0 * h)
    }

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

        #[test]
        fn parse_never_panics_on_arbitrary_text(text in "\\PC{0,40}") {
            let _ = Expr::parse(&text, &TXX);
        }

        #[test]
        fn parse_never_panics_on_token_soup(
            tokens in prop::collection::vec(
                prop::sample::select(vec![
                    "t", "x1", "x2", "x3", "e", "pi", "(", ")", "+", "-", "*", "/", "^", "**",
                    "sin", "ln", "log", "sqrt", "2", ".5", "1e-3", "1e", " ", "é", "π", ",",
                ]),
                0..24,
            )
        ) {
            let text = tokens.concat();
            if let Ok(e) = Expr::parse(&text, &TXX) {
                let args = [0.7, -0.4, 1.3];
                prop_assert!(same(e.eval(&args), walk(&e.tree, &args)), "{}", text);
                for v in TXX {
                    let d = e.derivative(v).unwrap();
                    let _ = d.eval(&args);
                    let again = parse(d.text(), &TXX);
                    let (a, b) = (again.eval(&args), d.eval(&args));
                    prop_assert!(close(a, b, 1e-14) || (a.is_nan() && b.is_nan()) || a == b,
                        "{} -> {}: {} vs {}", text, d.text(), a, b);
                }
            }
        }
    }

    /// Run with `--ignored --nocapture` to see the time per evaluation (best of 5 rounds).
    #[test]
    #[ignore = "timing, not a check"]
    fn eval_time() {
        fn best_ns(mut f: impl FnMut(f64) -> f64) -> f64 {
            let n = 2_000_000;
            let mut best = f64::INFINITY;
            for _ in 0..5 {
                let start = std::time::Instant::now();
                let mut acc = 0.0;
                for i in 0..n {
                    acc += f(black_box(f64::from(i % 100) * 0.01));
                }
                black_box(acc);
                best = best.min(start.elapsed().as_secs_f64() / f64::from(n) * 1e9);
            }
            best
        }
        let e = parse("-2*x2 - 10*sin(x1)", &TXX);
        let interpreted = best_ns(|x1| e.eval(&[0.0, x1, black_box(0.5)]));
        let native = best_ns(|x1| -2.0 * black_box(0.5) - 10.0 * trig::sin(x1));
        println!(
            "eval `{}`: {interpreted:.1} ns/call (native Rust {native:.1} ns)",
            e.text()
        );
    }
}
