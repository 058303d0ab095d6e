//! The workbench's integration tests, one binary: scenarios, keys, studies, tuning, allocation
//! counts and the scenario fuzzer.
//!
//! One binary per crate, not one per file: each test binary links the crate and all it
//! depends on, so a crate links once. A file here is a module.

mod alloc;
mod baseline_defaults;
#[path = "../../../ppctl-fmi-import/tests/fmus/make.rs"]
mod fmu_make;
mod fmu_plant;
mod fuzz;
#[path = "../../../ppctl-sim/tests/it/fuzz_support.rs"]
mod fuzz_support;
mod keys;
mod scenarios;
mod study;
mod tune;
