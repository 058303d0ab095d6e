//! Imports an FMI 2.0 or 3.0 FMU (a plant made in Modelica, Simulink, Amesim or Python) and
//! drives it from safe Rust: model exchange, where the FMU gives $\dot x = f(t, x, u)$ and
//! ppctl's integrators integrate it, and co-simulation, where the FMU steps itself with $u$
//! held. One API serves both versions: the version is read from `modelDescription.xml` and
//! every call goes to that version's C function.
//!
//! ```no_run
//! use ppctl_fmi_import::{Experiment, Fmu};
//! # fn main() -> Result<(), ppctl_fmi_import::ImportError> {
//! let fmu = Fmu::open("duffing.fmu".as_ref())?;
//! let md = fmu.description();
//! let u = md.check_input("u")?.value_reference;
//! let delta = md.check_parameter("delta")?.value_reference;
//! let mut plant = fmu.model_exchange("run-1", &[(delta, 0.3)], &Experiment::starting_at(0.0))?;
//! let mut dx = vec![0.0; plant.number_of_states()];
//! plant.set_time(0.0)?;
//! plant.set_continuous_states(&[1.0, 0.0])?;
//! plant.set_real(&[u], &[0.5])?;
//! plant.get_derivatives(&mut dx)?;
//! # Ok(()) }
//! ```
//!
//! | type | what it is |
//! |---|---|
//! | [`Fmu`] | the opened FMU: unzipped, described, its binary loaded; `Send + Sync`, makes instances |
//! | [`OpenOptions`] | libraries to load first (libpython for pythonfmu), logging |
//! | [`ModelDescription`], [`ScalarVariable`] | `modelDescription.xml` of either version ([`FmiVersion`]); `check_input`, `check_readable`, `check_parameter`, `check_start` |
//! | [`ModelExchange`] | one model-exchange instance: `set_time`, `set_continuous_states`, `get_derivatives`, events |
//! | [`CoSimulation`] | one co-simulation instance: `set_real`, `do_step`, `get_real` |
//! | [`ImportError`] | every refusal, naming the FMU, the variable or call, and the FMU's log |
//!
//! # How it loads an FMU, and why so
//!
//! The `fmi` crate (rust-fmi 0.8) was tried first. Its `fmi-sys` generates the bindings with
//! bindgen, which needs libclang at build time, and a newcomer's machine lacks it: the
//! project promises "Rust and nothing else". So this crate loads the binary with
//! [`libloading`] and declares the few functions of the FMI 2.0 and 3.0 C APIs it calls by
//! hand (module `ffi`, the only place with `unsafe`). The one thing stable Rust cannot write is the
//! variadic logger callback `fmi2CallbackLogger(env, instanceName, status, category,
//! message, ...)`: a 60-line C shim (`src/ffi/logger.c`, built by the `cc` crate against the
//! standard's headers vendored in `include/`, 2-clause BSD, from FMPy, the 3.0 ones beside
//! them) formats the message
//! with `vsnprintf` and hands it to a non-variadic Rust function. A C compiler is present
//! wherever Rust links on Linux. `modelDescription.xml` is parsed by `roxmltree`; the archive
//! is unzipped by `zip` into a `tempfile` folder removed when the FMU and its instances are
//! dropped.
//!
//! # FMI 2.0 and 3.0
//!
//! The `ffi` module holds one function table per version and each raw call dispatches on it;
//! above it, [`ModelExchange`] and [`CoSimulation`] are the same types for both, their methods
//! named after FMI 2.0's functions. What differs, and how this crate meets it:
//!
//! | | FMI 2.0 | FMI 3.0 |
//! |---|---|---|
//! | variables | `<ScalarVariable><Real/>` | `<Float64>` (other types listed, refused where a Real is needed; arrays refused, [`ImportError::ArrayVariable`]) |
//! | binary | `binaries/linux64/<id>.so` | `binaries/x86_64-linux/<id>.so` |
//! | instantiation | `fmi2Instantiate(…, guid, file:// URI of resources, callbacks, …)` | `fmi3InstantiateModelExchange`/`fmi3InstantiateCoSimulation(…, instantiationToken, resources path ending in /, …)`, co-simulation without event mode or early return |
//! | experiment | `fmi2SetupExperiment` | arguments of `fmi3EnterInitializationMode` |
//! | values | `fmi2GetReal`/`fmi2SetReal` | `fmi3GetFloat64`/`fmi3SetFloat64` |
//! | after initialisation (model exchange) | `fmi2NewDiscreteStates` until settled | `fmi3GetNumberOfContinuousStates`/`EventIndicators` checked against the description, `fmi3UpdateDiscreteStates` until settled |
//! | derivatives | `fmi2GetDerivatives` | `fmi3GetContinuousStateDerivatives` |
//! | a step | `fmi2DoStep(t, h, true)` | `fmi3DoStep(t, h, true, …)`; `terminateSimulation` is [`ImportError::TerminateRequested`], `earlyReturn` [`ImportError::EarlyReturn`] |
//! | logger | variadic: the C shim below | `fmi3LogMessageCallback`, not variadic: a Rust function |
//!
//! Parameters: both versions' `parameter` with variability `fixed` or `tunable` are set before
//! initialisation; 3.0's `structuralParameter` needs configuration mode, which this crate does
//! not enter, and is refused by [`ModelDescription::check_parameter`]. Errors name the calls
//! and statuses as the FMU's standard does (`fmi3DoStep returned fmi3Error`). FMI 1.0 is
//! refused by version ([`ImportError::UnsupportedVersion`]); clocks, scheduled execution,
//! FMU state and directional derivatives of 3.0 are not used.
//!
//! # Instances, threads and logs
//!
//! An [`Fmu`] is `Send + Sync`; each instance is `Send` and used through `&mut self`, so runs
//! in parallel each make their own instance from one `Fmu`. An FMU declaring
//! `canBeInstantiatedOnlyOncePerProcess` gets a second live instance refused
//! ([`ImportError::InstanceLimit`]).
//!
//! Every call's status is checked (FMI 3.0 alike): `fmi2OK` and `fmi2Warning` pass; `fmi2Discard`,
//! `fmi2Error`, `fmi2Fatal` are [`ImportError::CallFailed`], naming the call and the time, with
//! what the FMU logged during that call. The log lines live in a buffer owned by the instance's
//! callback environment; there is no global state. After `fmi2Error` an instance only frees
//! itself; after `fmi2Fatal` it is not even freed (the standard allows no further call).
//! Values read back (`fmi2GetReal`, derivatives, states, event indicators) are checked finite
//! ([`ImportError::NonFinite`], naming the variable).
//!
//! # What cannot be guarded
//!
//! No panic crosses the FFI boundary: the only Rust functions the FMU calls, the logger's sink
//! (FMI 2.0) and the logger itself (FMI 3.0), run inside `catch_unwind`. But the FMU's binary runs in ppctl's process: **a crash inside
//! the FMU (a segmentation fault, an abort, a stack overflow) cannot be caught in-process and
//! ends ppctl**. Neither can an FMU that never returns be interrupted.
//!
//! # FMUs made by pythonfmu (and pythonfmu3)
//!
//! Their binary leaves the Python C API undefined and expects the host to have loaded
//! libpython with global symbols. Name it in [`OpenOptions::preload`] or in the environment
//! variable `PPCTL_FMU_PRELOAD` (read by [`OpenOptions::default`], paths separated by `:`),
//! e.g. `/usr/lib/x86_64-linux-gnu/libpython3.11.so.1.0`; it is loaded with
//! `RTLD_NOW | RTLD_GLOBAL` before the FMU and never unloaded. Set `PYTHONHOME` to that
//! libpython's prefix (`sys.base_prefix`), and `PYTHONPATH` if the plant's script imports
//! packages beyond the standard library: otherwise the embedded interpreter may take another
//! Python's standard library, and `fmi2Instantiate` returns NULL with no log message.
//! A loader error naming an undefined `Py…` symbol says so. pythonfmu3's FMI 3.0 binaries need
//! the same. A pythonfmu and a pythonfmu3 FMU instantiated at the same moment in two threads
//! of one process were seen to crash it (inside the binaries); one after the other they run.

mod co_simulation;
mod description;
mod error;
mod ffi;
mod fmu;
mod instance;
mod model_exchange;
mod parse;
mod shared;
#[cfg(test)]
mod test_support;
mod variable;

pub use co_simulation::CoSimulation;
pub use description::{DefaultExperiment, Interface, ModelDescription, ScalarVariable};
pub use error::{ImportError, InterfaceKind, Log, LogLine, Result, Status};
pub use fmu::{Fmu, OpenOptions, PRELOAD_VARIABLE};
pub use instance::Experiment;
pub use model_exchange::{EventInfo, ModelExchange};
pub use variable::{default_initial, Causality, FmiVersion, Initial, Variability, VariableKind};
