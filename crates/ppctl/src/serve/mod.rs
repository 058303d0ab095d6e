//! `ppctl serve`: a page on the user's own machine where moving a gain reruns the scenario and
//! redraws $e(t)$ in its funnel (`docs/serve.md`).
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the server: where it listens, its routes, how many runs at once, how long each |
//! | `api.rs` | the JSON API over the library the command line uses |
//! | `assets.rs` | the page, its script, its icon and the vendored plotting library, embedded; the shipped scenarios |
//! | `guard.rs` | who may talk to it: its own host names, its own page's origin, the launch's token, JSON posts |
//! | `limits.rs` | the work one request may ask for, checked before it runs |
//! | `error.rs` | the JSON error answer, for 404, 405 and the extractors' rejections too |
//!
//! It listens on 127.0.0.1 only and answers only requests that name it as their host, come from
//! its own page or from no page, and carry the token it prints (on the API). Its limits: a
//! request body of at most [`BODY_LIMIT`] bytes (else 413); the work of [`limits`] (else 400
//! naming the key); at most [`CONCURRENT_RUNS`] runs at once (a request waits for a free one up
//! to the time limit, else 503); a run cut at the time limit ([`TIME_LIMIT`] unless
//! `--time-limit` says) with an error (503), a run from a page superseded, and so cut, by the
//! next run from the same page (409 for the one cut), and a run whose client went away cut too.
//! A search (`POST /api/tune`) is one request of many runs: it holds one permit, the same time
//! limit cuts it and the page's next request supersedes it.
//!
//! It is a front end, as `main.rs` is: the one part of the library that prints (its address
//! at startup, and a warning if it cannot open a browser). Its answers are JSON, never text on
//! the terminal.

mod api;
mod assets;
mod error;
mod guard;
pub mod limits;

use anyhow::{Context, Result};
use axum::extract::DefaultBodyLimit;
use axum::routing::{get, post};
use axum::Router;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The largest request body accepted, in bytes.
pub const BODY_LIMIT: usize = 1 << 20;
/// Runs (or comparisons, or searches) at once; more wait.
pub const CONCURRENT_RUNS: usize = 2;
/// The longest a run may take, and a request wait for a free run, by default.
pub const TIME_LIMIT: Duration = Duration::from_secs(10);

/// What `ppctl serve` was asked to do.
pub struct Options<'a> {
    /// Scenario files to offer besides the shipped ones.
    pub scenarios: &'a [PathBuf],
    /// The port on 127.0.0.1 (0: any free one).
    pub port: u16,
    /// Open the page in the desktop's browser.
    pub open: bool,
    /// The longest a run may take.
    pub time_limit: Duration,
}

/// What every request shares.
pub(crate) struct State {
    /// The scenarios offered.
    pub catalogue: assets::Catalogue,
    /// One permit a run, held by the thread that computes it.
    pub runs: Arc<tokio::sync::Semaphore>,
    /// The cancel flag of each page's run in flight, by the page's id.
    pub in_flight: Mutex<HashMap<String, Arc<AtomicBool>>>,
    /// The longest a run may take, and a request wait for a free run.
    pub time_limit: Duration,
    /// The port it listens on: the one a request's `Host` and `Origin` must name.
    pub port: u16,
    /// This launch's token, which every API request carries.
    pub token: String,
}

/// The routes: the page and its files, and the API.
pub(crate) fn router(state: Arc<State>) -> Router {
    Router::new()
        .route("/", get(assets::index))
        .route("/app.js", get(assets::script))
        .route("/style.css", get(assets::style))
        .route("/favicon.svg", get(assets::favicon))
        .route("/favicon.ico", get(assets::favicon))
        .route("/vendor/uPlot.iife.min.js", get(assets::uplot_js))
        .route("/vendor/uPlot.min.css", get(assets::uplot_css))
        .route("/api/scenarios", get(api::scenarios))
        .route("/api/kinds", get(api::kinds))
        .route("/api/keys", get(api::keys))
        .route("/api/run", post(api::run))
        .route("/api/compare", post(api::compare))
        .route("/api/tune", post(api::tune))
        .fallback(error::not_found)
        .method_not_allowed_fallback(error::method_not_allowed)
        .layer(DefaultBodyLimit::max(BODY_LIMIT))
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            guard::guard,
        ))
        .with_state(state)
}

/// Serves until interrupted (Ctrl-C), printing the address first.
pub fn serve(o: &Options) -> Result<()> {
    let catalogue = assets::Catalogue::new(o.scenarios)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the server's runtime")?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(("127.0.0.1", o.port))
            .await
            .map_err(|e| crate::BadInput(format!("cannot listen on 127.0.0.1:{}: {e}", o.port)))?;
        let address = listener.local_addr()?;
        let state = Arc::new(State {
            catalogue,
            runs: Arc::new(tokio::sync::Semaphore::new(CONCURRENT_RUNS)),
            in_flight: Mutex::new(HashMap::new()),
            time_limit: o.time_limit,
            port: address.port(),
            token: guard::new_token(),
        });
        let url = format!("http://{address}/?token={}", state.token);
        println!("ppctl serve: {url} (Ctrl-C to stop)");
        use std::io::Write as _;
        std::io::stdout().flush()?;
        if o.open {
            if let Err(e) = std::process::Command::new("xdg-open").arg(&url).spawn() {
                eprintln!("warning: cannot open a browser ({e}); open {url} yourself");
            }
        }
        axum::serve(listener, router(state))
            .with_graceful_shutdown(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await
            .context("the server stopped")
    })
}
