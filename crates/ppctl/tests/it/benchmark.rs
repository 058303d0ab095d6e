//! The benchmark's plants (`benchmarks/plants/`, docs/benchmark.md): every file is a scenario
//! `ppctl check` accepts, together they span orders 2 to 6, and on three whose defaults do not
//! keep their funnel a short `ppctl tune` finds a design that does. One plant is the flexible
//! joint given as an FMU built from C (`benchmarks/fmu/`): its runs equal the expression
//! plant's. The whole table is `benchmarks/table.py`'s, too slow for a test.

use crate::common::{csv_rows, ppctl, temp_dir, text};
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn plants() -> Vec<PathBuf> {
    let dir = repo().join("benchmarks/plants");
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

/// `benchmarks/fmu/FlexibleJoint.fmu`, which `flexible-joint-fmu.toml` names, built once per
/// test process as `benchmarks/fmu/build.py` builds it: `flexible_joint.c` compiled with `$CC`
/// (else `cc`) against the importer's FMI 2.0 headers and zipped with its model description and
/// its source. Written under a temporary name and renamed, so that a `ppctl` of another test
/// process never reads half of it.
fn flexible_joint_fmu() -> &'static Path {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let dir = repo().join("benchmarks/fmu");
        let source = dir.join("flexible_joint.c");
        let work = temp_dir("benchmark", "fmu-build");
        let so = work.join("FlexibleJoint.so");
        let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
        let out = Command::new(&cc)
            .args(["-std=c99", "-O2", "-fPIC", "-shared", "-I"])
            .arg(repo().join("crates/ppctl-fmi-import/include"))
            .arg("-o")
            .arg(&so)
            .arg(&source)
            .arg("-lm")
            .output()
            .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
        assert!(
            out.status.success(),
            "compiling {} failed:\n{}",
            source.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let fmu = dir.join("FlexibleJoint.fmu");
        let partial = dir.join(format!("FlexibleJoint.fmu.{}.tmp", std::process::id()));
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&partial).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        for (name, file) in [
            ("modelDescription.xml", dir.join("modelDescription.xml")),
            ("binaries/linux64/FlexibleJoint.so", so),
            ("sources/flexible_joint.c", source),
        ] {
            zip.start_file(name, options).unwrap();
            zip.write_all(&std::fs::read(&file).unwrap()).unwrap();
        }
        zip.finish().unwrap();
        std::fs::rename(&partial, &fmu).unwrap();
        let _ = std::fs::remove_dir_all(&work);
        fmu
    })
}

#[test]
fn every_plant_passes_check_and_the_plants_span_orders_2_to_6() {
    flexible_joint_fmu();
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
        let plant = doc["plant"].as_table().unwrap();
        match plant["kind"].as_str() {
            // None is the paper's one-link arm: each is a chain of its own f,
            Some("chain") => orders.insert(plant["order"].as_integer().unwrap()),
            // or the flexible joint given as the FMU built here, of order len(states).
            Some("fmu") => {
                assert_eq!(plant["path"].as_str(), Some("../fmu/FlexibleJoint.fmu"));
                orders.insert(plant["states"].as_array().unwrap().len() as i64)
            }
            other => panic!("{path}: plant.kind {other:?}"),
        };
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

/// `t` and `x1` of every row of a run's `trajectory.csv`.
fn t_and_x1(out: &Path) -> Vec<(f64, f64)> {
    let csv = read(&out.join("trajectory.csv"));
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (t, x1) = (column("t"), column("x1"));
    lines
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            (cells[t].parse().unwrap(), cells[x1].parse().unwrap())
        })
        .collect()
}

/// The FMU plant closes the same loop as benchmarks/flexible-joint.toml: with RK4 over 2 s,
/// x1 agrees to 1e-9 at every recorded instant, with the defaults (both stop at 0.925 s) and
/// with tuned gains that keep the funnel to the end (those of the expression twin in
/// crates/ppctl-fmu/tests/plants/flexible_joint.toml). The C evaluates f in the expression's
/// order of operations, so the two differ only where glibc's sin and cos differ from ppctl's
/// (libm) in the last bit. Measured with the tuned gains, recorded every 1e-4 s: x1 equal to
/// the bit at all 20 001 instants, x4 off by at most 4.4e-16 and u by 2.3e-13.
#[test]
fn the_fmu_plant_runs_as_the_expression_plant() {
    flexible_joint_fmu();
    let dir = temp_dir("benchmark", "fmu-twin");
    let expression = repo().join("benchmarks/flexible-joint.toml");
    let fmu = plant("flexible-joint-fmu");
    let tuned = [
        "controller.k=[0.06653, 3.790, 29.74, 14.74]",
        "controller.tau=[10.90, 156.4, 54.17]",
        "controller.observer.c1=100.2",
        "controller.observer.c2=18.81",
    ];
    for (gains, sets, code) in [("defaults", &[][..], 1), ("tuned", &tuned[..], 0)] {
        let runs = [&expression, &fmu].map(|file| {
            let out = dir.join(gains).join(file.file_stem().unwrap());
            let mut args = vec![
                "run",
                file.to_str().unwrap(),
                "--set",
                "simulation.duration=2",
                "--set",
                "simulation.integrator=rk4",
                "--set",
                "simulation.record_interval=1e-3",
                "--out",
                out.to_str().unwrap(),
                "--no-plots",
            ];
            for &set in sets {
                args.extend(["--set", set]);
            }
            let o = ppctl(&args);
            assert_eq!(o.status.code(), Some(code), "{gains}: {}", text(&o));
            t_and_x1(&out)
        });
        let [want, got] = &runs;
        assert_eq!(want.len(), got.len(), "{gains}: rows");
        for (&(t, a), &(s, b)) in want.iter().zip(got) {
            assert_eq!(t, s, "{gains}");
            assert!((a - b).abs() <= 1e-9, "{gains}: x1 at t = {t}: {a} and {b}");
        }
        // The defaults stop (at 0.925 s); the tuned gains keep the funnel to the end.
        let end = want.last().unwrap().0;
        assert_eq!(end == 2.0, code == 0, "{gains}: the runs end at {end} s");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The studies of docs/performance.md's thread figures (`benchmarks/fmu/threads-*.toml`),
/// shortened: the FMU's study on two threads equals its study on one cell for cell, and the
/// expression twin's draws the same a and slope and ends each run the same, to 1e-9.
#[test]
fn the_thread_studies_draw_the_same_runs_of_the_fmu_and_its_twin() {
    flexible_joint_fmu();
    let dir = temp_dir("benchmark", "threads");
    let study = |file: &str, threads: &str, name: &str| {
        let out = dir.join(name);
        let file = repo().join("benchmarks/fmu").join(file);
        let o = ppctl(&[
            "study",
            file.to_str().unwrap(),
            "--set",
            "study.runs=4",
            "--set",
            "simulation.duration=1",
            "--threads",
            threads,
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", text(&o));
        csv_rows(&out.join("runs.csv"))
    };
    let one = study("threads-fmu.toml", "1", "fmu-1");
    let two = study("threads-fmu.toml", "2", "fmu-2");
    let twin = study("threads-twin.toml", "1", "twin-1");
    assert_eq!(one.len(), 4);
    assert_eq!(one, two, "one thread and two");
    for (fmu, expr) in one.iter().zip(&twin) {
        assert_eq!(fmu["plant.parameters.a"], expr["parameters.a"]);
        assert_eq!(fmu["actuator.slope"], expr["actuator.slope"]);
        assert_eq!(
            (fmu["outcome"].as_str(), fmu["steps"].as_str()),
            ("kept", "10000")
        );
        assert_eq!(fmu["outcome"], expr["outcome"]);
        for metric in ["iae", "peak_abs_u", "min_funnel_margin"] {
            let (a, b): (f64, f64) = (fmu[metric].parse().unwrap(), expr[metric].parse().unwrap());
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{metric}: {a} and {b}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
