//! `ppctl study`: a study into its folder, a share of it into a part folder, parts merged, or
//! its tables alone.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::args::{at_least_one, set_strings, shard_of};
use crate::errors::{command_error, scenario_error};

/// `ppctl study`: runs the study file `path` into `out` on `threads` threads (None: every
/// core), figures with `plots`.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, set=None, plots=false))]
pub(crate) fn study(
    py: Python<'_>,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
    plots: bool,
) -> PyResult<()> {
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    py.detach(|| {
        ppctl::study::study(&ppctl::study::Options {
            path: &path,
            out: &out,
            threads,
            resume: false,
            plots,
            shard: None,
            keep_trajectories: 0,
            sets: &sets,
            stop: None,
            feedback: &ppctl::Silent,
        })
    })
    .map(drop)
    .map_err(|e| command_error(py, &e))
}

/// `ppctl study --shard K/N`: share `shard` = `(K, N)` of the study file `path` into the part
/// folder `out`, for [`study_merge`].
#[pyfunction]
#[pyo3(signature = (path, out, shard, threads=None, set=None))]
pub(crate) fn study_part(
    py: Python<'_>,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    shard: (i64, i64),
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    let shard = shard_of(py, Some(shard))?;
    py.detach(|| {
        ppctl::study::study(&ppctl::study::Options {
            path: &path,
            out: &out,
            threads,
            resume: false,
            plots: false,
            shard,
            keep_trajectories: 0,
            sets: &sets,
            stop: None,
            feedback: &ppctl::Silent,
        })
    })
    .map(drop)
    .map_err(|e| command_error(py, &e))
}

/// `ppctl study merge`: the part folders `parts` joined into `out`.
#[pyfunction]
#[pyo3(signature = (parts, out, plots=false))]
pub(crate) fn study_merge(
    py: Python<'_>,
    parts: Vec<std::path::PathBuf>,
    out: std::path::PathBuf,
    plots: bool,
) -> PyResult<()> {
    py.detach(|| ppctl::study::merge(&parts, &out, plots))
        .map(drop)
        .map_err(|e| command_error(py, &e))
}

/// A study's runs table (`runs.csv`'s text) and summary (`summary.json`'s text, without the
/// wall time), without writing a file: the study file `path` with `set`, run on `threads`
/// threads (None: every core).
#[pyfunction]
#[pyo3(signature = (path, threads=None, set=None))]
pub(crate) fn study_tables(
    py: Python<'_>,
    path: std::path::PathBuf,
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<(String, String)> {
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    let study = ppctl_lab::study::Study::load(&path, &sets).map_err(|e| scenario_error(py, &e))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start the worker threads: {e}")))?;
    let records = py
        .detach(|| pool.install(|| ppctl_lab::study::run_all(&study)))
        .map_err(|e| scenario_error(py, &e))?;
    let keys: Vec<String> = study.design.axes.iter().map(|(k, _)| k.clone()).collect();
    let table = ppctl_lab::study::results::runs_table(&keys, &records)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let summary = ppctl_lab::study::results::summary(&study, &records, None);
    let json =
        serde_json::to_string(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((ppctl_lab::table::csv_text(&table), json))
}
