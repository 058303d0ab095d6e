//! `funnel`: funnel control (Ilchmann, Ryan & Sangwin 2002 for $n = 1$; Berger, Lê & Reis 2018,
//! derivative feedback, for $n \ge 2$): $\mu = -g\,k_{n-1}e_{n-1}$.
//!
//! The defaults were chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, no_checks, params, widths, LawInput, LawKind};
use crate::scenario::key::{Key, Len, Lit, Range, Type};
use ppctl_core::controller::{AnyController, FunnelController, MAX_ORDER};

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "funnel",
    reads: "ξ_d up to ξ_d^(n−1), the funnel and its derivatives; no model",
    summary: "Berger, Lê & Reis 2018: funnel control with derivative feedback",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[KEYS],
    check: no_checks,
    build,
    initial_widths: Some("psi0"),
    main_gains: &[("gain", 0.01, 200.0), ("psi_inf", 0.1, 10.0)],
};

const KEYS: &[Key] = &[
    Key::number("gain", 2.0, Range::Positive, "gain $g$ of $\\mu = -g\\,k_{n-1}e_{n-1}$").slider(),
    Key::new("psi0", Type::NumbersOrInitial(Len::Inner), "$\\psi_{j,0}$ of the funnels $j = 1..n-1$ of $e_j = \\dot e_{j-1} + k_{j-1}e_{j-1}$; `\"initial\"`: twice each stage's initial $|e_j|$ (at least `psi_inf`)")
        .default(Lit::Str("initial"))
        .range(Range::Positive),
    Key::numbers("psi_inf", Len::Inner, 0.5, Range::Positive, "$\\psi_{j,\\infty}$").slider(),
    Key::numbers("psi_rate", Len::Inner, 0.5, Range::Positive, "decay rates $\\lambda_j$ (1/s)"),
];

#[derive(serde::Deserialize)]
struct Params {
    gain: f64,
    psi0: toml::Value,
    psi_inf: Vec<f64>,
    psi_rate: Vec<f64>,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    let psi0 = widths(&p.psi0, i.n);
    Ok(
        FunnelController::new(p.gain, &psi0, &p.psi_inf, &p.psi_rate, i.funnel, i.slope)
            .map_err(core("controller"))?
            .into(),
    )
}
