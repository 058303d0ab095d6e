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
//! | `a`, `amp`, … | a named constant | only those given to [`Expr::parse_with`]; folded into the expression as its number |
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

// The stages, in the order text goes through them.
mod compile;
mod derivative;
mod eval;
mod lexer;
mod parser;
mod print;
mod simplify;
#[cfg(test)]
mod test_support;
mod tree;

use compile::{compile, Op};
use std::fmt;
use tree::{depth, mark_used, Node};

/// Slots of the evaluation stack; Sethi–Ullman ordering needs $\log_2(\text{leaves}) + 1$.
const STACK: usize = 32;
/// Deepest tree a derivative may give; derivatives grow a tree by a small factor.
const MAX_DERIVED_DEPTH: usize = 2000;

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
        Expr::parse_with(text, vars, &[])
    }

    /// As [`parse`](Expr::parse), where each name of `constants` stands for its number: a
    /// scenario's `[parameters]`. The number is folded into the expression as it is read, so
    /// `a*sin(x1)` with `a = 10` is the same expression as `10*sin(x1)`, and derivatives
    /// treat it as a constant.
    ///
    /// # Errors
    ///
    /// As [`parse`](Expr::parse), and without a column for an invalid `constants`: a name
    /// that is not letters, digits and `_`, is listed twice, is a variable, or is one of the
    /// [reserved names](reserved) (`pi`, `e`, a function). An unknown name's message lists
    /// the constants among the allowed names.
    pub fn parse_with(
        text: &str,
        vars: &[&str],
        constants: &[(&str, f64)],
    ) -> Result<Expr, ExprError> {
        let vars: Vec<String> = vars.iter().map(|v| v.to_string()).collect();
        check_var_list(text, &vars)?;
        check_constants(text, &vars, constants)?;
        let tokens = lexer::lex(text)?;
        if tokens.is_empty() {
            return Err(error(text, None, "empty expression".to_string()));
        }
        let tree = parser::parse(text, tokens, &vars, constants)?;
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
            eval::run::<4>(&self.code, args)
        } else if self.need <= 8 {
            eval::run::<8>(&self.code, args)
        } else {
            eval::run::<STACK>(&self.code, args)
        }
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
        let tree = derivative::diff(&self.tree, v);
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
        print::write_node(&tree, &self.vars, 0, &mut text);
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

/// Whether `s` can name a variable or a constant: ASCII letters, digits and `_`, not starting
/// with a digit.
pub fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// What `name` means in every expression, if it means something of its own: `"constant"` for
/// `pi` and `e`, `"function"` for `sin`, `cos`, … A constant given to
/// [`parse_with`](Expr::parse_with) may not take these names.
pub fn reserved(name: &str) -> Option<&'static str> {
    if matches!(name, "pi" | "e") {
        Some("constant")
    } else if tree::Func::lookup(name).is_some() {
        Some("function")
    } else {
        None
    }
}

fn check_constants(
    text: &str,
    vars: &[String],
    constants: &[(&str, f64)],
) -> Result<(), ExprError> {
    let invalid = |why: String| Err(error(text, None, format!("invalid constant list: {why}")));
    for (i, &(c, _)) in constants.iter().enumerate() {
        if !is_name(c) {
            return invalid(format!("`{c}` is not a name"));
        }
        if vars.iter().any(|v| v == c) || constants[..i].iter().any(|&(d, _)| d == c) {
            return invalid(format!("`{c}` is listed twice or is a variable"));
        }
        if let Some(what) = reserved(c) {
            return invalid(format!("`{c}` is the {what} `{c}`"));
        }
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::test_support::{close, grid, parse, TXX};
    use super::tree::sign;
    use super::*;
    use crate::trig;
    use std::f64::consts;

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
    fn invalid_variable_lists_are_refused() {
        assert!(Expr::parse("t", &["t", "t"]).is_err());
        assert!(Expr::parse("t", &["t", "x 1"]).is_err());
        assert!(Expr::parse("t", &["t", "1x"]).is_err());
        assert!(Expr::parse("t", &["t", ""]).is_err());
    }

    #[test]
    fn constants_are_folded_like_the_numbers_they_stand_for() {
        let consts = [("a", 10.0), ("amp", 3.0), ("w_2", 2.0)];
        let named = Expr::parse_with("-2*x2 - a*sin(x1) + amp*cos(w_2*t)", &TXX, &consts).unwrap();
        let literal = parse("-2*x2 - 10*sin(x1) + 3*cos(2*t)", &TXX);
        assert_eq!(named.code, literal.code);
        assert_eq!(named.text(), "-2*x2 - a*sin(x1) + amp*cos(w_2*t)");
        let d = named.derivative("t").unwrap();
        assert_eq!(d.code, literal.derivative("t").unwrap().code);
        assert!(!named.derivative("x2").unwrap().uses("t"));
    }

    #[test]
    fn unknown_names_list_the_constants_too() {
        let err = Expr::parse_with("b*t", &["t"], &[("a", 1.0)]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "in `b*t`: unknown variable `b` at column 1 (allowed: t, a)"
        );
    }

    #[test]
    fn invalid_constant_lists_are_refused() {
        for (name, needle) in [
            ("1a", "not a name"),
            ("t", "is a variable"),
            ("pi", "the constant `pi`"),
            ("e", "the constant `e`"),
            ("sin", "the function `sin`"),
        ] {
            let err = Expr::parse_with("t", &["t"], &[(name, 1.0)]).unwrap_err();
            assert!(err.message.contains(needle), "{name}: {err}");
        }
        assert!(Expr::parse_with("t", &["t"], &[("a", 1.0), ("a", 2.0)]).is_err());
        assert_eq!(reserved("cosh"), Some("function"));
        assert_eq!(reserved("amp"), None);
    }

    #[test]
    fn derivative_of_an_unknown_variable_is_an_error() {
        let err = parse("t", &["t"]).derivative("x1").unwrap_err();
        assert!(err.message.contains("`x1`") && err.message.contains("variables: t"));
    }
}
