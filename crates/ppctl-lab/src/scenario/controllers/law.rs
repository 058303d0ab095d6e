//! What a kind's module declares ([`LawKind`]) and builds from ([`LawInput`]), and what the
//! kinds share: the translation of a core constructor's complaint, typed keys, inner widths,
//! and the fuzzy approximator's keys and checks (proposed, qiu).

use crate::scenario::error::Problem;
use crate::scenario::key::{Checker, Context, Key, Len, Lit, Range, Type};
use ppctl_core::controller::AnyController;
use ppctl_core::funnel::Funnel;
use ppctl_core::fuzzy::{GaussianBasis, RuleBase};
use ppctl_core::CoreError;
use serde::de::DeserializeOwned;

/// What building a law gets: the plant's order, the kind's resolved keys, the scenario's
/// funnel and the slope the law divides by.
pub struct LawInput<'a> {
    /// The plant's order $n$.
    pub n: usize,
    /// The resolved `[controller]` table (every key of the kind present).
    pub table: &'a toml::Table,
    /// The funnel of `[controller.funnel]` with `ts`.
    pub funnel: Funnel<f64>,
    /// `controller.slope`.
    pub slope: f64,
}

/// Why a law could not be built: a core constructor's complaint, under the table of the
/// scenario it concerns (see [`core_problem`]).
pub type LawError = Problem;

/// A core constructor's complaint, under the scenario table `section` it came from.
pub fn core_problem(section: &str, e: CoreError) -> Problem {
    match e {
        CoreError::InvalidParameter {
            name,
            index,
            value,
            requirement,
        } => Problem {
            key: match index {
                Some(i) => format!("{section} ({name}[{i}])"),
                None => format!("{section} ({name})"),
            },
            value: value.to_string(),
            message: requirement.to_string(),
        },
        other => Problem {
            key: section.to_string(),
            value: String::new(),
            message: other.to_string(),
        },
    }
}

/// [`core_problem`] under `section`, for `map_err`.
pub(super) fn core(section: &'static str) -> impl Fn(CoreError) -> Problem {
    move |e| core_problem(section, e)
}

/// A kind of controller, as a scenario names it.
pub struct LawKind {
    /// The name a scenario writes: `proposed`, `ppc-lc`, ….
    pub name: &'static str,
    /// The law and its source, in a line.
    pub summary: &'static str,
    /// What the law reads of the plant and the reference, and what it estimates.
    pub reads: &'static str,
    /// The plant orders it supports, inclusive.
    pub orders: (usize, usize),
    /// The default preset time $t_s$ of its funnel.
    pub ts: f64,
    /// The default `[controller.funnel]` kind and transform.
    pub funnel: (&'static str, &'static str),
    /// Its keys that are bandwidths of dynamics it integrates (command filters, observers):
    /// in a sampled run, forward Euler over a period $T_s$ turns marginal as
    /// bandwidth $\cdot T_s$ grows, so each is checked against the period.
    pub bandwidths: &'static [&'static str],
    /// Its own keys of `[controller]` (besides `kind`, `ts`, `slope` and the funnel), in the
    /// order they are read: a rule may read the keys before it.
    pub keys: &'static [&'static [Key]],
    /// Checks across its resolved keys.
    pub check: fn(&mut Checker, &Context),
    /// Builds the law.
    pub build: fn(&LawInput) -> Result<AnyController<f64>, LawError>,
    /// Its key of inner widths that `"initial"` fits to the initial state (ppc-lc's `rho0`,
    /// funnel control's `psi0`), if it has one.
    pub initial_widths: Option<&'static str>,
    /// The keys that set its speed and effort, which `ppctl tune SCENARIO` and `compare
    /// --tune` search: `(key, min, max)`, each on a log scale, one dimension per entry of an
    /// array; never the funnel every law shares.
    pub main_gains: Gains,
}

/// A kind's main gains: `(key, min, max)`, each on a log scale.
pub type Gains = &'static [(&'static str, f64, f64)];

impl LawKind {
    /// Every key of its own, in order.
    pub fn own_keys(&self) -> impl Iterator<Item = &'static Key> + '_ {
        self.keys.iter().flat_map(|group| group.iter())
    }

    /// Whether it controls a plant of order `n`.
    pub fn fits(&self, n: usize) -> bool {
        (self.orders.0..=self.orders.1).contains(&n)
    }

    /// The orders it supports, in words.
    pub fn orders_text(&self) -> String {
        match self.orders {
            (a, b) if a == b => format!("n = {a}"),
            (a, b) => format!("n = {a}..={b}"),
        }
    }
}

/// The kind's keys of the resolved `[controller]` table, typed.
pub(super) fn params<P: DeserializeOwned>(table: &toml::Table) -> Result<P, LawError> {
    P::deserialize(toml::Value::Table(table.clone())).map_err(|e| Problem {
        key: "controller".into(),
        value: String::new(),
        message: format!("the resolved table does not read as the kind's keys: {e}"),
    })
}

/// Inner widths given as numbers, or (for `"initial"`) a placeholder of 1 each that
/// [`AnyController::with_initial_widths`] replaces by twice each stage's initial error.
pub(super) fn widths(v: &toml::Value, n: usize) -> Vec<f64> {
    match v.as_array() {
        Some(a) => a
            .iter()
            .filter_map(crate::scenario::key::as_number)
            .collect(),
        None => vec![1.0; n - 1],
    }
}

/// Whether the widths at `key` of a resolved table are to be fitted to the initial state.
pub fn fitted(table: &toml::Table, key: &str) -> bool {
    table.get(key).and_then(toml::Value::as_str) == Some("initial")
}

/// No checks across keys.
pub(super) fn no_checks(_: &mut Checker, _: &Context) {}

/// The resolved `[controller.fuzzy]` table.
#[derive(serde::Deserialize)]
pub(super) struct Fuzzy {
    centres: Vec<f64>,
    widths: Vec<f64>,
    rules: String,
}

impl Fuzzy {
    pub(super) fn basis(&self, n: usize) -> Result<GaussianBasis<f64>, LawError> {
        let rules = if self.rules == "grid" {
            RuleBase::Grid
        } else {
            RuleBase::Paired
        };
        GaussianBasis::uniform(n, &self.centres, &self.widths, rules)
            .map_err(core("controller.fuzzy"))
    }
}

/// `[controller.fuzzy]` across its keys: one width or one per centre; a grid of bounded size.
pub(super) fn check_fuzzy(c: &mut Checker, ctx: &Context) {
    let len = |k: &str| {
        ctx.get(k)
            .and_then(toml::Value::as_array)
            .map_or(0, Vec::len)
    };
    let (centres, widths) = (
        len("controller.fuzzy.centres"),
        len("controller.fuzzy.widths"),
    );
    if widths != 1 && widths != centres {
        c.fail(
            "controller.fuzzy.widths",
            ctx.get("controller.fuzzy.widths")
                .map_or_else(String::new, crate::scenario::key::repr),
            format!("needs 1 width (for all sets) or {centres} (one per centre)"),
        );
    }
    if ctx.text("controller.fuzzy.rules") == "grid" {
        let rules = (centres as f64).powi(ctx.n as i32);
        if rules > 100_000.0 {
            c.fail(
                "controller.fuzzy.rules",
                "\"grid\"",
                format!(
                    "{centres} sets on {} inputs make {rules} rules; use \"paired\" or fewer centres",
                    ctx.n
                ),
            );
        }
    }
}

/// The fuzzy approximator, read by the laws that have one (proposed, qiu).
pub const FUZZY: &[Key] = &[
    Key::new("fuzzy.centres", Type::Numbers(Len::Between(1, ppctl_core::fuzzy::MAX_SETS)),
        "centres of the Gaussian sets, the same on every input $\\xi_1..\\xi_n$")
        .default(Lit::Nums(&[-5.0, -4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]))
        .range(Range::Finite)
        .eq("(2.14), (4.4)"),
    Key::new("fuzzy.widths", Type::Numbers(Len::Between(1, ppctl_core::fuzzy::MAX_SETS)),
        "widths $w$ in $\\exp(-(\\xi - c)^2/(2w^2))$: one for all sets, or one per centre")
        .default(Lit::Nums(&[1.0]))
        .range(Range::Positive)
        .eq("(2.14), (4.4)"),
    Key::new("fuzzy.rules", Type::Choice(&["paired", "grid"]),
        "`paired`: rule $l$ uses set $l$ of every input (a choice, `docs/method.md` §4); `grid`: every combination, at most 100000 rules")
        .default(Lit::Str("paired"))
        .eq("(2.15), (2.16)"),
];
