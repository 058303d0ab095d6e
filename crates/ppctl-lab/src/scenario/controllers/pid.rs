//! `pid`: PID with a filtered derivative and back-calculation anti-windup (Åström & Hägglund
//! 2006), on $\varepsilon = -e$.
//!
//! The default gains place the closed loop of a PID on $\ddot y = b_0\mu$ at $(s + \omega)^3$,
//! $\omega = 1.8$, chosen on the paper's case (`docs/comparison.md`).

use super::law::{core, params, LawInput, LawKind};
use crate::scenario::key::{Checker, Context, Key, Range, Type};
use ppctl_core::controller::{AnyController, PidController, MAX_ORDER};
use toml::Value;

/// The kind.
pub const KIND: LawKind = LawKind {
    name: "pid",
    reads: "the error only; limits of μ if given",
    summary: "Åström & Hägglund 2006: PID, filtered derivative, back-calculation anti-windup",
    orders: (2, MAX_ORDER),
    ts: 15.0,
    bandwidths: &[],
    funnel: ("polynomial", "log"),
    keys: &[KEYS],
    check,
    build,
    initial_widths: None,
    main_gains: &[("kp", 0.1, 1e4), ("ki", 0.01, 1e4), ("kd", 0.01, 1000.0)],
};

/// The bandwidth $\omega$ of the default gains.
const BANDWIDTH: f64 = 1.8;

fn b0(c: &Context) -> f64 {
    c.num("controller.slope")
}

const KEYS: &[Key] = &[
    Key::new("kp", Type::Number, "proportional gain $K_p$ of $v = K_p\\varepsilon + I + D$")
        .rule_written(|| format!("$3\\omega^2/b_0$, $\\omega = {BANDWIDTH}$"), |c| Value::Float(3.0 * BANDWIDTH * BANDWIDTH / b0(c)))
        .range(Range::NonNegative).slider(),
    Key::new("ki", Type::Number, "integral gain $K_i$")
        .rule("$\\omega^3/b_0$", |c| Value::Float(BANDWIDTH.powi(3) / b0(c)))
        .range(Range::NonNegative).slider(),
    Key::new("kd", Type::Number, "derivative gain $K_d$; needs `kp > 0`")
        .rule("$3\\omega/b_0$", |c| Value::Float(3.0 * BANDWIDTH / b0(c)))
        .range(Range::NonNegative).slider(),
    Key::number("filter", 10.0, Range::Positive, "$N$ of the derivative filter $T_f = T_d/N$, $T_d = K_d/K_p$"),
    Key::new("tt", Type::Number, "back-calculation time $T_t$ (s) of $\\dot I = K_i\\varepsilon + (\\mathrm{sat}(v) - v)/T_t$")
        .rule("$\\sqrt{T_iT_d}$ ($T_i = K_p/K_i$); $T_i$ without a derivative; `1` when nothing integrates", tracking_time)
        .range(Range::Positive),
    Key::new("mu_min", Type::Number, "lower limit of $\\mu = \\mathrm{sat}(v)$, below `mu_max`; `-inf`: none")
        .rule("the saturation actuator's `min`, else `-inf`", |c| limit(c, "actuator.min", f64::NEG_INFINITY))
        .range(Range::Limit),
    Key::new("mu_max", Type::Number, "upper limit of $\\mu$; `inf`: none")
        .rule("the saturation actuator's `max`, else `inf`", |c| limit(c, "actuator.max", f64::INFINITY))
        .range(Range::Limit),
];

/// Åström & Hägglund's rule of thumb $T_t = \sqrt{T_i T_d}$.
fn tracking_time(c: &Context) -> Value {
    let (kp, ki, kd) = (
        c.num("controller.kp"),
        c.num("controller.ki"),
        c.num("controller.kd"),
    );
    Value::Float(match (ki > 0.0, kd > 0.0) {
        (true, true) => ((kp / ki) * (kd / kp)).sqrt(),
        (true, false) if kp > 0.0 => kp / ki,
        _ => 1.0,
    })
}

fn limit(c: &Context, key: &str, none: f64) -> Value {
    Value::Float(if c.text("actuator.kind") == "saturation" {
        c.num(key)
    } else {
        none
    })
}

fn check(c: &mut Checker, ctx: &Context) {
    let (kp, kd) = (ctx.num("controller.kp"), ctx.num("controller.kd"));
    if kd > 0.0 && !(kp > 0.0) {
        c.fail(
            "controller.kp",
            kp,
            "must be > 0 when controller.kd > 0 (T_d = kd/kp)",
        );
    }
    let (lo, hi) = (ctx.num("controller.mu_min"), ctx.num("controller.mu_max"));
    if lo.is_finite() != hi.is_finite() {
        let key = if lo.is_finite() {
            "controller.mu_max"
        } else {
            "controller.mu_min"
        };
        let v = if lo.is_finite() { hi } else { lo };
        c.fail(
            key,
            Value::Float(v),
            "must be finite when the other limit is: give both limits or neither",
        );
    } else if !(lo < hi) {
        c.fail(
            "controller.mu_min",
            Value::Float(lo),
            format!("must be < controller.mu_max = {}", Value::Float(hi)),
        );
    }
}

#[derive(serde::Deserialize)]
struct Params {
    kp: f64,
    ki: f64,
    kd: f64,
    filter: f64,
    tt: f64,
    mu_min: f64,
    mu_max: f64,
}

fn build(i: &LawInput) -> Result<AnyController<f64>, super::LawError> {
    let p: Params = params(i.table)?;
    let limits = (p.mu_min.is_finite() && p.mu_max.is_finite()).then_some((p.mu_min, p.mu_max));
    Ok(PidController::new(
        i.n, p.kp, p.ki, p.kd, p.filter, p.tt, limits, i.funnel, i.slope,
    )
    .map_err(core("controller"))?
    .into())
}
