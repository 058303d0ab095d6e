//! The controller kinds a scenario can name: one module a kind, each declaring its keys (with
//! defaults, ranges and meanings), the plant orders it supports, the checks across its keys,
//! and how its law is built from them. [`KINDS`] registers them: adding a kind is its law in
//! `ppctl-core`, a module here, one line in [`KINDS`], and its section in `docs/`.

mod adrc;
mod blf;
mod funnel;
mod pid;
mod ppc_lc;
mod proposed;
mod qiu;
mod sliding;

use super::error::Problem;
use super::key::{Checker, Context, Key, Range};
use ppctl_core::controller::AnyController;
use ppctl_core::funnel::Funnel;
use ppctl_core::fuzzy::{GaussianBasis, RuleBase};
use ppctl_core::CoreError;
use serde::de::DeserializeOwned;

/// Every controller kind, in the order a comparison lists them.
pub static KINDS: &[&LawKind] = &[
    &proposed::KIND,
    &qiu::KIND,
    &ppc_lc::KIND,
    &funnel::KIND,
    &adrc::KIND,
    &sliding::SMC,
    &sliding::STA,
    &pid::KIND,
    &blf::KIND,
];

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
fn core(section: &'static str) -> impl Fn(CoreError) -> Problem {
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

/// A default of every kind in words, from `value` of each: the most common value as "every
/// other kind", the others by name (`` `10` qiu, `15` every other kind ``).
pub fn by_kind(value: fn(&LawKind) -> String) -> String {
    let values: Vec<String> = KINDS.iter().map(|k| value(k)).collect();
    let most = values
        .iter()
        .max_by_key(|v| values.iter().filter(|w| w == v).count())
        .cloned()
        .unwrap_or_default();
    let mut others: Vec<String> = Vec::new();
    for (k, v) in KINDS.iter().zip(&values) {
        if *v != most {
            others.push(format!("{v} {}", k.name));
        }
    }
    if others.is_empty() {
        format!("{most} every kind")
    } else {
        format!("{}, {most} every other kind", others.join(", "))
    }
}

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

/// `[controller] kind`.
pub const KIND_KEY: Key = Key::new(
    "kind",
    super::key::Type::Law,
    "the law: `proposed` ((3.1)–(3.7)), `qiu` ((4.3)), or a baseline (`docs/comparison.md`)",
);

/// The keys every kind reads, before its own.
pub const COMMON: &[Key] = &[
    Key::new(
        "ts",
        super::key::Type::Number,
        "preset time $t^s$ of the funnel (s)",
    )
    .rule_written(
        || by_kind(|k| format!("`{}`", k.ts)),
        |c| toml::Value::Float(kind_of(c).ts),
    )
    .range(Range::Positive)
    .eq("(2.8), (4.3)")
    .slider(),
    Key::new(
        "slope",
        super::key::Type::Number,
        "the slope $m$ the law divides by, known to the controller (the nominal input gain $b_0$)",
    )
    .rule(
        "the dead-zone's `slope`, else `1`",
        super::sections::nominal_slope,
    )
    .range(Range::Positive)
    .eq("(3.7)"),
];

/// The kind named `name`.
pub fn find(name: &str) -> Option<&'static LawKind> {
    KINDS.iter().copied().find(|k| k.name == name)
}

/// The kind `controller.kind` names in `c` (the first kind if it names none, for rules read
/// after a bad kind was reported).
pub fn kind_of(c: &Context) -> &'static LawKind {
    find(c.text("controller.kind")).unwrap_or(KINDS[0])
}

/// The kind's keys of the resolved `[controller]` table, typed.
fn params<P: DeserializeOwned>(table: &toml::Table) -> Result<P, LawError> {
    P::deserialize(toml::Value::Table(table.clone())).map_err(|e| Problem {
        key: "controller".into(),
        value: String::new(),
        message: format!("the resolved table does not read as the kind's keys: {e}"),
    })
}

/// Inner widths given as numbers, or (for `"initial"`) a placeholder of 1 each that
/// [`AnyController::with_initial_widths`] replaces by twice each stage's initial error.
fn widths(v: &toml::Value, n: usize) -> Vec<f64> {
    match v.as_array() {
        Some(a) => a.iter().filter_map(super::key::as_number).collect(),
        None => vec![1.0; n - 1],
    }
}

/// Whether the widths at `key` of a resolved table are to be fitted to the initial state.
pub fn fitted(table: &toml::Table, key: &str) -> bool {
    table.get(key).and_then(toml::Value::as_str) == Some("initial")
}

/// No checks across keys.
fn no_checks(_: &mut Checker, _: &Context) {}

/// The resolved `[controller.fuzzy]` table.
#[derive(serde::Deserialize)]
struct Fuzzy {
    centres: Vec<f64>,
    widths: Vec<f64>,
    rules: String,
}

impl Fuzzy {
    fn basis(&self, n: usize) -> Result<GaussianBasis<f64>, LawError> {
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
fn check_fuzzy(c: &mut Checker, ctx: &Context) {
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
                .map_or_else(String::new, super::key::repr),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinds_are_the_cores_laws_in_its_order() {
        let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
        assert_eq!(names, ppctl_core::controller::KINDS);
    }

    #[test]
    fn names_are_unique_and_orders_are_ones_a_plant_can_have() {
        for (i, a) in KINDS.iter().enumerate() {
            assert!(
                KINDS[i + 1..].iter().all(|b| b.name != a.name),
                "{}",
                a.name
            );
            let (lo, hi) = a.orders;
            assert!(
                2 <= lo && lo <= hi && hi <= ppctl_core::controller::MAX_ORDER,
                "{}",
                a.name
            );
            let mut names: Vec<&str> = a.own_keys().map(|k| k.name).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), a.own_keys().count(), "{}: a key twice", a.name);
        }
    }
}
