//! The comparison's figures: $e(t)$ of every controller in one panel with the funnel,
//! $u_\mu(t)$ in small multiples, and the metrics side by side, a bar a controller.
//!
//! A controller keeps its colour (its place in the list) in all three.

use super::{Row, COLUMNS};
use crate::plot::{self, palette, Band, Corner, Figure, Panel, Series, Style};
use crate::report::Measured;
use anyhow::Context;
use ppctl_sim::closed_loop::Outcome;
use std::path::Path;

fn colour(i: usize) -> usize {
    palette::DISTINCT[i % palette::DISTINCT.len()]
}

fn save(dir: &Path, stem: &str, fig: &Figure) -> anyhow::Result<()> {
    plot::save(fig, &dir.join(stem)).with_context(|| format!("figure {stem}"))
}

/// Where run `o` left or stopped, and the words for it: `proposed stopped 5.04 s`.
fn end_mark(name: &str, o: &Measured) -> Option<(f64, String)> {
    let v = &o.report.verdict;
    let at = v.end_mark()?;
    Some((at, format!("{name} {} {at:.2} s", v.outcome)))
}

/// `comparison-error.svg/png`: every $e(t)$ with the funnel, a dotted line in the law's colour
/// where it left or stopped; below, the same on $[t_s, t_{end}]$ at three times the final band.
/// The axis is the funnel's, with some room ([`Panel::within_funnel`]): a law that diverges is
/// clipped, with a triangle where it leaves, and does not flatten the others.
pub fn error(dir: &Path, runs: &[(&str, &Measured)], subtitle: &str) -> anyhow::Result<()> {
    let mut whole = Panel {
        headroom: 0.7,
        ..Panel::new(
            "e(t) and the funnel (dotted: where a law left or stopped; triangles: where it leaves the axes)",
            "t (s)",
            "e = x₁ − y_d",
        )
    };
    // The funnel of the longest run (all are judged by the same one).
    let longest = runs.iter().max_by(|a, b| {
        let end = |o: &Measured| o.run.trajectory.t().last().copied().unwrap_or(0.0);
        end(a.1).total_cmp(&end(b.1))
    });
    let mut zoom = None;
    if let Some((_, o)) = longest {
        let tr = &o.run.trajectory;
        let funnel = tr.column("lower").zip(tr.column("upper"));
        if let Some((lo, up)) = funnel {
            whole = whole
                .within_funnel(lo, up)
                .with(Series::new(
                    "funnel bounds",
                    tr.t(),
                    lo,
                    Style::dashed(palette::GREY),
                ))
                .with(Series::new("", tr.t(), up, Style::dashed(palette::GREY)));
        }
        let report = &o.report;
        let t_end = report.parameters.simulation.duration;
        if let Some(ts) = report.ts.filter(|&ts| ts < t_end) {
            let mut p = Panel::final_band_zoom(ts, t_end, Some(report.final_band), "e");
            if let Some((lo, up)) = funnel {
                p = p
                    .with(Series::new("", tr.t(), lo, Style::dashed(palette::GREY)))
                    .with(Series::new("", tr.t(), up, Style::dashed(palette::GREY)));
            }
            zoom = Some(p);
        }
    }
    for (i, (name, o)) in runs.iter().enumerate() {
        let tr = &o.run.trajectory;
        if let Some(e) = tr.column("e") {
            whole = whole.with(Series::new(*name, tr.t(), e, Style::solid(colour(i))));
            zoom = zoom.map(|z| z.with(Series::new("", tr.t(), e, Style::solid(colour(i)))));
        }
        if let Some((at, _)) = end_mark(name, o) {
            whole = whole.with_vline(at, "", Style::dotted(colour(i)));
            zoom = zoom.map(|z| z.with_vline(at, "", Style::dotted(colour(i))));
        }
    }
    let panels: Vec<Panel> = std::iter::once(whole).chain(zoom).collect();
    let fig = Figure {
        title: Some(format!("Tracking error of each controller\n{subtitle}")),
        layout: (panels.len(), 1),
        panels,
    };
    save(dir, "comparison-error", &fig)
}

/// `comparison-control.svg/png`: $u_\mu(t)$ of each controller in its own panel, two a row,
/// titled with the controller and its outcome, with a dotted line where it left or stopped.
pub fn control(dir: &Path, runs: &[(&str, &Measured)], subtitle: &str) -> anyhow::Result<()> {
    let panels: Vec<Panel> = runs
        .iter()
        .enumerate()
        .filter_map(|(i, (name, o))| {
            let tr = &o.run.trajectory;
            let u = tr.column("u")?;
            let mut p = Panel {
                legend: None,
                ..Panel::new(
                    format!("{name}: {}", o.report.verdict.outcome),
                    "t (s)",
                    "u_μ",
                )
                .with(Series::new("", tr.t(), u, Style::solid(colour(i))))
            };
            if let Some((at, label)) = end_mark(name, o) {
                p = p.with_vline(at, label, Style::dotted(palette::BLACK));
                p.legend = Some(Corner::UpperRight);
            }
            Some(p)
        })
        .collect();
    anyhow::ensure!(
        !panels.is_empty(),
        "comparison-control: no run recorded `u`"
    );
    let cols = panels.len().min(2);
    let fig = Figure {
        title: Some(format!(
            "Actuator output u_μ(t) of each controller\n{subtitle}"
        )),
        layout: (panels.len().div_ceil(cols), cols),
        panels,
    };
    save(dir, "comparison-control", &fig)
}

/// Values spanning more than this ratio get a logarithmic axis.
const LOG_SPAN: f64 = 30.0;

/// `comparison-metrics.svg/png`: a panel a metric, a horizontal bar a controller (coloured
/// by its place in `listed`, the comparison's order), named on the axis in rank order. A name says `[left]`, `[stopped]` or `[failed]` for a law that did
/// not keep the funnel, and `n/a` where the metric is undefined (never settled, no estimate of
/// $\bar f$, or no $\bar f$ to compare with, as for an FMU plant), which draws no bar; a partial run's bar (it ended early) is pale. The axis is
/// logarithmic where the values span more than 30×. The funnel margin is left to the table:
/// negative for the runs that left the funnel, it has no common scale.
pub fn metrics(dir: &Path, rows: &[Row], listed: &[&str], subtitle: &str) -> anyhow::Result<()> {
    let n = rows.len();
    // A controller's colour is its place in the list, as in the other two figures.
    let colour_of = |row: &Row| {
        colour(
            listed
                .iter()
                .position(|&l| l == row.controller)
                .unwrap_or(0),
        )
    };
    let mut panels = Vec::new();
    for &name in COLUMNS.iter().filter(|&&c| c != "min_funnel_margin") {
        let values: Vec<Option<f64>> = rows
            .iter()
            .map(|r| r.metric(name).filter(|v| v.is_finite() && *v >= 0.0))
            .collect();
        let positive: Vec<f64> = values
            .iter()
            .flatten()
            .copied()
            .filter(|&v| v > 0.0)
            .collect();
        let largest = positive.iter().fold(0.0f64, |m, &v| m.max(v));
        let smallest = positive.iter().fold(f64::INFINITY, |m, &v| m.min(v));
        let log = largest / smallest > LOG_SPAN;
        let base = if log { smallest / 2.0 } else { 0.0 };
        let mut panel = Panel {
            y_range: Some((0.4, n as f64 + 0.6)),
            x_range: Some(if log {
                (base, largest * 1.5)
            } else {
                (0.0, (largest * 1.1).max(f64::MIN_POSITIVE))
            }),
            x_log: log,
            legend: None,
            ..Panel::new(
                format!("{name}{}", if log { " (log axis)" } else { "" }),
                "",
                "",
            )
        };
        // The best-ranked controller on top.
        let y = |i: usize| (n - i) as f64;
        let mut names = vec![String::new(); n];
        for (i, (row, v)) in rows.iter().zip(&values).enumerate() {
            let mut label = row.controller.clone();
            if row.verdict.outcome != Outcome::Kept {
                label.push_str(&format!(" [{}]", row.verdict.outcome));
            }
            match v {
                Some(v) => {
                    let partial = row.metrics.as_ref().is_some_and(|m| m.partial);
                    let opacity = if partial { 0.3 } else { 0.85 };
                    panel = panel.with_band(bar(y(i), base, v.max(base), colour_of(row), opacity));
                }
                None => label.push_str(" n/a"),
            }
            names[n - 1 - i] = label;
        }
        panel.y_names = names;
        panels.push(panel);
    }
    let cols = 2;
    let fig = Figure {
        title: Some(format!(
            "Metrics of each controller, best-ranked on top (pale: partial, the run ended early)\n{subtitle}"
        )),
        layout: (panels.len().div_ceil(cols), cols),
        panels,
    };
    save(dir, "comparison-metrics", &fig)
}

/// A horizontal bar at ordinate `y` from `from` to `to`.
fn bar(y: f64, from: f64, to: f64, color: usize, opacity: f64) -> Band<'static> {
    Band::new(
        "",
        vec![from, to],
        vec![y - 0.35, y - 0.35],
        vec![y + 0.35, y + 0.35],
        color,
        opacity,
    )
}
