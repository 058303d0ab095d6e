//! The FMI 3.0 C functions, for co-simulation, over the same [`Instance`] as FMI 2.0: the same
//! variables as `Float64`, and the independent variable `time`. Model exchange, scheduled
//! execution, clocks, events, other types and FMU state answer `fmi3Error`, logged, as the
//! model description declares. The C types are those of `fmi3FunctionTypes.h`, written out.
//!
//! A panic never crosses into the importer: every function runs its work under
//! `catch_unwind` and answers `fmi3Fatal` if it panicked.

#![allow(unsafe_code)]
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::instance::{Instance, Phase};
use crate::model::SCENARIO_FILE;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

type Status = c_int;
const OK: Status = 0;
const ERROR: Status = 3;
const FATAL: Status = 4;

type LogMessage = unsafe extern "C" fn(*mut c_void, Status, *const c_char, *const c_char);

/// What `fmi3Instance` points to.
struct Component {
    logger: Option<LogMessage>,
    environment: *mut c_void,
    instance: Instance,
}

impl Component {
    fn log(&self, status: Status, message: &str) {
        let Some(logger) = self.logger else { return };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        let category = if status >= ERROR {
            c"logError"
        } else {
            c"logInfo"
        };
        // SAFETY: the importer's callback, with C strings that outlive the call.
        unsafe { logger(self.environment, status, category.as_ptr(), text.as_ptr()) };
    }

    fn status(&mut self, result: Result<(), String>) -> Status {
        match result {
            Ok(()) => OK,
            Err(message) => {
                self.log(ERROR, &message);
                ERROR
            }
        }
    }
}

/// Runs `f` on the component behind `c`; a null pointer is an error, a panic fatal.
unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Component) -> Status) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: `c` came from fmi3InstantiateCoSimulation and is not freed (the importer's
    // contract).
    let component = unsafe { &mut *(c as *mut Component) };
    catch_unwind(AssertUnwindSafe(|| f(component))).unwrap_or(FATAL)
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const c_uint,
    _n_required_intermediate: usize,
    environment: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *const c_void,
) -> *mut c_void {
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: a C string of the importer's.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let result = catch_unwind(|| {
        let path = std::path::Path::new(&text(resource_path)).join(SCENARIO_FILE);
        let scenario = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read the FMU's scenario {}: {e}", path.display()))?;
        let instance = Instance::new(&scenario, &path.display().to_string())?;
        let wanted = text(token);
        if wanted != instance.model.guid {
            return Err(format!(
                "instantiationToken {wanted} is not this FMU's ({}): its modelDescription.xml and \
                 its scenario differ",
                instance.model.guid
            ));
        }
        Ok(instance)
    });
    let message = match result {
        Ok(Ok(instance)) => {
            let component = Box::new(Component {
                logger: log_message,
                environment,
                instance,
            });
            return Box::into_raw(component) as *mut c_void;
        }
        Ok(Err(message)) => message,
        Err(_) => "the FMU panicked while instantiating".to_string(),
    };
    if let Some(logger) = log_message {
        let text = CString::new(message).unwrap_or_default();
        // SAFETY: as in Component::log.
        unsafe { logger(environment, ERROR, c"logError".as_ptr(), text.as_ptr()) };
    }
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange() -> *mut c_void {
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution() -> *mut c_void {
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw, freed once (the importer's contract).
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: *mut c_void,
    _on: bool,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    unsafe { with(c, |_| OK) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: *mut c_void,
    _tolerance_defined: bool,
    _tolerance: f64,
    start: f64,
    _stop_defined: bool,
    _stop: f64,
) -> Status {
    unsafe {
        with(c, |k| {
            let r = k
                .instance
                .setup(start)
                .and_then(|()| k.instance.enter_initialization());
            k.status(r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.exit_initialization();
            if r.is_err() {
                k.instance.phase = Phase::Terminated;
            }
            k.status(r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(c: *mut c_void) -> Status {
    unsafe { with(c, |_| OK) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            k.instance.phase = Phase::Terminated;
            OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.reset();
            k.status(r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: *mut c_void,
    vr: *const c_uint,
    n_vr: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    unsafe {
        with(c, |k| {
            if n_vr != n_values || (n_vr > 0 && (vr.is_null() || values.is_null())) {
                return k.status(Err("fmi3SetFloat64: one value a value reference".into()));
            }
            for i in 0..n_vr {
                // SAFETY (of the enclosing block): arrays of `n_vr` entries of the importer's.
                if let Err(e) = k.instance.set_real(*vr.add(i), *values.add(i)) {
                    return k.status(Err(e));
                }
            }
            OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: *mut c_void,
    vr: *const c_uint,
    n_vr: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    unsafe {
        with(c, |k| {
            if n_vr != n_values || (n_vr > 0 && (vr.is_null() || values.is_null())) {
                return k.status(Err("fmi3GetFloat64: one value a value reference".into()));
            }
            let time = k.instance.model.time_vr();
            for i in 0..n_vr {
                // SAFETY (of the enclosing block): arrays of `n_vr` entries of the importer's.
                let r = *vr.add(i);
                let v = if r == time {
                    Ok(k.instance.time())
                } else {
                    k.instance.get_real(r)
                };
                match v {
                    Ok(v) => *values.add(i) = v,
                    Err(e) => return k.status(Err(e)),
                }
            }
            OK
        })
    }
}

#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior_state: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.do_step(t, h);
            // SAFETY (of the enclosing block): the importer's out-parameters, where given.
            for flag in [event_handling_needed, terminate_simulation, early_return] {
                if !flag.is_null() {
                    *flag = false;
                }
            }
            if !last_successful_time.is_null() {
                *last_successful_time = k.instance.time();
            }
            k.status(r)
        })
    }
}

/// Functions this FMU does not offer: each answers `fmi3Error`, logged with its name. Their
/// arguments after the instance are not read, so they are not declared.
macro_rules! unsupported {
    ($($name:ident),* $(,)?) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut c_void) -> Status {
            unsafe {
                with(c, |k| {
                    k.status(Err(format!("{} is not supported by this FMU", stringify!($name))))
                })
            }
        }
    )*};
}

unsupported!(
    fmi3EnterEventMode,
    fmi3GetFloat32,
    fmi3GetInt8,
    fmi3GetUInt8,
    fmi3GetInt16,
    fmi3GetUInt16,
    fmi3GetInt32,
    fmi3GetUInt32,
    fmi3GetInt64,
    fmi3GetUInt64,
    fmi3GetBoolean,
    fmi3GetString,
    fmi3GetBinary,
    fmi3GetClock,
    fmi3SetFloat32,
    fmi3SetInt8,
    fmi3SetUInt8,
    fmi3SetInt16,
    fmi3SetUInt16,
    fmi3SetInt32,
    fmi3SetUInt32,
    fmi3SetInt64,
    fmi3SetUInt64,
    fmi3SetBoolean,
    fmi3SetString,
    fmi3SetBinary,
    fmi3SetClock,
    fmi3GetNumberOfVariableDependencies,
    fmi3GetVariableDependencies,
    fmi3GetFMUState,
    fmi3SetFMUState,
    fmi3FreeFMUState,
    fmi3SerializedFMUStateSize,
    fmi3SerializeFMUState,
    fmi3DeserializeFMUState,
    fmi3GetDirectionalDerivative,
    fmi3GetAdjointDerivative,
    fmi3EnterConfigurationMode,
    fmi3ExitConfigurationMode,
    fmi3GetIntervalDecimal,
    fmi3GetIntervalFraction,
    fmi3GetShiftDecimal,
    fmi3GetShiftFraction,
    fmi3SetIntervalDecimal,
    fmi3SetIntervalFraction,
    fmi3SetShiftDecimal,
    fmi3SetShiftFraction,
    fmi3EvaluateDiscreteStates,
    fmi3UpdateDiscreteStates,
    fmi3EnterContinuousTimeMode,
    fmi3CompletedIntegratorStep,
    fmi3SetTime,
    fmi3SetContinuousStates,
    fmi3GetContinuousStateDerivatives,
    fmi3GetEventIndicators,
    fmi3GetContinuousStates,
    fmi3GetNominalsOfContinuousStates,
    fmi3GetNumberOfEventIndicators,
    fmi3GetNumberOfContinuousStates,
    fmi3GetOutputDerivatives,
    fmi3ActivateModelPartition,
);
