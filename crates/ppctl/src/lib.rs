//! The library of the `ppctl` command line: each command as a function that writes its
//! folder and returns what it found, so that the Python package (`crates/ppctl-py`) runs
//! `reproduce`, `compare`, `study`, `certify` and `tune` by the same code as the binary.
//! `src/main.rs` parses the flags, calls these and prints their results.
//!
//! The library prints nothing. A command returns its result as data (its `Display` is the
//! text the command line prints), and tells a [`Feedback`] its warnings and its progress while
//! it works. Only the front ends print: `src/main.rs`, the server (`serve`) and Python.
//!
//! Features, both on by default: `cli` builds the `ppctl` binary (its flags, Ctrl-C, progress
//! bars), `serve` the interactive page's server (axum, tokio) and `ppctl serve`. Without them
//! this is the library alone, which is what the Python package builds.
//!
//! Errors are `anyhow` chains; one that holds a
//! [`ScenarioError`](ppctl_lab::scenario::ScenarioError) or a [`BadInput`] is the user's
//! input (exit code 2), any other a failed run (exit code 1).

pub mod certify;
pub mod compare;
pub mod export;
pub mod feedback;
mod figures;
mod output;
mod plot;
pub mod report;
pub mod reproduce;
pub mod run;
#[cfg(feature = "serve")]
pub mod serve;
pub mod study;
mod study_figures;
mod table;
pub mod tune;

pub use feedback::{Feedback, Silent};

/// An error that is the user's input, not a failed run: exit code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}
