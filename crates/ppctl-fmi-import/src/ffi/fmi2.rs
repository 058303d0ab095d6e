//! The FMI 2.0 C API, declared by hand: the functions this crate calls, from
//! `fmi2FunctionTypes.h` and `fmi2TypesPlatform.h` (vendored under `include/`).
//!
//! `fmi2Component` and `fmi2ComponentEnvironment` are `void*`, `fmi2ValueReference` is
//! `unsigned int`, `fmi2Real` is `double`, `fmi2Boolean`, `fmi2Status` and `fmi2Type` are
//! `int`, `fmi2String` is `const char*`. The structs are laid out as the header's
//! `#pragma pack(push, 8)` lays them out, which on every 64-bit target is `#[repr(C)]`. The
//! variadic `fmi2CallbackLogger` is written in C (`logger.c`).

#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void};

use super::{symbol, LoadError};

pub(super) type Component = *mut c_void;

/// `fmi2CallbackLogger`.
pub(super) type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

extern "C" {
    pub(super) fn ppctl_fmi2_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    pub(super) fn ppctl_fmi2_allocate(nobj: usize, size: usize) -> *mut c_void;
    pub(super) fn ppctl_fmi2_free(obj: *mut c_void);
}

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub(super) struct CallbackFunctions {
    pub(super) logger: Logger,
    pub(super) allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub(super) free_memory: unsafe extern "C" fn(*mut c_void),
    pub(super) step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub(super) component_environment: *mut c_void,
}

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Default)]
pub(crate) struct EventInfo {
    pub(crate) new_discrete_states_needed: c_int,
    pub(crate) terminate_simulation: c_int,
    pub(crate) nominals_of_continuous_states_changed: c_int,
    pub(crate) values_of_continuous_states_changed: c_int,
    pub(crate) next_event_time_defined: c_int,
    pub(crate) next_event_time: f64,
}

pub(super) type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
pub(super) type FreeInstance = unsafe extern "C" fn(Component);
pub(super) type SetupExperiment =
    unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
pub(super) type Unary = unsafe extern "C" fn(Component) -> c_int;
pub(super) type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
pub(super) type SetReal = unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int;
pub(super) type NewDiscreteStates = unsafe extern "C" fn(Component, *mut EventInfo) -> c_int;
pub(super) type CompletedIntegratorStep =
    unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> c_int;
pub(super) type SetTime = unsafe extern "C" fn(Component, f64) -> c_int;
pub(super) type SetArray = unsafe extern "C" fn(Component, *const f64, usize) -> c_int;
pub(super) type GetArray = unsafe extern "C" fn(Component, *mut f64, usize) -> c_int;
pub(super) type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;

/// The functions of both interfaces.
pub(super) struct Common {
    pub(super) instantiate: Instantiate,
    pub(super) free_instance: FreeInstance,
    pub(super) setup_experiment: SetupExperiment,
    pub(super) enter_initialization_mode: Unary,
    pub(super) exit_initialization_mode: Unary,
    pub(super) terminate: Unary,
    pub(super) get_real: GetReal,
    pub(super) set_real: SetReal,
}

/// The functions of model exchange.
pub(super) struct ModelExchangeFns {
    pub(super) enter_event_mode: Unary,
    pub(super) new_discrete_states: NewDiscreteStates,
    pub(super) enter_continuous_time_mode: Unary,
    pub(super) completed_integrator_step: CompletedIntegratorStep,
    pub(super) set_time: SetTime,
    pub(super) set_continuous_states: SetArray,
    pub(super) get_derivatives: GetArray,
    pub(super) get_event_indicators: GetArray,
    pub(super) get_continuous_states: GetArray,
}

/// The functions of co-simulation.
pub(super) struct CoSimulationFns {
    pub(super) do_step: DoStep,
}

/// The model-exchange functions of `library`.
///
/// # Safety
/// As for [`symbol`]: the types are those of fmi2FunctionTypes.h.
pub(super) unsafe fn me_fns(library: &libloading::Library) -> Result<ModelExchangeFns, LoadError> {
    // SAFETY: per the contract.
    unsafe {
        Ok(ModelExchangeFns {
            enter_event_mode: symbol(library, "fmi2EnterEventMode")?,
            new_discrete_states: symbol(library, "fmi2NewDiscreteStates")?,
            enter_continuous_time_mode: symbol(library, "fmi2EnterContinuousTimeMode")?,
            completed_integrator_step: symbol(library, "fmi2CompletedIntegratorStep")?,
            set_time: symbol(library, "fmi2SetTime")?,
            set_continuous_states: symbol(library, "fmi2SetContinuousStates")?,
            get_derivatives: symbol(library, "fmi2GetDerivatives")?,
            get_event_indicators: symbol(library, "fmi2GetEventIndicators")?,
            get_continuous_states: symbol(library, "fmi2GetContinuousStates")?,
        })
    }
}

/// The co-simulation functions of `library`.
///
/// # Safety
/// As for [`symbol`].
pub(super) unsafe fn cs_fns(library: &libloading::Library) -> Result<CoSimulationFns, LoadError> {
    // SAFETY: per the contract.
    unsafe {
        Ok(CoSimulationFns {
            do_step: symbol(library, "fmi2DoStep")?,
        })
    }
}
