//! A co-simulation instance: the FMU integrates itself over each communication step, its
//! inputs held.
//!
//! One communication step from $t$ to $t + h$ is [`set_real`](CoSimulation::set_real)`(u)`,
//! [`do_step`](CoSimulation::do_step)`(t, h)`, [`get_real`](CoSimulation::get_real)`(y)`.

use crate::description::ModelDescription;
use crate::error::{Log, Result};
use crate::instance::Instance;

/// An FMI 2.0 co-simulation instance, initialised by
/// [`Fmu::co_simulation`](crate::Fmu::co_simulation).
///
/// `Send`, not `Sync`, as [`ModelExchange`](crate::ModelExchange). Dropping it calls
/// `fmi2Terminate` (if no call failed) and `fmi2FreeInstance` (unless a call returned
/// `fmi2Fatal`).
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

    /// `fmi2SetReal`: inputs, and tunable parameters.
    pub fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Result<()> {
        self.instance.set_real(vr, value)
    }

    /// `fmi2GetReal` into `value` (as long as `vr`), each checked finite.
    pub fn get_real(&mut self, vr: &[u32], value: &mut [f64]) -> Result<()> {
        self.instance.get_real(vr, value)
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`: advances from the
    /// communication point `t` to `t + h` with the inputs held. `fmi2Discard` (the FMU could
    /// not complete the step) is an error like `fmi2Error`, but leaves the instance usable.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        self.instance.time = t;
        self.instance.call("fmi2DoStep", |raw| raw.do_step(t, h))?;
        self.instance.time = t + h;
        Ok(())
    }
}
