//! `blf`: barrier-Lyapunov-function backstepping for a time-varying asymmetric output
//! constraint (Tee, Ren & Ge 2011; Tee, Ge & Tay 2009), the scenario's funnel as the barrier:
//! $\mu = (\alpha_n - K\,\mathrm{sat}(z_n/\Phi))/b_0$.
//!
//! The defaults were chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, core_problem, no_checks, params, LawInput, LawKind};
use crate::scenario::key::{Key, Len, Range, Type};
use ppctl_core::controller::{AnyController, BarrierLyapunovController, MAX_ORDER};
use ppctl_core::CoreError;

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "blf",
    reads: "ξ_d up to ξ_d^(n), the funnel and its derivatives, b₀ = m; no estimate",
    summary: "Tee, Ren & Ge 2011: backstepping on an asymmetric barrier Lyapunov function",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[KEYS],
    check: no_checks,
    build,
    initial_widths: None,
    main_gains: &[("k", 0.05, 500.0), ("gain", 1.0, 5e4)],
};

const KEYS: &[Key] = &[
    Key::numbers("k", Len::Order, 5.0, Range::Positive, "gains $k_1..k_n$ of $\\alpha_1 = \\dot\\alpha_0 - (k_1 - \\dot w/w)z_1$ ($z_1 = e - c$, $c$ the target in the funnel of width $w$) and $\\alpha_i = \\dot\\alpha_{i-1} - \\psi_{i-1} - k_iz_i$ ($\\psi_1$ the barrier's gradient $g_1$, $\\psi_i = z_i$ beyond)").slider(),
    Key::new("p", Type::Integer, "exponent $p$ of the barrier $V_1 = \\frac{1}{2p}\\ln\\frac{\\kappa^{2p}}{\\kappa^{2p} - z_1^{2p}}$")
        .rule("$\\lceil n/2 \\rceil$, the least $p$ with $2p \\ge n$ (Tee, Ge & Tay): $\\mu$ continuous where $z_1$ changes sign", |c| {
            toml::Value::Integer(c.n.div_ceil(2) as i64)
        })
        .range(Range::Integers(1, MAX_ORDER as u64)),
    Key::number("gain", 46.8, Range::NonNegative, "robust gain $K$ of the last stage, $\\mu = (\\alpha_n - K\\,\\mathrm{sat}(z_n/\\Phi))/b_0$").slider(),
    Key::number("boundary", 0.05, Range::Positive, "its boundary layer $\\Phi$").slider(),
];

#[derive(serde::Deserialize)]
struct Params {
    k: Vec<f64>,
    p: u32,
    gain: f64,
    boundary: f64,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    BarrierLyapunovController::new(&p.k, p.p, p.gain, p.boundary, i.funnel, i.slope)
        .map(Into::into)
        .map_err(|e| match e {
            // The final band is the funnel's, not a key of the law.
            CoreError::InvalidParameter {
                name: "l_a" | "k_a",
                ..
            } => core_problem("controller.funnel", e),
            e => core("controller")(e),
        })
}
