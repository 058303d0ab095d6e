//! `ppctl compare` end to end: every controller on one scenario, the files it writes, a
//! controller that leaves the funnel reported as a result, and bad input refused with exit 2.

use std::path::{Path, PathBuf};

use crate::common::{csv_rows, ppctl, scenarios, text};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ppctl-compare-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every kind of the registry that fits a plant of order `n`, sorted: what compare runs by
/// default.
fn kinds_of_order(n: usize) -> Vec<&'static str> {
    let mut names: Vec<&str> = ppctl_lab::scenario::controllers::KINDS
        .iter()
        .filter(|k| k.fits(n))
        .map(|k| k.name)
        .collect();
    names.sort_unstable();
    names
}

#[test]
fn every_controller_runs_on_the_paper_case_and_each_gets_its_folder() {
    let out = scratch("all");
    let paper = scenarios().join("paper-proposed.toml");
    let o = ppctl(&[
        "compare",
        paper.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "simulation.duration=4",
        "--set",
        "simulation.dt=5e-4",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let names = kinds_of_order(2);
    let rows = csv_rows(&out.join("comparison.csv"));
    let mut listed: Vec<&str> = rows.iter().map(|r| r["controller"].as_str()).collect();
    listed.sort_unstable();
    assert_eq!(listed, names);
    // Best first: ranks ascend, every law that kept the funnel before any other, and those
    // by IAE, the default criterion.
    let ranks: Vec<usize> = rows.iter().map(|r| r["rank"].parse().unwrap()).collect();
    assert!(
        ranks.windows(2).all(|w| w[0] <= w[1]) && ranks[0] == 1,
        "{ranks:?}"
    );
    let kept: Vec<bool> = rows.iter().map(|r| r["outcome"] == "kept").collect();
    assert!(kept.windows(2).all(|w| w[0] || !w[1]), "{kept:?}");
    let iae: Vec<f64> = rows
        .iter()
        .filter(|r| r["outcome"] == "kept")
        .map(|r| r["iae"].parse().unwrap())
        .collect();
    assert!(iae.windows(2).all(|w| w[0] <= w[1]), "{iae:?}");
    for r in &rows {
        assert!(r["iae"].parse::<f64>().unwrap() > 0.0, "{r:?}");
        assert!(r["peak_abs_u"].parse::<f64>().unwrap() > 0.0, "{r:?}");
        // Only the laws with an estimate of f̄ have its error.
        let estimates = ["proposed", "qiu", "adrc"].contains(&r["controller"].as_str());
        assert_eq!(!r["disturbance_rms_error"].is_empty(), estimates, "{r:?}");
    }
    for name in names {
        for file in ["trajectory.csv", "metrics.json", "overview.png"] {
            assert!(out.join(name).join(file).is_file(), "{name}/{file}");
        }
    }
    for file in [
        "comparison.md",
        "comparison.json",
        "comparison-error.png",
        "comparison-control.svg",
        "comparison-metrics.png",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("| pid |") && md.contains("kp = "), "{md}");
    // It says what produced it and what the numbers mean.
    assert!(
        md.contains("**Verdict.**") && md.contains("controllers kept the funnel"),
        "{md}"
    );
    assert!(
        md.contains("Integrator: rk4, dt = 0.0005; continuous; noise none; overrides: `--set simulation.duration=4` `--set simulation.dt=5e-4`"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_pid_in_a_tight_funnel_leaves_it_and_that_is_a_result() {
    let out = scratch("tight");
    let paper = scenarios().join("paper-proposed.toml");
    let o = ppctl(&[
        "compare",
        paper.to_str().unwrap(),
        "--controllers",
        "pid,proposed",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--set",
        "simulation.duration=3",
        "--set",
        "controller.funnel.lower0=4.9",
        "--set",
        "controller.funnel.upper0=5.1",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let rows = csv_rows(&out.join("comparison.csv"));
    // The proposed law kept the funnel: it ranks first although the PID was listed first.
    assert_eq!(
        (rows[0]["controller"].as_str(), rows[0]["rank"].as_str()),
        ("proposed", "1")
    );
    let pid = &rows[1];
    assert_eq!(pid["controller"], "pid");
    assert_eq!(
        pid["outcome"], "left",
        "a PID does not need the funnel: it runs on"
    );
    assert_eq!(pid["partial"], "false");
    let left: f64 = pid["funnel_left_at"].parse().unwrap();
    assert!(left > 0.0 && left < 3.0, "{left}");
    assert!(pid["min_funnel_margin"].parse::<f64>().unwrap() < 0.0);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_comparisons_exit_2_naming_the_problem() {
    let paper = scenarios().join("paper-proposed.toml");
    let third = scenarios().join("third-order-chain.toml");
    let cases: [(&Path, &[&str], &[&str]); 5] = [
        (
            &paper,
            &["--controllers", "pid,lqr"],
            &["lqr", "is not a controller kind"],
        ),
        (
            &paper,
            &["--set", "smc:controller.gain=3", "--controllers", "pid"],
            &["smc:", "names no controller"],
        ),
        (
            &paper,
            &["--controllers", "pid", "--set", "pid:controller.kp=-1"],
            &["controller.kp = -1", ">= 0"],
        ),
        (
            &paper,
            &["--controllers", "adrc", "--set", "controller.kp=1"],
            &["controller.kp", "is not used"],
        ),
        (&third, &["--controllers", "qiu"], &["qiu", "n = 2"]),
    ];
    for (scenario, args, needles) in cases {
        let out = scratch("bad");
        let mut all = vec![
            "compare",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        let o = ppctl(&all);
        let msg = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        for n in needles {
            assert!(msg.contains(n), "{args:?}: `{n}` not in {msg}");
        }
        assert!(
            !out.join("comparison.md").exists(),
            "{args:?} wrote a result"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// A plant of the user's own with a symmetric log funnel and no `transform` written: every
/// kind that fits runs, Qiu's law in the scenario's funnel (it used to refuse the log keys).
#[test]
fn compare_runs_every_kind_on_a_users_own_plant() {
    let dir = scratch("vdp");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("vdp.toml");
    std::fs::write(
        &path,
        "[simulation]\nduration = 2.0\n[plant]\nkind = \"chain\"\norder = 2\n\
         f = \"(1 - x1^2)*x2 - x1\"\ninitial_state = [0.5, 0.0]\n[reference]\nyd = \"0\"\n\
         [actuator]\nkind = \"dead-zone\"\nslope = 1.0\nright = 0.2\nleft = 0.2\n\
         [controller]\nkind = \"proposed\"\nts = 3.0\n[controller.funnel]\nlower0 = -1.0\n\
         lower_inf = -0.05\nupper0 = 1.0\nupper_inf = 0.05\npaper_ordering = false\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = ppctl(&[
        "compare",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + kinds_of_order(2).len(), "{csv}");
    let qiu = std::fs::read_to_string(out.join("qiu").join("metrics.json")).unwrap();
    assert!(qiu.contains("\"transform\": \"log\""), "{qiu}");
}

#[test]
fn tune_gives_every_controller_the_same_budget_and_compares_the_tuned_laws() {
    let dir = scratch("tune");
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = std::fs::read_to_string(scenarios().join("third-order-chain.toml")).unwrap();
    // The shipped file's own [compare.tune] replaced by this test's.
    let text_of = shipped.split("\n[compare.tune]").next().unwrap();
    let scenario = dir.join("chain.toml");
    let with_tune = format!(
        "{text_of}\n[compare.tune]\nseed = 2\nobjective = {{ iae = 1.0 }}\n\
         constraints = {{ peak_abs_u = {{ max = 30.0 }} }}\n"
    );
    std::fs::write(&scenario, &with_tune).unwrap();
    let out = dir.join("out");
    let o = ppctl(&[
        "compare",
        scenario.to_str().unwrap(),
        "--controllers",
        "proposed,smc",
        "--tune",
        "6",
        "--set",
        "simulation.duration=2",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("## Tuning"), "{md}");
    assert!(
        md.contains(
            "6 evaluations each, minimising 1 × iae subject to the funnel kept and peak_abs_u ≤ 30"
        ),
        "{md}"
    );
    for name in ["proposed", "smc"] {
        let csv = std::fs::read_to_string(out.join(name).join("tuning.csv")).unwrap();
        assert_eq!(csv.lines().count(), 7, "{name}: the budget, and a header");
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(name).join("tuning.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["budget"], 6);
        // The compared run is the tuned one: its parameters hold the tuned values.
        let metrics: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(name).join("metrics.json")).unwrap(),
        )
        .unwrap();
        let controller = &metrics["parameters"]["controller"];
        for (key, value) in summary["values"].as_object().unwrap() {
            // `controller.k.0`, `controller.observer.c1`: tables by name, arrays by index.
            let run =
                key.strip_prefix("controller.")
                    .unwrap()
                    .split('.')
                    .fold(controller, |at, part| match part.parse::<usize>() {
                        Ok(i) => &at[i],
                        Err(_) => &at[part],
                    });
            assert_eq!(run.as_f64(), value.as_f64(), "{name}: {key}");
        }
    }
    // The searched keys are each kind's: a file cannot name others.
    std::fs::write(
        &scenario,
        format!("{with_tune}parameters = {{ \"controller.k\" = {{ min = 1.0, max = 2.0 }} }}\n"),
    )
    .unwrap();
    let bad = ppctl(&[
        "compare",
        scenario.to_str().unwrap(),
        "--tune",
        "6",
        "--out",
        dir.join("bad").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad));
    assert!(
        text(&bad).contains("compare.tune.parameters"),
        "{}",
        text(&bad)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
