//! # ppctl-fmu: a scenario's controller as an FMI co-simulation FMU (2.0 and 3.0)
//!
//! `ppctl export fmu SCENARIO.toml` packs this crate's `cdylib` (as
//! `binaries/linux64/ppctl_fmu.so`), the scenario (`resources/scenario.toml`) and the
//! [`model`]'s `modelDescription.xml` into an FMU. In the importing tool, the FMU reads the
//! measured state and answers the controller's command $\mu$ (before the actuator, which belongs
//! to the tool's plant model), $e$, the funnel and $y_d$; `docs/fmu.md` shows it in FMPy,
//! OpenModelica and Simulink.
//!
//! | module | what |
//! |---|---|
//! | [`model`] | the variables (from the key table) and `modelDescription.xml` |
//! | [`instance`] | one instance's life cycle, in safe Rust: the semantics of a sampled-data period |
//! | `ffi.rs` | what both C interfaces share: the component behind the importer's pointer, its log, the life cycle's calls |
//! | `fmi2.rs`, `fmi3.rs` | the FMI 2.0 and 3.0 C functions over `ffi.rs`, one binary for both |
//!
//! Those three files are the crate's only unsafe code.

pub mod instance;
pub mod model;

mod ffi;
mod fmi2;
mod fmi3;
