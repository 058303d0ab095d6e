//! `[plant] kind = "fmu"` at the library level: a Duffing oscillator as an FMU (model exchange
//! and co-simulation, compiled from `ppctl-fmi-import/tests/fmus/duffing.c` for FMI 2.0 and
//! `duffing3.c` for FMI 3.0) against the same plant written as a `chain` expression, and each
//! refusal with its key.

use crate::fmu_make::{duffing3_fmu, duffing_fmu};
use ppctl_lab::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The loop both plants share: x1 follows sin(t) through a dead-zone of slope 2.
const LOOP: &str = r#"
[reference]
yd = "sin(t)"
[actuator]
kind = "dead-zone"
slope = 2.0
right = 0.2
left = 0.2
[controller]
kind = "proposed"
ts = 2.0
[controller.funnel]
lower0 = -1.5
lower_inf = -0.05
upper0 = 1.5
upper_inf = 0.05
paper_ordering = false
"#;

fn folder(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ppctl-lab-fmu-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The FMU plant (parameters set away from the FMU's starts, so that they are seen to arrive).
fn fmu_scenario(path: &Path, extra: &str, d: &str) -> String {
    format!(
        "[simulation]\nduration = 4.0\ndt = 1e-4\n{extra}\n[plant]\nkind = \"fmu\"\npath = {path:?}\n\
         input = \"u\"\ndisturbance_input = \"d\"\nstates = [\"x1\", \"x2\"]\ninitial_state = [1.0, 0.0]\n\
         [plant.parameters]\ndelta = 0.4\nalpha = -1.2\nbeta = 0.9\n[disturbance]\nd = \"{d}\"\n{LOOP}"
    )
}

/// The same plant as an expression, written as `duffing.c` computes it (`x1*x1*x1`, not
/// `x1^3`: a last bit of difference in f moves Dormand–Prince onto other steps, and the runs
/// then differ by its tolerance, not by rounding).
fn twin(extra: &str, d: &str) -> String {
    format!(
        "[simulation]\nduration = 4.0\ndt = 1e-4\n{extra}\n[plant]\nkind = \"chain\"\norder = 2\n\
         f = \"-0.4*x2 + 1.2*x1 - 0.9*x1*x1*x1\"\ninitial_state = [1.0, 0.0]\n\
         [disturbance]\nd = \"{d}\"\n{LOOP}"
    )
}

fn run(text: &str) -> ppctl_sim::closed_loop::Run {
    let mut built = Scenario::parse(text, "test.toml", &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .build()
        .unwrap_or_else(|e| panic!("{e}"));
    built.run().unwrap()
}

fn max_diff(a: &ppctl_sim::closed_loop::Run, b: &ppctl_sim::closed_loop::Run, col: &str) -> f64 {
    let (x, y) = (
        a.trajectory.column(col).unwrap(),
        b.trajectory.column(col).unwrap(),
    );
    assert_eq!(x.len(), y.len(), "{col}");
    x.iter()
        .zip(y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

/// The FMU builders of both versions, with a tag for the folder.
type Make = fn(&Path, &str, &str) -> PathBuf;
const VERSIONS: [(&str, Make); 2] = [("2", duffing_fmu), ("3", duffing3_fmu)];

#[test]
fn a_model_exchange_fmu_runs_as_its_expression_twin() {
    for (version, make) in VERSIONS {
        let fmu = make(
            &folder(&format!("me{version}")),
            "duffing",
            "model-exchange",
        );
        model_exchange_runs_as_its_twin(&fmu, version);
    }
}

fn model_exchange_runs_as_its_twin(fmu: &Path, version: &str) {
    for integrator in ["", "integrator = \"dopri5\"\nrtol = 1e-9\natol = 1e-11"] {
        let extra = "";
        let sim = |t: &str| t.replace("dt = 1e-4\n", &format!("dt = 1e-4\n{integrator}\n"));
        let d = "0.3*cos(1.2*t)";
        let a = run(&sim(&fmu_scenario(fmu, extra, d)));
        let b = run(&sim(&twin(extra, d)));
        assert!(
            a.is_complete() && b.is_complete(),
            "{:?} {:?}",
            a.outcome,
            b.outcome
        );
        for col in ["x1", "x2", "mu", "u", "e"] {
            let diff = max_diff(&a, &b, col);
            eprintln!("model exchange, FMI {version} {integrator:?} {col}: {diff:e}");
            assert!(diff < 1e-9, "FMI {version} {integrator:?} {col}: {diff:e}");
        }
        // f is not known for an FMU: no f, no fbar.
        let names = a.trajectory.names();
        assert!(!names.iter().any(|c| c == "f" || c == "fbar"), "{names:?}");
        assert!(b.trajectory.column("fbar").is_some());
    }
}

#[test]
fn a_co_simulation_fmu_runs_as_its_twin_in_the_sampled_loop() {
    for (version, make) in VERSIONS {
        let fmu = make(&folder(&format!("cs{version}")), "duffing", "co-simulation");
        co_simulation_runs_as_its_twin(&fmu, version);
    }
}

fn co_simulation_runs_as_its_twin(fmu: &Path, version: &str) {
    // 1 kHz: the FMU steps 1 ms with RK4 at its h = 1e-4, the twin's RK4 at dt = 1e-4 under
    // the same hold. d constant: the FMU holds d(t_k), the twin evaluates d(t) at its stages.
    let sampled = "[sampled]\nrate = 1000.0";
    let a = run(&fmu_scenario(fmu, sampled, "0.3"));
    let b = run(&twin(sampled, "0.3"));
    assert!(a.is_complete(), "{:?}", a.outcome);
    for col in ["x1", "x2", "mu", "u", "e"] {
        let diff = max_diff(&a, &b, col);
        eprintln!("co-simulation, FMI {version} {col}: {diff:e}");
        assert!(diff < 1e-6, "FMI {version} {col}: {diff:e}");
    }
    // Without [sampled] it is refused, naming the rate its default step gives.
    let err = Scenario::parse(&fmu_scenario(fmu, "", "0.3"), "test.toml", &[])
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("sampled") && err.contains("rate = 1000"),
        "{err}"
    );
}

#[test]
fn the_fmus_start_values_are_the_initial_state_when_none_is_given() {
    let fmu = duffing_fmu(&folder("start"), "duffing", "both");
    let text = fmu_scenario(&fmu, "", "0").replace("initial_state = [1.0, 0.0]\n", "");
    let built = Scenario::parse(&text, "test.toml", &[])
        .unwrap()
        .build()
        .unwrap();
    // The description's starts: x1 = 1, x2 = 0.
    assert_eq!(built.x0, vec![1.0, 0.0]);
}

#[test]
fn events_of_a_model_exchange_fmu_are_refused_naming_them() {
    for (version, make) in VERSIONS {
        let fmu = make(
            &folder(&format!("events{version}")),
            "duffing",
            "model-exchange",
        );
        // A time event, announced after initialisation.
        let text =
            fmu_scenario(&fmu, "", "0").replace("beta = 0.9\n", "beta = 0.9\nt_kick = 0.5\n");
        let err = Scenario::parse(&text, "test.toml", &[])
            .unwrap()
            .build()
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("plant.path") && err.contains("time event at t = 0.5"),
            "FMI {version}: {err}"
        );
    }
    // A state event: the 3.0 description lists an event indicator.
    let dir = folder("events-indicator");
    let fmu = duffing3_fmu(&dir, "duffing", "model-exchange");
    let unzipped = dir.join("with-indicator.fmu");
    rezip_with(&fmu, &unzipped, |xml| {
        xml.replace(
            "</ModelStructure>",
            "<EventIndicator valueReference=\"2\"/></ModelStructure>",
        )
    });
    let err = Scenario::parse(&fmu_scenario(&unzipped, "", "0"), "test.toml", &[])
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("has 1 event indicators"), "{err}");
}

/// `from` with its modelDescription.xml rewritten by `edit`, as `to`.
fn rezip_with(from: &Path, to: &Path, edit: impl Fn(&str) -> String) {
    use std::io::{Read, Write};
    let mut archive = zip::ZipArchive::new(std::fs::File::open(from).unwrap()).unwrap();
    let mut out = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    for i in 0..archive.len() {
        let mut entry = archive.by_index(i).unwrap();
        let name = entry.name().to_string();
        if entry.is_dir() {
            out.add_directory(name, options).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            bytes = edit(std::str::from_utf8(&bytes).unwrap()).into_bytes();
        }
        out.start_file(name, options).unwrap();
        out.write_all(&bytes).unwrap();
    }
    out.finish().unwrap();
}

#[test]
fn each_name_is_checked_against_the_model_description() {
    let fmu = duffing_fmu(&folder("names"), "duffing", "both");
    let base = fmu_scenario(&fmu, "", "0.3");
    let problem = |from: &str, to: &str| {
        let text = base.replace(from, to);
        assert_ne!(text, base, "{from}");
        Scenario::parse(&text, "test.toml", &[])
            .and_then(|s| s.build())
            .err()
            .unwrap_or_else(|| panic!("{to}: accepted"))
            .to_string()
    };
    let cases = [
        (
            "input = \"u\"",
            "input = \"uu\"",
            "plant.input",
            "did you mean",
        ),
        ("input = \"u\"", "input = \"x1\"", "plant.input", "input"),
        (
            "delta = 0.4",
            "deltaa = 0.4",
            "plant.parameters",
            "did you mean",
        ),
        (
            "delta = 0.4",
            "\"der(x1)\" = 0.4",
            "plant.parameters",
            "parameter",
        ),
        (
            "states = [\"x1\", \"x2\"]",
            "states = [\"x1\", \"x3\"]",
            "plant.states",
            "x3",
        ),
        (
            "disturbance_input = \"d\"\n",
            "",
            "disturbance.d",
            "nowhere to enter",
        ),
    ];
    for (from, to, key, says) in cases {
        let err = problem(from, to);
        assert!(err.contains(key) && err.contains(says), "{to}: {err}");
    }
    let missing = base.replace(&format!("{fmu:?}"), "\"/nonexistent/x.fmu\"");
    let err = Scenario::parse(&missing, "test.toml", &[])
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("plant.path") && err.contains("/nonexistent/x.fmu"),
        "{err}"
    );
    // Model exchange: `states` must be the FMU's continuous states.
    let fmu_me = duffing_fmu(&folder("me-only"), "duffing", "model-exchange");
    let text = fmu_scenario(&fmu_me, "", "0")
        .replace("states = [\"x1\", \"x2\"]", "states = [\"x2\", \"d\"]");
    let err = Scenario::parse(&text, "test.toml", &[])
        .unwrap()
        .build()
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("plant.states"), "{err}");
}

#[test]
fn a_relative_path_starts_at_the_scenario_file() {
    let dir = folder("relative");
    duffing_fmu(&dir.join("models"), "duffing", "both");
    let file = dir.join("plant.toml");
    std::fs::write(
        &file,
        fmu_scenario(Path::new("models/duffing.fmu"), "", "0"),
    )
    .unwrap();
    // Loaded from elsewhere: the path is the file's folder's.
    let s = Scenario::load(&file, &[]).unwrap_or_else(|e| panic!("{e}"));
    s.build().unwrap_or_else(|e| panic!("{e}"));
}
