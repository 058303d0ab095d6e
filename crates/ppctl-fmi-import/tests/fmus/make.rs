//! The test FMUs `duffing.c` (FMI 2.0) and `duffing3.c` (FMI 3.0), model exchange and
//! co-simulation in one binary each, compiled with the system's C compiler (`$CC`, else `cc`)
//! and zipped with their model descriptions: for the tests of the crates above this one (the
//! workbench, the command line), which include this file by `#[path]`. The importer's own
//! tests build variants of them in `duffing.rs` and `duffing3.rs`.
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

#[derive(Clone, Copy, PartialEq)]
enum Version {
    Fmi2,
    Fmi3,
}

fn build(dir: &Path, name: &str, interfaces: &str, version: Version) -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("../ppctl-fmi-import");
    // (C source, description, model identifier, platform folder)
    let (source, description, identifier, platform) = match version {
        Version::Fmi2 => ("duffing.c", "modelDescription.xml", "duffing", "linux64"),
        Version::Fmi3 => (
            "duffing3.c",
            "modelDescription3.xml",
            "duffing3",
            "x86_64-linux",
        ),
    };
    std::fs::create_dir_all(dir).unwrap();
    let so = dir.join(format!("{name}.so"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args(["-std=c99", "-O2", "-fPIC", "-shared"])
        .arg("-I")
        .arg(here.join("include"))
        .arg("-o")
        .arg(&so)
        .arg(here.join("tests/fmus").join(source))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        out.status.success(),
        "compiling {source} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut xml = std::fs::read_to_string(here.join("tests/fmus").join(description)).unwrap();
    let (me, cs) = match version {
        Version::Fmi2 => (
            r#"<ModelExchange modelIdentifier="duffing"/>"#,
            r#"<CoSimulation modelIdentifier="duffing" canHandleVariableCommunicationStepSize="true"/>"#,
        ),
        Version::Fmi3 => (
            r#"<ModelExchange modelIdentifier="duffing3"/>"#,
            r#"<CoSimulation modelIdentifier="duffing3" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="1e-4"/>"#,
        ),
    };
    assert!(xml.contains(me) && xml.contains(cs), "{description}");
    match interfaces {
        "both" => {}
        "model-exchange" => xml = xml.replace(cs, ""),
        "co-simulation" => xml = xml.replace(me, ""),
        other => panic!("interfaces: {other}"),
    }
    let path = dir.join(format!("{name}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.add_directory("resources/", options).unwrap();
    zip.start_file(format!("binaries/{platform}/{identifier}.so"), options)
        .unwrap();
    zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}
