//! A finished study reduced: the runs table and the summary (every run, each grid cell, the
//! worst run and how to replay it). `ppctl study` writes them as `runs.csv`, `runs.parquet`,
//! `summary.json` and `summary.md`; the Python package returns them.

use super::spec::CONTROLLER_AXIS;
use super::summary::{quantiles, wilson, Quantiles, Rate};
use super::{RunRecord, Study};
use crate::table::{Column, Table, TableError};
use ppctl_sim::closed_loop::Outcome;
use ppctl_sim::metrics::Metrics;
use serde::Serialize;
use std::collections::BTreeMap;

/// The metrics of every run, in `runs.csv`'s order.
const METRICS: [&str; 11] = Metrics::NAMES;

/// The summary of a group of runs (one controller's, one grid cell's, or the total).
#[derive(Debug, Clone, Serialize)]
pub struct GroupSummary {
    /// Runs by outcome: `kept`, `left`, `stopped`, `failed`, `error` (could not start).
    pub outcomes: BTreeMap<&'static str, u64>,
    /// Runs that kept the funnel to the end, with the 95% Wilson interval.
    pub funnel_kept: Rate,
    /// Quantiles of every metric: the funnel's margin and distance over every run that
    /// started (a run that did not keep the funnel counts with its value, at most 0); the other
    /// metrics over the runs that reached the end (a partial run's integrals would flatter it).
    pub metrics: BTreeMap<&'static str, Quantiles>,
}

/// One controller's runs, when the study varies `controller`.
#[derive(Debug, Clone, Serialize)]
pub struct ControllerSummary {
    /// The `[controllers.NAME]` table's name.
    pub controller: String,
    /// Its runs.
    pub summary: GroupSummary,
    /// Its worst run.
    pub worst: Option<Worst>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The study file.
    pub study: String,
    /// The scenario file it starts from.
    pub scenario: String,
    /// Runs summarised.
    pub runs: u64,
    /// The keys it varies.
    pub axes: Vec<String>,
    /// The nominal scenario's integrator, sampling and noise, and the study's `set` and
    /// command-line overrides (each run adds its axes' values).
    pub provenance: Option<crate::scenario::Provenance>,
    /// Every run.
    pub all: GroupSummary,
    /// One per controller, when the study varies `controller`: the figures to compare laws
    /// by (the total mixes them).
    pub controllers: Vec<ControllerSummary>,
    /// One per grid cell, when the study has grid axes.
    pub cells: Vec<CellSummary>,
    /// The worst run of all, if any ran.
    pub worst: Option<Worst>,
    /// Seconds this invocation took (none for a merge); kept out of the runs files so that
    /// they compare byte for byte.
    pub wall_seconds: Option<f64>,
}

/// One grid cell's runs.
#[derive(Debug, Clone, Serialize)]
pub struct CellSummary {
    /// The cell's grid values, by key.
    pub values: BTreeMap<String, toml::Value>,
    /// Its runs.
    pub summary: GroupSummary,
}

/// The worst run by [`worst_first`], and how to replay it.
#[derive(Debug, Clone, Serialize)]
pub struct Worst {
    /// Its index.
    pub run: u64,
    /// `kept`, `left`, `stopped`, `failed` or `error`.
    pub outcome: &'static str,
    /// Why it stopped, if it did.
    pub reason: Option<String>,
    /// Its values of the axes, by key.
    pub values: BTreeMap<String, toml::Value>,
    /// Its smallest funnel margin.
    pub min_funnel_margin: Option<f64>,
    /// Its largest $|e|$ after $t_s$, which breaks ties of the margin.
    pub max_abs_error_after_ts: Option<f64>,
    /// The command line that runs it again.
    pub replay: String,
}

/// Run `r`'s metric `name`, if it has one.
pub fn metric(r: &RunRecord, name: &str) -> Option<f64> {
    r.metrics.as_ref()?.get(name)
}

/// Run `r`'s metric `name` as the summaries and figures count it: the funnel's margin and
/// distance of every run that started (at most 0 for one that did not keep the funnel), any
/// other metric only of a run that reached its end (a partial run's integrals would flatter it).
pub fn summarised(r: &RunRecord, name: &str) -> Option<f64> {
    let complete = r.outcome.is_some_and(Outcome::is_complete);
    if complete || matches!(name, "min_funnel_margin" | "min_funnel_distance") {
        metric(r, name)
    } else {
        None
    }
}

/// The summary of `records`.
pub fn group(records: &[&RunRecord]) -> GroupSummary {
    let mut outcomes = BTreeMap::new();
    for r in records {
        *outcomes.entry(r.outcome_name()).or_insert(0) += 1;
    }
    let kept = records.iter().filter(|r| r.funnel_kept()).count() as u64;
    GroupSummary {
        outcomes,
        funnel_kept: wilson(kept, records.len() as u64),
        metrics: METRICS
            .iter()
            .map(|&m| (m, quantiles(records.iter().map(|r| summarised(r, m)))))
            .collect(),
    }
}

/// The summary of `records` (every run of `study`, by run index); `wall_seconds` is the time
/// the study took, if it was timed.
pub fn summary(study: &Study, records: &[RunRecord], wall_seconds: Option<f64>) -> Summary {
    let keys: Vec<String> = study.design.axes.iter().map(|(k, _)| k.clone()).collect();
    let all: Vec<&RunRecord> = records.iter().collect();
    let values_of = |r: &RunRecord| -> BTreeMap<String, toml::Value> {
        keys.iter().cloned().zip(r.values.iter().cloned()).collect()
    };
    let runs_per_cell = study.design.runs;
    let cells = if study.design.cells() > 1 {
        records
            .chunks(runs_per_cell as usize)
            .map(|chunk| {
                let group_records: Vec<&RunRecord> = chunk.iter().collect();
                let grid_only: BTreeMap<String, toml::Value> = values_of(&chunk[0])
                    .into_iter()
                    .filter(|(k, _)| is_grid(study, k))
                    .collect();
                CellSummary {
                    values: grid_only,
                    summary: group(&group_records),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let worst_of = |rs: &[&RunRecord]| {
        worst_first(rs).into_iter().next().map(|r| Worst {
            run: r.run,
            outcome: r.outcome_name(),
            reason: r.reason.clone(),
            values: values_of(r),
            min_funnel_margin: metric(r, "min_funnel_margin"),
            max_abs_error_after_ts: metric(r, "max_abs_error_after_ts"),
            replay: study.replay_command(&study.design.point(r.run)),
        })
    };
    let controllers = by_controller(&keys, records)
        .into_iter()
        .map(|(controller, rs)| ControllerSummary {
            controller,
            summary: group(&rs),
            worst: worst_of(&rs),
        })
        .collect();
    let worst = worst_of(&all);
    Summary {
        study: study.origin.clone(),
        scenario: study.scenario_origin.clone(),
        runs: records.len() as u64,
        axes: keys.clone(),
        provenance: study.provenance(),
        all: group(&all),
        controllers,
        cells,
        worst,
        wall_seconds,
    }
}

/// The runs of each controller, in the order of the `controller` axis's values; nothing if
/// the study does not vary `controller`.
pub fn by_controller<'a>(
    keys: &[String],
    records: &'a [RunRecord],
) -> Vec<(String, Vec<&'a RunRecord>)> {
    let Some(a) = keys.iter().position(|k| k == CONTROLLER_AXIS) else {
        return Vec::new();
    };
    let mut groups: Vec<(String, Vec<&RunRecord>)> = Vec::new();
    for r in records {
        let name = r.values[a]
            .as_str()
            .map_or_else(|| r.values[a].to_string(), str::to_string);
        match groups.iter_mut().find(|(n, _)| *n == name) {
            Some((_, rs)) => rs.push(r),
            None => groups.push((name, vec![r])),
        }
    }
    groups
}

/// Whether `key` is a grid axis of `study`.
pub fn is_grid(study: &Study, key: &str) -> bool {
    study
        .design
        .axes
        .iter()
        .any(|(k, a)| k == key && matches!(a, super::axis::Axis::Grid(_)))
}

/// The runs table: `run`, `seed`, one column per axis, `outcome`, `reason`, `funnel_left_at`,
/// `ended_at`, `stage`, `actuator_slope` and `controller_slope` (the plant's and the one the
/// controller assumed), `partial`, the metrics, `steps`.
pub fn runs_table(keys: &[String], records: &[RunRecord]) -> Result<Table, TableError> {
    let mut t = Table::new();
    t.push_column("run", Column::U64(records.iter().map(|r| r.run).collect()))?;
    t.push_column(
        "seed",
        Column::U64(records.iter().map(|r| r.seed).collect()),
    )?;
    for (a, key) in keys.iter().enumerate() {
        let values: Vec<&toml::Value> = records.iter().map(|r| &r.values[a]).collect();
        let column = if values
            .iter()
            .all(|v| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_)))
        {
            Column::F64(
                values
                    .iter()
                    .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                    .collect(),
            )
        } else {
            Column::Str(
                values
                    .iter()
                    .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
                    .collect(),
            )
        };
        t.push_column(key, column)?;
    }
    t.push_column(
        "outcome",
        Column::Str(records.iter().map(|r| r.outcome_name().into()).collect()),
    )?;
    t.push_column(
        "reason",
        Column::Str(
            records
                .iter()
                .map(|r| r.reason.clone().unwrap_or_default())
                .collect(),
        ),
    )?;
    t.push_column(
        "funnel_left_at",
        Column::F64(records.iter().map(|r| r.funnel_left_at).collect()),
    )?;
    t.push_column(
        "ended_at",
        Column::F64(records.iter().map(|r| r.ended_at).collect()),
    )?;
    t.push_column(
        "stage",
        Column::F64(records.iter().map(|r| r.stage.map(|s| s as f64)).collect()),
    )?;
    t.push_column(
        "actuator_slope",
        Column::F64(records.iter().map(|r| r.plant_slope).collect()),
    )?;
    t.push_column(
        "controller_slope",
        Column::F64(records.iter().map(|r| r.controller_slope).collect()),
    )?;
    t.push_column(
        "partial",
        Column::Str(
            records
                .iter()
                .map(|r| {
                    r.metrics
                        .as_ref()
                        .map_or("", |m| if m.partial { "true" } else { "false" })
                        .into()
                })
                .collect(),
        ),
    )?;
    for m in METRICS {
        t.push_column(
            m,
            Column::F64(records.iter().map(|r| metric(r, m)).collect()),
        )?;
    }
    t.push_column(
        "steps",
        Column::U64(records.iter().map(|r| r.steps).collect()),
    )?;
    Ok(t)
}

/// The runs from worst to best: an error (could not start) first; then the runs that did not
/// keep the funnel, the earliest to leave it (or to end) first; then the smallest funnel
/// margin; a tie of the margin (it is often fixed by $e(0)$) is broken by the largest
/// $|e|$ after $t_s$, then by run index.
pub fn worst_first<'a>(records: &[&'a RunRecord]) -> Vec<&'a RunRecord> {
    let key = |r: &RunRecord| {
        let kept = r.funnel_kept();
        (
            r.outcome.is_some(),
            kept,
            if kept {
                f64::INFINITY
            } else {
                r.funnel_left_at.or(r.ended_at).unwrap_or(f64::INFINITY)
            },
            metric(r, "min_funnel_margin").unwrap_or(f64::NEG_INFINITY),
            -metric(r, "max_abs_error_after_ts").unwrap_or(f64::INFINITY),
        )
    };
    let mut order: Vec<&RunRecord> = records.to_vec();
    order.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(ka.3.total_cmp(&kb.3))
            .then(ka.4.total_cmp(&kb.4))
            .then(a.run.cmp(&b.run))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of `outcome` with margin `margin` and max |e| after t_s `late`.
    fn record(run: u64, outcome: Option<Outcome>, margin: f64, late: f64) -> RunRecord {
        RunRecord {
            run,
            seed: 0,
            values: vec![toml::Value::from(if run % 2 == 0 { "a" } else { "b" })],
            outcome,
            reason: None,
            funnel_left_at: (outcome == Some(Outcome::Left)).then_some(3.0),
            ended_at: (outcome == Some(Outcome::Stopped)).then_some(4.0),
            stage: None,
            plant_slope: None,
            controller_slope: None,
            metrics: outcome.map(|o| Metrics {
                max_abs_error_after_ts: Some(late),
                settling_time: None,
                min_funnel_margin: margin,
                min_funnel_distance: margin,
                iae: 1.0,
                ise: 1.0,
                itae: 1.0,
                control_total_variation: 1.0,
                control_energy: 1.0,
                peak_abs_u: 1.0,
                disturbance_rms_error: None,
                partial: !o.is_complete(),
            }),
            steps: 1,
            e_on_grid: Vec::new(),
        }
    }

    #[test]
    fn the_worst_run_is_found_by_outcome_then_margin_then_late_error() {
        let records = [
            record(0, Some(Outcome::Kept), 0.2, 0.01),
            // The same margin (fixed by e(0)), a larger error after t_s: worse.
            record(1, Some(Outcome::Kept), 0.2, 0.04),
            record(2, Some(Outcome::Kept), 0.3, 0.09),
            record(3, Some(Outcome::Stopped), -0.01, 0.0),
            record(4, Some(Outcome::Left), -0.02, 0.0),
            record(5, None, 0.0, 0.0),
        ];
        let all: Vec<&RunRecord> = records.iter().collect();
        let order: Vec<u64> = worst_first(&all).iter().map(|r| r.run).collect();
        assert_eq!(order, [5, 4, 3, 1, 0, 2]);
    }

    #[test]
    fn summaries_count_partial_metrics_only_for_the_funnel() {
        let records = [
            record(0, Some(Outcome::Kept), 0.2, 0.01),
            record(1, Some(Outcome::Stopped), -0.01, 0.0),
        ];
        let g = group(&records.iter().collect::<Vec<_>>());
        assert_eq!(g.funnel_kept.count, 1);
        assert_eq!(g.outcomes.get("stopped"), Some(&1));
        assert_eq!(g.metrics["min_funnel_margin"].n, 2);
        assert_eq!((g.metrics["iae"].n, g.metrics["iae"].missing), (1, 1));
        // By the controller axis, in the order first seen.
        let groups = by_controller(&["controller".to_string()], &records);
        let names: Vec<&str> = groups.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert!(by_controller(&["plant.mass".to_string()], &records).is_empty());
    }
}
