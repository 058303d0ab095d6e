//! What can go wrong importing or driving an FMU: [`ImportError`], with the FMU's status
//! ([`Status`]) and its own words ([`Log`]).

use std::fmt;
use std::io;
use std::path::PathBuf;

use crate::variable::{Causality, FmiVersion, Variability, VariableKind};

/// `fmi2Status` (`fmi3Status`), as an FMU returns it or passes it to the logger.
///
/// `Ok` and `Warning` let a call pass; the others make it an [`ImportError::CallFailed`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`: the call did its work; something is worth reading in the log.
    Warning,
    /// `fmi2Discard`: the call was refused (e.g. a step too large for a co-simulation FMU);
    /// the instance stays usable.
    Discard,
    /// `fmi2Error`: the instance can no longer be used.
    Error,
    /// `fmi2Fatal`: no FMU instance of this binary can be used any more.
    Fatal,
    /// `fmi2Pending`: an asynchronous step, which this crate never asks for.
    Pending,
    /// A value outside the enum of the standard.
    Invalid(i32),
}

impl Status {
    /// The status for the C enum's value.
    pub fn from_raw(raw: i32) -> Status {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }

    /// Whether a call returning this status did its work (`Ok` or `Warning`).
    pub fn passed(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }
}

impl Status {
    /// The status as the standard `version` names it: `fmi2Error`, `fmi3Error`.
    pub fn named(self, version: FmiVersion) -> impl fmt::Display {
        struct Named(Status, &'static str);
        impl fmt::Display for Named {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let p = self.1;
                match self.0 {
                    Status::Ok => write!(f, "{p}OK"),
                    Status::Warning => write!(f, "{p}Warning"),
                    Status::Discard => write!(f, "{p}Discard"),
                    Status::Error => write!(f, "{p}Error"),
                    Status::Fatal => write!(f, "{p}Fatal"),
                    Status::Pending => write!(f, "{p}Pending"),
                    Status::Invalid(v) => write!(f, "an invalid {p}Status ({v})"),
                }
            }
        }
        Named(
            self,
            match version {
                FmiVersion::Fmi2 => "fmi2",
                FmiVersion::Fmi3 => "fmi3",
            },
        )
    }
}

/// As FMI 2.0 names it (`fmi2Error`); [`Status::named`] for FMI 3.0's names.
impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.named(FmiVersion::Fmi2))
    }
}

/// The function that instantiates `interface` in `version`.
fn instantiate_call(version: FmiVersion, interface: InterfaceKind) -> &'static str {
    match (version, interface) {
        (FmiVersion::Fmi2, _) => "fmi2Instantiate",
        (FmiVersion::Fmi3, InterfaceKind::ModelExchange) => "fmi3InstantiateModelExchange",
        (FmiVersion::Fmi3, InterfaceKind::CoSimulation) => "fmi3InstantiateCoSimulation",
    }
}

/// The standard a C function of the API belongs to, from its name.
fn standard(call: &str) -> FmiVersion {
    if call.starts_with("fmi3") {
        FmiVersion::Fmi3
    } else {
        FmiVersion::Fmi2
    }
}

/// One message the FMU passed to the logger callback, formatted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogLine {
    /// The status the FMU gave the message.
    pub status: Status,
    /// The FMU's log category (e.g. `logStatusError`), `""` if it gave none.
    pub category: String,
    /// The message, its `printf` arguments filled in (at most 4096 bytes kept).
    pub message: String,
    /// Whether an FMI 3.0 FMU logged it: its status is shown by 3.0's name.
    pub(crate) fmi3: bool,
}

/// The lines an FMU logged during one call (at most 256 kept; the rest are counted).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Log {
    /// The lines, in the order logged.
    pub lines: Vec<LogLine>,
    /// Lines logged past the 256 kept.
    pub dropped: usize,
}

impl Log {
    pub(crate) fn new(lines: Vec<LogLine>, dropped: usize) -> Log {
        Log { lines, dropped }
    }

    /// These lines, as an FMI 3.0 FMU's (if `fmi3`): their statuses are shown by 3.0's names.
    pub(crate) fn of_fmi3(mut self, fmi3: bool) -> Log {
        for line in &mut self.lines {
            line.fmi3 = fmi3;
        }
        self
    }

    /// Whether the FMU logged nothing.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty() && self.dropped == 0
    }
}

/// `the FMU logged nothing`, or `the FMU logged:` and one indented line per message.
impl fmt::Display for Log {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return f.write_str("the FMU logged nothing");
        }
        f.write_str("the FMU logged:")?;
        for line in &self.lines {
            let version = if line.fmi3 {
                FmiVersion::Fmi3
            } else {
                FmiVersion::Fmi2
            };
            write!(f, "\n    [{}]", line.status.named(version))?;
            if !line.category.is_empty() {
                write!(f, " {}:", line.category)?;
            }
            // A message of several lines stays indented under its own.
            write!(f, " {}", line.message.replace('\n', "\n      "))?;
        }
        if self.dropped > 0 {
            write!(f, "\n    … and {} more lines", self.dropped)?;
        }
        Ok(())
    }
}

/// Which of the two interfaces (of FMI 2.0 and 3.0 alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InterfaceKind {
    /// `<ModelExchange>`: the FMU gives derivatives; the importer integrates.
    ModelExchange,
    /// `<CoSimulation>`: the FMU integrates itself over each `fmi2DoStep`.
    CoSimulation,
}

impl fmt::Display for InterfaceKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            InterfaceKind::ModelExchange => "ModelExchange",
            InterfaceKind::CoSimulation => "CoSimulation",
        })
    }
}

/// `a, b, c`, or `none`.
struct List<'a>(&'a [String]);

impl fmt::Display for List<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("none");
        }
        for (i, s) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(s)?;
        }
        Ok(())
    }
}

fn list(items: &[String]) -> List<'_> {
    List(items)
}

/// `; did you mean `x`?`, or nothing.
fn did_you_mean(suggestion: &Option<String>) -> String {
    match suggestion {
        Some(s) => format!("; did you mean `{s}`?"),
        None => String::new(),
    }
}

/// A hint for a binary the loader refused, when its message says what is missing.
fn load_hint(reason: &str) -> &'static str {
    if reason.contains("undefined symbol: Py") || reason.contains("undefined symbol: _Py") {
        "\n  it needs libpython's symbols (an FMU made by pythonfmu): name libpython in \
         PPCTL_FMU_PRELOAD (e.g. PPCTL_FMU_PRELOAD=/usr/lib/x86_64-linux-gnu/libpython3.11.so.1.0) \
         or in OpenOptions::preload, and set PYTHONHOME to its prefix"
    } else {
        ""
    }
}

/// Why an FMU could not be imported, or a call into it failed. Every variant names the FMU
/// file; those about a variable name it and what would have been accepted; those about a call
/// name the call, the instance, the time and pass on what the FMU logged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// The file could not be read as a zip archive, or not extracted into a temporary folder.
    #[error("cannot unzip the FMU {} into a temporary folder: {source}", path.display())]
    Unzip {
        /// The FMU file.
        path: PathBuf,
        /// What failed.
        #[source]
        source: io::Error,
    },

    /// The archive has no `modelDescription.xml` at its top level.
    #[error("{}: the archive has no modelDescription.xml at its top level, so it is not an FMU", path.display())]
    DescriptionMissing {
        /// The FMU file.
        path: PathBuf,
    },

    /// `modelDescription.xml` is not well-formed XML, or not a valid FMI 2.0 or 3.0 model
    /// description.
    #[error("{}: modelDescription.xml, line {line}, column {column}: {message}", path.display())]
    DescriptionMalformed {
        /// The FMU file.
        path: PathBuf,
        /// 1-based line in modelDescription.xml.
        line: u32,
        /// 1-based column.
        column: u32,
        /// What is wrong there.
        message: String,
    },

    /// `fmiVersion` is neither `2.0` nor `3.0`.
    #[error("{}: fmiVersion is \"{found}\"; only FMI 2.0 and 3.0 FMUs can be imported{}", path.display(),
        if found.starts_with('1') { " (export the model as FMI 2.0 or 3.0)" } else { "" })]
    UnsupportedVersion {
        /// The FMU file.
        path: PathBuf,
        /// The `fmiVersion` attribute.
        found: String,
    },

    /// An FMI 3.0 variable is an array (it has `<Dimension>`): ppctl imports scalars only.
    #[error("{}: modelDescription.xml, line {line}: variable `{name}` is an array (<Dimension>); only FMUs of scalar variables can be imported", path.display())]
    ArrayVariable {
        /// The FMU file.
        path: PathBuf,
        /// 1-based line of its `<Dimension>` in modelDescription.xml.
        line: u32,
        /// The variable.
        name: String,
    },

    /// The FMU does not offer the interface asked for.
    #[error("{}: the FMU has no <{wanted}> interface; it offers: {}", path.display(), list(offered))]
    InterfaceMissing {
        /// The FMU file.
        path: PathBuf,
        /// The interface asked for.
        wanted: InterfaceKind,
        /// The interfaces it has (`ModelExchange`, `CoSimulation`), possibly none.
        offered: Vec<String>,
    },

    /// The FMU has no binary for this platform.
    #[error("{}: no binary for this platform: looked for {binary} in the FMU; platforms present: {}", path.display(), list(platforms))]
    BinaryMissing {
        /// The FMU file.
        path: PathBuf,
        /// The path looked for inside the FMU, e.g. `binaries/linux64/Duffing.so`.
        binary: String,
        /// The folders under `binaries/` (e.g. `win64`, `darwin64`), possibly none.
        platforms: Vec<String>,
    },

    /// The dynamic loader refused the FMU's binary.
    #[error("{}: cannot load its binary {binary}: {reason}{}", path.display(), load_hint(reason))]
    LoadFailed {
        /// The FMU file.
        path: PathBuf,
        /// The binary's path inside the FMU.
        binary: String,
        /// The loader's message.
        reason: String,
    },

    /// A library to load before the FMU ([`crate::OpenOptions::preload`], `PPCTL_FMU_PRELOAD`)
    /// could not be loaded.
    #[error("cannot load {} (named in PPCTL_FMU_PRELOAD or OpenOptions::preload, to load before the FMU {}): {reason}", library.display(), path.display())]
    PreloadFailed {
        /// The FMU file.
        path: PathBuf,
        /// The library.
        library: PathBuf,
        /// The loader's message.
        reason: String,
    },

    /// The binary does not export a function of the FMI 2.0 (3.0) API that this crate calls.
    #[error("{}: its binary {binary} does not export {function}, which every {} {interface} FMU must", path.display(), standard(function))]
    FunctionMissing {
        /// The FMU file.
        path: PathBuf,
        /// The binary's path inside the FMU.
        binary: String,
        /// The function, e.g. `fmi2DoStep`.
        function: &'static str,
        /// The interface that needs it.
        interface: InterfaceKind,
    },

    /// The FMU says `canBeInstantiatedOnlyOncePerProcess` and an instance of it is alive.
    #[error("{}: the FMU can be instantiated only once per process (canBeInstantiatedOnlyOncePerProcess) and an instance of it is alive; open the FMU again for another instance", path.display())]
    InstanceLimit {
        /// The FMU file.
        path: PathBuf,
    },

    /// The instance name holds a NUL byte.
    #[error("{}: the instance name {name:?} holds a NUL byte", path.display())]
    InvalidInstanceName {
        /// The FMU file.
        path: PathBuf,
        /// The name.
        name: String,
    },

    /// `fmi2Instantiate` (`fmi3InstantiateModelExchange`, `fmi3InstantiateCoSimulation`)
    /// returned NULL: the binary refused the GUID (instantiation token) of modelDescription.xml
    /// (it was built for another description) or could not start.
    #[error("{}: {} of {interface} instance `{instance}` returned NULL: the binary refused the {} {guid} of modelDescription.xml, or could not start; {log}{}", path.display(),
        instantiate_call(*version, *interface),
        if *version == FmiVersion::Fmi3 { "instantiation token" } else { "GUID" },
        hint.map(|h| format!("\n  {h}")).unwrap_or_default())]
    InstantiateFailed {
        /// The FMU file.
        path: PathBuf,
        /// The FMU's standard, which names the call (`fmi2Instantiate`,
        /// `fmi3InstantiateModelExchange`, `fmi3InstantiateCoSimulation`).
        version: FmiVersion,
        /// The instance name.
        instance: String,
        /// The interface instantiated.
        interface: InterfaceKind,
        /// The GUID (FMI 3.0: instantiation token) passed, from modelDescription.xml.
        guid: String,
        /// What the FMU logged while refusing.
        log: Log,
        /// What to check, when the FMU's generation tool is known to need something of the
        /// environment (pythonfmu: `PYTHONHOME`).
        hint: Option<&'static str>,
    },

    /// No variable of that name.
    #[error("{}: no variable `{name}` in modelDescription.xml{}; the {wanted} variables are: {}", path.display(), did_you_mean(suggestion), list(allowed))]
    UnknownVariable {
        /// The FMU file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// What kind of variable was wanted, e.g. `input`, `parameter`.
        wanted: &'static str,
        /// The nearest name of the wanted kind, if one is near enough to be a typo.
        suggestion: Option<String>,
        /// The names of the wanted kind (at most 40).
        allowed: Vec<String>,
    },

    /// The variable exists but cannot serve here because of its causality or variability.
    #[error("{}: variable `{name}` has causality {causality} and variability {variability}; {wanted} is needed here", path.display())]
    WrongCausality {
        /// The FMU file.
        path: PathBuf,
        /// The variable.
        name: String,
        /// Its causality.
        causality: Causality,
        /// Its variability.
        variability: Variability,
        /// What would be accepted, e.g. `an input (causality input)`.
        wanted: &'static str,
    },

    /// The variable exists but is not a Real (FMI 3.0: Float64).
    #[error("{}: variable `{name}` is of type {kind}; ppctl exchanges Real variables only (Float64 in FMI 3.0)", path.display())]
    WrongType {
        /// The FMU file.
        path: PathBuf,
        /// The variable.
        name: String,
        /// Its type.
        kind: VariableKind,
    },

    /// A value reference given to an instance is no Real (Float64) variable of the FMU.
    #[error("{}: value reference {value_reference} is no Real variable of modelDescription.xml", path.display())]
    UnknownValueReference {
        /// The FMU file.
        path: PathBuf,
        /// The value reference.
        value_reference: u32,
    },

    /// Two slices given together differ in length, or a state vector is not the FMU's size.
    #[error("{}: {what} has {found} values, {expected} expected", path.display())]
    LengthMismatch {
        /// The FMU file.
        path: PathBuf,
        /// Which argument, e.g. `the continuous states`.
        what: &'static str,
        /// The length needed.
        expected: usize,
        /// The length given.
        found: usize,
    },

    /// A call returned `fmi2Discard`, `fmi2Error`, `fmi2Fatal` or `fmi2Pending` (FMI 3.0:
    /// `fmi3Discard`, `fmi3Error`, `fmi3Fatal`).
    #[error("{}: {call} of instance `{instance}` returned {} at t = {time}; {log}", path.display(), status.named(standard(call)))]
    CallFailed {
        /// The FMU file.
        path: PathBuf,
        /// The instance name.
        instance: String,
        /// The C function, e.g. `fmi2DoStep`.
        call: &'static str,
        /// The instance's time when called.
        time: f64,
        /// What it returned.
        status: Status,
        /// What the FMU logged during the call.
        log: Log,
    },

    /// An earlier call returned `fmi2Error` or `fmi2Fatal`, after which the standard allows no
    /// further call but freeing the instance.
    #[error("{}: instance `{instance}` cannot be used after an earlier call returned {}; {call} was not called", path.display(), status.named(standard(call)))]
    InstanceUnusable {
        /// The FMU file.
        path: PathBuf,
        /// The instance name.
        instance: String,
        /// The call refused.
        call: &'static str,
        /// The status of the earlier call.
        status: Status,
    },

    /// The FMU asked to end the simulation (`terminateSimulation`, of
    /// `fmi2NewDiscreteStates`, `fmi2CompletedIntegratorStep`, or their FMI 3.0 namesakes, or
    /// of `fmi3DoStep`).
    #[error("{}: {call} of instance `{instance}` asked to terminate the simulation at t = {time}; {log}", path.display())]
    TerminateRequested {
        /// The FMU file.
        path: PathBuf,
        /// The instance name.
        instance: String,
        /// The call that asked.
        call: &'static str,
        /// The instance's time.
        time: f64,
        /// What the FMU logged during the call.
        log: Log,
    },

    /// `fmi3DoStep` returned early (`earlyReturn`), at `lastSuccessfulTime`, though early
    /// return was not allowed at instantiation.
    #[error("{}: {call} of instance `{instance}` from t = {time} returned early, at t = {last_successful_time}, which ppctl did not allow; {log}", path.display())]
    EarlyReturn {
        /// The FMU file.
        path: PathBuf,
        /// The instance name.
        instance: String,
        /// The call, `fmi3DoStep`.
        call: &'static str,
        /// The communication point the step started from.
        time: f64,
        /// Where the FMU stopped (`lastSuccessfulTime`).
        last_successful_time: f64,
        /// What the FMU logged during the call.
        log: Log,
    },

    /// Event iteration (`fmi2NewDiscreteStates`, `fmi3UpdateDiscreteStates`, asking again and
    /// again) did not settle.
    #[error("{}: event iteration of instance `{instance}` did not settle after {iterations} calls of {call} at t = {time}", path.display())]
    EventIteration {
        /// The FMU file.
        path: PathBuf,
        /// The call repeated.
        call: &'static str,
        /// The instance name.
        instance: String,
        /// The instance's time.
        time: f64,
        /// The calls made.
        iterations: usize,
    },

    /// A value read back from the FMU is NaN or infinite.
    #[error("{}: {call} of instance `{instance}` gave {variable} = {value} at t = {time}; a finite value is needed", path.display())]
    NonFinite {
        /// The FMU file.
        path: PathBuf,
        /// The instance name.
        instance: String,
        /// The C function that gave it.
        call: &'static str,
        /// The variable's name (for a derivative, the derivative's name, e.g. `der(x1)`; for an
        /// event indicator, `event indicator 3`).
        variable: String,
        /// The instance's time.
        time: f64,
        /// The value.
        value: f64,
    },
}

/// A [`Result`] with an [`ImportError`].
pub type Result<T, E = ImportError> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_reads_as_lines_and_says_when_empty() {
        assert_eq!(Log::default().to_string(), "the FMU logged nothing");
        let log = Log::new(
            vec![
                LogLine {
                    status: Status::Error,
                    category: "logStatusError".into(),
                    message: "bad".into(),
                    fmi3: false,
                },
                LogLine {
                    status: Status::Warning,
                    category: String::new(),
                    message: "hm\nso".into(),
                    fmi3: false,
                },
            ],
            3,
        );
        assert_eq!(
            log.to_string(),
            "the FMU logged:\n    [fmi2Error] logStatusError: bad\n    [fmi2Warning] hm\n      so\n    … and 3 more lines"
        );
    }

    #[test]
    fn status_passes_only_ok_and_warning() {
        let passed: Vec<bool> = (0..7).map(|s| Status::from_raw(s).passed()).collect();
        assert_eq!(passed, [true, true, false, false, false, false, false]);
        assert_eq!(Status::from_raw(9), Status::Invalid(9));
    }

    #[test]
    fn a_python_symbol_missing_gets_the_preload_hint() {
        let e = ImportError::LoadFailed {
            path: "p.fmu".into(),
            binary: "binaries/linux64/P.so".into(),
            reason: "P.so: undefined symbol: _Py_NoneStruct".into(),
        };
        assert!(e.to_string().contains("PPCTL_FMU_PRELOAD"), "{e}");
        let e = ImportError::LoadFailed {
            path: "p.fmu".into(),
            binary: "binaries/linux64/P.so".into(),
            reason: "wrong ELF class".into(),
        };
        assert!(!e.to_string().contains("PPCTL_FMU_PRELOAD"), "{e}");
    }

    #[test]
    fn statuses_and_calls_are_named_in_the_fmus_standard() {
        assert_eq!(Status::Error.to_string(), "fmi2Error");
        assert_eq!(
            Status::Discard.named(FmiVersion::Fmi3).to_string(),
            "fmi3Discard"
        );
        let log = Log::new(
            vec![LogLine {
                status: Status::Error,
                category: "logStatusError".into(),
                message: "bad".into(),
                fmi3: false,
            }],
            0,
        )
        .of_fmi3(true);
        let e = ImportError::CallFailed {
            path: "m.fmu".into(),
            instance: "i".into(),
            call: "fmi3DoStep",
            time: 0.5,
            status: Status::Error,
            log,
        };
        assert_eq!(
            e.to_string(),
            "m.fmu: fmi3DoStep of instance `i` returned fmi3Error at t = 0.5; the FMU logged:\n    [fmi3Error] logStatusError: bad"
        );
        let e = ImportError::FunctionMissing {
            path: "m.fmu".into(),
            binary: "binaries/x86_64-linux/m.so".into(),
            function: "fmi3DoStep",
            interface: InterfaceKind::CoSimulation,
        };
        assert!(
            e.to_string().contains("every FMI 3.0 CoSimulation FMU"),
            "{e}"
        );
        let e = ImportError::InstantiateFailed {
            path: "m.fmu".into(),
            version: FmiVersion::Fmi3,
            instance: "i".into(),
            interface: InterfaceKind::ModelExchange,
            guid: "{t}".into(),
            log: Log::default(),
            hint: None,
        };
        assert!(
            e.to_string()
                .contains("fmi3InstantiateModelExchange of ModelExchange instance `i` returned NULL: the binary refused the instantiation token {t}"),
            "{e}"
        );
    }

    #[test]
    fn fmi1_is_refused_with_what_can_be_imported() {
        let e = ImportError::UnsupportedVersion {
            path: "m.fmu".into(),
            found: "1.0".into(),
        };
        assert!(
            e.to_string()
                .contains("only FMI 2.0 and 3.0 FMUs can be imported"),
            "{e}"
        );
    }
}
