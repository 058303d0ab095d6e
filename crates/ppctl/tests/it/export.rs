//! `ppctl export fmu`: what the FMU holds, and what it refuses. (The FMU run in a client, FMPy,
//! is `crates/ppctl-fmu/tests/test_fmpy.py`.)

use crate::common::{ppctl, scenarios, temp_dir, text};
use std::io::Read;

#[test]
fn the_fmu_holds_its_description_its_binary_and_its_scenario() {
    let dir = temp_dir("export", "fmu");
    // The binary's bytes are packed as given: any file stands for it here.
    let binary = dir.join("libppctl_fmu.so");
    std::fs::write(&binary, b"stand-in").unwrap();
    let out = dir.join("c.fmu");
    let o = ppctl(&[
        "export",
        "fmu",
        scenarios().join("paper-proposed.toml").to_str().unwrap(),
        "--set",
        "controller.ts=12",
        "--binary",
        binary.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
    let mut read = |name: &str| {
        let mut s = Vec::new();
        zip.by_name(name)
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .read_to_end(&mut s)
            .unwrap();
        s
    };
    let xml = String::from_utf8(read("modelDescription.xml")).unwrap();
    assert!(xml.contains(r#"fmiVersion="2.0""#));
    assert!(xml.contains(r#"<CoSimulation modelIdentifier="ppctl_fmu""#));
    for name in [
        "x1",
        "x2",
        "mu",
        "e",
        "lower",
        "upper",
        "yd",
        "fhat",
        "controller.k[2]",
    ] {
        assert!(xml.contains(&format!(r#"name="{name}""#)), "{name}");
    }
    assert!(xml.contains(r#"name="controller.ts" valueReference="#));
    assert!(
        xml.contains(r#"<Real start="12""#),
        "the override is the parameter's start"
    );
    assert_eq!(read("binaries/linux64/ppctl_fmu.so"), b"stand-in");
    let scenario = String::from_utf8(read("resources/scenario.toml")).unwrap();
    assert!(scenario.contains("ts = 12.0"), "{scenario}");
    // FMI 3.0: the same variables as Float64, the independent `time`, the 3.0 platform name.
    let out3 = dir.join("c3.fmu");
    let o = ppctl(&[
        "export",
        "fmu",
        scenarios().join("paper-proposed.toml").to_str().unwrap(),
        "--fmi",
        "3",
        "--binary",
        binary.to_str().unwrap(),
        "--out",
        out3.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&out3).unwrap()).unwrap();
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut xml)
        .unwrap();
    assert!(xml.contains(r#"fmiVersion="3.0""#));
    assert!(xml.contains(r#"<Float64 name="time""#) && xml.contains(r#"causality="independent""#));
    assert!(xml.contains(r#"<Float64 name="mu""#));
    assert!(zip.by_name("binaries/x86_64-linux/ppctl_fmu.so").is_ok());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn another_fmi_version_a_missing_binary_and_a_bad_scenario_exit_2() {
    let dir = temp_dir("export", "bad");
    let paper = scenarios().join("paper-proposed.toml");
    let out = dir.join("c.fmu");
    let cases: [(&[&str], &str); 3] = [
        (&["--fmi", "4"], "4"),
        (
            &["--binary", "/nonexistent/lib.so"],
            "cargo build --release -p ppctl-fmu",
        ),
        (&["--set", "controller.ts=-1"], "controller.ts"),
    ];
    for (extra, says) in cases {
        let mut args = vec![
            "export",
            "fmu",
            paper.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = ppctl(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o));
        assert!(text(&o).contains(says), "{extra:?}: {}", text(&o));
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every registered kind exports by the registry alone: the paper's scenario with its whole
/// `[controller]` table replaced by a bare one of that kind (its defaults, the paper's funnel).
#[test]
fn every_registered_kind_exports() {
    let dir = temp_dir("export", "kinds");
    let binary = dir.join("libppctl_fmu.so");
    std::fs::write(&binary, b"stand-in").unwrap();
    for kind in ppctl_lab::scenario::controllers::KINDS {
        let out = dir.join(format!("{}.fmu", kind.name));
        let o = ppctl(&[
            "export",
            "fmu",
            scenarios().join("paper-proposed.toml").to_str().unwrap(),
            "--set",
            &format!("controller={{ kind = \"{}\" }}", kind.name),
            "--binary",
            binary.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}: {}", kind.name, text(&o));
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&out).unwrap()).unwrap();
        let mut scenario = String::new();
        zip.by_name("resources/scenario.toml")
            .unwrap()
            .read_to_string(&mut scenario)
            .unwrap();
        assert!(
            scenario.contains(&format!("kind = \"{}\"", kind.name)),
            "{}: {scenario}",
            kind.name
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
