//! A run measured: the report every front end shows of it (`metrics.json` on the command line,
//! the `Run` of the Python package), made once here.

use crate::scenario::{Built, Scenario};
use ppctl_sim::closed_loop::Run;
use ppctl_sim::metrics::{self, Metrics};
use ppctl_sim::SimError;
use serde::Serialize;

/// What a run's `metrics.json` holds.
#[derive(Debug, Clone, Serialize)]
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
    /// Every parameter of the scenario, defaults filled in.
    pub parameters: crate::scenario::Spec,
}

/// A scenario run and measured.
pub struct Outcome {
    /// The run.
    pub run: Run,
    /// Its report.
    pub report: RunReport,
}

/// A run that could not take its first step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: the run could not start: {source}")]
pub struct CouldNotStart {
    /// The scenario.
    pub origin: String,
    /// Why.
    #[source]
    pub source: SimError,
}

/// Runs a built scenario and computes its metrics.
pub fn run(scenario: &Scenario, built: &mut Built) -> Result<Outcome, CouldNotStart> {
    let run = built.run().map_err(|source| CouldNotStart {
        origin: scenario.origin.clone(),
        source,
    })?;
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
        parameters: scenario.spec.clone(),
    };
    Ok(Outcome { run, report })
}
