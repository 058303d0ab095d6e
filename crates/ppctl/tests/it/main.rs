//! The command line's end-to-end tests, one binary: each module drives the built `ppctl` as a user
//! does.
//!
//! One binary per crate, not one per file: each test binary links the crate and all it
//! depends on, so a crate links once. A file here is a module.

mod bad_inputs;
mod benchmark;
mod certify;
mod cli;
mod common;
mod compare;
mod export;
#[path = "../../../ppctl-fmi-import/tests/fmus/make.rs"]
mod fmu_make;
mod fmu_plant;
mod serve;
mod study;
mod tune;
