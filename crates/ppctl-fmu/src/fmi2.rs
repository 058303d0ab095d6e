//! The FMI 2.0 C functions, for co-simulation: each checks its pointers, hands the call to an
//! [`Instance`], and logs an error through the importer's logger with the instance's name.
//! Functions of model exchange and of FMU state answer `fmi2Error`, as the model description
//! declares (`canGetAndSetFMUstate="false"`). The C types are those of `fmi2FunctionTypes.h`
//! and `fmi2TypesPlatform.h`: the few this file needs, written out.
//!
//! A panic never crosses into the importer: every function runs its work under
//! `catch_unwind` and answers `fmi2Fatal` if it panicked.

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

/// What `fmi2Component` points to.
struct Component {
    name: CString,
    logger: Option<Logger>,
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
        // SAFETY: the importer's logger, with the format "%s" and one C string for it.
        unsafe {
            logger(
                self.environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    /// `result` as a status, an error logged.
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
    // SAFETY: `c` came from fmi2Instantiate and is not freed (the importer's contract).
    let component = unsafe { &mut *(c as *mut Component) };
    catch_unwind(AssertUnwindSafe(|| f(component))).unwrap_or(FATAL)
}

/// The path of the resources folder from `fmuResourceLocation`, a `file:` URI.
fn resources(location: &str) -> String {
    let path = location
        .strip_prefix("file://")
        .or_else(|| location.strip_prefix("file:"))
        .unwrap_or(location);
    // Percent-decoding: the bytes %XX of a URI path.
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
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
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
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: a C string of the importer's.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let (logger, environment) = if functions.is_null() {
        (None, std::ptr::null_mut())
    } else {
        // SAFETY: the importer's callbacks, valid for the instance's life.
        let f = unsafe { &*functions };
        (f.logger, f.environment)
    };
    let name = CString::new(text(instance_name)).unwrap_or_default();
    let result = catch_unwind(|| {
        if fmu_type != CO_SIMULATION {
            return Err("this FMU is for co-simulation only".to_string());
        }
        let folder = resources(&text(resource_location));
        let path = std::path::Path::new(&folder).join(SCENARIO_FILE);
        let scenario = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read the FMU's scenario {}: {e}", path.display()))?;
        let instance = Instance::new(&scenario, &path.display().to_string())?;
        let wanted = text(guid);
        if wanted != instance.model.guid {
            return Err(format!(
                "GUID {wanted} is not this FMU's ({}): its modelDescription.xml and its scenario differ",
                instance.model.guid
            ));
        }
        Ok(instance)
    });
    let message = match result {
        Ok(Ok(instance)) => {
            let component = Box::new(Component {
                name,
                logger,
                environment,
                instance,
            });
            return Box::into_raw(component) as *mut c_void;
        }
        Ok(Err(message)) => message,
        Err(_) => "the FMU panicked while instantiating".to_string(),
    };
    if let Some(logger) = logger {
        let text = CString::new(message).unwrap_or_default();
        // SAFETY: as in Component::log.
        unsafe {
            logger(
                environment,
                name.as_ptr(),
                ERROR,
                c"logError".as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw in fmi2Instantiate, freed once (the importer's contract).
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    _on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    unsafe { with(c, |_| OK) }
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
    unsafe {
        with(c, |k| {
            let r = k.instance.setup(start);
            k.status(r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.enter_initialization();
            k.status(r)
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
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
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            k.instance.phase = Phase::Terminated;
            OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.reset();
            k.status(r)
        })
    }
}

/// `n` value references and values from C arrays.
unsafe fn slices<'a, T>(
    vr: *const c_uint,
    n: usize,
    values: *const T,
) -> Option<(&'a [c_uint], &'a [T])> {
    if n == 0 {
        return Some((&[], &[]));
    }
    if vr.is_null() || values.is_null() {
        return None;
    }
    // SAFETY: arrays of `n` entries of the importer's.
    Some(unsafe {
        (
            std::slice::from_raw_parts(vr, n),
            std::slice::from_raw_parts(values, n),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *const f64,
) -> Status {
    unsafe {
        with(c, |k| {
            let Some((vr, values)) = slices(vr, n, values) else {
                return ERROR;
            };
            for (&r, &v) in vr.iter().zip(values) {
                if let Err(e) = k.instance.set_real(r, v) {
                    return k.status(Err(e));
                }
            }
            OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    values: *mut f64,
) -> Status {
    unsafe {
        with(c, |k| {
            if n > 0 && (vr.is_null() || values.is_null()) {
                return ERROR;
            }
            for i in 0..n {
                // SAFETY (of the enclosing block): arrays of `n` entries of the importer's.
                let r = *vr.add(i);
                match k.instance.get_real(r) {
                    Ok(v) => *values.add(i) = v,
                    Err(e) => return k.status(Err(e)),
                }
            }
            OK
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: *mut c_void,
    t: f64,
    h: f64,
    _no_set_prior_state: c_int,
) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.do_step(t, h);
            k.status(r)
        })
    }
}

/// A function this FMU does not offer: an error, logged.
unsafe fn unsupported(c: *mut c_void, what: &str) -> Status {
    unsafe {
        with(c, |k| {
            k.status(Err(format!("{what} is not supported by this FMU")))
        })
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut c_int,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2GetInteger (it has no integer variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut c_int,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2GetBoolean (it has no boolean variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *mut *const c_char,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2GetString (it has no string variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const c_int,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2SetInteger (it has no integer variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const c_int,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2SetBoolean (it has no boolean variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const c_uint,
    n: usize,
    _v: *const *const c_char,
) -> Status {
    if n == 0 {
        OK
    } else {
        unsafe { unsupported(c, "fmi2SetString (it has no string variable)") }
    }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2GetFMUstate") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, _s: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2SetFMUstate") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, _s: *mut *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2FreeFMUstate") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    _s: *mut c_void,
    _size: *mut usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializedFMUstateSize") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    _s: *mut c_void,
    _b: *mut c_char,
    _size: usize,
) -> Status {
    unsafe { unsupported(c, "fmi2SerializeFMUstate") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _b: *const c_char,
    _size: usize,
    _s: *mut *mut c_void,
) -> Status {
    unsafe { unsupported(c, "fmi2DeSerializeFMUstate") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const c_uint,
    _nu: usize,
    _z: *const c_uint,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetDirectionalDerivative") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _n: usize,
    _o: *const c_int,
    _v: *const f64,
) -> Status {
    unsafe { unsupported(c, "fmi2SetRealInputDerivatives") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const c_uint,
    _n: usize,
    _o: *const c_int,
    _v: *mut f64,
) -> Status {
    unsafe { unsupported(c, "fmi2GetRealOutputDerivatives") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    unsafe { unsupported(c, "fmi2CancelStep (doStep is synchronous)") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> Status {
    unsafe { unsupported(c, "fmi2GetStatus (doStep is synchronous)") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, _k: c_int, _v: *mut f64) -> Status {
    unsafe { unsupported(c, "fmi2GetRealStatus") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> Status {
    unsafe { unsupported(c, "fmi2GetIntegerStatus") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, _k: c_int, _v: *mut c_int) -> Status {
    unsafe { unsupported(c, "fmi2GetBooleanStatus") }
}
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    _k: c_int,
    _v: *mut *const c_char,
) -> Status {
    unsafe { unsupported(c, "fmi2GetStringStatus") }
}
