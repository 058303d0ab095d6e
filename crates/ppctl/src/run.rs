//! `ppctl run` and `ppctl check`: any scenario file.

use crate::output::create_dir;
use crate::report;
use crate::BadInput;
use anyhow::{bail, Result};
use ppctl_sim::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The default output folder of a scenario: `runs/<file stem>`.
pub fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(stem)
}

/// Validates `path` with its overrides and prints the resolved scenario.
pub fn check(path: &Path, sets: &[String]) -> Result<()> {
    let scenario = Scenario::load(path, sets)?;
    scenario.build()?;
    println!("# {}: valid; every key with its value:", scenario.origin);
    print!("{}", scenario.to_toml());
    Ok(())
}

/// Runs `path` and writes its results into `out`; an error if the run stopped early.
pub fn run(path: &Path, sets: &[String], out: Option<&Path>, plots: bool) -> Result<()> {
    let scenario = Scenario::load(path, sets)?;
    let mut built = scenario.build()?;
    let out = out.map_or_else(|| default_out(path), Path::to_path_buf);
    // An output folder that cannot be made is bad input, found before the run.
    create_dir(&out).map_err(|e| BadInput(format!("{e:#}")))?;
    let outcome = report::run(&scenario, &mut built)?;
    let title = scenario
        .spec
        .name
        .clone()
        .unwrap_or_else(|| scenario.origin.clone());
    report::write(&out, &outcome, &title, plots)?;
    let r = &outcome.report;
    println!("{}: {} -> {}", scenario.origin, r.status, out.display());
    if let Some(m) = &r.metrics {
        println!(
            "  max |e| after t_s = {}, settling time = {}, min funnel margin = {:.4}, peak |u| = {:.3}",
            m.max_abs_error_after_ts.map_or("-".into(), |v| format!("{v:.5}")),
            m.settling_time.map_or("-".into(), |v| format!("{v:.3}")),
            m.min_funnel_margin,
            m.peak_abs_u
        );
    }
    if let Err(e) = &outcome.run.outcome {
        bail!("{}: the run stopped early: {e}", scenario.origin);
    }
    Ok(())
}
