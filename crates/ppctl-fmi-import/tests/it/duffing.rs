//! A real FMU through the whole crate: `tests/fmus/duffing.c` (model exchange and
//! co-simulation) compiled with `cc` into a temporary folder and zipped with `zip`, fresh for
//! each test. The expected numbers come from the Duffing equations written here again, not
//! from the FMU.
//!
//! Linux x86-64/aarch64 only: the FMU is built as `binaries/linux64/duffing.so`.
#![cfg(all(target_os = "linux", target_pointer_width = "64"))]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Barrier};

use ppctl_fmi_import::{
    Causality, CoSimulation, Experiment, Fmu, ImportError, InterfaceKind, ModelExchange,
    OpenOptions, Status,
};

const U: u32 = 0;
const D: u32 = 1;
const X1: u32 = 2;
const X2: u32 = 3;
const DELTA: u32 = 4;
const ALPHA: u32 = 5;
const BETA: u32 = 6;
const H: u32 = 7;
const FAULT: u32 = 10;
const T_KICK: u32 = 11;

/// How to build one test FMU.
struct Spec {
    /// `-D` flags for the C compiler.
    defines: &'static [&'static str],
    /// Rewrites modelDescription.xml.
    edit: fn(&str) -> String,
    /// Whether the binary goes into the archive.
    binary: bool,
    /// Extra (empty) entries, e.g. another platform's binary.
    extra: &'static [&'static str],
}

const PLAIN: Spec = Spec {
    defines: &[],
    edit: |s| s.to_string(),
    binary: true,
    extra: &[],
};

/// A built FMU; the folder holding it goes when this does.
struct TestFmu {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

fn here() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn build(spec: &Spec) -> TestFmu {
    let dir = tempfile::tempdir().unwrap();
    let so = dir.path().join("duffing.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args(["-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra"])
        .args(spec.defines.iter().map(|d| format!("-D{d}")))
        .arg("-I")
        .arg(here().join("include"))
        .arg("-o")
        .arg(&so)
        .arg(here().join("tests/fmus/duffing.c"))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        out.status.success(),
        "compiling duffing.c failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let xml = std::fs::read_to_string(here().join("tests/fmus/modelDescription.xml")).unwrap();
    let path = dir.path().join("duffing.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all((spec.edit)(&xml).as_bytes()).unwrap();
    zip.add_directory("resources/", options).unwrap();
    if spec.binary {
        zip.start_file("binaries/linux64/duffing.so", options)
            .unwrap();
        zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    }
    for name in spec.extra {
        zip.start_file(*name, options).unwrap();
    }
    zip.finish().unwrap();
    TestFmu { _dir: dir, path }
}

fn open(spec: &Spec) -> (TestFmu, Fmu) {
    let built = build(spec);
    let fmu = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap();
    (built, fmu)
}

fn at0() -> Experiment {
    Experiment::starting_at(0.0)
}

/// The Duffing right-hand side, as the FMU is meant to compute it.
fn f(p: [f64; 3], x: [f64; 2], u: f64) -> [f64; 2] {
    let [delta, alpha, beta] = p;
    [
        x[1],
        -delta * x[1] - alpha * x[0] - beta * x[0] * x[0] * x[0] + u,
    ]
}

/// One communication step as the FMU's co-simulation is meant to take it: n = max(1,
/// round(H/h)) classical RK4 steps of H/n, u held.
fn rk4_step(p: [f64; 3], x: [f64; 2], u: f64, step: f64, h: f64) -> [f64; 2] {
    let n = (step / h).round().max(1.0);
    let hh = step / n;
    let mut x = x;
    for _ in 0..n as usize {
        let add = |a: [f64; 2], k: [f64; 2], s: f64| [a[0] + s * k[0], a[1] + s * k[1]];
        let k1 = f(p, x, u);
        let k2 = f(p, add(x, k1, hh / 2.0), u);
        let k3 = f(p, add(x, k2, hh / 2.0), u);
        let k4 = f(p, add(x, k3, hh), u);
        for i in 0..2 {
            x[i] += hh / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

const DEFAULTS: [f64; 3] = [0.3, -1.0, 1.0];

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn the_description_of_the_real_fmu_names_its_states_and_interfaces() {
    let (_b, fmu) = open(&PLAIN);
    let md = fmu.description();
    assert_eq!(md.model_name, "Duffing");
    let states: Vec<&str> = md
        .continuous_states
        .iter()
        .map(|&i| md.variables[i].name.as_str())
        .collect();
    assert_eq!(states, ["x1", "x2"]);
    assert_eq!(
        md.model_exchange.as_ref().unwrap().model_identifier,
        "duffing"
    );
    assert_eq!(md.default_experiment.step_size, Some(1e-3));
    assert_eq!(md.check_parameter("delta").unwrap().start, Some(0.3));
    assert_eq!(md.check_parameter("h").unwrap().value_reference, H);
}

#[test]
fn model_exchange_derivatives_are_the_duffing_equations() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    assert_eq!(me.number_of_states(), 2);
    let mut x0 = [0.0; 2];
    me.get_continuous_states(&mut x0).unwrap();
    assert_eq!(x0, [1.0, 0.0], "the start values of x1, x2");
    for (t, x, u, d) in [
        (0.0, [1.0, 0.0], 0.0, 0.0),
        (0.1, [0.5, -2.0], 0.2, -0.1),
        (2.5, [-1.3, 0.7], -3.0, 0.5),
    ] {
        me.set_time(t).unwrap();
        me.set_continuous_states(&x).unwrap();
        me.set_real(&[U, D], &[u, d]).unwrap();
        let mut dx = [0.0; 2];
        me.get_derivatives(&mut dx).unwrap();
        // By hand: x2' = -0.3 x2 + x1 - x1^3 + u + d.
        let expected = [x[1], -0.3 * x[1] + x[0] - x[0].powi(3) + u + d];
        for i in 0..2 {
            assert!(
                close(dx[i], expected[i], 1e-15),
                "t = {t}: {dx:?} vs {expected:?}"
            );
        }
        let mut y = [0.0; 2];
        me.get_real(&[X1, X2], &mut y).unwrap();
        assert_eq!(y, x);
        assert!(!me.completed_integrator_step().unwrap());
    }
    assert_eq!(me.time(), 2.5);
    assert_eq!(me.next_time_event(), None);
}

#[test]
fn parameters_and_initial_states_given_at_instantiation_take_effect() {
    let (_b, fmu) = open(&PLAIN);
    let p = [0.7, 2.0, 0.5];
    let start = [
        (DELTA, p[0]),
        (ALPHA, p[1]),
        (BETA, p[2]),
        (X1, 0.25),
        (X2, -0.5),
    ];
    let mut me = fmu.model_exchange("me", &start, &at0()).unwrap();
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.25, -0.5]);
    let mut dx = [0.0; 2];
    me.get_derivatives(&mut dx).unwrap();
    let expected = f(p, x, 0.0);
    assert!(close(dx[1], expected[1], 1e-15), "{dx:?} vs {expected:?}");
    // A tunable parameter set later takes effect too.
    me.set_real(&[DELTA], &[0.0]).unwrap();
    me.get_derivatives(&mut dx).unwrap();
    assert!(close(dx[1], f([0.0, 2.0, 0.5], x, 0.0)[1], 1e-15));
    let mut read = [0.0];
    me.get_real(&[DELTA], &mut read).unwrap();
    assert_eq!(read, [0.0]);
}

#[test]
fn co_simulation_steps_are_rk4_at_the_internal_step() {
    let (_b, fmu) = open(&PLAIN);
    for (h, step) in [(1e-4, 1e-3), (1e-4, 3.3e-4), (5e-4, 1e-3), (1e-2, 1e-3)] {
        let p = [0.2, -1.0, 1.5];
        let start = [(DELTA, p[0]), (ALPHA, p[1]), (BETA, p[2]), (H, h)];
        let mut cs = fmu.co_simulation("cs", &start, &at0()).unwrap();
        let mut x = [1.0, 0.0];
        let mut t: f64 = 0.0;
        for k in 0..300 {
            let u = (3.0 * t).sin();
            cs.set_real(&[U], &[u]).unwrap();
            cs.do_step(t, step).unwrap();
            x = rk4_step(p, x, u, step, h);
            t = (k + 1) as f64 * step;
            let mut y = [0.0; 2];
            cs.get_real(&[X1, X2], &mut y).unwrap();
            for i in 0..2 {
                assert!(
                    close(y[i], x[i], 1e-12),
                    "h = {h}, step = {step}, t = {t}: {y:?} vs {x:?}"
                );
            }
        }
        // The end of the last step: its start plus its length.
        assert_eq!(cs.time(), 299.0 * step + step);
    }
}

#[test]
fn a_time_event_is_announced_and_handled() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[(T_KICK, 0.5)], &at0()).unwrap();
    assert_eq!(me.next_time_event(), Some(0.5));
    me.set_time(0.5).unwrap();
    me.set_continuous_states(&[0.1, 0.2]).unwrap();
    let info = me.handle_event().unwrap();
    assert!(info.values_of_continuous_states_changed);
    assert_eq!(info.next_time_event, None);
    assert_eq!(me.next_time_event(), None);
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.1, 1.2]);
}

#[test]
fn a_wrong_guid_is_refused_with_the_fmus_log() {
    let spec = Spec {
        edit: |s| s.replace("{d0ff1e5a-ppct-4fmi-import-duffing00036}", "{not-this-one}"),
        ..PLAIN
    };
    let (_b, fmu) = open(&spec);
    match fmu.model_exchange("me", &[], &at0()) {
        Err(ImportError::InstantiateFailed {
            guid,
            log,
            interface,
            instance,
            ..
        }) => {
            assert_eq!(guid, "{not-this-one}");
            assert_eq!(interface, InterfaceKind::ModelExchange);
            assert_eq!(instance, "me");
            assert_eq!(log.lines.len(), 1);
            assert_eq!(log.lines[0].status, Status::Error);
            assert_eq!(log.lines[0].category, "logStatusError");
            assert_eq!(
                log.lines[0].message,
                "GUID {not-this-one} does not match the model's {d0ff1e5a-ppct-4fmi-import-duffing00036}"
            );
        }
        other => panic!("expected InstantiateFailed, got {other:?}"),
    }
    let e = fmu
        .co_simulation("cs", &[], &at0())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fmi2Instantiate of CoSimulation instance `cs` returned NULL"),
        "{e}"
    );
    assert!(
        e.contains("[fmi2Error] logStatusError: GUID {not-this-one} does not match"),
        "{e}"
    );
}

#[test]
fn a_missing_binary_names_the_path_and_the_platforms_present() {
    let built = build(&Spec {
        binary: false,
        extra: &[
            "binaries/win64/duffing.dll",
            "binaries/darwin64/duffing.dylib",
        ],
        ..PLAIN
    });
    match Fmu::open_with(&built.path, &OpenOptions::new()) {
        Err(ImportError::BinaryMissing {
            binary,
            platforms,
            path,
        }) => {
            assert_eq!(binary, "binaries/linux64/duffing.so");
            assert_eq!(platforms, ["darwin64", "win64"]);
            assert_eq!(path, built.path);
        }
        other => panic!("expected BinaryMissing, got {other:?}"),
    }
    let built = build(&Spec {
        binary: false,
        ..PLAIN
    });
    let e = Fmu::open_with(&built.path, &OpenOptions::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("looked for binaries/linux64/duffing.so in the FMU; platforms present: none"),
        "{e}"
    );
}

#[test]
fn a_missing_function_is_named() {
    let built = build(&Spec {
        defines: &["OMIT_DO_STEP"],
        ..PLAIN
    });
    match Fmu::open_with(&built.path, &OpenOptions::new()) {
        Err(ImportError::FunctionMissing {
            function,
            interface,
            binary,
            ..
        }) => {
            assert_eq!(function, "fmi2DoStep");
            assert_eq!(interface, InterfaceKind::CoSimulation);
            assert_eq!(binary, "binaries/linux64/duffing.so");
        }
        other => panic!("expected FunctionMissing, got {other:?}"),
    }
    // Without <CoSimulation>, fmi2DoStep is not needed.
    let built = build(&Spec {
        defines: &["OMIT_DO_STEP"],
        edit: |s| {
            s.replace(r#"<CoSimulation modelIdentifier="duffing" canHandleVariableCommunicationStepSize="true"/>"#, "")
        },
        ..PLAIN
    });
    let fmu = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap();
    fmu.model_exchange("me", &[], &at0()).unwrap();
    match fmu.co_simulation("cs", &[], &at0()) {
        Err(ImportError::InterfaceMissing {
            wanted, offered, ..
        }) => {
            assert_eq!(wanted, InterfaceKind::CoSimulation);
            assert_eq!(offered, ["ModelExchange"]);
        }
        other => panic!("expected InterfaceMissing, got {other:?}"),
    }
}

#[test]
fn an_fmu_without_model_exchange_is_refused_for_it() {
    let (_b, fmu) = open(&Spec {
        edit: |s| s.replace(r#"<ModelExchange modelIdentifier="duffing"/>"#, ""),
        ..PLAIN
    });
    let e = fmu.model_exchange("me", &[], &at0()).unwrap_err();
    assert!(
        matches!(
            e,
            ImportError::InterfaceMissing {
                wanted: InterfaceKind::ModelExchange,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .contains("has no <ModelExchange> interface; it offers: CoSimulation"),
        "{e}"
    );
    fmu.co_simulation("cs", &[], &at0()).unwrap();
}

#[test]
fn unknown_names_and_wrong_causalities_of_the_real_fmu() {
    let (_b, fmu) = open(&PLAIN);
    let md = fmu.description();
    match md.check_input("uu") {
        Err(ImportError::UnknownVariable {
            suggestion,
            allowed,
            ..
        }) => {
            assert_eq!(suggestion.as_deref(), Some("u"));
            assert_eq!(allowed, ["u", "d"]);
        }
        other => panic!("expected UnknownVariable, got {other:?}"),
    }
    match md.check_parameter("betta") {
        Err(ImportError::UnknownVariable { suggestion, .. }) => {
            assert_eq!(suggestion.as_deref(), Some("beta"))
        }
        other => panic!("expected UnknownVariable, got {other:?}"),
    }
    match md.check_input("x1") {
        Err(ImportError::WrongCausality {
            name, causality, ..
        }) => {
            assert_eq!((name.as_str(), causality), ("x1", Causality::Output))
        }
        other => panic!("expected WrongCausality, got {other:?}"),
    }
    assert!(matches!(
        md.check_readable("delta"),
        Err(ImportError::WrongCausality { .. })
    ));
    assert!(matches!(
        md.check_parameter("time"),
        Err(ImportError::WrongCausality { .. })
    ));
    assert_eq!(md.check_readable("x2").unwrap().value_reference, X2);
    let e = fmu.model_exchange("me", &[(99, 1.0)], &at0()).unwrap_err();
    assert!(
        matches!(
            e,
            ImportError::UnknownValueReference {
                value_reference: 99,
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn a_nan_from_the_fmu_is_refused_naming_the_variable() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[(FAULT, 1.0)], &at0()).unwrap();
    me.set_time(0.125).unwrap();
    let mut dx = [0.0; 2];
    match me.get_derivatives(&mut dx) {
        Err(ImportError::NonFinite {
            variable,
            call,
            time,
            value,
            ..
        }) => {
            assert_eq!(variable, "`der(x2)`");
            assert_eq!(call, "fmi2GetDerivatives");
            assert_eq!(time, 0.125);
            assert!(value.is_nan());
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 1.0)], &at0()).unwrap();
    cs.do_step(0.0, 1e-3).unwrap();
    let mut y = [0.0; 2];
    let e = cs.get_real(&[X2, X1], &mut y).unwrap_err();
    match &e {
        ImportError::NonFinite { variable, call, .. } => {
            assert_eq!((variable.as_str(), *call), ("`x1`", "fmi2GetReal"))
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert!(
        e.to_string().contains("gave `x1` = NaN at t = 0.001"),
        "{e}"
    );
}

#[test]
fn an_error_status_carries_the_call_the_time_and_the_log() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    me.set_real(&[FAULT], &[2.0]).unwrap();
    me.set_time(0.25).unwrap();
    let mut dx = [0.0; 2];
    match me.get_derivatives(&mut dx) {
        Err(ImportError::CallFailed {
            call,
            time,
            status,
            log,
            instance,
            ..
        }) => {
            assert_eq!(
                (call, time, status),
                ("fmi2GetDerivatives", 0.25, Status::Error)
            );
            assert_eq!(instance, "me");
            assert_eq!(log.lines.len(), 1);
            let m = &log.lines[0].message;
            // Longer than the shim's stack buffer: formatted whole on the heap.
            let expected = format!(
                "fault injected in fmi2GetDerivatives at t = 0.25: {}",
                "x".repeat(2000)
            );
            assert_eq!(m, &expected);
        }
        other => panic!("expected CallFailed, got {other:?}"),
    }
    // After fmi2Error the standard allows no further call; the instance refuses them itself.
    match me.set_time(0.3) {
        Err(ImportError::InstanceUnusable { call, status, .. }) => {
            assert_eq!((call, status), ("fmi2SetTime", Status::Error))
        }
        other => panic!("expected InstanceUnusable, got {other:?}"),
    }

    let mut cs = fmu.co_simulation("cs", &[], &at0()).unwrap();
    cs.do_step(0.0, 0.5).unwrap();
    cs.set_real(&[FAULT], &[2.0]).unwrap();
    let e = cs.do_step(0.5, 0.5).unwrap_err().to_string();
    assert!(
        e.contains("fmi2DoStep of instance `cs` returned fmi2Error at t = 0.5"),
        "{e}"
    );
    assert!(
        e.contains("[fmi2Error] logStatusError: fault injected in fmi2DoStep at t = 0.5"),
        "{e}"
    );

    // A fixed parameter after initialisation: the FMU refuses, and says why.
    let mut cs = fmu.co_simulation("cs2", &[], &at0()).unwrap();
    let e = cs.set_real(&[H], &[1e-3]).unwrap_err().to_string();
    assert!(
        e.contains("fmi2SetReal of instance `cs2` returned fmi2Error"),
        "{e}"
    );
    assert!(
        e.contains("a fixed parameter, settable only before initialization"),
        "{e}"
    );
}

#[test]
fn a_discarded_step_leaves_the_instance_usable() {
    let (_b, fmu) = open(&PLAIN);
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 4.0)], &at0()).unwrap();
    match cs.do_step(0.0, 1e-3) {
        Err(ImportError::CallFailed {
            status: Status::Discard,
            log,
            ..
        }) => {
            assert_eq!(log.lines[0].message, "step of 0.001 from t = 0 discarded")
        }
        other => panic!("expected a discarded step, got {other:?}"),
    }
    cs.set_real(&[FAULT], &[0.0]).unwrap();
    cs.do_step(0.0, 1e-3).unwrap();
    let mut y = [0.0; 2];
    cs.get_real(&[X1, X2], &mut y).unwrap();
    let x = rk4_step(DEFAULTS, [1.0, 0.0], 0.0, 1e-3, 1e-4);
    assert!(
        close(y[0], x[0], 1e-12) && close(y[1], x[1], 1e-12),
        "{y:?} vs {x:?}"
    );
}

#[test]
fn fatal_and_terminate_requests() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[(FAULT, 3.0)], &at0()).unwrap();
    let mut dx = [0.0; 2];
    match me.get_derivatives(&mut dx) {
        Err(ImportError::CallFailed {
            status: Status::Fatal,
            log,
            ..
        }) => {
            assert_eq!(log.lines[0].category, "logStatusFatal")
        }
        other => panic!("expected fmi2Fatal, got {other:?}"),
    }
    drop(me); // neither terminated nor freed, as the standard asks after fmi2Fatal

    let mut me = fmu.model_exchange("me", &[(FAULT, 5.0)], &at0()).unwrap();
    me.set_time(1.5).unwrap();
    match me.completed_integrator_step() {
        Err(ImportError::TerminateRequested {
            call, time, log, ..
        }) => {
            assert_eq!((call, time), ("fmi2CompletedIntegratorStep", 1.5));
            assert_eq!(log.lines[0].message, "terminating at t = 1.5 as asked");
            assert_eq!(log.lines[0].status, Status::Ok);
        }
        other => panic!("expected TerminateRequested, got {other:?}"),
    }
}

#[test]
fn wrong_lengths_are_refused_before_the_fmu_is_called() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    match me.set_continuous_states(&[1.0]) {
        Err(ImportError::LengthMismatch {
            expected,
            found,
            what,
            ..
        }) => {
            assert_eq!((expected, found, what), (2, 1, "the continuous states"))
        }
        other => panic!("expected LengthMismatch, got {other:?}"),
    }
    let mut three = [0.0; 3];
    assert!(matches!(
        me.get_derivatives(&mut three),
        Err(ImportError::LengthMismatch { .. })
    ));
    assert!(matches!(
        me.get_real(&[X1, X2], &mut three),
        Err(ImportError::LengthMismatch { .. })
    ));
    assert!(matches!(
        me.set_real(&[U], &[1.0, 2.0]),
        Err(ImportError::LengthMismatch { .. })
    ));
    // Still usable: nothing reached the FMU.
    me.get_derivatives(&mut [0.0; 2]).unwrap();
}

#[test]
fn once_per_process_is_enforced_per_live_instance() {
    let (_b, fmu) = open(&Spec {
        edit: |s| {
            s.replace(
                r#"<CoSimulation modelIdentifier="duffing""#,
                r#"<CoSimulation modelIdentifier="duffing" canBeInstantiatedOnlyOncePerProcess="true""#,
            )
        },
        ..PLAIN
    });
    let first = fmu.co_simulation("a", &[], &at0()).unwrap();
    let e = fmu.co_simulation("b", &[], &at0()).unwrap_err();
    assert!(matches!(e, ImportError::InstanceLimit { .. }), "{e:?}");
    drop(first);
    fmu.co_simulation("b", &[], &at0()).unwrap();
}

#[test]
fn an_archive_that_is_no_fmi2_fmu_is_refused() {
    let built = build(&Spec {
        edit: |s| s.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#),
        ..PLAIN
    });
    let e = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap_err();
    assert!(
        matches!(&e, ImportError::UnsupportedVersion { found, .. } if found == "1.0"),
        "{e:?}"
    );

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    zip.start_file("readme.txt", zip::write::SimpleFileOptions::default())
        .unwrap();
    zip.finish().unwrap();
    let e = Fmu::open_with(&path, &OpenOptions::new()).unwrap_err();
    assert!(matches!(e, ImportError::DescriptionMissing { .. }), "{e:?}");

    let built = build(&Spec {
        edit: |s| s.replacen("<ModelVariables>", "<ModelVariables", 1),
        ..PLAIN
    });
    match Fmu::open_with(&built.path, &OpenOptions::new()) {
        Err(ImportError::DescriptionMalformed { line, .. }) => assert!(line >= 20, "line {line}"),
        other => panic!("expected DescriptionMalformed, got {other:?}"),
    }
}

#[test]
fn a_library_that_cannot_be_preloaded_is_named() {
    let built = build(&PLAIN);
    let options = OpenOptions::new().preload("/nonexistent/libpython3.99.so");
    match Fmu::open_with(&built.path, &options) {
        Err(ImportError::PreloadFailed { library, .. }) => {
            assert_eq!(library, Path::new("/nonexistent/libpython3.99.so"))
        }
        other => panic!("expected PreloadFailed, got {other:?}"),
    }
}

#[test]
fn the_unzipped_folder_lives_as_long_as_the_last_instance() {
    let (_b, fmu) = open(&PLAIN);
    let dir = fmu.unzipped().to_path_buf();
    assert!(dir.join("binaries/linux64/duffing.so").is_file());
    let mut cs = fmu.co_simulation("cs", &[], &at0()).unwrap();
    drop(fmu);
    assert!(dir.is_dir());
    cs.do_step(0.0, 1e-3).unwrap();
    drop(cs);
    assert!(!dir.exists(), "{} left behind", dir.display());
}

/// A run mixing both interfaces: 2000 co-simulation steps and, beside them, model exchange
/// integrated by RK4 at the same step; the final states of both.
fn run(fmu: &Fmu, name: &str, delta: f64) -> ([f64; 2], [f64; 2]) {
    let start = [(DELTA, delta)];
    let mut cs: CoSimulation = fmu.co_simulation(name, &start, &at0()).unwrap();
    let mut me: ModelExchange = fmu.model_exchange(name, &start, &at0()).unwrap();
    let step = 1e-3;
    let mut x = [1.0, 0.0];
    let rhs = |me: &mut ModelExchange, t: f64, x: [f64; 2]| {
        me.set_time(t).unwrap();
        me.set_continuous_states(&x).unwrap();
        let mut dx = [0.0; 2];
        me.get_derivatives(&mut dx).unwrap();
        dx
    };
    for k in 0..2000 {
        let t = k as f64 * step;
        let u = (2.0 * t).cos();
        cs.set_real(&[U], &[u]).unwrap();
        cs.do_step(t, step).unwrap();
        me.set_real(&[U], &[u]).unwrap();
        let add = |a: [f64; 2], k: [f64; 2], s: f64| [a[0] + s * k[0], a[1] + s * k[1]];
        let k1 = rhs(&mut me, t, x);
        let k2 = rhs(&mut me, t + step / 2.0, add(x, k1, step / 2.0));
        let k3 = rhs(&mut me, t + step / 2.0, add(x, k2, step / 2.0));
        let k4 = rhs(&mut me, t + step, add(x, k3, step));
        for i in 0..2 {
            x[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        me.completed_integrator_step().unwrap();
    }
    let mut y = [0.0; 2];
    cs.get_real(&[X1, X2], &mut y).unwrap();
    (y, x)
}

#[test]
fn two_instances_in_two_threads_give_what_one_gives() {
    fn send_sync<T: Send + Sync>() {}
    fn send<T: Send>() {}
    send_sync::<Fmu>();
    send::<ModelExchange>();
    send::<CoSimulation>();

    let (_b, fmu) = open(&PLAIN);
    let alone = [run(&fmu, "a", 0.3), run(&fmu, "b", 0.05)];
    let barrier = Arc::new(Barrier::new(2));
    let together: Vec<_> = [("a", 0.3), ("b", 0.05)]
        .into_iter()
        .map(|(name, delta)| {
            let (fmu, barrier) = (fmu.clone(), barrier.clone());
            std::thread::spawn(move || {
                barrier.wait();
                run(&fmu, name, delta)
            })
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|h| h.join().unwrap())
        .collect();
    assert_eq!(together, alone);
    // The two runs differ (so a shared state between instances would show), and both
    // interfaces agree with each other (the FMU's RK4 at h = 1e-4 against ours at 1e-3).
    assert_ne!(alone[0], alone[1]);
    for (cs, me) in alone {
        assert!(
            close(cs[0], me[0], 1e-9) && close(cs[1], me[1], 1e-9),
            "{cs:?} vs {me:?}"
        );
    }
}
