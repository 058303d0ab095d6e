//! Python values ↔ TOML: a scenario given as a path, TOML text or a dict becomes the TOML tree
//! the command line reads, and a resolved scenario goes back as a dict.

use ppctl_lab::scenario::{parse_tree, Problem, Scenario, ScenarioError};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::errors::{invalid, scenario_error};

pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A Python value as TOML: bool, int, float, str, list/tuple, dict with str keys. `key` names
/// it in the problem if it is none of these.
pub(crate) fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> Result<toml::Value, Problem> {
    let problem = |message: String| Problem {
        key: key.to_string(),
        value: obj
            .repr()
            .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
        message,
    };
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| problem("an integer beyond the 64-bit range TOML allows".into()));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if obj.is_instance_of::<PyString>() {
        return obj
            .extract::<String>()
            .map(toml::Value::String)
            .map_err(|_| problem("a string that is not valid UTF-8".into()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return dict_to_table(d, key).map(toml::Value::Table);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in obj
            .try_iter()
            .map_err(|_| problem("cannot be iterated".into()))?
            .enumerate()
        {
            let item = item.map_err(|_| problem("cannot be iterated".into()))?;
            items.push(to_toml(&item, &format!("{key}.{i}"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and other numbers: anything that converts to a float.
    if let Ok(f) = obj.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    Err(problem(format!(
        "a value of type {} cannot be written in TOML; allowed: bool, int, float, str, list, dict",
        type_name(obj)
    )))
}

pub(crate) fn dict_to_table(d: &Bound<'_, PyDict>, prefix: &str) -> Result<toml::Table, Problem> {
    let mut table = toml::Table::new();
    for (k, v) in d.iter() {
        let name: String = k.extract().map_err(|_| Problem {
            key: prefix.to_string(),
            value: k
                .repr()
                .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
            message: "a key that is not a string; TOML keys are strings".into(),
        })?;
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        if v.is_none() {
            // None leaves the key out, so it takes its default.
            continue;
        }
        table.insert(name, to_toml(&v, &key)?);
    }
    Ok(table)
}

/// A TOML value as a Python object (dates as their TOML text).
fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let list = PyList::empty(py);
            for item in a {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, item) in t {
                d.set_item(k, toml_to_py(py, item)?)?;
            }
            d.into_any()
        }
    })
}

/// The TOML tree of a scenario given as `kind` (`"path"`, `"text"`, `"dict"`) and where it
/// came from, for messages.
pub(crate) fn scenario_tree(
    py: Python<'_>,
    kind: &str,
    source: &Bound<'_, PyAny>,
) -> PyResult<(toml::Table, String)> {
    match kind {
        "path" => {
            let path: std::path::PathBuf = source.extract()?;
            let origin = path.display().to_string();
            let text = std::fs::read_to_string(&path).map_err(|e| {
                scenario_error(
                    py,
                    &ScenarioError::Io {
                        file: origin.clone(),
                        message: e.to_string(),
                    },
                )
            })?;
            let mut tree = parse_tree(&text, &origin).map_err(|e| scenario_error(py, &e))?;
            // A plant FMU's relative path starts at the file's folder, as on the command line.
            let dir = path.parent().unwrap_or(std::path::Path::new(""));
            ppctl_lab::scenario::anchor_paths(&mut tree, dir);
            Ok((tree, origin))
        }
        "text" => {
            let text: String = source.extract()?;
            let origin = "<string>".to_string();
            let tree = parse_tree(&text, &origin).map_err(|e| scenario_error(py, &e))?;
            Ok((tree, origin))
        }
        "dict" => {
            let origin = "<dict>".to_string();
            let d = source.cast::<PyDict>()?;
            let tree = dict_to_table(d, "").map_err(|p| invalid(py, &origin, vec![p]))?;
            Ok((tree, origin))
        }
        other => Err(PyTypeError::new_err(format!(
            "scenario kind {other:?}: expected path, text or dict"
        ))),
    }
}

/// The resolved scenario as a dict, every default written out.
pub(crate) fn scenario_dict<'py>(
    py: Python<'py>,
    scenario: &Scenario,
) -> PyResult<Bound<'py, PyAny>> {
    let value = toml::Value::try_from(&scenario.spec).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write the scenario: {e}"))
    })?;
    toml_to_py(py, &value)
}

/// A scenario given as TOML text or a dict, as TOML text (not resolved: a `[compare]` section
/// stays), for the commands that read files.
#[pyfunction]
pub(crate) fn tree_to_toml(py: Python<'_>, tree: &Bound<'_, PyDict>) -> PyResult<String> {
    let table = dict_to_table(tree, "").map_err(|p| invalid(py, "<dict>", vec![p]))?;
    toml::to_string(&table).map_err(|e| {
        invalid(
            py,
            "<dict>",
            vec![Problem {
                key: "(scenario)".into(),
                value: "(dict)".into(),
                message: format!("cannot be written as TOML: {e}"),
            }],
        )
    })
}
