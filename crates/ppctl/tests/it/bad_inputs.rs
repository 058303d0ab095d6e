//! Bad input end to end: malformed scenarios and command lines. Each must exit with 2, say in
//! its message what is wrong (the file or the key, and the value), and leave no file behind
//! that claims a successful run.
//!
//! The cases are two tables, each run by one loop that reports every failing case by name:
//! [`SCENARIOS`], a scenario file or its command line that `check` and `run` must refuse, and
//! [`COMMANDS`], a command line in a prepared folder (output folders that cannot be written).
//!
//! Every case works in a fresh folder of its own under the system's temporary directory; the
//! scenario is written there, `--out` points inside it and the binary runs with it as its
//! working directory, so even the default output folder `runs/…` would land there.

use std::path::{Path, PathBuf};
use std::process::Output;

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

/// The base scenario with `edits`: `"section.key = value"` sets or adds a key (and its section
/// if absent), a bare `"section.key"` removes it.
fn scenario(edits: &[&str]) -> String {
    let mut sections: Vec<(String, Vec<(String, String)>)> = BASE
        .iter()
        .map(|(s, kv)| {
            let kv = kv.iter().map(|(k, v)| (k.to_string(), v.to_string()));
            (s.to_string(), kv.collect())
        })
        .collect();
    for edit in edits {
        let (path, value) = match edit.split_once(" = ") {
            Some((path, value)) => (path, Some(value)),
            None => (*edit, None),
        };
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
    crate::common::temp_dir("bad", tag)
}

fn ppctl(cwd: &Path, args: &[&str]) -> Output {
    crate::common::ppctl_command()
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
fn expect_bad(
    dir: &Path,
    args: &[&str],
    out: Option<&Path>,
    needles: &[&str],
) -> Result<(), String> {
    let o = ppctl(dir, args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    if o.status.code() != Some(2) {
        return Err(format!(
            "ppctl {args:?}: exit {:?}, want 2\nstderr: {stderr}\nstdout: {stdout}",
            o.status.code()
        ));
    }
    if let Some(n) = needles.iter().find(|n| !stderr.contains(*n)) {
        return Err(format!(
            "ppctl {args:?}: the message does not name `{n}`:\n{stderr}"
        ));
    }
    if stdout.contains("-> ") {
        return Err(format!("ppctl {args:?} reports a finished run:\n{stdout}"));
    }
    let written = out.map(files_under).unwrap_or_default();
    if !written.is_empty() {
        return Err(format!("ppctl {args:?} left files: {written:?}"));
    }
    for f in files_under(dir) {
        if f.file_name().is_some_and(|n| n == "metrics.json") {
            let text = std::fs::read_to_string(&f).unwrap_or_default();
            if text.contains("\"complete\"") {
                return Err(format!(
                    "ppctl {args:?} left {} claiming success:\n{text}",
                    f.display()
                ));
            }
        }
    }
    Ok(())
}

/// Runs every case, then fails naming each case that failed and why.
fn run_all<C>(
    cases: &[C],
    name: impl Fn(&C) -> &str,
    run: impl Fn(&C, &Path) -> Result<(), String>,
) {
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|case| {
            let dir = sandbox(name(case));
            let result = run(case, &dir);
            let _ = std::fs::remove_dir_all(&dir);
            result.err().map(|e| format!("case `{}`: {e}", name(case)))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

#[test]
fn the_base_scenario_is_valid_and_runs() {
    let dir = sandbox("base");
    let file = dir.join("scenario.toml");
    std::fs::write(&file, scenario(&[])).unwrap();
    let out = dir.join("out");
    let args = [
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ];
    let o = ppctl(&dir, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = std::fs::read_to_string(out.join("metrics.json")).unwrap();
    assert!(m.contains("\"outcome\": \"kept\""), "{m}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Scenarios and their command lines

/// What a scenario case hands to ppctl.
enum Input {
    /// The base scenario with edits (see [`scenario`]), to `check` and to `run`.
    Edit(&'static [&'static str]),
    /// The base scenario cut after the first occurrence of the text, to `check` and to `run`.
    Cut(&'static str),
    /// A file of these bytes, to `check` and to `run`.
    Bytes(&'static [u8]),
    /// The base scenario with these arguments after it, to `check` and to `run`.
    Args(&'static [&'static str]),
    /// The base scenario to `run` with these flags, which the command line itself refuses.
    Flags(&'static [&'static str]),
}

use Input::{Args, Bytes, Cut, Edit, Flags};

/// Name, what ppctl is given, and what the message must name.
type ScenarioCase = (&'static str, Input, &'static [&'static str]);

#[rustfmt::skip]
const SCENARIOS: &[ScenarioCase] = &[
    // --------------------------------------------------------------------------------------------
    // Files that are not scenarios
    ("truncated_toml", Cut("[contr"), &["line ", "column"]),
    ("truncated_in_a_string", Cut(r#"d = "3*"#), &["line "]),
    ("empty_file", Bytes(b""), &["plant", "missing"]),
    ("not_utf8", Bytes(b"\xff\xfe[plant]\x00\x01"), &["cannot read"]),
    // --------------------------------------------------------------------------------------------
    // Wrong types, unknown keys and names
    ("number_as_string", Edit(&[r#"simulation.dt = "fast""#]),
        &["simulation.dt", "fast", "expected a number"]),
    ("array_as_number", Edit(&["plant.initial_state = 5.0"]),
        &["plant.initial_state", "5", "expected an array of numbers"]),
    ("strings_in_a_number_array", Edit(&[r#"controller.k = ["a", "b"]"#]),
        &["controller.k[0]", r#""a""#]),
    ("number_as_expression", Edit(&["reference.yd = 3.0"]),
        &["reference.yd = 3", "expected a string"]),
    ("negative_step_limit", Edit(&[
        r#"simulation.integrator = "dopri5""#, "simulation.max_steps = -1"]),
        &["simulation.max_steps", "-1"]),
    ("unknown_key_with_suggestion", Edit(&["simulation.durationn = 30.0"]),
        &["simulation.durationn", "did you mean `duration`"]),
    ("key_unused_by_the_kind", Edit(&["controller.c1 = 5.0"]), &["controller.c1", "is not used"]),
    ("unknown_integrator", Edit(&[r#"simulation.integrator = "rk45""#]),
        &["simulation.integrator", "rk45", "rk4, euler, dopri5"]),
    ("unknown_plant_kind", Edit(&[r#"plant.kind = "two-link""#]),
        &["plant.kind", "two-link", "one-link"]),
    ("missing_required_key", Edit(&["plant.initial_state"]), &["plant", "initial_state"]),
    // --------------------------------------------------------------------------------------------
    // NaN, infinite, negative, zero and out-of-range numbers
    ("nan_step", Edit(&["simulation.dt = nan"]), &["simulation.dt", "nan"]),
    ("infinite_duration", Edit(&["simulation.duration = inf"]), &["simulation.duration", "inf"]),
    ("nan_initial_state", Edit(&["plant.initial_state = [nan, 0.2]"]),
        &["plant.initial_state[0]", "nan"]),
    ("negative_infinite_bound", Edit(&["controller.funnel.upper0 = -inf"]),
        &["controller.funnel.upper0", "-inf"]),
    ("number_too_large_for_f64", Edit(&["simulation.duration = 1e400"]),
        &["line ", "floating-point"]),
    ("zero_step", Edit(&["simulation.dt = 0.0"]), &["simulation.dt = 0", "> 0"]),
    ("negative_step", Edit(&["simulation.dt = -1e-4"]), &["simulation.dt = -0.0001", "> 0"]),
    ("step_too_small", Edit(&["simulation.dt = 1e-300"]), &["simulation.dt", "1e10 steps"]),
    ("zero_duration", Edit(&["simulation.duration = 0.0"]), &["simulation.duration = 0", "> 0"]),
    ("negative_duration", Edit(&["simulation.duration = -5.0"]),
        &["simulation.duration = -5", "> 0"]),
    ("duration_not_a_whole_number_of_steps", Edit(&["simulation.duration = 0.10005"]),
        &["simulation.duration = 0.10005", "whole multiple"]),
    ("zero_record_interval", Edit(&["simulation.record_interval = 0.0"]),
        &["simulation.record_interval = 0", "> 0"]),
    // 1e-20 s is not a whole number of 1e-4 s steps (it rounds to none).
    ("record_interval_far_below_the_step", Edit(&["simulation.record_interval = 1e-20"]),
        &["simulation.record_interval", "whole multiple"]),
    ("zero_relative_tolerance", Edit(&[
        r#"simulation.integrator = "dopri5""#, "simulation.rtol = 0.0"]),
        &["simulation.rtol = 0", "> 0"]),
    ("negative_absolute_tolerance", Edit(&[
        r#"simulation.integrator = "dopri5""#, "simulation.atol = -1e-10"]),
        &["simulation.atol", "> 0"]),
    ("nan_tolerance", Edit(&[r#"simulation.integrator = "dopri5""#, "simulation.rtol = nan"]),
        &["simulation.rtol = nan"]),
    ("smallest_step_beyond_the_run", Edit(&[
        r#"simulation.integrator = "dopri5""#, "simulation.h_min = 1.0"]),
        &["simulation.h_min = 1", "simulation.duration"]),
    // dopri5 does not use dt, but a NaN in the file is a mistake all the same.
    ("nan_step_beside_an_adaptive_integrator", Edit(&[
        r#"simulation.integrator = "dopri5""#, "simulation.dt = nan"]),
        &["simulation.dt = nan"]),
    ("zero_step_limit", Edit(&[r#"simulation.integrator = "dopri5""#, "simulation.max_steps = 0"]),
        &["simulation.max_steps = 0"]),
    ("p1_equal_to_one", Edit(&["controller.observer.p1 = 1.0"]),
        &["controller.observer.p1 = 1", "(0, 1)"]),
    ("p1_above_one", Edit(&["controller.observer.p1 = 1.5"]),
        &["controller.observer.p1 = 1.5", "(0, 1)"]),
    ("q1_not_above_one", Edit(&["controller.observer.q1 = 1.0"]),
        &["controller.observer.q1 = 1", "> 1"]),
    ("zero_gain", Edit(&["controller.k = [5.0, 0.0]"]), &["controller.k[1] = 0", "> 0"]),
    ("gains_of_the_wrong_length", Edit(&["controller.k = [5.0, 5.0, 5.0]"]),
        &["controller.k", "needs 2 entries", "has 3"]),
    ("gains_so_large_the_control_overflows_at_the_start", Edit(&["controller.k = [1e300, 1e300]"]),
        &["controller", "non-finite control at t = 0"]),
    ("zero_dead_zone_slope", Edit(&["actuator.slope = 0.0"]), &["actuator.slope = 0"]),
    ("saturation_limits_reversed", Edit(&[
        r#"actuator.kind = "saturation""#, "actuator.slope", "actuator.right", "actuator.left",
        "actuator.min = 2.0", "actuator.max = -2.0"]),
        &["actuator.min = 2", "actuator.max = -2"]),
    ("no_fuzzy_sets", Edit(&["controller.fuzzy.centres = []"]),
        &["controller.fuzzy.centres = []", "centres"]),
    ("chain_order_too_high", Edit(&[
        r#"plant.kind = "chain""#, "plant.order = 9", r#"plant.f = "0""#]),
        &["plant.order = 9", "2..=8"]),
    ("zero_sampling_rate", Edit(&["sampled.rate = 0.0"]), &["sampled.rate = 0", "> 0"]),
    // T_s = 1/3 s is not a whole number of 1e-4 s steps, nor does it divide 0.01 s.
    ("sampling_period_not_dividing_the_records", Edit(&["sampled.rate = 3.0"]),
        &["sampled.rate = 3", "record_interval"]),
    ("sampling_period_longer_than_the_run", Edit(&["sampled.rate = 1.0"]),
        &["sampled.rate = 1", "simulation.duration"]),
    // T_s = 1/1500 s holds no whole number of 1e-4 s steps.
    ("step_not_dividing_the_sampling_period", Edit(&[
        "sampled.rate = 1500.0", "simulation.record_interval = 0.02"]),
        &["simulation.dt", "sampled.rate"]),
    ("negative_noise", Edit(&["sampled.rate = 1000.0", "sampled.noise_std = [-1.0, 0.0]"]),
        &["sampled.noise_std[0] = -1", ">= 0"]),
    // --------------------------------------------------------------------------------------------
    // The baselines' parameters (each case first drops the proposed controller's keys)
    ("ppc_lc_zero_gain", Edit(&[r#"controller.kind = "ppc-lc""#, "controller.tau",
        "controller.observer.p1", "controller.observer.q1", "controller.k = [1.0, 0.0]"]),
        &["controller.k[1] = 0", "> 0"]),
    ("ppc_lc_widths_of_the_wrong_length", Edit(&[r#"controller.kind = "ppc-lc""#,
        "controller.tau", "controller.observer.p1", "controller.observer.q1",
        "controller.rho0 = [1.0, 2.0]"]),
        &["controller.rho0", "needs 1 entries", "has 2"]),
    ("funnel_zero_gain", Edit(&[r#"controller.kind = "funnel""#, "controller.k", "controller.tau",
        "controller.observer.p1", "controller.observer.q1", "controller.gain = 0.0"]),
        &["controller.gain = 0", "> 0"]),
    ("adrc_negative_bandwidth", Edit(&[r#"controller.kind = "adrc""#, "controller.k",
        "controller.tau", "controller.observer.p1", "controller.observer.q1",
        "controller.omega_c = -2.0"]),
        &["controller.omega_c = -2", "> 0"]),
    ("smc_zero_boundary_layer", Edit(&[r#"controller.kind = "smc""#, "controller.k",
        "controller.tau", "controller.observer.p1", "controller.observer.q1",
        "controller.boundary = 0.0"]),
        &["controller.boundary = 0", "> 0"]),
    ("sta_nan_gain", Edit(&[r#"controller.kind = "sta""#, "controller.k", "controller.tau",
        "controller.observer.p1", "controller.observer.q1", "controller.k2 = nan"]),
        &["controller.k2 = nan", "> 0"]),
    ("pid_zero_filter", Edit(&[r#"controller.kind = "pid""#, "controller.k", "controller.tau",
        "controller.observer.p1", "controller.observer.q1", "controller.filter = 0.0"]),
        &["controller.filter = 0", "> 0"]),
    ("pid_one_limit_only", Edit(&[r#"controller.kind = "pid""#, "controller.k", "controller.tau",
        "controller.observer.p1", "controller.observer.q1", "controller.mu_max = 10.0"]),
        &["controller.mu_min", "give both limits or neither"]),
    ("pid_key_of_another_kind", Edit(&[r#"controller.kind = "pid""#, "controller.tau",
        "controller.observer.p1", "controller.observer.q1"]),
        &["controller.k", "is not used for kind = \"pid\"", "kp, ki, kd"]),
    ("observer_of_a_baseline", Edit(&[r#"controller.kind = "adrc""#, "controller.k",
        "controller.tau"]),
        &["controller.observer.p1", "is not used for kind = \"adrc\""]),
    ("unknown_controller_kind", Edit(&[r#"controller.kind = "lqr""#]),
        &["controller.kind", "lqr", "ppc-lc"]),
    // --------------------------------------------------------------------------------------------
    // The funnel and e(0)
    ("initial_error_outside_the_funnel", Edit(&["plant.initial_state = [7.0, 0.2]"]),
        &["plant.initial_state", "e(0)", "= 7", "(3.6, 6.4)"]),
    ("funnel_that_excludes_the_initial_error", Edit(&["controller.funnel.upper0 = 4.0"]),
        &["plant.initial_state", "e(0)", "= 5", "(3.6, 4)"]),
    ("funnel_bounds_reversed", Edit(&["controller.funnel.lower0 = 7.0"]),
        &["controller.funnel.lower0 = 7", "upper0"]),
    // --------------------------------------------------------------------------------------------
    // Expressions
    ("expression_with_an_unknown_variable", Edit(&[r#"disturbance.d = "sin(t) + x3""#]),
        &["disturbance.d", "x3", "unknown variable", "column 10"]),
    ("reference_using_a_state", Edit(&[r#"reference.yd = "x1""#]),
        &["reference.yd", "unknown variable `x1`", "allowed: t"]),
    ("expression_dividing_by_zero", Edit(&[r#"disturbance.d = "1/(t - t)""#]),
        &["disturbance.d", "1/(t - t)", "inf"]),
    ("reference_infinite_at_zero", Edit(&[r#"reference.yd = "1/t""#]),
        &["reference.yd", "1/t", "inf"]),
    // sqrt(t) is 0 at t = 0, but its derivative 1/(2 sqrt(t)) is not finite.
    ("reference_whose_derivative_is_infinite", Edit(&[r#"reference.yd = "sqrt(t)""#]),
        &["reference.yd", "sqrt(t)", "derivative", "inf"]),
    ("logarithm_of_a_negative_number", Edit(&[
        r#"plant.kind = "chain""#, "plant.order = 2", r#"plant.f = "ln(x1 - 10)""#]),
        &["plant.f", "ln(x1 - 10)", "NaN"]),
    ("expression_syntax_error", Edit(&[r#"reference.yd = "sin(t""#]),
        &["reference.yd", "unclosed `(`"]),
    ("empty_expression", Edit(&[r#"disturbance.d = """#]), &["disturbance.d", "empty expression"]),
    ("expression_with_an_unknown_name_lists_the_parameters", Edit(&[
        "parameters.amp = 3.0", r#"disturbance.d = "ampl*sin(t)""#]),
        &["disturbance.d", "unknown variable `ampl`", "allowed: t, x1, x2, amp"]),
    // --------------------------------------------------------------------------------------------
    // [parameters]
    ("parameter_named_like_a_state", Edit(&["parameters.x1 = 1.0"]),
        &["parameters.x1 = 1", "is a variable", "t, x1, x2"]),
    ("parameter_named_like_a_constant", Edit(&["parameters.pi = 3.0"]),
        &["parameters.pi = 3", "the constant `pi`"]),
    ("parameter_named_like_a_function", Edit(&["parameters.sin = 1.0"]),
        &["parameters.sin = 1", "the function `sin`"]),
    ("parameter_name_not_a_name", Edit(&[r#"parameters."2a" = 1.0"#]),
        &["parameters.2a = 1", "not a name"]),
    ("infinite_parameter", Edit(&["parameters.a = inf"]), &["parameters.a = inf", "must be finite"]),
    ("parameter_as_string", Edit(&[r#"parameters.a = "ten""#]),
        &["parameters.a", "ten", "expected a number"]),
    // --------------------------------------------------------------------------------------------
    // Command lines
    ("no_plots_twice", Flags(&["--no-plots", "--no-plots"]),
        &["--no-plots", "cannot be used multiple times"]),
    ("unknown_flag", Flags(&["--plots"]), &["--plots"]),
    ("set_without_equals", Args(&["--set", "simulation.dt"]),
        &["--set", "simulation.dt", "key=value"]),
    ("set_on_a_value_that_is_not_a_table", Args(&["--set", "plant.kind.x=1"]),
        &["plant.kind", "one-link", "is not a table"]),
    ("set_with_an_empty_key_part", Args(&["--set", "simulation..dt=1"]),
        &["simulation..dt=1", "empty part"]),
    ("set_of_an_unknown_key", Args(&["--set", "simulation.dtt=1e-4"]),
        &["simulation.dtt", "did you mean `dt`"]),
    ("set_of_a_bad_value", Args(&["--set", "controller.ts=nan"]), &["controller.ts = nan", "> 0"]),
    ("set_of_a_parameter_named_like_a_function", Args(&["--set", "parameters.exp=1"]),
        &["parameters.exp = 1", "the function `exp`"]),
    ("set_of_an_index_beyond_the_array", Args(&["--set", "plant.initial_state.2=1"]),
        &["plant.initial_state = [5.0, 0.2]", "has 2 elements", "indices 0..=1"]),
    ("set_of_an_index_into_a_number", Args(&["--set", "controller.ts.0=3"]),
        &["controller.ts = 15", "is not a table or an array"]),
    ("verify_threshold_without_verify", Flags(&["--verify-threshold", "1e-3"]), &["--verify"]),
    ("negative_verify_threshold", Flags(&["--verify", "--verify-threshold=-1"]),
        &["--verify-threshold", "-1", "> 0"]),
];

/// Writes the case's scenario in `dir`, then checks that `ppctl check` and `ppctl run` (or only
/// `run`, for flags) refuse it naming `needles`, and the file's name in any scenario message.
fn refuse_scenario((_, input, needles): &ScenarioCase, dir: &Path) -> Result<(), String> {
    let base = scenario(&[]);
    let text: Vec<u8> = match input {
        Edit(edits) => scenario(edits).into_bytes(),
        Cut(marker) => {
            let cut = base
                .find(marker)
                .expect("the marker is in the base scenario");
            base.as_bytes()[..cut + marker.len()].to_vec()
        }
        Bytes(bytes) => bytes.to_vec(),
        Args(_) | Flags(_) => base.into_bytes(),
    };
    let file = dir.join("scenario.toml");
    std::fs::write(&file, text).unwrap();
    let (file, out) = (file.to_str().unwrap(), dir.join("out"));
    let run = ["run", file, "--out", out.to_str().unwrap()];
    if let Flags(flags) = input {
        return expect_bad(dir, &[&run[..], flags].concat(), Some(&out), needles);
    }
    let extra: &[&str] = if let Args(args) = input { args } else { &[] };
    expect_bad(dir, &[&["check", file], extra].concat(), None, needles)?;
    let run = [&run[..], &["--no-plots"], extra].concat();
    expect_bad(dir, &run, Some(&out), needles)?;
    if needles.iter().any(|n| n.contains("scenario.toml")) {
        Ok(())
    } else {
        expect_bad(dir, &run, Some(&out), &["scenario.toml"])
    }
}

#[test]
fn every_bad_scenario_is_refused() {
    run_all(SCENARIOS, |case| case.0, refuse_scenario);
}

// ---------------------------------------------------------------------------------------------
// Command lines in a prepared folder

/// A command line run in the case's folder. In `args`, `out`, `absent` and `needles`, `{dir}`
/// stands for that folder and `{pid}` for this process's id.
struct CommandCase {
    name: &'static str,
    /// Whether the base scenario is written as `{dir}/scenario.toml` first.
    scenario: bool,
    /// Paths below `{dir}` created first, with their contents (a path ending in `/` is a
    /// folder); each file must still hold its contents afterwards.
    blockers: &'static [(&'static str, &'static str)],
    args: &'static [&'static str],
    /// A folder that must hold no file afterwards.
    out: Option<&'static str>,
    /// Paths that must not exist afterwards.
    absent: &'static [&'static str],
    needles: &'static [&'static str],
}

impl CommandCase {
    const NONE: CommandCase = CommandCase {
        name: "",
        scenario: false,
        blockers: &[],
        args: &[],
        out: None,
        absent: &[],
        needles: &[],
    };
}

const COMMANDS: &[CommandCase] = &[
    CommandCase {
        name: "missing_file_check",
        args: &["check", "{dir}/no-such-scenario.toml"],
        needles: &["{dir}/no-such-scenario.toml", "cannot read"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "missing_file_run",
        args: &["run", "{dir}/no-such-scenario.toml", "--out", "{dir}/out"],
        out: Some("{dir}/out"),
        needles: &["{dir}/no-such-scenario.toml", "cannot read"],
        ..CommandCase::NONE
    },
    // Without --out, the default folder runs/<stem> is not created either.
    CommandCase {
        name: "missing_file_run_to_the_default_folder",
        args: &["run", "{dir}/no-such-scenario.toml"],
        out: Some("{dir}/runs"),
        absent: &["{dir}/runs"],
        needles: &["{dir}/no-such-scenario.toml"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "scenario_is_a_directory",
        args: &["check", "{dir}"],
        needles: &["{dir}", "cannot read"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "unknown_subcommand",
        args: &["simulate", "x.toml"],
        needles: &["simulate"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "missing_scenario",
        args: &["run"],
        out: Some("{dir}/runs"),
        needles: &["<SCENARIO>"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "check_takes_no_out",
        args: &["check", "x.toml", "--out", "o"],
        needles: &["--out"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "output_folder_under_a_regular_file",
        scenario: true,
        blockers: &[("file.txt", "not a folder")],
        args: &[
            "run",
            "{dir}/scenario.toml",
            "--out",
            "{dir}/file.txt/sub",
            "--no-plots",
        ],
        needles: &["{dir}/file.txt/sub", "cannot create output directory"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "output_folder_in_proc",
        scenario: true,
        args: &[
            "run",
            "{dir}/scenario.toml",
            "--out",
            "/proc/ppctl-bad-inputs-{pid}",
            "--no-plots",
        ],
        absent: &["/proc/ppctl-bad-inputs-{pid}"],
        needles: &[
            "/proc/ppctl-bad-inputs-{pid}",
            "cannot create output directory",
        ],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "output_folder_is_a_regular_file",
        scenario: true,
        blockers: &[("out", "not a folder")],
        args: &[
            "run",
            "{dir}/scenario.toml",
            "--out",
            "{dir}/out",
            "--no-plots",
        ],
        needles: &["{dir}/out", "cannot create output directory"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "reproduce_into_a_regular_file",
        blockers: &[("figures", "not a folder")],
        args: &["reproduce", "--out", "{dir}/figures"],
        needles: &["{dir}/figures", "cannot create output directory"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "output_folder_that_exists_but_cannot_be_written",
        scenario: true,
        args: &["run", "{dir}/scenario.toml", "--out", "/proc", "--no-plots"],
        needles: &["/proc"],
        ..CommandCase::NONE
    },
    CommandCase {
        name: "output_file_name_taken_by_a_folder",
        scenario: true,
        blockers: &[("out/trajectory.csv/", "")],
        args: &[
            "run",
            "{dir}/scenario.toml",
            "--out",
            "{dir}/out",
            "--no-plots",
        ],
        out: Some("{dir}/out"),
        needles: &["trajectory.csv"],
        ..CommandCase::NONE
    },
];

/// Prepares `dir` for `case`, runs it and checks what it leaves.
fn refuse_command(case: &CommandCase, dir: &Path) -> Result<(), String> {
    let fill = |s: &str| {
        s.replace("{dir}", dir.to_str().unwrap())
            .replace("{pid}", &std::process::id().to_string())
    };
    if case.scenario {
        std::fs::write(dir.join("scenario.toml"), scenario(&[])).unwrap();
    }
    for (path, contents) in case.blockers {
        match path.strip_suffix('/') {
            Some(folder) => std::fs::create_dir_all(dir.join(folder)).unwrap(),
            None => std::fs::write(dir.join(path), contents).unwrap(),
        }
    }
    let args: Vec<String> = case.args.iter().map(|a| fill(a)).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let needles: Vec<String> = case.needles.iter().map(|n| fill(n)).collect();
    let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
    let out = case.out.map(|o| PathBuf::from(fill(o)));
    expect_bad(dir, &args, out.as_deref(), &needles)?;
    for (path, contents) in case.blockers.iter().filter(|(p, _)| !p.ends_with('/')) {
        let now = std::fs::read_to_string(dir.join(path)).unwrap_or_default();
        if now != *contents {
            return Err(format!("{path} was changed to {now:?}"));
        }
    }
    match case
        .absent
        .iter()
        .map(|p| fill(p))
        .find(|p| Path::new(p).exists())
    {
        Some(p) => Err(format!("{p} was created")),
        None => Ok(()),
    }
}

#[test]
fn every_bad_command_line_is_refused() {
    run_all(COMMANDS, |case| case.name, refuse_command);
}
