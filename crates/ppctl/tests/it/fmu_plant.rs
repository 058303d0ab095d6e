//! A plant FMU through every command, as a user runs them: `tests/fmus/duffing.c` of the
//! importer compiled and zipped beside a scenario that names it by a relative path.

use crate::common::{ppctl, temp_dir, text};
use crate::fmu_make::duffing_fmu;
use std::path::{Path, PathBuf};

/// A folder with `models/duffing.fmu` (its `interfaces`) and `plant.toml` naming it.
fn setup(tag: &str, interfaces: &str, sampled: bool) -> (PathBuf, PathBuf) {
    let dir = temp_dir("fmu", tag);
    duffing_fmu(&dir.join("models"), "duffing", interfaces);
    let sampled = if sampled {
        "[sampled]\nrate = 1000.0\n"
    } else {
        ""
    };
    let scenario = format!(
        r#"name = "duffing-fmu"
[simulation]
duration = 2.0
dt = 1e-4
[plant]
kind = "fmu"
path = "models/duffing.fmu"
input = "u"
disturbance_input = "d"
states = ["x1", "x2"]
initial_state = [1.0, 0.0]
[plant.parameters]
delta = 0.4
[reference]
yd = "sin(t)"
[disturbance]
d = "0.3"
[actuator]
kind = "dead-zone"
slope = 2.0
right = 0.2
left = 0.2
[controller]
kind = "proposed"
ts = 1.0
[controller.funnel]
lower0 = -1.5
lower_inf = -0.05
upper0 = 1.5
upper_inf = 0.05
paper_ordering = false
{sampled}"#
    );
    let file = dir.join("plant.toml");
    std::fs::write(&file, scenario).unwrap();
    (dir, file)
}

fn ok(args: &[&str]) -> String {
    let out = ppctl(args);
    assert!(out.status.success(), "{args:?}:\n{}", text(&out));
    text(&out)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn run_check_keys_and_a_parameter_set_from_the_command_line() {
    let (dir, file) = setup("run", "model-exchange", false);
    ok(&["check", s(&file)]);
    let out = dir.join("out");
    ok(&["run", s(&file), "--out", s(&out)]);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,x1,x2,"), "{header}");
    assert!(
        !header.split(',').any(|c| c == "f" || c == "fbar"),
        "{header}"
    );
    // A parameter of the FMU is a key like any other: --set changes the run.
    let other = dir.join("other");
    ok(&[
        "run",
        s(&file),
        "--out",
        s(&other),
        "--set",
        "plant.parameters.delta=2.0",
    ]);
    assert_ne!(
        csv,
        std::fs::read_to_string(other.join("trajectory.csv")).unwrap()
    );
    // An unknown one is refused with exit 2 and the nearest name.
    let bad = ppctl(&[
        "run",
        s(&file),
        "--out",
        s(&other),
        "--set",
        "plant.parameters.dleta=2",
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad));
    assert!(text(&bad).contains("delta"), "{}", text(&bad));
    // The key table of the scenario lists the FMU's keys.
    let keys = ok(&["keys", s(&file)]);
    assert!(
        keys.contains("plant.states") && keys.contains("plant.parameters.delta"),
        "{keys}"
    );
}

#[test]
fn compare_study_tune_falsify_and_certify_run_on_an_fmu_plant() {
    let (dir, file) = setup("commands", "both", false);
    let cmp = dir.join("cmp");
    ok(&[
        "compare",
        s(&file),
        "--controllers",
        "proposed,pid",
        "--out",
        s(&cmp),
    ]);
    let table = std::fs::read_to_string(cmp.join("comparison.csv")).unwrap();
    assert!(
        table.contains("proposed") && table.contains("pid"),
        "{table}"
    );
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "scenario = \"plant.toml\"\n[study]\nseed = 3\nruns = 6\n[study.vary]\n\
         \"plant.parameters.delta\" = { uniform = [0.2, 0.6] }\n",
    )
    .unwrap();
    let st = dir.join("st");
    ok(&["study", s(&study), "--threads", "2", "--out", s(&st)]);
    let runs = std::fs::read_to_string(st.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 7, "{runs}");
    let tune = dir.join("tune");
    ok(&[
        "tune",
        s(&file),
        "--budget",
        "6",
        "--seed",
        "1",
        "--out",
        s(&tune),
    ]);
    // The adversary over the FMU's own parameter: exit 0 (no case found) or 1 (one found).
    let falsify = dir.join("falsify.toml");
    std::fs::write(
        &falsify,
        "scenario = \"plant.toml\"\n[falsify]\nseed = 1\nbudget = 6\n[falsify.vary]\n\
         \"plant.parameters.delta\" = { min = 0.1, max = 1.0 }\n",
    )
    .unwrap();
    let f = ppctl(&["falsify", s(&falsify), "--out", s(&dir.join("falsified"))]);
    assert!(matches!(f.status.code(), Some(0 | 1)), "{}", text(&f));
    assert!(dir.join("falsified/summary.json").exists(), "{}", text(&f));
    let cert = dir.join("certify.toml");
    std::fs::write(
        &cert,
        "study = \"study.toml\"\n[certify]\nepsilon = 0.5\nbeta = 0.1\nfailures = 0\nseed = 9\n",
    )
    .unwrap();
    let c = ppctl(&["certify", s(&cert), "--out", s(&dir.join("cert"))]);
    assert!(matches!(c.status.code(), Some(0 | 1)), "{}", text(&c));
    assert!(dir.join("cert/certificate.json").exists(), "{}", text(&c));
}

#[test]
fn a_co_simulation_fmu_needs_the_sampled_loop() {
    let (dir, file) = setup("cs", "co-simulation", false);
    let out = ppctl(&["run", s(&file), "--out", s(&dir.join("o"))]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("rate = 1000"), "{}", text(&out));
    let (dir, file) = setup("cs-sampled", "co-simulation", true);
    ok(&["run", s(&file), "--out", s(&dir.join("o"))]);
}

#[test]
fn the_controller_of_an_fmu_plant_exports_without_the_plant() {
    let (dir, file) = setup("export", "both", false);
    let fmu = dir.join("controller.fmu");
    // The binary's bytes are packed as given: any file stands for it here.
    let binary = dir.join("libppctl_fmu.so");
    std::fs::write(&binary, b"stand-in").unwrap();
    ok(&[
        "export",
        "fmu",
        s(&file),
        "--out",
        s(&fmu),
        "--binary",
        s(&binary),
    ]);
    let bytes = std::fs::read(&fmu).unwrap();
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    let mut carried = String::new();
    std::io::Read::read_to_string(
        &mut zip.by_name("resources/scenario.toml").unwrap(),
        &mut carried,
    )
    .unwrap();
    // The plant is the tool's: the controller carries a chain of its order and ξ(0), no FMU.
    assert!(
        carried.contains("kind = \"chain\"") && !carried.contains(".fmu"),
        "{carried}"
    );
    assert!(carried.contains("initial_state = [1.0, 0.0]"), "{carried}");
}

#[test]
fn a_run_leaves_no_unzipped_fmu_behind() {
    let (dir, file) = setup("leftover", "both", false);
    // The FMU is unzipped into the temporary folder of the process: a private one here.
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let out = crate::common::ppctl_command()
        .args(["run", s(&file), "--out", s(&dir.join("o"))])
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}
