//! The unsafe layer: the FMI 2.0 and 3.0 C APIs declared by hand (only the functions this
//! crate calls), the loaded binary, and one raw instance with its callback environment.
//!
//! A [`Binary`] holds the function table of its FMU's version ([`Functions`]); each method of
//! [`RawInstance`] dispatches on it, so the modules above call one API whatever the version.
//! FMI 2.0's declarations are in [`fmi2`], 3.0's in [`fmi3`]. Everything above this module is
//! safe Rust.
//!
//! The one function Rust cannot write on stable, the variadic `fmi2CallbackLogger`, is
//! `ppctl_fmi2_logger` in `logger.c`: it formats the message with `vsnprintf` and calls
//! [`log_sink`] through the first field of the [`Environment`] it is given. FMI 3.0's logger is
//! not variadic and is [`log_message`] itself. Both catch every panic, so none crosses into
//! the FMU.
#![allow(unsafe_code)]

mod fmi2;
mod fmi3;

use std::ffi::{c_char, c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::error::{Log, LogLine, Status};
use crate::variable::FmiVersion;

pub(crate) use fmi2::EventInfo;
use fmi2::{
    cs_fns, me_fns, ppctl_fmi2_allocate, ppctl_fmi2_free, ppctl_fmi2_logger, CallbackFunctions,
    CoSimulationFns, Common, Component, FreeInstance, ModelExchangeFns,
};

/// Which interface an instance is of: `fmi2Type`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// Why a binary could not be loaded.
pub(crate) enum LoadError {
    /// `dlopen` (or `LoadLibrary`) refused it; the loader's message.
    Open(String),
    /// A function this crate calls is not exported: its name, and the interface that needs it
    /// (`None`: both do).
    Missing(&'static str, Option<Kind>),
}

/// The names of the C functions, as errors name the calls: one table per version.
pub(crate) struct Calls {
    pub(crate) enter_initialization_mode: &'static str,
    pub(crate) exit_initialization_mode: &'static str,
    pub(crate) set_real: &'static str,
    pub(crate) get_real: &'static str,
    /// The argument of `set_real`, for a length mismatch.
    pub(crate) set_real_values: &'static str,
    /// The argument of `get_real`, for a length mismatch.
    pub(crate) get_real_buffer: &'static str,
    pub(crate) enter_event_mode: &'static str,
    pub(crate) new_discrete_states: &'static str,
    pub(crate) enter_continuous_time_mode: &'static str,
    pub(crate) completed_integrator_step: &'static str,
    pub(crate) set_time: &'static str,
    pub(crate) set_continuous_states: &'static str,
    pub(crate) get_derivatives: &'static str,
    pub(crate) get_event_indicators: &'static str,
    pub(crate) get_continuous_states: &'static str,
    pub(crate) do_step: &'static str,
}

/// FMI 2.0's names.
const FMI2_CALLS: Calls = Calls {
    enter_initialization_mode: "fmi2EnterInitializationMode",
    exit_initialization_mode: "fmi2ExitInitializationMode",
    set_real: "fmi2SetReal",
    get_real: "fmi2GetReal",
    set_real_values: "the values for fmi2SetReal",
    get_real_buffer: "the buffer for fmi2GetReal",
    enter_event_mode: "fmi2EnterEventMode",
    new_discrete_states: "fmi2NewDiscreteStates",
    enter_continuous_time_mode: "fmi2EnterContinuousTimeMode",
    completed_integrator_step: "fmi2CompletedIntegratorStep",
    set_time: "fmi2SetTime",
    set_continuous_states: "fmi2SetContinuousStates",
    get_derivatives: "fmi2GetDerivatives",
    get_event_indicators: "fmi2GetEventIndicators",
    get_continuous_states: "fmi2GetContinuousStates",
    do_step: "fmi2DoStep",
};

/// FMI 3.0's names.
const FMI3_CALLS: Calls = Calls {
    enter_initialization_mode: "fmi3EnterInitializationMode",
    exit_initialization_mode: "fmi3ExitInitializationMode",
    set_real: "fmi3SetFloat64",
    get_real: "fmi3GetFloat64",
    set_real_values: "the values for fmi3SetFloat64",
    get_real_buffer: "the buffer for fmi3GetFloat64",
    enter_event_mode: "fmi3EnterEventMode",
    new_discrete_states: "fmi3UpdateDiscreteStates",
    enter_continuous_time_mode: "fmi3EnterContinuousTimeMode",
    completed_integrator_step: "fmi3CompletedIntegratorStep",
    set_time: "fmi3SetTime",
    set_continuous_states: "fmi3SetContinuousStates",
    get_derivatives: "fmi3GetContinuousStateDerivatives",
    get_event_indicators: "fmi3GetEventIndicators",
    get_continuous_states: "fmi3GetContinuousStates",
    do_step: "fmi3DoStep",
};

/// The function table of a binary, by the version of its FMU.
enum Functions {
    Fmi2 {
        common: Common,
        model_exchange: Option<ModelExchangeFns>,
        co_simulation: Option<CoSimulationFns>,
    },
    Fmi3(fmi3::Functions),
}

/// What `fmi3DoStep` says besides its status (all false for FMI 2.0).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct StepInfo {
    pub(crate) terminate_simulation: bool,
    pub(crate) early_return: bool,
    pub(crate) last_successful_time: f64,
}

/// An FMU's loaded binary: the library and the functions taken from it.
///
/// The function pointers are valid while `library` is loaded, and `library` lives as long as
/// this struct, so every pointer here is valid whenever it is called through `&self`.
pub(crate) struct Binary {
    functions: Functions,
    /// Instances alive now, for `canBeInstantiatedOnlyOncePerProcess`.
    pub(crate) live: AtomicUsize,
    _library: libloading::Library,
}

/// Loads `library` with global symbols (`RTLD_NOW | RTLD_GLOBAL` on Unix) and never unloads it:
/// an interpreter started inside it (libpython) cannot be unloaded safely.
pub(crate) fn preload(library: &Path) -> Result<(), String> {
    #[cfg(unix)]
    let opened = {
        use libloading::os::unix::{Library, RTLD_GLOBAL, RTLD_NOW};
        // SAFETY: loading a library runs its initialisers; the caller named this library to be
        // loaded, which is all that can be checked from here.
        unsafe { Library::open(Some(library), RTLD_NOW | RTLD_GLOBAL) }
    };
    #[cfg(not(unix))]
    // SAFETY: as above.
    let opened = unsafe { libloading::Library::new(library) };
    match opened {
        Ok(lib) => {
            std::mem::forget(lib);
            Ok(())
        }
        Err(e) => Err(e.to_string()),
    }
}

/// Takes `name` from `library` as a `T`.
///
/// # Safety
/// `T` must be the function pointer type that the FMI standard gives `name`.
unsafe fn symbol<T: Copy>(
    library: &libloading::Library,
    name: &'static str,
) -> Result<T, LoadError> {
    let mut bytes = Vec::with_capacity(name.len() + 1);
    bytes.extend_from_slice(name.as_bytes());
    bytes.push(0);
    // SAFETY: the caller guarantees the type; the pointer is copied out, and `Binary` keeps the
    // library loaded for as long as the copy can be called.
    match unsafe { library.get::<T>(&bytes) } {
        Ok(sym) => Ok(*sym),
        Err(_) => Err(LoadError::Missing(name, None)),
    }
}

impl Binary {
    /// Loads the binary at `path` (`RTLD_NOW | RTLD_LOCAL` on Unix, so a missing symbol shows
    /// now and its symbols stay its own) and takes the functions of `version` for the
    /// interfaces asked for.
    pub(crate) fn load(
        path: &Path,
        version: FmiVersion,
        model_exchange: bool,
        co_simulation: bool,
    ) -> Result<Binary, LoadError> {
        #[cfg(unix)]
        let opened = {
            use libloading::os::unix::{Library, RTLD_LOCAL, RTLD_NOW};
            // SAFETY: loading runs the FMU's initialisers. That is the point of importing it; a
            // crash there cannot be caught in-process (see the crate docs).
            unsafe { Library::open(Some(path), RTLD_NOW | RTLD_LOCAL) }.map(Into::into)
        };
        #[cfg(not(unix))]
        // SAFETY: as above.
        let opened = unsafe { libloading::Library::new(path) };
        let library = opened.map_err(|e| LoadError::Open(e.to_string()))?;
        if version == FmiVersion::Fmi3 {
            // SAFETY: the types of `fmi3` are those of fmi3FunctionTypes.h.
            let functions = unsafe { fmi3::load(&library, model_exchange, co_simulation) }?;
            return Ok(Binary {
                functions: Functions::Fmi3(functions),
                live: AtomicUsize::new(0),
                _library: library,
            });
        }
        // SAFETY (every `symbol` call below): each type is the one fmi2FunctionTypes.h gives
        // the function named.
        let common = unsafe {
            Common {
                instantiate: symbol(&library, "fmi2Instantiate")?,
                free_instance: symbol(&library, "fmi2FreeInstance")?,
                setup_experiment: symbol(&library, "fmi2SetupExperiment")?,
                enter_initialization_mode: symbol(&library, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: symbol(&library, "fmi2ExitInitializationMode")?,
                terminate: symbol(&library, "fmi2Terminate")?,
                get_real: symbol(&library, "fmi2GetReal")?,
                set_real: symbol(&library, "fmi2SetReal")?,
            }
        };
        let for_kind = |kind| {
            move |e| match e {
                LoadError::Missing(name, _) => LoadError::Missing(name, Some(kind)),
                other => other,
            }
        };
        let model_exchange = if model_exchange {
            Some(unsafe { me_fns(&library) }.map_err(for_kind(Kind::ModelExchange))?)
        } else {
            None
        };
        let co_simulation = if co_simulation {
            Some(unsafe { cs_fns(&library) }.map_err(for_kind(Kind::CoSimulation))?)
        } else {
            None
        };
        Ok(Binary {
            functions: Functions::Fmi2 {
                common,
                model_exchange,
                co_simulation,
            },
            live: AtomicUsize::new(0),
            _library: library,
        })
    }

    /// The names of the calls, as this binary's standard gives them.
    pub(crate) fn calls(&self) -> &'static Calls {
        match self.functions {
            Functions::Fmi2 { .. } => &FMI2_CALLS,
            Functions::Fmi3(_) => &FMI3_CALLS,
        }
    }
}

/// Log lines kept per call at most; the rest are counted.
const MAX_LINES: usize = 256;
/// Characters kept of one message at most.
const MAX_MESSAGE: usize = 4096;

/// What an instance's logger writes into: the lines since the last call.
#[derive(Default)]
struct Buffer {
    lines: Vec<LogLine>,
    dropped: usize,
}

/// The component environment handed to the FMU. `logger.c` reads the first field, so it must
/// stay first and the struct `#[repr(C)]`.
#[repr(C)]
struct Environment {
    sink: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    buffer: Mutex<Buffer>,
}

/// Text of a C string the FMU passed, `""` for null.
///
/// # Safety
/// `s` is null or points to a NUL-terminated string valid for this call.
unsafe fn text(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        // SAFETY: per the function's contract.
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

/// The non-variadic end of the FMI 2.0 logger: records one formatted line in the environment's
/// buffer. Called by `ppctl_fmi2_logger` only; never unwinds.
unsafe extern "C" fn log_sink(
    environment: *mut c_void,
    _instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU's arguments, passed on under the same contract.
    unsafe { log_message(environment, status, category, message) }
}

/// FMI 3.0's `fmi3LogMessageCallback`, and the end of FMI 2.0's: records one line in the
/// environment's buffer. Never unwinds.
unsafe extern "C" fn log_message(
    environment: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if environment.is_null() {
            return;
        }
        // SAFETY: `environment` is the pointer this module gave the FMU at instantiation; it
        // stays valid until after fmi2FreeInstance (fmi3FreeInstance) returns. Only shared access is made; the
        // buffer is behind a mutex.
        let env = unsafe { &*(environment as *const Environment) };
        // SAFETY: the FMU passes NUL-terminated strings valid for the duration of the call.
        let (category, mut message) = unsafe { (text(category), text(message)) };
        if message.len() > MAX_MESSAGE {
            let mut cut = MAX_MESSAGE;
            while !message.is_char_boundary(cut) {
                cut -= 1;
            }
            message.truncate(cut);
            message.push('…');
        }
        let mut buffer = env.buffer.lock().unwrap_or_else(|e| e.into_inner());
        if buffer.lines.len() < MAX_LINES {
            buffer.lines.push(LogLine {
                status: Status::from_raw(status),
                category,
                message,
                fmi3: false,
            });
        } else {
            buffer.dropped += 1;
        }
    }));
}

/// One FMU instance as the C API sees it: the component pointer, its callbacks and its
/// environment. Safe to call; what each call does is up to the FMU.
pub(crate) struct RawInstance {
    binary: Arc<Binary>,
    component: NonNull<c_void>,
    /// Owned; from `Box::into_raw`, freed in `Drop` after fmi2FreeInstance (fmi3FreeInstance).
    environment: *mut Environment,
    /// Owned, as `environment`; the FMU may keep the pointer until fmi2FreeInstance. Null for
    /// FMI 3.0, which takes the logger and the environment as arguments.
    callbacks: *mut CallbackFunctions,
    /// Call fmi2Terminate (fmi3Terminate) on drop (the instance was initialised and nothing
    /// failed).
    pub(crate) terminate_on_drop: bool,
    /// Call fmi2FreeInstance (fmi3FreeInstance) on drop (no call returned Fatal).
    pub(crate) free_on_drop: bool,
}

// SAFETY: the instance is used through `&mut self` only, so one thread calls it at a time,
// which is what FMI 2.0 and 3.0 ask of an environment. The environment is shared with the FMU
// behind a mutex. Not `Sync`: two threads must not call one instance at once.
unsafe impl Send for RawInstance {}

/// Frees the boxes of a failed instantiation.
///
/// # Safety
/// Both pointers come from `Box::into_raw` (`callbacks` may be null) and are not used again.
unsafe fn free_boxes(environment: *mut Environment, callbacks: *mut CallbackFunctions) {
    // SAFETY: per the contract.
    unsafe {
        if !callbacks.is_null() {
            drop(Box::from_raw(callbacks));
        }
        drop(Box::from_raw(environment));
    }
}

fn take(environment: *mut Environment) -> Log {
    // SAFETY: the environment is valid from instantiation until drop; shared access only.
    let env = unsafe { &*environment };
    let mut buffer = env.buffer.lock().unwrap_or_else(|e| e.into_inner());
    let lines = std::mem::take(&mut buffer.lines);
    let dropped = std::mem::replace(&mut buffer.dropped, 0);
    Log::new(lines, dropped)
}

impl RawInstance {
    /// `fmi2Instantiate`, `fmi3InstantiateModelExchange` or `fmi3InstantiateCoSimulation`
    /// (without event mode or early return). `resource_location` is a `file://` URI of the
    /// `resources` folder for FMI 2.0, its path with a trailing separator for FMI 3.0. On NULL,
    /// the log the FMU wrote while refusing.
    pub(crate) fn instantiate(
        binary: Arc<Binary>,
        name: &CStr,
        kind: Kind,
        guid: &CStr,
        resource_location: &CStr,
        logging: bool,
    ) -> Result<RawInstance, Log> {
        let environment = Box::into_raw(Box::new(Environment {
            sink: log_sink,
            buffer: Mutex::new(Buffer::default()),
        }));
        let mut callbacks = std::ptr::null_mut();
        let component = match &binary.functions {
            Functions::Fmi2 { common, .. } => {
                callbacks = Box::into_raw(Box::new(CallbackFunctions {
                    logger: ppctl_fmi2_logger,
                    allocate_memory: ppctl_fmi2_allocate,
                    free_memory: ppctl_fmi2_free,
                    step_finished: None,
                    component_environment: environment.cast(),
                }));
                // SAFETY: every pointer is valid and NUL-terminated for the call; `callbacks`
                // and its environment outlive the instance (freed in Drop after
                // fmi2FreeInstance).
                unsafe {
                    (common.instantiate)(
                        name.as_ptr(),
                        kind as c_int,
                        guid.as_ptr(),
                        resource_location.as_ptr(),
                        callbacks,
                        0,
                        c_int::from(logging),
                    )
                }
            }
            Functions::Fmi3(f) => match kind {
                // SAFETY: as above; the environment outlives the instance (freed in Drop after
                // fmi3FreeInstance). The instance is made only with its interface's functions
                // loaded.
                Kind::ModelExchange => unsafe {
                    (f.model_exchange
                        .as_ref()
                        .expect("model-exchange functions loaded")
                        .instantiate)(
                        name.as_ptr(),
                        guid.as_ptr(),
                        resource_location.as_ptr(),
                        false,
                        logging,
                        environment.cast(),
                        log_message,
                    )
                },
                // SAFETY: as above; no intermediate variables, no intermediate-update callback.
                Kind::CoSimulation => unsafe {
                    (f.co_simulation
                        .as_ref()
                        .expect("co-simulation functions loaded")
                        .instantiate)(
                        name.as_ptr(),
                        guid.as_ptr(),
                        resource_location.as_ptr(),
                        false,
                        logging,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        environment.cast(),
                        log_message,
                        None,
                    )
                },
            },
        };
        let fmi3 = matches!(binary.functions, Functions::Fmi3(_));
        match NonNull::new(component) {
            Some(component) => {
                binary.live.fetch_add(1, Ordering::SeqCst);
                Ok(RawInstance {
                    binary,
                    component,
                    environment,
                    callbacks,
                    terminate_on_drop: false,
                    free_on_drop: true,
                })
            }
            None => {
                let log = take(environment).of_fmi3(fmi3);
                // SAFETY: the FMU returned no instance, so it holds no pointer to these.
                unsafe { free_boxes(environment, callbacks) };
                Err(log)
            }
        }
    }

    /// The version of the instance's FMU.
    pub(crate) fn version(&self) -> FmiVersion {
        match self.binary.functions {
            Functions::Fmi2 { .. } => FmiVersion::Fmi2,
            Functions::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// The names of the calls, as the instance's standard gives them.
    pub(crate) fn calls(&self) -> &'static Calls {
        self.binary.calls()
    }

    /// The lines logged since the last `take_log` (or since instantiation).
    pub(crate) fn take_log(&self) -> Log {
        take(self.environment).of_fmi3(self.version() == FmiVersion::Fmi3)
    }

    fn c(&self) -> Component {
        self.component.as_ptr()
    }

    fn me(&self) -> &ModelExchangeFns {
        // `ModelExchange` instances are made only from a binary loaded with its functions, and
        // this is called only where `me3` found no FMI 3.0 table.
        match &self.binary.functions {
            Functions::Fmi2 { model_exchange, .. } => model_exchange
                .as_ref()
                .expect("model-exchange functions loaded for a model-exchange instance"),
            Functions::Fmi3(_) => unreachable!("an FMI 2.0 call on an FMI 3.0 instance"),
        }
    }

    fn me3(&self) -> Option<&fmi3::ModelExchangeFns> {
        match &self.binary.functions {
            Functions::Fmi3(f) => Some(
                f.model_exchange
                    .as_ref()
                    .expect("model-exchange functions loaded for a model-exchange instance"),
            ),
            Functions::Fmi2 { .. } => None,
        }
    }

    /// FMI 2.0: `fmi2SetupExperiment`. FMI 3.0 takes the experiment at
    /// [`enter_initialization_mode`](Self::enter_initialization_mode); this does nothing.
    pub(crate) fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        let Functions::Fmi2 { common, .. } = &self.binary.functions else {
            return Status::Ok;
        };
        // SAFETY: a live component of this binary.
        Status::from_raw(unsafe {
            (common.setup_experiment)(
                self.c(),
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// `fmi2EnterInitializationMode`, or `fmi3EnterInitializationMode` with the experiment
    /// (which FMI 2.0 took at `fmi2SetupExperiment`).
    pub(crate) fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY (both): a live component of this binary.
        Status::from_raw(match &self.binary.functions {
            Functions::Fmi2 { common, .. } => unsafe {
                (common.enter_initialization_mode)(self.c())
            },
            Functions::Fmi3(f) => unsafe {
                (f.common.enter_initialization_mode)(
                    self.c(),
                    tolerance.is_some(),
                    tolerance.unwrap_or(0.0),
                    start,
                    stop.is_some(),
                    stop.unwrap_or(0.0),
                )
            },
        })
    }

    /// `fmi2ExitInitializationMode` (`fmi3ExitInitializationMode`).
    pub(crate) fn exit_initialization_mode(&mut self) -> Status {
        // SAFETY (both): a live component of this binary.
        Status::from_raw(match &self.binary.functions {
            Functions::Fmi2 { common, .. } => unsafe {
                (common.exit_initialization_mode)(self.c())
            },
            Functions::Fmi3(f) => unsafe { (f.common.exit_initialization_mode)(self.c()) },
        })
    }

    /// `fmi2GetReal` (`fmi3GetFloat64`) of the first `min(vr.len(), value.len())` references.
    pub(crate) fn get_real(&mut self, vr: &[u32], value: &mut [f64]) -> Status {
        let n = vr.len().min(value.len());
        // SAFETY (both): both arrays hold at least `n` elements.
        Status::from_raw(match &self.binary.functions {
            Functions::Fmi2 { common, .. } => unsafe {
                (common.get_real)(self.c(), vr.as_ptr(), n, value.as_mut_ptr())
            },
            Functions::Fmi3(f) => unsafe {
                (f.common.get_float64)(self.c(), vr.as_ptr(), n, value.as_mut_ptr(), n)
            },
        })
    }

    /// `fmi2SetReal` (`fmi3SetFloat64`) of the first `min(vr.len(), value.len())` references.
    pub(crate) fn set_real(&mut self, vr: &[u32], value: &[f64]) -> Status {
        let n = vr.len().min(value.len());
        // SAFETY (both): both arrays hold at least `n` elements.
        Status::from_raw(match &self.binary.functions {
            Functions::Fmi2 { common, .. } => unsafe {
                (common.set_real)(self.c(), vr.as_ptr(), n, value.as_ptr())
            },
            Functions::Fmi3(f) => unsafe {
                (f.common.set_float64)(self.c(), vr.as_ptr(), n, value.as_ptr(), n)
            },
        })
    }

    /// `fmi2EnterEventMode` (`fmi3EnterEventMode`).
    pub(crate) fn enter_event_mode(&mut self) -> Status {
        // SAFETY (both): a live component of this binary.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.enter_event_mode)(self.c()) },
            None => unsafe { (self.me().enter_event_mode)(self.c()) },
        })
    }

    /// `fmi2NewDiscreteStates`, or `fmi3UpdateDiscreteStates` into the same fields.
    pub(crate) fn new_discrete_states(&mut self, info: &mut EventInfo) -> Status {
        let Some(f) = self.me3() else {
            // SAFETY: `info` is a valid fmi2EventInfo for the call.
            return Status::from_raw(unsafe { (self.me().new_discrete_states)(self.c(), info) });
        };
        let mut flags = [false; 5];
        let mut next = 0.0;
        let [update, terminate, nominals, values, defined] = &mut flags;
        // SAFETY: every out-pointer is valid for the call.
        let status = unsafe {
            (f.update_discrete_states)(
                self.c(),
                update,
                terminate,
                nominals,
                values,
                defined,
                &mut next,
            )
        };
        let [update, terminate, nominals, values, defined] = flags.map(c_int::from);
        *info = EventInfo {
            new_discrete_states_needed: update,
            terminate_simulation: terminate,
            nominals_of_continuous_states_changed: nominals,
            values_of_continuous_states_changed: values,
            next_event_time_defined: defined,
            next_event_time: next,
        };
        Status::from_raw(status)
    }

    /// `fmi2EnterContinuousTimeMode` (`fmi3EnterContinuousTimeMode`).
    pub(crate) fn enter_continuous_time_mode(&mut self) -> Status {
        // SAFETY (both): a live component of this binary.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.enter_continuous_time_mode)(self.c()) },
            None => unsafe { (self.me().enter_continuous_time_mode)(self.c()) },
        })
    }

    /// `fmi2CompletedIntegratorStep(c, fmi2True, …)` (FMI 3.0 alike): (status, enterEventMode,
    /// terminateSimulation).
    pub(crate) fn completed_integrator_step(&mut self) -> (Status, bool, bool) {
        if let Some(f) = self.me3() {
            let (mut enter, mut terminate) = (false, false);
            // SAFETY: both out-pointers are valid for the call.
            let status = unsafe {
                (f.completed_integrator_step)(self.c(), true, &mut enter, &mut terminate)
            };
            return (Status::from_raw(status), enter, terminate);
        }
        let (mut enter, mut terminate) = (0, 0);
        // SAFETY: both out-pointers are valid for the call.
        let status = unsafe {
            (self.me().completed_integrator_step)(self.c(), 1, &mut enter, &mut terminate)
        };
        (Status::from_raw(status), enter != 0, terminate != 0)
    }

    /// `fmi2SetTime` (`fmi3SetTime`).
    pub(crate) fn set_time(&mut self, time: f64) -> Status {
        // SAFETY (both): a live component of this binary.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.set_time)(self.c(), time) },
            None => unsafe { (self.me().set_time)(self.c(), time) },
        })
    }

    /// `fmi2SetContinuousStates(c, x, x.len())` (FMI 3.0 alike).
    pub(crate) fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        // SAFETY (both): `x` holds `x.len()` elements.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.set_continuous_states)(self.c(), x.as_ptr(), x.len()) },
            None => unsafe { (self.me().set_continuous_states)(self.c(), x.as_ptr(), x.len()) },
        })
    }

    /// `fmi2GetDerivatives(c, dx, dx.len())` (`fmi3GetContinuousStateDerivatives`).
    pub(crate) fn get_derivatives(&mut self, dx: &mut [f64]) -> Status {
        // SAFETY (both): `dx` holds `dx.len()` elements.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe {
                (f.get_continuous_state_derivatives)(self.c(), dx.as_mut_ptr(), dx.len())
            },
            None => unsafe { (self.me().get_derivatives)(self.c(), dx.as_mut_ptr(), dx.len()) },
        })
    }

    /// `fmi2GetEventIndicators(c, z, z.len())` (FMI 3.0 alike).
    pub(crate) fn get_event_indicators(&mut self, z: &mut [f64]) -> Status {
        // SAFETY (both): `z` holds `z.len()` elements.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.get_event_indicators)(self.c(), z.as_mut_ptr(), z.len()) },
            None => unsafe { (self.me().get_event_indicators)(self.c(), z.as_mut_ptr(), z.len()) },
        })
    }

    /// `fmi2GetContinuousStates(c, x, x.len())` (FMI 3.0 alike).
    pub(crate) fn get_continuous_states(&mut self, x: &mut [f64]) -> Status {
        // SAFETY (both): `x` holds `x.len()` elements.
        Status::from_raw(match self.me3() {
            Some(f) => unsafe { (f.get_continuous_states)(self.c(), x.as_mut_ptr(), x.len()) },
            None => unsafe { (self.me().get_continuous_states)(self.c(), x.as_mut_ptr(), x.len()) },
        })
    }

    /// FMI 3.0: `fmi3GetNumberOfContinuousStates` into `n`. FMI 2.0 has no such call: `n` is
    /// left as it is.
    pub(crate) fn get_number_of_continuous_states(&mut self, n: &mut usize) -> Status {
        match self.me3() {
            // SAFETY: the out-pointer is valid for the call.
            Some(f) => {
                Status::from_raw(unsafe { (f.get_number_of_continuous_states)(self.c(), n) })
            }
            None => Status::Ok,
        }
    }

    /// FMI 3.0: `fmi3GetNumberOfEventIndicators` into `n`; as
    /// [`get_number_of_continuous_states`](Self::get_number_of_continuous_states).
    pub(crate) fn get_number_of_event_indicators(&mut self, n: &mut usize) -> Status {
        match self.me3() {
            // SAFETY: the out-pointer is valid for the call.
            Some(f) => Status::from_raw(unsafe { (f.get_number_of_event_indicators)(self.c(), n) }),
            None => Status::Ok,
        }
    }

    /// `fmi2DoStep(c, t, h, fmi2True)`, or `fmi3DoStep(c, t, h, true, …)` with what it says
    /// besides its status.
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> (Status, StepInfo) {
        const LOADED: &str = "co-simulation functions loaded for a co-simulation instance";
        match &self.binary.functions {
            Functions::Fmi2 { co_simulation, .. } => {
                let cs = co_simulation.as_ref().expect(LOADED);
                // SAFETY: a live component of this binary.
                let status = unsafe { (cs.do_step)(self.c(), t, h, 1) };
                (Status::from_raw(status), StepInfo::default())
            }
            Functions::Fmi3(f) => {
                let cs = f.co_simulation.as_ref().expect(LOADED);
                let (mut event, mut info) = (false, StepInfo::default());
                // SAFETY: every out-pointer is valid for the call.
                let status = unsafe {
                    (cs.do_step)(
                        self.c(),
                        t,
                        h,
                        true,
                        &mut event,
                        &mut info.terminate_simulation,
                        &mut info.early_return,
                        &mut info.last_successful_time,
                    )
                };
                (Status::from_raw(status), info)
            }
        }
    }
}

impl Drop for RawInstance {
    fn drop(&mut self) {
        // SAFETY: the component is live; after fmi2FreeInstance (fmi3FreeInstance) the FMU
        // holds no pointer to the environment or the callbacks, so they are freed last. After
        // Fatal the standard allows no call at all, so the instance is leaked rather than freed
        // (and its environment with it, as the FMU may still hold it).
        unsafe {
            let (terminate, free): (unsafe extern "C" fn(Component) -> c_int, FreeInstance) =
                match &self.binary.functions {
                    Functions::Fmi2 { common, .. } => (common.terminate, common.free_instance),
                    Functions::Fmi3(f) => (f.common.terminate, f.common.free_instance),
                };
            if self.terminate_on_drop {
                terminate(self.c());
            }
            if self.free_on_drop {
                free(self.c());
                free_boxes(self.environment, self.callbacks);
            }
        }
        self.binary.live.fetch_sub(1, Ordering::SeqCst);
    }
}
