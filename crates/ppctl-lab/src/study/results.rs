//! A finished study reduced: the runs table and the summary (every run, each grid cell, the
//! worst run and how to replay it). `ppctl study` writes them as `runs.csv`, `runs.parquet`,
//! `summary.json` and `summary.md`; the Python package returns them.

use super::summary::{quantiles, wilson, Quantiles, Rate};
use super::{RunRecord, Status, Study};
use crate::table::{Column, Table, TableError};
use ppctl_sim::metrics::Metrics;
use serde::Serialize;
use std::collections::BTreeMap;

/// The metrics of every run, in `runs.csv`'s order.
const METRICS: [&str; 11] = Metrics::NAMES;

/// The summary of a group of runs (the whole study, or one grid cell).
#[derive(Debug, Clone, Serialize)]
pub struct GroupSummary {
    /// Runs by status.
    pub status: BTreeMap<&'static str, u64>,
    /// Runs that kept the funnel to the end.
    pub funnel_kept: Rate,
    /// Quantiles of every metric.
    pub metrics: BTreeMap<&'static str, Quantiles>,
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
    /// Every run.
    pub all: GroupSummary,
    /// One per grid cell, when the study has grid axes.
    pub cells: Vec<CellSummary>,
    /// The worst run, if any ran.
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

/// The run with the smallest funnel margin (or the first to leave the funnel), and how to
/// replay it.
#[derive(Debug, Clone, Serialize)]
pub struct Worst {
    /// Its index.
    pub run: u64,
    /// `complete`, `incomplete` or `error`.
    pub status: &'static str,
    /// Why it stopped, if it did.
    pub reason: Option<String>,
    /// Its values of the axes, by key.
    pub values: BTreeMap<String, toml::Value>,
    /// Its smallest funnel margin.
    pub min_funnel_margin: Option<f64>,
    /// The command line that runs it again.
    pub replay: String,
}

/// Run `r`'s metric `name`, if it has one.
pub fn metric(r: &RunRecord, name: &str) -> Option<f64> {
    r.metrics.as_ref()?.get(name)
}

/// The summary of `records`.
pub fn group(records: &[&RunRecord]) -> GroupSummary {
    let mut status = BTreeMap::new();
    for r in records {
        *status.entry(r.status.as_str()).or_insert(0) += 1;
    }
    let kept = records.iter().filter(|r| r.funnel_kept()).count() as u64;
    GroupSummary {
        status,
        funnel_kept: wilson(kept, records.len() as u64),
        metrics: METRICS
            .iter()
            .map(|&m| (m, quantiles(records.iter().map(|r| metric(r, m)))))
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
    let worst = worst_first(records).into_iter().next().map(|r| {
        let point = study.design.point(r.run);
        let sets: Vec<String> = study
            .replay_sets(&point)
            .iter()
            .map(|s| format!("--set '{s}'"))
            .collect();
        Worst {
            run: r.run,
            status: r.status.as_str(),
            reason: r.reason.clone(),
            values: values_of(r),
            min_funnel_margin: metric(r, "min_funnel_margin"),
            replay: format!("ppctl run {} {}", study.scenario_origin, sets.join(" ")),
        }
    });
    Summary {
        study: study.origin.clone(),
        scenario: study.scenario_origin.clone(),
        runs: records.len() as u64,
        axes: keys.clone(),
        all: group(&all),
        cells,
        worst,
        wall_seconds,
    }
}

/// Whether `key` is a grid axis of `study`.
pub fn is_grid(study: &Study, key: &str) -> bool {
    study
        .design
        .axes
        .iter()
        .any(|(k, a)| k == key && matches!(a, super::axis::Axis::Grid(_)))
}

/// The runs table: `run`, `seed`, one column per axis, `status`, `reason`, `funnel_left_at`,
/// the metrics, `steps`.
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
        "status",
        Column::Str(records.iter().map(|r| r.status.as_str().into()).collect()),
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

/// The runs from worst to best: an error first, then the earliest to leave the funnel, then
/// the smallest funnel margin; ties by run index.
pub fn worst_first(records: &[RunRecord]) -> Vec<&RunRecord> {
    let key = |r: &RunRecord| {
        (
            r.status != Status::Error,
            r.funnel_left_at.unwrap_or(f64::INFINITY),
            metric(r, "min_funnel_margin").unwrap_or(f64::NEG_INFINITY),
        )
    };
    let mut order: Vec<&RunRecord> = records.iter().collect();
    order.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(a.run.cmp(&b.run))
    });
    order
}
