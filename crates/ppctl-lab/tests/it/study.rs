//! Study files end to end at the library level: reading and checking them, the scenario of
//! each run, and a run reduced to its record.

use ppctl_lab::scenario::ScenarioError;
use ppctl_lab::study::{run_point, Envelope, Study};
use ppctl_sim::closed_loop::Outcome;
use std::path::Path;

fn scenarios() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"))
}

/// A study of the paper's proposed case, 2 s long, at dt = 1e-3.
fn study(vary: &str, extra: &str) -> Result<Study, ScenarioError> {
    let text = format!(
        "scenario = \"paper-proposed.toml\"\n{extra}\n[study]\nseed = 7\nruns = 3\n[study.vary]\n{vary}\n"
    );
    Study::parse(
        &text,
        "test-study.toml",
        scenarios(),
        &[
            "simulation.duration=2.0".into(),
            "simulation.dt=1e-3".into(),
        ],
    )
}

fn problems(e: ScenarioError) -> Vec<(String, String)> {
    match e {
        ScenarioError::Invalid { problems, .. } => {
            problems.into_iter().map(|p| (p.key, p.message)).collect()
        }
        other => panic!("not a key problem: {other}"),
    }
}

#[test]
fn every_run_gets_its_values_and_runs_to_a_record() {
    let s = study(
        "\"controller.ts\" = { grid = [3.0, 15.0] }\n\"plant.mass\" = { uniform = [0.9, 1.1] }",
        "",
    )
    .unwrap();
    assert_eq!(s.design.total(), 6);
    let grid = Envelope::new(0.0, 2.0, 21);
    let mut env = grid.clone();
    for i in 0..s.design.total() {
        let point = s.design.point(i);
        let (scenario, _) = s.scenario(&point).unwrap();
        let ts = point.values[0].as_float().unwrap();
        let mass = point.values[1].as_float().unwrap();
        assert_eq!(scenario.spec.controller.ts, ts);
        assert!((0.9..1.1).contains(&mass));
        let r = run_point(&s, &point, &grid);
        assert_eq!(r.outcome, Some(Outcome::Kept), "{:?}", r.reason);
        assert!(r.metrics.is_some() && r.steps == 2000);
        assert_eq!(r.e_on_grid.len(), 21);
        assert!(r.e_on_grid.iter().all(|e| e.is_finite()));
        env.add(&r.e_on_grid);
    }
    assert_eq!(env.runs, 6);
    // Run 4 is cell 1 (t_s = 15), sample 1: the same mass as run 1.
    assert_eq!(s.design.point(4).values[1], s.design.point(1).values[1]);
    let replay = s.replay_sets(&s.design.point(4));
    assert!(
        replay.contains(&"controller.ts=15.0".to_string()),
        "{replay:?}"
    );
}

#[test]
fn a_controller_axis_swaps_whole_tables() {
    let s = study(
        "\"controller\" = { grid = [\"proposed\", \"qiu\"] }",
        "[controllers.proposed]\nkind = \"proposed\"\nts = 15.0\n[controllers.qiu]\nkind = \"qiu\"\nts = 10.0\n",
    )
    .unwrap();
    assert_eq!(s.design.total(), 6);
    let (qiu, _) = s.scenario(&s.design.point(3)).unwrap();
    assert_eq!(qiu.spec.controller.ts, 10.0);
    // An override of a controller key holds for every controller of the axis.
    let text = "scenario = \"paper-proposed.toml\"\n[controllers.proposed]\nkind = \"proposed\"\n[controllers.qiu]\nkind = \"qiu\"\n[study]\n[study.vary]\n\"controller\" = { grid = [\"proposed\", \"qiu\"] }\n";
    let s = Study::parse(text, "s.toml", scenarios(), &["controller.ts=12.0".into()]).unwrap();
    for i in 0..2 {
        let (sc, _) = s.scenario(&s.design.point(i)).unwrap();
        assert_eq!(sc.spec.controller.ts, 12.0, "run {i}");
        let replay = s.replay_sets(&s.design.point(i));
        assert!(replay[0].starts_with("controller={"), "{replay:?}");
        assert_eq!(replay[1], "controller.ts=12.0");
    }
    let r = run_point(&s, &s.design.point(3), &Envelope::new(0.0, 2.0, 5));
    assert!(
        r.outcome.is_some_and(Outcome::is_complete),
        "{:?}",
        r.reason
    );
}

/// A baseline that does not need the funnel runs on after leaving it: its run is complete but
/// not kept, and the record says when it left; the proposed method in the same sample keeps it.
#[test]
fn a_baseline_that_leaves_the_funnel_is_complete_but_not_kept() {
    let s = study(
        "\"controller\" = { grid = [\"proposed\", \"smc\"] }",
        "[controllers.proposed]\nkind = \"proposed\"\n[controllers.smc]\nkind = \"smc\"\n",
    )
    .unwrap();
    let grid = Envelope::new(0.0, 2.0, 5);
    let proposed = run_point(&s, &s.design.point(0), &grid);
    let smc = run_point(&s, &s.design.point(3), &grid);
    assert!(proposed.funnel_kept(), "{:?}", proposed.reason);
    assert_eq!(smc.outcome, Some(Outcome::Left), "{:?}", smc.reason);
    let left = smc
        .funnel_left_at
        .expect("sliding mode converges below the lower bound");
    assert!(left > 0.0 && left < 2.0, "{left}");
    assert!(!smc.funnel_kept());
}

#[test]
fn bad_studies_are_refused_naming_the_key() {
    let cases = [
        (
            "\"controller.tss\" = { grid = [3.0] }",
            "",
            "study.vary.\"controller.tss\"",
        ),
        (
            "\"simulation.integrator\" = { uniform = [0.0, 1.0] }",
            "",
            "study.vary.\"simulation.integrator\"",
        ),
        (
            "\"controller.ts\" = { grid = [] }",
            "",
            "study.vary.\"controller.ts\"",
        ),
        (
            "\"controller.ts\" = { normal = [3.0, -1.0] }",
            "",
            "study.vary.\"controller.ts\"",
        ),
        (
            "\"controller\" = { grid = [\"nope\"] }",
            "",
            "study.vary.\"controller\"",
        ),
        (
            "\"controller.ts\" = { grid = [-3.0] }",
            "",
            "study.vary.\"controller.ts\"",
        ),
    ];
    for (vary, extra, key) in cases {
        let err = study(vary, extra).unwrap_err();
        let found = problems(err);
        assert!(found.iter().any(|(k, _)| k == key), "{vary}: {found:?}");
    }
    // Keys of the study file itself.
    let text = "scenario = \"paper-proposed.toml\"\n[study]\nrun = 3\n";
    let err = Study::parse(text, "s.toml", scenarios(), &[]).unwrap_err();
    assert!(err.to_string().contains("unknown field `run`"), "{err}");
    let text = "scenario = \"missing.toml\"\n[study]\n";
    let err = Study::parse(text, "s.toml", scenarios(), &[]).unwrap_err();
    assert!(err.to_string().contains("scenario"), "{err}");
    let text = "scenario = \"paper-proposed.toml\"\n[study]\nruns = 0\n";
    assert!(Study::parse(text, "s.toml", scenarios(), &[]).is_err());
}

#[test]
fn a_value_that_breaks_one_run_is_a_row_not_a_failed_study() {
    // A normal around a valid t_s whose left tail goes below 0: the median is fine, so the
    // study is accepted; runs drawing t_s <= 0 are error rows.
    let s = study("\"controller.ts\" = { normal = [0.5, 2.0] }", "").unwrap();
    let grid = Envelope::new(0.0, 2.0, 5);
    let statuses: Vec<Option<Outcome>> = (0..3)
        .map(|i| run_point(&s, &s.design.point(i), &grid).outcome)
        .collect();
    let negative = (0..3)
        .filter(|&i| s.design.point(i).values[0].as_float().unwrap() <= 0.0)
        .count();
    assert_eq!(
        statuses.iter().filter(|st| st.is_none()).count(),
        negative,
        "{statuses:?}"
    );
}

#[test]
fn the_self_contained_form_gives_the_same_runs() {
    let s = study(
        "\"controller.ts\" = { grid = [3.0, 15.0] }\n\"plant.mass\" = { uniform = [0.9, 1.1] }",
        "",
    )
    .unwrap();
    let text = s.self_contained();
    let again = Study::parse(&text, "again.toml", Path::new("/nonexistent"), &[]).unwrap();
    assert_eq!(again.design, s.design);
    assert_eq!(again.sets, s.sets);
    let grid = Envelope::new(0.0, 2.0, 5);
    for i in [0, 5] {
        let (a, b) = (
            run_point(&s, &s.design.point(i), &grid),
            run_point(&again, &again.design.point(i), &grid),
        );
        assert_eq!(a, b);
    }
}

/// A study's controller axis with bare tables runs, run for run, what `ppctl compare` runs:
/// one function makes both tables, so every kind takes the scenario's `ts`, slope and funnel.
#[test]
fn bare_controller_tables_give_what_compare_gives() {
    // Every kind of the registry: the paper's plant (n = 2) fits them all.
    let kinds: Vec<&str> = ppctl_lab::scenario::controllers::KINDS
        .iter()
        .map(|k| k.name)
        .collect();
    let tables: String = kinds
        .iter()
        .map(|k| format!("[controllers.{k}]\nkind = \"{k}\"\n"))
        .collect();
    let grid = kinds
        .iter()
        .map(|k| format!("\"{k}\""))
        .collect::<Vec<_>>()
        .join(", ");
    let text = format!(
        "scenario = \"paper-proposed.toml\"\n{tables}[study]\nruns = 1\n[study.vary]\n\"controller\" = {{ grid = [{grid}] }}\n"
    );
    let s = Study::parse(&text, "s.toml", scenarios(), &[]).unwrap();
    let paper = std::fs::read_to_string(scenarios().join("paper-proposed.toml")).unwrap();
    let list: Vec<String> = kinds.iter().map(|k| k.to_string()).collect();
    let c = ppctl_lab::compare::Comparison::parse(&paper, "paper", Some(&list), &[]).unwrap();
    for i in 0..kinds.len() {
        let (study_run, _) = s.scenario(&s.design.point(i as u64)).unwrap();
        let compared = c.scenario(i).unwrap();
        // The scenario's [compare] section (its `tune`) is not part of a run: a comparison
        // takes it off the tree, a study's run carries it along unread.
        let mut run = study_run.spec.clone();
        run.compare = None;
        assert_eq!(run, compared.spec, "{}", kinds[i]);
    }
}

/// A study that draws the dead-zone's slope leaves the controller's at the nominal one.
#[test]
fn the_controller_keeps_the_nominal_slope_when_the_plant_is_drawn() {
    let s = study("\"actuator.slope\" = { uniform = [4.0, 6.0] }", "").unwrap();
    for i in 0..3 {
        let (sc, _) = s.scenario(&s.design.point(i)).unwrap();
        let drawn = match sc.spec.actuator {
            ppctl_lab::scenario::spec::Actuator::DeadZone { slope, .. } => slope,
            _ => unreachable!("the paper's dead-zone"),
        };
        assert_ne!(drawn, 5.0);
        assert_eq!(sc.spec.controller.slope, 5.0, "run {i}");
        let replay = s.replay_sets(&s.design.point(i));
        assert!(
            replay.contains(&"controller.slope=5.0".to_string()),
            "{replay:?}"
        );
        // The run's row records both: the plant's drawn slope and the controller's nominal.
        let r = run_point(&s, &s.design.point(i), &Envelope::new(0.0, 1.0, 3));
        assert_eq!(
            (r.plant_slope, r.controller_slope),
            (Some(drawn), Some(5.0))
        );
    }
}

/// An axis over a parameter no expression reads is refused before any run: it would vary
/// nothing.
#[test]
fn an_axis_over_a_parameter_nothing_reads_is_refused() {
    let text = "scenario = \"one-link-expression.toml\"\n[study]\nruns = 2\n[study.vary]\n\"parameters.muu\" = { uniform = [1.0, 2.0] }\n";
    let err = Study::parse(text, "s.toml", scenarios(), &[]).unwrap_err();
    let p = problems(err);
    assert!(
        p.iter().any(|(k, m)| k.contains("parameters.muu")
            && m.contains("parameters.muu = 1.5: is read by no expression")),
        "{p:?}"
    );
}
