//! What a finished study writes: the runs table, the summary, the worst runs' trajectories.

use super::*;

/// The summary of a group of runs (the whole study, or one grid cell).
#[derive(Debug, Serialize)]
struct GroupSummary {
    /// Runs by status.
    status: BTreeMap<&'static str, u64>,
    /// Runs that kept the funnel to the end.
    funnel_kept: Rate,
    /// Quantiles of every metric.
    metrics: BTreeMap<&'static str, Quantiles>,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
struct Summary {
    study: String,
    scenario: String,
    runs: u64,
    axes: Vec<String>,
    all: GroupSummary,
    /// One per grid cell, when the study has grid axes.
    cells: Vec<CellSummary>,
    worst: Option<Worst>,
    /// Seconds this invocation took (none for a merge); kept out of the runs files so that
    /// they compare byte for byte.
    wall_seconds: Option<f64>,
}

#[derive(Debug, Serialize)]
struct CellSummary {
    values: BTreeMap<String, toml::Value>,
    summary: GroupSummary,
}

/// The run with the smallest funnel margin (or the first to leave the funnel), and how to
/// replay it.
#[derive(Debug, Serialize)]
struct Worst {
    run: u64,
    status: &'static str,
    reason: Option<String>,
    values: BTreeMap<String, toml::Value>,
    min_funnel_margin: Option<f64>,
    replay: String,
}

pub(super) fn metric(r: &RunRecord, name: &str) -> Option<f64> {
    r.metrics.as_ref()?.get(name)
}

fn group(records: &[&RunRecord]) -> GroupSummary {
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

pub(super) fn write_results(
    study: &Study,
    records: &[RunRecord],
    envelope: &Envelopes,
    out: &Path,
    plots: bool,
    wall_seconds: Option<f64>,
) -> Result<()> {
    let keys: Vec<String> = study.design.axes.iter().map(|(k, _)| k.clone()).collect();
    let table = runs_table(&keys, records)?;
    crate::table::write_csv(&out.join("runs.csv"), &table)?;
    crate::table::write_parquet(&out.join("runs.parquet"), &table)?;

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
    let summary = Summary {
        study: study.origin.clone(),
        scenario: study.scenario_origin.clone(),
        runs: records.len() as u64,
        axes: keys.clone(),
        all: group(&all),
        cells,
        worst,
        wall_seconds,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    write_atomic(&out.join("summary.md"), summary_md(&summary).as_bytes())?;

    if plots {
        write_figures(study, records, envelope, out)?;
    }
    Ok(())
}

pub(super) fn is_grid(study: &Study, key: &str) -> bool {
    study
        .design
        .axes
        .iter()
        .any(|(k, a)| k == key && matches!(a, ppctl_lab::study::axis::Axis::Grid(_)))
}

/// The runs table: `run`, `seed`, one column per axis, `status`, `reason`, `funnel_left_at`,
/// the metrics, `steps`.
fn runs_table(keys: &[String], records: &[RunRecord]) -> Result<Table> {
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

/// A number for the summary's tables: five significant figures, `—` for none.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    let digits = if v == 0.0 {
        0
    } else {
        (4 - v.abs().log10().floor() as i32).clamp(0, 10)
    };
    format!("{v:.*}", digits as usize)
}

fn summary_md(s: &Summary) -> String {
    let mut md = format!(
        "# Study {}\n\nScenario `{}`, {} runs; axes: {}.\n\n",
        s.study,
        s.scenario,
        s.runs,
        if s.axes.is_empty() {
            "none".to_string()
        } else {
            s.axes
                .iter()
                .map(|a| format!("`{a}`"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    let rate = |r: &Rate| {
        format!(
            "{} of {} ({:.1}%, 95% Wilson interval {:.1}–{:.1}%)",
            r.count,
            r.of,
            100.0 * r.rate,
            100.0 * r.low,
            100.0 * r.high
        )
    };
    let status: Vec<String> = s
        .all
        .status
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    md += &format!(
        "Runs by status: {}. Funnel kept: {}.\n\n",
        status.join(", "),
        rate(&s.all.funnel_kept)
    );
    md += "| metric | n | min | 5% | median | 95% | max |\n|---|---|---|---|---|---|---|\n";
    for (name, q) in &s.all.metrics {
        md += &format!(
            "| {name} | {} | {} | {} | {} | {} | {} |\n",
            q.n,
            num(q.min),
            num(q.p05),
            num(q.p50),
            num(q.p95),
            num(q.max)
        );
    }
    if !s.cells.is_empty() {
        md += "\n## By grid cell\n\n| cell | funnel kept | min funnel margin, median | max |e| after t_s, median |\n|---|---|---|---|\n";
        for c in &s.cells {
            let cell: Vec<String> = c.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            md += &format!(
                "| {} | {} | {} | {} |\n",
                cell.join(", "),
                rate(&c.summary.funnel_kept),
                num(c.summary.metrics["min_funnel_margin"].p50),
                num(c.summary.metrics["max_abs_error_after_ts"].p50)
            );
        }
    }
    if let Some(w) = &s.worst {
        md +=
            &format!(
            "\n## Worst run\n\nRun {} ({}{}), min funnel margin {}. Replay:\n\n```sh\n{}\n```\n",
            w.run,
            w.status,
            w.reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default(),
            w.min_funnel_margin.map_or("—".into(), |m| format!("{m:.5}")),
            w.replay
        );
    }
    md
}

/// The runs from worst to best: an error first, then the earliest to leave the funnel, then
/// the smallest funnel margin; ties by run index.
pub(super) fn worst_first(records: &[RunRecord]) -> Vec<&RunRecord> {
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

/// `--keep-trajectories K`: the K worst runs run again (each is deterministic) and their
/// `trajectory.csv` written to `worst/run-<i>/`, so no trajectory is held during the study.
pub(super) fn keep_worst(study: &Study, records: &[RunRecord], k: usize, out: &Path) -> Result<()> {
    for r in worst_first(records).into_iter().take(k) {
        let point = study.design.point(r.run);
        let Ok((_, mut built)) = study.scenario(&point) else {
            continue; // an error row has no trajectory
        };
        let run = built
            .run()
            .with_context(|| format!("run {} could not start again", r.run))?;
        let dir = out.join("worst").join(format!("run-{}", r.run));
        create_dir(&dir)?;
        write_atomic(
            &dir.join("trajectory.csv"),
            crate::output::trajectory_csv(&run.trajectory).as_bytes(),
        )?;
    }
    Ok(())
}
