//! A co-simulation instance: the FMU integrates itself over each communication step, its
//! inputs held.
//!
//! One communication step from $t$ to $t + h$ is [`set_real`](CoSimulation::set_real)`(u)`,
//! [`do_step`](CoSimulation::do_step)`(t, h)`, [`get_real`](CoSimulation::get_real)`(y)`. On an
//! FMI 3.0 FMU these are `fmi3SetFloat64`, `fmi3DoStep` and `fmi3GetFloat64`.

use crate::description::ModelDescription;
use crate::error::{ImportError, Log, Result};
use crate::ffi::StepInfo;
use crate::instance::Instance;

/// An FMI 2.0 or 3.0 co-simulation instance, initialised by
/// [`Fmu::co_simulation`](crate::Fmu::co_simulation).
///
/// `Send`, not `Sync`, as [`ModelExchange`](crate::ModelExchange). Dropping it calls
/// `fmi2Terminate` (if no call failed) and `fmi2FreeInstance` (unless a call returned
/// `fmi2Fatal`), or their FMI 3.0 namesakes. An FMI 3.0 instance is made without event mode
/// and without early return: the FMU handles its own events inside each step.
pub struct CoSimulation {
    instance: Instance,
}

impl std::fmt::Debug for CoSimulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CoSimulation")
            .field("name", &self.instance.name)
            .field("time", &self.instance.time)
            .finish_non_exhaustive()
    }
}

impl CoSimulation {
    pub(crate) fn initialised(instance: Instance) -> CoSimulation {
        CoSimulation { instance }
    }

    /// The model description of the FMU.
    pub fn description(&self) -> &ModelDescription {
        &self.instance.fmu.description
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.instance.name
    }

    /// The end of the last step done (the experiment's start time at first).
    pub fn time(&self) -> f64 {
        self.instance.time
    }

    /// What the FMU logged during the last call that passed (warnings, debug output).
    pub fn last_log(&self) -> &Log {
        self.instance.last_log()
    }

    /// `fmi2SetReal` (`fmi3SetFloat64`): inputs, and tunable parameters.
    pub fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Result<()> {
        self.instance.set_real(vr, value)
    }

    /// `fmi2GetReal` (`fmi3GetFloat64`) into `value` (as long as `vr`), each checked finite.
    pub fn get_real(&mut self, vr: &[u32], value: &mut [f64]) -> Result<()> {
        self.instance.get_real(vr, value)
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)` (`fmi3DoStep`): advances
    /// from the communication point `t` to `t + h` with the inputs held. `fmi2Discard` (the
    /// FMU could not complete the step) is an error like `fmi2Error`, but leaves the instance
    /// usable. FMI 3.0's `terminateSimulation` is [`ImportError::TerminateRequested`], and an
    /// `earlyReturn` (not allowed at instantiation) [`ImportError::EarlyReturn`].
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        let call = self.instance.calls.do_step;
        self.instance.time = t;
        let mut info = StepInfo::default();
        self.instance.call(call, |raw| {
            let (status, i) = raw.do_step(t, h);
            info = i;
            status
        })?;
        if info.terminate_simulation {
            return Err(ImportError::TerminateRequested {
                path: self.instance.path().to_path_buf(),
                instance: self.instance.name.clone(),
                call,
                time: t,
                log: self.instance.last_log().clone(),
            });
        }
        if info.early_return {
            return Err(ImportError::EarlyReturn {
                path: self.instance.path().to_path_buf(),
                instance: self.instance.name.clone(),
                call,
                time: t,
                last_successful_time: info.last_successful_time,
                log: self.instance.last_log().clone(),
            });
        }
        self.instance.time = t + h;
        Ok(())
    }
}
