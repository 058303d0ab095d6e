//! `run` and `check` of a scenario, as `ppctl run` and `ppctl check` do them, and the names
//! of the metrics.

use numpy::PyArray1;
use ppctl_lab::scenario::Scenario;
use ppctl_sim::metrics;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::args::set_strings;
use crate::convert::{scenario_dict, scenario_tree};
use crate::errors::{scenario_error, start_error, violation_kwargs};

/// Runs a scenario. `kind` says what `source` is: `"path"`, `"text"` (TOML) or `"dict"`;
/// `set` overrides keys. Returns a dict: `names`, `columns` (float64 arrays), `outcome`,
/// `reason`, `violation`, `funnel_left_at`, `ended_at`, `stage`, `metrics` (with `partial`),
/// `scenario`, `ts`, `final_band`, `steps`, `provenance`, `origin`. `extra` is applied after `set`.
#[pyfunction]
#[pyo3(signature = (kind, source, set=None, extra=None))]
pub(crate) fn run<'py>(
    py: Python<'py>,
    kind: &str,
    source: &Bound<'py, PyAny>,
    set: Option<&Bound<'py, PyAny>>,
    extra: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = resolve(py, kind, source, set, extra)?;
    let mut built = scenario.build().map_err(|e| scenario_error(py, &e))?;
    // The run and its report as `ppctl run` makes them (metrics.json's fields).
    let measured = py
        .detach(|| ppctl_lab::report::run(&scenario, &mut built))
        .map_err(|e| start_error(py, &e))?;
    let (run, report) = (measured.run, measured.report);
    let out = PyDict::new(py);
    out.set_item("outcome", report.verdict.outcome.name())?;
    out.set_item("reason", &report.reason)?;
    out.set_item(
        "violation",
        match &run.outcome {
            Err(e) => violation_kwargs(py, e)?,
            Ok(()) => None,
        },
    )?;
    out.set_item("funnel_left_at", report.verdict.funnel_left_at)?;
    out.set_item("ended_at", report.verdict.ended_at)?;
    out.set_item("stage", report.verdict.stage)?;
    out.set_item("steps", report.steps)?;
    let p = PyDict::new(py);
    p.set_item("overrides", &report.provenance.overrides)?;
    p.set_item("integrator", &report.provenance.integrator)?;
    p.set_item("sampling", &report.provenance.sampling)?;
    p.set_item("noise", &report.provenance.noise)?;
    out.set_item("provenance", p)?;
    let metrics = match &report.metrics {
        Some(m) => {
            // In the order of metrics.json, None where undefined.
            let d = PyDict::new(py);
            for (name, value) in metrics::Metrics::NAMES.iter().zip(m.values()) {
                d.set_item(name, value)?;
            }
            d.set_item("partial", m.partial)?;
            d.into_any()
        }
        None => py.None().into_bound(py),
    };
    out.set_item("metrics", metrics)?;
    out.set_item("ts", report.ts)?;
    out.set_item("final_band", report.final_band)?;
    out.set_item("scenario", scenario_dict(py, &scenario)?)?;
    out.set_item("origin", &scenario.origin)?;
    let (names, columns) = run.trajectory.into_columns();
    out.set_item("names", names)?;
    let arrays = PyList::empty(py);
    for c in columns {
        arrays.append(PyArray1::from_vec(py, c))?;
    }
    out.set_item("columns", arrays)?;
    Ok(out)
}

/// Reads, overrides and validates a scenario without running it (`ppctl check`); returns
/// the resolved scenario as a dict and as TOML text.
#[pyfunction]
#[pyo3(signature = (kind, source, set=None, extra=None))]
pub(crate) fn check<'py>(
    py: Python<'py>,
    kind: &str,
    source: &Bound<'py, PyAny>,
    set: Option<&Bound<'py, PyAny>>,
    extra: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, String)> {
    let scenario = resolve(py, kind, source, set, extra)?;
    scenario.build().map_err(|e| scenario_error(py, &e))?;
    Ok((scenario_dict(py, &scenario)?, scenario.to_toml()))
}

/// The names of the metrics, in the order of `metrics.json`.
#[pyfunction]
pub(crate) fn metric_names() -> Vec<&'static str> {
    metrics::Metrics::NAMES.to_vec()
}

/// A scenario read, overridden, resolved and validated, as `ppctl check` does it.
/// `extra` (the `integrator=` shorthand) is applied after `set`.
fn resolve(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
    set: Option<&Bound<'_, PyAny>>,
    extra: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let (tree, origin) = scenario_tree(py, kind, source)?;
    let mut sets = set_strings(py, set)?;
    sets.extend(set_strings(py, extra)?);
    let scenario =
        Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(py, &e))?;
    // What `ppctl run` prints as a warning is a Python warning here (a UserWarning, which the
    // caller filters as any other).
    for w in scenario.warnings() {
        let message = std::ffi::CString::new(w).unwrap_or_default();
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &message,
            1,
        )?;
    }
    Ok(scenario)
}
