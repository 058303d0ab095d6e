//! The command line end to end: exit codes, the files written, reproducibility.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ppctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ppctl"))
        .args(args)
        .output()
        .expect("ppctl runs")
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
        .display()
        .to_string()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ppctl-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn run_writes_trajectory_metrics_and_plots() {
    let out = temp_dir("run");
    let o = ppctl(&[
        "run",
        &scenario("third-order-chain.toml"),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "simulation.duration=6",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,x1,x2,x3,yd,e,lower,upper,mu,u,fbar,fhat"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 1 + 601);
    let m = json(&out.join("metrics.json"));
    assert_eq!(m["status"], "complete");
    assert!(m["max_abs_error_after_ts"].as_f64().unwrap() < 0.05);
    assert_eq!(
        m["parameters"]["controller"]["k"],
        serde_json::json!([2.0, 2.0, 2.0])
    );
    assert_eq!(m["parameters"]["simulation"]["duration"], 6.0);
    assert!(out.join("overview.png").exists() && out.join("overview.svg").exists());
}

#[test]
fn a_run_that_leaves_the_funnel_exits_1_and_says_incomplete() {
    let out = temp_dir("fail");
    // Saturated at ±1 the actuator cannot hold the link against gravity (`key=` removes the
    // dead-zone's keys, which saturation does not use).
    let o = Command::new(env!("CARGO_BIN_EXE_ppctl"))
        .args([
            "run",
            &scenario("paper-proposed.toml"),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--no-plots", "--set", "actuator.kind=saturation"])
        .args(["--set", "actuator.min=-1", "--set", "actuator.max=1"])
        .args([
            "--set",
            "actuator.slope=",
            "--set",
            "actuator.right=",
            "--set",
            "actuator.left=",
        ])
        .args(["--set", "controller.slope=5"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("funnel violated at t = "), "{stderr}");
    let m = json(&out.join("metrics.json"));
    assert_eq!(m["status"], "incomplete");
    assert!(m["reason"].as_str().unwrap().contains("funnel violated"));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(csv.lines().count() > 2);
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
}

#[test]
fn check_prints_every_default() {
    let o = ppctl(&["check", &scenario("one-link-expression.toml")]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for key in [
        "duration = 30.0",
        "p1 = ",
        "tau = [20.0]",
        "rules = \"paired\"",
        "lower0 = 3.6",
    ] {
        assert!(text.contains(key), "missing {key} in\n{text}");
    }
}

#[test]
fn two_runs_with_noise_are_byte_identical() {
    let (a, b) = (temp_dir("rep-a"), temp_dir("rep-b"));
    for d in [&a, &b] {
        let o = ppctl(&[
            "run",
            &scenario("third-order-sampled.toml"),
            "--out",
            d.to_str().unwrap(),
            "--set",
            "simulation.duration=4",
        ]);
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
    let o = ppctl(&[
        "run",
        &scenario("third-order-sampled.toml"),
        "--out",
        c.to_str().unwrap(),
        "--no-plots",
        "--set",
        "simulation.duration=4",
        "--set",
        "sampled.seed=8",
    ]);
    assert!(o.status.success());
    assert_ne!(
        std::fs::read(a.join("trajectory.csv")).unwrap(),
        std::fs::read(c.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn verify_reports_the_change_of_e() {
    let out = temp_dir("verify");
    let o = ppctl(&[
        "run",
        &scenario("paper-proposed.toml"),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--verify",
        "--set",
        "simulation.duration=5",
    ]);
    assert!(o.status.success());
    let v = &json(&out.join("metrics.json"))["verification"];
    assert_eq!(v["passed"], true);
    assert!(v["max_error_difference"].as_f64().unwrap() < 1e-6);
    // Qiu's sign-function loop does not converge in dt: the warning says so.
    let o = ppctl(&[
        "run",
        &scenario("paper-qiu.toml"),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--verify",
        "--set",
        "simulation.duration=5",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: verify"));
    assert_eq!(
        json(&out.join("metrics.json"))["verification"]["passed"],
        false
    );
}

#[test]
fn a_failed_rerun_leaves_no_stale_claim_of_success() {
    let out = temp_dir("stale");
    let dir = out.to_str().unwrap();
    let ok = ppctl(&[
        "run",
        &scenario("paper-proposed.toml"),
        "--out",
        dir,
        "--no-plots",
        "--set",
        "simulation.duration=1",
    ]);
    assert!(ok.status.success());
    assert_eq!(json(&out.join("metrics.json"))["status"], "complete");
    // The same folder, a run that leaves the funnel: the old "complete" must not survive.
    let fail = ppctl(&[
        "run",
        &scenario("one-link-expression.toml"),
        "--out",
        dir,
        "--no-plots",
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
    ]);
    assert_eq!(fail.status.code(), Some(1));
    assert_eq!(json(&out.join("metrics.json"))["status"], "incomplete");
}
