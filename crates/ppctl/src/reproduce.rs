//! `ppctl reproduce`: the paper's Section 4 — three runs, their metrics, Figures 1–2 and 4–9,
//! and a summary that checks what the figures claim.

use crate::figures;
use crate::output::{create_dir, trajectory_csv, write_atomic};
use anyhow::{bail, Context, Result};
use ppctl_core::controller::Controller;
use ppctl_core::funnel::ErrorTransform;
use ppctl_sim::closed_loop::Run;
use ppctl_sim::metrics::{self, Metrics};
use ppctl_sim::paper::{self, PaperCase};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// What `metrics.json` holds for one case.
#[derive(Debug, Serialize)]
pub struct CaseReport {
    /// Case name.
    pub case: &'static str,
    /// `complete` or `incomplete`.
    pub status: &'static str,
    /// Why the run stopped early, if it did.
    pub reason: Option<String>,
    /// Preset time $t_s$.
    pub ts: f64,
    /// Final band of the funnel.
    pub final_band: [f64; 2],
    /// The metrics, flattened into this object.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// How it was simulated.
    pub integrator: String,
    /// Accepted integrator steps.
    pub steps: usize,
}

/// One case, run and measured.
pub struct CaseResult {
    /// The case.
    pub case: PaperCase,
    /// The run.
    pub run: Run,
    /// Its report.
    pub report: CaseReport,
}

/// Runs one case and computes its metrics.
pub fn run_case(case: PaperCase) -> Result<CaseResult> {
    let settings = paper::default_settings();
    let run = paper::run(case, &settings)
        .with_context(|| format!("case {} could not start", case.name()))?;
    let controller = case.controller();
    let funnel = controller.funnel();
    let (lo, up) = funnel.final_band();
    let metrics = metrics::compute(&run.trajectory, funnel.settling_time(), (lo, up))
        .with_context(|| format!("metrics of case {}", case.name()))?;
    let report = CaseReport {
        case: case.name(),
        status: if run.is_complete() {
            "complete"
        } else {
            "incomplete"
        },
        reason: run.outcome.as_ref().err().map(ToString::to_string),
        ts: case.ts(),
        final_band: [lo, up],
        metrics,
        integrator: format!("{:?}", settings.method),
        steps: run.stats.steps,
    };
    Ok(CaseResult { case, run, report })
}

/// Writes `trajectory.csv` and `metrics.json` of a case under `out/<case>/`.
pub fn write_case(out: &Path, r: &CaseResult) -> Result<()> {
    let dir = out.join(r.case.name());
    create_dir(&dir)?;
    write_atomic(
        &dir.join("trajectory.csv"),
        trajectory_csv(&r.run.trajectory).as_bytes(),
    )?;
    let json = serde_json::to_string_pretty(&r.report).context("serialising metrics")?;
    write_atomic(&dir.join("metrics.json"), (json + "\n").as_bytes())
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.5}"))
}

/// A claim of the paper, checked on the runs.
pub struct Check {
    /// What is claimed.
    pub claim: String,
    /// The figure measured.
    pub measured: String,
    /// Whether it holds.
    pub holds: bool,
}

/// The claims of Section 4 / EQUATIONS.md §10, checked on `qiu` and `proposed`.
pub fn checks(results: &[CaseResult]) -> Vec<Check> {
    let get = |c: PaperCase| results.iter().find(|r| r.case == c).map(|r| &r.report);
    let mut out = Vec::new();
    for case in [PaperCase::Proposed, PaperCase::ProposedTs3, PaperCase::Qiu] {
        if let Some(r) = get(case) {
            out.push(Check {
                claim: format!("{}: e(t) never leaves its funnel", r.case),
                measured: format!(
                    "{}; min distance to a bound {:.5}",
                    r.status, r.metrics.min_funnel_distance
                ),
                holds: r.status == "complete" && r.metrics.min_funnel_distance > 0.0,
            });
            let band = r.final_band[1];
            out.push(Check {
                claim: format!("{}: \\|e\\| < {band} after t_s = {}", r.case, r.ts),
                measured: format!(
                    "max \\|e\\| = {}",
                    fmt_opt(r.metrics.max_abs_error_after_ts)
                ),
                holds: r.metrics.max_abs_error_after_ts.is_some_and(|m| m < band),
            });
        }
    }
    if let (Some(q), Some(p)) = (get(PaperCase::Qiu), get(PaperCase::Proposed)) {
        let ratio = q.metrics.control_total_variation / p.metrics.control_total_variation;
        out.push(Check {
            claim: "qiu's u_μ chatters: total variation ≥ 20× the proposed method's".into(),
            measured: format!(
                "{:.1} vs {:.1}: {ratio:.1}×",
                q.metrics.control_total_variation, p.metrics.control_total_variation
            ),
            holds: ratio >= 20.0,
        });
        out.push(Check {
            claim: "the proposed observer estimates f̄ better than qiu's".into(),
            measured: format!(
                "RMS(f̂ − f̄) {:.3} vs {:.3}",
                p.metrics.disturbance_rms_error, q.metrics.disturbance_rms_error
            ),
            holds: p.metrics.disturbance_rms_error < q.metrics.disturbance_rms_error,
        });
    }
    out
}

/// `summary.md`: every case's metrics and the checks.
pub fn summary(results: &[CaseResult], checks: &[Check]) -> String {
    let mut s = String::from("# ppctl reproduce: Section 4 of Huo & Xiang\n\n");
    s.push_str("RK4, dt = 1e-4, 0–30 s, sampled every 0.01 s (EQUATIONS.md §9).\n\n");
    s.push_str("| metric |");
    for r in results {
        let _ = write!(s, " {} (t_s = {}) |", r.report.case, r.report.ts);
    }
    s.push_str("\n|---|");
    for _ in results {
        s.push_str("---|");
    }
    s.push('\n');
    type Row = (&'static str, fn(&CaseReport) -> String);
    let rows: [Row; 12] = [
        ("status", |r| r.status.to_string()),
        ("max_abs_error_after_ts", |r| {
            fmt_opt(r.metrics.max_abs_error_after_ts)
        }),
        ("settling_time", |r| fmt_opt(r.metrics.settling_time)),
        ("min_funnel_margin", |r| {
            format!("{:.5}", r.metrics.min_funnel_margin)
        }),
        ("min_funnel_distance", |r| {
            format!("{:.5}", r.metrics.min_funnel_distance)
        }),
        ("iae", |r| format!("{:.4}", r.metrics.iae)),
        ("ise", |r| format!("{:.4}", r.metrics.ise)),
        ("itae", |r| format!("{:.4}", r.metrics.itae)),
        ("control_total_variation", |r| {
            format!("{:.1}", r.metrics.control_total_variation)
        }),
        ("control_energy", |r| {
            format!("{:.1}", r.metrics.control_energy)
        }),
        ("peak_abs_u", |r| format!("{:.2}", r.metrics.peak_abs_u)),
        ("disturbance_rms_error", |r| {
            format!("{:.4}", r.metrics.disturbance_rms_error)
        }),
    ];
    for (name, f) in rows {
        let _ = write!(s, "| {name} |");
        for r in results {
            let _ = write!(s, " {} |", f(&r.report));
        }
        s.push('\n');
    }
    s.push_str("\n## Checks\n\n| claim | measured | holds |\n|---|---|---|\n");
    for c in checks {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            c.claim,
            c.measured,
            if c.holds { "yes" } else { "**no**" }
        );
    }
    s.push_str(
        "\nReference figures (EQUATIONS.md §10, an independent implementation): proposed \
         max \\|e\\| after t_s = 0.01763 for t_s = 15 and 3, minimum distance to a bound 0.0324; \
         qiu \\|e\\| after t_s ≈ 0.006, total variation of u_μ over 100× the proposed method's.\n",
    );
    s
}

/// Runs the three cases, writes everything under `out`, prints the summary.
pub fn reproduce(out: &Path) -> Result<()> {
    create_dir(out)?;
    let results: Vec<CaseResult> = PaperCase::ALL
        .par_iter()
        .map(|&c| run_case(c))
        .collect::<Result<_>>()?;
    for r in &results {
        write_case(out, r)?;
        let stem = out.join(r.case.name()).join("overview");
        let title = format!("{} (t_s = {} s)", r.case.name(), r.case.ts());
        figures::trajectory_figure(&r.run.trajectory, Some(r.case.ts()), &title, &stem)?;
    }
    let traj = |c: PaperCase| {
        &results
            .iter()
            .find(|r| r.case == c)
            .expect("all cases run")
            .run
            .trajectory
    };
    figures::paper_figures(
        traj(PaperCase::Qiu),
        traj(PaperCase::Proposed),
        traj(PaperCase::ProposedTs3),
        out,
    )?;
    let checks = checks(&results);
    let text = summary(&results, &checks);
    write_atomic(&out.join("summary.md"), text.as_bytes())?;
    print!("{text}");
    println!("\nwrote {}", out.display());
    if let Some(r) = results.iter().find(|r| !r.run.is_complete()) {
        bail!(
            "case {} stopped early: {}",
            r.case.name(),
            r.report.reason.as_deref().unwrap_or("unknown")
        );
    }
    Ok(())
}
