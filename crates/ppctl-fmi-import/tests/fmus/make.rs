//! The test FMUs `duffing.c` (FMI 2.0) and `duffing3.c` (FMI 3.0), model exchange and
//! co-simulation in one binary each, compiled with the system's C compiler (`$CC`, else `cc`)
//! and zipped with their model descriptions: for the tests of the crates above this one (the
//! workbench, the command line), which include this file by `#[path]`. The importer's own
//! tests build variants of them from the same pieces (`compile`, `description`, `zip`) in
//! `tests/it/common.rs`.
//!
//! `interfaces` rewrites the description to offer only some interfaces: `"both"`,
//! `"model-exchange"` or `"co-simulation"`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds the FMI 2.0 `name.fmu` into `dir` and returns its path.
pub fn duffing_fmu(dir: &Path, name: &str, interfaces: &str) -> PathBuf {
    build(dir, name, interfaces, Version::Fmi2)
}

/// Builds the FMI 3.0 `name.fmu` into `dir` and returns its path.
// Used by the workbench's tests, not yet by the command line's, which include this file too.
#[allow(dead_code)]
pub fn duffing3_fmu(dir: &Path, name: &str, interfaces: &str) -> PathBuf {
    build(dir, name, interfaces, Version::Fmi3)
}

/// Which of the two test FMUs.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Version {
    /// `duffing.c` and `modelDescription.xml`.
    Fmi2,
    /// `duffing3.c` and `modelDescription3.xml`.
    Fmi3,
}

impl Version {
    /// The C source in `tests/fmus/`.
    pub const fn source(self) -> &'static str {
        match self {
            Version::Fmi2 => "duffing.c",
            Version::Fmi3 => "duffing3.c",
        }
    }

    /// Where the binary goes in the archive, for Linux x86-64 (and, for 2.0, aarch64).
    pub const fn binary(self) -> &'static str {
        match self {
            Version::Fmi2 => "binaries/linux64/duffing.so",
            Version::Fmi3 => "binaries/x86_64-linux/duffing3.so",
        }
    }

    /// The `<ModelExchange>` and `<CoSimulation>` elements of the description, as written.
    pub const fn interfaces(self) -> (&'static str, &'static str) {
        match self {
            Version::Fmi2 => (
                r#"<ModelExchange modelIdentifier="duffing"/>"#,
                r#"<CoSimulation modelIdentifier="duffing" canHandleVariableCommunicationStepSize="true"/>"#,
            ),
            Version::Fmi3 => (
                r#"<ModelExchange modelIdentifier="duffing3"/>"#,
                r#"<CoSimulation modelIdentifier="duffing3" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="1e-4"/>"#,
            ),
        }
    }
}

/// The importer's folder, from whichever crate includes this file.
fn importer() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../ppctl-fmi-import")
}

/// Compiles the C source of `version` into the shared library `so`, with `flags` (e.g.
/// warnings, `-D` defines) beyond the ones every build needs.
pub fn compile(version: Version, so: &Path, flags: &[String]) {
    let here = importer();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args(["-std=c99", "-O2", "-fPIC", "-shared"])
        .args(flags)
        .arg("-I")
        .arg(here.join("include"))
        .arg("-o")
        .arg(so)
        .arg(here.join("tests/fmus").join(version.source()))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        out.status.success(),
        "compiling {} failed:\n{}",
        version.source(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The model description of `version`, as written.
pub fn description(version: Version) -> String {
    let file = match version {
        Version::Fmi2 => "modelDescription.xml",
        Version::Fmi3 => "modelDescription3.xml",
    };
    std::fs::read_to_string(importer().join("tests/fmus").join(file)).unwrap()
}

/// Writes the FMU `path`: `xml` as its model description, an empty `resources/`, then each
/// entry, named as in the archive, with the content of its file (`None`: empty).
pub fn zip(path: &Path, xml: &str, entries: &[(&str, Option<&Path>)]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.add_directory("resources/", options).unwrap();
    for &(name, file) in entries {
        zip.start_file(name, options).unwrap();
        if let Some(file) = file {
            zip.write_all(&std::fs::read(file).unwrap()).unwrap();
        }
    }
    zip.finish().unwrap();
}

fn build(dir: &Path, name: &str, interfaces: &str, version: Version) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let so = dir.join(format!("{name}.so"));
    compile(version, &so, &[]);
    let mut xml = description(version);
    let (me, cs) = version.interfaces();
    assert!(xml.contains(me) && xml.contains(cs), "{version:?}");
    match interfaces {
        "both" => {}
        "model-exchange" => xml = xml.replace(cs, ""),
        "co-simulation" => xml = xml.replace(me, ""),
        other => panic!("interfaces: {other}"),
    }
    let path = dir.join(format!("{name}.fmu"));
    zip(&path, &xml, &[(version.binary(), Some(so.as_path()))]);
    path
}
