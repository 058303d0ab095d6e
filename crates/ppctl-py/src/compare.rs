//! `ppctl compare`: a comparison into its folder, or its table alone.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{at_least_one, set_strings};
use crate::convert::scenario_tree;
use crate::errors::{command_error, raise, scenario_error, start_error};

/// `ppctl compare`: runs the scenario file `path` with `controllers` (None: its `[compare]`
/// list or every kind that fits), writes `out` (figures with `plots`).
#[pyfunction]
#[pyo3(signature = (path, out, controllers=None, set=None, plots=false, tune=None))]
pub(crate) fn compare(
    py: Python<'_>,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    controllers: Option<Vec<String>>,
    set: Option<&Bound<'_, PyAny>>,
    plots: bool,
    tune: Option<i64>,
) -> PyResult<()> {
    let sets = set_strings(py, set)?;
    let tune = at_least_one(py, "budget", tune, "no tuning")?;
    py.detach(|| {
        ppctl::compare::compare(&ppctl::compare::Options {
            path: &path,
            controllers: controllers.as_deref(),
            sets: &sets,
            rank_by: None,
            out: &out,
            plots,
            tune,
            feedback: &ppctl::Silent,
        })
    })
    .map(drop)
    .map_err(|e| command_error(py, &e))
}

/// The comparison's table as `comparison.csv` holds it, without writing a file: the scenario
/// given as `kind` and `source` (as for [`run`](crate::run::run)), run with `controllers` and `set`.
#[pyfunction]
#[pyo3(signature = (kind, source, controllers=None, set=None, tune=None))]
pub(crate) fn compare_table(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
    controllers: Option<Vec<String>>,
    set: Option<&Bound<'_, PyAny>>,
    tune: Option<i64>,
) -> PyResult<String> {
    let sets = set_strings(py, set)?;
    let tune = at_least_one(py, "budget", tune, "no tuning")?;
    let (tree, origin) = scenario_tree(py, kind, source)?;
    let mut comparison =
        ppctl_lab::compare::Comparison::from_tree(tree, &origin, controllers.as_deref(), &sets)
            .map_err(|e| scenario_error(py, &e))?;
    if let Some(budget) = tune {
        use ppctl_lab::tune::comparison::{entry_tune, tune_entry};
        let tunes = (0..comparison.entries.len())
            .map(|i| entry_tune(&comparison, i, budget))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| scenario_error(py, &e))?;
        comparison.scenarios().map_err(|e| scenario_error(py, &e))?;
        for (i, t) in tunes.into_iter().enumerate() {
            py.detach(|| tune_entry(&mut comparison, i, t, &|_, _| {}))
                .map_err(|e| raise(py, "SimulationError", e, &PyDict::new(py)))?;
        }
    }
    let scenarios = comparison.scenarios().map_err(|e| scenario_error(py, &e))?;
    let outcomes = py
        .detach(|| ppctl_lab::compare::run(scenarios))
        .map_err(|e| start_error(py, &e))?;
    Ok(ppctl_lab::compare::csv(&comparison.rows(&outcomes)))
}
