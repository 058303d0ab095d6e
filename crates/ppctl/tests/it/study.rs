//! `ppctl study` end to end: outputs, determinism across thread counts, an interrupted study
//! resumed, and bad study input refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

use crate::common::{ppctl_command as ppctl, scenarios};

fn temp_dir(tag: &str) -> PathBuf {
    crate::common::temp_dir("study", tag)
}

/// Writes a study of the paper's proposed case into `dir` and returns its path.
fn write_study(dir: &Path, duration: f64, runs: u64, vary: &str) -> PathBuf {
    write_study_dt(dir, duration, 1e-3, runs, vary)
}

/// As [`write_study`], at the step `dt`.
fn write_study_dt(dir: &Path, duration: f64, dt: f64, runs: u64, vary: &str) -> PathBuf {
    let scenario = scenarios().join("paper-proposed.toml");
    let text = format!(
        "scenario = {:?}\n[study]\nseed = 11\nruns = {runs}\nset = [\"simulation.duration={duration}\", \"simulation.dt={dt:e}\"]\n[study.vary]\n{vary}\n",
        scenario.display().to_string()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run(args: &[&str]) -> Output {
    ppctl().args(args).output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

const VARY: &str =
    "\"controller.ts\" = { grid = [3.0, 15.0] }\n\"plant.mass\" = { uniform = [0.8, 1.2] }";

#[test]
fn a_study_writes_its_results_the_same_for_any_thread_count() {
    let dir = temp_dir("threads");
    let study = write_study(&dir, 3.0, 4, VARY);
    let (one, two) = (dir.join("one"), dir.join("two"));
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let o = run(&[
            "study",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
            "--keep-trajectories",
            "2",
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    let kept: Vec<_> = std::fs::read_dir(one.join("worst")).unwrap().collect();
    assert_eq!(kept.len(), 2, "two worst runs kept");
    for d in kept {
        let csv = std::fs::read_to_string(d.unwrap().path().join("trajectory.csv")).unwrap();
        assert!(csv.starts_with("t,") && csv.lines().count() > 100);
    }
    for f in ["runs.csv", "runs.parquet", "summary.md"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(two.join(f)).unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }
    let csv = std::fs::read_to_string(one.join("runs.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "run",
        "seed",
        "controller.ts",
        "plant.mass",
        "outcome",
        "reason",
        "funnel_left_at",
        "ended_at",
        "stage",
        "actuator_slope",
        "controller_slope",
        "partial",
        "min_funnel_margin",
        "steps",
    ] {
        assert!(header.contains(&col), "no column {col}: {header:?}");
    }
    assert_eq!(lines.count(), 8);
    assert!(csv.contains(",kept,"));
    for f in [
        "summary.json",
        "envelope.png",
        "envelope.svg",
        "histograms.png",
        "margin-vs-controller-ts.png",
        "study.json",
        "runs.jsonl",
    ] {
        assert!(one.join(f).exists(), "missing {f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"], 8);
    assert_eq!(summary["cells"].as_array().unwrap().len(), 2);
    assert!(summary["worst"]["replay"]
        .as_str()
        .unwrap()
        .starts_with("ppctl run "));
    // The same folder again without --resume is refused; with it there is nothing to do.
    let again = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        one.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again));
    assert!(text(&again).contains("--resume"));
    let resumed = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        one.to_str().unwrap(),
        "--resume",
    ]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert!(text(&resumed).contains("0 to run"), "{}", text(&resumed));
}

/// A study of 40 runs of about a tenth of a second each, so that a kill or a Ctrl-C lands in
/// the middle.
fn slow_study(dir: &Path) -> PathBuf {
    write_study_dt(
        dir,
        6.0,
        1e-4,
        40,
        "\"plant.mass\" = { uniform = [0.8, 1.2] }",
    )
}

/// The runs in a journal.
fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).map_or(0, |t| t.lines().count())
}

/// Starts `study` on one thread into `out`, its output piped, and returns once its journal
/// holds `runs` finished runs.
fn start_study(study: &Path, out: &Path, runs: usize) -> std::process::Child {
    let child = ppctl()
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
            "--no-plots",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let journal = out.join("runs.jsonl");
    let start = Instant::now();
    while lines(&journal) < runs && start.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

/// Killed (SIGKILL) in the middle, the study keeps its finished runs; `--resume` completes it,
/// and the result is the uninterrupted study's.
#[test]
fn a_killed_study_resumes_to_the_uninterrupted_result() {
    let dir = temp_dir("kill");
    let study = slow_study(&dir);
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    let o = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));

    let mut child = start_study(&study, &killed, 3);
    let journal = killed.join("runs.jsonl");
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = lines(&journal);
    assert!(kept >= 3, "the journal kept {kept} runs");
    assert!(
        kept < 40,
        "the study finished before it was killed; make it longer"
    );
    assert!(
        !killed.join("runs.csv").exists(),
        "no results before every run is done"
    );

    // As a kill in the middle of writing a line would leave it: cut short, without its end.
    let mut journal_text = std::fs::read_to_string(&journal).unwrap();
    let complete = journal_text
        .lines()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        .count();
    journal_text.push_str("{\"run\": 39, \"seed\"");
    std::fs::write(&journal, journal_text).unwrap();
    let o = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        killed.to_str().unwrap(),
        "--resume",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains(&format!("({complete} done")),
        "{}",
        text(&o)
    );
    for f in ["runs.csv", "runs.parquet", "summary.md"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(killed.join(f)).unwrap(),
            "{f}: resumed differs from uninterrupted"
        );
    }
}

#[test]
fn bad_study_input_is_exit_2_naming_the_key() {
    let dir = temp_dir("bad");
    let cases: [(&str, &str); 5] = [
        ("\"controller.tss\" = { grid = [3.0] }", "controller.tss"),
        ("\"controller.ts\" = { grid = [] }", "at least one value"),
        ("\"controller.ts\" = { normal = [3.0, -1.0] }", "std >= 0"),
        (
            "\"simulation.integrator\" = { uniform = [0.0, 1.0] }",
            "simulation.integrator",
        ),
        (
            "\"controller\" = { grid = [\"nope\"] }",
            "no [controllers.*] table",
        ),
    ];
    for (i, (vary, fragment)) in cases.iter().enumerate() {
        let sub = dir.join(format!("case{i}"));
        std::fs::create_dir_all(&sub).unwrap();
        let study = write_study(&sub, 1.0, 2, vary);
        let o = run(&[
            "study",
            study.to_str().unwrap(),
            "--out",
            sub.join("out").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{vary}: {}", text(&o));
        assert!(text(&o).contains(fragment), "{vary}: {}", text(&o));
    }
    // A folder holding another study.
    let study = write_study(&dir, 1.0, 2, VARY);
    let out = dir.join("out");
    let o = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let other = write_study(&dir.join("case0"), 1.0, 3, VARY);
    let o = run(&[
        "study",
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("another study"), "{}", text(&o));
    let o = run(&["study", study.to_str().unwrap(), "--threads", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn runs_that_fail_are_rows_not_a_failed_study() {
    let dir = temp_dir("rows");
    // t_s drawn around 0.5 with a tail below 0: those runs cannot start; and a tight funnel
    // (t_s = 0.2 is legal but the plant cannot follow) ends runs early.
    let study = write_study(&dir, 2.0, 6, "\"controller.ts\" = { normal = [0.5, 1.0] }");
    let out = dir.join("out");
    let o = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert!(csv.contains(",error,"), "{csv}");
}

/// Three shards run as separate processes, then merged, give the files of one process.
#[test]
fn three_shards_merged_equal_one_process() {
    let dir = temp_dir("shards");
    let study = write_study(&dir, 2.0, 5, VARY);
    let whole = dir.join("whole");
    let o = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let parts: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("part{k}"))).collect();
    let children: Vec<_> = parts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            ppctl()
                .args([
                    "study",
                    study.to_str().unwrap(),
                    "--out",
                    p.to_str().unwrap(),
                    "--shard",
                    &format!("{}/3", k + 1),
                ])
                .output()
        })
        .collect();
    for c in children {
        let c = c.unwrap();
        assert!(c.status.success(), "{}", text(&c));
    }
    // Slurm's variables choose the share as --shard does.
    let slurm = dir.join("slurm");
    let o = ppctl()
        .args([
            "study",
            study.to_str().unwrap(),
            "--out",
            slurm.to_str().unwrap(),
        ])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_ARRAY_TASK_MIN", "1")
        .output()
        .unwrap();
    assert!(text(&o).contains("part 2/3"), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(slurm.join("runs.jsonl"))
            .unwrap()
            .lines()
            .count(),
        std::fs::read_to_string(parts[1].join("runs.jsonl"))
            .unwrap()
            .lines()
            .count()
    );

    let merged = dir.join("merged");
    let mut args = vec!["study", "merge"];
    let names: Vec<String> = parts
        .iter()
        .map(|p| p.to_str().unwrap().to_string())
        .collect();
    args.extend(names.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = run(&args);
    assert!(o.status.success(), "{}", text(&o));
    for f in ["runs.csv", "runs.parquet", "summary.md", "study.json"] {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f}: merged differs from one process"
        );
    }
    // A missing share, a share given twice, another study's part: refused.
    let o = run(&[
        "study",
        "merge",
        &names[0],
        &names[1],
        "--out",
        dir.join("m2").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("3/3 are missing") || text(&o).contains("missing"),
        "{}",
        text(&o)
    );
    let o = run(&[
        "study",
        "merge",
        &names[0],
        &names[0],
        &names[2],
        "--out",
        dir.join("m3").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let other = write_study(&dir.join("whole"), 2.0, 4, VARY);
    let other_part = dir.join("other-part");
    let o = run(&[
        "study",
        other.to_str().unwrap(),
        "--out",
        other_part.to_str().unwrap(),
        "--shard",
        "3/3",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = run(&[
        "study",
        "merge",
        &names[0],
        &names[1],
        other_part.to_str().unwrap(),
        "--out",
        dir.join("m4").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("another study"), "{}", text(&o));
    for bad in ["0/3", "4/3", "2", "a/3"] {
        let o = run(&[
            "study",
            study.to_str().unwrap(),
            "--shard",
            bad,
            "--out",
            dir.join("bad").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "--shard {bad}: {}", text(&o));
    }
}

/// A controller axis over the proposed method and a baseline: a figure set a controller (its
/// envelope in its own funnel, its histograms), and the baseline that runs on after leaving the
/// funnel counted complete but not kept.
#[test]
fn a_controller_axis_gets_figures_a_controller_and_counts_kept_runs() {
    let dir = temp_dir("controllers");
    let scenario = scenarios().join("paper-proposed.toml");
    let file = format!(
        "scenario = {:?}\n[controllers.proposed]\nkind = \"proposed\"\n[controllers.pid]\nkind = \"pid\"\n\
         [study]\nruns = 2\nset = [\"simulation.duration=2\", \"simulation.dt=1e-3\"]\n\
         [study.vary]\n\"controller\" = {{ grid = [\"proposed\", \"pid\"] }}\n\"plant.mass\" = {{ uniform = [0.9, 1.1] }}\n",
        scenario.display().to_string()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, file).unwrap();
    let out = dir.join("out");
    let o = run(&[
        "study",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "envelope.png",
        "envelope-proposed.png",
        "envelope-pid.svg",
        "histograms-proposed.png",
        "histograms-pid.png",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // One summary a controller: its kept rate with the Wilson interval, its outcomes and its
    // worst run, beside the pooled total.
    let of = |name: &str| {
        summary["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["controller"] == name)
            .unwrap()
            .clone()
    };
    let (proposed, pid) = (of("proposed"), of("pid"));
    assert_eq!(proposed["summary"]["funnel_kept"]["count"], 2);
    assert_eq!(proposed["summary"]["outcomes"]["kept"], 2);
    assert_eq!(pid["summary"]["funnel_kept"]["count"], 0);
    assert_eq!(
        pid["summary"]["outcomes"]["left"], 2,
        "complete, but out of the funnel"
    );
    let low = pid["summary"]["funnel_kept"]["high"].as_f64().unwrap();
    assert!(
        low > 0.0 && low < 1.0,
        "0 of 2 has a Wilson interval (0, {low})"
    );
    assert_eq!(pid["worst"]["outcome"], "left");
    assert!(pid["worst"]["replay"]
        .as_str()
        .unwrap()
        .starts_with("ppctl run "));
    assert_eq!(summary["all"]["funnel_kept"]["of"], 4);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        md.contains("## By controller") && md.contains("## Total, every controller pooled"),
        "{md}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ctrl-C (SIGINT) stops taking runs, keeps the finished ones and says how to resume.
#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_resume() {
    let dir = temp_dir("sigint");
    let study = slow_study(&dir);
    let out = dir.join("out");
    let child = start_study(&study, &out, 2);
    let journal = out.join("runs.jsonl");
    let sent = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("interrupted") && msg.contains("--resume"),
        "{msg}"
    );
    let kept = lines(&journal);
    assert!((2..40).contains(&kept), "{kept} runs kept");
    assert!(
        !out.join("runs.csv").exists(),
        "no results of a partial study"
    );
    let resumed = run(&[
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--resume",
    ]);
    assert!(resumed.status.success(), "{}", text(&resumed));
    assert_eq!(lines(&journal), 40);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A resume into a folder of another study names the keys in which they differ.
#[test]
fn a_resume_of_another_study_names_the_keys_that_differ() {
    let dir = temp_dir("other");
    let study = write_study(&dir, 1.0, 2, "\"plant.mass\" = { uniform = [0.8, 1.2] }");
    let out = dir.join("out");
    let args = [
        "study",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ];
    assert!(run(&args).status.success());
    let again = run(&[&args[..], &["--resume", "--set", "study.runs=3"]].concat());
    let msg = text(&again);
    assert_eq!(again.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("holds another study") && msg.contains("`study.runs`"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
