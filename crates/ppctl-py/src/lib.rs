//! `ppctl._ppctl`: the Rust half of the Python package `ppctl`.
//!
//! A scenario comes in as a path, TOML text or a Python dict, goes through the same steps as
//! `ppctl run` (TOML tree → overrides → [`Scenario::from_tree`] → [`Scenario::build`] →
//! `ppctl_lab::report::run`, the command line's run and metrics) with the GIL released while it
//! simulates, and goes back as a dict of plain Python values and numpy arrays that
//! `python/ppctl/__init__.py` wraps in a `Run`. Errors are raised as the exception classes of `ppctl._errors`, which
//! carry the key, the value and the message of every problem.

use numpy::PyArray1;
use ppctl_core::CoreError;
use ppctl_lab::scenario::{parse_tree, Problem, Scenario, ScenarioError};
use ppctl_sim::metrics;
use ppctl_sim::SimError;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// The exception class `name` of `ppctl._errors`, raised with `args` and `kwargs`.
fn raise(py: Python<'_>, name: &str, message: String, kwargs: &Bound<'_, PyDict>) -> PyErr {
    let made = py
        .import("ppctl._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|class| class.call((message,), Some(kwargs)));
    match made {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => e,
    }
}

fn problem_tuple<'py>(py: Python<'py>, p: &Problem) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, [&p.key, &p.value, &p.message])
}

/// A [`ScenarioError`] as `ppctl.ScenarioError`: the first problem's key, value and message,
/// every problem in `problems`, and for a TOML syntax error the line and column.
fn scenario_error(py: Python<'_>, e: &ScenarioError) -> PyErr {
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

/// Problems found in the Python arguments themselves (a value TOML cannot hold, a `set` of
/// the wrong type), reported like the scenario's own.
fn invalid(py: Python<'_>, origin: &str, problems: Vec<Problem>) -> PyErr {
    scenario_error(
        py,
        &ScenarioError::Invalid {
            file: origin.to_string(),
            problems,
        },
    )
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A Python value as TOML: bool, int, float, str, list/tuple, dict with str keys. `key` names
/// it in the problem if it is none of these.
fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> Result<toml::Value, Problem> {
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

fn dict_to_table(d: &Bound<'_, PyDict>, prefix: &str) -> Result<toml::Table, Problem> {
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

/// The TOML tree of a scenario given as `kind` (`"path"`, `"text"`, `"dict"`) and where it
/// came from, for messages.
fn scenario_tree(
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
            let tree = parse_tree(&text, &origin).map_err(|e| scenario_error(py, &e))?;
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
    Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(py, &e))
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

/// The resolved scenario as a dict, every default written out.
fn scenario_dict<'py>(py: Python<'py>, scenario: &Scenario) -> PyResult<Bound<'py, PyAny>> {
    let value = toml::Value::try_from(&scenario.spec).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("cannot write the scenario: {e}"))
    })?;
    toml_to_py(py, &value)
}

/// A violation's fields as keyword arguments of `ppctl.FunnelViolated`.
fn violation_kwargs<'py>(py: Python<'py>, e: &SimError) -> PyResult<Option<Bound<'py, PyDict>>> {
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
fn start_error(py: Python<'_>, e: &ppctl_lab::report::CouldNotStart) -> PyErr {
    let message = e.to_string();
    match violation_kwargs(py, &e.source) {
        Ok(Some(kw)) => raise(py, "FunnelViolated", message, &kw),
        Ok(None) => raise(py, "SimulationError", message, &PyDict::new(py)),
        Err(err) => err,
    }
}

/// Runs a scenario. `kind` says what `source` is: `"path"`, `"text"` (TOML) or `"dict"`;
/// `set` overrides keys. Returns a dict: `names`, `columns` (float64 arrays), `outcome`,
/// `reason`, `violation`, `funnel_left_at`, `ended_at`, `stage`, `metrics` (with `partial`),
/// `scenario`, `ts`, `final_band`, `steps`, `provenance`, `origin`. `extra` is applied after `set`.
#[pyfunction]
#[pyo3(signature = (kind, source, set=None, extra=None))]
fn run<'py>(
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
fn check<'py>(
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
fn metric_names() -> Vec<&'static str> {
    metrics::Metrics::NAMES.to_vec()
}

/// An error of a command (`compare`, `study`, `reproduce`): `ScenarioError` if it is the
/// user's input, as the command line's exit code 2, `SimulationError` otherwise.
fn command_error(py: Python<'_>, e: &anyhow::Error) -> PyErr {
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

/// `set` as `key=value` strings, the way `--set` takes them: a dict `{key: value}` with its
/// values written as TOML (None as `key=`, which restores the default), a list of
/// `"key=value"` strings, or one such string. The one reading of `set`, for a run and for
/// the commands.
fn set_strings(py: Python<'_>, set: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(set) = set.filter(|s| !s.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(d) = set.cast::<PyDict>() {
        let mut out = Vec::new();
        let mut problems = Vec::new();
        for (k, v) in d.iter() {
            let key: String = match k.extract() {
                Ok(key) => key,
                Err(_) => {
                    problems.push(Problem {
                        key: "set".into(),
                        value: k
                            .repr()
                            .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
                        message: "a key of `set` must be a string, e.g. \"controller.ts\"".into(),
                    });
                    continue;
                }
            };
            if v.is_none() {
                out.push(format!("{key}="));
                continue;
            }
            match to_toml(&v, &key) {
                Ok(value) => out.push(format!("{key}={value}")),
                Err(p) => problems.push(p),
            }
        }
        if !problems.is_empty() {
            return Err(invalid(py, "set", problems));
        }
        return Ok(out);
    }
    if let Ok(s) = set.extract::<String>() {
        return Ok(vec![s]);
    }
    set.extract::<Vec<String>>().map_err(|_| {
        invalid(
            py,
            "set",
            vec![Problem {
                key: "set".into(),
                value: set
                    .repr()
                    .map_or_else(|_| "?".into(), |r| r.to_string_lossy().into_owned()),
                message: format!(
                    "`set` is a {}; allowed: a dict {{\"key\": value}}, a list of \"key=value\" \
                     strings, or None",
                    type_name(set)
                ),
            }],
        )
    })
}

/// `ppctl compare`: runs the scenario file `path` with `controllers` (None: its `[compare]`
/// list or every kind that fits), writes `out` (figures with `plots`).
#[pyfunction]
#[pyo3(signature = (path, out, controllers=None, set=None, plots=false, tune=None))]
fn compare(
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
/// given as `kind` and `source` (as for [`run`]), run with `controllers` and `set`.
#[pyfunction]
#[pyo3(signature = (kind, source, controllers=None, set=None, tune=None))]
fn compare_table(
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

/// `ppctl study`: runs the study file `path` into `out` on `threads` threads (None: every
/// core), figures with `plots`.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, set=None, plots=false))]
fn study(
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

/// `(k, n)` as a shard, refused as `--shard K/N` is unless $1 \le k \le n$.
fn shard_of(py: Python<'_>, shard: Option<(i64, i64)>) -> PyResult<Option<ppctl::study::Shard>> {
    match shard {
        None => Ok(None),
        Some((k, n)) if k >= 1 && k <= n => Ok(Some(ppctl::study::Shard {
            k: k as u64,
            n: n as u64,
        })),
        Some((k, n)) => Err(invalid(
            py,
            "(arguments)",
            vec![Problem {
                key: "shard".into(),
                value: format!("({k}, {n})"),
                message: "must be (K, N) with 1 <= K <= N".into(),
            }],
        )),
    }
}

/// `ppctl study --shard K/N`: share `shard` = `(K, N)` of the study file `path` into the part
/// folder `out`, for [`study_merge`].
#[pyfunction]
#[pyo3(signature = (path, out, shard, threads=None, set=None))]
fn study_part(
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
fn study_merge(
    py: Python<'_>,
    parts: Vec<std::path::PathBuf>,
    out: std::path::PathBuf,
    plots: bool,
) -> PyResult<()> {
    py.detach(|| ppctl::study::merge(&parts, &out, plots))
        .map(drop)
        .map_err(|e| command_error(py, &e))
}

/// `ppctl certify` of the certify file `path` into `out`, or of share `shard` = `(K, N)` of it
/// into a part folder: the certificate (`certificate.json`'s text), issued or refused, or None
/// for a part.
#[pyfunction]
#[pyo3(signature = (path, out, threads=None, set=None, plots=false, shard=None))]
fn certify(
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
fn certify_merge(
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

/// A study's runs table (`runs.csv`'s text) and summary (`summary.json`'s text, without the
/// wall time), without writing a file: the study file `path` with `set`, run on `threads`
/// threads (None: every core).
#[pyfunction]
#[pyo3(signature = (path, threads=None, set=None))]
fn study_tables(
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

/// `ppctl tune` / `ppctl falsify` (`mode`) of the file `path` into `out`: its summary
/// (`summary.json`'s text), whatever it found.
#[pyfunction]
#[pyo3(signature = (mode, path, out, budget=None, threads=None, set=None, plots=false, seed=None))]
#[allow(clippy::too_many_arguments)]
fn search(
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
fn search_tables(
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

/// `threads` or `budget` (`key`) as a count: below 1 (a Python int may be negative) refused as
/// the command line refuses it, naming the value; `none` says what None means.
fn at_least_one(
    py: Python<'_>,
    key: &str,
    value: Option<i64>,
    none: &str,
) -> PyResult<Option<usize>> {
    match value {
        None => Ok(None),
        Some(v) if v >= 1 => Ok(usize::try_from(v).ok()),
        Some(v) => Err(invalid(
            py,
            "(arguments)",
            vec![Problem {
                key: key.into(),
                value: v.to_string(),
                message: format!("must be at least 1, or None for {none}"),
            }],
        )),
    }
}

/// `ppctl reproduce`: the paper's Section 4 into `out`.
#[pyfunction]
fn reproduce(py: Python<'_>, out: std::path::PathBuf) -> PyResult<()> {
    py.detach(|| {
        let reproduced = ppctl::reproduce::reproduce(&out)?;
        reproduced
            .failure
            .map_or(Ok(()), |why| Err(anyhow::Error::msg(why)))
    })
    .map_err(|e| command_error(py, &e))
}

/// A scenario given as TOML text or a dict, as TOML text (not resolved: a `[compare]` section
/// stays), for the commands that read files.
#[pyfunction]
fn tree_to_toml(py: Python<'_>, tree: &Bound<'_, PyDict>) -> PyResult<String> {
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

#[pymodule]
fn _ppctl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(metric_names, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(compare_table, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(study_tables, m)?)?;
    m.add_function(wrap_pyfunction!(study_part, m)?)?;
    m.add_function(wrap_pyfunction!(study_merge, m)?)?;
    m.add_function(wrap_pyfunction!(certify, m)?)?;
    m.add_function(wrap_pyfunction!(certify_merge, m)?)?;
    m.add_function(wrap_pyfunction!(search, m)?)?;
    m.add_function(wrap_pyfunction!(search_tables, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(tree_to_toml, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
