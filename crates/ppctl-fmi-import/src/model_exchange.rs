//! A model-exchange instance: the FMU gives the right-hand side $\dot x = f(t, x, u)$ and the
//! importer integrates it.
//!
//! One evaluation of $f$ at $(t, x)$ with inputs $u$ is
//! [`set_time`](ModelExchange::set_time)`(t)`,
//! [`set_continuous_states`](ModelExchange::set_continuous_states)`(x)`,
//! [`set_real`](ModelExchange::set_real)`(u)`,
//! [`get_derivatives`](ModelExchange::get_derivatives)`(ẋ)`; after each accepted step,
//! [`completed_integrator_step`](ModelExchange::completed_integrator_step). The states are
//! ordered as [`ModelDescription::continuous_states`].
//!
//! The methods are named after FMI 2.0's functions; on an FMI 3.0 FMU each calls its 3.0
//! namesake (`fmi3SetFloat64`, `fmi3GetContinuousStateDerivatives`,
//! `fmi3UpdateDiscreteStates`, …), and errors name the call made.

use crate::description::ModelDescription;
use crate::error::{ImportError, Log, Result};
use crate::ffi::EventInfo as RawEventInfo;
use crate::instance::Instance;
use crate::variable::FmiVersion;

/// Calls of `fmi2NewDiscreteStates` (`fmi3UpdateDiscreteStates`) in one event iteration at
/// most.
const MAX_EVENT_ITERATIONS: usize = 1000;

/// What an event iteration left: `fmi2EventInfo` (the out-arguments of
/// `fmi3UpdateDiscreteStates`) once no new discrete states are needed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct EventInfo {
    /// The FMU changed its continuous states: read them back
    /// ([`ModelExchange::get_continuous_states`]) before integrating on.
    pub values_of_continuous_states_changed: bool,
    /// The FMU changed the nominal values of its states.
    pub nominals_of_continuous_states_changed: bool,
    /// The time of the next time event, if the FMU has one.
    pub next_time_event: Option<f64>,
}

/// An FMI 2.0 or 3.0 model-exchange instance, in continuous-time mode after
/// [`Fmu::model_exchange`](crate::Fmu::model_exchange).
///
/// `Send`, not `Sync`: it may move between threads, and is called through `&mut self`. Dropping
/// it calls `fmi2Terminate` (if no call failed) and `fmi2FreeInstance` (unless a call returned
/// `fmi2Fatal`), or their FMI 3.0 namesakes.
pub struct ModelExchange {
    instance: Instance,
    states: usize,
    event_indicators: usize,
    event: EventInfo,
}

impl std::fmt::Debug for ModelExchange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelExchange")
            .field("name", &self.instance.name)
            .field("time", &self.instance.time)
            .finish_non_exhaustive()
    }
}

impl ModelExchange {
    /// After `fmi2ExitInitializationMode` (`fmi3ExitInitializationMode`, in event mode): for
    /// FMI 3.0 the FMU's own counts of states and event indicators checked against the
    /// description, then event iteration, then continuous-time mode.
    pub(crate) fn initialised(mut instance: Instance) -> Result<ModelExchange> {
        let md = &instance.fmu.description;
        let (states, event_indicators) =
            (md.continuous_states.len(), md.number_of_event_indicators);
        if instance.version() == FmiVersion::Fmi3 {
            let (mut n, mut m) = (states, event_indicators);
            instance.call("fmi3GetNumberOfContinuousStates", |raw| {
                raw.get_number_of_continuous_states(&mut n)
            })?;
            instance.same_length(
                "the state vector of fmi3GetNumberOfContinuousStates (against <ContinuousStateDerivative>)",
                states,
                n,
            )?;
            instance.call("fmi3GetNumberOfEventIndicators", |raw| {
                raw.get_number_of_event_indicators(&mut m)
            })?;
            instance.same_length(
                "the event indicators of fmi3GetNumberOfEventIndicators (against <EventIndicator>)",
                event_indicators,
                m,
            )?;
        }
        let mut me = ModelExchange {
            instance,
            states,
            event_indicators,
            event: EventInfo::default(),
        };
        me.event = me.iterate()?;
        let call = me.instance.calls.enter_continuous_time_mode;
        me.instance
            .call(call, |raw| raw.enter_continuous_time_mode())?;
        Ok(me)
    }

    /// `fmi2NewDiscreteStates` (`fmi3UpdateDiscreteStates`) until no new discrete states are
    /// needed.
    fn iterate(&mut self) -> Result<EventInfo> {
        let call = self.instance.calls.new_discrete_states;
        for _ in 0..MAX_EVENT_ITERATIONS {
            let mut raw = RawEventInfo::default();
            self.instance
                .call(call, |r| r.new_discrete_states(&mut raw))?;
            if raw.terminate_simulation != 0 {
                return Err(self.terminate_requested(call));
            }
            if raw.new_discrete_states_needed == 0 {
                return Ok(EventInfo {
                    values_of_continuous_states_changed: raw.values_of_continuous_states_changed
                        != 0,
                    nominals_of_continuous_states_changed: raw
                        .nominals_of_continuous_states_changed
                        != 0,
                    next_time_event: (raw.next_event_time_defined != 0)
                        .then_some(raw.next_event_time),
                });
            }
        }
        Err(ImportError::EventIteration {
            path: self.instance.path().to_path_buf(),
            call,
            instance: self.instance.name.clone(),
            time: self.instance.time,
            iterations: MAX_EVENT_ITERATIONS,
        })
    }

    fn terminate_requested(&self, call: &'static str) -> ImportError {
        ImportError::TerminateRequested {
            path: self.instance.path().to_path_buf(),
            instance: self.instance.name.clone(),
            call,
            time: self.instance.time,
            log: self.instance.last_log().clone(),
        }
    }

    /// The model description of the FMU.
    pub fn description(&self) -> &ModelDescription {
        &self.instance.fmu.description
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.instance.name
    }

    /// The time last set (the experiment's start time at first).
    pub fn time(&self) -> f64 {
        self.instance.time
    }

    /// $n$, the number of continuous states.
    pub fn number_of_states(&self) -> usize {
        self.states
    }

    /// The number of event indicators.
    pub fn number_of_event_indicators(&self) -> usize {
        self.event_indicators
    }

    /// What the FMU logged during the last call that passed (warnings, debug output).
    pub fn last_log(&self) -> &Log {
        self.instance.last_log()
    }

    /// `fmi2SetTime(t)`.
    pub fn set_time(&mut self, t: f64) -> Result<()> {
        let calls = self.instance.calls;
        self.instance.time = t;
        self.instance.call(calls.set_time, |raw| raw.set_time(t))
    }

    /// `fmi2SetContinuousStates(x)`; `x` has [`number_of_states`](Self::number_of_states)
    /// values.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<()> {
        let calls = self.instance.calls;
        self.instance
            .same_length("the continuous states", self.states, x.len())?;
        self.instance.call(calls.set_continuous_states, |raw| {
            raw.set_continuous_states(x)
        })
    }

    /// `fmi2GetDerivatives` into `dx` ([`number_of_states`](Self::number_of_states) values),
    /// each checked finite (a NaN names the derivative's variable).
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<()> {
        let calls = self.instance.calls;
        self.instance
            .same_length("the derivatives", self.states, dx.len())?;
        self.instance
            .call(calls.get_derivatives, |raw| raw.get_derivatives(dx))?;
        self.instance.finite(calls.get_derivatives, dx, |fmu, i| {
            let md = &fmu.description;
            format!("`{}`", md.variables[md.derivatives[i]].name)
        })
    }

    /// `fmi2GetContinuousStates` into `x`, each checked finite.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<()> {
        let calls = self.instance.calls;
        self.instance
            .same_length("the continuous states", self.states, x.len())?;
        self.instance.call(calls.get_continuous_states, |raw| {
            raw.get_continuous_states(x)
        })?;
        self.instance
            .finite(calls.get_continuous_states, x, |fmu, i| {
                let md = &fmu.description;
                format!("`{}`", md.variables[md.continuous_states[i]].name)
            })
    }

    /// `fmi2GetEventIndicators` into `z`
    /// ([`number_of_event_indicators`](Self::number_of_event_indicators) values), each
    /// checked finite. A state event is a sign change of one of them between steps.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<()> {
        let calls = self.instance.calls;
        self.instance
            .same_length("the event indicators", self.event_indicators, z.len())?;
        self.instance.call(calls.get_event_indicators, |raw| {
            raw.get_event_indicators(z)
        })?;
        self.instance.finite(calls.get_event_indicators, z, |_, i| {
            format!("event indicator {i}")
        })
    }

    /// `fmi2SetReal` (`fmi3SetFloat64`): inputs, and tunable parameters.
    pub fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Result<()> {
        self.instance.set_real(vr, value)
    }

    /// `fmi2GetReal` (`fmi3GetFloat64`) into `value` (as long as `vr`), each checked finite.
    pub fn get_real(&mut self, vr: &[u32], value: &mut [f64]) -> Result<()> {
        self.instance.get_real(vr, value)
    }

    /// `fmi2CompletedIntegratorStep` after an accepted step: whether the FMU asks for event
    /// mode (then call [`handle_event`](Self::handle_event)). A request to terminate is
    /// [`ImportError::TerminateRequested`].
    pub fn completed_integrator_step(&mut self) -> Result<bool> {
        let calls = self.instance.calls;
        let (mut enter, mut terminate) = (false, false);
        self.instance.call(calls.completed_integrator_step, |raw| {
            let (status, e, t) = raw.completed_integrator_step();
            (enter, terminate) = (e, t);
            status
        })?;
        if terminate {
            return Err(self.terminate_requested(calls.completed_integrator_step));
        }
        Ok(enter)
    }

    /// The next time event: from the event iteration after initialisation, or after the last
    /// [`handle_event`](Self::handle_event).
    pub fn next_time_event(&self) -> Option<f64> {
        self.event.next_time_event
    }

    /// Handles an event at the current time (a time event reached, a state event located, or
    /// a request of [`completed_integrator_step`](Self::completed_integrator_step)):
    /// `fmi2EnterEventMode`, event iteration, `fmi2EnterContinuousTimeMode`.
    pub fn handle_event(&mut self) -> Result<EventInfo> {
        let calls = self.instance.calls;
        self.instance
            .call(calls.enter_event_mode, |raw| raw.enter_event_mode())?;
        self.event = self.iterate()?;
        self.instance
            .call(calls.enter_continuous_time_mode, |raw| {
                raw.enter_continuous_time_mode()
            })?;
        Ok(self.event)
    }
}
