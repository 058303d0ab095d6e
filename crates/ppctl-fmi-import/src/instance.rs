//! What the two kinds of instance share: one call into the FMU with its status checked and its
//! log kept, initialisation, `fmi2GetReal`/`fmi2SetReal` (`fmi3GetFloat64`/`fmi3SetFloat64`),
//! and the check that values read back are finite.

use std::path::Path;
use std::sync::Arc;

use crate::error::{ImportError, Log, Result, Status};
use crate::ffi::{Calls, RawInstance};
use crate::shared::Inner;
use crate::variable::FmiVersion;

/// Where an instance's experiment starts and ends: `fmi2SetupExperiment` (FMI 3.0: the
/// arguments of `fmi3EnterInitializationMode`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// `startTime`: the instance's time after initialisation.
    pub start_time: f64,
    /// `stopTime`, if known: the FMU may refuse to go past it.
    pub stop_time: Option<f64>,
    /// `tolerance`, if any, for the FMU's own solver (co-simulation).
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// From `t0`, with no stop time and no tolerance.
    pub fn starting_at(t0: f64) -> Experiment {
        Experiment {
            start_time: t0,
            stop_time: None,
            tolerance: None,
        }
    }
}

/// An instance of either interface, with the FMU it came from kept alive.
pub(crate) struct Instance {
    // First: the instance is freed before the FMU's binary can be unloaded.
    raw: RawInstance,
    pub(crate) fmu: Arc<Inner>,
    pub(crate) name: String,
    /// The names of the calls in the FMU's standard.
    pub(crate) calls: &'static Calls,
    /// The instance's time: the last `fmi2SetTime`, or the end of the last `fmi2DoStep`.
    pub(crate) time: f64,
    /// The status of the call that made the instance unusable (Error or worse).
    broken: Option<Status>,
    /// What the FMU logged during the last call.
    last_log: Log,
}

impl Instance {
    pub(crate) fn new(fmu: Arc<Inner>, raw: RawInstance, name: &str, time: f64) -> Instance {
        Instance {
            calls: raw.calls(),
            raw,
            fmu,
            name: name.to_string(),
            time,
            broken: None,
            last_log: Log::default(),
        }
    }

    /// The version of the FMU's standard.
    pub(crate) fn version(&self) -> FmiVersion {
        self.raw.version()
    }

    pub(crate) fn path(&self) -> &Path {
        &self.fmu.description.path
    }

    pub(crate) fn last_log(&self) -> &Log {
        &self.last_log
    }

    /// Calls the FMU through `f`, then checks the status it returned: `Ok` and `Warning`
    /// pass; anything else is a [`ImportError::CallFailed`] with the log of the call. After
    /// `Error` (or `Pending`, or an invalid status) the instance is only freed on drop, after
    /// `Fatal` not even that (the standard allows no further call); either way later calls are
    /// refused without reaching the FMU.
    pub(crate) fn call(
        &mut self,
        call: &'static str,
        f: impl FnOnce(&mut RawInstance) -> Status,
    ) -> Result<()> {
        if let Some(status) = self.broken {
            return Err(ImportError::InstanceUnusable {
                path: self.path().to_path_buf(),
                instance: self.name.clone(),
                call,
                status,
            });
        }
        let status = f(&mut self.raw);
        let log = self.raw.take_log();
        if status.passed() {
            self.last_log = log;
            return Ok(());
        }
        match status {
            Status::Discard => {}
            Status::Fatal => {
                self.broken = Some(status);
                self.raw.terminate_on_drop = false;
                self.raw.free_on_drop = false;
            }
            _ => {
                self.broken = Some(status);
                self.raw.terminate_on_drop = false;
            }
        }
        self.last_log = log.clone();
        Err(ImportError::CallFailed {
            path: self.path().to_path_buf(),
            instance: self.name.clone(),
            call,
            time: self.time,
            status,
            log,
        })
    }

    /// FMI 2.0: `fmi2SetupExperiment`, `fmi2SetReal` of the start values,
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`. FMI 3.0:
    /// `fmi3SetFloat64` of the start values, `fmi3EnterInitializationMode` with the
    /// experiment, `fmi3ExitInitializationMode`.
    pub(crate) fn initialise(
        &mut self,
        start_values: &[(u32, f64)],
        experiment: &Experiment,
    ) -> Result<()> {
        let (tolerance, start, stop) = (
            experiment.tolerance,
            experiment.start_time,
            experiment.stop_time,
        );
        if self.raw.version() == FmiVersion::Fmi2 {
            self.call("fmi2SetupExperiment", |raw| {
                raw.setup_experiment(tolerance, start, stop)
            })?;
        }
        let calls = self.calls;
        if !start_values.is_empty() {
            let (vr, value): (Vec<u32>, Vec<f64>) = start_values.iter().copied().unzip();
            self.call(calls.set_real, |raw| raw.set_real(&vr, &value))?;
        }
        self.call(calls.enter_initialization_mode, |raw| {
            raw.enter_initialization_mode(tolerance, start, stop)
        })?;
        self.call(calls.exit_initialization_mode, |raw| {
            raw.exit_initialization_mode()
        })?;
        self.raw.terminate_on_drop = true;
        Ok(())
    }

    pub(crate) fn same_length(
        &self,
        what: &'static str,
        expected: usize,
        found: usize,
    ) -> Result<()> {
        if expected == found {
            Ok(())
        } else {
            Err(ImportError::LengthMismatch {
                path: self.path().to_path_buf(),
                what,
                expected,
                found,
            })
        }
    }

    /// `fmi2SetReal` (`fmi3SetFloat64`).
    pub(crate) fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Result<()> {
        let calls = self.calls;
        self.same_length(calls.set_real_values, vr.len(), value.len())?;
        self.call(calls.set_real, |raw| raw.set_real(vr, value))
    }

    /// `fmi2GetReal` (`fmi3GetFloat64`), every value checked finite.
    pub(crate) fn get_real(&mut self, vr: &[u32], value: &mut [f64]) -> Result<()> {
        let calls = self.calls;
        self.same_length(calls.get_real_buffer, vr.len(), value.len())?;
        self.call(calls.get_real, |raw| raw.get_real(vr, value))?;
        self.finite(calls.get_real, value, |fmu, i| {
            fmu.description
                .real_by_reference(vr[i])
                .map(|v| format!("`{}`", v.name))
                .unwrap_or_else(|| format!("value reference {}", vr[i]))
        })
    }

    /// Refuses the first value that is not finite, naming it with `name(fmu, index)`.
    pub(crate) fn finite(
        &self,
        call: &'static str,
        values: &[f64],
        name: impl Fn(&Inner, usize) -> String,
    ) -> Result<()> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(ImportError::NonFinite {
                path: self.path().to_path_buf(),
                instance: self.name.clone(),
                call,
                variable: name(&self.fmu, i),
                time: self.time,
                value: values[i],
            }),
        }
    }
}
