//! The JSON API of `ppctl serve`, over the library the command line uses: a run here is the run
//! `ppctl run SCENARIO --set …` makes, sample for sample.
//!
//! | route | answer |
//! |---|---|
//! | `GET /api/scenarios` | `[{name, origin, description}]` |
//! | `GET /api/kinds` | `[{name, summary, orders: [lo, hi]}]`: the controller kinds of the registry ([`KINDS`]), in its order |
//! | `GET /api/keys?scenario=NAME&set=JSON` | `{keys, limits}`: `keys` what `ppctl keys --json` prints for it (with `--set`; a row's `slider` says whether the page gives it one), `limits` the server's ([`limits::json`]) |
//! | `POST /api/run` | `{outcome, describe, reason, funnel_left_at, ended_at, end_mark, stage, metrics, ts, provenance, names, columns: {t: […], e: […], …}, scenario}` (`names` in `trajectory.csv`'s order, `scenario` the resolved TOML, `ts` the funnel's $t_s$) |
//! | `POST /api/compare` | `{rows, funnel: {t, lower, upper}, laws: [{name, outcome, describe, reason, funnel_left_at, ended_at, end_mark, stage, metrics, ts, t, e, x1, u}]}` |
//! | `POST /api/tune` | `{values, set, budget, seed, evaluations, feasible_found, feasible, best, objective, objective_weights, violation, constraints, outcome, describe, iae, peak_abs_u, metrics}`: the search `ppctl tune SCENARIO.toml --budget N` makes ([`tune`]) |
//!
//! A run's body: `{"scenario": NAME or TOML text, "set": {KEY: VALUE}, "page": ID}`; a
//! comparison's adds `"controllers": [NAME, …]`, a search's `"budget": N` (at most
//! [`limits::MAX_TUNE_BUDGET`], [`limits::TUNE_BUDGET`] if not given). `set`'s values are JSON
//! numbers, strings, booleans, arrays or objects, written as TOML (`null` restores the default,
//! as `--set KEY=`). `page` names the page asking: its next request cuts this one.
//!
//! Errors, each `{"error", "key"?}` ([`ApiError`]): 400 with the key for bad JSON, an unknown
//! scenario, a key or a value the scenario refuses (the key as `ppctl run` names it), or a
//! request over the [`limits`]; 413 for a body over the limit; 503 for a run or a search over
//! the time limit or no free run; 409 for a run or a search superseded by the same page's next
//! request.

use super::error::{self, ApiError};
use super::{limits, State};
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{Query, State as Shared};
use axum::http::StatusCode;
use axum::Json;
use ppctl_lab::compare::Comparison;
use ppctl_lab::report::{self, Measured};
use ppctl_lab::scenario::controllers::KINDS;
use ppctl_lab::scenario::{parse_tree, Scenario, ScenarioError};
use ppctl_sim::closed_loop::Stop;
use ppctl_sim::SimError;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;
use tokio::sync::OwnedSemaphorePermit;

/// A scenario's error as the API gives it: the message `ppctl run` prints, and the key of its
/// first problem.
fn scenario_error(e: &ScenarioError) -> ApiError {
    let key = match e {
        ScenarioError::Invalid { problems, .. } => problems.first().map(|p| p.key.as_str()),
        _ => Some("scenario"),
    };
    ApiError::bad(e.to_string(), key)
}

type Answer = Result<Json<Value>, ApiError>;

pub async fn scenarios(Shared(state): Shared<Arc<State>>) -> Answer {
    let list: Vec<Value> = state
        .catalogue
        .entries
        .iter()
        .map(|e| {
            let description = state
                .catalogue
                .text(&e.name)
                .and_then(Result::ok)
                .and_then(|(text, _)| toml::from_str::<toml::Table>(&text).ok())
                .and_then(|t| {
                    t.get("description")
                        .and_then(|d| d.as_str())
                        .map(str::to_string)
                });
            json!({ "name": e.name, "origin": e.origin, "description": description })
        })
        .collect();
    Ok(Json(Value::Array(list)))
}

/// `GET /api/kinds`: the controller kinds a scenario may name, so that the page lists what the
/// registry has rather than a list of its own.
pub async fn kinds() -> Answer {
    let list: Vec<Value> = KINDS
        .iter()
        .map(|k| {
            let orders = [k.orders.0, k.orders.1];
            json!({ "name": k.name, "summary": k.summary, "orders": orders })
        })
        .collect();
    Ok(Json(Value::Array(list)))
}

/// `GET /api/keys?scenario=NAME&set=JSON`: `set` as in a run's body, optional.
#[derive(Deserialize)]
pub struct KeysQuery {
    #[serde(default)]
    scenario: Option<String>,
    #[serde(default)]
    set: Option<String>,
}

pub async fn keys(
    Shared(state): Shared<Arc<State>>,
    q: Result<Query<KeysQuery>, QueryRejection>,
) -> Answer {
    let Query(q) = q.map_err(error::query)?;
    let name = q.scenario.ok_or_else(|| {
        ApiError::bad(
            "no scenario: GET /api/keys?scenario=NAME (a name of /api/scenarios)",
            Some("scenario"),
        )
    })?;
    let set: Map<String, Value> = match q.set.as_deref() {
        None | Some("") => Map::new(),
        Some(text) => serde_json::from_str(text)
            .map_err(|e| ApiError::bad(format!("`set` is not a JSON object: {e}"), Some("set")))?,
    };
    let sets = set_strings(&set)?;
    let (tree, origin) = scenario_tree(&state, &name, &sets)?;
    let scenario =
        Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(&e))?;
    let rows = ppctl_lab::scenario::keys::of_scenario(&scenario.resolved_tree());
    Ok(Json(json!({
        "keys": serde_json::to_value(rows).map_err(|e| ApiError::bad(e.to_string(), None))?,
        "limits": limits::json(state.time_limit),
    })))
}

/// The body of `POST /api/run`, `POST /api/compare` and `POST /api/tune`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    scenario: String,
    #[serde(default)]
    set: Map<String, Value>,
    #[serde(default)]
    page: Option<String>,
    /// `/api/compare`'s.
    #[serde(default)]
    controllers: Option<Vec<String>>,
    /// `/api/tune`'s: any JSON, so that a value that is not a count is refused by its key.
    #[serde(default)]
    budget: Option<Value>,
}

impl Request {
    /// 400 for a key of another route's body than `route`'s: `controllers` is
    /// `/api/compare`'s, `budget` `/api/tune`'s.
    fn only_for(&self, route: &str) -> Result<(), ApiError> {
        for (key, given, of) in [
            ("controllers", self.controllers.is_some(), "/api/compare"),
            ("budget", self.budget.is_some(), "/api/tune"),
        ] {
            if given && of != route {
                return Err(ApiError::bad(
                    format!("`{key}` is a key of {of}"),
                    Some(key),
                ));
            }
        }
        Ok(())
    }
}

/// `body` as a [`Request`], or 400 naming what is wrong.
fn request(body: &[u8]) -> Result<Request, ApiError> {
    serde_json::from_slice(body).map_err(|e| {
        ApiError::bad(
            format!(
                "the body is not a request ({e}); send {{\"scenario\": NAME or TOML text, \
                 \"set\": {{KEY: VALUE}}}}"
            ),
            Some("body"),
        )
    })
}

/// A scenario by name, or given as TOML text: its tree and origin. `sets` are the request's
/// overrides, looked at for one thing only: no request makes the server load a binary. A
/// plant FMU comes from a scenario given on the command line, at the path its file names; a
/// scenario sent as text that names an FMU, and a `set` that makes a plant an FMU or moves its
/// path, are refused.
fn scenario_tree(
    state: &State,
    scenario: &str,
    sets: &[String],
) -> Result<(toml::Table, String), ApiError> {
    let (tree, origin, sent) = scenario_text_tree(state, scenario)?;
    let mut after = tree.clone();
    // A bad set is reported where the scenario is read; here only its effect on the plant counts.
    let _ = ppctl_lab::scenario::apply_sets(&mut after, sets);
    let fmu = |t: &toml::Table| {
        let plant = t.get("plant")?.as_table()?;
        (plant.get("kind")?.as_str()? == "fmu").then(|| plant.get("path").cloned())
    };
    match (fmu(&tree), fmu(&after)) {
        (_, None) => {}
        (Some(before), Some(now)) if !sent && before == now => {}
        _ => {
            return Err(ApiError::bad(
                "a plant FMU comes only from a scenario given on the command line \
                 (`ppctl serve SCENARIO.toml`), at the path its file names: the page cannot \
                 make the server load a binary"
                    .to_string(),
                Some("plant.kind"),
            ))
        }
    }
    Ok((tree, origin))
}

/// The scenario's tree, its origin, and whether it was sent as text (not from the catalogue).
fn scenario_text_tree(
    state: &State,
    scenario: &str,
) -> Result<(toml::Table, String, bool), ApiError> {
    let mut sent = false;
    let (text, origin) = match state.catalogue.text(scenario) {
        Some(Ok(found)) => found,
        Some(Err(e)) => return Err(ApiError::bad(e, Some("scenario"))),
        None if scenario.contains('\n') || scenario.contains('=') => {
            sent = true;
            (scenario.to_string(), "(scenario sent)".to_string())
        }
        None => {
            let names: Vec<&str> = state
                .catalogue
                .entries
                .iter()
                .map(|e| e.name.as_str())
                .collect();
            return Err(ApiError::bad(
                format!(
                    "no scenario named {scenario:?}: one of {}, or the TOML text of one",
                    names.join(", ")
                ),
                Some("scenario"),
            ));
        }
    };
    let mut tree = parse_tree(&text, &origin).map_err(|e| scenario_error(&e))?;
    if !sent {
        // A file of the catalogue: its FMU path starts at its folder, as on the command line.
        let dir = std::path::Path::new(&origin)
            .parent()
            .unwrap_or(std::path::Path::new(""));
        ppctl_lab::scenario::anchor_paths(&mut tree, dir);
    }
    Ok((tree, origin, sent))
}

/// `set` as `--set` strings: each value written as TOML.
fn set_strings(set: &Map<String, Value>) -> Result<Vec<String>, ApiError> {
    set.iter()
        .map(|(key, value)| {
            if value.is_null() {
                return Ok(format!("{key}="));
            }
            let toml_value: toml::Value = serde_json::from_value(value.clone()).map_err(|e| {
                ApiError::bad(
                    format!("{key} = {value}: not a TOML value ({e})"),
                    Some(key),
                )
            })?;
            Ok(format!("{key}={toml_value}"))
        })
        .collect()
}

/// A run in flight, for as long as its request is: dropped (answered, or its client gone), it
/// cuts the run, which then ends within a few milliseconds, and forgets it as its page's.
struct InFlight {
    state: Arc<State>,
    page: Option<String>,
    cancel: Arc<AtomicBool>,
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
        if let (Some(page), Ok(mut in_flight)) = (&self.page, self.state.in_flight.lock()) {
            if in_flight
                .get(page)
                .is_some_and(|f| Arc::ptr_eq(f, &self.cancel))
            {
                in_flight.remove(page);
            }
        }
    }
}

/// Registers the page's run, cutting the page's run in flight, and waits for a free run (at
/// most the time limit): the permit (for the thread that computes), the stop of the run, and
/// the request's hold on it.
async fn admit(
    state: &Arc<State>,
    page: Option<&str>,
) -> Result<(OwnedSemaphorePermit, Stop, InFlight), ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    if let Some(page) = page {
        if let Ok(mut in_flight) = state.in_flight.lock() {
            if let Some(old) = in_flight.insert(page.to_string(), cancel.clone()) {
                old.store(true, Ordering::Relaxed);
            }
        }
    }
    let held = InFlight {
        state: state.clone(),
        page: page.map(str::to_string),
        cancel: cancel.clone(),
    };
    let permit = tokio::time::timeout(state.time_limit, state.runs.clone().acquire_owned())
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                format!(
                    "busy: {} runs in flight for {} s; try again",
                    super::CONCURRENT_RUNS,
                    state.time_limit.as_secs_f64()
                ),
            )
        })?;
    let stop = Stop {
        deadline: Some(Instant::now() + state.time_limit),
        cancel: Some(cancel),
    };
    Ok((permit, stop, held))
}

/// A run the stop cut: 409 if the page's next run superseded it, 503 if over the time limit
/// (`limit`).
fn cut(run: &ppctl_sim::closed_loop::Run, limit: std::time::Duration) -> Option<ApiError> {
    match &run.outcome {
        Err(e @ SimError::Interrupted { why, .. }) if *why == "cancelled" => Some(ApiError::new(
            StatusCode::CONFLICT,
            format!("superseded by a newer run from the same page ({e})"),
        )),
        Err(e @ SimError::Interrupted { .. }) => Some(ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            format!("{e} of {} s", limit.as_secs_f64()),
        )),
        _ => None,
    }
}

/// Runs `work` on a blocking thread, which holds `permit` until it ends.
async fn blocking<T: Send + 'static>(
    permit: OwnedSemaphorePermit,
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(move || {
        let _permit = permit;
        work()
    })
    .await
    .unwrap_or_else(|e| {
        Err(ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("the run failed: {e}"),
        ))
    })
}

pub async fn run(Shared(state): Shared<Arc<State>>, body: Result<Bytes, BytesRejection>) -> Answer {
    let req = request(&body.map_err(error::body)?)?;
    let sets = set_strings(&req.set)?;
    let (tree, origin) = scenario_tree(&state, &req.scenario, &sets)?;
    req.only_for("/api/run")?;
    let scenario =
        Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(&e))?;
    limits::check(&[&scenario])?;
    let mut built = scenario.build().map_err(|e| scenario_error(&e))?;
    let (permit, stop, _held) = admit(&state, req.page.as_deref()).await?;
    let limit = state.time_limit;
    let answer = blocking(permit, move || {
        let ts = built.settling_time();
        let m = report::run_until(&scenario, &mut built, &stop)
            .map_err(|e| ApiError::bad(e.to_string(), None))?;
        if let Some(e) = cut(&m.run, limit) {
            return Err(e);
        }
        Ok(run_json(&scenario, &m, ts))
    })
    .await;
    answer.map(Json)
}

/// The outcome of a run, as both `/api/run` and each law of `/api/compare` give it: `end_mark`
/// is where a figure marks it (where it left its funnel, or stopped), `ts` the funnel's $t_s$.
fn outcome_json(m: &Measured, ts: Option<f64>) -> Map<String, Value> {
    let r = &m.report;
    let v = &r.verdict;
    [
        ("outcome", json!(v.outcome.name())),
        ("describe", json!(v.describe())),
        ("reason", json!(r.reason)),
        ("funnel_left_at", json!(v.funnel_left_at)),
        ("ended_at", json!(v.ended_at)),
        ("end_mark", json!(v.end_mark())),
        ("stage", json!(v.stage)),
        ("metrics", json!(r.metrics)),
        ("ts", json!(ts)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// A run as `/api/run` answers it.
fn run_json(scenario: &Scenario, m: &Measured, ts: Option<f64>) -> Value {
    let trajectory = &m.run.trajectory;
    let names = trajectory.names();
    let mut columns = Map::new();
    for name in names {
        let values = if name == "t" {
            trajectory.t()
        } else {
            trajectory.column(name).unwrap_or(&[])
        };
        columns.insert(name.clone(), json!(values));
    }
    let mut answer = outcome_json(m, ts);
    answer.insert("provenance".into(), json!(m.report.provenance.line()));
    answer.insert("names".into(), json!(names));
    answer.insert("columns".into(), Value::Object(columns));
    answer.insert(
        "scenario".into(),
        json!(toml::to_string(&scenario.resolved_tree()).unwrap_or_default()),
    );
    Value::Object(answer)
}

pub async fn compare(
    Shared(state): Shared<Arc<State>>,
    body: Result<Bytes, BytesRejection>,
) -> Answer {
    let req = request(&body.map_err(error::body)?)?;
    req.only_for("/api/compare")?;
    let sets = set_strings(&req.set)?;
    let (tree, origin) = scenario_tree(&state, &req.scenario, &sets)?;
    let comparison = Comparison::from_tree(tree, &origin, req.controllers.as_deref(), &sets)
        .map_err(|e| scenario_error(&e))?;
    let scenarios = comparison.scenarios().map_err(|e| scenario_error(&e))?;
    limits::check(&scenarios.iter().map(|(s, _)| s).collect::<Vec<_>>())?;
    let (permit, stop, _held) = admit(&state, req.page.as_deref()).await?;
    let limit = state.time_limit;
    let answer = blocking(permit, move || {
        use rayon::prelude::*;
        let measured: Vec<(Measured, Option<f64>)> = scenarios
            .into_par_iter()
            .map(|(s, mut built)| {
                let ts = built.settling_time();
                report::run_until(&s, &mut built, &stop).map(|m| (m, ts))
            })
            .collect::<Result<_, _>>()
            .map_err(|e| ApiError::bad(e.to_string(), None))?;
        if let Some(e) = measured.iter().find_map(|(m, _)| cut(&m.run, limit)) {
            return Err(e);
        }
        let (measured, ts): (Vec<Measured>, Vec<Option<f64>>) = measured.into_iter().unzip();
        let rows = comparison.rows(&measured);
        let column = |m: &Measured, name: &str| json!(m.run.trajectory.column(name).unwrap_or(&[]));
        let laws: Vec<Value> = comparison
            .entries
            .iter()
            .zip(&measured)
            .zip(ts)
            .map(|((e, m), ts)| {
                let mut law = outcome_json(m, ts);
                law.insert("name".into(), json!(e.name));
                law.insert("t".into(), json!(m.run.trajectory.t()));
                for name in ["e", "x1", "u"] {
                    law.insert(name.into(), column(m, name));
                }
                Value::Object(law)
            })
            .collect();
        // The funnel from the law that ran longest (one that stopped has fewer samples).
        let funnel = measured.iter().max_by_key(|m| m.run.trajectory.t().len()).map(|m| {
            json!({ "t": m.run.trajectory.t(), "lower": column(m, "lower"), "upper": column(m, "upper") })
        });
        Ok(json!({ "rows": rows, "funnel": funnel, "laws": laws }))
    })
    .await;
    answer.map(Json)
}

/// `POST /api/tune`: the search `ppctl tune SCENARIO.toml --budget N` makes of the scenario as
/// it stands, with the overrides (`ppctl_lab::tune::of_scenario`): its kind's main gains, the
/// funnel kept, its own values first. The answer's `values` are the best candidate's, keyed as
/// `controller.k.0`; `set` is the request's overrides with them in place, which the next run
/// takes to run that candidate. A search the stop cut is not answered as found: 409 if the
/// page's next request superseded it, 503 if over the time limit.
pub async fn tune(
    Shared(state): Shared<Arc<State>>,
    body: Result<Bytes, BytesRejection>,
) -> Answer {
    let req = request(&body.map_err(error::body)?)?;
    req.only_for("/api/tune")?;
    let sets = set_strings(&req.set)?;
    let (tree, origin) = scenario_tree(&state, &req.scenario, &sets)?;
    let budget = budget(req.budget.as_ref())?;
    let scenario = Scenario::from_tree_with_sets(tree.clone(), &origin, &sets)
        .map_err(|e| scenario_error(&e))?;
    limits::check_tune(&scenario, budget)?;
    let search = ppctl_lab::tune::of_scenario::tune_of_scenario(tree, &origin, &sets, Some(budget))
        .map_err(|e| scenario_error(&e))?;
    let resolved = scenario.resolved_tree();
    let (permit, stop, _held) = admit(&state, req.page.as_deref()).await?;
    let limit = state.time_limit;
    let answer = blocking(permit, move || {
        // Evaluations that finished before the stop asked: the others were cut.
        let whole = AtomicUsize::new(0);
        let done = |_: &[f64], _: &ppctl_lab::tune::Evaluation| {
            if stop.check(0.0).is_ok() {
                whole.fetch_add(1, Ordering::Relaxed);
            }
        };
        let evaluations = ppctl_lab::tune::run_until(&search, Vec::new(), &done, &stop);
        if let Err(SimError::Interrupted { why, .. }) = stop.check(0.0) {
            return Err(search_cut(
                why,
                whole.load(Ordering::Relaxed),
                budget,
                limit,
            ));
        }
        let s = ppctl_lab::tune::results::summary(&search, &evaluations);
        let Some(verdict) = &s.verdict else {
            let reason = evaluations
                .first()
                .and_then(|e| e.value.reason.clone())
                .unwrap_or_default();
            return Err(ApiError::bad(
                format!(
                    "no candidate could run in {} evaluations (the first: {reason})",
                    s.evaluations
                ),
                None,
            ));
        };
        let metric = |f: fn(&ppctl_sim::metrics::Metrics) -> f64| s.metrics.as_ref().map(f);
        Ok(json!({
            "set": tuned_set(req.set, &s.values, &resolved),
            "values": s.values,
            "budget": s.budget,
            "seed": s.seed,
            "evaluations": s.evaluations,
            "feasible_found": s.feasible_found,
            "feasible": s.feasible,
            "best": s.best,
            "objective": s.objective,
            "objective_weights": s.objective_weights,
            "violation": s.violation,
            "constraints": s.constraints,
            "outcome": s.outcome,
            "describe": verdict.describe(),
            "iae": metric(|m| m.iae),
            "peak_abs_u": metric(|m| m.peak_abs_u),
            "metrics": s.metrics,
        }))
    })
    .await;
    answer.map(Json)
}

/// A search's budget: `value` a whole number (checked against the limits by
/// [`limits::check_tune`]), [`limits::TUNE_BUDGET`] if not given; else 400 naming `budget`.
fn budget(value: Option<&Value>) -> Result<usize, ApiError> {
    match value {
        None | Some(Value::Null) => Ok(limits::TUNE_BUDGET),
        Some(v) => v
            .as_u64()
            .map(|b| usize::try_from(b).unwrap_or(usize::MAX))
            .ok_or_else(|| {
                ApiError::bad(
                    format!(
                        "budget = {v}: a number of evaluations, 1 to {}",
                        limits::MAX_TUNE_BUDGET
                    ),
                    Some("budget"),
                )
            }),
    }
}

/// The error of a search the stop cut (`why`, as [`Stop::check`] says it) after `whole` of
/// `budget` evaluations: 409 if the page's next request superseded it, 503 if over the time
/// limit (`limit`), naming `budget`. Either way what it found is not reported: the candidates
/// after the stop were scored as the runs they got to be.
fn search_cut(why: &str, whole: usize, budget: usize, limit: std::time::Duration) -> ApiError {
    if why == "cancelled" {
        return ApiError::new(
            StatusCode::CONFLICT,
            format!(
                "superseded by a newer request from the same page: the search was cut after \
                 {whole} of {budget} evaluations"
            ),
        );
    }
    ApiError {
        key: Some("budget".into()),
        ..ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            format!(
                "the search was cut {why} of {} s after {whole} of {budget} evaluations: ask \
                 for a smaller budget, or shorten simulation.duration",
                limit.as_secs_f64()
            ),
        )
    }
}

/// The overrides `set` with the search's `values` (keyed as `controller.k.0`) in place, so
/// that a run of them runs the best candidate: an array whose every entry was searched is
/// written whole (`controller.k = […]`), other entries one by one, and every override they
/// replace (`controller.k.1` under a whole `controller.k`) is dropped, since the overrides
/// apply in key order, the more specific last.
fn tuned_set(
    mut set: Map<String, Value>,
    values: &BTreeMap<String, f64>,
    resolved: &toml::Table,
) -> Map<String, Value> {
    let mut found = Map::new();
    let mut arrays: BTreeMap<&str, Vec<(usize, f64)>> = BTreeMap::new();
    for (key, &value) in values {
        let entry = key
            .rsplit_once('.')
            .and_then(|(array, i)| Some((array, i.parse::<usize>().ok()?)));
        match entry {
            Some((array, i)) => arrays.entry(array).or_default().push((i, value)),
            None => {
                found.insert(key.clone(), json!(value));
            }
        }
    }
    for (array, mut entries) in arrays {
        entries.sort_by_key(|&(i, _)| i);
        let len = ppctl_lab::scenario::key::at(resolved, array)
            .and_then(toml::Value::as_array)
            .map(Vec::len);
        let every = len == Some(entries.len()) && entries.iter().enumerate().all(|(j, e)| e.0 == j);
        if every {
            let whole: Vec<f64> = entries.iter().map(|&(_, v)| v).collect();
            found.insert(array.to_string(), json!(whole));
        } else {
            for (i, value) in entries {
                found.insert(format!("{array}.{i}"), json!(value));
            }
        }
    }
    set.retain(|key, _| {
        !found.keys().any(|f| {
            key == f
                || key
                    .strip_prefix(f.as_str())
                    .is_some_and(|r| r.starts_with('.'))
        })
    });
    set.extend(found);
    set
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tuned_set_writes_a_wholly_searched_array_whole_and_drops_what_it_replaces() {
        let resolved: toml::Table = toml::from_str(
            "[controller]\nk = [5.0, 5.0, 5.0]\ntau = [20.0, 20.0]\n[controller.observer]\nc1 = 5.0\n",
        )
        .unwrap();
        let set: Map<String, Value> = serde_json::from_value(json!({
            "controller.k.1": 3.0,
            "controller.k": [1.0, 1.0, 1.0],
            "controller.tau.1": 7.0,
            "simulation.duration": 5.0,
        }))
        .unwrap();
        let values: BTreeMap<String, f64> = [
            ("controller.k.0", 1.5),
            ("controller.k.1", 2.5),
            ("controller.k.2", 3.5),
            ("controller.tau.0", 40.0),
            ("controller.observer.c1", 9.0),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        let tuned = tuned_set(set, &values, &resolved);
        assert_eq!(
            Value::Object(tuned),
            json!({
                "controller.k": [1.5, 2.5, 3.5],
                // One entry of two searched: set by itself, the other override kept.
                "controller.tau.0": 40.0,
                "controller.tau.1": 7.0,
                "controller.observer.c1": 9.0,
                "simulation.duration": 5.0,
            })
        );
    }
}
