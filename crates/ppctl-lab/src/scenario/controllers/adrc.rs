//! `adrc`: linear active disturbance rejection control (Gao 2003): an extended state observer
//! of order $n + 1$, gains by bandwidth.
//!
//! The defaults were chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, no_checks, params, LawInput, LawKind};
use crate::scenario::key::{Key, Range, Type};
use ppctl_core::controller::{AdrcController, AnyController, MAX_ORDER};

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "adrc",
    reads: "ξ_d up to ξ_d^(n), b₀ = m; estimates f̄ (extended state observer on ξ₁)",
    summary: "Gao 2003: linear ADRC with an extended state observer",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &["omega_o"],
    funnel: ("polynomial", "log"),
    keys: &[KEYS],
    check: no_checks,
    build,
    initial_widths: None,
    main_gains: &[("omega_c", 0.2, 200.0), ("omega_o", 1.0, 2000.0)],
};

const KEYS: &[Key] = &[
    Key::number("omega_c", 1.9, Range::Positive, "controller bandwidth $\\omega_c$ (rad/s): $u_0$'s gains from $(s + \\omega_c)^n$").slider(),
    Key::new("omega_o", Type::Number, "observer bandwidth $\\omega_o$ (rad/s): the extended state observer's gains from $(s + \\omega_o)^{n+1}$")
        .rule("`5 × omega_c` (Gao's 3–10)", |c| toml::Value::Float(5.0 * c.num("controller.omega_c")))
        .range(Range::Positive).slider(),
];

#[derive(serde::Deserialize)]
struct Params {
    omega_c: f64,
    omega_o: f64,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    Ok(
        AdrcController::new(i.n, p.omega_c, p.omega_o, i.funnel, i.slope)
            .map_err(core("controller"))?
            .into(),
    )
}
