//! `ppctl certify`: a certificate issued or refused, of the whole file or of parts merged.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::args::{at_least_one, set_strings, shard_of};
use crate::errors::command_error;

/// `ppctl certify` of the certify file `path` into `out`, or of share `shard` = `(K, N)` of it
/// into a part folder: the certificate (`certificate.json`'s text), issued or refused, or None
/// for a part.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, set=None, plots=false, shard=None))]
pub(crate) fn certify(
    py: Python<'_>,
    path: std::path::PathBuf,
    out: std::path::PathBuf,
    threads: Option<i64>,
    set: Option<&Bound<'_, PyAny>>,
    plots: bool,
    shard: Option<(i64, i64)>,
) -> PyResult<Option<String>> {
    let sets = set_strings(py, set)?;
    let threads = at_least_one(py, "threads", threads, "every core")?;
    let shard = shard_of(py, shard)?;
    let certified = py
        .detach(|| {
            ppctl::certify::run(&ppctl::study::Options {
                path: &path,
                out: &out,
                threads,
                resume: false,
                plots,
                shard,
                keep_trajectories: 0,
                sets: &sets,
                stop: None,
                feedback: &ppctl::Silent,
            })
        })
        .map_err(|e| command_error(py, &e))?;
    match certified {
        ppctl::certify::Certified::Part { .. } => Ok(None),
        ppctl::certify::Certified::Done { certificate, .. } => serde_json::to_string(&certificate)
            .map(Some)
            .map_err(|e| PyRuntimeError::new_err(e.to_string())),
    }
}

/// `ppctl certify merge`: the part folders `parts` joined into `out` and certified; the
/// certificate's text.
#[pyfunction]
#[pyo3(signature = (parts, out, plots=false))]
pub(crate) fn certify_merge(
    py: Python<'_>,
    parts: Vec<std::path::PathBuf>,
    out: std::path::PathBuf,
    plots: bool,
) -> PyResult<String> {
    let c = py
        .detach(|| ppctl::certify::merged(&parts, &out, plots))
        .map_err(|e| command_error(py, &e))?;
    serde_json::to_string(&c).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}
