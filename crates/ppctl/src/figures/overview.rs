//! The overview figure of any run (`overview.svg/png` in its folder): its error, tracking,
//! input and disturbance on one time axis.

use std::path::{Path, PathBuf};

use ppctl_sim::record::Trajectory;

use super::panels::{error_panel, input_panel, tracking_panel, Method, Run, LEGEND_HEADROOM};
use crate::plot::{self, palette, Figure, Panel, Series, Style};

/// Writes a 2×2 overview of any run as `stem.svg` and `stem.png` and returns their paths:
/// (a) `e` with the bounds `lower`/`upper`, (b) `x1` against `yd`, (c) `u`, (d) `fbar` and
/// `fhat`, all four on one time axis.
///
/// Columns `t, e, x1, yd, u` are required; the bounds `lower` and `upper` are drawn when both
/// are present, `fbar` and `fhat` each when present. With `t_s`, a dotted line marks it and
/// panel (a) zooms on the final band. The figure is titled `title`.
pub fn trajectory_figure(
    tr: &Trajectory,
    t_s: Option<f64>,
    title: &str,
    end: Option<(f64, &str)>,
    stem: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let name = title.to_owned();
    let run = Run {
        name: "run",
        tr,
        t_s,
        method: Method::Other,
    };
    let t = run.t()?;
    let error = error_panel(&run, "(a) tracking error e(t)")?;
    let tracking = tracking_panel(&run, "(b) reference ξ_d(t) and output ξ_1(t)")?;
    let input = input_panel(&run, "(c) dead-zone output u_μ(t)")?;
    let mut disturbance = Panel {
        headroom: LEGEND_HEADROOM,
        ..Panel::new("(d) mixed disturbance", "t (s)", "f_bar(t, ξ)")
    };
    if let Some(fbar) = tr.column("fbar") {
        disturbance = disturbance.with(Series::new(
            "f_bar(t, ξ)",
            t,
            fbar,
            Style::solid(palette::BLUE),
        ));
    }
    if let Some(fhat) = tr.column("fhat") {
        disturbance = disturbance.with(Series::new(
            "estimate f_hat",
            t,
            fhat,
            Style::dashed(palette::RED),
        ));
    }
    let mut panels = vec![error, tracking, input, run.mark_ts(disturbance)];
    if let Some((at, label)) = end {
        // Where the run left its funnel or stopped, in every panel.
        for p in &mut panels {
            *p = p.clone().with_vline(at, label, Style::dotted(palette::RED));
        }
    }
    // One time axis for all four: a panel's lines may end sooner than another's markers.
    let spans = panels.iter().map(Panel::x_bounds);
    let shared = spans.reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
    for p in &mut panels {
        p.x_range = shared;
    }
    let fig = Figure {
        title: Some(name),
        panels,
        layout: (2, 2),
    };
    plot::save(&fig, stem)?;
    Ok(plot::outputs(stem).to_vec())
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{scratch_dir, synthetic, without};
    use super::*;

    #[test]
    fn overview_figure_needs_only_the_core_columns() {
        const TS: f64 = 15.0;
        let dir = scratch_dir("overview");
        let tr = without(&without(&synthetic(TS, false), "fhat"), "lower");
        let paths = trajectory_figure(
            &tr,
            Some(TS),
            "run",
            Some((12.0, "stopped")),
            &dir.join("run"),
        )
        .unwrap();
        assert_eq!(paths, [dir.join("run.svg"), dir.join("run.png")]);
        let err =
            trajectory_figure(&without(&tr, "u"), None, "bad", None, &dir.join("bad")).unwrap_err();
        assert!(format!("{err:#}").contains("`u`"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
