//! Figures 1–2 and 4–9 of the paper from its three recorded runs. Figure 3 of the paper is a
//! block diagram and is not reproduced.
//!
//! | file | paper | shows |
//! |---|---|---|
//! | `fig1` | Fig. 1 | $e(t)$ inside the performance functions (2.8), $t_s = 3$ (fast) |
//! | `fig2` | Fig. 2 | the same for $t_s = 15$ (slow) |
//! | `fig4` | Fig. 4 | $e(t)$ within $\pm q(t)$ for Qiu (4.3) (a), within (2.10) for (4.5) (b) |
//! | `fig5` | Fig. 5 | $\xi_d$ and $\xi_1$ for (a) Qiu, (b) the proposed method |
//! | `fig6` | Fig. 6 | $u_\mu(t)$ for (a) Qiu, (b) the proposed method |
//! | `fig7` | Fig. 7 | $\bar f$ and its estimate for (a) Qiu, (b) the proposed method |
//! | `fig8` | Fig. 8 | the proposed method with $t_s = 3$: (a) $e(t)$, (b) $\xi_d$, $\xi_1$ |
//! | `fig9` | Fig. 9 | the same with $t_s = 15$ |

use std::path::{Path, PathBuf};

use ppctl_sim::record::Trajectory;
use rayon::prelude::*;

use super::panels::{disturbance_panel, error_panel, input_panel, tracking_panel, Method, Run};
use crate::plot::{self, Figure, Panel};

/// Preset time of the Qiu et al. \[25\] run of Section 4 (method (4.3)).
pub const TS_QIU: f64 = 10.0;
/// Preset time of the proposed method's main run (Figs. 2, 4–7, 9).
pub const TS_PROPOSED: f64 = 15.0;
/// Short preset time of the proposed method's rerun (Figs. 1 and 8).
pub const TS_SHORT: f64 = 3.0;

/// Writes `fig1`, `fig2` and `fig4` … `fig9` (each `.svg` and `.png`) into `out_dir` and
/// returns the paths written.
///
/// `qiu` is the run of method (4.3) of \[25\] with $t_s$ = [`TS_QIU`], `proposed` the proposed
/// method (4.5) with [`TS_PROPOSED`] and `proposed_ts3` with [`TS_SHORT`]. Each trajectory's
/// funnel bounds must settle at its preset time; a mismatch (e.g. two runs passed in the wrong
/// order) is an error, as is a missing column.
pub fn paper_figures(
    qiu: &Trajectory,
    proposed: &Trajectory,
    proposed_ts3: &Trajectory,
    out_dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let qiu = Run::new("qiu", qiu, TS_QIU, Method::Qiu)?;
    let slow = Run::new("proposed", proposed, TS_PROPOSED, Method::Proposed)?;
    let fast = Run::new("proposed_ts3", proposed_ts3, TS_SHORT, Method::Proposed)?;

    let (a_qiu, b_prop) = ("(a) method (4.3) of [25]", "(b) proposed method (4.5)");
    let figures: Vec<(&str, Figure)> = vec![
        (
            "fig1",
            single(
                format!(
                    "Fig. 1. Fast tracking under the preset time {}",
                    fast.ts_label()
                ),
                error_panel(&fast, "e(t) inside the performance functions (2.8)")?,
            ),
        ),
        (
            "fig2",
            single(
                format!(
                    "Fig. 2. Slow tracking under the preset time {}",
                    slow.ts_label()
                ),
                error_panel(&slow, "e(t) inside the performance functions (2.8)")?,
            ),
        ),
        (
            "fig4",
            pair(
                "Fig. 4. Tracking error e(t)",
                error_panel(&qiu, a_qiu)?,
                error_panel(&slow, b_prop)?,
            ),
        ),
        (
            "fig5",
            pair(
                "Fig. 5. Reference ξ_d(t) and output ξ_1(t)",
                tracking_panel(&qiu, a_qiu)?,
                tracking_panel(&slow, b_prop)?,
            ),
        ),
        (
            "fig6",
            pair(
                "Fig. 6. Dead-zone output u_μ(t)",
                input_panel(&qiu, a_qiu)?,
                input_panel(&slow, b_prop)?,
            ),
        ),
        (
            "fig7",
            pair(
                "Fig. 7. Mixed disturbance f_bar(t, ξ) and its estimate",
                disturbance_panel(&qiu, a_qiu)?,
                disturbance_panel(&slow, b_prop)?,
            ),
        ),
        (
            "fig8",
            pair(
                format!("Fig. 8. Proposed method (4.5) with {}", fast.ts_label()),
                error_panel(&fast, "(a) tracking error e(t)")?,
                tracking_panel(&fast, "(b) reference ξ_d(t) and output ξ_1(t)")?,
            ),
        ),
        (
            "fig9",
            pair(
                format!("Fig. 9. Proposed method (4.5) with {}", slow.ts_label()),
                error_panel(&slow, "(a) tracking error e(t)")?,
                tracking_panel(&slow, "(b) reference ξ_d(t) and output ξ_1(t)")?,
            ),
        ),
    ];

    let written: Vec<Vec<PathBuf>> = figures
        .par_iter()
        .map(|(name, fig)| {
            let stem = out_dir.join(name);
            plot::save(fig, &stem)?;
            Ok(plot::outputs(&stem).to_vec())
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(written.into_iter().flatten().collect())
}

fn single(title: impl Into<String>, panel: Panel) -> Figure {
    Figure {
        title: Some(title.into()),
        panels: vec![panel],
        layout: (1, 1),
    }
}

fn pair<'a>(title: impl Into<String>, a: Panel<'a>, b: Panel<'a>) -> Figure<'a> {
    Figure {
        title: Some(title.into()),
        panels: vec![a, b],
        layout: (1, 2),
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{scratch_dir, synthetic, without};
    use super::*;

    /// The paper's three runs, synthetic, in the order [`paper_figures`] takes them.
    fn three_runs() -> (Trajectory, Trajectory, Trajectory) {
        (
            synthetic(TS_QIU, true),
            synthetic(TS_PROPOSED, false),
            synthetic(TS_SHORT, false),
        )
    }

    #[test]
    fn paper_figures_writes_sixteen_files() {
        let dir = scratch_dir("paper");
        let (qiu, slow, fast) = three_runs();
        let paths = paper_figures(&qiu, &slow, &fast, &dir).unwrap();
        assert_eq!(paths.len(), 16);
        for n in [1, 2, 4, 5, 6, 7, 8, 9] {
            for ext in ["svg", "png"] {
                let path = dir.join(format!("fig{n}.{ext}"));
                assert!(paths.contains(&path), "{} not returned", path.display());
                let len = std::fs::metadata(&path).unwrap().len();
                assert!(len > 1000, "{} has {len} bytes", path.display());
            }
        }
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 16, "stray files");
        let fig4 = std::fs::read_to_string(dir.join("fig4.svg")).unwrap();
        for text in [
            "t (s)",
            "e(t)",
            "q(t)",
            "upper h(t, k_0, k_a, t_s)",
            "t_s = 10 s",
            "t_s = 15 s",
        ] {
            assert!(fig4.contains(text), "fig4.svg lacks {text:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_column_is_named() {
        let dir = scratch_dir("missing");
        let (qiu, slow, fast) = three_runs();
        let err = paper_figures(&without(&qiu, "fhat"), &slow, &fast, &dir).unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains("`fhat`") && msg.contains("`qiu`"), "{msg}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn runs_out_of_order_are_refused() {
        let dir = scratch_dir("order");
        let (qiu, slow, fast) = three_runs();
        for (a, b, c) in [(&qiu, &fast, &slow), (&slow, &qiu, &fast)] {
            let msg = format!("{:#}", paper_figures(a, b, c, &dir).unwrap_err());
            assert!(msg.contains("preset time"), "{msg}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_run_stopped_before_its_preset_time_still_plots() {
        let dir = scratch_dir("stopped");
        let (qiu, slow, fast) = three_runs();
        let mut short = Trajectory::new(slow.names().iter().map(String::as_str));
        for i in 0..1000 {
            let mut row: Vec<f64> = slow.row(i).collect();
            if i > 900 {
                row[4] = f64::NAN; // the error blew up
            }
            short.push(&row);
        }
        assert_eq!(paper_figures(&qiu, &short, &fast, &dir).unwrap().len(), 16);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
