//! `ppctl tune` and `ppctl falsify`: a search into its folder, or its tables alone.

use ppctl_lab::scenario::Problem;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::args::{at_least_one, set_strings};
use crate::errors::{command_error, invalid, scenario_error};

/// `ppctl tune` / `ppctl falsify` (`mode`) of the file `path` into `out`: its summary
/// (`summary.json`'s text), whatever it found.
#[pyfunction]
#[pyo3(signature = (mode, path, out, budget=None, threads=None, set=None, plots=false, seed=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn search(
    py: Python<'_>,
    mode: &str,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    budget: Option<i64>,
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
    plots: bool,
    seed: Option<u64>,
) -> PyResult<String> {
    let mode = search_mode(py, mode)?;
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    let budget = at_least_one(py, "budget", budget, "the file's")?;
    let summary = py
        .detach(|| {
            ppctl::tune::search(&ppctl::tune::Options {
                mode,
                path: &path,
                out: &out,
                threads,
                resume: false,
                budget,
                seed,
                plots,
                sets: &sets,
                feedback: &ppctl::Silent,
            })
            .map(|searched| searched.summary)
        })
        .map_err(|e| command_error(py, &e))?;
    serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// A search's evaluations table (`evaluations.csv`'s text) and summary (`summary.json`'s
/// text), without writing a file: the file `path` with `set` and `budget`, on `threads`
/// threads (None: every core).
#[pyfunction]
#[pyo3(signature = (mode, path, budget=None, threads=None, set=None, seed=None))]
pub(crate) fn search_tables(
    py: Python<'_>,
    mode: &str,
    path: std::path::PathBuf,
    budget: Option<i64>,
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
    seed: Option<u64>,
) -> PyResult<(String, String)> {
    let mode = search_mode(py, mode)?;
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    let budget = at_least_one(py, "budget", budget, "the file's")?;
    let mut t = ppctl_lab::tune::Tune::load(mode, &path, &sets, budget)
        .map_err(|e| scenario_error(py, &e))?;
    if let Some(seed) = seed {
        t.seed = seed;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the worker threads: {e}")))?;
    let evaluations =
        py.detach(|| pool.install(|| ppctl_lab::tune::run(&t, Vec::new(), &|_, _| {})));
    let table = ppctl_lab::tune::results::evaluations_table(&t, &evaluations)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let summary = ppctl::tune::could_run(
        ppctl_lab::tune::results::summary(&t, &evaluations),
        &evaluations,
    )
    .map_err(|e| command_error(py, &e))?;
    let json =
        serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((ppctl_lab::table::csv_text(&table), json))
}

/// `"tune"` or `"falsify"`.
fn search_mode(py: Python<'_>, mode: &str) -> PyResult<ppctl_lab::tune::Mode> {
    match mode {
        "tune" => Ok(ppctl_lab::tune::Mode::Tune),
        "falsify" => Ok(ppctl_lab::tune::Mode::Falsify),
        other => Err(invalid(
            py,
            "search",
            vec![Problem {
                key: "mode".into(),
                value: format!("{other:?}"),
                message: "must be \"tune\" or \"falsify\"".into(),
            }],
        )),
    }
}
