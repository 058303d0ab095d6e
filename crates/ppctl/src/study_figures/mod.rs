//! Figures of a study (issue 17): the envelope of $e(t)$ over the runs, histograms of the
//! metrics, a metric against one grid axis, and a heatmap over two.
//!
//! Each function takes plain data (reduced by the study as its runs finish), writes
//! `stem.svg` and `stem.png` into a [`Folder`] through [`plot::save`] (so each file is written
//! atomically), its title followed by the folder's subtitle (what produced the runs), and
//! refuses inconsistent input with an error naming the argument.
//!
//! | function | shows |
//! |---|---|
//! | [`envelope`] | $e(t)$: min–max and 5–95 % bands, the median, the nominal funnel dashed |
//! | [`histograms`] | one histogram a metric, bins by Freedman–Diaconis (5 to 50) |
//! | [`metric_vs_axis`] | median and 5–95 % band of a metric against one axis, a line a controller |
//! | [`heatmap`] | a metric over two axes, colour-mapped, marked cells crossed out |
//!
//! Axes whose values are positive and span more than two decades are drawn logarithmic, and
//! so is a heatmap's colour scale.

use ppctl_lab::study::EnvelopeQuantiles;
use std::path::Path;

use anyhow::{bail, ensure, Context};

use crate::figures::last_finite;
use crate::plot::{self, palette, Band, Figure, Heatmap, Panel, Series, Style};

/// Where a study's figures go, and the subtitle every one of them carries.
#[derive(Debug, Clone, Copy)]
pub struct Folder<'a> {
    /// The folder.
    pub dir: &'a Path,
    /// The second line of every title: the integrator, sampling, noise and overrides; empty
    /// for none.
    pub subtitle: &'a str,
}

impl Folder<'_> {
    /// `title`, with the subtitle as its second line.
    fn title(&self, title: String) -> String {
        if self.subtitle.is_empty() {
            title
        } else {
            format!("{title}\n{}", self.subtitle)
        }
    }
}

/// Quantiles of $e(t)$ over the runs on a common time grid: each vector holds one value per
/// entry of `t`, NaN where no run reached that time (drawn as a gap).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Envelope {
    /// Min, 5%, median, 95% and max of the error at each time of the grid.
    pub e: EnvelopeQuantiles,
    /// Lower funnel bound of the nominal scenario, if it has one.
    pub lower: Option<Vec<f64>>,
    /// Upper funnel bound of the nominal scenario.
    pub upper: Option<Vec<f64>>,
    /// The funnel's preset time, if it has one: a second panel zooms on $[t_s, t_{end}]$.
    pub t_s: Option<f64>,
    /// Number of runs reduced.
    pub runs: usize,
    /// Whose runs, for the title (`""` for all the study's).
    pub of: String,
}

/// Writes `stem.svg` and `stem.png` into `dir`: the envelope of $e(t)$ over the runs, on the
/// axis of the funnel with some room ([`Panel::within_funnel`]: runs that diverge are
/// clipped), and with a preset time a second panel on $[t_s, t_{end}]$ at three times the
/// final band.
pub fn envelope<'a>(dir: &Folder, stem: &str, env: &'a Envelope) -> anyhow::Result<()> {
    let n = env.e.t.len();
    for (name, v) in [
        ("min", &env.e.min),
        ("p05", &env.e.p05),
        ("p50", &env.e.p50),
        ("p95", &env.e.p95),
        ("max", &env.e.max),
    ]
    .into_iter()
    .chain(env.lower.iter().map(|v| ("lower", v)))
    .chain(env.upper.iter().map(|v| ("upper", v)))
    {
        ensure!(
            v.len() == n,
            "envelope {stem}: `{name}` has {} values, `t` has {n}",
            v.len()
        );
    }
    let t = env.e.t.as_slice();
    // One run has no spread: its bands are the line, not worth a legend entry.
    let (spread, inner) = if env.runs > 1 {
        ("min–max", "5–95 %")
    } else {
        ("", "")
    };
    // The same lines in both panels; the legend only in the first.
    let lines = |panel: Panel<'a>, legend: bool| -> Panel<'a> {
        let name = |s: &'static str| if legend { s } else { "" };
        let mut panel = panel
            .with_band(Band::new(
                name(spread),
                t,
                env.e.min.as_slice(),
                env.e.max.as_slice(),
                palette::BLUE,
                0.15,
            ))
            .with_band(Band::new(
                name(inner),
                t,
                env.e.p05.as_slice(),
                env.e.p95.as_slice(),
                palette::BLUE,
                0.4,
            ))
            .with(Series::new(
                name("median"),
                t,
                env.e.p50.as_slice(),
                Style::solid(palette::BLUE),
            ));
        let mut funnel_label = name("funnel (nominal)");
        for bound in [&env.lower, &env.upper].into_iter().flatten() {
            panel = panel.with(Series::new(
                std::mem::take(&mut funnel_label),
                t,
                bound.as_slice(),
                Style::dashed(palette::RED),
            ));
        }
        panel
    };
    let mut whole = Panel {
        headroom: 0.3,
        ..Panel::new("", "t (s)", "e")
    };
    if let (Some(lower), Some(upper)) = (&env.lower, &env.upper) {
        whole = whole.within_funnel(lower, upper);
    }
    let mut panels = vec![lines(whole, true)];
    let (t0, t_end) = (t.first().copied(), t.last().copied());
    if let (Some(ts), Some(t0), Some(t_end)) = (env.t_s, t0, t_end) {
        if t0 < ts && ts < t_end {
            // The bounds are settled from `t_s` on: their last samples are the final band.
            let band = env.lower.as_deref().zip(env.upper.as_deref());
            let band = band.map(|(lo, up)| [last_finite(lo), last_finite(up)]);
            let zoom = Panel::final_band_zoom(ts, t_end, band, "e");
            panels.push(lines(zoom, false));
        }
    }
    let runs = match env.runs {
        1 => "1 run".to_owned(),
        n => format!("{n} runs"),
    };
    let of = if env.of.is_empty() {
        String::new()
    } else {
        format!(", {}", env.of)
    };
    let fig = Figure {
        title: Some(format!("Error e(t) over {runs}{of}")),
        layout: (panels.len(), 1),
        panels,
    };
    save(dir, stem, fig)
}

/// Writes `stem.svg` and `stem.png` into `dir`: one histogram a metric, `(name, values)`.
///
/// Bins follow Freedman–Diaconis (the square-root rule when the quartiles coincide), between
/// 5 and 50; non-finite values (a metric a run does not define) are counted in the panel's
/// title as `undefined`, not drawn.
pub fn histograms(dir: &Folder, stem: &str, metrics: &[(&str, &[f64])]) -> anyhow::Result<()> {
    const MOST: usize = 48;
    ensure!(!metrics.is_empty(), "histograms {stem}: `metrics` is empty");
    ensure!(
        metrics.len() <= MOST,
        "histograms {stem}: `metrics` has {} entries, at most {MOST} fit one figure",
        metrics.len()
    );
    let panels: Vec<Panel> = metrics
        .iter()
        .map(|&(name, values)| histogram_panel(name, values))
        .collect();
    let cols = panels.len().min(3);
    let rows = panels.len().div_ceil(cols);
    let fig = Figure {
        title: Some(format!("Metrics over the runs ({})", runs_label(metrics))),
        panels,
        layout: (rows, cols),
    };
    save(dir, stem, fig)
}

/// Writes `stem.svg` and `stem.png` into `dir`: the histogram of a certificate's margins, the
/// funnel's bound (0) and the `smallest` margin of a pass marked.
pub fn margins(
    dir: &Folder,
    stem: &str,
    name: &str,
    values: &[f64],
    smallest: Option<f64>,
) -> anyhow::Result<()> {
    let mut panel = histogram_panel(name, values);
    // The bound at 0 is in view, however far above it the margins lie; an inset shows the
    // margins' own spread when 0 squeezes them.
    if let Some((lo, hi)) = panel.x_range {
        let span = (hi.max(0.0) - lo.min(0.0)).max(f64::MIN_POSITIVE);
        panel.x_range = Some((lo.min(0.0) - 0.03 * span, hi.max(0.0) + 0.03 * span));
        if lo > 0.0 && hi - lo < 0.2 * span {
            panel.inset = Some(plot::Inset {
                title: "the margins' own range".into(),
                x_range: (lo, hi),
                y_range: panel.y_range,
                place: ((0.35, 0.75), (0.25, 0.8)),
            });
        }
    }
    panel.legend = Some(plot::Corner::UpperLeft);
    panel = panel.with_vline(
        0.0,
        "0: the funnel's bound",
        Style::solid(palette::RED).width(2),
    );
    if let Some(m) = smallest {
        panel = panel.with_vline(
            m,
            format!("smallest margin of a pass: {}", plot::number_label(m)),
            Style::dashed(palette::BLACK).width(2),
        );
    }
    let fig = Figure {
        title: Some(format!(
            "Margins of the certificate's passes ({})",
            runs_label(&[(name, values)])
        )),
        panels: vec![panel],
        layout: (1, 1),
    };
    save(dir, stem, fig)
}

/// 5 %, 50 % and 95 % quantiles of a metric at one axis value.
pub type Quantiles = (f64, f64, f64);

/// Writes `stem.svg` and `stem.png` into `dir`: `metric_name` against the grid axis
/// `axis_name`, a median line and a 5–95 % band for each `(series_name, [(q05, q50, q95)])`,
/// one triple per entry of `axis_values`.
pub fn metric_vs_axis(
    dir: &Folder,
    stem: &str,
    axis_name: &str,
    axis_values: &[f64],
    metric_name: &str,
    series: &[(&str, Vec<Quantiles>)],
) -> anyhow::Result<()> {
    let n = axis_values.len();
    ensure!(n > 0, "metric_vs_axis {stem}: `axis_values` is empty");
    ensure!(
        !series.is_empty(),
        "metric_vs_axis {stem}: `series` is empty"
    );
    ensure!(
        axis_values.iter().all(|v| v.is_finite()),
        "metric_vs_axis {stem}: `axis_values` {axis_values:?} must be finite"
    );
    for (name, q) in series {
        ensure!(
            q.len() == n,
            "metric_vs_axis {stem}: series `{name}` has {} quantile triples, `axis_values` has {n}",
            q.len()
        );
    }
    let order = sorted_order(axis_values);
    let x: Vec<f64> = order.iter().map(|&i| axis_values[i]).collect();
    let x_log = log_axis(&x);
    const COLOURS: [usize; 6] = [
        palette::BLUE,
        palette::RED,
        palette::GREEN,
        palette::ORANGE,
        palette::PURPLE,
        palette::BLACK,
    ];
    let mut panel = Panel {
        x_log,
        x_range: Some(padded(&x, x_log)),
        headroom: 0.15 * series.len() as f64,
        ..Panel::new("", axis_name, metric_name)
    };
    for (k, (name, q)) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        let pick = |f: fn(&(f64, f64, f64)) -> f64| -> Vec<f64> {
            order.iter().map(|&i| f(&q[i])).collect()
        };
        let (q05, q50, q95) = (pick(|q| q.0), pick(|q| q.1), pick(|q| q.2));
        panel = panel
            .with_band(Band::new(
                format!("{name}: 5–95 %"),
                x.clone(),
                q05.clone(),
                q95.clone(),
                colour,
                0.2,
            ))
            .with(
                Series::new(
                    format!("{name}: median"),
                    x.clone(),
                    q50,
                    Style::solid(colour),
                )
                .with_markers(),
            );
        // Thin edges keep overlapping bands apart in grey print.
        for edge in [q05, q95] {
            panel = panel.with(Series::new(
                "",
                x.clone(),
                edge,
                Style::solid(colour).width(1),
            ));
        }
    }
    let title = format!("{metric_name} against {axis_name}: median and 5–95 %");
    save(dir, stem, single(title, panel))
}

/// Writes `stem.svg` and `stem.png` into `dir`: `metric_name` over the grid `xs` × `ys`,
/// `z[iy][ix]` coloured (NaN grey), cells where `marked[iy][ix]` crossed out and explained as
/// `mark_label` (e.g. "funnel left in a run") under the chart. Cell values are printed on
/// grids of at most 12 × 12.
#[allow(
    clippy::too_many_arguments,
    reason = "two axes, their names and the cells' data"
)]
pub fn heatmap(
    dir: &Folder,
    stem: &str,
    x_name: &str,
    xs: &[f64],
    y_name: &str,
    ys: &[f64],
    metric_name: &str,
    z: &[Vec<f64>],
    marked: &[Vec<bool>],
    mark_label: &str,
) -> anyhow::Result<()> {
    for (name, v) in [("xs", xs), ("ys", ys)] {
        ensure!(!v.is_empty(), "heatmap {stem}: `{name}` is empty");
        ensure!(
            v.iter().all(|x| x.is_finite()),
            "heatmap {stem}: `{name}` {v:?} must be finite"
        );
        let sorted: Vec<f64> = sorted_order(v).into_iter().map(|i| v[i]).collect();
        ensure!(
            sorted.windows(2).all(|w| w[0] < w[1]),
            "heatmap {stem}: `{name}` {v:?} repeats a value"
        );
    }
    check_grid(stem, "z", z.iter().map(Vec::len), xs.len(), ys.len())?;
    check_grid(
        stem,
        "marked",
        marked.iter().map(Vec::len),
        xs.len(),
        ys.len(),
    )?;
    let (ox, oy) = (sorted_order(xs), sorted_order(ys));
    let xs: Vec<f64> = ox.iter().map(|&i| xs[i]).collect();
    let ys: Vec<f64> = oy.iter().map(|&i| ys[i]).collect();
    let z: Vec<Vec<f64>> = oy
        .iter()
        .map(|&j| ox.iter().map(|&i| z[j][i]).collect())
        .collect();
    let marked: Vec<Vec<bool>> = oy
        .iter()
        .map(|&j| ox.iter().map(|&i| marked[j][i]).collect())
        .collect();
    let finite_z: Vec<f64> = z
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let map = Heatmap {
        title: dir.title(format!("{metric_name} over {x_name} × {y_name}")),
        x_label: x_name.into(),
        y_label: y_name.into(),
        z_label: metric_name.into(),
        x_log: log_axis(&xs),
        y_log: log_axis(&ys),
        z_log: spans_decades(&finite_z),
        show_values: xs.len() <= 12 && ys.len() <= 12,
        xs,
        ys,
        z,
        marked,
        mark_label: mark_label.into(),
    };
    plot::save(&map, &dir.dir.join(stem)).with_context(|| format!("heatmap {stem}"))
}

fn histogram_panel<'a>(name: &str, values: &[f64]) -> Panel<'a> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let dropped = values.len() - finite.len();
    let mut title = format!("{name} (n = {}", finite.len());
    if dropped > 0 {
        title = format!("{title}, {dropped} undefined");
    }
    title.push(')');
    if finite.len() > 1 && finite.iter().all(|&v| v == finite[0]) {
        title = format!("{title}, all {}", plot::number_label(finite[0]));
    }
    let mut panel = Panel {
        legend: None,
        ..Panel::new(title, name, "runs")
    };
    let Some((edges, counts)) = bin(&finite) else {
        panel.y_range = Some((0.0, 1.0));
        return panel;
    };
    // A step outline: up and down at every edge, from zero to zero.
    let mut x = vec![edges[0]];
    let mut y = vec![0.0];
    for (k, &c) in counts.iter().enumerate() {
        x.extend([edges[k], edges[k + 1]]);
        y.extend([c, c]);
    }
    x.push(edges[edges.len() - 1]);
    y.push(0.0);
    let top = counts.iter().copied().fold(0.0, f64::max);
    panel.y_range = Some((0.0, 1.12 * top));
    panel.x_range = Some((edges[0], edges[edges.len() - 1]));
    let zeros = vec![0.0; y.len()];
    panel
        .with_band(Band::new(
            "",
            x.clone(),
            zeros,
            y.clone(),
            palette::BLUE,
            0.45,
        ))
        .with(Series::new("", x, y, Style::solid(palette::BLUE).width(1)))
}

/// Bin edges and counts of finite `values` (`None` if there are none): Freedman–Diaconis
/// width, the square-root rule when the quartiles coincide, 5 to 50 bins; equal values get
/// bins around them.
fn bin(values: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let (lo, hi) = (*v.first()?, *v.last()?);
    let n = v.len() as f64;
    let iqr = quantile(&v, 0.75) - quantile(&v, 0.25);
    let bins = if hi == lo {
        5.0 // equal values: the middle bin holds them all
    } else if iqr > 0.0 {
        ((hi - lo) / (2.0 * iqr * n.powf(-1.0 / 3.0))).ceil()
    } else {
        n.sqrt().ceil()
    };
    let bins = (bins as usize).clamp(5, 50);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 0.5 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    };
    let width = (hi - lo) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|k| lo + k as f64 * width).collect();
    let mut counts = vec![0.0; bins];
    for &x in &v {
        let k = (((x - lo) / width) as usize).min(bins - 1);
        counts[k] += 1.0;
    }
    Some((edges, counts))
}

/// The `p` quantile of sorted `v` (not empty), interpolating linearly.
fn quantile(v: &[f64], p: f64) -> f64 {
    let at = p * (v.len() - 1) as f64;
    let (i, r) = (at.floor() as usize, at.fract());
    let next = v[(i + 1).min(v.len() - 1)];
    v[i] + r * (next - v[i])
}

/// Indices of `v` in increasing order of value.
fn sorted_order(v: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    order
}

/// Whether `v` is positive throughout and spans more than two decades: then a log scale.
fn spans_decades(v: &[f64]) -> bool {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    lo > 0.0 && hi / lo > 100.0
}

/// Whether the axis values `v` are drawn on a log axis: over more than two decades, or over
/// more than one when they are spaced evenly in their logarithm (a `logspace` grid such as
/// 200 Hz to 10 kHz), so that each grid value gets a cell of the same width.
fn log_axis(v: &[f64]) -> bool {
    if spans_decades(v) {
        return true;
    }
    let sorted: Vec<f64> = sorted_order(v).into_iter().map(|i| v[i]).collect();
    let positive = sorted.first().is_some_and(|&lo| lo > 0.0);
    if !positive || sorted.len() < 3 || sorted[sorted.len() - 1] / sorted[0] <= 10.0 {
        return false;
    }
    let logs: Vec<f64> = sorted.iter().map(|x| x.ln()).collect();
    spread_of_steps(&logs) < spread_of_steps(&sorted)
}

/// Largest over smallest step between neighbours of increasing `v`.
fn spread_of_steps(v: &[f64]) -> f64 {
    let steps = v.windows(2).map(|w| w[1] - w[0]);
    let (lo, hi) = steps.fold((f64::INFINITY, 0.0f64), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    hi / lo
}

/// The extent of sorted, finite `x` widened by 4 % each side (in decades when `log`), so that
/// the end markers are not cut.
fn padded(x: &[f64], log: bool) -> (f64, f64) {
    let (lo, hi) = (x[0], x[x.len() - 1]);
    if log {
        let span = (hi / lo).log10();
        let f = 10f64.powf(0.04 * span);
        (lo / f, hi * f)
    } else if hi > lo {
        let d = 0.04 * (hi - lo);
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    }
}

fn check_grid(
    stem: &str,
    name: &str,
    rows: impl ExactSizeIterator<Item = usize>,
    nx: usize,
    ny: usize,
) -> anyhow::Result<()> {
    if rows.len() != ny {
        bail!(
            "heatmap {stem}: `{name}` has {} rows, `ys` has {ny} values",
            rows.len()
        );
    }
    for (iy, len) in rows.enumerate() {
        ensure!(
            len == nx,
            "heatmap {stem}: row {iy} of `{name}` has {len} values, `xs` has {nx}"
        );
    }
    Ok(())
}

/// "1000 runs", or "runs" when the metrics have different counts.
fn runs_label(metrics: &[(&str, &[f64])]) -> String {
    let n = metrics[0].1.len();
    if metrics.iter().all(|m| m.1.len() == n) {
        if n == 1 {
            "1 run".into()
        } else {
            format!("{n} runs")
        }
    } else {
        "runs".into()
    }
}

fn single(title: String, panel: Panel) -> Figure {
    Figure {
        title: Some(title),
        panels: vec![panel],
        layout: (1, 1),
    }
}

/// Writes `fig`, its title followed by the folder's subtitle.
fn save(dir: &Folder, stem: &str, mut fig: Figure) -> anyhow::Result<()> {
    fig.title = fig.title.map(|t| dir.title(t));
    plot::save(&fig, &dir.dir.join(stem)).with_context(|| format!("figure {stem}"))
}

#[cfg(test)]
mod tests;
