//! The panels that the paper's figures and a run's overview draw from one run: $e(t)$ inside
//! its funnel with a zoom on the final band, $\xi_d$ and $\xi_1$, $u_\mu$, and $\bar f$ with
//! its estimate $\hat f$.

use anyhow::{bail, Context};
use ppctl_sim::record::Trajectory;

use crate::plot::{palette, Inset, Panel, Series, Style};

/// Headroom above the data for panels whose lines fill the whole width (legend room).
pub(super) const LEGEND_HEADROOM: f64 = 0.3;

/// Which controller made a run: it decides the names of the funnel bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Method {
    /// Qiu et al. \[25\]: symmetric bounds $\mp q(t)$.
    Qiu,
    /// The proposed method: $h(t, l_0, l_a, t_s) < e < h(t, k_0, k_a, t_s)$.
    Proposed,
    /// Any other run: bounds named by their role only.
    Other,
}

/// A trajectory with what the figures need to know about it.
pub(super) struct Run<'a> {
    /// Argument name, for error messages.
    pub(super) name: &'static str,
    pub(super) tr: &'a Trajectory,
    pub(super) t_s: Option<f64>,
    pub(super) method: Method,
}

impl<'a> Run<'a> {
    /// A paper run: checks the columns every figure needs and that the funnel bounds settle
    /// at `t_s`.
    pub(super) fn new(
        name: &'static str,
        tr: &'a Trajectory,
        t_s: f64,
        method: Method,
    ) -> anyhow::Result<Self> {
        let run = Self {
            name,
            tr,
            t_s: Some(t_s),
            method,
        };
        for col in ["x1", "yd", "e", "lower", "upper", "u", "fbar", "fhat"] {
            run.col(col)?;
        }
        let t = run.t()?;
        for col in ["lower", "upper"] {
            run.check_settles(t, col, run.col(col)?, t_s)?;
        }
        Ok(run)
    }

    pub(super) fn t(&self) -> anyhow::Result<&'a [f64]> {
        let t = self.col("t")?;
        if t.is_empty() {
            bail!("trajectory `{}` has no samples", self.name);
        }
        Ok(t)
    }

    fn col(&self, col: &str) -> anyhow::Result<&'a [f64]> {
        self.tr.column(col).with_context(|| {
            format!(
                "trajectory `{}` has no column `{col}` (its columns: {})",
                self.name,
                self.tr.names().join(", ")
            )
        })
    }

    /// Refuses a bound that is not constant after `t_s`, or already constant well before it:
    /// the run was then made with another preset time than the figure assumes. A run that
    /// ends (or turns non-finite) before `t_s` cannot be judged and passes: its figures show
    /// where it stopped.
    fn check_settles(&self, t: &[f64], col: &str, h: &[f64], t_s: f64) -> anyhow::Result<()> {
        let n = h.len().min(t.len());
        let Some(last) = (0..n).rev().find(|&i| h[i].is_finite() && t[i].is_finite()) else {
            return Ok(());
        };
        if t[last] <= t_s {
            return Ok(());
        }
        let target = h[last];
        let tol = 1e-9 * target.abs().max(1.0);
        let first_settled = (0..=last)
            .rev()
            .take_while(|&i| (h[i] - target).abs() <= tol)
            .last()
            .unwrap_or(last);
        let settle = t[first_settled];
        let moving_after = first_settled > 0 && t[first_settled - 1] >= t_s;
        // The first settled sample may fall a rounding error before `t_s`, not more.
        let early = settle < t_s - 1e-6 * t_s.abs().max(1.0);
        if moving_after || early {
            bail!(
                "trajectory `{}`: its `{col}` bound settles at t = {settle} s, but the figures \
                 take its preset time to be t_s = {t_s} s; was it run with another t_s, or were \
                 the trajectories passed out of order (qiu, proposed, proposed_ts3)?",
                self.name
            );
        }
        Ok(())
    }

    /// `t_s = 3 s`, or an empty string without a preset time.
    pub(super) fn ts_label(&self) -> String {
        self.t_s
            .map(|ts| format!("t_s = {} s", format_number(ts)))
            .unwrap_or_default()
    }

    /// Adds the dotted preset-time line, when there is a preset time.
    pub(super) fn mark_ts<'p>(&self, panel: Panel<'p>) -> Panel<'p> {
        match self.t_s {
            Some(ts) if ts.is_finite() => {
                panel.with_vline(ts, self.ts_label(), Style::dotted(palette::GREY))
            }
            _ => panel,
        }
    }

    /// Adds the funnel bounds to an error panel, whose axis they set
    /// ([`Panel::within_funnel`]: an error that diverges is clipped), and, when the run has a
    /// preset time inside the recorded span, a zoom inset on the final band.
    fn with_bounds(
        &self,
        panel: Panel<'a>,
        lower: &'a [f64],
        upper: &'a [f64],
    ) -> anyhow::Result<Panel<'a>> {
        let t = self.t()?;
        let (lower_label, upper_label) = match self.method {
            Method::Qiu => ("−q(t)", "q(t)"),
            Method::Proposed => ("lower h(t, l_0, l_a, t_s)", "upper h(t, k_0, k_a, t_s)"),
            Method::Other => ("lower bound", "upper bound"),
        };
        let mut panel = panel
            .within_funnel(lower, upper)
            .with(Series::new(
                upper_label,
                t,
                upper,
                Style::dashed(palette::RED),
            ))
            .with(Series::new(
                lower_label,
                t,
                lower,
                Style::dashed(palette::GREEN),
            ));
        let (t0, t_end) = (t[0], t[t.len() - 1]);
        if let Some(ts) = self.t_s.filter(|&ts| t0 <= ts && ts < t_end) {
            let band = (last_finite(lower), last_finite(upper));
            let width = band.1 - band.0;
            if width.is_finite() && width > 0.0 {
                // From a little before `t_s`, to see the error enter the band.
                let x0 = (ts - 0.2 * (ts - t0)).max(t0);
                panel.inset = Some(Inset {
                    title: format!("zoom: t ≥ {} s", format_number(x0)),
                    x_range: (x0, t_end),
                    y_range: Some((band.0 - 0.6 * width, band.1 + 0.6 * width)),
                    place: ((0.40, 0.98), (0.34, 0.86)),
                });
            }
        }
        Ok(panel)
    }
}

/// The error panel of a run: `e` between its funnel bounds (when recorded), `t_s` marked,
/// zoom inset.
pub(super) fn error_panel<'a>(run: &Run<'a>, title: &str) -> anyhow::Result<Panel<'a>> {
    let mut panel = Panel::new(title, "t (s)", "e(t)").with(Series::new(
        "e(t)",
        run.t()?,
        run.col("e")?,
        Style::solid(palette::BLUE),
    ));
    if let (Some(lower), Some(upper)) = (run.tr.column("lower"), run.tr.column("upper")) {
        panel = run.with_bounds(panel, lower, upper)?;
    }
    Ok(run.mark_ts(panel))
}

/// The output $\xi_1$ against the reference $\xi_d$.
pub(super) fn tracking_panel<'a>(run: &Run<'a>, title: &str) -> anyhow::Result<Panel<'a>> {
    let t = run.t()?;
    let panel = Panel::new(title, "t (s)", "ξ_d(t), ξ_1(t)")
        .with(Series::new(
            "ξ_d(t)",
            t,
            run.col("yd")?,
            Style::dashed(palette::RED),
        ))
        .with(Series::new(
            "ξ_1(t)",
            t,
            run.col("x1")?,
            Style::solid(palette::BLUE),
        ));
    Ok(run.mark_ts(panel))
}

/// The dead-zone output $u_\mu$.
pub(super) fn input_panel<'a>(run: &Run<'a>, title: &str) -> anyhow::Result<Panel<'a>> {
    let panel = Panel {
        headroom: LEGEND_HEADROOM,
        ..Panel::new(title, "t (s)", "u_μ(t)").with(Series::new(
            "u_μ(t)",
            run.t()?,
            run.col("u")?,
            Style::solid(palette::BLUE).width(1),
        ))
    };
    Ok(panel)
}

/// The mixed disturbance $\bar f$ and its estimate.
pub(super) fn disturbance_panel<'a>(run: &Run<'a>, title: &str) -> anyhow::Result<Panel<'a>> {
    let t = run.t()?;
    let panel = Panel {
        headroom: LEGEND_HEADROOM,
        ..Panel::new(title, "t (s)", "f_bar(t, ξ)")
            .with(Series::new(
                "f_bar(t, ξ)",
                t,
                run.col("fbar")?,
                Style::solid(palette::BLUE),
            ))
            .with(Series::new(
                "estimate f_hat",
                t,
                run.col("fhat")?,
                Style::dashed(palette::RED),
            ))
    };
    Ok(panel)
}

/// The last finite value of `v` (NaN if none).
pub(crate) fn last_finite(v: &[f64]) -> f64 {
    v.iter()
        .rev()
        .copied()
        .find(|x| x.is_finite())
        .unwrap_or(f64::NAN)
}

/// `3` for 3.0, `2.5` for 2.5: no trailing zeros.
fn format_number(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_without_trailing_zeros() {
        assert_eq!(format_number(3.0), "3");
        assert_eq!(format_number(2.5), "2.5");
        assert_eq!(format_number(12.25), "12.25");
    }
}
