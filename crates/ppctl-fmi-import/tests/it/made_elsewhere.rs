//! FMUs made as a user makes them, by tools other than this crate's tests: the pythonfmu
//! (FMI 2.0) and pythonfmu3 (FMI 3.0) co-simulation Duffings and the FMPy-header
//! model-exchange Duffings (2.0 and 3.0) of `crates/ppctl-fmu/tests/plants` (see the README
//! there). They need Python with pythonfmu and pythonfmu3 to build, so these tests are
//! `#[ignore]`d; run them with the FMUs built into a folder:
//!
//! ```sh
//! python crates/ppctl-fmu/tests/plants/build.py OUT Duffing Duffing3 DuffingME2 DuffingME3
//! PPCTL_TEST_FMU_DIR=OUT PPCTL_FMU_PRELOAD=$LIBDIR/libpython3.11.so PYTHONHOME=$PREFIX \
//!     cargo test -p ppctl-fmi-import --test it made_elsewhere -- --ignored --test-threads=1
//! ```
//!
//! One thread: a pythonfmu and a pythonfmu3 binary, each embedding the same libpython,
//! instantiated at the same moment in two threads of one process crash it (SIGSEGV, inside
//! the binaries); one after the other they run.

use std::path::PathBuf;

use ppctl_fmi_import::{Experiment, Fmu};

use crate::common::{close, f, rk4_step, DEFAULTS};

fn fmu(name: &str) -> Fmu {
    let dir = std::env::var_os("PPCTL_TEST_FMU_DIR").expect(
        "PPCTL_TEST_FMU_DIR names the folder that crates/ppctl-fmu/tests/plants/build.py built into",
    );
    let path = PathBuf::from(dir).join(name);
    Fmu::open(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
#[ignore = "needs FMUs built by pythonfmu and FMPy's headers; see the module docs"]
fn a_pythonfmu_co_simulation_fmu_steps_as_rk4() {
    co_simulation_steps_as_rk4("Duffing.fmu");
}

#[test]
#[ignore = "needs FMUs built by pythonfmu3 and FMPy's headers; see the module docs"]
fn a_pythonfmu3_co_simulation_fmu_steps_as_rk4() {
    co_simulation_steps_as_rk4("Duffing3.fmu");
}

fn co_simulation_steps_as_rk4(name: &str) {
    let fmu = fmu(name);
    let md = fmu.description();
    let u = md.check_input("u").unwrap().value_reference;
    let x: Vec<u32> = ["x1", "x2"]
        .iter()
        .map(|n| md.check_readable(n).unwrap().value_reference)
        .collect();
    let run = |name: &str| {
        let mut cs = fmu
            .co_simulation(name, &[], &Experiment::starting_at(0.0))
            .unwrap_or_else(|e| panic!("{e}"));
        let mut expected = [1.0, 0.0];
        let step = 1e-3;
        for k in 0..500 {
            let t = k as f64 * step;
            let uk = (3.0 * t).sin();
            cs.set_real(&[u], &[uk]).unwrap();
            cs.do_step(t, step).unwrap();
            // The FMUs step RK4 at 0.1 ms inside.
            expected = rk4_step(DEFAULTS, expected, uk, step, 1e-4);
        }
        let mut y = [0.0; 2];
        cs.get_real(&x, &mut y).unwrap();
        (y, expected)
    };
    let (y, expected) = run("alone");
    assert!(
        close(y[0], expected[0], 1e-12) && close(y[1], expected[1], 1e-12),
        "{y:?} vs {expected:?}"
    );
    let both = std::thread::scope(|s| {
        let a = s.spawn(|| run("a"));
        let b = s.spawn(|| run("b"));
        [a.join().unwrap(), b.join().unwrap()]
    });
    assert_eq!(both[0].0, y);
    assert_eq!(both[1].0, y);
}

#[test]
#[ignore = "needs FMUs built by pythonfmu and FMPy's headers; see the module docs"]
fn an_fmpy_header_model_exchange_fmu_gives_the_duffing_derivatives() {
    model_exchange_gives_the_duffing_derivatives("DuffingME2.fmu");
}

#[test]
#[ignore = "needs FMUs built with FMPy's headers; see the module docs"]
fn an_fmpy_header_fmi3_model_exchange_fmu_gives_the_duffing_derivatives() {
    model_exchange_gives_the_duffing_derivatives("DuffingME3.fmu");
}

fn model_exchange_gives_the_duffing_derivatives(name: &str) {
    let fmu = fmu(name);
    let md = fmu.description();
    let u = md.check_input("u").unwrap().value_reference;
    let mut me = fmu
        .model_exchange("me", &[], &Experiment::starting_at(0.0))
        .unwrap_or_else(|e| panic!("{e}"));
    for (x, uk) in [([1.0, 0.0], 0.0), ([0.5, -2.0], 0.2), ([-1.3, 0.7], -3.0)] {
        me.set_time(0.5).unwrap();
        me.set_continuous_states(&x).unwrap();
        me.set_real(&[u], &[uk]).unwrap();
        let mut dx = [0.0; 2];
        me.get_derivatives(&mut dx).unwrap();
        let expected = f(DEFAULTS, x, uk);
        assert!(
            close(dx[1], expected[1], 1e-15) && dx[0] == expected[0],
            "{dx:?} vs {expected:?}"
        );
    }
}
