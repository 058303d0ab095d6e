//! The FMI 3.0 twin of `duffing.rs`: `tests/fmus/duffing3.c` (model exchange and
//! co-simulation in one binary) compiled with `cc` and zipped with `modelDescription3.xml`,
//! fresh for each test, through the whole crate (see `common.rs`, which also holds the
//! equations the expected numbers come from).
//!
//! Linux x86-64 only: the FMU is built as `binaries/x86_64-linux/duffing3.so`.

use ppctl_fmi_import::{
    CoSimulation, FmiVersion, Fmu, ImportError, InterfaceKind, OpenOptions, Status, VariableKind,
};

use crate::both_versions;
use crate::common::*;

const PLAIN: Spec = Spec::plain(Version::Fmi3);
const TOKEN: &str = "{d0ff1e5a-ppct-4fmi-import-duffing30036}";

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
    both_versions::model_exchange_derivatives_are_the_duffing_equations(&fmu);
}

#[test]
fn parameters_and_initial_states_given_at_instantiation_take_effect() {
    let (_b, fmu) = open(&PLAIN);
    let mut me =
        both_versions::parameters_and_initial_states_given_at_instantiation_take_effect(&fmu);
    // A fixed parameter cannot be set after initialisation: the FMU says so, fmi3-worded.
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
    both_versions::co_simulation_steps_are_rk4_at_the_internal_step(&fmu);
}

#[test]
fn a_time_event_is_announced_and_handled() {
    let (_b, fmu) = open(&PLAIN);
    both_versions::a_time_event_is_announced_and_handled(&fmu);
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
        binary: Some("binaries/linux64/duffing3.so"),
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
        edit: |s| s.replace(Version::Fmi3.interfaces().1, ""),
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
    for k in 0..1000 {
        let t = k as f64 * h;
        cs.do_step(t, h).unwrap();
        x = rk4(|t, x| derivatives(&mut me, t, x), t, x, h);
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
