//! Fuzzing of expressions on their own with proptest-generated inputs: arbitrary strings,
//! random token sequences and well-formed expressions of a small grammar. `Expr::parse`,
//! `eval` and `derivative` never panic, every error has a message and a column in range, and a
//! derivative's text parses back to the same function.
//!
//! Each property runs a few hundred cases by default; `PROPTEST_CASES` raises it for a long
//! fuzzing run, e.g. `PROPTEST_CASES=200000 cargo test -p ppctl-sim --release --test it fuzz_expr`.

use crate::fuzz_support::{config, expression, tokens};
use ppctl_sim::expr::Expr;
use proptest::prelude::*;

const VARS: [&str; 5] = ["t", "x1", "x2", "x3", "x4"];

/// Checks an expression end to end: parse, eval, derivatives, and that a derivative's text
/// parses back to the same function.
fn exercise_expr(text: &str, args: &[f64]) {
    let e = match Expr::parse(text, &VARS) {
        Ok(e) => e,
        Err(err) => {
            let msg = err.to_string();
            assert!(!err.message.is_empty(), "{text:?}: empty message");
            assert!(msg.starts_with("in `"), "{text:?}: {msg}");
            if let Some(col) = err.position {
                assert!(
                    col >= 1 && col <= text.chars().count() + 1,
                    "{text:?}: column {col} out of range: {msg}"
                );
            }
            return;
        }
    };
    let _ = e.eval(args);
    for v in VARS {
        let mut d = match e.derivative(v) {
            Ok(d) => d,
            Err(err) => {
                assert!(!err.message.is_empty());
                continue;
            }
        };
        let value = d.eval(args);
        let again = match Expr::parse(d.text(), &VARS) {
            Ok(again) => again,
            // Derivatives may nest deeper than parsed text is allowed to.
            Err(err) if err.message.contains("nested deeper") => continue,
            Err(err) => panic!("d/d{v} of {text:?} prints as unparsable: {err}"),
        };
        let back = again.eval(args);
        assert!(
            value.to_bits() == back.to_bits() || (value.is_nan() && back.is_nan()),
            "d/d{v} of {text:?} = {:?}: {value} but its text gives {back}",
            d.text()
        );
        // A second derivative (of the first only, and of small ones, to keep trees small).
        if v == "t" && d.text().len() < 2000 {
            if let Ok(d2) = d.derivative("t") {
                d = d2;
                let _ = d.eval(args);
            }
        }
    }
}

fn args() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(
        prop_oneof![
            3 => -10.0..10.0_f64,
            1 => prop::num::f64::NORMAL,
            1 => prop::sample::select(&[0.0, -0.0, 1.0, -1.0, 1e-300, 1e300][..]),
        ],
        VARS.len(),
    )
}

proptest! {
    #![proptest_config(config(512))]

    #[test]
    fn arbitrary_expression_text_never_panics(text in ".{0,60}", args in args()) {
        exercise_expr(&text, &args);
    }

    #[test]
    fn token_sequences_never_panic(text in tokens(), args in args()) {
        exercise_expr(&text, &args);
    }

    #[test]
    fn grammar_expressions_evaluate_and_differentiate(text in expression(), args in args()) {
        exercise_expr(&text, &args);
    }

    #[test]
    fn deep_nesting_is_refused_not_overflowed(
        depth in 1..600_usize,
        open in prop::sample::select(&["(", "-", "sin(", "2^", "+", "-(", "x1*("][..]),
    ) {
        let close = match open {
            "(" | "sin(" | "-(" | "x1*(" => ")",
            _ => "",
        };
        let text = format!("{}t{}", open.repeat(depth), close.repeat(depth));
        exercise_expr(&text, &[0.5, 0.1, 0.2, 0.3, 0.4]);
    }
}
