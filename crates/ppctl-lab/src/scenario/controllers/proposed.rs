//! `proposed`: the paper's law (3.1)–(3.7), backstepping through a log funnel with command
//! filters and the fixed-time disturbance observer (2.17)–(2.19).

use super::law::{check_fuzzy, core, params, Fuzzy, LawInput, LawKind, FUZZY};
use crate::scenario::key::{Key, Len, Lit, Range, Type};
use ppctl_core::controller::{AnyController, ProposedController, MAX_ORDER};
use ppctl_core::observer::FixedTimeObserver;

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "proposed",
    reads: "ξ̇_d, m, the funnel; estimates f̄ (fixed-time observer, fuzzy weights)",
    summary: "(3.1)–(3.7): backstepping, log funnel, fixed-time observer with a fuzzy approximator",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &["tau"],
    funnel: ("polynomial", "log"),
    keys: &[KEYS, OBSERVER, FUZZY],
    check: check_fuzzy,
    build,
    initial_widths: None,
    main_gains: &[
        ("k", 0.01, 50.0),
        ("tau", 1.0, 1000.0),
        ("observer.c1", 0.5, 500.0),
        ("observer.c2", 0.5, 500.0),
    ],
};

/// The paper's backstepping gain, the default at order 2.
pub const PAPER_GAIN: f64 = 5.0;
/// The paper's filter bandwidth (1/s), the default at order 2.
pub const PAPER_BANDWIDTH: f64 = 20.0;
/// The backstepping gain from order 3 on: each stage of the filtered chain passes $\dot\zeta$
/// on to the next, so the paper's gains multiply into a kick at $t = 0$ (method §9).
pub const CHAIN_GAIN: f64 = 0.5;
/// The filter bandwidth (1/s) from order 3 on: 200 times the stage gain, where the paper's
/// example has 4, so each filter follows its stage's virtual control closely (method §9).
pub const CHAIN_BANDWIDTH: f64 = 100.0;

/// The paper's value at order 2, the chain's from order 3 on.
fn by_order(n: usize, paper: f64, chain: f64) -> f64 {
    if n <= 2 {
        paper
    } else {
        chain
    }
}

/// The words of a rule that gives `paper` at order 2 and `chain` from order 3 on.
fn rule_text(paper: f64, chain: f64) -> String {
    format!(
        "`{}` each for $n = 2$ (the paper's), `{}` each from $n = 3$ on ([method §9](method.md#defaults-for-a-plant-of-order-three-or-more))",
        paper, chain
    )
}

/// `value`, `len` times.
fn each(len: usize, value: f64) -> toml::Value {
    toml::Value::Array(vec![toml::Value::Float(value); len])
}

const KEYS: &[Key] = &[
    Key::new(
        "k",
        Type::Numbers(Len::Order),
        "backstepping gains $k_1..k_n$",
    )
    .rule_written(
        || rule_text(PAPER_GAIN, CHAIN_GAIN),
        |c| each(c.n, by_order(c.n, PAPER_GAIN, CHAIN_GAIN)),
    )
    .range(Range::Positive)
    .eq("(3.1), (3.4), (3.7)")
    .slider(),
    Key::new(
        "tau",
        Type::Numbers(Len::Inner),
        "command-filter bandwidths $\\tau_1..\\tau_{n-1}$ (1/s)",
    )
    .rule_written(
        || rule_text(PAPER_BANDWIDTH, CHAIN_BANDWIDTH),
        |c| {
            each(
                c.n.saturating_sub(1),
                by_order(c.n, PAPER_BANDWIDTH, CHAIN_BANDWIDTH),
            )
        },
    )
    .range(Range::Positive)
    .eq("(3.2), (3.5)")
    .slider(),
    Key::number("w0", 0.0, Range::Finite, "observer state $w(0)$").eq("(2.17)"),
];

const OBSERVER: &[Key] = &[
    Key::number(
        "observer.c1",
        5.0,
        Range::Positive,
        "$c_1$ of the fixed-time observer",
    )
    .eq("(2.17)")
    .slider(),
    Key::number("observer.c2", 5.0, Range::Positive, "$c_2$")
        .eq("(2.17)")
        .slider(),
    Key::new("observer.p1", Type::Number, "$p_1 = w_1/w_2$")
        .default(Lit::Num(47.0 / 51.0))
        .range(Range::Open(0.0, 1.0))
        .eq("(2.17)"),
    Key::new("observer.q1", Type::Number, "$q_1 = w_3/w_4$")
        .default(Lit::Num(55.0 / 51.0))
        .range(Range::Above(1.0))
        .eq("(2.17)"),
    Key::number(
        "observer.gamma",
        0.5,
        Range::Positive,
        "leakage $\\gamma$ of the adaptive law",
    )
    .eq("(2.19)")
    .slider(),
];

#[derive(serde::Deserialize)]
struct Params {
    k: Vec<f64>,
    tau: Vec<f64>,
    w0: f64,
    observer: Observer,
    fuzzy: Fuzzy,
}

#[derive(serde::Deserialize)]
struct Observer {
    c1: f64,
    c2: f64,
    p1: f64,
    q1: f64,
    gamma: f64,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    let o = &p.observer;
    let obs = FixedTimeObserver::new(o.c1, o.c2, o.p1, o.q1, o.gamma, p.fuzzy.basis(i.n)?)
        .map_err(core("controller.observer"))?;
    Ok(
        ProposedController::new(&p.k, &p.tau, i.funnel, obs, i.slope, p.w0)
            .map_err(core("controller"))?
            .into(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The resolved `controller.KEY` of a proposed law on a chain of order `n` that gives no
    /// gains.
    fn resolved(n: usize, key: &str) -> toml::Value {
        let zeros = vec!["0.0"; n].join(", ");
        let text = format!(
            "[plant]\nkind = \"chain\"\norder = {n}\nf = \"-x1\"\ninitial_state = [{zeros}]\n\
             [controller]\nkind = \"proposed\"\n"
        );
        let scenario = crate::scenario::Scenario::parse(&text, "test.toml", &[]).unwrap();
        crate::scenario::key::at(&scenario.resolved_tree(), &format!("controller.{key}"))
            .unwrap()
            .clone()
    }

    #[test]
    fn order_two_keeps_the_papers_gains_and_order_three_on_takes_the_chains() {
        assert_eq!(resolved(2, "k"), each(2, 5.0));
        assert_eq!(resolved(2, "tau"), each(1, 20.0));
        assert_eq!(resolved(3, "k"), each(3, 0.5));
        assert_eq!(resolved(5, "tau"), each(4, 100.0));
    }
}
