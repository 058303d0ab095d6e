//! `ppctl tune SCENARIO.toml`: the search a scenario gets as it stands, with no tune file.
//!
//! - **Searched keys**: its controller kind's main gains ([`main_gains`]), on a log scale, one
//!   dimension per entry of an array, each between the bounds the kind lists;
//! - **constraint**: the funnel kept (and any of the scenario's `[compare.tune] constraints`);
//! - **objective**: the scenario's `[compare] rank_by` when it gives one, else
//!   [`DEFAULT_OBJECTIVE`]: the IAE with the peak $|u|$ weighed in, so that the design found is
//!   one a user would deploy, not the last drop of IAE bought with an absurd kick at $t = 0$;
//! - **budget** [`BUDGET`], seed 1 (`--budget`, `--seed` replace them);
//! - **start**: the scenario's own values are the first candidate evaluated (clamped into the
//!   box), so the search never reports a design worse than the one it was given.

use super::comparison::{gains_table, main_gains, rank_objective};
use super::{Mode, Searched, Tune};
use crate::scenario::{Problem, Scenario, ScenarioError};

/// Evaluations of a scenario's search unless `--budget` says.
pub const BUDGET: usize = 150;

/// The objective without a `[compare] rank_by`: $\text{IAE} + 10^{-3}\,\max|u|$. On the
/// benchmark plants a design that keeps the funnel needs a peak of 1.6 to 265 while the IAE is
/// 0.01 to 1, so a peak of a thousand costs as much as an IAE of one.
pub const DEFAULT_OBJECTIVE: &[(&str, f64)] = &[("iae", 1.0), ("peak_abs_u", 1e-3)];

/// Whether `file` (a parsed TOML file) is a scenario rather than a tune or falsify file.
pub fn is_scenario(file: &toml::Table) -> bool {
    !file.contains_key("scenario") && !file.contains_key("study") && file.contains_key("plant")
}

/// The search of the scenario `tree` (read from `origin`) with the overrides `sets`;
/// `budget` replaces [`BUDGET`].
pub fn tune_of_scenario(
    tree: toml::Table,
    origin: &str,
    sets: &[String],
    budget: Option<usize>,
) -> Result<Tune, ScenarioError> {
    let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
        file: origin.to_string(),
        problems,
    };
    let scenario = Scenario::from_tree_with_sets(tree.clone(), origin, sets)?;
    let resolved = scenario.resolved_tree();
    let kind = crate::scenario::key::at(&resolved, "controller.kind")
        .and_then(toml::Value::as_str)
        .unwrap_or_default()
        .to_string();
    let gains = main_gains(&kind);
    if gains.is_empty() {
        return Err(invalid(vec![Problem {
            key: "controller.kind".into(),
            value: kind,
            message: "has no main gains to search: write a tune file naming the keys".into(),
        }]));
    }
    let compare = tree.get("compare").and_then(toml::Value::as_table);
    let mut section = compare
        .and_then(|c| c.get("tune"))
        .and_then(toml::Value::as_table)
        .cloned()
        .unwrap_or_default();
    // A comparison's search budget and parameters are not this search's.
    section.remove("parameters");
    section.insert("budget".into(), toml::Value::Integer(BUDGET as i64));
    if !section.contains_key("objective") {
        let objective = match compare
            .and_then(|c| c.get("rank_by"))
            .and_then(toml::Value::as_str)
        {
            Some(metric) => rank_objective(metric),
            None => DEFAULT_OBJECTIVE
                .iter()
                .map(|(metric, weight)| ((*metric).into(), toml::Value::Float(*weight)))
                .collect(),
        };
        section.insert("objective".into(), toml::Value::Table(objective));
    }
    section.insert("parameters".into(), toml::Value::Table(gains_table(gains)));
    let mut base = tree;
    crate::scenario::apply_sets(&mut base, sets).map_err(invalid)?;
    Tune::from_section(
        Mode::Tune,
        origin,
        &section,
        Searched {
            base,
            scenario_origin: origin.to_string(),
            sets: sets.to_vec(),
            study: None,
        },
        budget,
        Vec::new(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = include_str!("../../../../scenarios/paper-proposed.toml");

    fn tune(text: &str) -> Tune {
        let tree = crate::scenario::parse_tree(text, "s.toml").unwrap();
        assert!(is_scenario(&tree));
        tune_of_scenario(tree, "s.toml", &[], None).unwrap()
    }

    #[test]
    fn a_scenario_searches_its_kinds_main_gains_from_its_own_values() {
        let t = tune(PAPER);
        let keys: Vec<&str> = t.dimensions.iter().map(|d| d.key.as_str()).collect();
        assert_eq!(
            keys,
            [
                "controller.k.0",
                "controller.k.1",
                "controller.observer.c1",
                "controller.observer.c2",
                "controller.tau.0"
            ]
        );
        assert_eq!(t.budget, BUDGET);
        assert!(t
            .constraints
            .contains(&super::super::Constraint::FunnelKept));
        // The paper's [compare.tune] gives the objective and bounds the peak.
        assert_eq!(t.objective.get("iae"), Some(&1.0));
        assert_eq!(t.objective.get("control_total_variation"), Some(&0.001));
        assert!(t.constraints.iter().any(|c| c.name() == "peak_abs_u"));
        // The first candidate is the scenario as written, exactly: k = 5, c = 5, τ = 20.
        let start = t.start.clone().unwrap();
        assert_eq!(t.values_of(&start.point), [5.0, 5.0, 5.0, 5.0, 20.0]);
        // Elsewhere the box's map: within a rounding of its point's image.
        for (d, (&u, v)) in t
            .dimensions
            .iter()
            .zip(start.point.iter().zip(&start.values))
        {
            assert!((d.value(u) - v).abs() < 1e-12 * v, "{}", d.key);
        }
        assert!(t
            .sets_of(&start.point)
            .contains(&"controller.k.0=5".to_string()));
    }

    #[test]
    fn without_a_comparison_the_objective_weighs_the_peak_in() {
        let third = include_str!("../../../../scenarios/third-order-chain.toml");
        let without = &third[..third.find("[compare.tune]").unwrap()];
        let t = tune(without);
        let want: std::collections::BTreeMap<String, f64> = DEFAULT_OBJECTIVE
            .iter()
            .map(|(m, w)| (m.to_string(), *w))
            .collect();
        assert_eq!(t.objective, want);
    }
}
