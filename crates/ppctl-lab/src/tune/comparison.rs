//! `ppctl compare --tune BUDGET`: every controller of a comparison tuned over its main gains on
//! the same objective, constraints, seed and budget, then compared as tuned.
//!
//! The objective, constraints and seed come from the scenario's `[compare.tune]`, written as a
//! tune file's `[tune]`:
//!
//! ```toml
//! [compare.tune]
//! seed = 1
//! objective = { iae = 1.0, control_total_variation = 0.001 }
//! constraints = { peak_abs_u = { max = 25.0 } }   # funnel_kept = true is the default
//! ```
//!
//! Without an objective, the comparison's `rank_by` metric is minimised (maximised for the
//! funnel's margin and distance). Each kind's searched keys are its [`main_gains`], on a log scale,
//! one dimension per entry of an array; an entry's other keys and overrides stay as given, and
//! the scenario's `ts`, `slope` and funnel are never searched (every law is judged by the same
//! funnel and knows the same nominal plant).

use super::{Mode, Searched, Tune};
use crate::compare::{larger_is_better, Comparison};
use crate::scenario::{Problem, ScenarioError};

pub use crate::scenario::controllers::Gains;

/// The main gains of `kind` (none for a kind not registered): its [`LawKind`]'s
/// `main_gains`.
///
/// [`LawKind`]: crate::scenario::controllers::LawKind
pub fn main_gains(kind: &str) -> Gains {
    crate::scenario::controllers::find(kind).map_or(&[], |k| k.main_gains)
}

/// The objective that ranks as `[compare] rank_by = metric` does: the metric, minimised
/// (maximised for the funnel's margin and distance), as `[tune] objective` holds it.
pub(super) fn rank_objective(metric: &str) -> toml::Table {
    let weight = if larger_is_better(metric) { -1.0 } else { 1.0 };
    let mut objective = toml::Table::new();
    objective.insert(metric.into(), toml::Value::Float(weight));
    objective
}

/// `gains` as `[tune.parameters]` holds them: `"controller.KEY" = { min, max, scale = "log" }`.
pub(super) fn gains_table(gains: Gains) -> toml::Table {
    let mut parameters = toml::Table::new();
    for (key, min, max) in gains {
        let mut bounds = toml::Table::new();
        bounds.insert("min".into(), toml::Value::Float(*min));
        bounds.insert("max".into(), toml::Value::Float(*max));
        bounds.insert("scale".into(), "log".into());
        parameters.insert(format!("controller.{key}"), toml::Value::Table(bounds));
    }
    parameters
}

/// The tuning of entry `i` of `comparison` with `budget` evaluations.
pub fn entry_tune(comparison: &Comparison, i: usize, budget: usize) -> Result<Tune, ScenarioError> {
    let entry = &comparison.entries[i];
    let origin = format!("{} [compare.tune]", comparison.origin);
    let mut section = comparison.tune.clone();
    if let Some(v) = section.get("parameters") {
        return Err(ScenarioError::Invalid {
            file: comparison.origin.clone(),
            problems: vec![Problem {
                key: "compare.tune.parameters".into(),
                value: v.to_string(),
                message: "the keys searched are each kind's main gains (docs/comparison.md); \
                          to search others, write a tune file for that controller"
                    .into(),
            }],
        });
    }
    if !section.contains_key("objective") {
        section.insert(
            "objective".into(),
            toml::Value::Table(rank_objective(&comparison.rank_by)),
        );
    }
    section.insert(
        "parameters".into(),
        toml::Value::Table(gains_table(main_gains(entry.kind.name()))),
    );
    Tune::from_section(
        Mode::Tune,
        &origin,
        &section,
        Searched {
            base: comparison.tree_of(i)?,
            scenario_origin: comparison.origin_of(i),
            sets: entry.sets.clone(),
            study: None,
        },
        Some(budget),
        Vec::new(),
    )
}

/// A controller's tuning, done.
#[derive(Debug, Clone)]
pub struct Tuned {
    /// The tuning.
    pub tune: Tune,
    /// Its evaluations.
    pub evaluations: super::Evaluations,
    /// The values found, as overrides (`controller.k.0=…`).
    pub values: Vec<String>,
}

/// Runs `tune` (entry `i`'s, from [`entry_tune`]) on the current rayon pool and appends what
/// it found to the entry's overrides: the best feasible candidate, else the least violating.
/// `done` is called with each evaluation. An error if not one candidate could run.
pub fn tune_entry(
    comparison: &mut Comparison,
    i: usize,
    tune: Tune,
    done: &(dyn Fn(&[f64], &super::Evaluation) + Sync),
) -> Result<Tuned, String> {
    let evaluations = super::run(&tune, Vec::new(), done);
    let entry = &mut comparison.entries[i];
    let Some(best) = super::best(&evaluations).filter(|b| b.value.verdict.is_some()) else {
        return Err(format!(
            "{}: not one candidate of its tuning could run ({})",
            entry.name,
            evaluations
                .first()
                .and_then(|e| e.value.reason.clone())
                .unwrap_or_default()
        ));
    };
    let values = tune.sets_of(&best.point);
    entry.sets.extend(values.iter().cloned());
    Ok(Tuned {
        tune,
        evaluations,
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ControllerKind;

    #[test]
    fn every_kind_has_main_gains_and_they_are_keys_it_reads() {
        for kind in ControllerKind::all() {
            let gains = main_gains(kind.name());
            assert!(!gains.is_empty(), "{}", kind.name());
            for (key, min, max) in gains {
                assert!(0.0 < *min && min < max, "{} {key}", kind.name());
                assert!(
                    kind.keys().contains(key),
                    "{}: {key} is not one of {:?}",
                    kind.name(),
                    kind.keys()
                );
            }
        }
    }
}
