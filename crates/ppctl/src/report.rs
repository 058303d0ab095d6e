//! One run's results on disk: `trajectory.csv`, `metrics.json` (with what `--verify` found)
//! and the overview plot.

use crate::figures;
use crate::output::{create_dir, write_atomic, write_trajectory_csv};
use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;

pub use ppctl_lab::report::{run, Measured, RunReport};

/// What `metrics.json` holds: the run's report, and what `--verify` found if asked.
#[derive(Debug, Serialize)]
struct MetricsFile<'a> {
    #[serde(flatten)]
    report: &'a RunReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    verification: Option<&'a Verification>,
}

/// What `--verify` found: the run again at half the step (fixed-step) or a tenth of the
/// tolerances (adaptive), and the largest difference of e(t) between the two.
#[derive(Debug, Clone, Serialize)]
pub struct Verification {
    /// How the second run was made.
    pub rerun: String,
    /// $\max_k |e_1(t_k) - e_2(t_k)|$ over the samples both runs recorded.
    pub max_error_difference: f64,
    /// Samples compared.
    pub samples: usize,
    /// The threshold above which a warning is given.
    pub threshold: f64,
    /// Whether the difference is within the threshold (and both runs have every sample).
    pub passed: bool,
    /// Whether the second run stopped before the first (`samples` says so in `metrics.json`).
    #[serde(skip)]
    pub stopped_earlier: bool,
}

impl std::fmt::Display for Verification {
    /// What `--verify` found, in a line: that e(t) changed by at most the threshold, or by more
    /// and what to do about it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (rerun, threshold) = (&self.rerun, self.threshold);
        if self.passed {
            write!(
                f,
                "verify: {rerun}: e(t) changes by at most {:.3e} (threshold {threshold:e}) over {} samples",
                self.max_error_difference, self.samples
            )
        } else {
            write!(
                f,
                "verify: {rerun}: e(t) changes by {:.3e}, more than the threshold {threshold:e} \
                 (over {} samples{}): the integration has not converged; use a smaller step or tolerance",
                self.max_error_difference,
                self.samples,
                if self.stopped_earlier { ", the rerun stopped earlier" } else { "" }
            )
        }
    }
}

/// The files a run writes into its folder.
pub const FILES: &[&str] = &[
    "trajectory.csv",
    "metrics.json",
    "overview.svg",
    "overview.png",
];

/// Removes `dir/name` if a previous run left it: during a new run no file may claim a success
/// that the new run has not had.
pub fn remove_stale(dir: &Path, name: &str) -> Result<()> {
    let path = dir.join(name);
    match std::fs::remove_file(&path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e).with_context(|| format!("cannot remove the stale {}", path.display())),
    }
}

/// Writes `trajectory.csv`, `metrics.json` and (with `plots`) `overview.svg/png` into `dir`.
/// `metrics.json` is written last: its presence means the rest is complete.
pub fn write(
    dir: &Path,
    o: &Measured,
    verification: Option<&Verification>,
    title: &str,
    plots: bool,
) -> Result<()> {
    create_dir(dir)?;
    remove_stale(dir, "metrics.json")?;
    write_trajectory_csv(&dir.join("trajectory.csv"), &o.run.trajectory)?;
    if plots && o.run.trajectory.len() >= 2 {
        let r = &o.report;
        let end = r
            .verdict
            .end_mark()
            .map(|t| (t, format!("{}, t = {t:.3} s", r.verdict.outcome)));
        let title = format!(
            "{title} ({}): {}\n{}",
            r.parameters.controller.kind.name(),
            r.verdict.outcome,
            r.provenance.line()
        );
        figures::trajectory_figure(
            &o.run.trajectory,
            r.ts,
            &title,
            end.as_ref().map(|(t, l)| (*t, l.as_str())),
            &dir.join("overview"),
        )?;
    }
    let file = MetricsFile {
        report: &o.report,
        verification,
    };
    let json = serde_json::to_string_pretty(&file).context("serialising metrics")?;
    write_atomic(&dir.join("metrics.json"), (json + "\n").as_bytes())
}
