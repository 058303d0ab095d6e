//! A real FMU through the whole crate: `tests/fmus/duffing.c` (FMI 2.0, model exchange and
//! co-simulation) compiled with `cc` into a temporary folder and zipped with `zip`, fresh for
//! each test (see `common.rs`, which also holds the equations the expected numbers come from).
//!
//! Linux 64-bit only: the FMU is built as `binaries/linux64/duffing.so`.

use std::path::Path;
use std::sync::{Arc, Barrier};

use ppctl_fmi_import::{
    Causality, CoSimulation, Fmu, ImportError, InterfaceKind, ModelExchange, OpenOptions, Status,
};

use crate::both_versions;
use crate::common::*;

const PLAIN: Spec = Spec::plain(Version::Fmi2);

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
    both_versions::model_exchange_derivatives_are_the_duffing_equations(&fmu);
}

#[test]
fn parameters_and_initial_states_given_at_instantiation_take_effect() {
    let (_b, fmu) = open(&PLAIN);
    both_versions::parameters_and_initial_states_given_at_instantiation_take_effect(&fmu);
}

#[test]
fn co_simulation_steps_are_rk4_at_the_internal_step() {
    let (_b, fmu) = open(&PLAIN);
    both_versions::co_simulation_steps_are_rk4_at_the_internal_step(&fmu);
}

#[test]
fn a_time_event_is_announced_and_handled() {
    let (_b, fmu) = open(&PLAIN);
    both_versions::a_time_event_is_announced_and_handled(&fmu);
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
        binary: None,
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
        binary: None,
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
        edit: |s| s.replace(Version::Fmi2.interfaces().1, ""),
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
        edit: |s| s.replace(Version::Fmi2.interfaces().0, ""),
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
    for k in 0..2000 {
        let t = k as f64 * step;
        let u = (2.0 * t).cos();
        cs.set_real(&[U], &[u]).unwrap();
        cs.do_step(t, step).unwrap();
        me.set_real(&[U], &[u]).unwrap();
        x = rk4(|t, x| derivatives(&mut me, t, x), t, x, step);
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
