//! `ppctl tune` end to end: what it writes, that it repeats and resumes, that a constraint is
//! never met by a run that left its funnel, and that bad input is refused before any run.

use crate::common::{ppctl, scenarios, temp_dir, text};
use std::path::{Path, PathBuf};

/// A tune file in `dir` over the third-order chain, shortened to `duration` seconds.
fn write_tune(dir: &Path, body: &str) -> PathBuf {
    let text = format!(
        "scenario = {:?}\n{body}\n",
        scenarios()
            .join("third-order-chain.toml")
            .display()
            .to_string()
    );
    let path = dir.join("tune.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const GAINS: &str = "[tune]\nseed = 3\nbudget = 16\nobjective = { iae = 1.0 }\n\
    [tune.parameters]\n\"controller.k\" = { min = 0.5, max = 20.0, scale = \"log\" }\n\
    [tune.constraints]\npeak_abs_u = { max = 20.0 }\n";

fn tune(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let args = [
        "tune",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--set",
        "simulation.duration=2",
    ];
    ppctl(&[&args[..], extra].concat())
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn a_tuning_writes_a_best_scenario_that_runs_unchanged() {
    let dir = temp_dir("tune", "best");
    let file = write_tune(&dir, GAINS);
    let out = dir.join("out");
    let o = tune(&file, &out, &["--threads", "2"]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "best.toml",
        "evaluations.csv",
        "evaluations.parquet",
        "summary.json",
        "summary.md",
        "best/metrics.json",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    let csv = read(&out.join("evaluations.csv"));
    assert_eq!(csv.lines().count(), 17, "the budget, exactly, and a header");
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["evaluations"], 16);
    assert_eq!(summary["feasible_found"], true);
    // The best is the feasible row with the smallest objective.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let best = rows
        .iter()
        .filter(|r| r[col("feasible")] == "true")
        .min_by(|a, b| {
            let j = |r: &Vec<&str>| r[col("objective")].parse::<f64>().unwrap();
            j(a).total_cmp(&j(b))
        })
        .unwrap();
    assert_eq!(best[0], summary["best"].to_string());
    let objective: f64 = best[col("objective")].parse().unwrap();
    assert_eq!(summary["objective"].as_f64(), Some(objective));
    // `ppctl run best.toml` is the tuned run: its IAE is the best objective.
    let again = dir.join("again");
    let r = ppctl(&[
        "run",
        out.join("best.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(r.status.success(), "{}", text(&r));
    let m: serde_json::Value = serde_json::from_str(&read(&again.join("metrics.json"))).unwrap();
    assert_eq!(m["iae"].as_f64(), Some(objective));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_tuning_repeats_for_any_thread_count_and_resumes_to_the_same_result() {
    let dir = temp_dir("tune", "repeat");
    let file = write_tune(&dir, GAINS);
    let (one, two) = (dir.join("one"), dir.join("two"));
    assert!(tune(&file, &one, &["--threads", "1"]).status.success());
    assert!(tune(&file, &two, &["--threads", "2"]).status.success());
    for f in ["evaluations.csv", "summary.json", "best.toml"] {
        assert_eq!(read(&one.join(f)), read(&two.join(f)), "{f}");
    }
    // As if killed after five evaluations, the sixth cut short mid-line.
    let journal = read(&two.join("evaluations.jsonl"));
    let lines: Vec<&str> = journal.lines().collect();
    let cut = format!("{}\n{}", lines[..5].join("\n"), &lines[5][..20]);
    std::fs::write(two.join("evaluations.jsonl"), cut).unwrap();
    for f in ["evaluations.csv", "summary.json", "summary.md", "best.toml"] {
        std::fs::remove_file(two.join(f)).unwrap();
    }
    let again = tune(&file, &two, &[]);
    assert_eq!(
        again.status.code(),
        Some(2),
        "without --resume: {}",
        text(&again)
    );
    let resumed = tune(&file, &two, &["--resume"]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert!(
        text(&resumed).contains("(5 evaluated before)"),
        "{}",
        text(&resumed)
    );
    for f in ["evaluations.csv", "summary.json", "best.toml"] {
        assert_eq!(
            read(&one.join(f)),
            read(&two.join(f)),
            "{f} after the resume"
        );
    }
    // Another tuning into the same folder is refused.
    let other = tune(&file, &two, &["--resume", "--budget", "20"]);
    assert_eq!(other.status.code(), Some(2), "{}", text(&other));
    assert!(
        text(&other).contains("holds another search"),
        "{}",
        text(&other)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_run_that_left_its_funnel_meets_the_constraints() {
    let dir = temp_dir("tune", "left");
    // Command filters down to τ = 1: slow ones leave the funnel (studies/third-order-filters).
    let file = write_tune(
        &dir,
        "[tune]\nseed = 2\nbudget = 24\n[tune.parameters]\n\
         \"controller.tau\" = { min = 1.0, max = 50.0, scale = \"log\" }\n",
    );
    let out = dir.join("out");
    let o = tune(&file, &out, &["--set", "simulation.duration=8"]);
    let csv = read(&out.join("evaluations.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut left = 0;
    for line in csv.lines().skip(1) {
        let r: Vec<&str> = line.split(',').collect();
        if r[col("outcome")] != "kept" {
            left += 1;
            assert_eq!(r[col("feasible")], "false", "{line}");
            let margin: f64 = r[col("margin.funnel_kept")].parse().unwrap();
            assert!(margin <= 0.0, "{line}");
        }
    }
    assert!(
        left > 0,
        "the box holds gains that leave the funnel: {}",
        text(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn infeasible_everywhere_exits_1_with_the_least_violating_candidate() {
    let dir = temp_dir("tune", "infeasible");
    let file = write_tune(
        &dir,
        "[tune]\nbudget = 8\n[tune.parameters]\n\"controller.k\" = { min = 0.5, max = 5.0 }\n\
         [tune.constraints]\npeak_abs_u = { max = 1e-9 }\n",
    );
    let out = dir.join("out");
    let o = tune(&file, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("no candidate met every constraint"),
        "{}",
        text(&o)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["feasible_found"], false);
    assert!(summary["violation"].as_f64().unwrap() > 0.0);
    assert!(out.join("best.toml").is_file());
    assert!(read(&out.join("summary.md")).contains("No candidate met every constraint"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_tune_files_exit_2_naming_the_key_before_any_run() {
    let dir = temp_dir("tune", "bad");
    let cases: [(&str, &[&str]); 10] = [
        (
            "[tune.parameters]\n\"controller.kk\" = { min = 1.0, max = 2.0 }\n",
            &["controller.kk", "did you mean `controller.k`"],
        ),
        (
            "[tune.parameters]\n\"controller.ts\" = { min = 3.0, max = 2.0 }\n",
            &["controller.ts", "min < max"],
        ),
        (
            "[tune.parameters]\n\"controller.ts\" = { min = 0.0, max = 2.0, scale = \"log\" }\n",
            &["controller.ts", "log scale needs min > 0"],
        ),
        (
            "[tune]\nobjective = { iea = 1.0 }\n[tune.parameters]\n\"controller.ts\" = { min = 1.0, max = 2.0 }\n",
            &["tune.objective.iea", "is not a metric"],
        ),
        (
            "[tune.parameters]\n\"controller.kind\" = { min = 1.0, max = 2.0 }\n",
            &["controller.kind", "is not a number"],
        ),
        (
            "[tune.parameters]\n\"controller.ts\" = { min = 1.0, max = 2.0 }\n[tune.constraints]\npeak_u = { max = 1.0 }\n",
            &["tune.constraints.peak_u", "is not a metric"],
        ),
        (
            // A bound the key does not allow: t_s must be > 0.
            "[tune.parameters]\n\"controller.ts\" = { min = -1.0, max = 2.0 }\n",
            &["controller.ts"],
        ),
        (
            "[tune]\nstart = \"middle\"\n[tune.parameters]\n\"controller.ts\" = { min = 1.0, max = 2.0 }\n",
            &["tune.start", "\"centre\""],
        ),
        (
            "[tune]\nstart = { \"controller.tau\" = 3.0 }\n[tune.parameters]\n\"controller.ts\" = { min = 1.0, max = 2.0 }\n",
            &["tune.start.\"controller.tau\"", "of a searched key"],
        ),
        (
            "[tune]\nstep = 0\n[tune.parameters]\n\"controller.ts\" = { min = 1.0, max = 2.0 }\n",
            &["tune.step", "(0, 1]"],
        ),
    ];
    for (body, expected) in cases {
        let file = write_tune(&dir, body);
        let out = dir.join("out");
        let o = tune(&file, &out, &[]);
        let msg = text(&o);
        assert_eq!(o.status.code(), Some(2), "{body}: {msg}");
        for e in expected {
            assert!(msg.contains(e), "{body}: wants {e:?} in {msg}");
        }
        assert!(
            !out.join("evaluations.jsonl").exists(),
            "{body}: nothing ran"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A falsify file in `dir` over the paper's case, varying `vary`.
fn write_falsify(dir: &Path, vary: &str) -> PathBuf {
    let text = format!(
        "scenario = {:?}\n[falsify]\nseed = 1\nbudget = 8\n[falsify.vary]\n{vary}\n",
        scenarios()
            .join("paper-proposed.toml")
            .display()
            .to_string()
    );
    let path = dir.join("falsify.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn falsify(file: &Path, out: &Path) -> std::process::Output {
    ppctl(&[
        "falsify",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ])
}

#[test]
fn falsify_finds_a_violation_in_a_box_that_holds_one_and_worst_toml_repeats_it() {
    let dir = temp_dir("falsify", "found");
    // Sampled at 30–60 Hz the paper's filters are marginal: the funnel is left near 13–15 s.
    let file = write_falsify(&dir, "\"sampled.rate\" = { min = 30.0, max = 60.0 }");
    let out = dir.join("out");
    let o = falsify(&file, &out);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("found a violation: stopped at t = "),
        "{}",
        text(&o)
    );
    let s: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert!(s["objective"].as_f64().unwrap() <= 0.0, "{s}");
    let ended = s["verdict"]["ended_at"].as_f64().unwrap();
    // worst.toml runs unchanged and stops at the same instant.
    let again = dir.join("again");
    let r = ppctl(&[
        "run",
        out.join("worst.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(r.status.code(), Some(1), "{}", text(&r));
    let m: serde_json::Value = serde_json::from_str(&read(&again.join("metrics.json"))).unwrap();
    assert_eq!(m["outcome"], "stopped");
    assert_eq!(m["ended_at"].as_f64(), Some(ended));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn falsify_reports_the_smallest_distance_where_it_finds_no_violation() {
    let dir = temp_dir("falsify", "none");
    // ±5% of the arm's mass: the robustness study keeps the funnel over ±25%.
    let file = write_falsify(&dir, "\"plant.mass\" = { min = 0.95, max = 1.05 }");
    let out = dir.join("out");
    let o = falsify(&file, &out);
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(s["outcome"], "kept");
    let d = s["objective"].as_f64().unwrap();
    assert!(
        d > 0.0,
        "the smallest distance seen, {d}, is inside the funnel"
    );
    assert!(s["values"]["plant.mass"].as_f64().is_some());
    // A grid over the same box finds no violation either.
    for mass in [0.95, 0.975, 1.0, 1.025, 1.05] {
        let r = ppctl(&[
            "run",
            scenarios().join("paper-proposed.toml").to_str().unwrap(),
            "--out",
            dir.join(format!("grid-{mass}")).to_str().unwrap(),
            "--no-plots",
            "--set",
            &format!("plant.mass={mass}"),
        ]);
        assert!(r.status.success(), "mass {mass}: {}", text(&r));
    }
    // A key of another table is refused as for a tuning: objective is not one of [falsify].
    std::fs::write(
        &file,
        read(&file).replace("[falsify]\n", "[falsify]\nobjective = { iae = 1.0 }\n"),
    )
    .unwrap();
    let bad = falsify(&file, &dir.join("bad"));
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad));
    assert!(text(&bad).contains("falsify.objective"), "{}", text(&bad));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_robust_tuning_runs_every_candidate_on_the_studys_samples() {
    let dir = temp_dir("tune", "study");
    let study = format!(
        "scenario = {:?}\n[study]\nseed = 2\nruns = 3\n\
         set = [\"simulation.duration=2\"]\n\
         [study.vary]\n\"actuator.right\" = {{ uniform = [0.3, 0.7] }}\n",
        scenarios()
            .join("third-order-chain.toml")
            .display()
            .to_string()
    );
    std::fs::write(dir.join("study.toml"), study).unwrap();
    let file = dir.join("tune.toml");
    std::fs::write(
        &file,
        "study = \"study.toml\"\n[tune]\nbudget = 6\naggregate = \"worst\"\n\
         [tune.parameters]\n\"controller.k.0\" = { min = 0.5, max = 20.0, scale = \"log\" }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = ppctl(&[
        "tune",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(s["study"]["aggregate"], "worst");
    assert_eq!(s["study"]["samples"]["runs"], 3);
    let csv = read(&out.join("evaluations.csv"));
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .contains(",samples,samples_kept,worst_run,"));
    assert!(read(&out.join("summary.md")).contains("every candidate on the same 3 samples"));
    // best.toml is the nominal scenario with the tuned gain, and runs unchanged.
    let best = read(&out.join("best.toml"));
    assert!(best.contains("over 3 samples of"), "{best}");
    let r = ppctl(&[
        "run",
        out.join("best.toml").to_str().unwrap(),
        "--out",
        dir.join("again").to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(r.status.success(), "{}", text(&r));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The finding, on the shipped flexible-joint arm: the proposed law's defaults stop
/// within 2 s; `ppctl tune SCENARIO` with its defaults finds gains that keep the funnel, says
/// them with their IAE and peak |u|, and `best.toml` runs kept.
#[test]
fn a_scenario_is_tuned_as_it_stands_to_a_design_that_keeps_its_funnel() {
    let dir = temp_dir("tune", "scenario");
    let scenario = scenarios().join("../benchmarks/flexible-joint.toml");
    let scenario = scenario.to_str().unwrap();
    let defaults = ppctl(&["check", scenario]);
    assert!(defaults.status.success(), "{}", text(&defaults));
    let as_is = dir.join("as-is");
    let o = ppctl(&[
        "run",
        scenario,
        "--out",
        as_is.to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.status.code(), Some(1), "the defaults stop: {}", text(&o));
    assert!(text(&o).contains("stopped at t = 0.925 s"), "{}", text(&o));
    assert!(
        text(&o).contains(&format!(
            "hint: `ppctl tune {scenario}` searches the proposed law's"
        )),
        "{}",
        text(&o)
    );

    let out = dir.join("tuned");
    let o = ppctl(&[
        "tune",
        scenario,
        "--budget",
        "60",
        "--seed",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let said = text(&o);
    assert!(o.status.success(), "{said}");
    assert!(said.contains("9 dimensions, budget 60"), "{said}");
    for key in [
        "controller.k.3",
        "controller.tau.2",
        "controller.observer.c1",
    ] {
        assert!(said.contains(&format!("  {key} = ")), "{said}");
    }
    assert!(
        said.contains("iae = ") && said.contains("peak |u| = "),
        "{said}"
    );
    let best = out.join("best.toml");
    assert!(
        said.contains(&format!("run it: ppctl run {}", best.display())),
        "{said}"
    );
    // The first candidate is the scenario as written, which stops.
    let table = read(&out.join("evaluations.csv"));
    let first = table.lines().nth(1).unwrap();
    assert!(first.contains("stopped"), "{first}");
    let run = dir.join("best");
    let o = ppctl(&[
        "run",
        best.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains(": kept"), "{}", text(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    let peak = summary["metrics"]["peak_abs_u"].as_f64().unwrap();
    assert!(
        peak < 2000.0,
        "a design a user would deploy: peak |u| = {peak}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `[tune] start`: the scenario's values by default, the box's centre, or values given; the
/// first evaluation is that point.
#[test]
fn a_tuning_starts_where_it_is_told() {
    let dir = temp_dir("tune", "start");
    let first = |start: &str| -> Vec<String> {
        let body = format!(
            "[tune]\nseed = 3\nbudget = 4\n{start}\n[tune.parameters]\n\
             \"controller.k\" = {{ min = 0.5, max = 20.0, scale = \"log\" }}\n"
        );
        let file = write_tune(&dir, &body);
        let out = dir.join(format!("out{}", start.len()));
        let o = tune(&file, &out, &[]);
        assert!(
            o.status.code().is_some_and(|c| c <= 1),
            "{start}: {}",
            text(&o)
        );
        let table = read(&out.join("evaluations.csv"));
        let row: Vec<String> = table
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(String::from)
            .collect();
        row[1..4].to_vec()
    };
    // The third-order chain's own k = [2.0, 2.0, 2.0], as the scenario writes them.
    let scenario = read(&scenarios().join("third-order-chain.toml"));
    let own = first("");
    assert!(scenario.contains(&format!("k = [{}", own[0])), "{own:?}");
    assert_eq!(first("start = \"scenario\""), own);
    // The centre of a log box [0.5, 20] is its geometric mean, √10.
    let centre = first("start = \"centre\"");
    for v in &centre {
        let v: f64 = v.parse().unwrap();
        assert!((v - 10f64.sqrt()).abs() < 1e-9, "{centre:?}");
    }
    // Given values, exactly as given (not their image through the box's log map and back).
    let given = first("start = { \"controller.k\" = [1.0, 4.0, 8.0] }");
    assert_eq!(given, ["1", "4", "8"]);
    let _ = std::fs::remove_dir_all(&dir);
}
