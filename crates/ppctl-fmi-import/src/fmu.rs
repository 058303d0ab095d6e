//! An opened FMU: the archive unzipped into a temporary folder, its description parsed, its
//! binaries loaded; and the instances made from it.

use std::ffi::CString;
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::Arc;

use crate::co_simulation::CoSimulation;
use crate::description::{Interface, ModelDescription};
use crate::error::{ImportError, InterfaceKind, Result};
use crate::ffi::{self, Binary, Kind, LoadError, RawInstance};
use crate::instance::{Experiment, Instance};
use crate::model_exchange::ModelExchange;
use crate::shared::{Inner, Loaded};
use crate::variable::FmiVersion;

/// The environment variable [`OpenOptions::default`] reads: libraries to load, with global
/// symbols, before any FMU binary (paths separated as in `PATH`: `:` on Unix, `;` on Windows).
pub const PRELOAD_VARIABLE: &str = "PPCTL_FMU_PRELOAD";

/// The FMI 2.0 platform folder and shared-library suffix of this build, if the standard names
/// one.
const PLATFORM: Option<(&str, &str)> =
    if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
        Some(("linux64", "so"))
    } else if cfg!(all(target_os = "linux", target_pointer_width = "32")) {
        Some(("linux32", "so"))
    } else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
        Some(("darwin64", "dylib"))
    } else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
        Some(("win64", "dll"))
    } else if cfg!(all(target_os = "windows", target_pointer_width = "32")) {
        Some(("win32", "dll"))
    } else {
        None
    };

/// The FMI 3.0 platform folder (`<arch>-<os>`, §2.5.1.1) and shared-library suffix of this
/// build, if the standard names one.
const PLATFORM3: Option<(&str, &str)> = if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    Some(("x86_64-linux", "so"))
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    Some(("aarch64-linux", "so"))
} else if cfg!(all(target_os = "linux", target_arch = "x86")) {
    Some(("x86-linux", "so"))
} else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
    Some(("x86_64-darwin", "dylib"))
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    Some(("aarch64-darwin", "dylib"))
} else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    Some(("x86_64-windows", "dll"))
} else if cfg!(all(target_os = "windows", target_arch = "x86")) {
    Some(("x86-windows", "dll"))
} else {
    None
};

/// How [`Fmu::open_with`] opens an FMU.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct OpenOptions {
    /// Libraries loaded with global symbols (`RTLD_NOW | RTLD_GLOBAL`) before the FMU's
    /// binary, and never unloaded. An FMU made by pythonfmu leaves the Python C API undefined
    /// and needs libpython here (and `PYTHONHOME` set to that libpython's prefix; see the
    /// crate docs).
    pub preload: Vec<PathBuf>,
    /// `loggingOn` at `fmi2Instantiate` (FMI 3.0's instantiation alike): whether the FMU logs its debug categories too. Errors
    /// are logged either way by most FMUs; the log of a call is kept only until the next.
    pub logging: bool,
}

impl OpenOptions {
    /// No preloaded library, logging on; the environment is not read.
    pub fn new() -> OpenOptions {
        OpenOptions {
            preload: Vec::new(),
            logging: true,
        }
    }

    /// These options with `library` also preloaded.
    pub fn preload(mut self, library: impl Into<PathBuf>) -> OpenOptions {
        self.preload.push(library.into());
        self
    }
}

/// Logging on, and [`preload`](OpenOptions::preload) from `PPCTL_FMU_PRELOAD` (empty entries
/// skipped; none if unset).
impl Default for OpenOptions {
    fn default() -> OpenOptions {
        let preload = std::env::var_os(PRELOAD_VARIABLE)
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        OpenOptions {
            preload,
            logging: true,
        }
    }
}

/// An FMI 2.0 or 3.0 FMU, opened: unzipped into a temporary folder (removed when the last of this and
/// its instances is dropped), its model description parsed and its binaries loaded.
///
/// `Send + Sync`: one `Fmu` serves instances in many threads at once. Each instance has its
/// own state inside the binary (the standard requires it unless the FMU says
/// `canBeInstantiatedOnlyOncePerProcess`, which is enforced).
#[derive(Clone)]
pub struct Fmu {
    inner: Arc<Inner>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.inner.description.path)
            .field("model_name", &self.inner.description.model_name)
            .finish_non_exhaustive()
    }
}

/// `file:///…` of a local folder, percent-encoding all but RFC 3986's unreserved characters
/// and `/`.
fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let mut uri = String::from("file://");
    if !text.starts_with('/') {
        uri.push('/');
    }
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/:".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

impl Fmu {
    /// Opens the FMU at `path` with [`OpenOptions::default`] (which reads `PPCTL_FMU_PRELOAD`).
    pub fn open(path: &Path) -> Result<Fmu> {
        Fmu::open_with(path, &OpenOptions::default())
    }

    /// Opens the FMU at `path`: reads and parses `modelDescription.xml`, unzips the archive into
    /// a temporary folder, loads the libraries of `options.preload`, then the binary of each
    /// interface the FMU declares, `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>`, and
    /// takes from it every function this crate calls for that interface, in the FMU's version.
    /// The platform folder is FMI 2.0's (`linux64`, `darwin64`, `win64`, …) or FMI 3.0's
    /// (`x86_64-linux`, `aarch64-darwin`, `x86_64-windows`, …).
    ///
    /// Errors: [`Unzip`](ImportError::Unzip), [`DescriptionMissing`](ImportError::DescriptionMissing),
    /// [`DescriptionMalformed`](ImportError::DescriptionMalformed),
    /// [`UnsupportedVersion`](ImportError::UnsupportedVersion),
    /// [`PreloadFailed`](ImportError::PreloadFailed), [`BinaryMissing`](ImportError::BinaryMissing),
    /// [`LoadFailed`](ImportError::LoadFailed), [`FunctionMissing`](ImportError::FunctionMissing).
    pub fn open_with(path: &Path, options: &OpenOptions) -> Result<Fmu> {
        let unzip = |source: std::io::Error| ImportError::Unzip {
            path: path.to_path_buf(),
            source,
        };
        let file = File::open(path).map_err(unzip)?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| unzip(e.into()))?;
        let xml = match archive.by_name("modelDescription.xml") {
            Ok(mut entry) => {
                let mut text = String::new();
                entry.read_to_string(&mut text).map_err(unzip)?;
                text
            }
            Err(zip::result::ZipError::FileNotFound) => {
                return Err(ImportError::DescriptionMissing {
                    path: path.to_path_buf(),
                })
            }
            Err(e) => return Err(unzip(e.into())),
        };
        let description = ModelDescription::parse(&xml, path)?;
        let dir = tempfile::Builder::new()
            .prefix("ppctl-fmu-")
            .tempdir()
            .map_err(unzip)?;
        archive.extract(dir.path()).map_err(|e| unzip(e.into()))?;

        for library in &options.preload {
            ffi::preload(library).map_err(|reason| ImportError::PreloadFailed {
                path: path.to_path_buf(),
                library: library.clone(),
                reason,
            })?;
        }

        let me = description.model_exchange.as_ref();
        let cs = description.co_simulation.as_ref();
        let same_binary =
            matches!((me, cs), (Some(a), Some(b)) if a.model_identifier == b.model_identifier);
        let version = description.version;
        let model_exchange = me
            .map(|i| load(path, dir.path(), version, i, true, same_binary))
            .transpose()?;
        let co_simulation = match (cs, &model_exchange) {
            (Some(i), Some(loaded)) if same_binary => Some(Loaded {
                binary: loaded.binary.clone(),
                name: loaded.name.clone(),
                once_per_process: i.can_be_instantiated_only_once_per_process,
            }),
            (Some(i), _) => Some(load(path, dir.path(), version, i, false, true)?),
            (None, _) => None,
        };
        let guid = CString::new(description.guid.clone()).map_err(|_| {
            ImportError::DescriptionMalformed {
                path: path.to_path_buf(),
                line: 1,
                column: 1,
                message: "the guid (instantiationToken) holds a NUL character".to_string(),
            }
        })?;
        let resources = dir.path().join("resources");
        let resource_location = match description.version {
            FmiVersion::Fmi2 => {
                CString::new(file_uri(&resources)).expect("a percent-encoded URI holds no NUL")
            }
            FmiVersion::Fmi3 => {
                let mut text = resources.into_os_string();
                text.push(std::path::MAIN_SEPARATOR_STR);
                CString::new(text.into_encoded_bytes()).map_err(|_| ImportError::Unzip {
                    path: path.to_path_buf(),
                    source: std::io::Error::other("the temporary folder's path holds a NUL byte"),
                })?
            }
        };
        Ok(Fmu {
            inner: Arc::new(Inner {
                description,
                model_exchange,
                co_simulation,
                guid,
                resource_location,
                logging: options.logging,
                _dir: dir,
            }),
        })
    }

    /// The parsed `modelDescription.xml`.
    pub fn description(&self) -> &ModelDescription {
        &self.inner.description
    }

    /// The folder the FMU was unzipped into (removed when this and every instance are gone).
    pub fn unzipped(&self) -> &Path {
        self.inner._dir.path()
    }

    /// A model-exchange instance named `instance_name`, initialised and in continuous-time mode
    /// at `experiment.start_time`.
    ///
    /// The sequence of FMI 2.0 §3.2.3: `fmi2Instantiate` (with the GUID of the description and
    /// the `resources` folder as a `file://` URI), `fmi2SetupExperiment`, `fmi2SetReal` of
    /// `start_values` (value reference, value: parameters, initial states with initial exact or
    /// approx, inputs; see [`ModelDescription::check_parameter`] and
    /// [`ModelDescription::check_start`]), `fmi2EnterInitializationMode`,
    /// `fmi2ExitInitializationMode`, event iteration (`fmi2NewDiscreteStates` until no new
    /// discrete states are needed; its next time event is kept for
    /// [`ModelExchange::next_time_event`]), `fmi2EnterContinuousTimeMode`.
    ///
    /// For FMI 3.0 (§3.2): `fmi3InstantiateModelExchange` (the instantiation token, the
    /// `resources` folder's path), `fmi3SetFloat64` of `start_values`,
    /// `fmi3EnterInitializationMode` with the experiment, `fmi3ExitInitializationMode`,
    /// `fmi3GetNumberOfContinuousStates` and `fmi3GetNumberOfEventIndicators` (checked against
    /// the description), event iteration by `fmi3UpdateDiscreteStates`,
    /// `fmi3EnterContinuousTimeMode`.
    ///
    /// Refuses an FMU without `<ModelExchange>` ([`ImportError::InterfaceMissing`]), a value
    /// reference that is no Real variable, a NULL from `fmi2Instantiate`
    /// ([`ImportError::InstantiateFailed`], with the FMU's log), and any call of the sequence
    /// that fails ([`ImportError::CallFailed`]).
    pub fn model_exchange(
        &self,
        instance_name: &str,
        start_values: &[(u32, f64)],
        experiment: &Experiment,
    ) -> Result<ModelExchange> {
        let instance =
            self.instantiate(Kind::ModelExchange, instance_name, start_values, experiment)?;
        ModelExchange::initialised(instance)
    }

    /// A co-simulation instance named `instance_name`, initialised at `experiment.start_time`
    /// and ready for its first [`CoSimulation::do_step`].
    ///
    /// The sequence of FMI 2.0 §4.2.4: `fmi2Instantiate`, `fmi2SetupExperiment`, `fmi2SetReal`
    /// of `start_values` (as for [`model_exchange`](Self::model_exchange)),
    /// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`. For FMI 3.0 (§4.2):
    /// `fmi3InstantiateCoSimulation` with `eventModeUsed` and `earlyReturnAllowed` false, then
    /// as for model exchange up to `fmi3ExitInitializationMode`, after which the FMU is in step
    /// mode. Refuses as `model_exchange` does, for `<CoSimulation>`.
    pub fn co_simulation(
        &self,
        instance_name: &str,
        start_values: &[(u32, f64)],
        experiment: &Experiment,
    ) -> Result<CoSimulation> {
        let instance =
            self.instantiate(Kind::CoSimulation, instance_name, start_values, experiment)?;
        Ok(CoSimulation::initialised(instance))
    }

    fn instantiate(
        &self,
        kind: Kind,
        instance_name: &str,
        start_values: &[(u32, f64)],
        experiment: &Experiment,
    ) -> Result<Instance> {
        let inner = &self.inner;
        let md = &inner.description;
        let (loaded, interface) = match kind {
            Kind::ModelExchange => (&inner.model_exchange, InterfaceKind::ModelExchange),
            Kind::CoSimulation => (&inner.co_simulation, InterfaceKind::CoSimulation),
        };
        let Some(loaded) = loaded else {
            let mut offered = Vec::new();
            if md.model_exchange.is_some() {
                offered.push(InterfaceKind::ModelExchange.to_string());
            }
            if md.co_simulation.is_some() {
                offered.push(InterfaceKind::CoSimulation.to_string());
            }
            return Err(ImportError::InterfaceMissing {
                path: md.path.clone(),
                wanted: interface,
                offered,
            });
        };
        for &(vr, _) in start_values {
            if md.real_by_reference(vr).is_none() {
                return Err(ImportError::UnknownValueReference {
                    path: md.path.clone(),
                    value_reference: vr,
                });
            }
        }
        if loaded.once_per_process && loaded.binary.live.load(Ordering::SeqCst) > 0 {
            return Err(ImportError::InstanceLimit {
                path: md.path.clone(),
            });
        }
        let name = CString::new(instance_name).map_err(|_| ImportError::InvalidInstanceName {
            path: md.path.clone(),
            name: instance_name.to_string(),
        })?;
        let raw = RawInstance::instantiate(
            loaded.binary.clone(),
            &name,
            kind,
            &inner.guid,
            &inner.resource_location,
            inner.logging,
        )
        .map_err(|log| ImportError::InstantiateFailed {
            path: md.path.clone(),
            version: md.version,
            instance: instance_name.to_string(),
            interface,
            guid: md.guid.clone(),
            log,
            hint: instantiate_hint(md),
        })?;
        let mut instance = Instance::new(inner.clone(), raw, instance_name, experiment.start_time);
        instance.initialise(start_values, experiment)?;
        Ok(instance)
    }
}

/// What to check when `fmi2Instantiate` of an FMU made by a known tool returns NULL.
fn instantiate_hint(md: &ModelDescription) -> Option<&'static str> {
    let tool = md
        .generation_tool
        .as_deref()
        .unwrap_or("")
        .to_ascii_lowercase();
    tool.contains("pythonfmu").then_some(
        "an FMU made by pythonfmu needs PYTHONHOME set to the prefix of the libpython loaded \
         first (PPCTL_FMU_PRELOAD), and PYTHONPATH for packages beyond the standard library",
    )
}

/// Loads one interface's binary from the unzipped FMU at `dir`.
fn load(
    path: &Path,
    dir: &Path,
    version: FmiVersion,
    interface: &Interface,
    model_exchange: bool,
    co_simulation: bool,
) -> Result<Loaded> {
    let platform_of_version = match version {
        FmiVersion::Fmi2 => PLATFORM,
        FmiVersion::Fmi3 => PLATFORM3,
    };
    let (platform, suffix) = platform_of_version.unwrap_or(("unknown", "so"));
    let name = format!(
        "binaries/{platform}/{}.{suffix}",
        interface.model_identifier
    );
    let file = dir.join(&name);
    if platform_of_version.is_none() || !file.is_file() {
        let mut platforms: Vec<String> = std::fs::read_dir(dir.join("binaries"))
            .map(|entries| {
                entries
                    .filter_map(|e| e.ok())
                    .filter(|e| e.path().is_dir())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        platforms.sort();
        return Err(ImportError::BinaryMissing {
            path: path.to_path_buf(),
            binary: name,
            platforms,
        });
    }
    let binary =
        Binary::load(&file, version, model_exchange, co_simulation).map_err(|e| match e {
            LoadError::Open(reason) => ImportError::LoadFailed {
                path: path.to_path_buf(),
                binary: name.clone(),
                reason,
            },
            LoadError::Missing(function, kind) => ImportError::FunctionMissing {
                path: path.to_path_buf(),
                binary: name.clone(),
                function,
                interface: match kind {
                    Some(Kind::CoSimulation) => InterfaceKind::CoSimulation,
                    Some(Kind::ModelExchange) => InterfaceKind::ModelExchange,
                    None if model_exchange => InterfaceKind::ModelExchange,
                    None => InterfaceKind::CoSimulation,
                },
            },
        })?;
    Ok(Loaded {
        binary: Arc::new(binary),
        name,
        once_per_process: interface.can_be_instantiated_only_once_per_process,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_encode_what_is_not_unreserved() {
        assert_eq!(
            file_uri(Path::new("/tmp/ppctl-fmu-ab_C~/resources")),
            "file:///tmp/ppctl-fmu-ab_C~/resources"
        );
        assert_eq!(file_uri(Path::new("/a b/é")), "file:///a%20b/%C3%A9");
    }

    #[test]
    fn default_options_read_the_preload_variable() {
        // The one test that touches the variable; it restores what was there.
        let before = std::env::var_os(PRELOAD_VARIABLE);
        std::env::set_var(PRELOAD_VARIABLE, "/a/libpython.so::/b/c.so");
        let options = OpenOptions::default();
        match before {
            Some(v) => std::env::set_var(PRELOAD_VARIABLE, v),
            None => std::env::remove_var(PRELOAD_VARIABLE),
        }
        assert_eq!(
            options.preload,
            [PathBuf::from("/a/libpython.so"), PathBuf::from("/b/c.so")]
        );
        assert!(options.logging);
        assert_eq!(OpenOptions::new().preload, Vec::<PathBuf>::new());
    }

    #[test]
    fn pythonfmu_fmus_get_the_pythonhome_hint() {
        let md = |tool: &str| {
            let xml = format!(
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g" generationTool="{tool}"/>"#
            );
            ModelDescription::parse(&xml, Path::new("m.fmu")).unwrap()
        };
        assert!(instantiate_hint(&md("PythonFMU 0.7.0"))
            .unwrap()
            .contains("PYTHONHOME"));
        assert_eq!(instantiate_hint(&md("OpenModelica 1.22")), None);
    }

    #[test]
    fn a_file_that_is_not_a_zip_is_refused_as_such() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("not.fmu");
        std::fs::write(&path, b"not a zip").unwrap();
        let e = Fmu::open_with(&path, &OpenOptions::new()).unwrap_err();
        assert!(matches!(e, ImportError::Unzip { .. }), "{e:?}");
        assert!(e.to_string().contains("not.fmu"), "{e}");
        let e = Fmu::open_with(&dir.path().join("absent.fmu"), &OpenOptions::new()).unwrap_err();
        assert!(matches!(e, ImportError::Unzip { .. }), "{e:?}");
    }
}
