//! `smc` and `sta`: sliding mode on the surface $s = (d/dt + \lambda)^{n-1}e$, with a boundary
//! layer (Slotine & Li 1991) or by the super-twisting algorithm (Levant 1993).
//!
//! The defaults were chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, no_checks, params, LawInput, LawKind};
use crate::scenario::key::{Key, Range, Type};
use ppctl_core::controller::{
    AnyController, SlidingModeController, SuperTwistingController, MAX_ORDER,
};

/// Sliding mode with a boundary layer.
pub const SMC: LawKind = LawKind {
    name: "smc",
    reads: "ξ_d up to ξ_d^(n), b₀ = m; no estimate",
    summary: "Slotine & Li 1991: sliding mode with a boundary layer",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[SURFACE, SMC_KEYS],
    check: no_checks,
    build: build_smc,
    initial_widths: None,
    main_gains: &[("lambda", 0.1, 100.0), ("gain", 1.0, 5e4)],
};

/// The super-twisting algorithm.
pub const STA: LawKind = LawKind {
    name: "sta",
    reads: "ξ_d up to ξ_d^(n), b₀ = m; no estimate",
    summary: "Levant 1993: the super-twisting algorithm",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[SURFACE, STA_KEYS],
    check: no_checks,
    build: build_sta,
    initial_widths: None,
    main_gains: &[
        ("lambda", 0.1, 100.0),
        ("k1", 0.5, 1000.0),
        ("k2", 0.5, 1e5),
    ],
};

const SURFACE: &[Key] = &[Key::number(
    "lambda",
    1.0,
    Range::Positive,
    "$\\lambda$ of the surface $s = (d/dt + \\lambda)^{n-1}e$ (1/s)",
)
.slider()];

const SMC_KEYS: &[Key] = &[
    Key::number(
        "gain",
        50.0,
        Range::Positive,
        "switching gain $K$ of $\\mu = \\mu_{eq} - (K/b_0)\\,\\mathrm{sat}(s/\\Phi)$",
    )
    .slider(),
    Key::number(
        "boundary",
        0.05,
        Range::Positive,
        "boundary-layer width $\\Phi$",
    )
    .slider(),
];

/// The perturbation-rate bound $L$ of the super-twisting gains' defaults.
const STA_RATE_BOUND: f64 = 46.3;

const STA_KEYS: &[Key] = &[
    Key::new(
        "k1",
        Type::Number,
        "$k_1$ of $\\mu = \\mu_{eq} + (-k_1|s|^{1/2}\\mathrm{sign}\\,s + v)/b_0$",
    )
    .rule_written(
        || format!("$1.5\\sqrt L$, $L = {STA_RATE_BOUND}$"),
        |_| toml::Value::Float(1.5 * STA_RATE_BOUND.sqrt()),
    )
    .range(Range::Positive)
    .slider(),
    Key::new(
        "k2",
        Type::Number,
        "$k_2$ of $\\dot v = -k_2\\,\\mathrm{sign}\\,s$",
    )
    .rule_written(
        || format!("$1.1L$, $L = {STA_RATE_BOUND}$"),
        |_| toml::Value::Float(1.1 * STA_RATE_BOUND),
    )
    .range(Range::Positive)
    .slider(),
];

#[derive(serde::Deserialize)]
struct Smc {
    lambda: f64,
    gain: f64,
    boundary: f64,
}

#[derive(serde::Deserialize)]
struct Sta {
    lambda: f64,
    k1: f64,
    k2: f64,
}

fn build_smc(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Smc = params(i.table)?;
    Ok(
        SlidingModeController::new(i.n, p.lambda, p.gain, p.boundary, i.funnel, i.slope)
            .map_err(core("controller"))?
            .into(),
    )
}

fn build_sta(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Sta = params(i.table)?;
    Ok(
        SuperTwistingController::new(i.n, p.lambda, p.k1, p.k2, i.funnel, i.slope)
            .map_err(core("controller"))?
            .into(),
    )
}
