//! Tuning and falsification over a study at the library level: every candidate on the same
//! samples, scored as the study scores its runs; a falsification's box from the study's axes.

use ppctl_lab::scenario::ScenarioError;
use ppctl_lab::study::{envelope_grid, run_point};
use ppctl_lab::tune::{evaluate, Aggregate, Mode, Scale, Tune};
use ppctl_sim::closed_loop::Outcome;
use std::path::{Path, PathBuf};

fn scenarios() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios")).to_path_buf()
}

/// A study of the paper's case in a temporary folder (2 s, dt = 1e-3), and a search file over
/// it with `body`.
fn search(mode: Mode, name: &str, vary: &str, body: &str) -> Result<Tune, ScenarioError> {
    let dir = std::env::temp_dir().join(format!("ppctl-lab-tune-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study = format!(
        "scenario = {:?}\n\
         [controllers.proposed]\nkind = \"proposed\"\n\
         [controllers.pid]\nkind = \"pid\"\n\
         [study]\nseed = 7\nruns = 3\n\
         set = [\"simulation.duration=2.0\", \"simulation.dt=1e-3\"]\n\
         [study.vary]\n\"controller\" = {{ grid = [\"proposed\", \"pid\"] }}\n{vary}\n",
        scenarios()
            .join("paper-proposed.toml")
            .display()
            .to_string()
    );
    std::fs::write(dir.join("study.toml"), study).unwrap();
    let text = format!("study = \"study.toml\"\n{body}\n");
    let t = Tune::parse(mode, &text, "search.toml", &dir, &[], None);
    let _ = std::fs::remove_dir_all(&dir);
    t
}

fn problems(e: ScenarioError) -> String {
    match e {
        ScenarioError::Invalid { problems, .. } => problems
            .iter()
            .map(|p| format!("{} {}: {}", p.key, p.value, p.message))
            .collect::<Vec<_>>()
            .join("\n"),
        other => panic!("not a key problem: {other}"),
    }
}

const MASS: &str = "\"plant.mass\" = { uniform = [0.8, 1.2] }";

#[test]
fn a_candidate_over_a_study_runs_its_samples_as_the_study_runs_them() {
    let t = search(
        Mode::Tune,
        "samples",
        MASS,
        "[tune]\ncontroller = \"pid\"\naggregate = \"mean\"\n\
         [tune.parameters]\n\"controller.kp\" = { min = 1.0, max = 50.0 }\n",
    )
    .unwrap();
    let samples = t.samples.as_ref().unwrap();
    assert_eq!(samples.points.len(), 3, "the pid runs of the study");
    assert_eq!(samples.aggregate, Aggregate::Mean);
    let point = [0.3];
    let e = evaluate(&t, &point);
    // The same study with the candidate's value set: its pid runs, by `ppctl study`'s code.
    let study = samples.study.with_sets(&t.sets_of(&point)).unwrap();
    let grid = envelope_grid(&samples.study).unwrap();
    let iae: Vec<f64> = samples
        .points
        .iter()
        .map(|p| run_point(&study, p, &grid).metrics.unwrap().iae)
        .collect();
    assert_eq!(iae.len(), 3);
    let mean = iae.iter().sum::<f64>() / 3.0;
    assert!(
        (e.objective.unwrap() - mean).abs() <= 1e-12 * mean,
        "{:?} against the study's {mean}",
        e.objective
    );
    let runs = e.samples.unwrap();
    assert_eq!(runs.runs, 3);
    // And again: the same samples for every evaluation (common random numbers).
    assert_eq!(evaluate(&t, &point), e);
    let other = evaluate(&t, &[0.9]);
    assert_ne!(other.objective, e.objective);
    assert_eq!(other.samples.unwrap().runs, 3);
}

#[test]
fn samples_limits_the_runs_and_a_kept_count_never_exceeds_them() {
    let t = search(
        Mode::Tune,
        "limit",
        MASS,
        "[tune]\ncontroller = \"proposed\"\nsamples = 2\naggregate = { cvar = 0.5 }\n\
         [tune.parameters]\n\"controller.k.0\" = { min = 1.0, max = 10.0 }\n",
    )
    .unwrap();
    let s = t.samples.as_ref().unwrap();
    assert_eq!(s.points.len(), 2);
    assert_eq!(s.aggregate, Aggregate::Cvar(0.5));
    let e = evaluate(&t, &[0.5]);
    let runs = e.samples.unwrap();
    assert!(runs.kept <= runs.runs && runs.runs == 2);
    assert_eq!(e.feasible, runs.kept == 2);
}

#[test]
fn a_search_over_a_study_is_refused_with_the_key_named() {
    let cases: [(Mode, &str, &str, &[&str]); 6] = [
        (
            Mode::Tune,
            MASS,
            "[tune.parameters]\n\"controller.ts\" = { min = 5.0, max = 20.0 }\n",
            &["tune.controller", "\"proposed\", \"pid\""],
        ),
        (
            Mode::Tune,
            MASS,
            "[tune]\ncontroller = \"qiu\"\n[tune.parameters]\n\"controller.ts\" = { min = 5.0, max = 20.0 }\n",
            &["tune.controller", "\"qiu\""],
        ),
        (
            Mode::Tune,
            MASS,
            "[tune]\ncontroller = \"pid\"\n[tune.parameters]\n\"plant.mass\" = { min = 0.5, max = 2.0 }\n",
            &["plant.mass", "is an axis of the study"],
        ),
        (
            Mode::Tune,
            MASS,
            "[tune]\ncontroller = \"pid\"\naggregate = { cvar = 1.5 }\n[tune.parameters]\n\"controller.kp\" = { min = 1.0, max = 5.0 }\n",
            &["tune.aggregate", "0 < α <= 1"],
        ),
        (
            Mode::Tune,
            MASS,
            "[tune]\ncontroller = \"pid\"\nsamples = 0\n[tune.parameters]\n\"controller.kp\" = { min = 1.0, max = 5.0 }\n",
            &["tune.samples", ">= 1"],
        ),
        (
            Mode::Falsify,
            "\"plant.length\" = { normal = [1.0, 0.1] }",
            "[falsify]\ncontroller = \"pid\"\n",
            &["study.vary.\"plant.length\"", "no bounded interval"],
        ),
    ];
    for (mode, vary, body, wanted) in cases {
        let msg = problems(search(mode, "bad", vary, body).unwrap_err());
        for w in wanted {
            assert!(msg.contains(w), "{body}: wants {w:?} in {msg}");
        }
    }
    // Without a study, the study's keys are refused.
    let dir = scenarios();
    let e = Tune::parse(
        Mode::Tune,
        "scenario = \"paper-proposed.toml\"\n[tune]\naggregate = \"worst\"\n\
         [tune.parameters]\n\"controller.ts\" = { min = 5.0, max = 20.0 }\n",
        "search.toml",
        &dir,
        &[],
        None,
    )
    .unwrap_err();
    assert!(problems(e).contains("tune.aggregate"));
}

#[test]
fn a_falsification_over_a_study_searches_the_supports_of_its_axes() {
    let t = search(
        Mode::Falsify,
        "box",
        "\"plant.mass\" = { uniform = [0.8, 1.2] }\n\
         \"plant.length\" = { log_uniform = [0.5, 2.0] }\n\
         \"plant.inertia\" = { grid = [0.9, 1.0, 1.3] }\n\
         \"plant.damping\" = { grid = [2.0] }\n\
         \"plant.initial_state.0\" = { normal = [4.8, 0.1] }",
        "[falsify]\ncontroller = \"pid\"\n\
         [falsify.vary]\n\"plant.initial_state.0\" = { min = 4.5, max = 5.1 }\n\
         \"plant.mass\" = { min = 0.9, max = 1.1 }\n",
    )
    .unwrap_or_else(|e| panic!("{}", problems(e)));
    let boxes: Vec<(&str, f64, f64, Scale)> = t
        .dimensions
        .iter()
        .map(|d| (d.key.as_str(), d.min, d.max, d.scale))
        .collect();
    assert_eq!(
        boxes,
        [
            ("plant.inertia", 0.9, 1.3, Scale::Linear),
            ("plant.length", 0.5, 2.0, Scale::Log),
            ("plant.initial_state.0", 4.5, 5.1, Scale::Linear),
            ("plant.mass", 0.9, 1.1, Scale::Linear),
        ],
        "the supports, a one-value grid left out, [falsify.vary] over the axes"
    );
    assert!(t.samples.is_none());
    assert_eq!(t.starts, 4);
    // The controller searched is the study's pid, over the nominal slope.
    let c = t.base["controller"].as_table().unwrap();
    assert_eq!(c["kind"].as_str(), Some("pid"));
    assert!(c.contains_key("slope"));
    let e = evaluate(&t, &[0.5, 0.5, 0.5, 0.5]);
    assert!(e.outcome().is_some_and(|o| o != Outcome::Failed), "{e:?}");
}

#[test]
fn a_search_files_set_overrides_every_candidates_scenario_before_the_command_lines() {
    let dir = scenarios();
    let parse = |body: &str, cli: &[String]| {
        Tune::parse(
            Mode::Falsify,
            &format!("scenario = \"paper-proposed.toml\"\n[falsify]\n{body}\n[falsify.vary]\n\"plant.mass\" = {{ min = 0.9, max = 1.1 }}\n"),
            "search.toml",
            &dir,
            cli,
            None,
        )
    };
    let t = parse(
        "set = [\"sampled.rate=200\", \"simulation.duration=3\"]",
        &[],
    )
    .unwrap();
    let s = t.scenario(&[0.5]).unwrap();
    assert_eq!(s.spec.simulation.duration, 3.0);
    assert!(
        t.base.contains_key("sampled"),
        "the rate made it a sampled-data run"
    );
    // The command line's --set comes after the file's.
    let t = parse(
        "set = [\"simulation.duration=3\"]",
        &["simulation.duration=2".to_string()],
    )
    .unwrap();
    assert_eq!(t.scenario(&[0.5]).unwrap().spec.simulation.duration, 2.0);
    let bad = parse("set = \"simulation.duration=3\"", &[]).unwrap_err();
    assert!(problems(bad).contains("falsify.set"));
}

#[test]
fn a_falsification_varies_the_plants_dead_zone_never_the_slope_the_controller_assumes() {
    let t = Tune::parse(
        Mode::Falsify,
        "scenario = \"paper-proposed.toml\"\n[falsify.vary]\n\"actuator.slope\" = { min = 3.75, max = 6.25 }\n",
        "search.toml",
        &scenarios(),
        &[],
        None,
    )
    .unwrap();
    for u in [0.0, 1.0] {
        let s = t.scenario(&[u]).unwrap();
        assert_eq!(s.spec.actuator.slope(), Some(3.75 + u * 2.5));
        assert_eq!(
            s.spec.controller.slope, 5.0,
            "the nominal slope, at u = {u}"
        );
    }
}
