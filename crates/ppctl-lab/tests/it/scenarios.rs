//! Every scenario in `scenarios/` validates and runs; scenario files reproduce the built-in
//! paper cases; an expression-defined plant equals the built-in one.

use ppctl_lab::scenario::{Scenario, ScenarioError};
use ppctl_sim::closed_loop::Run;
use ppctl_sim::paper::{self, PaperCase};
use std::path::{Path, PathBuf};

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::load(&scenario_dir().join(name), &sets).unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario) -> Run {
    let run = s.build().unwrap().run().unwrap();
    assert!(run.is_complete(), "{}: {:?}", s.origin, run.outcome);
    run
}

fn max_difference(a: &Run, b: &Run, column: &str) -> f64 {
    let (x, y) = (
        a.trajectory.column(column).unwrap(),
        b.trajectory.column(column).unwrap(),
    );
    assert_eq!(x.len(), y.len());
    x.iter()
        .zip(y)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max)
}

#[test]
fn every_scenario_checks_and_runs() {
    let mut names: Vec<String> = std::fs::read_dir(scenario_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for name in &names {
        let text = std::fs::read_to_string(scenario_dir().join(name)).unwrap();
        assert!(text.starts_with('#'), "{name} has no header comment");
        // Shortened: the first 3 s.
        let s = load(name, &["simulation.duration=3"]);
        let r = run(&s);
        assert!(r.trajectory.len() > 100, "{name}");
        // The resolved scenario prints and reads back to the same thing.
        let again = Scenario::parse(&s.to_toml(), name, &[]).unwrap();
        assert_eq!(again.spec, s.spec, "{name}");
    }
    let orders: Vec<usize> = names
        .iter()
        .map(|n| load(n, &[]).spec.plant.initial_state.len())
        .collect();
    assert!(
        orders.iter().filter(|&&n| n >= 3).count() >= 2,
        "{orders:?}"
    );
}

#[test]
fn the_paper_files_reproduce_the_built_in_cases() {
    for (file, case) in [
        ("paper-proposed.toml", PaperCase::Proposed),
        ("paper-proposed-ts3.toml", PaperCase::ProposedTs3),
        ("paper-qiu.toml", PaperCase::Qiu),
    ] {
        let s = load(file, &["simulation.duration=5"]);
        let from_file = run(&s);
        let mut settings = paper::default_settings();
        settings.t_end = 5.0;
        let built_in = paper::run(case, &settings).unwrap();
        // ξ̇_d = cos t comes from differentiating "sin(t)": equal to rounding. Qiu's sign
        // function makes its loop sensitive to rounding, so compare it on the plant state.
        let tol = if case == PaperCase::Qiu { 1e-6 } else { 1e-9 };
        for col in ["x1", "x2", "e"] {
            let d = max_difference(&from_file, &built_in, col);
            assert!(d < tol, "{file}: {col} differs by {d}");
        }
    }
    let ts15 = load("paper-proposed-ts15.toml", &[]);
    let proposed = load("paper-proposed.toml", &[]);
    assert_eq!(ts15.spec.controller, proposed.spec.controller);
}

#[test]
fn expression_plant_equals_the_built_in_manipulator_to_1e_9() {
    let expr = run(&load("one-link-expression.toml", &[]));
    let built_in = run(&load("paper-proposed.toml", &[]));
    assert_eq!(expr.trajectory.len(), 3001);
    for col in ["x1", "x2", "e", "mu", "u"] {
        let d = max_difference(&expr, &built_in, col);
        assert!(d < 1e-9, "{col} differs by {d}");
    }
}

#[test]
fn set_overrides_are_validated_like_the_file() {
    let s = load("paper-proposed.toml", &["controller.ts=3"]);
    assert_eq!(
        s.spec.controller,
        load("paper-proposed-ts3.toml", &[]).spec.controller
    );
    let s = load(
        "paper-proposed.toml",
        &[
            "simulation.integrator=dopri5",
            "simulation.rtol=1e-8",
            "simulation.dt=5e-5",
        ],
    );
    assert_eq!(s.spec.simulation.rtol, 1e-8);
    let err = Scenario::load(
        &scenario_dir().join("paper-proposed.toml"),
        &["controller.observer.p1=1.5".to_string()],
    )
    .unwrap_err();
    let ScenarioError::Invalid { problems, .. } = &err else {
        panic!("{err}")
    };
    assert_eq!(problems[0].key, "controller.observer.p1");
    assert!(err.to_string().contains("paper-proposed.toml"), "{err}");
}

#[test]
fn sampled_mode_converges_to_the_continuous_run() {
    let short = ["simulation.duration=2", "simulation.dt=1e-5"];
    let continuous = run(&load("paper-proposed.toml", &short));
    let mut last = f64::INFINITY;
    for rate in ["1000", "10000", "100000"] {
        let sampled = run(&load(
            "paper-proposed.toml",
            &[short[0], short[1], &format!("sampled.rate={rate}")],
        ));
        let d = max_difference(&sampled, &continuous, "x1");
        assert!(d < last, "rate {rate}: {d} vs {last}");
        last = d;
    }
    assert!(last < 1e-4, "{last}");
}

#[test]
fn parameters_give_the_trajectory_of_the_numbers_they_name_bit_for_bit() {
    let short = "simulation.duration=3";
    let named = run(&load("one-link-expression.toml", &[short]));
    let literal = run(&load(
        "one-link-expression.toml",
        &[
            short,
            "plant.f=\"-2*x2 - 10*sin(x1)\"",
            "disturbance.d=\"3*sin(2*pi*t)\"",
            // Parameters no expression reads are refused: they would change nothing.
            "parameters=",
        ],
    ));
    for col in ["x1", "x2", "e", "mu", "u"] {
        assert_eq!(max_difference(&named, &literal, col), 0.0, "{col}");
    }
    // Overriding a parameter changes the run as the number would.
    let louder = run(&load(
        "one-link-expression.toml",
        &[short, "parameters.amp=4"],
    ));
    let literal = run(&load(
        "one-link-expression.toml",
        &[
            short,
            "disturbance.d=4*sin(2*pi*t)",
            "parameters.amp=",
            "parameters.freq=",
        ],
    ));
    assert!(max_difference(&louder, &named, "u") > 1e-3);
    assert_eq!(max_difference(&louder, &literal, "u"), 0.0);
}

#[test]
fn an_indexed_set_changes_one_element() {
    let s = load("third-order-chain.toml", &["plant.initial_state.1=0.25"]);
    let file = load("third-order-chain.toml", &[]);
    let (a, b) = (&s.spec.plant.initial_state, &file.spec.plant.initial_state);
    assert_eq!((a[0], a[1], a[2]), (b[0], 0.25, b[2]));
    let err = Scenario::load(
        &scenario_dir().join("third-order-chain.toml"),
        &["plant.initial_state.3=1".to_string()],
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("has 3 elements, so index 3"),
        "{err}"
    );
}

/// Without `dt` or `record_interval`, a sampled run takes ones that fit its period; one noise
/// level stands for every state; the hint in `third-order-sampled.toml` works as written.
#[test]
fn sampling_chooses_the_steps_it_can() {
    let sim = |sets: &[&str]| load("paper-proposed.toml", sets).spec.simulation;
    let unset = ["simulation.dt=", "simulation.record_interval="];
    // 50 Hz: the record interval becomes the period, the step stays.
    let s = sim(&[unset[0], unset[1], "sampled.rate=50"]);
    assert_eq!((s.dt, s.record_interval), (1e-4, 0.02));
    // 300 Hz: the step becomes the largest up to 1e-4 that divides 1/300; 0.01 fits.
    let s = sim(&[unset[0], unset[1], "sampled.rate=300"]);
    assert_eq!(s.dt, (1.0 / 300.0) / 34.0);
    assert_eq!(s.record_interval, 0.01);
    // 1 kHz: both keep their defaults exactly, so a rate that fits keeps its results.
    let s = sim(&[unset[0], unset[1], "sampled.rate=1000"]);
    assert_eq!((s.dt, s.record_interval), (1e-4, 0.01));
    // Without [sampled] nothing changes.
    let s = sim(&unset);
    assert_eq!((s.dt, s.record_interval), (1e-4, 0.01));
    // One noise level for every state.
    let s = load(
        "paper-proposed.toml",
        &["sampled.rate=1000", "sampled.noise_std=1e-3"],
    );
    assert_eq!(s.spec.sampled.unwrap().noise_std, [1e-3, 1e-3]);
    // The file's hint: the continuous design at 100 kHz.
    let hint = load(
        "third-order-sampled.toml",
        &[
            "sampled.rate=1e5",
            "sampled.noise_std=[]",
            "simulation.duration=0.5",
        ],
    );
    assert_eq!(hint.spec.simulation.dt, 1e-5);
    run(&hint);
    // A rate whose step does not divide the duration (103.4 Hz: dt = 1/(103.4 · 97)) runs:
    // a sampled run ends at its last sample, so only 1/rate must hold whole steps.
    let odd = load(
        "paper-proposed.toml",
        &["sampled.rate=103.4", "simulation.duration=2"],
    );
    assert_eq!(odd.spec.simulation.dt, (1.0 / 103.4) / 97.0);
    run(&odd);
    // 30 Hz builds too (the run may leave its funnel: the filters are marginal that slow).
    load(
        "paper-proposed.toml",
        &[unset[0], unset[1], "sampled.rate=30"],
    )
    .build()
    .unwrap();
}

/// A sampled run warns where a bandwidth of the law's own dynamics is fast for its period.
#[test]
fn a_filter_too_fast_for_the_rate_is_warned_of_and_only_then() {
    assert!(load("third-order-sampled.toml", &[]).warnings().is_empty());
    assert!(
        load("paper-proposed.toml", &[]).warnings().is_empty(),
        "continuous"
    );
    let w = load(
        "paper-proposed.toml",
        &["sampled.rate=50", "simulation.record_interval="],
    )
    .warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("controller.tau[0] = 20 at sampled.rate = 50"),
        "{w:?}"
    );
    let w = load("paper-proposed.toml", &["sampled.rate=200"]).warnings();
    assert!(w.is_empty(), "20 × 1/200 = 0.1: {w:?}");
}
