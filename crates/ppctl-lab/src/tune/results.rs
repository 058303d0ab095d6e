//! A finished tuning reduced: the table of every evaluation and the summary (the best
//! candidate, its objective, each constraint with its margin, what was used).

use super::{best, Evaluations, Tune};
use crate::table::{Column, Table, TableError};
use serde::Serialize;
use std::collections::BTreeMap;

/// The table of every evaluation, in the optimiser's order: `evaluation`, one column per
/// dimension (its key, the value run), `u.<key>` (its unit-box coordinate, exact, for a
/// resume), `objective`, `feasible`, `violation`, each constraint's margin, `outcome`, `reason`.
pub fn evaluations_table(tune: &Tune, evaluations: &Evaluations) -> Result<Table, TableError> {
    let mut t = Table::new();
    t.push_column(
        "evaluation",
        Column::U64((0..evaluations.len() as u64).collect()),
    )?;
    for (i, d) in tune.dimensions.iter().enumerate() {
        t.push_column(
            &d.key,
            Column::F64(
                evaluations
                    .iter()
                    .map(|e| e.value.values.get(i).copied())
                    .collect(),
            ),
        )?;
    }
    for (i, d) in tune.dimensions.iter().enumerate() {
        t.push_column(
            format!("u.{}", d.key),
            Column::F64(
                evaluations
                    .iter()
                    .map(|e| e.point.get(i).copied())
                    .collect(),
            ),
        )?;
    }
    t.push_column(
        "objective",
        Column::F64(evaluations.iter().map(|e| e.value.objective).collect()),
    )?;
    t.push_column(
        "feasible",
        Column::Str(
            evaluations
                .iter()
                .map(|e| e.value.feasible.to_string())
                .collect(),
        ),
    )?;
    t.push_column(
        "violation",
        Column::F64(
            evaluations
                .iter()
                .map(|e| Some(e.value.violation).filter(|&v| v < f64::MAX))
                .collect(),
        ),
    )?;
    for (i, c) in tune.constraints.iter().enumerate() {
        t.push_column(
            format!("margin.{}", c.name()),
            Column::F64(
                evaluations
                    .iter()
                    .map(|e| e.value.constraints.get(i).and_then(|m| m.margin))
                    .collect(),
            ),
        )?;
    }
    if tune.samples.is_some() {
        // Missing for a candidate that could not run: counts as reals, which may be missing.
        let of = |f: fn(&super::evaluate::SampleRuns) -> f64| {
            Column::F64(
                evaluations
                    .iter()
                    .map(|e| e.value.samples.as_ref().map(f))
                    .collect(),
            )
        };
        t.push_column("samples", of(|s| s.runs as f64))?;
        t.push_column("samples_kept", of(|s| s.kept as f64))?;
        t.push_column("worst_run", of(|s| s.worst as f64))?;
    }
    t.push_column(
        "outcome",
        Column::Str(
            evaluations
                .iter()
                .map(|e| crate::study::outcome_name(e.value.outcome()).to_string())
                .collect(),
        ),
    )?;
    t.push_column(
        "reason",
        Column::Str(
            evaluations
                .iter()
                .map(|e| e.value.reason.clone().unwrap_or_default())
                .collect(),
        ),
    )?;
    Ok(t)
}

/// A constraint of the best candidate.
#[derive(Debug, Clone, Serialize)]
pub struct ConstraintSummary {
    /// Its name.
    pub name: String,
    /// Whether it holds.
    pub holds: bool,
    /// Its margin (positive when it holds).
    pub margin: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The tune file.
    pub tune: String,
    /// The scenario tuned.
    pub scenario: String,
    /// The optimiser's seed.
    pub seed: u64,
    /// The budget of evaluations.
    pub budget: usize,
    /// Evaluations made.
    pub evaluations: usize,
    /// Whether any candidate met every constraint.
    pub feasible_found: bool,
    /// Feasible candidates.
    pub feasible: usize,
    /// The first feasible candidate's index in the evaluations table (from 0, as `best`).
    pub first_feasible: Option<usize>,
    /// The objective's weights.
    pub objective_weights: BTreeMap<String, f64>,
    /// The best candidate's index in the evaluations table, if any was evaluated.
    pub best: Option<usize>,
    /// Its values, by key.
    pub values: BTreeMap<String, f64>,
    /// Its objective.
    pub objective: Option<f64>,
    /// Its total violation (0 when feasible).
    pub violation: Option<f64>,
    /// Its metrics (of its worst sample, over a study's samples): the IAE and the peak $|u|$
    /// are reported beside each other wherever a design is.
    pub metrics: Option<ppctl_sim::metrics::Metrics>,
    /// Its constraints.
    pub constraints: Vec<ConstraintSummary>,
    /// Its outcome.
    pub outcome: &'static str,
    /// Its outcome with when it left its funnel or stopped (of its worst sample, over a
    /// study's samples).
    pub verdict: Option<ppctl_sim::closed_loop::Verdict>,
    /// Over a study's samples: the study, how the objective was aggregated, and the best
    /// candidate's sample counts.
    pub study: Option<StudySummary>,
}

/// A tuning over a study's samples.
#[derive(Debug, Clone, Serialize)]
pub struct StudySummary {
    /// The study file.
    pub study: String,
    /// The seed the samples were drawn from (the study's `[study] seed`): `ppctl certify`
    /// refuses to certify with it, since these samples chose the gains.
    pub samples_seed: u64,
    /// How many of the study's samples each candidate ran.
    pub sample_count: usize,
    /// How the objective over the samples became one number.
    pub aggregate: super::Aggregate,
    /// The best candidate's samples, kept count and worst run.
    pub samples: Option<super::evaluate::SampleRuns>,
}

/// The summary of `evaluations`.
pub fn summary(tune: &Tune, evaluations: &Evaluations) -> Summary {
    let b = best(evaluations);
    let index = b.and_then(|b| evaluations.iter().position(|e| std::ptr::eq(e, b)));
    Summary {
        tune: tune.origin.clone(),
        scenario: tune.scenario_origin.clone(),
        seed: tune.seed,
        budget: tune.budget,
        evaluations: evaluations.len(),
        feasible_found: evaluations.iter().any(|e| e.value.feasible),
        feasible: evaluations.iter().filter(|e| e.value.feasible).count(),
        first_feasible: evaluations.iter().position(|e| e.value.feasible),
        objective_weights: tune.objective.clone(),
        best: index,
        values: b.map_or_else(BTreeMap::new, |b| {
            tune.dimensions
                .iter()
                .zip(&b.value.values)
                .map(|(d, v)| (d.key.clone(), *v))
                .collect()
        }),
        objective: b.and_then(|b| b.value.objective),
        violation: b.map(|b| b.value.violation),
        metrics: b.and_then(|b| b.value.metrics),
        constraints: b.map_or_else(Vec::new, |b| {
            b.value
                .constraints
                .iter()
                .map(|c| ConstraintSummary {
                    name: c.name.clone(),
                    holds: c.holds,
                    margin: c.margin,
                })
                .collect()
        }),
        outcome: crate::study::outcome_name(b.and_then(|b| b.value.outcome())),
        verdict: b.and_then(|b| b.value.verdict),
        study: tune.samples.as_ref().map(|s| StudySummary {
            study: s.origin.clone(),
            samples_seed: s.study.design.seed,
            sample_count: s.points.len(),
            aggregate: s.aggregate,
            samples: b.and_then(|b| b.value.samples),
        }),
    }
}

/// The best objective and the smallest violation among the first $k$ evaluations, for
/// $k = 1 \dots n$: the convergence figure's lines (`None` until a feasible one is found).
pub fn convergence(evaluations: &Evaluations) -> (Vec<Option<f64>>, Vec<f64>) {
    let mut best = None::<f64>;
    let mut least = f64::INFINITY;
    let mut objective = Vec::with_capacity(evaluations.len());
    let mut violation = Vec::with_capacity(evaluations.len());
    for e in evaluations {
        if e.value.feasible {
            if let Some(j) = e.value.objective {
                best = Some(best.map_or(j, |b| b.min(j)));
            }
        }
        least = least.min(e.value.violation);
        objective.push(best);
        violation.push(least);
    }
    (objective, violation)
}
