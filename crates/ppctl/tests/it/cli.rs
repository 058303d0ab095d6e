//! The command line end to end: exit codes, the files written, reproducibility.
//!
//! [`RUNS`] is a table of command lines and what each must give (exit code, messages, files,
//! values in `metrics.json`, the shape of `trajectory.csv`), run by one loop that names every
//! failing case. Reproducibility and re-runs into one folder take several runs each and follow
//! as tests of their own.

use serde_json::Value;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Flags under which a one-link run leaves the funnel: saturated at ±1 the actuator cannot
/// hold the link against gravity (`key=` removes the dead-zone's keys, which saturation does
/// not use).
const SATURATED: &[&str] = &[
    "--set",
    "actuator.kind=saturation",
    "--set",
    "actuator.min=-1",
    "--set",
    "actuator.max=1",
    "--set",
    "actuator.slope=",
    "--set",
    "actuator.right=",
    "--set",
    "actuator.left=",
    "--set",
    "controller.slope=5",
];

/// Flags of the `--verify` cases, after the scenario.
const VERIFY: &[&str] = &[
    "--out",
    "{out}",
    "--no-plots",
    "--verify",
    "--set",
    "simulation.duration=5",
];

/// What a value of `metrics.json` must be.
enum Want {
    /// Equal to this JSON (numbers compared as `f64`).
    Is(&'static str),
    /// A number below this.
    Below(f64),
    /// A string containing this.
    Mentions(&'static str),
}

use Want::{Below, Is, Mentions};

/// A command line and what it must give. In `args`, `{out}` stands for the case's own output
/// folder and `{scenarios}` for the repository's `scenarios/`.
struct RunCase {
    name: &'static str,
    /// Argument lists, joined in order.
    args: &'static [&'static [&'static str]],
    exit: i32,
    stderr: &'static [&'static str],
    stdout: &'static [&'static str],
    /// Files the command must leave in `{out}`.
    files: &'static [&'static str],
    /// Values of `{out}/metrics.json`, by JSON pointer.
    metrics: &'static [(&'static str, Want)],
    /// `{out}/trajectory.csv`: how its header starts and how many lines it has; every value
    /// in it must be finite.
    csv: Option<(&'static str, RangeInclusive<usize>)>,
}

impl RunCase {
    const NONE: RunCase = RunCase {
        name: "",
        args: &[],
        exit: 0,
        stderr: &[],
        stdout: &[],
        files: &[],
        metrics: &[],
        csv: None,
    };
}

const RUNS: &[RunCase] = &[
    RunCase {
        name: "run_writes_trajectory_metrics_and_plots",
        args: &[&[
            "run",
            "{scenarios}/third-order-chain.toml",
            "--out",
            "{out}",
            "--set",
            "simulation.duration=6",
        ]],
        files: &[
            "trajectory.csv",
            "metrics.json",
            "overview.png",
            "overview.svg",
        ],
        metrics: &[
            ("/outcome", Is(r#""kept""#)),
            ("/max_abs_error_after_ts", Below(0.05)),
            ("/partial", Is("false")),
            ("/provenance/integrator", Is(r#""rk4, dt = 0.0001""#)),
            ("/provenance/overrides/0", Is(r#""simulation.duration=6""#)),
            ("/parameters/controller/k", Is("[2.0, 2.0, 2.0]")),
            ("/parameters/simulation/duration", Is("6.0")),
        ],
        csv: Some(("t,x1,x2,x3,yd,e,lower,upper,mu,u,fbar,fhat", 602..=602)),
        ..RunCase::NONE
    },
    RunCase {
        name: "a_run_that_leaves_the_funnel_exits_1_and_says_stopped",
        args: &[
            &[
                "run",
                "{scenarios}/paper-proposed.toml",
                "--out",
                "{out}",
                "--no-plots",
            ],
            SATURATED,
        ],
        exit: 1,
        stderr: &["funnel violated at t = "],
        metrics: &[
            ("/outcome", Is(r#""stopped""#)),
            ("/stage", Is("1")),
            ("/partial", Is("true")),
            ("/min_funnel_distance", Below(1e-300)),
            ("/min_funnel_margin", Below(1e-300)),
            ("/reason", Mentions("funnel violated")),
        ],
        csv: Some(("t,", 3..=usize::MAX)),
        ..RunCase::NONE
    },
    RunCase {
        name: "a_baseline_that_leaves_the_funnel_runs_on_and_exits_1",
        args: &[&[
            "run",
            "{scenarios}/paper-proposed.toml",
            "--out",
            "{out}",
            "--no-plots",
            "--set",
            "controller={kind=\"pid\", ts=15.0, funnel={lower0=4.9, upper0=5.1}}",
            "--set",
            "simulation.duration=3",
        ]],
        exit: 1,
        stderr: &["left at t = "],
        metrics: &[
            ("/outcome", Is(r#""left""#)),
            ("/funnel_left_at", Below(3.0)),
            ("/partial", Is("false")),
            ("/min_funnel_margin", Below(0.0)),
        ],
        csv: Some(("t,", 302..=302)),
        ..RunCase::NONE
    },
    RunCase {
        name: "reproduce_writes_the_paper_and_points_to_the_method",
        args: &[&["reproduce", "--out", "{out}"]],
        stdout: &[
            "| proposed: e(t) never leaves its funnel | kept",
            "Reference values of an independent implementation (docs/method.md",
            "the method and its block diagram: docs/method.md",
        ],
        files: &[
            "summary.md",
            "fig4.svg",
            "fig9.png",
            "proposed/metrics.json",
        ],
        ..RunCase::NONE
    },
    RunCase {
        name: "check_prints_every_default",
        args: &[&["check", "{scenarios}/one-link-expression.toml"]],
        stdout: &[
            "duration = 30.0",
            "p1 = ",
            "tau = [20.0]",
            "rules = \"paired\"",
            "lower0 = 3.6",
        ],
        ..RunCase::NONE
    },
    RunCase {
        name: "keys_lists_what_a_scenario_reads_with_its_values",
        args: &[&[
            "keys",
            "{scenarios}/third-order-chain.toml",
            "--set",
            "controller.kind=pid",
            "--set",
            "controller.k=",
            "--set",
            "controller.tau=",
        ]],
        stdout: &[
            "controller.kp",
            "controller.mu_max",
            "plant.f",
            "controller.funnel.lower0",
        ],
        ..RunCase::NONE
    },
    RunCase {
        name: "keys_as_json_give_ranges_for_programs",
        args: &[&["keys", "--json"]],
        stdout: &[
            "\"key\": \"controller.observer.p1\"",
            "\"min\": 0.0",
            "\"max\": 1.0",
        ],
        ..RunCase::NONE
    },
    RunCase {
        name: "a_filter_too_fast_for_its_sampling_rate_is_warned_of",
        args: &[&[
            "check",
            "{scenarios}/paper-proposed.toml",
            "--set",
            "sampled.rate=50",
            "--set",
            "simulation.record_interval=",
        ]],
        stderr: &[
            "warning:",
            "controller.tau[0] = 20 at sampled.rate = 50 gives controller.tau[0]·Ts = 0.400 > 0.2",
        ],
        stdout: &["record_interval = 0.02"],
        ..RunCase::NONE
    },
    RunCase {
        name: "a_rate_that_fits_its_filters_gives_no_warning",
        args: &[&["check", "{scenarios}/third-order-sampled.toml"]],
        stdout: &["dt = 0.0001", "record_interval = 0.01"],
        ..RunCase::NONE
    },
    RunCase {
        name: "a_typo_in_a_parameter_is_refused",
        args: &[&[
            "run",
            "{scenarios}/one-link-expression.toml",
            "--set",
            "parameters.ampp=3",
            "--out",
            "{out}",
        ]],
        exit: 2,
        stderr: &["parameters.ampp", "did you mean `parameters.amp`?"],
        ..RunCase::NONE
    },
    RunCase {
        name: "verify_reports_the_change_of_e",
        args: &[&["run", "{scenarios}/paper-proposed.toml"], VERIFY],
        metrics: &[
            ("/verification/passed", Is("true")),
            ("/verification/max_error_difference", Below(1e-6)),
        ],
        ..RunCase::NONE
    },
    // Qiu's sign-function loop does not converge in dt: the warning says so.
    RunCase {
        name: "verify_warns_of_a_loop_that_does_not_converge",
        args: &[&["run", "{scenarios}/paper-qiu.toml"], VERIFY],
        stderr: &["warning: verify"],
        metrics: &[("/verification/passed", Is("false"))],
        ..RunCase::NONE
    },
];

use crate::common::ppctl;

fn scenario(name: &str) -> String {
    crate::common::scenarios().join(name).display().to_string()
}

fn temp_dir(tag: &str) -> PathBuf {
    crate::common::temp_dir("cli", tag)
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Runs `case` with its output in `out`; the first broken promise, if any.
fn check_run(case: &RunCase, out: &Path) -> Result<(), String> {
    let scenarios = scenario("");
    let args: Vec<String> = case
        .args
        .concat()
        .iter()
        .map(|a| {
            a.replace("{out}", out.to_str().unwrap())
                .replace("{scenarios}/", &scenarios)
        })
        .collect();
    let o = ppctl(&args.iter().map(String::as_str).collect::<Vec<_>>());
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    if o.status.code() != Some(case.exit) {
        let code = o.status.code();
        return Err(format!(
            "exit {code:?}, want {}\nstderr: {stderr}",
            case.exit
        ));
    }
    for (stream, text, needles) in [
        ("stderr", &stderr, case.stderr),
        ("stdout", &stdout, case.stdout),
    ] {
        if let Some(n) = needles.iter().find(|n| !text.contains(*n)) {
            return Err(format!("{stream} lacks {n:?}:\n{text}"));
        }
    }
    if let Some(f) = case.files.iter().find(|f| !out.join(f).is_file()) {
        return Err(format!("{f} was not written"));
    }
    if !case.metrics.is_empty() {
        let m = json(&out.join("metrics.json"));
        for (pointer, want) in case.metrics {
            let got = m.pointer(pointer).unwrap_or(&Value::Null);
            let ok = match want {
                Is(text) => {
                    let want: Value = serde_json::from_str(text).unwrap();
                    match (got.as_f64(), want.as_f64()) {
                        (Some(a), Some(b)) => a == b,
                        _ => *got == want,
                    }
                }
                Below(bound) => got.as_f64().is_some_and(|v| v < *bound),
                Mentions(part) => got.as_str().is_some_and(|s| s.contains(part)),
            };
            if !ok {
                return Err(format!("metrics.json: {pointer} is {got}"));
            }
        }
    }
    if let Some((header, lines)) = &case.csv {
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap_or_default();
        let first = csv.lines().next().unwrap_or_default();
        if !first.starts_with(header) {
            return Err(format!(
                "trajectory.csv: header {first:?}, want {header:?}…"
            ));
        }
        if !lines.contains(&csv.lines().count()) {
            return Err(format!(
                "trajectory.csv: {} lines, want {lines:?}",
                csv.lines().count()
            ));
        }
        if csv.contains("NaN") || csv.contains("inf") {
            return Err("trajectory.csv holds a non-finite value".to_string());
        }
    }
    Ok(())
}

#[test]
fn every_command_line_gives_what_it_promises() {
    let failures: Vec<String> = RUNS
        .iter()
        .filter_map(|case| {
            let out = temp_dir(case.name);
            let result = check_run(case, &out);
            let _ = std::fs::remove_dir_all(&out);
            result.err().map(|e| format!("case `{}`: {e}", case.name))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n\n{}",
        failures.len(),
        RUNS.len(),
        failures.join("\n\n")
    );
}

/// `ppctl run` of `scenarios/<name>` into `out` with `extra` flags.
fn run(name: &str, out: &Path, extra: &[&str]) -> Output {
    let scenario = scenario(name);
    let args = ["run", scenario.as_str(), "--out", out.to_str().unwrap()];
    ppctl(&[&args[..], extra].concat())
}

#[test]
fn two_runs_with_noise_are_byte_identical() {
    let (a, b) = (temp_dir("rep-a"), temp_dir("rep-b"));
    for d in [&a, &b] {
        let o = run(
            "third-order-sampled.toml",
            d,
            &["--set", "simulation.duration=4"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for f in [
        "trajectory.csv",
        "metrics.json",
        "overview.svg",
        "overview.png",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two runs");
    }
    // And a different seed gives a different file.
    let c = temp_dir("rep-c");
    let o = run(
        "third-order-sampled.toml",
        &c,
        &[
            "--no-plots",
            "--set",
            "simulation.duration=4",
            "--set",
            "sampled.seed=8",
        ],
    );
    assert!(o.status.success());
    assert_ne!(
        std::fs::read(a.join("trajectory.csv")).unwrap(),
        std::fs::read(c.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn a_failed_rerun_leaves_no_stale_claim_of_success() {
    let out = temp_dir("stale");
    let ok = run(
        "paper-proposed.toml",
        &out,
        &["--no-plots", "--set", "simulation.duration=1"],
    );
    assert!(ok.status.success());
    assert_eq!(json(&out.join("metrics.json"))["outcome"], "kept");
    // The same folder, a run that leaves the funnel: the old "kept" must not survive.
    let fail = run(
        "one-link-expression.toml",
        &out,
        &[&["--no-plots"], SATURATED].concat(),
    );
    assert_eq!(fail.status.code(), Some(1));
    assert_eq!(json(&out.join("metrics.json"))["outcome"], "stopped");
}

/// The paper's case at 50 Hz, with no record_interval given: ppctl picks one that fits the
/// period, the run stops at 14.56 s, and its last row is that instant, outside the funnel.
#[test]
fn a_stopped_runs_last_row_is_the_violation_and_its_distance_is_not_positive() {
    let out = temp_dir("fifty");
    let o = run(
        "paper-proposed.toml",
        &out,
        &["--no-plots", "--set", "sampled.rate=50"],
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let m = json(&out.join("metrics.json"));
    assert_eq!(m["outcome"], "stopped");
    assert_eq!(m["stage"], 1);
    assert_eq!(m["partial"], true);
    assert!(m["min_funnel_distance"].as_f64().unwrap() <= 0.0, "{m}");
    assert!(m["min_funnel_margin"].as_f64().unwrap() <= 0.0, "{m}");
    assert!(m["steps"].as_u64().unwrap() > 0, "the work done is counted");
    assert_eq!(m["provenance"]["sampling"], "sampled at 50 Hz");
    let ended = m["ended_at"].as_f64().unwrap();
    assert_eq!(m["funnel_left_at"].as_f64(), Some(ended));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    assert_eq!(col("t"), ended);
    assert!(
        !(col("e") > col("lower") && col("e") < col("upper")),
        "{last:?}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
