//! `qiu`: Qiu et al.'s law (4.3), the paper's baseline: a tan funnel, a nonlinear observer and
//! a fuzzy approximator, for $n = 2$.

use super::law::{check_fuzzy, core, params, Fuzzy, LawInput, LawKind, FUZZY};
use crate::scenario::key::{Key, Range};
use ppctl_core::controller::{AnyController, QiuController};
use ppctl_core::observer::NonlinearObserver;

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "qiu",
    reads: "ξ̇_d, m, the funnel (tan-type); estimates f̄ (nonlinear observer, fuzzy weights)",
    summary: "(4.3): Qiu et al.'s tan funnel, nonlinear observer and fuzzy approximator",
    orders: (2, 2),
    ts: 10.0,
    bandwidths: &["tau1"],
    funnel: ("fractional", "tan"),
    keys: &[KEYS, OBSERVER, FUZZY],
    check: check_fuzzy,
    build,
    initial_widths: None,
    main_gains: &[("c1", 0.5, 50.0), ("c2", 0.5, 50.0), ("tau1", 5.0, 200.0)],
};

const KEYS: &[Key] = &[
    Key::number("c1", 5.0, Range::Positive, "gain $c_1$")
        .eq("(4.3)")
        .slider(),
    Key::number("c2", 5.0, Range::Positive, "gain $c_2$")
        .eq("(4.3)")
        .slider(),
    Key::number(
        "eta",
        0.5,
        Range::Closed(0.5, 1.0),
        "$\\eta$: the power is $2\\eta - 1$; $1/2$ gives the sign function",
    )
    .eq("(4.3)")
    .slider(),
    Key::number(
        "tau1",
        20.0,
        Range::Positive,
        "filter bandwidth $\\tau_1$ (1/s)",
    )
    .eq("(4.3)")
    .slider(),
    Key::number("kappa0", 0.0, Range::Finite, "$\\hat\\kappa(0)$").eq("(4.3)"),
];

const OBSERVER: &[Key] = &[
    Key::number(
        "observer.delta",
        5.0,
        Range::Positive,
        "$\\delta$ of Qiu's observer",
    )
    .eq("(4.3)")
    .slider(),
    Key::number(
        "observer.gamma",
        0.5,
        Range::Positive,
        "leakage $\\gamma$ of the adaptive law",
    )
    .eq("(4.3)")
    .slider(),
];

#[derive(serde::Deserialize)]
struct Params {
    c1: f64,
    c2: f64,
    eta: f64,
    tau1: f64,
    kappa0: f64,
    observer: Observer,
    fuzzy: Fuzzy,
}

#[derive(serde::Deserialize)]
struct Observer {
    delta: f64,
    gamma: f64,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    let obs = NonlinearObserver::new(p.observer.delta, p.observer.gamma, p.fuzzy.basis(i.n)?)
        .map_err(core("controller.observer"))?;
    Ok(
        QiuController::new(p.c1, p.c2, p.eta, p.tau1, i.funnel, obs, i.slope, p.kappa0)
            .map_err(core("controller"))?
            .into(),
    )
}
