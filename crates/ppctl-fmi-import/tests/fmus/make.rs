//! The test FMU `duffing.c` (model exchange and co-simulation in one binary) compiled with the
//! system's C compiler (`$CC`, else `cc`) and zipped with its `modelDescription.xml`: for the
//! tests of the crates above this one (the workbench, the command line), which include this
//! file by `#[path]`. The importer's own tests build variants of it in `duffing.rs`.
//!
//! `interfaces` rewrites the description to offer only some interfaces: `"both"`,
//! `"model-exchange"` or `"co-simulation"`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds `name.fmu` into `dir` and returns its path.
pub fn duffing_fmu(dir: &Path, name: &str, interfaces: &str) -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("../ppctl-fmi-import");
    std::fs::create_dir_all(dir).unwrap();
    let so = dir.join(format!("{name}.so"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args(["-std=c99", "-O2", "-fPIC", "-shared"])
        .arg("-I")
        .arg(here.join("include"))
        .arg("-o")
        .arg(&so)
        .arg(here.join("tests/fmus/duffing.c"))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        out.status.success(),
        "compiling duffing.c failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut xml = std::fs::read_to_string(here.join("tests/fmus/modelDescription.xml")).unwrap();
    match interfaces {
        "both" => {}
        "model-exchange" => {
            xml = xml.replace(
                r#"<CoSimulation modelIdentifier="duffing" canHandleVariableCommunicationStepSize="true"/>"#,
                "",
            )
        }
        "co-simulation" => xml = xml.replace(r#"<ModelExchange modelIdentifier="duffing"/>"#, ""),
        other => panic!("interfaces: {other}"),
    }
    let path = dir.join(format!("{name}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    zip.add_directory("resources/", options).unwrap();
    zip.start_file("binaries/linux64/duffing.so", options)
        .unwrap();
    zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}
