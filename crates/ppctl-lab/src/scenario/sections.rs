//! The keys of every section but `[controller]`'s own (which each controller kind declares in
//! [`controllers`](super::controllers)): `[simulation]`, `[plant]`, `[reference]`,
//! `[disturbance]`, `[actuator]`, `[controller.funnel]`, `[sampled]` and the top level.

use super::key::{Context, Key, Len, Lit, Range, Type};
use toml::Value;

/// The top level's own keys.
pub const TOP: &[Key] = &[
    Key::new("name", Type::Text, "a short name, for reports").absent(),
    Key::new("description", Type::Text, "what the scenario shows").absent(),
];

/// `[simulation]`.
pub const SIMULATION: &[Key] = &[
    Key::number("duration", 30.0, Range::Positive, "end time $T$ (s); the run is $0..T$ (a whole number of `dt` for fixed-step methods)"),
    Key::new("integrator", Type::Choice(&["rk4", "euler", "dopri5"]),
        "`rk4` (classical Runge–Kutta), `euler` (explicit Euler), `dopri5` (Dormand–Prince 5(4), adaptive, dense output)")
        .default(Lit::Str("rk4")),
    Key::new("dt", Type::Number, "step of `rk4` and `euler` (s)")
        .rule(
            "`1e-4`; with `[sampled]`, the largest step up to `1e-4` that divides $T_s$",
            sampled_step,
        )
        .range(Range::Positive),
    Key::number("rtol", 1e-8, Range::Positive, "relative tolerance of `dopri5`"),
    Key::number("atol", 1e-10, Range::Positive, "absolute tolerance of `dopri5`"),
    Key::number("h_min", 1e-12, Range::NonNegative, "smallest step of `dopri5` (s), below `duration`; below it the run stops with `StepSizeTooSmall`"),
    Key::new("max_steps", Type::Integer, "step limit of `dopri5`; beyond it the run stops with `TooManySteps`")
        .default(Lit::Int(10_000_000))
        .range(Range::Integers(1, u64::MAX)),
    Key::number("divergence_bound", ppctl_sim::closed_loop::DEFAULT_DIVERGENCE_BOUND, Range::Positive, "a recorded plant state, $e$, $\\mu$ or $u_\\mu$ past this in magnitude stops the run as diverged (`failed`): the loop has run away, and its numbers would only grow"),
    Key::new("record_interval", Type::Number, "interval between recorded samples (s), at most `duration`; a whole number of `dt` for fixed-step methods")
        .rule(
            "`0.01`; with `[sampled]`, the smallest multiple of $T_s$ from `0.01`",
            sampled_record_interval,
        )
        .range(Range::Positive),
];

/// `[plant]` keys every kind reads, before its own; `initial_state` is read after them, once
/// the order is known.
pub const PLANT_KIND: Key = Key::new(
    "kind",
    Type::Choice(&["one-link", "third-order", "chain", "fmu"]),
    "`one-link` (the manipulator (4.1), $n = 2$), `third-order` (a built-in $n = 3$ example), `chain` ($f$ an expression, any $n$), `fmu` (a model of your own as an FMI 2.0 or 3.0 FMU, $n$ = the length of `states`; docs/fmu.md)",
)
.eq("(2.1)");

/// `[plant] initial_state`.
pub const INITIAL_STATE: Key = Key::new(
    "initial_state",
    Type::Numbers(Len::Order),
    "$\\xi(0)$, one entry per state",
)
.range(Range::Finite)
.eq("(2.1)");

/// `[plant] initial_state` of an FMU plant: absent, the FMU's own start values.
pub const FMU_INITIAL_STATE: Key = Key::new(
    "initial_state",
    Type::Numbers(Len::Order),
    "$\\xi(0)$, the start values of `states`; absent: the FMU's own (each must have `initial` exact or approx to be set)",
)
.range(Range::Finite)
.absent();

/// The plant kinds' own keys.
pub const PLANTS: &[(&str, &[Key])] = &[
    (
        "one-link",
        &[
            Key::number(
                "inertia",
                1.0,
                Range::Positive,
                "$J$ of (4.1): $f = -\\frac{B}{J}\\xi_2 - \\frac{MGq}{J}\\sin\\xi_1$",
            )
            .eq("(4.1)"),
            Key::number("damping", 2.0, Range::Finite, "$B$ of (4.1)").eq("(4.1)"),
            Key::number("mass", 1.0, Range::Finite, "$M$ of (4.1)").eq("(4.1)"),
            Key::number("gravity", 10.0, Range::Finite, "$G$ of (4.1)").eq("(4.1)"),
            Key::number("length", 1.0, Range::Finite, "$q$ of (4.1)").eq("(4.1)"),
        ],
    ),
    (
        "third-order",
        &[
            Key::number(
                "a1",
                2.0,
                Range::Finite,
                "$a_1$ of $f = -a_1\\sin\\xi_1 - a_2\\xi_2 - a_3\\xi_3 + b\\cos(\\xi_1\\xi_2)$",
            ),
            Key::number("a2", 3.0, Range::Finite, "$a_2$"),
            Key::number("a3", 1.0, Range::Finite, "$a_3$"),
            Key::number("b", 0.5, Range::Finite, "$b$"),
        ],
    ),
    (
        "chain",
        &[
            Key::new("order", Type::Integer, "the order $n$")
                .range(Range::Integers(2, ppctl_core::controller::MAX_ORDER as u64)),
            Key::new(
                "f",
                Type::Expression,
                "$f(t, x_1..x_n)$ of (2.1), an expression in `t, x1..xn`",
            )
            .eq("(2.1)"),
        ],
    ),
    (
        "fmu",
        &[
            Key::new(
                "path",
                Type::Text,
                "the FMU file, relative to the scenario file; FMI 2.0 or 3.0, model exchange (integrated by ppctl) or co-simulation (stepped by the FMU, sampled loop only)",
            ),
            Key::new(
                "input",
                Type::Text,
                "the FMU's input variable that receives $u_\\mu$, the actuator's output",
            ),
            Key::new(
                "states",
                Type::Names(2, ppctl_core::controller::MAX_ORDER),
                "the FMU's variables that are $\\xi_1 \\dots \\xi_n$, in order: outputs, or for model exchange its continuous states",
            ),
            Key::new(
                "disturbance_input",
                Type::Text,
                "the FMU's input variable that receives $d$ of `[disturbance]`; absent: `[disturbance] d` must be 0",
            )
            .absent(),
            Key::new(
                "interface",
                Type::Choice(&["auto", "model-exchange", "co-simulation"]),
                "which of the FMU's interfaces to run: `auto` takes model exchange where the FMU has it",
            )
            .default(Lit::Str("auto")),
            Key::new(
                "parameters",
                Type::NumberTable,
                "`[plant.parameters]`: start values of the FMU's parameters, by its names; each is the key `plant.parameters.NAME`, checked against the model description (tunable parameters only)",
            )
            .absent(),
        ],
    ),
];

/// `[reference]`.
pub const REFERENCE: &[Key] = &[Key::new(
    "yd",
    Type::Expression,
    "$\\xi_d(t)$ (Assumption 2.1), an expression in `t`; its derivatives are symbolic",
)
.default(Lit::Str("sin(t)"))];

/// `[disturbance]`.
pub const DISTURBANCE: &[Key] = &[Key::new(
    "d",
    Type::Expression,
    "$d(t, \\xi)$ of (2.1), an expression in `t, x1..xn`",
)
.default(Lit::Str("0"))
.eq("(2.1)")];

/// `[actuator] kind`.
pub const ACTUATOR_KIND: Key = Key::new(
    "kind",
    Type::Choice(&["none", "dead-zone", "saturation"]),
    "`none` ($u_\\mu = \\mu$), `dead-zone` (2.2), `saturation` ($u_\\mu = \\min(\\max(\\mu, u_{min}), u_{max})$)",
)
.default(Lit::Str("none"));

/// The actuator kinds' own keys.
pub const ACTUATORS: &[(&str, &[Key])] = &[
    ("none", &[]),
    (
        "dead-zone",
        &[
            Key::number("slope", 5.0, Range::Positive, "dead-zone slope $m$")
                .eq("(2.2)")
                .slider(),
            Key::number(
                "right",
                6.0,
                Range::NonNegative,
                "right breakpoint $\\bar\\mu$: the zone is $(-\\underline\\mu, \\bar\\mu)$",
            )
            .eq("(2.2)")
            .slider(),
            Key::number(
                "left",
                6.0,
                Range::NonNegative,
                "left breakpoint $\\underline\\mu$",
            )
            .eq("(2.2)")
            .slider(),
        ],
    ),
    (
        "saturation",
        &[
            Key::new("min", Type::Number, "lower limit $u_{min}$, below `max`")
                .range(Range::Finite),
            Key::new("max", Type::Number, "upper limit $u_{max}$").range(Range::Finite),
        ],
    ),
];

/// `[controller.funnel] kind` and `transform`; their defaults are the controller kind's.
pub const FUNNEL_KIND: Key = Key::new(
    "kind",
    Type::Choice(&["polynomial", "fractional", "exponential"]),
    "`polynomial` (2.8)/(2.13), `fractional` (Qiu's $q(t)$ (4.3), with `transform = \"tan\"` only), `exponential` $(\\rho_0 - \\rho_\\infty)e^{-at} + \\rho_\\infty$",
)
.rule_written(
    || super::controllers::by_kind(|k| format!("`{}`", k.funnel.0)),
    |c| Value::String(super::controllers::kind_of(c).funnel.0.into()),
)
.eq("(2.8), (2.13), (4.3)");

/// `[controller.funnel] transform`.
pub const FUNNEL_TRANSFORM: Key = Key::new(
    "transform",
    Type::Choice(&["log", "tan"]),
    "`log` (2.11): the asymmetric funnel $h_{low} < e < h_{up}$; `tan` (4.3): the symmetric $|e| < q(t)$",
)
.rule_written(
    || super::controllers::by_kind(|k| format!("`{}`", k.funnel.1)),
    |c| Value::String(super::controllers::kind_of(c).funnel.1.into()),
)
.eq("(2.11), (4.3)");

/// The funnel's bounds, by transform.
pub const FUNNEL_BOUNDS: &[(&str, &[Key])] = &[
    ("log", &[
        Key::number("lower0", 3.6, Range::Finite, "$l_0$ of $h_{low} = h(t; l_0, l_a, t^s)$, below `upper0`").eq("(2.8)").slider(),
        Key::number("lower_inf", -0.05, Range::Finite, "$l_a$, below `upper_inf`").eq("(2.8)").slider(),
        Key::number("upper0", 6.4, Range::Finite, "$k_0$ of $h_{up} = h(t; k_0, k_a, t^s)$").eq("(2.8)").slider(),
        Key::number("upper_inf", 0.05, Range::Finite, "$k_a$").eq("(2.8)").slider(),
        Key::new("paper_ordering", Type::Bool,
            "enforce the paper's $l_a < l_0 < k_0$ and $l_a < k_a < k_0$ (both bounds decrease, Definition 2.1); `false` allows a rising lower bound, e.g. a symmetric funnel $-h < e < h$")
            .default(Lit::Bool(true)),
    ]),
    ("tan", &[
        Key::number("q0", 5.9, Range::Positive, "$q_0$ of the symmetric bound: $q(0) = q_0 + q_\\infty$ for `fractional`, $q_0$ otherwise (a choice, `docs/method.md` §11)").eq("(4.3)").slider(),
        Key::number("q_inf", 0.05, Range::Positive, "$q_\\infty$").eq("(4.3)").slider(),
    ]),
];

/// The funnel's shape, by kind.
pub const FUNNEL_SHAPES: &[(&str, &[Key])] = &[
    (
        "polynomial",
        &[Key::new(
            "order",
            Type::Integer,
            "polynomial order $m$: $h, \\dot h, \\dots, h^{(m-1)}$ are continuous at $t^s$",
        )
        .rule(
            "`2`, and $n - 1$ from $n = 4$ on: funnel control reads the funnel's derivatives up to $h^{(n-1)}$, and a stage error jumps where $h^{(m-1)}$ does",
            |c| Value::Integer(c.n.saturating_sub(1).max(2) as i64),
        )
        .range(Range::Integers(2, 64))
        .eq("(2.13)")],
    ),
    (
        "fractional",
        &[Key::number(
            "l",
            10.0 / 13.0,
            Range::Open(0.0, 1.0),
            "$l = n_0/m_0$ of (4.3)",
        )
        .eq("(4.3)")],
    ),
    (
        "exponential",
        &[Key::number("rate", 0.5, Range::Positive, "decay rate $a$").slider()],
    ),
];

/// `[sampled]`: present, the controller runs at a fixed rate.
pub const SAMPLED: &[Key] = &[
    Key::new("rate", Type::Number, "controller rate (Hz), $T_s = 1/\\text{rate}$: at most `duration`, a whole number of `simulation.dt` (fixed-step methods), dividing `record_interval`")
        .range(Range::Positive).slider(),
    Key::new("noise_std", Type::Numbers(Len::OrderOrEmpty), "standard deviation of white Gaussian noise on each measured state; one number for every state")
        .default(Lit::Nums(&[]))
        .range(Range::NonNegative).slider(),
    Key::new("seed", Type::Integer, "noise seed: the same seed gives identical results")
        .default(Lit::Int(0))
        .range(Range::Integers(0, i64::MAX as u64)),
];

/// The sampling interval $T_s = 1/\text{rate}$ of a valid `[sampled]`, if there is one.
fn sampling_interval(c: &Context) -> Option<f64> {
    let rate = c.num("sampled.rate");
    (rate.is_finite() && rate > 0.0).then(|| 1.0 / rate)
}

/// Whether `x` is $m \ge 1$ times `unit`, within $10^{-9}$ relative: the test the integrators
/// and the sampled-data runner apply, so that what passes here also passes there.
pub fn whole_multiple(x: f64, unit: f64) -> bool {
    let m = (x / unit).round();
    m >= 1.0 && (x - m * unit).abs() <= 1e-9 * x
}

/// `simulation.dt`: `1e-4`, or with `[sampled]` the largest step up to it that divides $T_s$
/// (`1e-4` itself where it does, so that a rate that fits keeps its results).
fn sampled_step(c: &Context) -> Value {
    const STEP: f64 = 1e-4;
    Value::Float(match sampling_interval(c) {
        Some(ts) if !whole_multiple(ts, STEP) => ts / (ts / STEP).ceil(),
        _ => STEP,
    })
}

/// `simulation.record_interval`: `0.01`, or with `[sampled]` the smallest multiple of $T_s$
/// from it (`0.01` itself where $T_s$ divides it).
fn sampled_record_interval(c: &Context) -> Value {
    const RECORD: f64 = 0.01;
    Value::Float(match sampling_interval(c) {
        Some(ts) if !whole_multiple(RECORD, ts) => ts * (RECORD / ts).ceil(),
        _ => RECORD,
    })
}

/// The keys of the `(kind, keys)` list `list` for `kind` (none for an unknown kind).
pub fn of_kind<'a>(list: &'a [(&'a str, &'a [Key])], kind: &str) -> &'a [Key] {
    list.iter()
        .find(|(k, _)| *k == kind)
        .map_or(&[], |(_, keys)| keys)
}
