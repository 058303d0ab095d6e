//! One run of a study, reduced to a row as soon as it finishes: its outcome, the time it left
//! the funnel, its metrics and its error on the envelope's grid. The trajectory is dropped.

use super::design::RunPoint;
use super::envelope::Envelope;
use super::spec::Study;
use crate::scenario::ScenarioError;
use ppctl_sim::closed_loop::Outcome;
use ppctl_sim::metrics::{self, Metrics};
use serde::{Deserialize, Serialize};

/// How a run of a study ended: the run's [`Outcome`], or `error` for a run that could not
/// start (its values make the scenario invalid, or $e(0)$ lies outside the funnel).
pub fn outcome_name(outcome: Option<Outcome>) -> &'static str {
    outcome.map_or("error", Outcome::name)
}

/// What is kept of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Run index $i$.
    pub run: u64,
    /// The seed of its sensor noise.
    pub seed: u64,
    /// The axes' values, in the design's key order.
    pub values: Vec<toml::Value>,
    /// How it ended; `None` if it could not start.
    pub outcome: Option<Outcome>,
    /// Why it stopped early or could not start.
    pub reason: Option<String>,
    /// When the funnel was left, if it was.
    pub funnel_left_at: Option<f64>,
    /// When a run that did not reach its end stopped.
    pub ended_at: Option<f64>,
    /// For `stopped`: the stage whose funnel was left (1 = the tracking error).
    pub stage: Option<usize>,
    /// The dead-zone slope the plant has (`actuator.slope`), if its actuator has one.
    pub plant_slope: Option<f64>,
    /// The slope the controller assumes (`controller.slope`): the nominal scenario's, unless
    /// an axis names it.
    pub controller_slope: Option<f64>,
    /// The metrics of what was recorded (none for fewer than two samples).
    pub metrics: Option<Metrics>,
    /// Accepted integrator steps.
    pub steps: u64,
    /// $e$ on the envelope's grid (NaN after the run stopped), to add to the envelope.
    #[serde(with = "nan_as_null")]
    pub e_on_grid: Vec<f64>,
}

impl RunRecord {
    /// Whether the run reached its end with $e$ inside the funnel throughout (a law that does
    /// not need the funnel runs on after leaving it: complete, yet not kept).
    pub fn funnel_kept(&self) -> bool {
        self.outcome == Some(Outcome::Kept)
    }

    /// `kept`, `left`, `stopped`, `failed` or `error`.
    pub fn outcome_name(&self) -> &'static str {
        outcome_name(self.outcome)
    }
}

/// Runs `point` of `study` and reduces it; `grid` gives the envelope's times.
pub fn run_point(study: &Study, point: &RunPoint, grid: &Envelope) -> RunRecord {
    let mut record = RunRecord {
        run: point.index,
        seed: point.noise_seed,
        values: point.values.clone(),
        outcome: None,
        reason: None,
        funnel_left_at: None,
        ended_at: None,
        stage: None,
        plant_slope: None,
        controller_slope: None,
        metrics: None,
        steps: 0,
        e_on_grid: vec![f64::NAN; grid.t.len()],
    };
    let (scenario, mut built) = match study.scenario(point) {
        Ok(b) => b,
        Err(e) => {
            record.reason = Some(e.to_string());
            return record;
        }
    };
    record.plant_slope = scenario.spec.actuator.slope();
    record.controller_slope = Some(scenario.spec.controller.slope);
    let run = match built.run() {
        Ok(r) => r,
        Err(e) => {
            record.reason = Some(format!("the run could not start: {e}"));
            return record;
        }
    };
    let (band, ts) = (built.final_band(), built.settling_time());
    let verdict = run.verdict();
    record.metrics = metrics::judged(&run, &verdict, ts, band).ok();
    record.steps = run.stats.steps as u64;
    record.outcome = Some(verdict.outcome);
    record.funnel_left_at = verdict.funnel_left_at;
    record.ended_at = verdict.ended_at;
    record.stage = verdict.stage;
    if let Err(e) = &run.outcome {
        record.reason = Some(e.to_string());
    }
    if let Some(e) = run.trajectory.column("e") {
        record.e_on_grid = grid.on_grid(run.trajectory.t(), e);
    }
    record
}

/// The times of `study`'s envelope: its run's interval at `envelope_points`.
pub fn envelope_grid(study: &Study) -> Result<Envelope, ScenarioError> {
    // Run 0 itself may be an error row; the grid only needs the interval.
    let (_, built) = study
        .scenario(&study.design.point(0))
        .or_else(|_| study.nominal())?;
    let s = built.settings;
    Ok(Envelope::new(s.t0, s.t_end, study.envelope_points))
}

/// Every run of `study`, in parallel on the current rayon pool, by run index, each reduced as
/// [`run_point`] does and without its error on the grid: what a study's summary needs, with
/// no journal (`ppctl study` keeps one, to resume).
pub fn run_all(study: &Study) -> Result<Vec<RunRecord>, ScenarioError> {
    use rayon::prelude::*;
    let grid = envelope_grid(study)?;
    let mut records: Vec<RunRecord> = (0..study.design.total())
        .into_par_iter()
        .map(|i| {
            let mut r = run_point(study, &study.design.point(i), &grid);
            r.e_on_grid = Vec::new();
            r
        })
        .collect();
    records.sort_by_key(|r| r.run);
    Ok(records)
}

/// NaN written as `null` in JSON (which has no NaN), and read back as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let opt: Vec<Option<f64>> = v.iter().map(|&x| x.is_finite().then_some(x)).collect();
        opt.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let opt: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(opt.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}
