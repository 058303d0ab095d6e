//! The parser: recursive descent over the tokens, one function a precedence level, each
//! returning the tree and its depth so that nesting is bounded.

use super::lexer::{Tok, Token};
use super::simplify::{bin, call, neg};
use super::tree::{Bin, Func, Node, FUNCS};
use super::{error, list_or_none, ExprError};
use std::f64::consts;

/// Deepest tree a parsed text may give (guards the recursive passes against stack overflow).
const MAX_PARSED_DEPTH: usize = 200;

/// The tree of the non-empty token list `tokens` lexed from `text`, over the variables `vars`;
/// each name of `constants` stands for its number.
pub(super) fn parse(
    text: &str,
    tokens: Vec<Token>,
    vars: &[String],
    constants: &[(&str, f64)],
) -> Result<Node, ExprError> {
    let mut parser = Parser {
        text,
        tokens,
        next: 0,
        vars,
        constants,
        nesting: 0,
    };
    let (tree, _) = parser.expr()?;
    parser.finish()?;
    Ok(tree)
}

/// Recursive descent; each parse function returns the tree and its depth.
struct Parser<'a> {
    text: &'a str,
    tokens: Vec<Token>,
    next: usize,
    vars: &'a [String],
    /// Named numbers, folded into the tree as they are read.
    constants: &'a [(&'a str, f64)],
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
        if let Some(&(_, value)) = self.constants.iter().find(|(c, _)| *c == name) {
            return Ok((Node::Num(value), 1));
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
            let allowed: Vec<String> = self
                .vars
                .iter()
                .cloned()
                .chain(self.constants.iter().map(|(c, _)| c.to_string()))
                .collect();
            format!(
                "unknown variable `{name}` at column {col} (allowed: {})",
                list_or_none(&allowed)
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

#[cfg(test)]
mod tests {
    use crate::expr::test_support::{close, parse, same, walk, TXX};
    use crate::expr::Expr;
    use proptest::prelude::*;
    use std::f64::consts;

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

    proptest! {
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
}
