//! The FMI 3.0 twin of `duffing.rs`: `tests/fmus/duffing3.c` (model exchange and
//! co-simulation in one binary) compiled with `cc` and zipped with `modelDescription3.xml`,
//! fresh for each test, through the whole crate. The expected numbers come from the Duffing
//! equations written here again, not from the FMU.
//!
//! Linux x86-64 only: the FMU is built as `binaries/x86_64-linux/duffing3.so`.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use ppctl_fmi_import::{
    CoSimulation, Experiment, FmiVersion, Fmu, ImportError, InterfaceKind, OpenOptions, Status,
    VariableKind,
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
const TOKEN: &str = "{d0ff1e5a-ppct-4fmi-import-duffing30036}";

/// How to build one test FMU.
struct Spec {
    /// `-D` flags for the C compiler.
    defines: &'static [&'static str],
    /// Rewrites modelDescription.xml.
    edit: fn(&str) -> String,
    /// Where the binary goes in the archive.
    binary: &'static str,
}

const PLAIN: Spec = Spec {
    defines: &[],
    edit: |s| s.to_string(),
    binary: "binaries/x86_64-linux/duffing3.so",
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
    let so = dir.path().join("duffing3.so");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let out = Command::new(&cc)
        .args([
            "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror",
        ])
        .args(spec.defines.iter().map(|d| format!("-D{d}")))
        .arg("-I")
        .arg(here().join("include"))
        .arg("-o")
        .arg(&so)
        .arg(here().join("tests/fmus/duffing3.c"))
        .arg("-lm")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        out.status.success(),
        "compiling duffing3.c failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let xml = std::fs::read_to_string(here().join("tests/fmus/modelDescription3.xml")).unwrap();
    let path = dir.path().join("duffing3.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all((spec.edit)(&xml).as_bytes()).unwrap();
    zip.add_directory("resources/", options).unwrap();
    zip.start_file(spec.binary, options).unwrap();
    zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    TestFmu { _dir: dir, path }
}

fn open(spec: &Spec) -> (TestFmu, Fmu) {
    let built = build(spec);
    let fmu = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap_or_else(|e| panic!("{e}"));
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

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn the_description_of_the_3_0_fmu_names_its_states_and_interfaces() {
    let (_b, fmu) = open(&PLAIN);
    let md = fmu.description();
    assert_eq!(md.version, FmiVersion::Fmi3);
    assert_eq!(md.guid, TOKEN);
    let states: Vec<&str> = md
        .continuous_states
        .iter()
        .map(|&i| md.variables[i].name.as_str())
        .collect();
    assert_eq!(states, ["x1", "x2"]);
    assert_eq!(md.variable("x1").unwrap().kind, VariableKind::Float64);
    assert_eq!(md.check_parameter("delta").unwrap().start, Some(0.3));
    assert_eq!(md.check_parameter("h").unwrap().value_reference, H);
    assert_eq!(md.number_of_event_indicators, 0);
}

#[test]
fn model_exchange_derivatives_are_the_duffing_equations() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    assert_eq!(me.number_of_states(), 2);
    assert_eq!(me.number_of_event_indicators(), 0);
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
        let mut z = [0.0; 0];
        me.get_event_indicators(&mut z).unwrap();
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
    // A fixed one cannot be set after initialisation: the FMU says so, fmi3-worded.
    let e = me.set_real(&[H], &[1e-3]).unwrap_err();
    match &e {
        ImportError::CallFailed {
            call, status, log, ..
        } => {
            assert_eq!((*call, *status), ("fmi3SetFloat64", Status::Error));
            assert!(log.lines[0].message.contains("fixed parameter"), "{log}");
        }
        other => panic!("expected CallFailed, got {other:?}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("fmi3SetFloat64 of instance `me` returned fmi3Error")
            && text.contains("[fmi3Error] logStatusError:"),
        "{text}"
    );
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
    let mut x = [0.0; 2];
    me.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [0.1, 1.2]);
}

#[test]
fn a_wrong_token_is_refused_with_the_fmus_log() {
    let spec = Spec {
        edit: |s| s.replace(TOKEN, "{not-this-one}"),
        ..PLAIN
    };
    let (_b, fmu) = open(&spec);
    match fmu.model_exchange("me", &[], &at0()) {
        Err(ImportError::InstantiateFailed {
            guid, log, version, ..
        }) => {
            assert_eq!(
                (guid.as_str(), version),
                ("{not-this-one}", FmiVersion::Fmi3)
            );
            assert_eq!(log.lines.len(), 1);
            assert_eq!(log.lines[0].status, Status::Error);
            assert_eq!(
                log.lines[0].message,
                format!("instantiation token {{not-this-one}} does not match the model's {TOKEN}")
            );
        }
        other => panic!("expected InstantiateFailed, got {other:?}"),
    }
    let e = fmu
        .co_simulation("cs", &[], &at0())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fmi3InstantiateCoSimulation of CoSimulation instance `cs` returned NULL")
            && e.contains("instantiation token {not-this-one}")
            && e.contains("[fmi3Error] logStatusError: instantiation token"),
        "{e}"
    );
}

#[test]
fn the_binary_is_looked_for_in_the_3_0_platform_folder() {
    let built = build(&Spec {
        binary: "binaries/linux64/duffing3.so",
        ..PLAIN
    });
    match Fmu::open_with(&built.path, &OpenOptions::new()) {
        Err(ImportError::BinaryMissing {
            binary, platforms, ..
        }) => {
            assert_eq!(binary, "binaries/x86_64-linux/duffing3.so");
            assert_eq!(platforms, ["linux64"]);
        }
        other => panic!("expected BinaryMissing, got {other:?}"),
    }
}

#[test]
fn a_missing_function_is_named() {
    let built = build(&Spec {
        defines: &["OMIT_DO_STEP"],
        ..PLAIN
    });
    let e = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap_err();
    match &e {
        ImportError::FunctionMissing {
            function,
            interface,
            ..
        } => assert_eq!(
            (*function, *interface),
            ("fmi3DoStep", InterfaceKind::CoSimulation)
        ),
        other => panic!("expected FunctionMissing, got {other:?}"),
    }
    assert!(
        e.to_string()
            .contains("which every FMI 3.0 CoSimulation FMU must"),
        "{e}"
    );
    // Without <CoSimulation>, fmi3DoStep is not needed.
    let built = build(&Spec {
        defines: &["OMIT_DO_STEP"],
        edit: |s| {
            s.replace(
                r#"<CoSimulation modelIdentifier="duffing3" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="1e-4"/>"#,
                "",
            )
        },
        ..PLAIN
    });
    let fmu = Fmu::open_with(&built.path, &OpenOptions::new()).unwrap();
    fmu.model_exchange("me", &[], &at0()).unwrap();
}

#[test]
fn event_indicators_the_binary_does_not_have_are_refused() {
    let (_b, fmu) = open(&Spec {
        edit: |s| {
            s.replace(
                "</ModelStructure>",
                "<EventIndicator valueReference=\"2\"/></ModelStructure>",
            )
        },
        ..PLAIN
    });
    assert_eq!(fmu.description().number_of_event_indicators, 1);
    match fmu.model_exchange("me", &[], &at0()) {
        Err(ImportError::LengthMismatch {
            what,
            expected,
            found,
            ..
        }) => {
            assert!(what.contains("fmi3GetNumberOfEventIndicators"), "{what}");
            assert_eq!((expected, found), (1, 0));
        }
        other => panic!("expected LengthMismatch, got {other:?}"),
    }
}

#[test]
fn a_nan_from_the_fmu_is_refused_naming_the_variable() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[(FAULT, 1.0)], &at0()).unwrap();
    let mut dx = [0.0; 2];
    match me.get_derivatives(&mut dx) {
        Err(ImportError::NonFinite { call, variable, .. }) => {
            assert_eq!(call, "fmi3GetContinuousStateDerivatives");
            assert_eq!(variable, "`der(x2)`");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 1.0)], &at0()).unwrap();
    cs.do_step(0.0, 1e-3).unwrap();
    let mut y = [0.0; 2];
    match cs.get_real(&[X1, X2], &mut y) {
        Err(ImportError::NonFinite { call, variable, .. }) => {
            assert_eq!((call, variable.as_str()), ("fmi3GetFloat64", "`x1`"))
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

fn step_error(fault: f64) -> (CoSimulation, ImportError) {
    let (b, fmu) = open(&PLAIN);
    let mut cs = fmu.co_simulation("cs", &[(FAULT, fault)], &at0()).unwrap();
    cs.do_step(0.0, 1e-3).unwrap_err();
    let e = cs.do_step(0.0, 1e-3).unwrap_err();
    drop(b);
    (cs, e)
}

#[test]
fn failed_steps_name_the_call_the_status_and_the_log() {
    let (b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[(FAULT, 2.0)], &at0()).unwrap();
    me.set_time(0.25).unwrap();
    let mut dx = [0.0; 2];
    match me.get_derivatives(&mut dx) {
        Err(ImportError::CallFailed {
            call,
            time,
            status,
            log,
            ..
        }) => {
            assert_eq!(
                (call, time, status),
                ("fmi3GetContinuousStateDerivatives", 0.25, Status::Error)
            );
            assert!(log.lines[0].message.contains("t = 0.25"), "{log}");
        }
        other => panic!("expected CallFailed, got {other:?}"),
    }
    // After fmi3Error, nothing more reaches the FMU.
    let e = me.set_time(0.5).unwrap_err().to_string();
    assert!(
        e.contains("after an earlier call returned fmi3Error; fmi3SetTime was not called"),
        "{e}"
    );
    // fmi3Discard leaves a co-simulation instance usable.
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 4.0)], &at0()).unwrap();
    match cs.do_step(0.0, 1e-3) {
        Err(ImportError::CallFailed { call, status, .. }) => {
            assert_eq!((call, status), ("fmi3DoStep", Status::Discard))
        }
        other => panic!("expected CallFailed, got {other:?}"),
    }
    cs.set_real(&[FAULT], &[0.0]).unwrap();
    cs.do_step(0.0, 1e-3).unwrap();
    // fmi3Fatal: not even freed, and refused from then on.
    let mut me = fmu.model_exchange("me2", &[(FAULT, 3.0)], &at0()).unwrap();
    match me.get_derivatives(&mut dx) {
        Err(ImportError::CallFailed { status, .. }) => assert_eq!(status, Status::Fatal),
        other => panic!("expected CallFailed, got {other:?}"),
    }
    drop(b);
    // Error after an error: refused, naming the earlier status.
    let (_cs, e) = step_error(2.0);
    assert!(
        matches!(
            e,
            ImportError::InstanceUnusable {
                status: Status::Error,
                call: "fmi3DoStep",
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn terminate_and_early_return_of_do_step_are_errors_naming_the_call() {
    let (_b, fmu) = open(&PLAIN);
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 5.0)], &at0()).unwrap();
    match cs.do_step(0.5, 1e-3) {
        Err(ImportError::TerminateRequested {
            call, time, log, ..
        }) => {
            assert_eq!((call, time), ("fmi3DoStep", 0.5));
            assert!(log.lines[0].message.contains("terminating"), "{log}");
        }
        other => panic!("expected TerminateRequested, got {other:?}"),
    }
    let mut cs = fmu.co_simulation("cs", &[(FAULT, 6.0)], &at0()).unwrap();
    let e = cs.do_step(0.0, 1e-3).unwrap_err();
    match &e {
        ImportError::EarlyReturn {
            call,
            time,
            last_successful_time,
            ..
        } => {
            assert_eq!((*call, *time), ("fmi3DoStep", 0.0));
            assert!(
                close(*last_successful_time, 5e-4, 1e-12),
                "{last_successful_time}"
            );
        }
        other => panic!("expected EarlyReturn, got {other:?}"),
    }
    assert!(
        e.to_string()
            .contains("fmi3DoStep of instance `cs` from t = 0 returned early"),
        "{e}"
    );
    let mut me = fmu.model_exchange("me", &[(FAULT, 5.0)], &at0()).unwrap();
    match me.completed_integrator_step() {
        Err(ImportError::TerminateRequested { call, .. }) => {
            assert_eq!(call, "fmi3CompletedIntegratorStep")
        }
        other => panic!("expected TerminateRequested, got {other:?}"),
    }
}

#[test]
fn wrong_lengths_are_refused_before_the_fmu_is_called() {
    let (_b, fmu) = open(&PLAIN);
    let mut me = fmu.model_exchange("me", &[], &at0()).unwrap();
    match me.set_real(&[U, D], &[0.0]) {
        Err(ImportError::LengthMismatch { what, .. }) => {
            assert_eq!(what, "the values for fmi3SetFloat64")
        }
        other => panic!("expected LengthMismatch, got {other:?}"),
    }
    assert!(me.set_continuous_states(&[0.0; 3]).is_err());
    // A value reference that is no Float64 variable is refused at instantiation.
    match fmu.co_simulation("cs", &[(99, 1.0)], &at0()) {
        Err(ImportError::UnknownValueReference {
            value_reference, ..
        }) => assert_eq!(value_reference, 99),
        other => panic!("expected UnknownValueReference, got {other:?}"),
    }
}

/// A run of 1000 RK4 steps of the model-exchange instance and of the co-simulation one.
fn run(fmu: &Fmu, name: &str, delta: f64) -> ([f64; 2], [f64; 2]) {
    // Away from the equilibrium x = (1, 0) of the defaults.
    let start = [(DELTA, delta), (X1, 0.5)];
    let mut me = fmu
        .model_exchange(&format!("{name}-me"), &start, &at0())
        .unwrap();
    let mut cs = fmu
        .co_simulation(&format!("{name}-cs"), &start, &at0())
        .unwrap();
    let (h, mut x) = (1e-3, [0.5, 0.0]);
    let mut dx = [[0.0; 2]; 4];
    for k in 0..1000 {
        let t = k as f64 * h;
        cs.do_step(t, h).unwrap();
        let stages = [(0.0, 0), (0.5, 0), (0.5, 1), (1.0, 2)];
        for (j, &(c, from)) in stages.iter().enumerate() {
            let y = if j == 0 {
                x
            } else {
                [x[0] + c * h * dx[from][0], x[1] + c * h * dx[from][1]]
            };
            me.set_time(t + c * h).unwrap();
            me.set_continuous_states(&y).unwrap();
            me.get_derivatives(&mut dx[j]).unwrap();
        }
        for i in 0..2 {
            x[i] += h / 6.0 * (dx[0][i] + 2.0 * dx[1][i] + 2.0 * dx[2][i] + dx[3][i]);
        }
    }
    let mut y = [0.0; 2];
    cs.get_real(&[X1, X2], &mut y).unwrap();
    (x, y)
}

#[test]
fn two_instances_in_two_threads_give_what_one_gives() {
    let (_b, fmu) = open(&PLAIN);
    let alone = [run(&fmu, "a", 0.3), run(&fmu, "b", 0.6)];
    let together: Vec<_> = std::thread::scope(|s| {
        let one = s.spawn(|| run(&fmu, "c", 0.3));
        let two = s.spawn(|| run(&fmu, "d", 0.6));
        vec![one.join().unwrap(), two.join().unwrap()]
    });
    assert_eq!(alone.to_vec(), together);
    assert_ne!(alone[0], alone[1]);
    // Model exchange with RK4 at 1 ms and co-simulation with RK4 at 0.1 ms agree.
    for (me, cs) in alone {
        for i in 0..2 {
            assert!(close(me[i], cs[i], 1e-9), "{me:?} vs {cs:?}");
        }
    }
}
