//! The FMI 3.0 C API, declared by hand: the functions this crate calls, from
//! `fmi3FunctionTypes.h` and `fmi3PlatformTypes.h` (vendored under `include/`).
//!
//! `fmi3Instance` and `fmi3InstanceEnvironment` are `void*`, `fmi3ValueReference` is
//! `uint32_t`, `fmi3Float64` is `double`, `fmi3Boolean` is C99 `bool` (Rust's `bool`, one byte,
//! where 2.0's `fmi2Boolean` is an `int`), `fmi3Status` is an `int`-sized enum, `fmi3String` is
//! `const char*`. The logger, `fmi3LogMessageCallback`, is not variadic: the FMU formats the
//! message itself, so [`super::log_message`] is a plain Rust function and no C is needed.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void};

use super::{symbol, Kind, LoadError};

type Instance = *mut c_void;

/// `fmi3LogMessageCallback`.
pub(super) type LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

type InstantiateModelExchange = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    *mut c_void,
    LogMessage,
) -> Instance;
type InstantiateCoSimulation = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    *mut c_void,
    LogMessage,
    Option<unsafe extern "C" fn()>,
) -> Instance;
type FreeInstance = unsafe extern "C" fn(Instance);
type EnterInitializationMode = unsafe extern "C" fn(Instance, bool, f64, f64, bool, f64) -> c_int;
type Unary = unsafe extern "C" fn(Instance) -> c_int;
type GetFloat64 = unsafe extern "C" fn(Instance, *const u32, usize, *mut f64, usize) -> c_int;
type SetFloat64 = unsafe extern "C" fn(Instance, *const u32, usize, *const f64, usize) -> c_int;
type UpdateDiscreteStates = unsafe extern "C" fn(
    Instance,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> c_int;
type CompletedIntegratorStep = unsafe extern "C" fn(Instance, bool, *mut bool, *mut bool) -> c_int;
type SetTime = unsafe extern "C" fn(Instance, f64) -> c_int;
type SetArray = unsafe extern "C" fn(Instance, *const f64, usize) -> c_int;
type GetArray = unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int;
type GetCount = unsafe extern "C" fn(Instance, *mut usize) -> c_int;
type DoStep = unsafe extern "C" fn(
    Instance,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> c_int;

/// The functions of both interfaces.
pub(super) struct Common {
    pub(super) free_instance: FreeInstance,
    pub(super) enter_initialization_mode: EnterInitializationMode,
    pub(super) exit_initialization_mode: Unary,
    pub(super) terminate: Unary,
    pub(super) get_float64: GetFloat64,
    pub(super) set_float64: SetFloat64,
}

/// The functions of model exchange.
pub(super) struct ModelExchangeFns {
    pub(super) instantiate: InstantiateModelExchange,
    pub(super) enter_event_mode: Unary,
    pub(super) update_discrete_states: UpdateDiscreteStates,
    pub(super) enter_continuous_time_mode: Unary,
    pub(super) completed_integrator_step: CompletedIntegratorStep,
    pub(super) set_time: SetTime,
    pub(super) set_continuous_states: SetArray,
    pub(super) get_continuous_state_derivatives: GetArray,
    pub(super) get_event_indicators: GetArray,
    pub(super) get_continuous_states: GetArray,
    pub(super) get_number_of_continuous_states: GetCount,
    pub(super) get_number_of_event_indicators: GetCount,
}

/// The functions of co-simulation.
pub(super) struct CoSimulationFns {
    pub(super) instantiate: InstantiateCoSimulation,
    pub(super) do_step: DoStep,
}

/// Every FMI 3.0 function this crate calls, for the interfaces asked for.
pub(super) struct Functions {
    pub(super) common: Common,
    pub(super) model_exchange: Option<ModelExchangeFns>,
    pub(super) co_simulation: Option<CoSimulationFns>,
}

/// The FMI 3.0 functions of `library` for the interfaces asked for.
///
/// # Safety
/// As for [`symbol`]: each type is the one fmi3FunctionTypes.h gives the function named.
pub(super) unsafe fn load(
    library: &libloading::Library,
    model_exchange: bool,
    co_simulation: bool,
) -> Result<Functions, LoadError> {
    let for_kind = |kind| {
        move |e| match e {
            LoadError::Missing(name, _) => LoadError::Missing(name, Some(kind)),
            other => other,
        }
    };
    // SAFETY (every `symbol` call): per the contract.
    unsafe {
        let common = Common {
            free_instance: symbol(library, "fmi3FreeInstance")?,
            enter_initialization_mode: symbol(library, "fmi3EnterInitializationMode")?,
            exit_initialization_mode: symbol(library, "fmi3ExitInitializationMode")?,
            terminate: symbol(library, "fmi3Terminate")?,
            get_float64: symbol(library, "fmi3GetFloat64")?,
            set_float64: symbol(library, "fmi3SetFloat64")?,
        };
        let me = |library: &libloading::Library| -> Result<ModelExchangeFns, LoadError> {
            Ok(ModelExchangeFns {
                instantiate: symbol(library, "fmi3InstantiateModelExchange")?,
                enter_event_mode: symbol(library, "fmi3EnterEventMode")?,
                update_discrete_states: symbol(library, "fmi3UpdateDiscreteStates")?,
                enter_continuous_time_mode: symbol(library, "fmi3EnterContinuousTimeMode")?,
                completed_integrator_step: symbol(library, "fmi3CompletedIntegratorStep")?,
                set_time: symbol(library, "fmi3SetTime")?,
                set_continuous_states: symbol(library, "fmi3SetContinuousStates")?,
                get_continuous_state_derivatives: symbol(
                    library,
                    "fmi3GetContinuousStateDerivatives",
                )?,
                get_event_indicators: symbol(library, "fmi3GetEventIndicators")?,
                get_continuous_states: symbol(library, "fmi3GetContinuousStates")?,
                get_number_of_continuous_states: symbol(
                    library,
                    "fmi3GetNumberOfContinuousStates",
                )?,
                get_number_of_event_indicators: symbol(library, "fmi3GetNumberOfEventIndicators")?,
            })
        };
        let cs = |library: &libloading::Library| -> Result<CoSimulationFns, LoadError> {
            Ok(CoSimulationFns {
                instantiate: symbol(library, "fmi3InstantiateCoSimulation")?,
                do_step: symbol(library, "fmi3DoStep")?,
            })
        };
        Ok(Functions {
            common,
            model_exchange: if model_exchange {
                Some(me(library).map_err(for_kind(Kind::ModelExchange))?)
            } else {
                None
            },
            co_simulation: if co_simulation {
                Some(cs(library).map_err(for_kind(Kind::CoSimulation))?)
            } else {
                None
            },
        })
    }
}
