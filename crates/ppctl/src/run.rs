//! `ppctl run`, `ppctl check` and `ppctl keys`: any scenario file.

use crate::feedback::Feedback;
use crate::output::{check_writable, create_dir};
use crate::report::{self, Verification};
use crate::BadInput;
use anyhow::{Context, Result};
use ppctl_lab::report::RunReport;
use ppctl_lab::scenario::{Built, Scenario};
use ppctl_sim::closed_loop::{Outcome, Run};
use ppctl_sim::integrate::Method;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The default output folder of a scenario: `runs/<file stem>`.
pub fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(stem)
}

/// Validates `path` with its overrides: the scenario, built once to check it, its warnings
/// told to `feedback`. `ppctl check` prints [`Scenario::to_toml`] of it.
pub fn check(path: &Path, sets: &[String], feedback: &dyn Feedback) -> Result<Scenario> {
    let scenario = Scenario::load(path, sets)?;
    scenario.build()?;
    for w in scenario.warnings() {
        feedback.warning(&w);
    }
    Ok(scenario)
}

/// How `ppctl keys` writes its table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeysFormat {
    /// Aligned plain text for a terminal: no Markdown backticks, no TeX.
    Plain,
    /// A JSON array of the rows.
    Json,
    /// Markdown tables, one per table and kind (those of `docs/scenarios.md`).
    Markdown,
}

/// `ppctl keys`: the key table of `path` (with `sets`), or of every kind without a scenario,
/// as the text the command prints.
pub fn keys(path: Option<&Path>, sets: &[String], format: KeysFormat) -> Result<String> {
    let rows = match path {
        None => ppctl_lab::scenario::keys::every_key(),
        Some(path) => {
            let scenario = Scenario::load(path, sets)?;
            ppctl_lab::scenario::keys::of_scenario(&scenario.resolved_tree())
        }
    };
    Ok(match format {
        KeysFormat::Json => serde_json::to_string_pretty(&rows)? + "\n",
        KeysFormat::Markdown => ppctl_lab::scenario::keys::markdown(&rows),
        KeysFormat::Plain => {
            use ppctl_lab::scenario::keys::plain;
            let width = rows.iter().map(|r| r.key.len()).max().unwrap_or(0);
            let mut text = String::new();
            for r in &rows {
                let default = plain(&r.default.replace('`', ""));
                let value = match &r.value {
                    Some(v) => format!("{v}  (default: {default})"),
                    None => format!("default: {default}"),
                };
                let range = if r.range.is_empty() {
                    String::new()
                } else {
                    format!("  [{}]", plain(&r.range.replace('`', "")))
                };
                let _ = writeln!(text, "{:width$}  {}  {value}{range}", r.key, r.ty);
            }
            text
        }
    })
}

/// Reruns `built` with a finer integrator and compares e(t) with `first`.
fn verify(built: &mut Built, first: &Run, threshold: f64) -> Result<Verification> {
    let rerun = match &mut built.settings.method {
        Method::Rk4 { dt } | Method::Euler { dt } => {
            *dt /= 2.0;
            format!("dt halved to {dt:e}")
        }
        Method::Dopri5(s) => {
            s.rtol /= 10.0;
            s.atol /= 10.0;
            format!("rtol, atol divided by 10 to {:e}, {:e}", s.rtol, s.atol)
        }
    };
    let second = built
        .run()
        .context("the verification run could not start")?;
    let col = |r: &Run| {
        r.trajectory
            .column("e")
            .map(<[f64]>::to_vec)
            .unwrap_or_default()
    };
    let (a, b) = (col(first), col(&second));
    let samples = a.len().min(b.len());
    let max_error_difference = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    Ok(Verification {
        rerun,
        max_error_difference,
        samples,
        threshold,
        passed: max_error_difference <= threshold && a.len() == b.len(),
        stopped_earlier: b.len() < a.len(),
    })
}

/// What `ppctl run` found: its report, where it is, what `--verify` found.
#[derive(Debug)]
pub struct Ran {
    /// The scenario's origin: its path, as given.
    pub origin: String,
    /// The output folder.
    pub out: PathBuf,
    /// The run's verdict, metrics and provenance (`metrics.json`).
    pub report: RunReport,
    /// What `--verify` found, if asked.
    pub verification: Option<Verification>,
    /// For a run that did not keep its funnel, what may find a design that does: `ppctl tune`
    /// of this scenario, if its law has main gains.
    pub hint: Option<String>,
}

impl Ran {
    /// Why `ppctl run` fails (exit 1) though the run finished and its files are written: it did
    /// not keep its funnel. None for a run that kept it.
    pub fn failure(&self) -> Option<String> {
        (self.report.verdict.outcome != Outcome::Kept)
            .then(|| format!("{}: {}", self.origin, self.report.verdict_line()))
    }
}

impl std::fmt::Display for Ran {
    /// What `ppctl run` prints of the run: its verdict and folder, and its main metrics.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(
            f,
            "{}: {} -> {}",
            self.origin,
            r.verdict_line(),
            self.out.display()
        )?;
        if let Some(m) = &r.metrics {
            writeln!(
                f,
                "  max |e| after t_s = {}, settling time = {}, min funnel margin = {:.4}, peak |u| = {:.3}{}",
                m.max_abs_error_after_ts.map_or("-".into(), |v| format!("{v:.5}")),
                m.settling_time.map_or("-".into(), |v| format!("{v:.3}")),
                m.min_funnel_margin,
                m.peak_abs_u,
                if m.partial { " (partial: the run ended early)" } else { "" }
            )?;
        }
        Ok(())
    }
}

/// Runs `path` and writes its results into `out` (default: [`default_out`]), its warnings
/// told to `feedback`; with `verify_threshold`, reruns it finer and compares. A run that did
/// not keep its funnel is a result ([`Ran::failure`]), not an error.
pub fn run(
    path: &Path,
    sets: &[String],
    out: Option<&Path>,
    plots: bool,
    verify_threshold: Option<f64>,
    feedback: &dyn Feedback,
) -> Result<Ran> {
    let scenario = Scenario::load(path, sets)?;
    for w in scenario.warnings() {
        feedback.warning(&w);
    }
    let mut built = scenario.build()?;
    let out = out.map_or_else(|| default_out(path), Path::to_path_buf);
    // An output folder that cannot be made is bad input, found before the run.
    create_dir(&out).map_err(|e| BadInput(format!("{e:#}")))?;
    check_writable(&out, report::FILES)
        .and_then(|()| report::remove_stale(&out, "metrics.json"))
        .map_err(|e| BadInput(format!("{e:#}")))?;
    let measured = report::run(&scenario, &mut built)?;
    let verification = verify_threshold
        .map(|threshold| verify(&mut built, &measured.run, threshold))
        .transpose()?;
    let title = scenario
        .spec
        .name
        .clone()
        .unwrap_or_else(|| scenario.origin.clone());
    report::write(&out, &measured, verification.as_ref(), &title, plots)?;
    let kind = scenario.spec.controller.kind.name();
    let hint = (measured.report.verdict.outcome != Outcome::Kept
        && !ppctl_lab::tune::comparison::main_gains(kind).is_empty())
    .then(|| {
        format!(
            "`ppctl tune {}` searches the {kind} law's main gains for a design that keeps this \
             funnel (docs/tuning.md)",
            path.display()
        )
    });
    Ok(Ran {
        origin: scenario.origin.clone(),
        out,
        report: measured.report,
        verification,
        hint,
    })
}
