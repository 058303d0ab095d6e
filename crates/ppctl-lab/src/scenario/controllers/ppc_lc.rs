//! `ppc-lc`: Bechlioulis & Rovithakis's low-complexity prescribed performance control
//! (Automatica 2014): $\alpha_i = -k_i T(\hat e_i)$ stage by stage, $\mu = \alpha_n$.
//!
//! The defaults were chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, no_checks, params, widths, LawInput, LawKind};
use crate::scenario::key::{Key, Len, Lit, Range, Type};
use ppctl_core::controller::{AnyController, LowComplexityController, MAX_ORDER};

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "ppc-lc",
    reads: "the funnel; no derivative of ξ_d, no model, no estimate",
    summary: "Bechlioulis & Rovithakis 2014: approximation-free, low-complexity PPC",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[KEYS],
    check: no_checks,
    build,
    initial_widths: Some("rho0"),
    main_gains: &[("k", 0.05, 500.0), ("rho_inf", 0.1, 10.0)],
};

const KEYS: &[Key] = &[
    Key::numbers("k", Len::Order, 5.0, Range::Positive, "gains $k_1..k_n$ of $\\alpha_i = -k_i T(\\hat e_i)$, $T(s) = \\ln\\frac{1+s}{1-s}$").slider(),
    Key::new("rho0", Type::NumbersOrInitial(Len::Inner), "$\\rho_{i,0}$ of stages $2..n$, $\\hat e_i = (\\xi_i - \\alpha_{i-1})/\\rho_i$; `\"initial\"`: twice each stage's initial error (at least `rho_inf`)")
        .default(Lit::Str("initial"))
        .range(Range::Positive),
    Key::numbers("rho_inf", Len::Inner, 2.0, Range::Positive, "$\\rho_{i,\\infty}$ of $\\rho_i = (\\rho_{i,0} - \\rho_{i,\\infty})e^{-l_i t} + \\rho_{i,\\infty}$").slider(),
    Key::numbers("rho_rate", Len::Inner, 0.5, Range::Positive, "decay rates $l_i$ (1/s)"),
];

#[derive(serde::Deserialize)]
struct Params {
    k: Vec<f64>,
    rho0: toml::Value,
    rho_inf: Vec<f64>,
    rho_rate: Vec<f64>,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    let rho0 = widths(&p.rho0, i.n);
    Ok(
        LowComplexityController::new(&p.k, &rho0, &p.rho_inf, &p.rho_rate, i.funnel, i.slope)
            .map_err(core("controller"))?
            .into(),
    )
}
