//! The JSON API of `ppctl serve`, over the library the command line uses: a run here is the run
//! `ppctl run SCENARIO --set …` makes, sample for sample.
//!
//! | route | answer |
//! |---|---|
//! | `GET /api/scenarios` | `[{name, origin, description}]` |
//! | `GET /api/keys?scenario=NAME&set=JSON` | what `ppctl keys --json` prints for it (with `--set`) |
//! | `POST /api/run` | `{outcome, describe, reason, funnel_left_at, ended_at, stage, metrics, provenance, names, columns: {t: […], e: […], …}, scenario}` (`names` in `trajectory.csv`'s order, `scenario` the resolved TOML) |
//! | `POST /api/compare` | `{rows, funnel: {t, lower, upper}, laws: [{name, t, e, x1, u}]}` |
//!
//! A run's body: `{"scenario": NAME or TOML text, "set": {KEY: VALUE}, "page": ID}`; a
//! comparison's adds `"controllers": [NAME, …]`. `set`'s values are JSON numbers, strings,
//! booleans, arrays or objects, written as TOML (`null` restores the default, as `--set KEY=`).
//! `page` names the page asking: its next request cuts this one.
//!
//! Errors: 400 with `{"error", "key"}` for bad JSON, an unknown scenario, a key or a value the
//! scenario refuses (the key as `ppctl run` names it), or a run that would record more than
//! [`MAX_SAMPLES`](super::MAX_SAMPLES) samples; 413 for a body over the limit; 503 for a run
//! over the time limit or no free run; 409 for a run superseded by the same page's next.

use super::State;
use axum::body::Bytes;
use axum::extract::{Query, State as Shared};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use ppctl_lab::compare::Comparison;
use ppctl_lab::report::{self, Measured};
use ppctl_lab::scenario::{parse_tree, Scenario, ScenarioError};
use ppctl_sim::closed_loop::Stop;
use ppctl_sim::SimError;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// An error answer: its status, the message, and the key it is about.
pub struct ApiError {
    status: StatusCode,
    error: String,
    key: Option<String>,
}

impl ApiError {
    fn bad(error: impl Into<String>, key: Option<&str>) -> Self {
        Self {
            status: StatusCode::BAD_REQUEST,
            error: error.into(),
            key: key.map(str::to_string),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (
            self.status,
            Json(json!({ "error": self.error, "key": self.key })),
        )
            .into_response()
    }
}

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

/// `GET /api/keys?scenario=NAME&set=JSON`: `set` as in a run's body, optional.
#[derive(Deserialize)]
pub struct KeysQuery {
    scenario: String,
    #[serde(default)]
    set: Option<String>,
}

pub async fn keys(Shared(state): Shared<Arc<State>>, Query(q): Query<KeysQuery>) -> Answer {
    let (tree, origin) = scenario_tree(&state, &q.scenario)?;
    let set: Map<String, Value> = match q.set.as_deref() {
        None | Some("") => Map::new(),
        Some(text) => serde_json::from_str(text)
            .map_err(|e| ApiError::bad(format!("`set` is not a JSON object: {e}"), Some("set")))?,
    };
    let sets = set_strings(&set)?;
    let scenario =
        Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(&e))?;
    let rows = ppctl_lab::scenario::keys::of_scenario(&scenario.resolved_tree());
    Ok(Json(
        serde_json::to_value(rows).map_err(|e| ApiError::bad(e.to_string(), None))?,
    ))
}

/// The body of `POST /api/run` and `POST /api/compare`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    scenario: String,
    #[serde(default)]
    set: Map<String, Value>,
    #[serde(default)]
    page: Option<String>,
    #[serde(default)]
    controllers: Option<Vec<String>>,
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

/// A scenario by name, or given as TOML text: its tree and origin.
fn scenario_tree(state: &State, scenario: &str) -> Result<(toml::Table, String), ApiError> {
    let (text, origin) = match state.catalogue.text(scenario) {
        Some(Ok(found)) => found,
        Some(Err(e)) => return Err(ApiError::bad(e, Some("scenario"))),
        None if scenario.contains('\n') || scenario.contains('=') => {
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
    let tree = parse_tree(&text, &origin).map_err(|e| scenario_error(&e))?;
    Ok((tree, origin))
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

/// Waits for a free run (at most the time limit) and registers the page's run, cutting the
/// page's run in flight; the permit and the stop of this one.
async fn admit<'a>(
    state: &'a State,
    page: Option<&str>,
) -> Result<(tokio::sync::SemaphorePermit<'a>, Stop), ApiError> {
    let cancel = Arc::new(AtomicBool::new(false));
    if let Some(page) = page {
        if let Ok(mut in_flight) = state.in_flight.lock() {
            if let Some(old) = in_flight.insert(page.to_string(), cancel.clone()) {
                old.store(true, Ordering::Relaxed);
            }
        }
    }
    let permit = tokio::time::timeout(state.time_limit, state.runs.acquire())
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or_else(|| ApiError {
            status: StatusCode::SERVICE_UNAVAILABLE,
            error: format!(
                "busy: {} runs in flight for {} s; try again",
                super::CONCURRENT_RUNS,
                state.time_limit.as_secs_f64()
            ),
            key: None,
        })?;
    let stop = Stop {
        deadline: Some(Instant::now() + state.time_limit),
        cancel: Some(cancel),
    };
    Ok((permit, stop))
}

/// Forgets the page's run if it is still this one.
fn release(state: &State, page: Option<&str>, stop: &Stop) {
    if let (Some(page), Some(mine), Ok(mut in_flight)) =
        (page, stop.cancel.as_ref(), state.in_flight.lock())
    {
        if in_flight.get(page).is_some_and(|f| Arc::ptr_eq(f, mine)) {
            in_flight.remove(page);
        }
    }
}

/// A run the stop cut: 409 if the page's next run superseded it, 503 if over the time limit
/// (`limit`).
fn cut(run: &ppctl_sim::closed_loop::Run, limit: std::time::Duration) -> Option<ApiError> {
    match &run.outcome {
        Err(e @ SimError::Interrupted { why, .. }) => Some(ApiError {
            status: if *why == "cancelled" {
                StatusCode::CONFLICT
            } else {
                StatusCode::SERVICE_UNAVAILABLE
            },
            error: if *why == "cancelled" {
                "superseded by a newer run from the same page".into()
            } else {
                format!("{e} of {} s", limit.as_secs_f64())
            },
            key: None,
        }),
        _ => None,
    }
}

/// A run that would record more than [`MAX_SAMPLES`](super::MAX_SAMPLES) samples is refused
/// before it starts: its answer would not fit a page.
fn check_size(built: &ppctl_lab::scenario::Built) -> Result<(), ApiError> {
    let s = &built.settings;
    let samples = (s.t_end - s.t0) / s.record_interval;
    if samples > super::MAX_SAMPLES as f64 {
        return Err(ApiError::bad(
            format!(
                "the run would record {samples:.0} samples, more than the page takes ({}): \
                 raise simulation.record_interval or shorten simulation.duration",
                super::MAX_SAMPLES
            ),
            Some("simulation.record_interval"),
        ));
    }
    Ok(())
}

/// Runs `work` on a blocking thread.
async fn blocking<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(work).await.unwrap_or_else(|e| {
        Err(ApiError {
            status: StatusCode::INTERNAL_SERVER_ERROR,
            error: format!("the run failed: {e}"),
            key: None,
        })
    })
}

pub async fn run(Shared(state): Shared<Arc<State>>, body: Bytes) -> Answer {
    let req = request(&body)?;
    let (tree, origin) = scenario_tree(&state, &req.scenario)?;
    let sets = set_strings(&req.set)?;
    if req.controllers.is_some() {
        return Err(ApiError::bad(
            "`controllers` is a key of /api/compare",
            Some("controllers"),
        ));
    }
    let scenario =
        Scenario::from_tree_with_sets(tree, &origin, &sets).map_err(|e| scenario_error(&e))?;
    let mut built = scenario.build().map_err(|e| scenario_error(&e))?;
    check_size(&built)?;
    let page = req.page.as_deref();
    let (permit, stop) = admit(&state, page).await?;
    let run_stop = stop.clone();
    let limit = state.time_limit;
    let answer = blocking(move || {
        let m = report::run_until(&scenario, &mut built, &run_stop)
            .map_err(|e| ApiError::bad(e.to_string(), None))?;
        if let Some(e) = cut(&m.run, limit) {
            return Err(e);
        }
        Ok(run_json(&scenario, &m))
    })
    .await;
    drop(permit);
    release(&state, page, &stop);
    answer.map(Json)
}

/// A run as `/api/run` answers it.
fn run_json(scenario: &Scenario, m: &Measured) -> Value {
    let r = &m.report;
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
    json!({
        "outcome": r.verdict.outcome.name(),
        "describe": r.verdict.describe(),
        "reason": r.reason,
        "funnel_left_at": r.verdict.funnel_left_at,
        "ended_at": r.verdict.ended_at,
        "stage": r.verdict.stage,
        "metrics": r.metrics,
        "provenance": r.provenance.line(),
        "names": names,
        "columns": columns,
        "scenario": toml::to_string(&scenario.resolved_tree()).unwrap_or_default(),
    })
}

pub async fn compare(Shared(state): Shared<Arc<State>>, body: Bytes) -> Answer {
    let req = request(&body)?;
    let (tree, origin) = scenario_tree(&state, &req.scenario)?;
    let sets = set_strings(&req.set)?;
    let comparison = Comparison::from_tree(tree, &origin, req.controllers.as_deref(), &sets)
        .map_err(|e| scenario_error(&e))?;
    let scenarios = comparison.scenarios().map_err(|e| scenario_error(&e))?;
    for (_, built) in &scenarios {
        check_size(built)?;
    }
    let page = req.page.as_deref();
    let (permit, stop) = admit(&state, page).await?;
    let run_stop = stop.clone();
    let limit = state.time_limit;
    let answer = blocking(move || {
        use rayon::prelude::*;
        let measured: Vec<Measured> = scenarios
            .into_par_iter()
            .map(|(s, mut built)| report::run_until(&s, &mut built, &run_stop))
            .collect::<Result<_, _>>()
            .map_err(|e| ApiError::bad(e.to_string(), None))?;
        if let Some(e) = measured.iter().find_map(|m| cut(&m.run, limit)) {
            return Err(e);
        }
        let rows = comparison.rows(&measured);
        let column = |m: &Measured, name: &str| json!(m.run.trajectory.column(name).unwrap_or(&[]));
        let laws: Vec<Value> = comparison
            .entries
            .iter()
            .zip(&measured)
            .map(|(e, m)| {
                json!({
                    "name": e.name,
                    "t": m.run.trajectory.t(),
                    "e": column(m, "e"),
                    "x1": column(m, "x1"),
                    "u": column(m, "u"),
                })
            })
            .collect();
        // The funnel from the law that ran longest (one that stopped has fewer samples).
        let funnel = measured.iter().max_by_key(|m| m.run.trajectory.t().len()).map(|m| {
            json!({ "t": m.run.trajectory.t(), "lower": column(m, "lower"), "upper": column(m, "upper") })
        });
        Ok(json!({ "rows": rows, "funnel": funnel, "laws": laws }))
    })
    .await;
    drop(permit);
    release(&state, page, &stop);
    answer.map(Json)
}
