//! Rust errors raised as the exception classes of `ppctl._errors` (`python/ppctl/_errors.py`),
//! which carry the key, the value and the message of every problem.

use ppctl_core::CoreError;
use ppctl_lab::scenario::{Problem, ScenarioError};
use ppctl_sim::SimError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

/// The exception class `name` of `ppctl._errors`, raised with `args` and `kwargs`.
pub(crate) fn raise(
    py: Python<'_>,
    name: &str,
    message: String,
    kwargs: &Bound<'_, PyDict>,
) -> PyErr {
    let made = py
        .import("ppctl._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|class| class.call((message,), Some(kwargs)));
    match made {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => e,
    }
}

/// A [`ScenarioError`] as `ppctl.ScenarioError`: the first problem's key, value and message,
/// every problem in `problems`, and for a TOML syntax error the line and column.
pub(crate) fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
    let build = || -> PyResult<Bound<'_, PyDict>> {
        let kw = PyDict::new(py);
        match e {
            ScenarioError::Io { file, message } => {
                kw.set_item("file", file)?;
                kw.set_item("detail", message)?;
                kw.set_item("problems", PyList::empty(py))?;
            }
            ScenarioError::Syntax {
                file,
                line,
                column,
                message,
            } => {
                kw.set_item("file", file)?;
                kw.set_item("line", line)?;
                kw.set_item("column", column)?;
                kw.set_item("detail", message)?;
                kw.set_item("problems", PyList::empty(py))?;
            }
            ScenarioError::Invalid { file, problems } => {
                kw.set_item("file", file)?;
                let list = PyList::empty(py);
                for p in problems {
                    list.append(problem_tuple(py, p)?)?;
                }
                kw.set_item("problems", list)?;
            }
        }
        Ok(kw)
    };
    match build() {
        Ok(kw) => raise(py, "ScenarioError", e.to_string(), &kw),
        Err(err) => err,
    }
}

fn problem_tuple<'py>(py: Python<'py>, p: &Problem) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, [&p.key, &p.value, &p.message])
}

/// Problems found in the Python arguments themselves (a value TOML cannot hold, a `set` of
/// the wrong type), reported like the scenario's own.
pub(crate) fn invalid(py: Python<'_>, origin: &str, problems: Vec<Problem>) -> PyErr {
    scenario_error(
        py,
        &ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        },
    )
}

/// A violation's fields as keyword arguments of `ppctl.FunnelViolated`.
pub(crate) fn violation_kwargs<'py>(
    py: Python<'py>,
    e: &SimError,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    if let SimError::Core(CoreError::FunnelViolated {
        t,
        stage,
        error,
        lower,
        upper,
    }) = e
    {
        let kw = PyDict::new(py);
        kw.set_item("t", t)?;
        kw.set_item("stage", stage.number())?;
        kw.set_item("error", error)?;
        kw.set_item("lower", lower)?;
        kw.set_item("upper", upper)?;
        Ok(Some(kw))
    } else {
        Ok(None)
    }
}

/// An error that stopped a run before its first step (`ppctl_lab::report::run`'s, which names the
/// scenario): `FunnelViolated` for $e(0)$ outside the funnel, `SimulationError` otherwise.
pub(crate) fn start_error(py: Python<'_>, e: &ppctl_lab::report::CouldNotStart) -> PyErr {
    let message = e.to_string();
    match violation_kwargs(py, &e.source) {
        Ok(Some(kw)) => raise(py, "FunnelViolated", message, &kw),
        Ok(None) => raise(py, "SimulationError", message, &PyDict::new(py)),
        Err(err) => err,
    }
}

/// An error of a command (`compare`, `study`, `reproduce`): `ScenarioError` if it is the
/// user's input, as the command line's exit code 2, `SimulationError` otherwise.
pub(crate) fn command_error(py: Python<'_>, e: &anyhow::Error) -> PyErr {
    if let Some(s) = e.chain().find_map(|c| c.downcast_ref::<ScenarioError>()) {
        return scenario_error(py, s);
    }
    let text = format!("{e:#}");
    if e.chain().any(|c| c.is::<ppctl::BadInput>()) {
        let kw = PyDict::new(py);
        return match kw.set_item("problems", PyList::empty(py)) {
            Ok(()) => raise(py, "ScenarioError", text, &kw),
            Err(err) => err,
        };
    }
    raise(py, "SimulationError", text, &PyDict::new(py))
}
