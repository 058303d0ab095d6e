//! The controller kinds a scenario can name: one module a kind, each declaring its keys (with
//! defaults, ranges and meanings), the plant orders it supports, the checks across its keys,
//! and how its law is built from them. [`KINDS`] registers them: adding a kind is its law in
//! `ppctl-core`, a module here, one line in [`KINDS`], and its section in `docs/`. What a
//! module declares, and the helpers the kinds share, are in `law.rs`.

mod adrc;
mod blf;
mod funnel;
mod law;
mod pid;
mod ppc_lc;
mod proposed;
mod qiu;
mod sliding;

pub use law::{core_problem, fitted, Gains, LawError, LawInput, LawKind};

use super::key::{Context, Key, Range, Type};

/// Every controller kind, in the order a comparison lists them.
pub const KINDS: &[&LawKind] = &[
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

/// The kinds' names, in the order of [`KINDS`]: the values `controller.kind` may take.
pub const KIND_NAMES: &[&str] = &{
    let mut names = [""; KINDS.len()];
    let mut i = 0;
    while i < KINDS.len() {
        names[i] = KINDS[i].name;
        i += 1;
    }
    names
};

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

/// `[controller] kind`.
pub const KIND_KEY: Key = Key::new(
    "kind",
    Type::Choice(KIND_NAMES),
    "the law: `proposed` ((3.1)–(3.7)), `qiu` ((4.3)), or a baseline (`docs/comparison.md`)",
);

/// The keys every kind reads, before its own.
pub const COMMON: &[Key] = &[
    Key::new("ts", Type::Number, "preset time $t^s$ of the funnel (s)")
        .rule_written(
            || by_kind(|k| format!("`{}`", k.ts)),
            |c| toml::Value::Float(kind_of(c).ts),
        )
        .range(Range::Positive)
        .eq("(2.8), (4.3)")
        .slider(),
    Key::new(
        "slope",
        Type::Number,
        "the slope $m$ the law divides by, known to the controller (the nominal input gain $b_0$)",
    )
    .rule("the dead-zone's `slope`, else `1`", nominal_slope)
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

/// The default slope a controller divides by: the dead-zone's, else 1.
pub fn nominal_slope(c: &Context) -> toml::Value {
    toml::Value::Float(if c.text("actuator.kind") == "dead-zone" {
        c.num("actuator.slope")
    } else {
        1.0
    })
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
