//! What the two fuzzing test files share: the case count, and the generators of expression
//! text (scenario files hold expressions too). Each test file uses part of it.
#![allow(dead_code)]

use proptest::prelude::*;
use proptest::test_runner::Config;

/// `default` cases, or `PROPTEST_CASES` when set.
pub fn config(default: u32) -> Config {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default);
    Config {
        cases,
        ..Config::default()
    }
}

const FUNCTIONS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "ln", "log10",
    "sqrt", "abs", "signum", "log", "foo", "sin ",
];

const NUMBERS: &[&str] = &[
    "0", "1", "2", "0.5", ".5", "1e-3", "2.5E+4", "1e308", "1e309", "0.0", "3", "10", "1e-320",
];

const NAMES: &[&str] = &["t", "x1", "x2", "x3", "x4", "x9", "pi", "e", "y", "_", "x0"];

/// Well-formed expressions over a small grammar (which may still name unknown variables or
/// functions, and may be NaN anywhere).
pub fn expression() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        prop::sample::select(NUMBERS).prop_map(str::to_string),
        prop::sample::select(NAMES).prop_map(str::to_string),
        (-1e6..1e6_f64).prop_map(|x| format!("{x}")),
    ];
    leaf.prop_recursive(6, 48, 2, |inner| {
        prop_oneof![
            (
                inner.clone(),
                prop::sample::select(&["+", "-", "*", "/", "^"][..]),
                inner.clone()
            )
                .prop_map(|(a, op, b)| format!("{a} {op} {b}")),
            inner.clone().prop_map(|a| format!("({a})")),
            inner.clone().prop_map(|a| format!("-{a}")),
            (prop::sample::select(FUNCTIONS), inner).prop_map(|(f, a)| format!("{f}({a})")),
        ]
    })
}

/// Token soup: the expression alphabet in any order, with stray characters.
pub fn tokens() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        4 => prop::sample::select(NUMBERS).prop_map(str::to_string),
        4 => prop::sample::select(NAMES).prop_map(str::to_string),
        3 => prop::sample::select(FUNCTIONS).prop_map(str::to_string),
        6 => prop::sample::select(&["+", "-", "*", "/", "^", "(", ")", "**", " "][..])
            .prop_map(str::to_string),
        1 => prop::sample::select(&[",", "π", "=", "$", "\t", "1e", "2e+", ".", "é", "\0"][..])
            .prop_map(str::to_string),
    ];
    prop::collection::vec(token, 0..40).prop_map(|v| v.concat())
}

/// Any expression-ish text: well-formed, token soup, or arbitrary.
pub fn expression_text() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => expression(),
        2 => tokens(),
        1 => ".{0,30}",
    ]
}
