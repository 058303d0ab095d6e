//! `proposed`: the paper's law (3.1)–(3.7), backstepping through a log funnel with command
//! filters and the fixed-time disturbance observer (2.17)–(2.19).

use super::{check_fuzzy, core, params, Fuzzy, LawInput, LawKind};
use crate::scenario::key::{Key, Len, Lit, Range, Type};
use crate::scenario::sections::FUZZY;
use ppctl_core::controller::{AnyController, ProposedController, MAX_ORDER};
use ppctl_core::observer::FixedTimeObserver;

/// The kind.
pub static KIND: LawKind = LawKind {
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
};

const KEYS: &[Key] = &[
    Key::numbers(
        "k",
        Len::Order,
        5.0,
        Range::Positive,
        "backstepping gains $k_1..k_n$",
    )
    .eq("(3.1), (3.4), (3.7)")
    .slider(),
    Key::numbers(
        "tau",
        Len::Inner,
        20.0,
        Range::Positive,
        "command-filter bandwidths $\\tau_1..\\tau_{n-1}$ (1/s)",
    )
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
