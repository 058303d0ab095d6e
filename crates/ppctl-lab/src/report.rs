//! A run measured: the report every front end shows of it (`metrics.json` on the command line,
//! the `Run` of the Python package), made once here.

use crate::scenario::{Built, Provenance, Scenario};
use ppctl_sim::closed_loop::{Run, Stop, Verdict};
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
    /// `outcome` (`kept`, `left`, `stopped` or `failed`; only `kept` is a success),
    /// `funnel_left_at`, `ended_at` and `stage`, flattened into this object.
    #[serde(flatten)]
    pub verdict: Verdict,
    /// Why the run stopped early, if it did.
    pub reason: Option<String>,
    /// Preset time $t_s$ of the funnel, if finite.
    pub ts: Option<f64>,
    /// Final band of the funnel.
    pub final_band: [f64; 2],
    /// The metrics (judged by the outcome: see [`metrics::judged`]), flattened into this
    /// object; `null` if fewer than two samples were recorded.
    #[serde(flatten)]
    pub metrics: Option<Metrics>,
    /// Accepted integrator steps (of the plant's integrator, in a sampled run), up to where
    /// the run ended.
    pub steps: usize,
    /// The overrides, integrator, sampling and noise.
    pub provenance: Provenance,
    /// Every parameter of the scenario, defaults filled in.
    pub parameters: crate::scenario::Spec,
}

impl RunReport {
    /// The outcome in a sentence: [`Verdict::describe`], then why it stopped:
    /// `stopped at t = 14.560 s (stage 1): funnel violated at …`.
    pub fn verdict_line(&self) -> String {
        match &self.reason {
            None => self.verdict.describe(),
            Some(reason) => format!("{}: {reason}", self.verdict.describe()),
        }
    }
}

/// A scenario run and measured.
pub struct Measured {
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
pub fn run(scenario: &Scenario, built: &mut Built) -> Result<Measured, CouldNotStart> {
    run_until(scenario, built, &Stop::never())
}

/// As [`run`], ending early (outcome `failed`) when `stop` asks: a server's time limit.
pub fn run_until(
    scenario: &Scenario,
    built: &mut Built,
    stop: &Stop,
) -> Result<Measured, CouldNotStart> {
    let run = built.run_until(stop).map_err(|source| CouldNotStart {
        origin: scenario.origin.clone(),
        source,
    })?;
    let (lo, up) = built.final_band();
    let ts = built.settling_time();
    let verdict = run.verdict();
    let metrics = metrics::judged(&run, &verdict, ts, (lo, up)).ok();
    let report = RunReport {
        scenario: scenario.origin.clone(),
        name: scenario.spec.name.clone(),
        verdict,
        reason: run.outcome.as_ref().err().map(ToString::to_string),
        ts,
        final_band: [lo, up],
        metrics,
        steps: run.stats.steps,
        provenance: scenario.provenance(),
        parameters: scenario.spec.clone(),
    };
    Ok(Measured { run, report })
}
