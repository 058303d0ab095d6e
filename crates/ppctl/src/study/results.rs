//! What a finished study writes: the runs table, the summary, the worst runs' trajectories.

use super::*;
use ppctl_lab::study::results::{runs_table, summary, worst_first, GroupSummary, Summary};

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
    let summary = summary(study, records, wall_seconds);
    let json = serde_json::to_string_pretty(&summary)?;
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    write_atomic(&out.join("summary.md"), summary_md(&summary).as_bytes())?;

    if plots {
        write_figures(study, records, envelope, out)?;
    }
    Ok(())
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
    if let Some(p) = &s.provenance {
        md += &format!("Produced with: {}.\n\n", p.line());
    }
    let outcomes = |g: &GroupSummary| -> String {
        g.outcomes
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let median = |g: &GroupSummary, m: &str| g.metrics.get(m).map_or("—".into(), |q| num(q.p50));
    let p95 = |g: &GroupSummary, m: &str| g.metrics.get(m).map_or("—".into(), |q| num(q.p95));
    if !s.controllers.is_empty() {
        md += "## By controller\n\nThe funnel's margin over every run that started (≤ 0 for a run \
               that did not keep the funnel); max |e| after t_s and IAE over the runs that reached \
               the end.\n\n\
               | controller | funnel kept | outcomes | min funnel margin, median | 5% | max \\|e\\| after t_s, median | 95% | IAE, median | worst run |\n\
               |---|---|---|---|---|---|---|---|---|\n";
        for c in &s.controllers {
            let g = &c.summary;
            let worst = c.worst.as_ref().map_or("—".into(), |w| {
                format!(
                    "{} ({}, margin {})",
                    w.run,
                    w.outcome,
                    w.min_funnel_margin.map_or("—".into(), num)
                )
            });
            md += &format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                c.controller,
                rate(&g.funnel_kept),
                outcomes(g),
                median(g, "min_funnel_margin"),
                g.metrics
                    .get("min_funnel_margin")
                    .map_or("—".into(), |q| num(q.p05)),
                median(g, "max_abs_error_after_ts"),
                p95(g, "max_abs_error_after_ts"),
                median(g, "iae"),
                worst
            );
        }
        md += "\nEach controller's worst run, to replay:\n\n";
        for c in &s.controllers {
            if let Some(w) = &c.worst {
                md += &format!("- {}: `{}`\n", c.controller, w.replay);
            }
        }
        md += "\n## Total, every controller pooled\n\n";
    }
    md += &format!(
        "Runs by outcome: {}. Funnel kept: {}.\n\n",
        outcomes(&s.all),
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
    // Cells that differ only by the controller repeat "By controller".
    let only_controllers = s.cells.iter().all(|c| {
        c.values
            .keys()
            .all(|k| k == ppctl_lab::study::spec::CONTROLLER_AXIS)
    });
    if !s.cells.is_empty() && !only_controllers {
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
            w.outcome,
            w.reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default(),
            w.min_funnel_margin.map_or("—".into(), |m| format!("{m:.5}")),
            w.replay
        );
    }
    md
}

/// `--keep-trajectories K`: the K worst runs run again (each is deterministic) and their
/// `trajectory.csv` written to `worst/run-<i>/`, so no trajectory is held during the study.
pub(super) fn keep_worst(study: &Study, records: &[RunRecord], k: usize, out: &Path) -> Result<()> {
    let all: Vec<&RunRecord> = records.iter().collect();
    for r in worst_first(&all).into_iter().take(k) {
        let point = study.design.point(r.run);
        let Ok((_, mut built)) = study.scenario(&point) else {
            continue; // an error row has no trajectory
        };
        let run = built
            .run()
            .with_context(|| format!("run {} could not start again", r.run))?;
        let dir = out.join("worst").join(format!("run-{}", r.run));
        create_dir(&dir)?;
        crate::output::write_trajectory_csv(&dir.join("trajectory.csv"), &run.trajectory)?;
    }
    Ok(())
}
