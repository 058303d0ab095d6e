//! One run's results on disk: `trajectory.csv`, `metrics.json` and the overview plot.

use crate::figures;
use crate::output::{create_dir, trajectory_csv, write_atomic};
use anyhow::{Context, Result};
use ppctl_lab::scenario::{Built, Scenario};
use ppctl_sim::closed_loop::Run;
use ppctl_sim::metrics::{self, Metrics};
use serde::Serialize;
use std::path::Path;

/// What `metrics.json` holds.
#[derive(Debug, Serialize)]
pub struct RunReport {
    /// The scenario file.
    pub scenario: String,
    /// Its `name`, if any.
    pub name: Option<String>,
    /// `complete` or `incomplete`.
    pub status: &'static str,
    /// Why the run stopped early, if it did.
    pub reason: Option<String>,
    /// Preset time $t_s$ of the funnel, if finite.
    pub ts: Option<f64>,
    /// Final band of the funnel.
    pub final_band: [f64; 2],
    /// The metrics, flattened into this object; `null` if fewer than two samples were recorded.
    #[serde(flatten)]
    pub metrics: Option<Metrics>,
    /// Accepted integrator steps.
    pub steps: usize,
    /// What `--verify` found, if asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verification: Option<crate::run::Verification>,
    /// Every parameter of the scenario, defaults filled in.
    pub parameters: ppctl_lab::scenario::Spec,
}

/// A scenario run and measured.
pub struct Outcome {
    /// The run.
    pub run: Run,
    /// Its report.
    pub report: RunReport,
}

/// Runs a built scenario and computes its metrics.
pub fn run(scenario: &Scenario, built: &mut Built) -> Result<Outcome> {
    let run = built
        .run()
        .with_context(|| format!("{}: the run could not start", scenario.origin))?;
    let (lo, up) = built.final_band();
    let ts = built.settling_time();
    let metrics = metrics::compute(&run.trajectory, ts, (lo, up)).ok();
    let report = RunReport {
        scenario: scenario.origin.clone(),
        name: scenario.spec.name.clone(),
        status: if run.is_complete() {
            "complete"
        } else {
            "incomplete"
        },
        reason: run.outcome.as_ref().err().map(ToString::to_string),
        ts,
        final_band: [lo, up],
        metrics,
        steps: run.stats.steps,
        verification: None,
        parameters: scenario.spec.clone(),
    };
    Ok(Outcome { run, report })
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
/// `metrics.json` is written last: its presence with `"status": "complete"` means the rest
/// is complete.
pub fn write(dir: &Path, o: &Outcome, title: &str, plots: bool) -> Result<()> {
    create_dir(dir)?;
    remove_stale(dir, "metrics.json")?;
    write_atomic(
        &dir.join("trajectory.csv"),
        trajectory_csv(&o.run.trajectory).as_bytes(),
    )?;
    if plots && o.run.trajectory.len() >= 2 {
        figures::trajectory_figure(&o.run.trajectory, o.report.ts, title, &dir.join("overview"))?;
    }
    let json = serde_json::to_string_pretty(&o.report).context("serialising metrics")?;
    write_atomic(&dir.join("metrics.json"), (json + "\n").as_bytes())
}
