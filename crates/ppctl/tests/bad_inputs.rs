//! Bad input end to end: malformed scenarios and command lines. Each must exit with 2, say in
//! its message what is wrong (the file or the key, and the value), and leave no file behind
//! that claims a successful run.
//!
//! Every case works in a fresh folder of its own under the system's temporary directory; the
//! scenario is written there, `--out` points inside it and the binary runs with it as its
//! working directory, so even the default output folder `runs/…` would land there.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A small valid scenario: section, then `key = value` lines as written in TOML.
const BASE: &[(&str, &[(&str, &str)])] = &[
    ("", &[("name", "\"bad-input-base\"")]),
    (
        "simulation",
        &[
            ("duration", "0.1"),
            ("integrator", "\"rk4\""),
            ("dt", "1e-4"),
            ("record_interval", "0.01"),
        ],
    ),
    (
        "plant",
        &[("kind", "\"one-link\""), ("initial_state", "[5.0, 0.2]")],
    ),
    ("reference", &[("yd", "\"sin(t)\"")]),
    ("disturbance", &[("d", "\"3*sin(2*pi*t)\"")]),
    (
        "actuator",
        &[
            ("kind", "\"dead-zone\""),
            ("slope", "5.0"),
            ("right", "6.0"),
            ("left", "6.0"),
        ],
    ),
    (
        "controller",
        &[
            ("kind", "\"proposed\""),
            ("ts", "15.0"),
            ("k", "[5.0, 5.0]"),
            ("tau", "[20.0]"),
        ],
    ),
    (
        "controller.funnel",
        &[
            ("lower0", "3.6"),
            ("lower_inf", "-0.05"),
            ("upper0", "6.4"),
            ("upper_inf", "0.05"),
        ],
    ),
    ("controller.observer", &[("p1", "0.92"), ("q1", "1.08")]),
];

/// The base scenario with `edits` applied: `("section.key", Some(value))` sets or adds a
/// key (the section is added if absent), `("section.key", None)` removes it.
fn scenario(edits: &[(&str, Option<&str>)]) -> String {
    let mut sections: Vec<(String, Vec<(String, String)>)> = BASE
        .iter()
        .map(|(s, kv)| {
            let kv = kv.iter().map(|(k, v)| (k.to_string(), v.to_string()));
            (s.to_string(), kv.collect())
        })
        .collect();
    for &(path, value) in edits {
        let (section, key) = path.rsplit_once('.').unwrap_or(("", path));
        let i = match sections.iter().position(|(s, _)| s == section) {
            Some(i) => i,
            None => {
                sections.push((section.to_string(), Vec::new()));
                sections.len() - 1
            }
        };
        let keys = &mut sections[i].1;
        keys.retain(|(k, _)| k != key);
        if let Some(v) = value {
            keys.push((key.to_string(), v.to_string()));
        }
    }
    let mut text = String::from("# A scenario of the bad-input tests.\n");
    for (section, keys) in &sections {
        if !section.is_empty() {
            text.push_str(&format!("\n[{section}]\n"));
        }
        for (k, v) in keys {
            text.push_str(&format!("{k} = {v}\n"));
        }
    }
    text
}

/// A fresh, empty folder for one case.
fn sandbox(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ppctl-bad-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ppctl(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ppctl"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("ppctl runs")
}

/// Every file below `dir` (none if it does not exist).
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// Runs `args` in `dir` and checks the three promises of bad input: exit code 2, every one of
/// `needles` in the message, and nothing written into `out` (a folder that does not exist or
/// is empty) nor any `metrics.json` under `dir` that says the run completed.
fn expect_bad(dir: &Path, args: &[&str], out: Option<&Path>, needles: &[&str]) {
    let o = ppctl(dir, args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(2),
        "ppctl {args:?}: exit {:?}, want 2\nstderr: {stderr}\nstdout: {stdout}",
        o.status.code()
    );
    for n in needles {
        assert!(
            stderr.contains(n),
            "ppctl {args:?}: the message does not name `{n}`:\n{stderr}"
        );
    }
    assert!(
        !stdout.contains("-> "),
        "ppctl {args:?} reports a finished run:\n{stdout}"
    );
    if let Some(out) = out {
        let written = files_under(out);
        assert!(written.is_empty(), "ppctl {args:?} left files: {written:?}");
    }
    for f in files_under(dir) {
        if f.file_name().is_some_and(|n| n == "metrics.json") {
            let text = std::fs::read_to_string(&f).unwrap_or_default();
            assert!(
                !text.contains("\"complete\""),
                "ppctl {args:?} left {} claiming success:\n{text}",
                f.display()
            );
        }
    }
}

/// Writes `text` as the scenario of case `tag`, then checks that both `ppctl check` and
/// `ppctl run` (with `extra` arguments) refuse it naming `needles`.
fn bad_text(tag: &str, text: &[u8], extra: &[&str], needles: &[&str]) {
    let dir = sandbox(tag);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text).unwrap();
    let file = file.to_str().unwrap();
    let out = dir.join("out");
    let mut check = vec!["check", file];
    check.extend_from_slice(extra);
    expect_bad(&dir, &check, None, needles);
    let mut run = vec!["run", file, "--out", out.to_str().unwrap(), "--no-plots"];
    run.extend_from_slice(extra);
    expect_bad(&dir, &run, Some(&out), needles);
    // The file's name is in every scenario message.
    if !needles.iter().any(|n| n.contains("scenario.toml")) {
        expect_bad(&dir, &run, Some(&out), &["scenario.toml"]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The base scenario with `edits`, refused naming `needles`.
fn bad_edit(tag: &str, edits: &[(&str, Option<&str>)], needles: &[&str]) {
    bad_text(tag, scenario(edits).as_bytes(), &[], needles);
}

/// The base scenario with command-line arguments `extra`, refused naming `needles`.
fn bad_args(tag: &str, extra: &[&str], needles: &[&str]) {
    bad_text(tag, scenario(&[]).as_bytes(), extra, needles);
}

/// `ppctl run` of the base scenario with flags `extra` that the command line itself refuses.
fn bad_flags(tag: &str, extra: &[&str], needles: &[&str]) {
    let dir = sandbox(tag);
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let out = dir.join("out");
    let mut run = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    run.extend_from_slice(extra);
    expect_bad(&dir, &run, Some(&out), needles);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_base_scenario_is_valid_and_runs() {
    let dir = sandbox("base");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let out = dir.join("out");
    let o = ppctl(
        &dir,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = std::fs::read_to_string(out.join("metrics.json")).unwrap();
    assert!(m.contains("\"status\": \"complete\""), "{m}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Files that are not scenarios

#[test]
fn truncated_toml() {
    let text = scenario(&[]);
    let cut = text.find("[controller]").unwrap() + "[contr".len();
    bad_text(
        "truncated",
        &text.as_bytes()[..cut],
        &[],
        &["line ", "column"],
    );
}

#[test]
fn truncated_in_a_string() {
    let text = scenario(&[]);
    let cut = text.find("sin(2*pi").unwrap();
    bad_text("truncated-string", &text.as_bytes()[..cut], &[], &["line "]);
}

#[test]
fn empty_file() {
    bad_text("empty", b"", &[], &["plant", "missing"]);
}

#[test]
fn not_utf8() {
    bad_text("binary", b"\xff\xfe[plant]\x00\x01", &[], &["cannot read"]);
}

#[test]
fn missing_file() {
    let dir = sandbox("missing");
    let file = dir.join("no-such-scenario.toml");
    let out = dir.join("out");
    let file = file.to_str().unwrap();
    expect_bad(&dir, &["check", file], None, &[file, "cannot read"]);
    expect_bad(
        &dir,
        &["run", file, "--out", out.to_str().unwrap()],
        Some(&out),
        &[file, "cannot read"],
    );
    // Without --out, the default folder runs/<stem> is not created either.
    expect_bad(&dir, &["run", file], Some(&dir.join("runs")), &[file]);
    assert!(!dir.join("runs").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scenario_is_a_directory() {
    let dir = sandbox("dir");
    let d = dir.to_str().unwrap();
    expect_bad(&dir, &["check", d], None, &[d, "cannot read"]);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Wrong types, unknown keys and names

#[test]
fn number_as_string() {
    bad_edit(
        "type-dt",
        &[("simulation.dt", Some("\"fast\""))],
        &["simulation.dt", "fast", "expected f64"],
    );
}

#[test]
fn array_as_number() {
    bad_edit(
        "type-x0",
        &[("plant.initial_state", Some("5.0"))],
        &["plant.initial_state", "5", "expected a sequence"],
    );
}

#[test]
fn strings_in_a_number_array() {
    bad_edit(
        "type-k",
        &[("controller.k", Some("[\"a\", \"b\"]"))],
        &["controller.k[0]", "\"a\""],
    );
}

#[test]
fn number_as_expression() {
    bad_edit(
        "type-yd",
        &[("reference.yd", Some("3.0"))],
        &["reference.yd = 3", "expected a string"],
    );
}

#[test]
fn negative_step_limit() {
    bad_edit(
        "type-max-steps",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.max_steps", Some("-1")),
        ],
        &["simulation.max_steps", "-1"],
    );
}

#[test]
fn unknown_key_with_suggestion() {
    bad_edit(
        "typo",
        &[("simulation.durationn", Some("30.0"))],
        &["simulation.durationn", "did you mean `duration`"],
    );
}

#[test]
fn key_unused_by_the_kind() {
    bad_edit(
        "unused",
        &[("controller.c1", Some("5.0"))],
        &["controller.c1", "is not used"],
    );
}

#[test]
fn unknown_integrator() {
    bad_edit(
        "integrator",
        &[("simulation.integrator", Some("\"rk45\""))],
        &["simulation.integrator", "rk45", "rk4, euler, dopri5"],
    );
}

#[test]
fn unknown_plant_kind() {
    bad_edit(
        "plant-kind",
        &[("plant.kind", Some("\"two-link\""))],
        &["plant.kind", "two-link", "one-link"],
    );
}

#[test]
fn missing_required_key() {
    bad_edit(
        "no-x0",
        &[("plant.initial_state", None)],
        &["plant", "initial_state"],
    );
}

// ---------------------------------------------------------------------------------------------
// NaN, infinite, negative, zero and out-of-range numbers

#[test]
fn nan_step() {
    bad_edit(
        "nan-dt",
        &[("simulation.dt", Some("nan"))],
        &["simulation.dt", "NaN"],
    );
}

#[test]
fn infinite_duration() {
    bad_edit(
        "inf-duration",
        &[("simulation.duration", Some("inf"))],
        &["simulation.duration", "inf"],
    );
}

#[test]
fn nan_initial_state() {
    bad_edit(
        "nan-x0",
        &[("plant.initial_state", Some("[nan, 0.2]"))],
        &["plant.initial_state[0]", "NaN"],
    );
}

#[test]
fn negative_infinite_bound() {
    bad_edit(
        "inf-upper0",
        &[("controller.funnel.upper0", Some("-inf"))],
        &["controller.funnel.upper0", "-inf"],
    );
}

#[test]
fn number_too_large_for_f64() {
    bad_edit(
        "huge-duration",
        &[("simulation.duration", Some("1e400"))],
        &["line ", "floating-point"],
    );
}

#[test]
fn zero_step() {
    bad_edit(
        "zero-dt",
        &[("simulation.dt", Some("0.0"))],
        &["simulation.dt = 0", "> 0"],
    );
}

#[test]
fn negative_step() {
    bad_edit(
        "negative-dt",
        &[("simulation.dt", Some("-1e-4"))],
        &["simulation.dt = -0.0001", "> 0"],
    );
}

#[test]
fn step_too_small() {
    bad_edit(
        "tiny-dt",
        &[("simulation.dt", Some("1e-300"))],
        &["simulation.dt", "1e10 steps"],
    );
}

#[test]
fn zero_duration() {
    bad_edit(
        "zero-duration",
        &[("simulation.duration", Some("0.0"))],
        &["simulation.duration = 0", "> 0"],
    );
}

#[test]
fn negative_duration() {
    bad_edit(
        "negative-duration",
        &[("simulation.duration", Some("-5.0"))],
        &["simulation.duration = -5", "> 0"],
    );
}

#[test]
fn duration_not_a_whole_number_of_steps() {
    bad_edit(
        "duration-steps",
        &[("simulation.duration", Some("0.10005"))],
        &["simulation.duration = 0.10005", "whole multiple"],
    );
}

#[test]
fn zero_record_interval() {
    bad_edit(
        "zero-record",
        &[("simulation.record_interval", Some("0.0"))],
        &["simulation.record_interval = 0", "> 0"],
    );
}

#[test]
fn record_interval_far_below_the_step() {
    // 1e-20 s is not a whole number of 1e-4 s steps (it rounds to none).
    bad_edit(
        "tiny-record",
        &[("simulation.record_interval", Some("1e-20"))],
        &["simulation.record_interval", "whole multiple"],
    );
}

#[test]
fn zero_relative_tolerance() {
    bad_edit(
        "zero-rtol",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.rtol", Some("0.0")),
        ],
        &["simulation.rtol = 0", "> 0"],
    );
}

#[test]
fn negative_absolute_tolerance() {
    bad_edit(
        "negative-atol",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.atol", Some("-1e-10")),
        ],
        &["simulation.atol", "> 0"],
    );
}

#[test]
fn nan_tolerance() {
    bad_edit(
        "nan-rtol",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.rtol", Some("nan")),
        ],
        &["simulation.rtol = NaN"],
    );
}

#[test]
fn smallest_step_beyond_the_run() {
    bad_edit(
        "h-min",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.h_min", Some("1.0")),
        ],
        &["simulation.h_min = 1", "simulation.duration"],
    );
}

#[test]
fn nan_step_beside_an_adaptive_integrator() {
    // dopri5 does not use dt, but a NaN in the file is a mistake all the same.
    bad_edit(
        "nan-dt-dopri5",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.dt", Some("nan")),
        ],
        &["simulation.dt = NaN"],
    );
}

#[test]
fn zero_step_limit() {
    bad_edit(
        "zero-max-steps",
        &[
            ("simulation.integrator", Some("\"dopri5\"")),
            ("simulation.max_steps", Some("0")),
        ],
        &["simulation.max_steps = 0"],
    );
}

#[test]
fn p1_equal_to_one() {
    bad_edit(
        "p1-one",
        &[("controller.observer.p1", Some("1.0"))],
        &["controller.observer.p1 = 1", "(0, 1)"],
    );
}

#[test]
fn p1_above_one() {
    bad_edit(
        "p1-above",
        &[("controller.observer.p1", Some("1.5"))],
        &["controller.observer.p1 = 1.5", "(0, 1)"],
    );
}

#[test]
fn q1_not_above_one() {
    bad_edit(
        "q1",
        &[("controller.observer.q1", Some("1.0"))],
        &["controller.observer.q1 = 1", "> 1"],
    );
}

#[test]
fn zero_gain() {
    bad_edit(
        "k-zero",
        &[("controller.k", Some("[5.0, 0.0]"))],
        &["controller.k[1] = 0", "> 0"],
    );
}

#[test]
fn gains_of_the_wrong_length() {
    bad_edit(
        "k-length",
        &[("controller.k", Some("[5.0, 5.0, 5.0]"))],
        &["controller.k", "needs 2 entries", "has 3"],
    );
}

#[test]
fn gains_so_large_the_control_overflows_at_the_start() {
    bad_edit(
        "k-huge",
        &[("controller.k", Some("[1e300, 1e300]"))],
        &["controller", "non-finite control at t = 0"],
    );
}

#[test]
fn zero_dead_zone_slope() {
    bad_edit(
        "slope",
        &[("actuator.slope", Some("0.0"))],
        &["actuator.slope = 0"],
    );
}

#[test]
fn saturation_limits_reversed() {
    bad_edit(
        "saturation",
        &[
            ("actuator.kind", Some("\"saturation\"")),
            ("actuator.slope", None),
            ("actuator.right", None),
            ("actuator.left", None),
            ("actuator.min", Some("2.0")),
            ("actuator.max", Some("-2.0")),
        ],
        &["actuator.min = 2", "actuator.max = -2"],
    );
}

#[test]
fn no_fuzzy_sets() {
    bad_edit(
        "centres",
        &[("controller.fuzzy.centres", Some("[]"))],
        &["controller.fuzzy.centres = []", "centres"],
    );
}

#[test]
fn chain_order_too_high() {
    bad_edit(
        "order",
        &[
            ("plant.kind", Some("\"chain\"")),
            ("plant.order", Some("9")),
            ("plant.f", Some("\"0\"")),
        ],
        &["plant.order = 9", "2..=8"],
    );
}

#[test]
fn zero_sampling_rate() {
    bad_edit(
        "rate-zero",
        &[("sampled.rate", Some("0.0"))],
        &["sampled.rate = 0", "> 0"],
    );
}

#[test]
fn sampling_period_not_dividing_the_records() {
    // T_s = 1/3 s is not a whole number of 1e-4 s steps, nor does it divide 0.01 s.
    bad_edit(
        "rate-3",
        &[("sampled.rate", Some("3.0"))],
        &["sampled.rate = 3", "record_interval"],
    );
}

#[test]
fn sampling_period_longer_than_the_run() {
    bad_edit(
        "rate-slow",
        &[("sampled.rate", Some("1.0"))],
        &["sampled.rate = 1", "simulation.duration"],
    );
}

#[test]
fn step_not_dividing_the_sampling_period() {
    // T_s = 1/1500 s holds no whole number of 1e-4 s steps.
    bad_edit(
        "rate-dt",
        &[
            ("sampled.rate", Some("1500.0")),
            ("simulation.record_interval", Some("0.02")),
        ],
        &["simulation.dt", "sampled.rate"],
    );
}

#[test]
fn negative_noise() {
    bad_edit(
        "noise",
        &[
            ("sampled.rate", Some("1000.0")),
            ("sampled.noise_std", Some("[-1.0, 0.0]")),
        ],
        &["sampled.noise_std[0] = -1", ">= 0"],
    );
}

// ---------------------------------------------------------------------------------------------
// The funnel and e(0)

#[test]
fn initial_error_outside_the_funnel() {
    bad_edit(
        "e0-state",
        &[("plant.initial_state", Some("[7.0, 0.2]"))],
        &["plant.initial_state", "e(0)", "= 7", "(3.6, 6.4)"],
    );
}

#[test]
fn funnel_that_excludes_the_initial_error() {
    bad_edit(
        "e0-funnel",
        &[("controller.funnel.upper0", Some("4.0"))],
        &["plant.initial_state", "e(0)", "= 5", "(3.6, 4)"],
    );
}

#[test]
fn funnel_bounds_reversed() {
    bad_edit(
        "funnel-order",
        &[("controller.funnel.lower0", Some("7.0"))],
        &["controller.funnel.lower0 = 7", "upper0"],
    );
}

// ---------------------------------------------------------------------------------------------
// Expressions

#[test]
fn expression_with_an_unknown_variable() {
    bad_edit(
        "expr-var",
        &[("disturbance.d", Some("\"sin(t) + x3\""))],
        &["disturbance.d", "x3", "unknown variable", "column 10"],
    );
}

#[test]
fn reference_using_a_state() {
    bad_edit(
        "expr-yd-state",
        &[("reference.yd", Some("\"x1\""))],
        &["reference.yd", "unknown variable `x1`", "allowed: t"],
    );
}

#[test]
fn expression_dividing_by_zero() {
    bad_edit(
        "expr-div0",
        &[("disturbance.d", Some("\"1/(t - t)\""))],
        &["disturbance.d", "1/(t - t)", "inf"],
    );
}

#[test]
fn reference_infinite_at_zero() {
    bad_edit(
        "expr-yd-inf",
        &[("reference.yd", Some("\"1/t\""))],
        &["reference.yd", "1/t", "inf"],
    );
}

#[test]
fn reference_whose_derivative_is_infinite() {
    // sqrt(t) is 0 at t = 0, but its derivative 1/(2 sqrt(t)) is not finite.
    bad_edit(
        "expr-yd-dot",
        &[("reference.yd", Some("\"sqrt(t)\""))],
        &["reference.yd", "sqrt(t)", "derivative", "inf"],
    );
}

#[test]
fn logarithm_of_a_negative_number() {
    bad_edit(
        "expr-ln",
        &[
            ("plant.kind", Some("\"chain\"")),
            ("plant.order", Some("2")),
            ("plant.f", Some("\"ln(x1 - 10)\"")),
        ],
        &["plant.f", "ln(x1 - 10)", "NaN"],
    );
}

#[test]
fn expression_syntax_error() {
    bad_edit(
        "expr-syntax",
        &[("reference.yd", Some("\"sin(t\""))],
        &["reference.yd", "unclosed `(`"],
    );
}

#[test]
fn empty_expression() {
    bad_edit(
        "expr-empty",
        &[("disturbance.d", Some("\"\""))],
        &["disturbance.d", "empty expression"],
    );
}

// ---------------------------------------------------------------------------------------------
// Command lines

#[test]
fn no_plots_twice() {
    bad_flags(
        "no-plots-twice",
        &["--no-plots", "--no-plots"],
        &["--no-plots", "cannot be used multiple times"],
    );
}

#[test]
fn unknown_flag() {
    bad_flags("unknown-flag", &["--plots"], &["--plots"]);
}

#[test]
fn set_without_equals() {
    bad_args(
        "set-no-equals",
        &["--set", "simulation.dt"],
        &["--set", "simulation.dt", "key=value"],
    );
}

#[test]
fn set_on_a_value_that_is_not_a_table() {
    bad_args(
        "set-not-table",
        &["--set", "plant.kind.x=1"],
        &["plant.kind", "one-link", "is not a table"],
    );
}

#[test]
fn set_with_an_empty_key_part() {
    bad_args(
        "set-empty-part",
        &["--set", "simulation..dt=1"],
        &["simulation..dt=1", "empty part"],
    );
}

#[test]
fn set_of_an_unknown_key() {
    bad_args(
        "set-typo",
        &["--set", "simulation.dtt=1e-4"],
        &["simulation.dtt", "did you mean `dt`"],
    );
}

#[test]
fn set_of_a_bad_value() {
    bad_args(
        "set-nan",
        &["--set", "controller.ts=nan"],
        &["controller.ts = NaN", "> 0"],
    );
}

#[test]
fn verify_threshold_without_verify() {
    bad_flags(
        "verify-threshold",
        &["--verify-threshold", "1e-3"],
        &["--verify"],
    );
}

#[test]
fn negative_verify_threshold() {
    bad_flags(
        "verify-negative",
        &["--verify", "--verify-threshold=-1"],
        &["--verify-threshold", "-1", "> 0"],
    );
}

#[test]
fn unknown_subcommand_and_missing_scenario() {
    let dir = sandbox("subcommand");
    expect_bad(&dir, &["simulate", "x.toml"], None, &["simulate"]);
    expect_bad(&dir, &["run"], Some(&dir.join("runs")), &["<SCENARIO>"]);
    expect_bad(&dir, &["check", "x.toml", "--out", "o"], None, &["--out"]);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Output folders that cannot be written

#[test]
fn output_folder_under_a_regular_file() {
    let dir = sandbox("out-under-file");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let blocker = dir.join("file.txt");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out = blocker.join("sub");
    let out_s = out.to_str().unwrap();
    expect_bad(
        &dir,
        &["run", file.to_str().unwrap(), "--out", out_s, "--no-plots"],
        None,
        &[out_s, "cannot create output directory"],
    );
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_folder_in_proc() {
    let dir = sandbox("out-proc");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let out = format!("/proc/ppctl-bad-inputs-{}", std::process::id());
    expect_bad(
        &dir,
        &["run", file.to_str().unwrap(), "--out", &out, "--no-plots"],
        None,
        &[&out, "cannot create output directory"],
    );
    assert!(!Path::new(&out).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_folder_is_a_regular_file() {
    let dir = sandbox("out-is-file");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let blocker = dir.join("out");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out_s = blocker.to_str().unwrap();
    expect_bad(
        &dir,
        &["run", file.to_str().unwrap(), "--out", out_s, "--no-plots"],
        None,
        &[out_s, "cannot create output directory"],
    );
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_into_a_regular_file() {
    let dir = sandbox("reproduce-file");
    let blocker = dir.join("figures");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out_s = blocker.to_str().unwrap();
    expect_bad(
        &dir,
        &["reproduce", "--out", out_s],
        None,
        &[out_s, "cannot create output directory"],
    );
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "not a folder");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_folder_that_exists_but_cannot_be_written() {
    let dir = sandbox("out-unwritable");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    expect_bad(
        &dir,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            "/proc",
            "--no-plots",
        ],
        None,
        &["/proc"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn output_file_name_taken_by_a_folder() {
    let dir = sandbox("out-csv-is-dir");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("trajectory.csv")).unwrap();
    expect_bad(
        &dir,
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ],
        Some(&out),
        &["trajectory.csv"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
