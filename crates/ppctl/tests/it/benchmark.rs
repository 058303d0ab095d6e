//! The benchmark's plants (`benchmarks/plants/`, docs/benchmark.md): every file is a scenario
//! `ppctl check` accepts, together they span orders 2 to 6, and on three whose defaults do not
//! keep their funnel a short `ppctl tune` finds a design that does. The whole table is
//! `benchmarks/table.py`'s, too slow for a test.

use crate::common::{ppctl, temp_dir, text};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn plants() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/plants");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn plant(name: &str) -> PathBuf {
    plants()
        .into_iter()
        .find(|p| p.file_stem().is_some_and(|s| s == name))
        .unwrap_or_else(|| panic!("no plant {name} in benchmarks/plants/"))
}

#[test]
fn every_plant_passes_check_and_the_plants_span_orders_2_to_6() {
    let files = plants();
    assert!(files.len() >= 8, "{} plants: {files:?}", files.len());
    let mut orders = BTreeSet::new();
    for file in &files {
        let path = file.to_str().unwrap();
        let o = ppctl(&["check", path]);
        assert!(o.status.success(), "{path}: {}", text(&o));
        let source = read(file);
        assert!(
            source.starts_with("# "),
            "{path} opens with a comment on what the plant is"
        );
        let doc: toml::Table = toml::from_str(&source).unwrap();
        // None is the paper's one-link arm: each is a chain of its own f.
        assert_eq!(doc["plant"]["kind"].as_str(), Some("chain"), "{path}");
        orders.insert(doc["plant"]["order"].as_integer().unwrap());
        // Its own funnel and preset time, not the paper's defaults.
        let controller = doc["controller"].as_table().unwrap();
        assert!(controller.contains_key("ts"), "{path}");
        let funnel = controller["funnel"].as_table().unwrap();
        for key in ["lower0", "lower_inf", "upper0", "upper_inf"] {
            assert!(funnel.contains_key(key), "{path}: controller.funnel.{key}");
        }
    }
    assert_eq!(orders, (2..=6).collect(), "the orders of the plants");
}

/// The plant `name`'s run, shortened to `duration` s, does not keep its funnel with the
/// proposed law's defaults; `ppctl tune --budget 40 --seed 1` on it finds designs that do, the
/// defaults (evaluation 0) not among them, and its `best.toml` keeps the funnel when run.
fn a_short_tuning_keeps_the_funnel(name: &str, duration: &str) {
    let file = plant(name);
    let file = file.to_str().unwrap();
    let set = format!("simulation.duration={duration}");
    let dir = temp_dir("benchmark", name);
    let o = ppctl(&[
        "run",
        file,
        "--set",
        &set,
        "--out",
        dir.join("defaults").to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(o.status.code(), Some(1), "the defaults fail: {}", text(&o));

    let out = dir.join("tuned");
    let o = ppctl(&[
        "tune",
        file,
        "--budget",
        "40",
        "--seed",
        "1",
        "--set",
        &set,
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["feasible_found"], true, "{summary}");
    assert_eq!(summary["outcome"], "kept", "{summary}");
    // Measured: 15, 4 and 19 of 40 feasible (the DC motor, the two-mass benchmark, the
    // flexure), the first at evaluations 8, 16 and 5; seeded, so a rerun gives the same.
    let feasible = summary["feasible"].as_u64().unwrap();
    assert!(feasible >= 3, "{feasible} of 40 feasible");
    let first = summary["first_feasible"].as_u64().unwrap();
    assert!((1..=30).contains(&first), "first feasible at {first}");

    let again = dir.join("again");
    let r = ppctl(&[
        "run",
        out.join("best.toml").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(
        r.status.success(),
        "best.toml keeps the funnel: {}",
        text(&r)
    );
    let m: serde_json::Value = serde_json::from_str(&read(&again.join("metrics.json"))).unwrap();
    assert_eq!(m["outcome"], "kept");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_dc_motor_is_tuned_to_keep_its_funnel() {
    a_short_tuning_keeps_the_funnel("dc-motor", "4");
}

#[test]
fn the_two_mass_benchmark_is_tuned_to_keep_its_funnel() {
    a_short_tuning_keeps_the_funnel("two-mass", "8");
}

#[test]
fn the_stiff_flexure_is_tuned_to_keep_its_funnel() {
    a_short_tuning_keeps_the_funnel("stiff-flexure", "3");
}
