//! The FMI 2.0 C functions, for co-simulation, over [`ffi`](crate::ffi): their C signatures
//! and the variadic logger of `fmi2CallbackFunctions`. Model exchange, FMU state, the integer,
//! boolean and string functions and the asynchronous status answer `fmi2Error`, logged, as the
//! model description declares (`canGetAndSetFMUstate="false"`). The C types are those of
//! `fmi2FunctionTypes.h`: the few this file needs, written out.

#![allow(unsafe_code)]
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::ffi::{self, text, unsupported, Status, OK};
use std::ffi::{c_char, c_int, c_uint, c_void, CString};

const CO_SIMULATION: c_int = 1;

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    environment: *mut c_void,
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// The resources folder from `fmuResourceLocation`, a `file:` URI, percent-decoded.
fn resources(location: &str) -> String {
    let path = location
        .strip_prefix("file://")
        .or_else(|| location.strip_prefix("file:"))
        .unwrap_or(location);
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&path[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    _logging_on: c_int,
) -> *mut c_void {
    let (logger, environment) = if functions.is_null() {
        (None, std::ptr::null_mut())
    } else {
        // SAFETY: the importer's callbacks, valid for the instance's life.
        let f = unsafe { &*functions };
        (f.logger, f.environment)
    };
    let name = CString::new(text(instance_name)).unwrap_or_default();
    // The environment pointer is the importer's, handed back to its logger only.
    let environment = environment as usize;
    let log = Box::new(move |status: Status, message: &str| {
        let Some(logger) = logger else { return };
        let (category, message) = ffi::c_message(status, message);
        // SAFETY: the importer's logger, with the format "%s" and one C string for it.
        unsafe {
            logger(
                environment as *mut c_void,
                name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    });
    if fmu_type != CO_SIMULATION {
        log(ffi::ERROR, "this FMU is for co-simulation only");
        return std::ptr::null_mut();
    }
    ffi::instantiate(&resources(&text(resource_location)), &text(guid), log)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    unsafe { ffi::free(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    _on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    unsafe { ffi::with(c, |_| OK) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> Status {
    unsafe { ffi::setup(c, start) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    unsafe { ffi::enter_initialization(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    unsafe { ffi::exit_initialization(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    unsafe { ffi::terminate(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    unsafe { ffi::reset(c) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const f64,
) -> Status {
    unsafe { ffi::set_reals(c, vr, values, n) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *mut f64,
) -> Status {
    unsafe { ffi::get_reals(c, vr, values, n, false) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior_state: c_int,
) -> Status {
    unsafe { ffi::do_step(c, t, h) }
}

unsupported!(
    fmi2GetInteger,
    fmi2GetBoolean,
    fmi2GetString,
    fmi2SetInteger,
    fmi2SetBoolean,
    fmi2SetString,
    fmi2GetFMUstate,
    fmi2SetFMUstate,
    fmi2FreeFMUstate,
    fmi2SerializedFMUstateSize,
    fmi2SerializeFMUstate,
    fmi2DeSerializeFMUstate,
    fmi2GetDirectionalDerivative,
    fmi2SetRealInputDerivatives,
    fmi2GetRealOutputDerivatives,
    fmi2CancelStep,
    fmi2GetStatus,
    fmi2GetRealStatus,
    fmi2GetIntegerStatus,
    fmi2GetBooleanStatus,
    fmi2GetStringStatus,
);
