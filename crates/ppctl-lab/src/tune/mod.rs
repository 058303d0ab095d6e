//! Tuning: a scenario's keys chosen by the optimiser ([`search`](crate::search)) to minimise a
//! weighted sum of metrics under constraints.
//!
//! ```toml
//! scenario = "../scenarios/third-order-chain.toml"   # or: study = "../studies/x.toml"
//! [tune]
//! seed = 1
//! budget = 300                    # evaluations of a candidate
//! set = ["simulation.duration=10"]   # overrides of the scenario, as --set
//! # with a study: controller = "proposed" (one of its controller axis), samples = 20 (the
//! # first 20), aggregate = "mean", "worst" or { cvar = 0.2 }
//! objective = { iae = 1.0, control_total_variation = 0.001 }   # weighted metrics.json names
//! [tune.parameters]               # bounds default to the key's allowed range where finite
//! "controller.k" = { min = 0.5, max = 20.0, scale = "log" }    # an array: one dimension per entry
//! "controller.tau.0" = { min = 5.0, max = 200.0 }
//! [tune.constraints]
//! funnel_kept = true              # the default: the run kept its funnel
//! peak_abs_u = { max = 50.0 }     # any metric, max and/or min
//! ```
//!
//! A candidate is a point $u \in [0, 1]^d$ of the unit box; dimension $i$ maps to its key's value
//! linearly, $v = a + u(b - a)$, or logarithmically, $v = a (b/a)^u$ (`scale = "log"`, which
//! needs $0 < a$). Each candidate is the scenario with those values set, run as `ppctl run` runs
//! it ([`report::run`](crate::report::run)), and scored by [`evaluate`](evaluate::evaluate).
//!
//! **Over a study** (`study = …`), every candidate runs on the same samples of the study
//! (common random numbers), its objective aggregated over them ([`Aggregate`]); a constraint
//! holds only if it holds in every sample. A falsification over a study searches the supports of
//! the study's axes (`[falsify.vary]` entries replace or add boxes).
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the search's types ([`Tune`], [`Dimension`], [`Aggregate`]), a candidate's scenario, [`run`], [`best`] |
//! | `file.rs` | reading a tune or falsify file, and a search from a table ([`Tune::from_section`]) |
//! | [`of_scenario`] | `ppctl tune SCENARIO.toml`: the search a scenario gets as it stands |
//! | [`evaluate`](mod@evaluate) | one candidate run and scored |
//! | [`results`] | the evaluations table and the summary |
//! | [`comparison`] | `ppctl compare --tune`: every entry's search |

pub mod comparison;
pub mod evaluate;
mod file;
pub mod of_scenario;
pub mod results;

use crate::scenario::{Scenario, ScenarioError};
use crate::study::{RunPoint, Study};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use evaluate::{evaluate, Constraint, Evaluation, SampleRuns};

/// What a search runs on: a scenario's tree (with its overrides applied) or a study's.
#[derive(Debug, Clone)]
pub struct Searched {
    /// The scenario's tree, overrides applied; with a study, the tree of its searched
    /// controller ([`Study::tree_with`]).
    pub base: toml::Table,
    /// Where it came from, for messages.
    pub scenario_origin: String,
    /// The overrides applied to it, for the provenance.
    pub sets: Vec<String>,
    /// The study and its runs of the searched controller, if the file names a study.
    pub study: Option<(Study, Vec<RunPoint>)>,
}

/// How a dimension maps the unit interval to its key's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// $v = a + u(b - a)$.
    Linear,
    /// $v = a (b/a)^u$, for $0 < a < b$.
    Log,
}

/// What a search is for: the same search over a scenario's keys, with two goals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// `ppctl tune`: minimise the objective under the constraints (`[tune]`, its
    /// `parameters`).
    Tune,
    /// `ppctl falsify`: the adversary, minimising the smallest distance of $e$ to a bound
    /// (`min_funnel_distance`, at most 0 for a run that did not keep its funnel) over a box of
    /// uncertain keys (`[falsify]`, its `vary`), with no constraint.
    Falsify,
}

impl Mode {
    /// The file's section: `tune` or `falsify`.
    pub fn section(self) -> &'static str {
        match self {
            Mode::Tune => "tune",
            Mode::Falsify => "falsify",
        }
    }

    /// The section's table of searched keys: `parameters` or `vary`.
    pub fn keys(self) -> &'static str {
        match self {
            Mode::Tune => "parameters",
            Mode::Falsify => "vary",
        }
    }
}

/// One searched dimension: a number of the scenario, by its dotted path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dimension {
    /// The key path, with the entry's index for an array: `controller.k.0`.
    pub key: String,
    /// Lower bound $a$.
    pub min: f64,
    /// Upper bound $b$.
    pub max: f64,
    /// The map from the unit interval.
    pub scale: Scale,
}

impl Dimension {
    /// The value at $u \in [0, 1]$.
    pub fn value(&self, u: f64) -> f64 {
        match self.scale {
            Scale::Linear => self.min + u * (self.max - self.min),
            Scale::Log => self.min * (self.max / self.min).powf(u),
        }
    }

    /// The point $u \in [0, 1]$ of `value`, the inverse of [`value`](Self::value), clamped
    /// into the box (a value outside the bounds maps to the nearer end).
    pub fn unit(&self, value: f64) -> f64 {
        let u = match self.scale {
            Scale::Linear => (value - self.min) / (self.max - self.min),
            Scale::Log if value > 0.0 => (value / self.min).ln() / (self.max / self.min).ln(),
            Scale::Log => 0.0,
        };
        if u.is_nan() {
            0.5
        } else {
            u.clamp(0.0, 1.0)
        }
    }
}

/// Where a tuning starts: a point of the unit box and the values it stands for. A value given
/// inside its box is kept as given: the box's map back from its point may differ from it in the
/// last place, and the first candidate is the scenario as written.
#[derive(Debug, Clone, PartialEq)]
pub struct StartPoint {
    /// The point, in $[0, 1]^d$.
    pub point: Vec<f64>,
    /// The searched keys' values there, in the dimensions' order.
    pub values: Vec<f64>,
}

impl StartPoint {
    /// The centre of the box of `dimensions`.
    pub fn centre(dimensions: &[Dimension]) -> Self {
        Self {
            point: vec![0.5; dimensions.len()],
            values: dimensions.iter().map(|d| d.value(0.5)).collect(),
        }
    }
}

/// The start at the values in `tree` (a resolved scenario) of `dimensions`, each clamped into
/// its box (the centre where the tree has no number there): `controller.k.0` is entry 0 of the
/// array `controller.k`. `given` (a `[tune] start` table) replaces the tree's values it names,
/// by the dimension's key or its array's.
pub fn point_of(dimensions: &[Dimension], tree: &toml::Table, given: &toml::Table) -> StartPoint {
    let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
    let lookup = |table: &toml::Table, key: &str| -> Option<f64> {
        let flat = |path: &str| {
            table
                .get(path)
                .or_else(|| crate::scenario::key::at(table, path))
        };
        match key.rsplit_once('.') {
            Some((array, i)) if i.parse::<usize>().is_ok() => flat(key)
                .and_then(number)
                .or_else(|| flat(array)?.get(i.parse::<usize>().ok()?).and_then(number)),
            _ => flat(key).and_then(number),
        }
    };
    let (point, values) = dimensions
        .iter()
        .map(|d| {
            let v = lookup(given, &d.key).or_else(|| lookup(tree, &d.key));
            let u = v.map_or(0.5, |v| d.unit(v));
            match v {
                Some(v) if (d.min..=d.max).contains(&v) => (u, v),
                _ => (u, d.value(u)),
            }
        })
        .unzip();
    StartPoint { point, values }
}

/// How a candidate's objective over a study's samples $J_1, \dots, J_n$ becomes one number.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Aggregate {
    /// $\frac1n \sum_s J_s$ (`"mean"`, the default).
    Mean,
    /// $\max_s J_s$ (`"worst"`).
    Worst,
    /// The mean of the $\lceil \alpha n \rceil$ largest $J_s$ (`{ cvar = α }`, $0 < α \le 1$):
    /// the conditional value at risk, between the mean ($α = 1$) and the worst (small $α$).
    Cvar(f64),
}

impl Aggregate {
    /// The aggregate of `j` (at least one value; reordered).
    pub fn of(self, j: &mut [f64]) -> f64 {
        j.sort_by(|a, b| b.total_cmp(a));
        let take = match self {
            Aggregate::Mean => j.len(),
            Aggregate::Worst => 1,
            Aggregate::Cvar(alpha) => ((alpha * j.len() as f64).ceil() as usize).clamp(1, j.len()),
        };
        j[..take].iter().sum::<f64>() / take as f64
    }

    /// As the file writes it: `mean`, `worst`, `cvar 0.2`.
    pub fn name(self) -> String {
        match self {
            Aggregate::Mean => "mean".into(),
            Aggregate::Worst => "worst".into(),
            Aggregate::Cvar(a) => format!("cvar {a}"),
        }
    }
}

/// The samples every candidate of a tuning runs on, when the file names a study (`study = …`):
/// the same samples for every candidate (common random numbers).
#[derive(Debug, Clone)]
pub struct Samples {
    /// The study file, for messages.
    pub origin: String,
    /// The study.
    pub study: Study,
    /// The runs of the study a candidate runs: of the searched controller, the first
    /// `[tune] samples`.
    pub points: Vec<RunPoint>,
    /// How the objective over them becomes one number.
    pub aggregate: Aggregate,
}

/// A tuning problem, read and checked.
#[derive(Debug, Clone)]
pub struct Tune {
    /// Tuning or falsification.
    pub mode: Mode,
    /// The tune (or falsify) file, for messages.
    pub origin: String,
    /// The scenario's file, for messages.
    pub scenario_origin: String,
    /// The scenario's tree, with the command line's `--set` applied (with a study: the
    /// study's scenario with its overrides and the searched controller's table): what a
    /// candidate's values are set on, and `best.toml` written from.
    pub base: toml::Table,
    /// The overrides applied to it.
    pub sets: Vec<String>,
    /// Seed of the optimiser.
    pub seed: u64,
    /// Evaluations of a candidate.
    pub budget: usize,
    /// The optimiser's starting points at least ([`search`](crate::search)): 1 for a tuning,
    /// `[falsify] starts` (4) for a falsification.
    pub starts: usize,
    /// Weight of each metric in the objective, by its `metrics.json` name.
    pub objective: BTreeMap<String, f64>,
    /// The searched dimensions, in the file's order (an array's entries in order).
    pub dimensions: Vec<Dimension>,
    /// The constraints a candidate must meet to be feasible.
    pub constraints: Vec<Constraint>,
    /// A tuning over a study's samples; `None` for one scenario.
    pub samples: Option<Samples>,
    /// The study file, when the search file names one (`study = …`).
    pub study: Option<String>,
    /// Where a tuning starts (`[tune] start`, the scenario's own values by default): the first
    /// candidate, evaluated before the optimiser asks for any, so that the search never
    /// reports worse than what it was given, and the first mean of its local runs
    /// ([`search::Start`](crate::search::Start)). `None` (a falsification): BIPOP restarts
    /// from random means.
    pub start: Option<StartPoint>,
    /// The first step size of the local runs, in units of the box's side (`[tune] step`).
    pub step: f64,
}

impl Tune {
    /// The searched keys' values at candidate `point`: the start's values as given at the
    /// start, else each dimension's map of its coordinate.
    pub fn values_of(&self, point: &[f64]) -> Vec<f64> {
        match &self.start {
            Some(s) if s.point == point => s.values.clone(),
            _ => self
                .dimensions
                .iter()
                .zip(point)
                .map(|(d, &u)| d.value(u))
                .collect(),
        }
    }

    /// The `key=value` overrides of candidate `point`.
    pub fn sets_of(&self, point: &[f64]) -> Vec<String> {
        self.dimensions
            .iter()
            .zip(self.values_of(point))
            .map(|(d, v)| format!("{}={v}", d.key))
            .collect()
    }

    /// The scenario of candidate `point`.
    pub fn scenario(&self, point: &[f64]) -> Result<Scenario, ScenarioError> {
        let mut sets = self.sets.clone();
        let own = self.sets_of(point);
        let mut tree = self.base.clone();
        crate::scenario::apply_sets(&mut tree, &own).map_err(|problems| {
            ScenarioError::Invalid {
                file: self.scenario_origin.clone(),
                problems,
            }
        })?;
        sets.extend(own);
        Ok(Scenario::from_tree(tree, &self.scenario_origin)?.with_overrides(&sets))
    }

    /// The scenario's tree with candidate `point`'s values in place: what `best.toml` holds.
    pub fn tree_of(&self, point: &[f64]) -> Result<toml::Table, ScenarioError> {
        let mut tree = self.base.clone();
        crate::scenario::apply_sets(&mut tree, &self.sets_of(point)).map_err(|problems| {
            ScenarioError::Invalid {
                file: self.scenario_origin.clone(),
                problems,
            }
        })?;
        Ok(tree)
    }
}

/// Every evaluation of a tuning, in the order the optimiser asked for them.
pub type Evaluations = Vec<crate::search::Evaluated<Evaluation>>;

/// Runs the tuning on the current rayon pool; `known` are candidates evaluated before (a
/// resume: their unit-box points and evaluations), which are not run again. `done` is called
/// with each new evaluation as it finishes (to journal it, to count it), from any thread.
pub fn run(
    tune: &Tune,
    known: Vec<(Vec<f64>, Evaluation)>,
    done: &(dyn Fn(&[f64], &Evaluation) + Sync),
) -> Evaluations {
    run_until(tune, known, done, &ppctl_sim::Stop::never())
}

/// As [`run`], every run ending early once `stop` asks (a server's time limit): the search then
/// finishes at once on candidates scored as the runs they got to be, which the caller, who set
/// the stop, does not report as found.
pub fn run_until(
    tune: &Tune,
    known: Vec<(Vec<f64>, Evaluation)>,
    done: &(dyn Fn(&[f64], &Evaluation) + Sync),
    stop: &ppctl_sim::Stop,
) -> Evaluations {
    let mut known: Vec<(Vec<f64>, Evaluation, f64)> = known
        .into_iter()
        .map(|(point, e)| {
            let key = e.key(tune.mode);
            (point, e, key)
        })
        .collect();
    let mut first = None;
    let mut budget = tune.budget;
    if let Some(start) = tune.start.as_ref().map(|s| &s.point) {
        let value = match known.iter().find(|(p, _, _)| p == start) {
            Some((_, e, _)) => e.clone(),
            None => {
                let e = evaluate::evaluate_until(tune, start, stop);
                done(start, &e);
                known.push((start.clone(), e.clone(), e.key(tune.mode)));
                e
            }
        };
        first = Some(crate::search::Evaluated {
            point: start.clone(),
            key: value.key(tune.mode),
            value,
        });
        budget -= 1;
    }
    let rest = if budget == 0 {
        Vec::new()
    } else {
        let start = tune.start.as_ref().map(|s| crate::search::Start {
            point: s.point.clone(),
            step: tune.step,
            feasible_below: evaluate::INFEASIBLE,
        });
        crate::search::minimise(
            tune.dimensions.len(),
            budget,
            tune.seed,
            tune.starts,
            start.as_ref(),
            known,
            |u| {
                let e = evaluate::evaluate_until(tune, u, stop);
                done(u, &e);
                let key = e.key(tune.mode);
                (e, key)
            },
        )
    };
    first.into_iter().chain(rest).collect()
}

/// The best evaluation: the one of the smallest key the optimiser was given (a tuning's
/// feasible one with the smallest objective, else the least violating; a falsification's
/// earliest violation, else the smallest distance to a bound); the first in order on a tie.
pub fn best(evaluations: &Evaluations) -> Option<&crate::search::Evaluated<Evaluation>> {
    evaluations
        .iter()
        .reduce(|a, b| if b.key < a.key { b } else { a })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dimension_maps_the_unit_interval_onto_its_bounds() {
        let lin = Dimension {
            key: "k".into(),
            min: 2.0,
            max: 6.0,
            scale: Scale::Linear,
        };
        assert_eq!(
            (lin.value(0.0), lin.value(0.5), lin.value(1.0)),
            (2.0, 4.0, 6.0)
        );
        let log = Dimension {
            scale: Scale::Log,
            min: 1.0,
            max: 100.0,
            ..lin
        };
        assert!((log.value(0.5) - 10.0).abs() < 1e-12);
        assert_eq!((log.value(0.0), log.value(1.0)), (1.0, 100.0));
    }

    fn scored(feasible: bool, objective: Option<f64>, violation: f64) -> Evaluation {
        Evaluation {
            values: Vec::new(),
            verdict: None,
            objective,
            constraints: Vec::new(),
            violation,
            shortfall: 0.0,
            feasible,
            reason: None,
            metrics: None,
            samples: None,
        }
    }

    #[test]
    fn every_feasible_candidate_ranks_before_every_infeasible_one() {
        let keys = [
            scored(true, Some(-5.0), 0.0).key(Mode::Tune),
            scored(true, Some(0.0), 0.0).key(Mode::Tune),
            scored(true, Some(1e300), 0.0).key(Mode::Tune),
            scored(false, Some(-1e300), 0.0).key(Mode::Tune),
            scored(false, Some(0.0), 0.5).key(Mode::Tune),
            scored(false, Some(0.0), 1e300).key(Mode::Tune),
            scored(false, None, f64::MAX).key(Mode::Tune),
        ];
        assert!(keys.windows(2).all(|w| w[0] < w[1]), "{keys:?}");
        let evals: Evaluations = [
            scored(false, Some(0.0), 0.2),
            scored(true, Some(3.0), 0.0),
            scored(true, Some(2.0), 0.0),
        ]
        .into_iter()
        .map(|value| crate::search::Evaluated {
            point: Vec::new(),
            key: value.key(Mode::Tune),
            value,
        })
        .collect();
        assert_eq!(best(&evals).unwrap().value.objective, Some(2.0));
        let infeasible: Evaluations = evals[..1].to_vec();
        assert_eq!(best(&infeasible).unwrap().value.violation, 0.2);
    }
}
