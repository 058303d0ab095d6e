//! `ppctl._ppctl`: the Rust half of the Python package `ppctl`.
//!
//! A scenario comes in as a path, TOML text or a Python dict, goes through the same steps as
//! `ppctl run` (TOML tree → overrides → [`Scenario::from_tree`] → [`Scenario::build`] →
//! `ppctl_lab::report::run`, the command line's run and metrics) with the GIL released while it
//! simulates, and goes back as a dict of plain Python values and numpy arrays that
//! `python/ppctl/__init__.py` wraps in a `Run`. Errors are raised as the exception classes of `ppctl._errors`, which
//! carry the key, the value and the message of every problem.
//!
//! | file | what |
//! |---|---|
//! | `errors.rs` | Rust errors as the exceptions of `ppctl._errors` |
//! | `convert.rs` | Python values ↔ TOML: a scenario in, a resolved scenario out |
//! | `args.rs` | the arguments that stand for the command line's flags (`set`, counts, shards) |
//! | `run.rs` | `run`, `check`, `metric_names` |
//! | `compare.rs`, `study.rs`, `certify.rs`, `search.rs`, `reproduce.rs` | one command each, as `ppctl compare`, `study`, `certify`, `tune`/`falsify` and `reproduce` |
//!
//! [`Scenario::from_tree`]: ppctl_lab::scenario::Scenario::from_tree
//! [`Scenario::build`]: ppctl_lab::scenario::Scenario::build

mod args;
mod certify;
mod compare;
mod convert;
mod errors;
mod reproduce;
mod run;
mod search;
mod study;

use pyo3::prelude::*;

#[pymodule]
fn _ppctl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::check, m)?)?;
    m.add_function(wrap_pyfunction!(run::metric_names, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare_table, m)?)?;
    m.add_function(wrap_pyfunction!(study::study, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_tables, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_part, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_merge, m)?)?;
    m.add_function(wrap_pyfunction!(certify::certify, m)?)?;
    m.add_function(wrap_pyfunction!(certify::certify_merge, m)?)?;
    m.add_function(wrap_pyfunction!(search::search, m)?)?;
    m.add_function(wrap_pyfunction!(search::search_tables, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::reproduce, m)?)?;
    m.add_function(wrap_pyfunction!(convert::tree_to_toml, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
