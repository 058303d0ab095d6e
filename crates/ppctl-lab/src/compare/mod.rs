//! A comparison: one scenario run with several controllers, each on the same plant, actuator,
//! reference, disturbance, sampling and noise, and each judged by the same funnel.
//!
//! The controllers come from `--controllers` or the scenario's `[compare]` section:
//!
//! ```toml
//! [compare]
//! controllers = ["proposed", "qiu", "ppc-lc", "funnel", "adrc", "smc", "sta", "pid"]
//!
//! [compare.pid]          # keys of [controller] for one entry
//! kp = 8.0
//!
//! [compare.pid-slow]     # a name that is not a kind says which kind it is
//! kind = "pid"
//! kp = 2.0
//! ```
//!
//! Entry `NAME`'s `[controller]` table is made by
//! [`table_for`], as a study's are:
//! 1. the scenario's `ts`, `slope` and `[controller.funnel]` as resolved with the common
//!    overrides (so that every entry is judged by the scenario's funnel and preset time and
//!    knows its nominal slope), with `kind` set, and the rest of the scenario's `[controller]`
//!    table if it is of the same kind;
//! 2. the keys of `[compare.NAME]`, each replacing the one before;
//! 3. the overrides: every `--set key=value`, then every `--set NAME:key=value`.
//!
//! Without a list, every kind that fits the plant's order is compared (Qiu's is for n = 2).
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the entries: reading `[compare]`, each entry's scenario, running them |
//! | `ranking.rs` | the table: a [`Row`] a controller, [`rank`], [`verdict`], [`csv`] |

mod ranking;

pub use ranking::{csv, larger_is_better, rank, verdict, Row, COLUMNS, DEFAULT_RANK_BY};

use crate::controller_table::{nominal, table_for};
use crate::report::{self, CouldNotStart, Measured};
use crate::scenario::{
    apply_sets, parse_tree, Built, ControllerKind, Problem, Scenario, ScenarioError,
};
use ppctl_sim::metrics::Metrics;
use rayon::prelude::*;
use std::path::Path;

/// One controller of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Its name in the tables and figures: the kind, or the `[compare.NAME]` table's name.
    pub name: String,
    /// The kind of controller.
    pub kind: ControllerKind,
    /// Its `[controller]` table, before the overrides.
    pub controller: toml::Table,
    /// The overrides for this entry: the common ones, then its own.
    pub sets: Vec<String>,
}

/// A scenario and the controllers to run it with.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Where the scenario came from, for messages.
    pub origin: String,
    /// The scenario's tree, without `[compare]`.
    pub tree: toml::Table,
    /// The controllers, in the order given.
    pub entries: Vec<Entry>,
    /// The metric that ranks the controllers that ran to the end (see [`rank`]):
    /// `[compare] rank_by`, [`DEFAULT_RANK_BY`] if not given.
    pub rank_by: String,
    /// `[compare.tune]`: the objective, constraints and seed of `ppctl compare --tune`
    /// ([`crate::tune::comparison`]).
    pub tune: toml::Table,
}

impl Comparison {
    /// Reads the scenario at `path`; `controllers` (from the command line) replaces the
    /// `[compare]` list; `sets` are `key=value` for every entry or `NAME:key=value` for one.
    pub fn load(
        path: &Path,
        controllers: Option<&[String]>,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        let (text, origin) = crate::scenario::read_text(path)?;
        let mut tree = parse_tree(&text, &origin)?;
        crate::scenario::anchor_paths(&mut tree, path.parent().unwrap_or(Path::new("")));
        Self::from_tree(tree, &origin, controllers, sets)
    }

    /// As [`load`](Self::load), from text; `origin` names it in messages.
    pub fn parse(
        text: &str,
        origin: &str,
        controllers: Option<&[String]>,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        Self::from_tree(parse_tree(text, origin)?, origin, controllers, sets)
    }

    /// As [`parse`](Self::parse), from the scenario's TOML tree.
    pub fn from_tree(
        mut tree: toml::Table,
        origin: &str,
        controllers: Option<&[String]>,
        sets: &[String],
    ) -> Result<Self, ScenarioError> {
        let invalid = |problems: Vec<Problem>| ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        };
        // An override of the comparison's own settings (`compare.rank_by`, `compare.tune.…`)
        // changes the section, before it is read; every other one changes the scenario.
        let (of_compare, sets): (Vec<String>, Vec<String>) = sets
            .iter()
            .cloned()
            .partition(|s| s.starts_with("compare."));
        apply_sets(&mut tree, &of_compare).map_err(invalid)?;
        let sets = &sets[..];
        let section = match tree.remove("compare") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(other) => {
                return Err(invalid(vec![problem(
                    "compare",
                    &other,
                    "must be a table: [compare] with controllers = [...] and [compare.NAME] tables",
                )]))
            }
        };
        // The scenario itself must be valid before any controller is swapped in.
        let base = Scenario::from_tree(tree.clone(), origin)?;
        let names = match controllers {
            Some(list) => list.to_vec(),
            None => listed(&section)
                .map_err(|p| invalid(vec![p]))?
                .unwrap_or_else(|| {
                    let n = base.spec.plant.order();
                    ControllerKind::all()
                        .filter(|k| k.fits(n))
                        .map(|k| k.name().to_string())
                        .collect()
                }),
        };
        let (common, own) = split_sets(sets, &names).map_err(invalid)?;
        let written = match tree.get("controller") {
            Some(toml::Value::Table(t)) => t.clone(),
            _ => toml::Table::new(),
        };
        let resolved = nominal(&tree, &common).map_err(invalid)?;
        let mut entries = Vec::new();
        let mut problems = Vec::new();
        for name in &names {
            // A name is also a folder of the output: letters, digits, `-` and `_` only.
            let plain = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
            if name.is_empty() || !name.chars().all(plain) {
                problems.push(Problem {
                    key: "compare.controllers".into(),
                    value: format!("{name:?}"),
                    message: "a controller's name is also its output folder: use letters, digits, `-` and `_`".into(),
                });
                continue;
            }
            if name == "tune" {
                problems.push(Problem {
                    key: "compare.controllers".into(),
                    value: format!("{name:?}"),
                    message:
                        "`tune` names [compare.tune], the settings of --tune: choose another name"
                            .into(),
                });
                continue;
            }
            if entries.iter().any(|e: &Entry| &e.name == name) {
                problems.push(Problem {
                    key: "compare.controllers".into(),
                    value: format!("{name:?}"),
                    message: "is listed twice".into(),
                });
                continue;
            }
            match entry(name, &section, &written, &resolved) {
                Ok((kind, controller)) => {
                    let mut entry_sets = common.clone();
                    entry_sets.extend(
                        own.iter()
                            .filter(|(n, _)| n == name)
                            .map(|(_, s)| s.clone()),
                    );
                    entries.push(Entry {
                        name: name.clone(),
                        kind,
                        controller,
                        sets: entry_sets,
                    });
                }
                Err(p) => problems.push(p),
            }
        }
        let rank_by = match section.get("rank_by") {
            None => DEFAULT_RANK_BY.to_string(),
            Some(v) => match v.as_str().map(check_rank_by) {
                Some(Ok(m)) => m,
                Some(Err(message)) => {
                    problems.push(problem("compare.rank_by", v, &message));
                    String::new()
                }
                None => {
                    problems.push(problem("compare.rank_by", v, "must be a metric's name"));
                    String::new()
                }
            },
        };
        let tune = match section.get("tune") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t.clone(),
            Some(v) => {
                problems.push(problem(
                    "compare.tune",
                    v,
                    "must be a table: [compare.tune] with seed, objective, constraints",
                ));
                toml::Table::new()
            }
        };
        for key in section.keys() {
            if !["controllers", "rank_by", "tune"].contains(&key.as_str()) && !names.contains(key) {
                problems.push(Problem {
                    key: format!("compare.{key}"),
                    value: "(a table)".into(),
                    message: format!(
                        "is not among the controllers compared ({})",
                        names.join(", ")
                    ),
                });
            }
        }
        if entries.is_empty() && problems.is_empty() {
            problems.push(Problem {
                key: "compare.controllers".into(),
                value: "[]".into(),
                message: "names no controller".into(),
            });
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        Ok(Self {
            origin: origin.to_string(),
            tree,
            entries,
            rank_by,
            tune,
        })
    }

    /// The comparison ranked by `metric` instead (`--rank-by`); an error names the metrics
    /// allowed.
    pub fn with_rank_by(mut self, metric: &str) -> Result<Self, ScenarioError> {
        self.rank_by = check_rank_by(metric).map_err(|message| ScenarioError::Invalid {
            file: self.origin.clone(),
            problems: vec![Problem {
                key: "--rank-by".into(),
                value: format!("{metric:?}"),
                message,
            }],
        })?;
        Ok(self)
    }

    /// Entry `i`'s scenario: the tree with its `[controller]` table and overrides.
    pub fn scenario(&self, i: usize) -> Result<Scenario, ScenarioError> {
        let entry = &self.entries[i];
        let tree = self.tree_of(i)?;
        Ok(Scenario::from_tree(tree, &self.origin_of(i))?.with_overrides(&entry.sets))
    }

    /// Entry `i`'s scenario as a tree: a scenario file of its own.
    pub fn tree_of(&self, i: usize) -> Result<toml::Table, ScenarioError> {
        let entry = &self.entries[i];
        let mut tree = self.tree.clone();
        tree.insert("controller".into(), entry.controller.clone().into());
        apply_sets(&mut tree, &entry.sets).map_err(|problems| ScenarioError::Invalid {
            file: self.origin_of(i),
            problems,
        })?;
        Ok(tree)
    }

    /// How entry `i` is named in messages: `file [name]`.
    pub fn origin_of(&self, i: usize) -> String {
        format!("{} [{}]", self.origin, self.entries[i].name)
    }

    /// Every entry's scenario, built: all problems of every entry at once, before any run.
    pub fn scenarios(&self) -> Result<Vec<(Scenario, Built)>, ScenarioError> {
        let mut scenarios = Vec::new();
        let mut failures = Vec::new();
        for i in 0..self.entries.len() {
            match self
                .scenario(i)
                .and_then(|s| s.build().map(|built| (s, built)))
            {
                Ok(pair) => scenarios.push(pair),
                Err(e) => failures.push(e),
            }
        }
        match failures.len() {
            0 => Ok(scenarios),
            1 => Err(failures.remove(0)),
            _ => Err(ScenarioError::Invalid {
                file: self.origin.clone(),
                problems: failures
                    .iter()
                    .map(|e| Problem {
                        key: "controller".into(),
                        value: String::new(),
                        message: e.to_string(),
                    })
                    .collect(),
            }),
        }
    }
}

/// Runs every entry of [`Comparison::scenarios`], in parallel, and measures each.
pub fn run(scenarios: Vec<(Scenario, Built)>) -> Result<Vec<Measured>, CouldNotStart> {
    scenarios
        .into_par_iter()
        .map(|(s, mut built)| report::run(&s, &mut built))
        .collect()
}

/// `metric` if it is one of [`Metrics::NAMES`]; otherwise the message, with the nearest name.
fn check_rank_by(metric: &str) -> Result<String, String> {
    if Metrics::NAMES.contains(&metric) {
        return Ok(metric.to_string());
    }
    let hint = crate::scenario::nearest(metric, Metrics::NAMES)
        .map_or(String::new(), |n| format!(" (did you mean `{n}`?)"));
    Err(format!(
        "is not a metric{hint}; one of: {}",
        Metrics::NAMES.join(", ")
    ))
}

fn problem(key: &str, value: &toml::Value, message: &str) -> Problem {
    Problem {
        key: key.into(),
        value: value.to_string(),
        message: message.into(),
    }
}

/// `[compare] controllers`, if given.
fn listed(section: &toml::Table) -> Result<Option<Vec<String>>, Problem> {
    let Some(v) = section.get("controllers") else {
        return Ok(None);
    };
    let names = v.as_array().and_then(|a| {
        a.iter()
            .map(|x| x.as_str().map(str::to_string))
            .collect::<Option<Vec<_>>>()
    });
    names
        .map(Some)
        .ok_or_else(|| problem("compare.controllers", v, "must be an array of names"))
}

/// Overrides for every entry, and for one entry with its name (`NAME:key=value`).
type SplitSets = (Vec<String>, Vec<(String, String)>);

/// The overrides for every entry, and those for one (`NAME:key=value`) with its name.
fn split_sets(sets: &[String], names: &[String]) -> Result<SplitSets, Vec<Problem>> {
    let mut common = Vec::new();
    let mut own = Vec::new();
    let mut problems = Vec::new();
    for set in sets {
        let key = set.split_once('=').map_or(set.as_str(), |(k, _)| k);
        match key.split_once(':') {
            None => common.push(set.clone()),
            Some((name, _)) if names.iter().any(|n| n == name) => {
                own.push((name.to_string(), set[name.len() + 1..].to_string()));
            }
            Some((name, _)) => problems.push(Problem {
                key: "--set".into(),
                value: set.clone(),
                message: format!(
                    "`{name}:` names no controller of the comparison ({})",
                    names.join(", ")
                ),
            }),
        }
    }
    if problems.is_empty() {
        Ok((common, own))
    } else {
        Err(problems)
    }
}

/// Entry `name`'s kind and `[controller]` table before the overrides (see the module doc).
fn entry(
    name: &str,
    section: &toml::Table,
    written: &toml::Table,
    resolved: &toml::Table,
) -> Result<(ControllerKind, toml::Table), Problem> {
    let own = match section.get(name) {
        None => toml::Table::new(),
        Some(toml::Value::Table(t)) => t.clone(),
        Some(other) => {
            return Err(problem(
                &format!("compare.{name}"),
                other,
                "must be a table of [controller] keys",
            ))
        }
    };
    let kind_name = match own.get("kind") {
        None => name.to_string(),
        Some(toml::Value::String(k)) => k.clone(),
        Some(other) => {
            return Err(problem(
                &format!("compare.{name}.kind"),
                other,
                "must be a string",
            ))
        }
    };
    let kinds: Vec<&str> = ControllerKind::all().map(|k| k.name()).collect();
    let kind = ControllerKind::from_name(&kind_name).ok_or_else(|| {
        let hint = crate::scenario::nearest(&kind_name, kinds.iter().copied())
            .map(|n| format!("did you mean `{n}`? "))
            .unwrap_or_default();
        Problem {
            key: if own.contains_key("kind") {
                format!("compare.{name}.kind")
            } else {
                "compare.controllers".into()
            },
            value: format!("{kind_name:?}"),
            message: format!(
                "is not a controller kind; {hint}(kinds: {}); a name of your own needs a [compare.{name}] table with kind = …",
                kinds.join(", ")
            ),
        }
    })?;
    Ok((kind, table_for(written, resolved, kind.law(), &own)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = include_str!("../../../../scenarios/paper-proposed.toml");

    fn names(c: &Comparison) -> Vec<&str> {
        c.entries.iter().map(|e| e.name.as_str()).collect()
    }

    #[test]
    fn an_override_of_the_comparisons_own_settings_changes_them() {
        let sets = [
            "compare.rank_by=\"peak_abs_u\"".to_string(),
            "compare.tune.objective={ itae = 1.0 }".to_string(),
            "simulation.duration=2".to_string(),
        ];
        let c = Comparison::parse(PAPER, "paper", None, &sets).unwrap();
        assert_eq!(c.rank_by, "peak_abs_u");
        let objective = c
            .tune
            .get("objective")
            .and_then(toml::Value::as_table)
            .unwrap();
        assert_eq!(objective.len(), 1);
        assert_eq!(objective.get("itae"), Some(&toml::Value::Float(1.0)));
        assert_eq!(c.scenario(0).unwrap().spec.simulation.duration, 2.0);
    }

    #[test]
    fn rank_by_is_a_metric_name() {
        let text = format!("{PAPER}\n[compare]\nrank_by = \"peak_abs_u\"\n");
        let c = Comparison::parse(&text, "t", None, &[]).unwrap();
        assert_eq!(c.rank_by, "peak_abs_u");
        let bad = format!("{PAPER}\n[compare]\nrank_by = \"iea\"\n");
        let err = Comparison::parse(&bad, "t", None, &[])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("compare.rank_by") && err.contains("did you mean `iae`"),
            "{err}"
        );
        let err = c.with_rank_by("peak").unwrap_err().to_string();
        assert!(
            err.contains("--rank-by") && err.contains("one of: "),
            "{err}"
        );
    }

    #[test]
    fn every_kind_by_default_and_qiu_only_for_n_2() {
        let c = Comparison::parse(PAPER, "paper", None, &[]).unwrap();
        let every: Vec<&str> = crate::scenario::controllers::KINDS
            .iter()
            .map(|k| k.name)
            .collect();
        assert_eq!(names(&c), every, "every kind, in the registry's order");
        let third = include_str!("../../../../scenarios/third-order-chain.toml");
        let c = Comparison::parse(third, "third", None, &[]).unwrap();
        assert!(!names(&c).contains(&"qiu"));
    }

    #[test]
    fn each_entry_keeps_the_scenarios_funnel_and_ts_and_only_its_own_keys() {
        let list = ["proposed".to_string(), "pid".to_string()];
        let c = Comparison::parse(PAPER, "paper", Some(&list), &[]).unwrap();
        let (proposed, pid) = (&c.entries[0].controller, &c.entries[1].controller);
        assert_eq!(proposed.get("k"), Some(&toml::Value::from(vec![5.0, 5.0])));
        assert_eq!(pid.get("kind").and_then(|v| v.as_str()), Some("pid"));
        assert_eq!(pid.get("ts"), proposed.get("ts"));
        assert_eq!(pid.get("funnel"), proposed.get("funnel"));
        assert!(pid.get("k").is_none() && pid.get("observer").is_none());
        let s = c.scenario(1).unwrap();
        assert_eq!(
            s.spec.controller.funnel,
            c.scenario(0).unwrap().spec.controller.funnel
        );
    }

    #[test]
    fn tables_and_prefixed_sets_reach_one_entry() {
        let text = format!(
            "{PAPER}\n[compare]\ncontrollers = [\"pid\", \"pid-slow\"]\n[compare.pid]\nkp = 8.0\n\
             [compare.pid-slow]\nkind = \"pid\"\nkp = 2.0\n"
        );
        let sets = [
            "controller.ts=12".to_string(),
            "pid-slow:controller.ki=0.5".to_string(),
        ];
        let c = Comparison::parse(&text, "t", None, &sets).unwrap();
        let (a, b) = (c.scenario(0).unwrap().spec, c.scenario(1).unwrap().spec);
        let get = |s: &crate::scenario::Spec, k: &str| s.controller.params[k].as_float();
        assert_eq!((get(&a, "kp"), get(&b, "kp")), (Some(8.0), Some(2.0)));
        assert_eq!((a.controller.ts, b.controller.ts), (12.0, 12.0));
        assert_eq!(get(&b, "ki"), Some(0.5));
        assert_ne!(get(&a, "ki"), Some(0.5));
    }

    #[test]
    fn bad_lists_name_what_is_wrong() {
        let cases: [(&[&str], &[&str], &str); 5] = [
            (&["pidd"], &[], "is not a controller kind"),
            (&["../pid"], &[], "output folder"),
            (&["pid", "pid"], &[], "is listed twice"),
            (&["pid"], &["smc:controller.gain=3"], "names no controller"),
            (&["pid"], &["controller.kp=-1"], "controller.kp"),
        ];
        for (list, sets, expected) in cases {
            let list: Vec<String> = list.iter().map(|s| s.to_string()).collect();
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let err = Comparison::parse(PAPER, "paper", Some(&list), &sets)
                .and_then(|c| c.scenarios().map(|_| ()))
                .unwrap_err()
                .to_string();
            assert!(err.contains(expected), "{list:?} {sets:?}: {err}");
        }
        let text =
            format!("{PAPER}\n[compare.smc]\ngain = 3.0\n[compare]\ncontrollers = [\"pid\"]\n");
        let err = Comparison::parse(&text, "t", None, &[]);
        assert!(err.is_err());
    }
}
