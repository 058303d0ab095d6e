//! Reading a tune or falsify file (`Tune::load`, `Tune::parse`) and a search from a table
//! (`Tune::from_section`, which `ppctl compare --tune` builds in memory): every key checked,
//! the key named, before any run.

use super::{evaluate, Aggregate, Dimension, Mode, Samples, Scale, Searched, Tune};
use crate::controller_table::{nominal, table_for};
use crate::scenario::controllers::find;
use crate::scenario::keys::of_scenario;
use crate::scenario::{parse_tree, Problem, Scenario, ScenarioError};
use crate::study::axis::{Axis, Distribution};
use crate::study::spec::CONTROLLER_AXIS;
use crate::study::{RunPoint, Study};
use ppctl_sim::metrics::Metrics;
use std::collections::BTreeMap;
use std::path::Path;

/// Defaults of `[tune]`.
const SEED: u64 = 1;
const BUDGET: usize = 200;
const FALSIFY_STARTS: usize = 4;
/// `[tune] step`: the local runs' first step, in units of the box's side.
const STEP: f64 = 0.3;

/// What a tune file searches on: `scenario = …` or `study = …`.
enum Source {
    Scenario(String),
    Study(String),
}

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
        if mode == Mode::Tune && super::of_scenario::is_scenario(&file) {
            crate::scenario::anchor_paths(&mut file, dir);
            return super::of_scenario::tune_of_scenario(file, origin, sets, budget);
        }
        let mut problems = Vec::new();
        let problem = |key: &str, value: String, message: &str| Problem {
            key: key.into(),
            value,
            message: message.into(),
        };
        let source = match (file.remove("scenario"), file.remove("study")) {
            (Some(toml::Value::String(p)), None) => Source::Scenario(p),
            (None, Some(toml::Value::String(p))) => Source::Study(p),
            (scenario, study) => {
                return Err(invalid(vec![Problem {
                    key: if study.is_some() { "study" } else { "scenario" }.into(),
                    value: scenario.or(study).map_or(String::new(), |v| v.to_string()),
                    message: "names what to search, one of: scenario = \"path/to/scenario.toml\" \
                              or study = \"path/to/study.toml\" (its samples)"
                        .into(),
                }]))
            }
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
                &format!("is not a key of this file (scenario or study, [{section}])"),
            ));
        }
        // `set` of the section, then the command line's: overrides of every candidate's scenario.
        let sets: Vec<String> = match tune.get("set") {
            None => sets.to_vec(),
            Some(toml::Value::Array(a)) if a.iter().all(toml::Value::is_str) => a
                .iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .chain(sets.iter().cloned())
                .collect(),
            Some(v) => {
                return Err(invalid(vec![problem(
                    &format!("{section}.set"),
                    v.to_string(),
                    "must be a list of \"key=value\" overrides, as --set takes them",
                )]))
            }
        };
        let sets = &sets[..];
        let (base, scenario_origin, base_sets, study) = match source {
            Source::Scenario(path) => {
                let scenario_path = dir.join(&path);
                let (scenario_text, scenario_origin) = crate::scenario::read_text(&scenario_path)?;
                let mut base = parse_tree(&scenario_text, &scenario_origin)?;
                crate::scenario::anchor_paths(
                    &mut base,
                    scenario_path.parent().unwrap_or(Path::new("")),
                );
                // The scenario with the overrides must be valid before anything is searched.
                Scenario::from_tree_with_sets(base.clone(), &scenario_origin, sets)?;
                crate::scenario::apply_sets(&mut base, sets).map_err(invalid)?;
                if mode == Mode::Falsify {
                    pin_nominal(&mut base).map_err(|problems| ScenarioError::Invalid {
                        file: scenario_origin.clone(),
                        problems,
                    })?;
                }
                (base, scenario_origin, sets.to_vec(), None)
            }
            Source::Study(path) => {
                let study = Study::load(&dir.join(&path), sets)?;
                let pick = match searched_controller(&study, tune.get("controller"), section) {
                    Ok(p) => p,
                    Err(p) => return Err(invalid(vec![p])),
                };
                let pairs: Vec<(&str, &toml::Value)> =
                    pick.iter().map(|v| (CONTROLLER_AXIS, v)).collect();
                let base = study.tree_with(&pairs, None)?;
                let points: Vec<RunPoint> = (0..study.design.total())
                    .map(|i| study.design.point(i))
                    .filter(|p| {
                        pairs.iter().all(|(k, v)| {
                            study
                                .design
                                .axes
                                .iter()
                                .position(|(key, _)| key == k)
                                .is_some_and(|i| p.values[i] == **v)
                        })
                    })
                    .collect();
                (
                    base,
                    study.scenario_origin.clone(),
                    study.sets.clone(),
                    Some((study, points)),
                )
            }
        };
        Self::from_section(
            mode,
            origin,
            &tune,
            Searched {
                base,
                scenario_origin,
                sets: base_sets,
                study,
            },
            budget,
            problems,
        )
    }

    /// The search of section `tune` (`[tune]` or `[falsify]`, as a file would hold it) over
    /// `searched`; `budget` replaces the section's, `problems` are those found before.
    pub fn from_section(
        mode: Mode,
        origin: &str,
        tune: &toml::Table,
        searched: Searched,
        budget: Option<usize>,
        mut problems: Vec<Problem>,
    ) -> Result<Self, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        };
        let section = mode.section();
        let count = |key: &str, default: usize, least: usize| match tune.get(key) {
            None => Ok(default),
            Some(toml::Value::Integer(i)) if *i >= least as i64 => Ok(*i as usize),
            Some(v) => Err(problem(
                &format!("{section}.{key}"),
                v.to_string(),
                &format!("must be an integer >= {least}"),
            )),
        };
        let Searched {
            base,
            scenario_origin,
            sets: base_sets,
            study,
        } = searched;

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
        let budget = match (budget, count("budget", BUDGET, 1)) {
            (Some(b), _) => b,
            (None, Ok(b)) => b,
            (None, Err(p)) => {
                problems.push(p);
                BUDGET
            }
        };
        if budget == 0 {
            problems.push(problem("--budget", "0".into(), "must be at least 1"));
        }
        let starts = match mode {
            Mode::Tune => 1,
            Mode::Falsify => count("starts", FALSIFY_STARTS, 1).unwrap_or_else(|p| {
                problems.push(p);
                FALSIFY_STARTS
            }),
        };
        let objective = objective_of(mode, tune, &mut problems);
        let nominal = Scenario::from_tree(base.clone(), &scenario_origin)?;
        let resolved = nominal.resolved_tree();
        let rows = of_scenario(&resolved);
        let mut dimensions = Vec::new();
        let keys_at = format!("{section}.{}", mode.keys());
        if let (Mode::Falsify, Some((study, _))) = (mode, &study) {
            // The box of the study's axes: the supports of its distributions and grids.
            for (key, axis) in study
                .design
                .axes
                .iter()
                .filter(|(k, _)| k != CONTROLLER_AXIS)
            {
                let given = tune
                    .get(mode.keys())
                    .and_then(toml::Value::as_table)
                    .is_some_and(|t| t.contains_key(key));
                match support(key, axis) {
                    Ok(Some(d)) => dimensions.push(d),
                    Ok(None) => {}
                    Err(_) if given => {}
                    Err(p) => problems.push(p),
                }
            }
        }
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
                    Ok(d) => {
                        // An entry replaces the box a study's axis gave the same key.
                        dimensions.retain(|old: &Dimension| !d.iter().any(|n| n.key == old.key));
                        dimensions.extend(d);
                    }
                    Err(p) => problems.push(p),
                }
            }
        }
        if let (Mode::Tune, Some((study, _))) = (mode, &study) {
            for d in &dimensions {
                // The controller axis sets a table before the overrides; any other axis after.
                let axis = study.design.axes.iter().find(|(k, _)| {
                    k != CONTROLLER_AXIS
                        && (*k == d.key
                            || d.key
                                .strip_prefix(k.as_str())
                                .is_some_and(|r| r.starts_with('.')))
                });
                if let Some((k, _)) = axis {
                    problems.push(problem(
                        &format!("{keys_at}.\"{}\"", d.key),
                        String::new(),
                        &format!(
                            "is an axis of the study (study.vary.\"{k}\"), which sets it in every \
                             sample: tune another key, or remove the axis"
                        ),
                    ));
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
        let start = start_of(mode, tune, &dimensions, &resolved, &mut problems);
        let step = step_of(section, tune, &mut problems);
        let study_origin = study.as_ref().map(|(s, _)| s.origin.clone());
        let samples = match (mode, study) {
            (Mode::Tune, Some((study, mut points))) => {
                match count("samples", points.len(), 1) {
                    Ok(n) => points.truncate(n),
                    Err(p) => problems.push(p),
                }
                let aggregate = aggregate_of(tune.get("aggregate")).unwrap_or_else(|p| {
                    problems.push(p);
                    Aggregate::Mean
                });
                Some(Samples {
                    origin: study.origin.clone(),
                    study,
                    points,
                    aggregate,
                })
            }
            _ => None,
        };
        unknown_keys(
            mode,
            tune,
            samples.is_some(),
            study_origin.is_some(),
            &mut problems,
        );
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let tune = Self {
            mode,
            origin: origin.to_string(),
            scenario_origin,
            base,
            sets: base_sets,
            seed,
            budget,
            starts,
            objective,
            dimensions,
            constraints,
            samples,
            study: study_origin,
            start,
            step,
        };
        // Every dimension at both ends must give a valid scenario: a bound outside what the key
        // allows is found here, with the key named, before any run.
        for u in [0.0, 1.0] {
            let point = vec![u; tune.dimensions.len()];
            tune.scenario(&point)?.build()?;
        }
        Ok(tune)
    }
}

/// `[tune] objective`: the weights by metric (IAE alone by default); a falsification's is the
/// funnel's distance, whatever the file says.
fn objective_of(
    mode: Mode,
    tune: &toml::Table,
    problems: &mut Vec<Problem>,
) -> BTreeMap<String, f64> {
    let metric_names = Metrics::NAMES.join(", ");
    let is_metric = |m: &str| Metrics::NAMES.contains(&m);
    let section = mode.section();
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
    objective
}

/// `[tune] start`: where a tuning begins (the scenario's values, the box's centre, or values
/// given by key); a falsification has none.
fn start_of(
    mode: Mode,
    tune: &toml::Table,
    dimensions: &[Dimension],
    resolved: &toml::Table,
    problems: &mut Vec<Problem>,
) -> Option<super::StartPoint> {
    let section = mode.section();
    match (mode, tune.get("start")) {
        (Mode::Falsify, _) => None,
        (Mode::Tune, None) => Some(super::point_of(dimensions, resolved, &toml::Table::new())),
        (Mode::Tune, Some(toml::Value::String(s))) if s == "scenario" => {
            Some(super::point_of(dimensions, resolved, &toml::Table::new()))
        }
        (Mode::Tune, Some(toml::Value::String(s))) if s == "centre" => {
            Some(super::StartPoint::centre(dimensions))
        }
        (Mode::Tune, Some(toml::Value::Table(given))) => {
            for (key, v) in given {
                let searched = dimensions.iter().any(|d| {
                    d.key == *key
                        || d.key
                            .strip_prefix(key.as_str())
                            .is_some_and(|r| r.starts_with('.'))
                });
                let numbers = v.as_float().or(v.as_integer().map(|i| i as f64)).is_some()
                    || v.as_array().is_some_and(|a| {
                        a.iter()
                            .all(|x| x.as_float().or(x.as_integer().map(|i| i as f64)).is_some())
                    });
                if !searched || !numbers {
                    problems.push(problem(
                        &format!("{section}.start.\"{key}\""),
                        v.to_string(),
                        "must be a number (or an array of numbers) of a searched key",
                    ));
                }
            }
            Some(super::point_of(dimensions, resolved, given))
        }
        (Mode::Tune, Some(v)) => {
            problems.push(problem(
                &format!("{section}.start"),
                v.to_string(),
                "must be \"scenario\" (its values, the default), \"centre\" (of the box) or a table of values by key",
            ));
            None
        }
    }
}

/// `[tune] step`: the local runs' first step, in units of the box's side.
fn step_of(section: &str, tune: &toml::Table, problems: &mut Vec<Problem>) -> f64 {
    match tune.get("step") {
        None => STEP,
        Some(v) => match v.as_float().or(v.as_integer().map(|i| i as f64)) {
            Some(x) if x > 0.0 && x <= 1.0 => x,
            _ => {
                problems.push(problem(
                    &format!("{section}.step"),
                    v.to_string(),
                    "must be a number in (0, 1]: the first step in units of the box's side",
                ));
                STEP
            }
        },
    }
}

/// Refuses the keys of `[tune]` (or `[falsify]`) that its mode does not read; the keys of a
/// search over a study's samples are allowed only there.
fn unknown_keys(
    mode: Mode,
    tune: &toml::Table,
    over_samples: bool,
    over_study: bool,
    problems: &mut Vec<Problem>,
) {
    let section = mode.section();
    let mut allowed: Vec<&str> = match mode {
        Mode::Tune => vec![
            "seed",
            "budget",
            "set",
            "objective",
            "parameters",
            "constraints",
            "start",
            "step",
        ],
        Mode::Falsify => vec!["seed", "budget", "set", "starts", "vary"],
    };
    if over_samples {
        allowed.extend(["samples", "aggregate"]);
    }
    if over_study {
        allowed.push("controller");
    }
    for key in tune.keys() {
        if !allowed.contains(&key.as_str()) {
            let study_only = ["samples", "aggregate", "controller"].contains(&key.as_str());
            problems.push(problem(
                &format!("{section}.{key}"),
                String::new(),
                &if study_only {
                    format!("is a key of a search over a study's samples (study = \"…\"); [{section}] here takes {}", allowed.join(", "))
                } else {
                    format!("is not a key of [{section}] ({})", allowed.join(", "))
                },
            ));
        }
    }
}

/// A problem with `key`.
fn problem(key: &str, value: String, message: &str) -> Problem {
    Problem {
        key: key.into(),
        value,
        message: message.into(),
    }
}

/// Writes the nominal `ts`, `slope` and funnel into `tree`'s `[controller]` table, as a study
/// and a comparison give them ([`table_for`]): a falsification that varies the plant's
/// dead-zone then leaves the controller's assumed slope where it was (it knows the nominal
/// plant, not the drawn one).
fn pin_nominal(tree: &mut toml::Table) -> Result<(), Vec<Problem>> {
    let nominal = nominal(tree, &[])?;
    let written = match tree.get("controller") {
        Some(toml::Value::Table(t)) => t.clone(),
        _ => toml::Table::new(),
    };
    if let Some(kind) = nominal
        .get("kind")
        .and_then(toml::Value::as_str)
        .and_then(find)
    {
        let table = table_for(&written, &nominal, kind, &written);
        tree.insert("controller".into(), toml::Value::Table(table));
    }
    Ok(())
}

/// The controller a search over `study` is of: `[tune] controller` (or `[falsify]`), one of
/// the study's `controller` axis; `None` when the study has no such axis.
fn searched_controller(
    study: &Study,
    named: Option<&toml::Value>,
    section: &str,
) -> Result<Option<toml::Value>, Problem> {
    let axis = study
        .design
        .axes
        .iter()
        .find(|(k, _)| k == CONTROLLER_AXIS)
        .map(|(_, a)| a);
    let key = format!("{section}.controller");
    match (axis, named) {
        (None, None) => Ok(None),
        (None, Some(v)) => Err(Problem {
            key,
            value: v.to_string(),
            message: "the study has no `controller` axis: its scenario's controller is searched"
                .into(),
        }),
        (Some(Axis::Grid(names)), named) => match named {
            Some(v) if names.contains(v) => Ok(Some(v.clone())),
            None if names.len() == 1 => Ok(names.first().cloned()),
            _ => Err(Problem {
                key,
                value: named.map_or(String::new(), |v| v.to_string()),
                message: format!(
                    "names the study's controller to search, one of its `controller` axis: {}",
                    names
                        .iter()
                        .map(|v| v.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
        },
        (Some(Axis::Random(_)), _) => Ok(None),
    }
}

/// The box of a study's axis `key`, for a falsification over the study: a distribution's
/// support (uniform, log-uniform, a truncated normal's truncation) or a grid's smallest and
/// largest number; `None` for a grid of one value (nothing to search).
fn support(key: &str, axis: &Axis) -> Result<Option<Dimension>, Problem> {
    let dim = |min: f64, max: f64, scale| Dimension {
        key: key.into(),
        min,
        max,
        scale,
    };
    let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
    match axis {
        Axis::Random(Distribution::Uniform(a, b)) => Ok(Some(dim(*a, *b, Scale::Linear))),
        Axis::Random(Distribution::LogUniform(a, b)) => Ok(Some(dim(*a, *b, Scale::Log))),
        Axis::Random(Distribution::Normal { lo, hi, .. }) if lo.is_finite() && hi.is_finite() => {
            Ok(Some(dim(*lo, *hi, Scale::Linear)))
        }
        Axis::Grid(v) if v.iter().all(|x| number(x).is_some()) => {
            let xs: Vec<f64> = v.iter().filter_map(number).collect();
            let (lo, hi) = xs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            Ok((lo < hi).then(|| dim(lo, hi, Scale::Linear)))
        }
        _ => Err(Problem {
            key: format!("study.vary.\"{key}\""),
            value: String::new(),
            message: "has no bounded interval of numbers to search (an untruncated normal, or a \
                      grid of other values): give its box in [falsify.vary]"
                .into(),
        }),
    }
}

/// `[tune] aggregate`: `"mean"` (the default), `"worst"` or `{ cvar = α }`, $0 < α \le 1$.
fn aggregate_of(v: Option<&toml::Value>) -> Result<Aggregate, Problem> {
    let fail = |v: &toml::Value| Problem {
        key: "tune.aggregate".into(),
        value: v.to_string(),
        message: "must be \"mean\", \"worst\" or { cvar = α } with 0 < α <= 1".into(),
    };
    match v {
        None => Ok(Aggregate::Mean),
        Some(toml::Value::String(s)) if s == "mean" => Ok(Aggregate::Mean),
        Some(toml::Value::String(s)) if s == "worst" => Ok(Aggregate::Worst),
        Some(toml::Value::Table(t)) if t.len() == 1 => {
            match t
                .get("cvar")
                .and_then(|a| a.as_float().or(a.as_integer().map(|i| i as f64)))
            {
                Some(a) if a > 0.0 && a <= 1.0 => Ok(Aggregate::Cvar(a)),
                _ => Err(fail(v.expect("matched"))),
            }
        }
        Some(v) => Err(fail(v)),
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
