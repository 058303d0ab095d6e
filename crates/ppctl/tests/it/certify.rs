//! `ppctl certify` end to end: N before any run, the statement or its refusal with its exit
//! code, a known violation share held by the interval, the numerical check, and shards and a
//! resume that give the single run's files byte for byte.

use crate::common::{ppctl, temp_dir, text};
use std::path::{Path, PathBuf};

/// A second-order chain under the proposed law: its funnel ±0.5 → ±0.05 by t_s = 2, so
/// e(0) = x1(0) above 0.5 cannot start.
const PLANT: &str = include_str!("../data/chain2.toml");

/// Writes the plant, a study drawing `x1(0)` from `U(lo, hi)` with `set`, and a certify file
/// with `certify` into `dir`; returns the certify file.
fn files(dir: &Path, lo: f64, hi: f64, set: &str, certify: &str) -> PathBuf {
    std::fs::write(dir.join("plant.toml"), PLANT).unwrap();
    std::fs::write(
        dir.join("study.toml"),
        format!(
            "scenario = \"plant.toml\"\n[study]\nseed = 1\nruns = 10\nset = [{set}]\n\
             [study.vary]\n\"plant.initial_state.0\" = {{ uniform = [{lo}, {hi}] }}\n"
        ),
    )
    .unwrap();
    let file = dir.join("certify.toml");
    std::fs::write(
        &file,
        format!("study = \"study.toml\"\n[certify]\n{certify}\n"),
    )
    .unwrap();
    file
}

fn certify(file: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "certify",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ppctl(&args)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn n_is_printed_before_any_run_and_a_dry_run_writes_nothing() {
    let dir = temp_dir("certify", "dry");
    let file = files(&dir, -0.3, 0.3, "", "epsilon = 0.05\nbeta = 1e-3\nseed = 2");
    let out = dir.join("out");
    let o = certify(&file, &out, &["--dry-run"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("ε = 0.05, β = 1e-3, k = 0: N = 135 samples, seed 2"),
        "{}",
        text(&o)
    );
    assert!(text(&o).contains("dry run: 135 runs"), "{}", text(&o));
    assert!(!out.exists(), "a dry run writes nothing");
    // k = 2 needs 220 (the tail worked by hand in ppctl_lab::certify::bound).
    let o = certify(&file, &out, &["--dry-run", "--set", "certify.failures=2"]);
    assert!(text(&o).contains("k = 2: N = 220 samples"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_known_share_of_violations_is_refused_and_its_interval_holds_it() {
    // x1(0) ~ U(-0.5, 0.75): the share p = 0.25 / 1.25 = 0.2 starts above the funnel's 0.5.
    let dir = temp_dir("certify", "share");
    let file = files(&dir, -0.5, 0.75, "", "epsilon = 0.1\nbeta = 1e-3\nseed = 2");
    let out = dir.join("out");
    let o = certify(&file, &out, &[]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "refused at ε = 0.1 < p: {}",
        text(&o)
    );
    let c = json(&out.join("certificate.json"));
    assert_eq!(c["samples"], 66);
    assert_eq!(c["holds"], false);
    let violations = c["violations"].as_array().unwrap();
    assert!(!violations.is_empty());
    for v in violations {
        assert_eq!(v["outcome"], "error", "{v}");
        assert!(
            v["values"]["plant.initial_state.0"].as_f64().unwrap() > 0.5,
            "{v}"
        );
    }
    let (lo, hi) = (
        c["violation_interval"][0].as_f64().unwrap(),
        c["violation_interval"][1].as_f64().unwrap(),
    );
    assert!(lo < 0.2 && 0.2 < hi, "[{lo}, {hi}] holds p = 0.2");
    assert!(
        c["refused"]
            .as_str()
            .unwrap()
            .contains("did not keep the funnel"),
        "{c}"
    );
    // The earliest violation is worst.toml, and it replays as a run that cannot start.
    let r = ppctl(&[
        "run",
        out.join("worst.toml").to_str().unwrap(),
        "--no-plots",
        "--out",
        dir.join("worst").to_str().unwrap(),
    ]);
    assert!(!r.status.success(), "{}", text(&r));
    assert!(
        text(&r).contains("not strictly inside the funnel"),
        "{}",
        text(&r)
    );
    let md = std::fs::read_to_string(out.join("certificate.md")).unwrap();
    assert!(md.contains("**Refused.**"), "{md}");
    assert!(
        md.contains("It is not a worst case") || md.contains("not a worst case"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_certified_design_states_it_and_shards_and_a_resume_give_the_same_files() {
    let dir = temp_dir("certify", "shards");
    let file = files(&dir, -0.3, 0.3, "", "epsilon = 0.2\nbeta = 1e-2\nseed = 2");
    let whole = dir.join("whole");
    let o = certify(&file, &whole, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("With confidence 1 − β = 99 % (β = 0.01), a run drawn from this distribution leaves its funnel with probability at most ε = 0.2: 0 of 21 independent samples left it"),
        "{}",
        text(&o)
    );
    let c = json(&whole.join("certificate.json"));
    assert_eq!(c["holds"], true);
    assert_eq!(c["check"]["holds"], true);
    assert_eq!(c["check"]["passes"].as_array().unwrap().len(), 5);
    assert!(c["smallest_margin"]["margin"].as_f64().unwrap() > 0.0);
    assert_eq!(c["scenario_sha256"].as_str().unwrap().len(), 64);
    assert!(!whole.join("worst.toml").exists());
    assert!(whole.join("margins.png").exists());

    let parts: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("part-{k}"))).collect();
    for (k, part) in parts.iter().enumerate() {
        let share = format!("{}/3", k + 1);
        let o = certify(&file, part, &["--shard", &share]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains("ppctl certify merge"), "{}", text(&o));
    }
    let merged = dir.join("merged");
    let mut args = vec!["certify", "merge"];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = ppctl(&args);
    assert!(o.status.success(), "{}", text(&o));

    // A resume: the journal cut to its first 7 runs and the results removed.
    let resumed = dir.join("resumed");
    std::fs::create_dir_all(&resumed).unwrap();
    std::fs::copy(whole.join("study.json"), resumed.join("study.json")).unwrap();
    let journal = std::fs::read_to_string(whole.join("runs.jsonl")).unwrap();
    let cut: Vec<&str> = journal.lines().take(7).collect();
    std::fs::write(resumed.join("runs.jsonl"), cut.join("\n") + "\n").unwrap();
    let o = certify(&file, &resumed, &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a folder with runs needs --resume: {}",
        text(&o)
    );
    let o = certify(&file, &resumed, &["--resume"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("(7 done, 14 to run)"), "{}", text(&o));

    for name in [
        "certificate.json",
        "certificate.md",
        "runs.csv",
        "runs.parquet",
    ] {
        let want = std::fs::read(whole.join(name)).unwrap();
        assert!(
            want == std::fs::read(merged.join(name)).unwrap(),
            "merged {name}"
        );
        assert!(
            want == std::fs::read(resumed.join(name)).unwrap(),
            "resumed {name}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn margins_within_the_integrations_error_refuse_the_statement() {
    // Sliding mode with a thin boundary layer at dt = 0.01: its chatter is the step's. About a
    // third of the samples leave the funnel, which k = 8 of N = 21 allows (at ε = 0.6); of
    // those that keep it, the smallest margin is 1.5e-4 at dt = 0.01 and 0.034 ten times
    // finer, a move of 200 times itself. (Measured with this seed; the runs are deterministic.)
    let dir = temp_dir("certify", "check");
    let set = "\"controller.kind=smc\", \"controller.boundary=2e-4\", \"simulation.dt=0.01\", \"simulation.record_interval=0.01\"";
    let file = files(
        &dir,
        0.1,
        0.3,
        set,
        "epsilon = 0.6\nbeta = 0.05\nfailures = 8\nseed = 2",
    );
    let out = dir.join("out");
    let o = certify(&file, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("refused: the numerical check failed"),
        "{}",
        text(&o)
    );
    let c = json(&out.join("certificate.json"));
    let violations = c["violations"].as_array().unwrap().len();
    assert!(violations <= 8, "within the k allowed: {violations}");
    assert_eq!(c["check"]["holds"], false);
    assert_eq!(c["check"]["refinement"], "rk4 at dt = 0.01 → 1e-3");
    let failing = c["check"]["passes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["holds"] == false)
        .count();
    assert!(failing > 0, "{c}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let dir = temp_dir("certify", "bad");
    let file = files(&dir, -0.3, 0.3, "", "epsilon = 1.5\nbeta = 1e-3\nseed = 2");
    let o = certify(&file, &dir.join("out"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("certify.epsilon"), "{}", text(&o));
    assert!(text(&o).contains("must lie in (0, 1)"), "{}", text(&o));
    // The study's own seed.
    let o = certify(
        &file,
        &dir.join("out"),
        &["--set", "certify.epsilon=0.1", "--set", "certify.seed=1"],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("certify.seed"), "{}", text(&o));
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_shipped_certify_files_read_and_need_the_documented_samples() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../certify");
    for (file, n) in [
        ("paper-proposed-200hz.toml", 1375),
        ("paper-qiu-200hz.toml", 1375),
        ("third-order.toml", 342),
    ] {
        let o = ppctl(&["certify", dir.join(file).to_str().unwrap(), "--dry-run"]);
        assert!(o.status.success(), "{file}: {}", text(&o));
        assert!(
            text(&o).contains(&format!(": N = {n} samples")),
            "{file}: {}",
            text(&o)
        );
    }
}
