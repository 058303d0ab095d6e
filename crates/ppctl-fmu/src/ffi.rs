//! What the FMI 2.0 and 3.0 C functions share: the component behind the importer's pointer,
//! its log, the life cycle's calls, and the answer to a function this FMU does not offer.
//! `fmi2.rs` and `fmi3.rs` differ only in their C signatures and their loggers.
//!
//! A panic never crosses into the importer: every call runs under `catch_unwind` and answers
//! `Fatal` if it panicked.

#![allow(unsafe_code)]

use crate::instance::{Instance, Phase};
use crate::model::SCENARIO_FILE;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `fmi2Status` / `fmi3Status`: the same numbers.
pub type Status = c_int;
/// All went well.
pub const OK: Status = 0;
/// The call failed; the instance may go on after a reset.
pub const ERROR: Status = 3;
/// The FMU panicked.
pub const FATAL: Status = 4;

/// Sends a message to the importer's logger (error or info by status).
pub type Log = Box<dyn Fn(Status, &str)>;

/// What the importer's pointer points to: the instance and how to log for it.
pub struct Component {
    /// The importer's logger.
    pub log: Log,
    /// The instance.
    pub instance: Instance,
}

impl Component {
    /// `result` as a status, an error logged.
    pub fn status(&mut self, result: Result<(), String>) -> Status {
        match result {
            Ok(()) => OK,
            Err(message) => {
                (self.log)(ERROR, &message);
                ERROR
            }
        }
    }
}

/// A message as an importer's logger takes it: its category (`logError` or `logInfo`) and its
/// text, as C strings.
pub fn c_message(status: Status, message: &str) -> (&'static CStr, CString) {
    let category = if status >= ERROR {
        c"logError"
    } else {
        c"logInfo"
    };
    (
        category,
        CString::new(message.replace('\0', " ")).unwrap_or_default(),
    )
}

/// A C string of the importer's, or empty for a null pointer.
pub fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: a null-terminated string of the importer's.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The instance of the scenario in the folder `resources`, if `token` (the GUID or the
/// instantiation token) is this FMU's; an error, logged by `log`, otherwise. The component's
/// pointer for the importer.
pub fn instantiate(resources: &str, token: &str, log: Log) -> *mut c_void {
    let made = catch_unwind(|| {
        let path = std::path::Path::new(resources).join(SCENARIO_FILE);
        let scenario = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read the FMU's scenario {}: {e}", path.display()))?;
        let instance = Instance::new(&scenario, &path.display().to_string())?;
        if token != instance.model.guid {
            return Err(format!(
                "the token {token} is not this FMU's ({}): its modelDescription.xml and its \
                 scenario differ",
                instance.model.guid
            ));
        }
        Ok(instance)
    });
    match made {
        Ok(Ok(instance)) => Box::into_raw(Box::new(Component { log, instance })) as *mut c_void,
        Ok(Err(message)) => {
            log(ERROR, &message);
            std::ptr::null_mut()
        }
        Err(_) => {
            log(FATAL, "the FMU panicked while instantiating");
            std::ptr::null_mut()
        }
    }
}

/// Runs `f` on the component behind `c`; a null pointer is an error, a panic fatal.
///
/// # Safety
/// `c` is null or a pointer [`instantiate`] returned and [`free`] has not freed.
pub unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Component) -> Status) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: the caller's contract.
    let component = unsafe { &mut *(c as *mut Component) };
    catch_unwind(AssertUnwindSafe(|| f(component))).unwrap_or(FATAL)
}

/// Frees the component behind `c`.
///
/// # Safety
/// As for [`with`]; `c` is not used after.
pub unsafe fn free(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: made by Box::into_raw in `instantiate`, freed once (the caller's contract).
        drop(unsafe { Box::from_raw(c as *mut Component) });
    }
}

/// The start time, then initialisation mode: FMI 2.0's `SetupExperiment` and
/// `EnterInitializationMode` in turn, FMI 3.0's `EnterInitializationMode` at once.
///
/// # Safety
/// As for [`with`].
pub unsafe fn setup(c: *mut c_void, start: f64) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.setup(start);
            k.status(r)
        })
    }
}

/// # Safety
/// As for [`with`].
pub unsafe fn enter_initialization(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.enter_initialization();
            k.status(r)
        })
    }
}

/// The scenario built with the parameters set and the state started; a failure ends the
/// instance (only reset or free after).
///
/// # Safety
/// As for [`with`].
pub unsafe fn exit_initialization(c: *mut c_void) -> Status {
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

/// # Safety
/// As for [`with`].
pub unsafe fn terminate(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            k.instance.phase = Phase::Terminated;
            OK
        })
    }
}

/// # Safety
/// As for [`with`].
pub unsafe fn reset(c: *mut c_void) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.reset();
            k.status(r)
        })
    }
}

/// # Safety
/// As for [`with`].
pub unsafe fn do_step(c: *mut c_void, t: f64, h: f64) -> Status {
    unsafe {
        with(c, |k| {
            let r = k.instance.do_step(t, h);
            k.status(r)
        })
    }
}

/// Sets `n` variables from C arrays.
///
/// # Safety
/// As for [`with`]; `vr` and `values` hold `n` entries.
pub unsafe fn set_reals(c: *mut c_void, vr: *const u32, values: *const f64, n: usize) -> Status {
    unsafe {
        with(c, |k| {
            if n > 0 && (vr.is_null() || values.is_null()) {
                return k.status(Err("a null array of value references or values".into()));
            }
            for i in 0..n {
                // SAFETY (of the enclosing block): arrays of `n` entries of the importer's.
                if let Err(e) = k.instance.set_real(*vr.add(i), *values.add(i)) {
                    return k.status(Err(e));
                }
            }
            OK
        })
    }
}

/// Gets `n` variables into a C array; with `with_time`, FMI 3.0's independent variable
/// `time` too.
///
/// # Safety
/// As for [`with`]; `vr` and `values` hold `n` entries.
pub unsafe fn get_reals(
    c: *mut c_void,
    vr: *const u32,
    values: *mut f64,
    n: usize,
    with_time: bool,
) -> Status {
    unsafe {
        with(c, |k| {
            if n > 0 && (vr.is_null() || values.is_null()) {
                return k.status(Err("a null array of value references or values".into()));
            }
            let time = with_time.then(|| k.instance.model.time_vr());
            for i in 0..n {
                // SAFETY (of the enclosing block): arrays of `n` entries of the importer's.
                let r = *vr.add(i);
                let v = if Some(r) == time {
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

/// Functions this FMU does not offer: each answers `Error`, logged with its name. Their
/// arguments after the instance are not read, so they are not declared.
macro_rules! unsupported {
    ($($name:ident),* $(,)?) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: *mut std::ffi::c_void) -> $crate::ffi::Status {
            unsafe {
                $crate::ffi::with(c, |k| {
                    k.status(Err(format!("{} is not supported by this FMU", stringify!($name))))
                })
            }
        }
    )*};
}
pub(crate) use unsupported;
