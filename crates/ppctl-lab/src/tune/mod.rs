//! Tuning: a scenario's keys chosen by the optimiser ([`search`](crate::search)) to minimise a
//! weighted sum of metrics under constraints.
//!
//! ```toml
//! scenario = "../scenarios/third-order-chain.toml"
//! [tune]
//! seed = 1
//! budget = 300                    # evaluations of a candidate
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

pub mod evaluate;
pub mod results;

use crate::scenario::keys::of_scenario;
use crate::scenario::{parse_tree, Problem, Scenario, ScenarioError};
use ppctl_sim::metrics::Metrics;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use evaluate::{evaluate, Constraint, Evaluation};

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
    /// The scenario's tree, with the command line's `--set` applied.
    pub base: toml::Table,
    /// The overrides applied to it.
    pub sets: Vec<String>,
    /// Seed of the optimiser.
    pub seed: u64,
    /// Evaluations of a candidate.
    pub budget: usize,
    /// Weight of each metric in the objective, by its `metrics.json` name.
    pub objective: BTreeMap<String, f64>,
    /// The searched dimensions, in the file's order (an array's entries in order).
    pub dimensions: Vec<Dimension>,
    /// The constraints a candidate must meet to be feasible.
    pub constraints: Vec<Constraint>,
}

/// Defaults of `[tune]`.
const SEED: u64 = 1;
const BUDGET: usize = 200;

impl Tune {
    /// Reads the tune file at `path`; `sets` override the scenario's keys and `budget` the
    /// file's `tune.budget`.
    pub fn load(
        mode: Mode,
        path: &Path,
        sets: &[String],
        budget: Option<usize>,
    ) -> Result<Self, ScenarioError> {
        let (text, origin) = crate::scenario::read_text(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(mode, &text, &origin, &dir, sets, budget)
    }

    /// As [`load`](Self::load), from text; `dir` is where a relative scenario path starts.
    pub fn parse(
        mode: Mode,
        text: &str,
        origin: &str,
        dir: &Path,
        sets: &[String],
        budget: Option<usize>,
    ) -> Result<Self, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        };
        let mut file = parse_tree(text, origin)?;
        let mut problems = Vec::new();
        let problem = |key: &str, value: String, message: &str| Problem {
            key: key.into(),
            value,
            message: message.into(),
        };
        let Some(toml::Value::String(path)) = file.remove("scenario") else {
            return Err(invalid(vec![Problem {
                key: "scenario".into(),
                value: String::new(),
                message: "names the scenario to tune: scenario = \"path/to/scenario.toml\"".into(),
            }]));
        };
        let section = mode.section();
        let tune = match file.remove(section) {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(other) => {
                return Err(invalid(vec![Problem {
                    key: section.into(),
                    value: other.to_string(),
                    message: format!("must be a table: [{section}]"),
                }]))
            }
        };
        for key in file.keys() {
            problems.push(problem(
                key,
                String::new(),
                &format!("is not a key of this file (scenario, [{section}])"),
            ));
        }
        let scenario_path: PathBuf = dir.join(&path);
        let (scenario_text, scenario_origin) = crate::scenario::read_text(&scenario_path)?;
        let base = parse_tree(&scenario_text, &scenario_origin)?;
        // The scenario with the overrides must be valid before anything is searched.
        let nominal = Scenario::from_tree_with_sets(base.clone(), &scenario_origin, sets)?;
        let mut base = base;
        crate::scenario::apply_sets(&mut base, sets).map_err(invalid)?;

        let seed = match tune.get("seed") {
            None => SEED,
            Some(toml::Value::Integer(i)) if *i >= 0 => *i as u64,
            Some(v) => {
                problems.push(problem(
                    &format!("{section}.seed"),
                    v.to_string(),
                    "must be an integer >= 0",
                ));
                SEED
            }
        };
        let budget = match (budget, tune.get("budget")) {
            (Some(b), _) => b,
            (None, None) => BUDGET,
            (None, Some(toml::Value::Integer(i))) if *i >= 1 => *i as usize,
            (None, Some(v)) => {
                problems.push(problem(
                    &format!("{section}.budget"),
                    v.to_string(),
                    "must be an integer >= 1",
                ));
                BUDGET
            }
        };
        if budget == 0 {
            problems.push(problem("--budget", "0".into(), "must be at least 1"));
        }
        let metric_names = Metrics::NAMES.join(", ");
        let is_metric = |m: &str| Metrics::NAMES.contains(&m);
        let mut objective = BTreeMap::new();
        match tune.get("objective") {
            _ if mode == Mode::Falsify => {
                objective.insert("min_funnel_distance".to_string(), 1.0);
            }
            None => {
                objective.insert("iae".to_string(), 1.0);
            }
            Some(toml::Value::Table(t)) if !t.is_empty() => {
                for (m, w) in t {
                    let key = format!("{section}.objective.{m}");
                    match w.as_float().or(w.as_integer().map(|i| i as f64)) {
                        _ if !is_metric(m) => problems.push(problem(
                            &key,
                            w.to_string(),
                            &format!("is not a metric; one of: {metric_names}"),
                        )),
                        Some(w) if w.is_finite() => {
                            objective.insert(m.clone(), w);
                        }
                        _ => problems.push(problem(
                            &key,
                            w.to_string(),
                            "the weight must be a finite number",
                        )),
                    }
                }
            }
            Some(v) => problems.push(problem(
                &format!("{section}.objective"),
                v.to_string(),
                "must be a table of weights by metric: { iae = 1.0, peak_abs_u = 0.01 }",
            )),
        }
        let resolved = nominal.resolved_tree();
        let rows = of_scenario(&resolved);
        let mut dimensions = Vec::new();
        let keys_at = format!("{section}.{}", mode.keys());
        if let Some(params) = tune.get(mode.keys()) {
            let Some(params) = params.as_table() else {
                return Err(invalid(vec![Problem {
                    key: keys_at,
                    value: params.to_string(),
                    message: "must be a table of \"key\" = { min, max }".into(),
                }]));
            };
            for (key, bounds) in params {
                match dimensions_of(&keys_at, key, bounds, &resolved, &rows) {
                    Ok(mut d) => dimensions.append(&mut d),
                    Err(p) => problems.push(p),
                }
            }
        }
        if dimensions.is_empty() && problems.is_empty() {
            problems.push(problem(
                &keys_at,
                "{}".into(),
                &format!(
                    "names no key to search: [{keys_at}] \"controller.k\" = {{ min = 1.0, max = 10.0 }}"
                ),
            ));
        }
        let constraints = match mode {
            Mode::Falsify => Vec::new(),
            Mode::Tune => match evaluate::constraints(tune.get("constraints")) {
                Ok(c) => c,
                Err(mut p) => {
                    problems.append(&mut p);
                    Vec::new()
                }
            },
        };
        let allowed: &[&str] = match mode {
            Mode::Tune => &["seed", "budget", "objective", "parameters", "constraints"],
            Mode::Falsify => &["seed", "budget", "vary"],
        };
        for key in tune.keys() {
            if !allowed.contains(&key.as_str()) {
                problems.push(problem(
                    &format!("{section}.{key}"),
                    String::new(),
                    &format!("is not a key of [{section}] ({})", allowed.join(", ")),
                ));
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let tune = Self {
            mode,
            origin: origin.to_string(),
            scenario_origin,
            base,
            sets: sets.to_vec(),
            seed,
            budget,
            objective,
            dimensions,
            constraints,
        };
        // Every dimension at both ends must give a valid scenario: a bound outside what the key
        // allows is found here, with the key named, before any run.
        for u in [0.0, 1.0] {
            let point = vec![u; tune.dimensions.len()];
            tune.scenario(&point)?.build()?;
        }
        Ok(tune)
    }

    /// The `key=value` overrides of candidate `point`.
    pub fn sets_of(&self, point: &[f64]) -> Vec<String> {
        self.dimensions
            .iter()
            .zip(point)
            .map(|(d, &u)| format!("{}={}", d.key, d.value(u)))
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

/// The dimensions of entry `key = bounds` of the table `table` (`tune.parameters`,
/// `falsify.vary`): one, or one per entry of an array; bounds from the entry, else the key's
/// allowed range.
fn dimensions_of(
    table: &str,
    key: &str,
    bounds: &toml::Value,
    resolved: &toml::Table,
    rows: &[crate::scenario::keys::KeyRow],
) -> Result<Vec<Dimension>, Problem> {
    let at = format!("{table}.\"{key}\"");
    let fail = |value: String, message: String| Problem {
        key: at.clone(),
        value,
        message,
    };
    let Some(b) = bounds.as_table() else {
        return Err(fail(
            bounds.to_string(),
            "must be a table: { min = …, max = …, scale = \"linear\" or \"log\" }".into(),
        ));
    };
    for k in b.keys() {
        if !["min", "max", "scale"].contains(&k.as_str()) {
            return Err(fail(
                k.clone(),
                "is not a bound's key (min, max, scale)".into(),
            ));
        }
    }
    // The key's row in the key table: its path without an entry index.
    let (table_key, index) = match key.rsplit_once('.') {
        Some((head, i)) if i.parse::<usize>().is_ok() => (head, i.parse::<usize>().ok()),
        _ => (key, None),
    };
    let value = crate::scenario::key::at(resolved, table_key);
    // A key of a table the scenario does not have (`sampled.rate` of a continuous one) is
    // searched too, where the table of every key knows it as a number: setting it adds it.
    let every = crate::scenario::keys::every_key();
    let absent_number = every
        .iter()
        .find(|r| value.is_none() && index.is_none() && r.key == table_key && r.ty == "number");
    let row = rows.iter().find(|r| r.key == table_key).or(absent_number);
    let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
    let entries: Vec<String> = match (value, index) {
        (None, _) if absent_number.is_some() => vec![key.to_string()],
        (None, _) => {
            let names: Vec<&str> = rows.iter().map(|r| r.key.as_str()).collect();
            let hint = crate::scenario::nearest(table_key, names)
                .map_or(String::new(), |n| format!(" (did you mean `{n}`?)"));
            return Err(fail(
                key.into(),
                format!("is not a key of the scenario{hint}; `ppctl keys SCENARIO` lists them"),
            ));
        }
        (Some(toml::Value::Array(a)), None) if a.iter().all(|v| number(v).is_some()) => {
            (0..a.len()).map(|i| format!("{key}.{i}")).collect()
        }
        (Some(toml::Value::Array(a)), Some(i)) if a.get(i).and_then(number).is_some() => {
            vec![key.to_string()]
        }
        (Some(v), None) if number(v).is_some() => vec![key.to_string()],
        (Some(v), _) => return Err(fail(
            v.to_string(),
            "is not a number (or an array of numbers, or an entry of one): only numbers are tuned"
                .into(),
        )),
    };
    let bound = |name: &str, from_range: Option<f64>| -> Result<f64, Problem> {
        match b.get(name) {
            Some(v) => number(v)
                .filter(|x| x.is_finite())
                .ok_or_else(|| fail(v.to_string(), format!("`{name}` must be a finite number"))),
            None => from_range.filter(|x| x.is_finite()).ok_or_else(|| {
                fail(
                    String::new(),
                    format!("needs `{name}`: the key's allowed range has no finite {name}"),
                )
            }),
        }
    };
    let min = bound("min", row.and_then(|r| r.min))?;
    let max = bound("max", row.and_then(|r| r.max))?;
    let scale = match b.get("scale").map(|v| v.as_str()) {
        None | Some(Some("linear")) => Scale::Linear,
        Some(Some("log")) => Scale::Log,
        Some(_) => {
            return Err(fail(
                b["scale"].to_string(),
                "`scale` must be \"linear\" or \"log\"".into(),
            ))
        }
    };
    if !(min < max) {
        return Err(fail(
            format!("min = {min}, max = {max}"),
            "needs min < max".into(),
        ));
    }
    if scale == Scale::Log && min <= 0.0 {
        return Err(fail(
            format!("min = {min}"),
            "a log scale needs min > 0 (it cannot pass through 0)".into(),
        ));
    }
    Ok(entries
        .into_iter()
        .map(|key| Dimension {
            key,
            min,
            max,
            scale,
        })
        .collect())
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
    let known = known
        .into_iter()
        .map(|(point, e)| {
            let key = e.key();
            (point, e, key)
        })
        .collect();
    crate::search::minimise(tune.dimensions.len(), tune.budget, tune.seed, known, |u| {
        let e = evaluate(tune, u);
        done(u, &e);
        let key = e.key();
        (e, key)
    })
}

/// The best evaluation: the feasible one with the smallest objective, else (nothing feasible)
/// the one with the smallest total violation; the first in order on a tie.
pub fn best(evaluations: &Evaluations) -> Option<&crate::search::Evaluated<Evaluation>> {
    let feasible = evaluations
        .iter()
        .filter(|e| e.value.feasible && e.value.objective.is_some());
    let least = |a: &&crate::search::Evaluated<Evaluation>,
                 b: &&crate::search::Evaluated<Evaluation>,
                 f: fn(&Evaluation) -> f64| f(&a.value).total_cmp(&f(&b.value));
    feasible
        .min_by(|a, b| least(a, b, |v| v.objective.unwrap_or(f64::INFINITY)))
        .or_else(|| {
            evaluations
                .iter()
                .min_by(|a, b| least(a, b, |v| v.violation))
        })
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
            feasible,
            reason: None,
            metrics: None,
        }
    }

    #[test]
    fn every_feasible_candidate_ranks_before_every_infeasible_one() {
        let keys = [
            scored(true, Some(-5.0), 0.0).key(),
            scored(true, Some(0.0), 0.0).key(),
            scored(true, Some(1e300), 0.0).key(),
            scored(false, Some(-1e300), 0.0).key(),
            scored(false, Some(0.0), 0.5).key(),
            scored(false, Some(0.0), 1e300).key(),
            scored(false, None, f64::MAX).key(),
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
            key: value.key(),
            value,
        })
        .collect();
        assert_eq!(best(&evals).unwrap().value.objective, Some(2.0));
        let infeasible: Evaluations = evals[..1].to_vec();
        assert_eq!(best(&infeasible).unwrap().value.violation, 0.2);
    }
}
