//! The `[controller]` table every law runs with when several share one scenario: a
//! comparison's entry, a study's run on its controller axis, a tuning's candidate. Every
//! kind takes the scenario's `ts`, `slope` and funnel as resolved, so that each is judged by
//! the same funnel and knows the same nominal plant; the registry of kinds
//! ([`controllers`](crate::scenario::controllers)) knows nothing of this.

use crate::scenario::controllers::LawKind;
use crate::scenario::Problem;

/// The `[controller]` table of kind `kind` on a scenario whose `[controller]` table is
/// `written` (as the file and its overrides give it) and `resolved` (every default filled in),
/// with the keys `own` over it: what `ppctl compare` runs for an entry and a study for a run.
///
/// Every kind takes the scenario's `ts`, `slope` and `[controller.funnel]` as resolved, so
/// that every law is judged by the same funnel and knows the nominal plant's slope (a study
/// that draws `actuator.slope` does not hand it to the controller); the scenario's own kind
/// also takes the rest of its written table. Then each key of `own` replaces the one before
/// (`funnel` as a whole).
pub fn table_for(
    written: &toml::Table,
    resolved: &toml::Table,
    kind: &LawKind,
    own: &toml::Table,
) -> toml::Table {
    let mut table = toml::Table::new();
    table.insert("kind".into(), kind.name.into());
    for key in ["ts", "slope", "funnel"] {
        if let Some(v) = resolved.get(key) {
            table.insert(key.into(), v.clone());
        }
    }
    if written.get("kind").and_then(toml::Value::as_str) == Some(kind.name) {
        for (k, v) in written {
            if !table.contains_key(k) {
                table.insert(k.clone(), v.clone());
            }
        }
    }
    for (k, v) in own {
        if k != "kind" {
            table.insert(k.clone(), v.clone());
        }
    }
    table
}

/// The resolved `ts`, `slope` and `[controller.funnel]` of the scenario `tree` with the
/// overrides `sets`: what [`table_for`] carries over to every kind. The tree's controller keys
/// of its own kind are left out, so that an override meant for the kinds compared
/// (`controller.kp=3` for PID) does not stop the scenario's own kind from resolving.
pub fn nominal(tree: &toml::Table, sets: &[String]) -> Result<toml::Table, Vec<Problem>> {
    let mut skeleton = tree.clone();
    crate::scenario::apply_sets(&mut skeleton, sets)?;
    if let Some(toml::Value::Table(c)) = skeleton.get_mut("controller") {
        c.retain(|k, _| ["kind", "ts", "slope", "funnel"].contains(&k));
    }
    let resolved = crate::scenario::resolve::resolve_tree(&skeleton)?;
    Ok(match resolved.get("controller") {
        Some(toml::Value::Table(c)) => c.clone(),
        _ => toml::Table::new(),
    })
}
