//! The study file: a scenario, the axes that vary it, and how many samples to draw.
//!
//! ```toml
//! scenario = "../scenarios/paper-proposed.toml"   # relative to this file; or a [scenario] table
//!
//! [controllers.proposed]                          # optional: controller tables to compare
//! kind = "proposed"
//! [controllers.qiu]
//! kind = "qiu"
//!
//! [study]
//! seed = 42
//! runs = 1000               # samples of the random axes, in every grid cell
//! sampling = "random"       # or "latin-hypercube"
//! envelope_points = 301     # times of the e(t) envelope
//! set = ["simulation.dt=1e-3"]   # overrides of the scenario for every run, as --set
//!
//! [study.vary]
//! "controller.ts" = { grid = [3.0, 7.0, 15.0] }
//! "parameters.a" = { uniform = [8.0, 12.0] }
//! "controller" = { grid = ["proposed", "qiu"] }   # the [controllers.*] tables by name
//! ```

use super::axis::{Axis, AxisSpec};
use super::design::{Design, RunPoint, Sampling};
use crate::controller_table::{nominal, table_for};
use crate::scenario::controllers::find;
use crate::scenario::{apply_sets, set_value, Built, Problem, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The key of the axis that swaps whole controller tables.
pub const CONTROLLER_AXIS: &str = "controller";

/// The study file as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The scenario: a path relative to the study file, or the scenario's tables inline.
    pub scenario: ScenarioSource,
    /// Named controller tables, for the `controller` axis.
    #[serde(default)]
    pub controllers: BTreeMap<String, toml::Table>,
    /// How to sample.
    pub study: StudySection,
}

/// Where the scenario comes from.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum ScenarioSource {
    /// A path, relative to the study file.
    Path(String),
    /// The scenario's tables.
    Inline(toml::Table),
}

/// `[study]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// The seed every draw comes from.
    #[serde(default)]
    pub seed: u64,
    /// Samples of the random axes in each grid cell.
    #[serde(default = "one")]
    pub runs: u64,
    /// Random or Latin hypercube.
    #[serde(default)]
    pub sampling: Sampling,
    /// Times of the $e(t)$ envelope, from the start to the end of the simulation.
    #[serde(default = "envelope_points")]
    pub envelope_points: usize,
    /// `key=value` overrides of the scenario for every run, as `--set` takes them (applied
    /// before the command line's).
    #[serde(default)]
    pub set: Vec<String>,
    /// The axes, by the dotted key they set.
    #[serde(default)]
    pub vary: BTreeMap<String, AxisSpec>,
}

fn one() -> u64 {
    1
}

fn envelope_points() -> usize {
    301
}

/// A study read and checked: what every run is, and the scenario it starts from.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The study file, for messages.
    pub origin: String,
    /// The scenario file, for messages and replay lines (or the study file, if inline).
    pub scenario_origin: String,
    /// The scenario's tree, before any axis is applied.
    pub base: toml::Table,
    /// The `[controllers.*]` tables.
    pub controllers: BTreeMap<String, toml::Table>,
    /// The scenario's `ts`, `slope` and funnel resolved with the overrides, which every run's
    /// controller takes ([`table_for`]): the controller knows the nominal plant, not the drawn.
    pub nominal: toml::Table,
    /// The axes and samples.
    pub design: Design,
    /// Overrides of the scenario given on the command line, applied to every run first.
    pub sets: Vec<String>,
    /// Times of the envelope.
    pub envelope_points: usize,
    /// The file as read, overrides applied, for the manifest's hash.
    pub resolved: StudyFile,
}

impl Study {
    /// Reads `path`. `sets` are `key=value` overrides: `study.…` keys change the study file,
    /// the others every run's scenario.
    pub fn load(path: &Path, sets: &[String]) -> Result<Self, ScenarioError> {
        let (text, origin) = crate::scenario::read_text(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Self::parse(&text, &origin, &dir, sets)
    }

    /// As [`load`](Self::load), from text; `dir` is where a relative scenario path starts.
    pub fn parse(
        text: &str,
        origin: &str,
        dir: &Path,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        };
        // The study's own overrides go through the scenario's parser of `key=value` onto
        // the study file's tree, so they read exactly like --set on a scenario.
        let (file, scenario_sets): (StudyFile, _) =
            crate::scenario::read_with_own_sets(text, origin, sets, "study.")?;
        let (scenario_origin, base) = match &file.scenario {
            ScenarioSource::Inline(t) => {
                let mut t = t.clone();
                crate::scenario::anchor_paths(&mut t, dir);
                (origin.to_string(), t)
            }
            ScenarioSource::Path(p) => {
                let path: PathBuf = dir.join(p);
                let shown = path.display().to_string();
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    invalid(vec![Problem {
                        key: "scenario".into(),
                        value: format!("{p:?}"),
                        message: format!("cannot read {shown}: {e}"),
                    }])
                })?;
                let mut t: toml::Table = toml::from_str(&text)
                    .map_err(|e| crate::scenario::syntax(&shown, &text, &e))?;
                crate::scenario::anchor_paths(&mut t, path.parent().unwrap_or(Path::new("")));
                (shown, t)
            }
        };
        let mut problems = Vec::new();
        let s = &file.study;
        if s.runs == 0 {
            problems.push(Problem {
                key: "study.runs".into(),
                value: "0".into(),
                message: "must be at least 1".into(),
            });
        }
        if s.envelope_points < 2 || s.envelope_points > 100_000 {
            problems.push(Problem {
                key: "study.envelope_points".into(),
                value: s.envelope_points.to_string(),
                message: "must be in 2..=100000".into(),
            });
        }
        let mut axes = Vec::new();
        for (key, spec) in &s.vary {
            match Axis::from_spec(key, spec) {
                Ok(axis) => axes.push((key.clone(), axis)),
                Err(p) => problems.push(p),
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let design = Design::new(axes, s.runs, s.seed, s.sampling);
        if design.total() > 10_000_000 {
            return Err(invalid(vec![Problem {
                key: "study".into(),
                value: format!("{} runs", design.total()),
                message: "at most 10 000 000 runs (grid cells × runs)".into(),
            }]));
        }
        let sets: Vec<String> = s.set.iter().cloned().chain(scenario_sets).collect();
        let nominal = nominal(&base, &sets).map_err(|problems| ScenarioError::Invalid {
            file: scenario_origin.clone(),
            problems,
        })?;
        let study = Self {
            origin: origin.to_string(),
            scenario_origin,
            base,
            controllers: file.controllers.clone(),
            nominal,
            design,
            sets,
            envelope_points: s.envelope_points,
            resolved: file,
        };
        study.check_axes()?;
        Ok(study)
    }

    /// Every axis value the study can take applied alone to the scenario must make a valid
    /// scenario: each grid value, and a random axis at its median. A key that does not exist,
    /// or a distribution on a key that is not a number, is found here, before any run.
    fn check_axes(&self) -> Result<(), ScenarioError> {
        let mut problems = Vec::new();
        for (key, axis) in &self.design.axes {
            let values = match axis {
                Axis::Grid(v) => v.clone(),
                Axis::Random(d) => vec![toml::Value::Float(d.quantile(0.5))],
            };
            for value in values {
                if let Err(e) = self.scenario_with(&[(key.as_str(), &value)], None) {
                    problems.push(Problem {
                        key: format!("study.vary.\"{key}\""),
                        value: value.to_string(),
                        message: format!("makes the scenario invalid: {e}"),
                    });
                    break;
                }
            }
        }
        if problems.is_empty() {
            // And the scenario itself, with the command line's overrides.
            self.nominal()?;
            Ok(())
        } else {
            Err(ScenarioError::Invalid {
                file: self.origin.clone(),
                problems,
            })
        }
    }

    /// The study as one file that needs no other: the scenario inline, every override in
    /// `study.set`. [`parse`](Self::parse) of it gives the same runs; a shard's manifest
    /// carries it so that `merge` needs neither file.
    pub fn self_contained(&self) -> String {
        let mut file = self.resolved.clone();
        file.scenario = ScenarioSource::Inline(self.base.clone());
        file.study.set = self.sets.clone();
        toml::to_string(&file).unwrap_or_default()
    }

    /// Each axis's key with its value in run `point`.
    fn pairs<'a>(&'a self, point: &'a RunPoint) -> Vec<(&'a str, &'a toml::Value)> {
        self.design
            .axes
            .iter()
            .map(|(k, _)| k.as_str())
            .zip(&point.values)
            .collect()
    }

    /// What produced its runs beyond the axes: the nominal scenario's integrator, sampling and
    /// noise, with the study's `set` and command-line overrides.
    pub fn provenance(&self) -> Option<crate::scenario::Provenance> {
        let (scenario, _) = self.nominal().ok()?;
        Some(scenario.with_overrides(&self.sets).provenance())
    }

    /// The scenario with no axis applied (the overrides only), and its closed loop built.
    pub fn nominal(&self) -> Result<(Scenario, Built), ScenarioError> {
        self.scenario_with(&[], None)
    }

    /// The scenario of run `point`, and its closed loop built.
    pub fn scenario(&self, point: &RunPoint) -> Result<(Scenario, Built), ScenarioError> {
        self.scenario_with(&self.pairs(point), Some(point.noise_seed))
    }

    /// The base scenario with `values` applied (the controller axis first, by table), and the
    /// sensor noise's seed if the scenario is sampled.
    fn scenario_with(
        &self,
        values: &[(&str, &toml::Value)],
        noise_seed: Option<u64>,
    ) -> Result<(Scenario, Built), ScenarioError> {
        let tree = self.tree_with(values, noise_seed)?;
        let scenario = Scenario::from_tree(tree, &self.scenario_origin)?;
        let built = scenario.build()?;
        Ok((scenario, built))
    }

    /// The scenario's tree with `values` applied as a run applies them (by key; `controller`
    /// names a `[controllers.*]` table), and the noise's seed: a scenario file of its own, which
    /// `ppctl run` runs as the study runs it.
    pub fn tree_with(
        &self,
        values: &[(&str, &toml::Value)],
        noise_seed: Option<u64>,
    ) -> Result<toml::Table, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: self.scenario_origin.clone(),
            problems,
        };
        // A controller table first, then the overrides (so that `--set controller.ts=…` holds
        // for every controller), then the other axes (an axis varies what an override fixed).
        let mut tree = self.base.clone();
        tree.insert(
            CONTROLLER_AXIS.into(),
            toml::Value::Table(self.controller_table(values)?),
        );
        apply_sets(&mut tree, &self.sets).map_err(invalid)?;
        for &(key, value) in values.iter().filter(|(k, _)| *k != CONTROLLER_AXIS) {
            set_value(&mut tree, key, Some(value.clone())).map_err(|p| invalid(vec![p]))?;
        }
        if let (Some(seed), true) = (noise_seed, self.is_sampled(values)) {
            let seed = toml::Value::Integer(seed as i64);
            set_value(&mut tree, "sampled.seed", Some(seed)).map_err(|p| invalid(vec![p]))?;
        }
        Ok(tree)
    }

    /// The study with `extra` overrides after its own, applied to every run (the nominal `ts`,
    /// `slope` and funnel the controllers take resolved again): a tuning's candidate over the
    /// study's samples.
    pub fn with_sets(&self, extra: &[String]) -> Result<Self, ScenarioError> {
        let mut study = self.clone();
        study.sets.extend(extra.iter().cloned());
        study.nominal =
            nominal(&study.base, &study.sets).map_err(|problems| ScenarioError::Invalid {
                file: self.scenario_origin.clone(),
                problems,
            })?;
        Ok(study)
    }

    /// Run `values`' `[controller]` table, by [`table_for`]: the controller axis's table, or
    /// the scenario's own, over the nominal `ts`, `slope` and funnel.
    fn controller_table(
        &self,
        values: &[(&str, &toml::Value)],
    ) -> Result<toml::Table, ScenarioError> {
        let written = match self.base.get(CONTROLLER_AXIS) {
            Some(toml::Value::Table(t)) => t.clone(),
            _ => toml::Table::new(),
        };
        let own = match values.iter().find(|(k, _)| *k == CONTROLLER_AXIS) {
            None => written.clone(),
            Some(&(key, value)) => {
                let name = value.as_str().unwrap_or_default();
                self.controllers
                    .get(name)
                    .cloned()
                    .ok_or_else(|| ScenarioError::Invalid {
                        file: self.origin.clone(),
                        problems: vec![Problem {
                            key: format!("study.vary.{key}"),
                            value: value.to_string(),
                            message: format!(
                                "names no [controllers.*] table (defined: {})",
                                self.controller_names()
                            ),
                        }],
                    })?
            }
        };
        let kind = own
            .get("kind")
            .and_then(toml::Value::as_str)
            .and_then(find)
            .ok_or_else(|| ScenarioError::Invalid {
                file: self.origin.clone(),
                problems: vec![Problem {
                    key: "controller.kind".into(),
                    value: own
                        .get("kind")
                        .map_or_else(|| "(missing)".into(), |v| v.to_string()),
                    message: "must name a controller kind".into(),
                }],
            })?;
        Ok(table_for(&written, &self.nominal, kind, &own))
    }

    fn controller_names(&self) -> String {
        if self.controllers.is_empty() {
            "none".into()
        } else {
            self.controllers
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        }
    }

    /// The `--set` arguments that replay run `point` with `ppctl run` on the scenario file.
    pub fn replay_sets(&self, point: &RunPoint) -> Vec<String> {
        // In the order the run applied them: the controller table, the overrides, the axes.
        let pairs = self.pairs(point);
        let mut sets: Vec<String> = Vec::new();
        if pairs.iter().any(|(k, _)| *k == CONTROLLER_AXIS) {
            if let Ok(table) = self.controller_table(&pairs) {
                sets.push(format!("{CONTROLLER_AXIS}={}", inline_table(&table)));
            }
        } else if self.varies_the_actuator(&pairs) {
            // The slope's default follows the actuator; the run's controller kept the nominal.
            if let Some(slope) = self.nominal.get("slope") {
                sets.push(format!("controller.slope={slope}"));
            }
        }
        sets.extend(self.sets.iter().cloned());
        for (key, value) in pairs.iter().filter(|(k, _)| *k != CONTROLLER_AXIS) {
            sets.push(format!("{key}={value}"));
        }
        if self.is_sampled(&self.pairs(point)) {
            sets.push(format!("sampled.seed={}", point.noise_seed));
        }
        sets
    }

    /// The command line that runs `point` again: `ppctl run SCENARIO --set '…' …`.
    pub fn replay_command(&self, point: &RunPoint) -> String {
        let sets: Vec<String> = self
            .replay_sets(point)
            .iter()
            .map(|s| format!("--set '{s}'"))
            .collect();
        format!("ppctl run {} {}", self.scenario_origin, sets.join(" "))
    }

    /// Whether an override or an axis sets a key of `[actuator]`.
    fn varies_the_actuator(&self, values: &[(&str, &toml::Value)]) -> bool {
        let actuator_key = |k: &str| k == "actuator" || k.starts_with("actuator.");
        self.sets
            .iter()
            .any(|s| actuator_key(s.split('=').next().unwrap_or("")))
            || values.iter().any(|(k, _)| actuator_key(k))
    }

    /// Whether the runs are sampled-data runs: the scenario has `[sampled]`, or an override or
    /// an axis sets a key of it (and so creates it).
    fn is_sampled(&self, values: &[(&str, &toml::Value)]) -> bool {
        let sampled_key = |k: &str| k == "sampled" || k.starts_with("sampled.");
        self.base.contains_key("sampled")
            || self
                .sets
                .iter()
                .any(|s| sampled_key(s.split('=').next().unwrap_or("")))
            || values.iter().any(|(k, _)| sampled_key(k))
    }
}

/// A table as one line of TOML, `{ a = 1, b = "x" }`.
fn inline_table(t: &toml::Table) -> String {
    let items: Vec<String> = t.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    format!("{{ {} }}", items.join(", "))
}
