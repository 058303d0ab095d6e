//! `ppctl reproduce`: the paper's Section 4 — three runs, their metrics, Figures 1–2 and 4–9,
//! and a summary that checks what the figures claim.

use crate::figures;
use crate::output::{check_writable, create_dir, write_atomic};
use crate::report::{self, Measured, RunReport};
use anyhow::{Context, Result};
use ppctl_lab::scenario::Scenario;
use ppctl_sim::closed_loop::Outcome;
use ppctl_sim::metrics::Metrics;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's cases: output folder, scenario file, its text (built in, so that `reproduce`
/// works from any directory).
pub const CASES: [(&str, &str, &str); 3] = [
    (
        "qiu",
        "scenarios/paper-qiu.toml",
        include_str!("../scenarios/paper-qiu.toml"),
    ),
    (
        "proposed",
        "scenarios/paper-proposed.toml",
        include_str!("../scenarios/paper-proposed.toml"),
    ),
    (
        "proposed-ts3",
        "scenarios/paper-proposed-ts3.toml",
        include_str!("../scenarios/paper-proposed-ts3.toml"),
    ),
];

/// One case, run and measured.
pub struct CaseResult {
    /// Output folder name.
    pub case: &'static str,
    /// Run and report.
    pub measured: Measured,
}

impl CaseResult {
    fn report(&self) -> &RunReport {
        &self.measured.report
    }
}

/// Runs one of [`CASES`].
pub fn run_case((case, file, text): (&'static str, &str, &str)) -> Result<CaseResult> {
    let scenario = Scenario::parse(text, file, &[])?;
    let mut built = scenario.build()?;
    let measured = report::run(&scenario, &mut built)?;
    Ok(CaseResult { case, measured })
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("—".to_string(), |v| format!("{v:.5}"))
}

fn fmt_ts(ts: Option<f64>) -> String {
    ts.map_or("∞".to_string(), |t| t.to_string())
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

/// The claims of Section 4 (`docs/method.md`, “Reproduced results”), checked on the runs.
pub fn checks(results: &[CaseResult]) -> Vec<Check> {
    let get = |c: &str| {
        results
            .iter()
            .find(|r| r.case == c)
            .and_then(|r| Some((r.case, r.report(), r.report().metrics.as_ref()?)))
    };
    let mut out = Vec::new();
    for case in ["proposed", "proposed-ts3", "qiu"] {
        if let Some((name, r, m)) = get(case) {
            let ts = r.ts.unwrap_or(f64::NAN);
            out.push(Check {
                claim: format!("{name}: e(t) never leaves its funnel"),
                measured: format!(
                    "{}; min distance to a bound {:.5}",
                    r.verdict.outcome, m.min_funnel_distance
                ),
                holds: r.verdict.outcome == Outcome::Kept && m.min_funnel_distance > 0.0,
            });
            let band = r.final_band[1];
            out.push(Check {
                claim: format!("{name}: \\|e\\| < {band} after t_s = {ts}"),
                measured: format!("max \\|e\\| = {}", fmt_opt(m.max_abs_error_after_ts)),
                holds: m.max_abs_error_after_ts.is_some_and(|v| v < band),
            });
        }
    }
    if let (Some((_, _, q)), Some((_, _, p))) = (get("qiu"), get("proposed")) {
        let ratio = q.control_total_variation / p.control_total_variation;
        out.push(Check {
            claim: "qiu's u_μ chatters: total variation ≥ 20× the proposed method's".into(),
            measured: format!(
                "{:.1} vs {:.1}: {ratio:.1}×",
                q.control_total_variation, p.control_total_variation
            ),
            holds: ratio >= 20.0,
        });
        out.push(Check {
            claim: "the proposed observer estimates f̄ better than qiu's".into(),
            measured: format!(
                "RMS(f̂ − f̄) {:.3} vs {:.3}",
                p.disturbance_rms_error.unwrap_or(f64::NAN),
                q.disturbance_rms_error.unwrap_or(f64::NAN)
            ),
            holds: matches!(
                (p.disturbance_rms_error, q.disturbance_rms_error),
                (Some(p), Some(q)) if p < q
            ),
        });
    }
    out
}

/// `summary.md`: every case's metrics and the checks.
pub fn summary(results: &[CaseResult], checks: &[Check]) -> String {
    let mut s = String::from("# ppctl reproduce: Section 4 of Huo & Xiang\n\n");
    s.push_str(
        "RK4, dt = 1e-4, 0–30 s, sampled every 0.01 s (docs/method.md, “The example of Section 4 \
         and the defaults”).\n\n",
    );
    s.push_str("| metric |");
    for r in results {
        let _ = write!(s, " {} (t_s = {}) |", r.case, fmt_ts(r.report().ts));
    }
    s.push_str("\n|---|");
    for _ in results {
        s.push_str("---|");
    }
    s.push('\n');
    type Row = (&'static str, fn(&RunReport, &Metrics) -> String);
    let rows: [Row; 12] = [
        ("outcome", |r, _| r.verdict.outcome.to_string()),
        ("max_abs_error_after_ts", |_, m| {
            fmt_opt(m.max_abs_error_after_ts)
        }),
        ("settling_time", |_, m| fmt_opt(m.settling_time)),
        ("min_funnel_margin", |_, m| {
            format!("{:.5}", m.min_funnel_margin)
        }),
        ("min_funnel_distance", |_, m| {
            format!("{:.5}", m.min_funnel_distance)
        }),
        ("iae", |_, m| format!("{:.4}", m.iae)),
        ("ise", |_, m| format!("{:.4}", m.ise)),
        ("itae", |_, m| format!("{:.4}", m.itae)),
        ("control_total_variation", |_, m| {
            format!("{:.1}", m.control_total_variation)
        }),
        ("control_energy", |_, m| format!("{:.1}", m.control_energy)),
        ("peak_abs_u", |_, m| format!("{:.2}", m.peak_abs_u)),
        ("disturbance_rms_error", |_, m| {
            m.disturbance_rms_error
                .map_or("—".into(), |v| format!("{v:.4}"))
        }),
    ];
    for (name, f) in rows {
        let _ = write!(s, "| {name} |");
        for r in results {
            let cell = r
                .report()
                .metrics
                .as_ref()
                .map_or("—".into(), |m| f(r.report(), m));
            let _ = write!(s, " {cell} |");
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
        "\nReference values of an independent implementation (docs/method.md, “Reproduced \
         results”): proposed max \\|e\\| after t_s = 0.01763 for t_s = 15 and 3, minimum \
         distance to a bound 0.0324; qiu \\|e\\| after t_s ≈ 0.006, total variation of u_μ over \
         100× the proposed method's.\n",
    );
    s
}

/// The last line `ppctl reproduce` prints: where the method and the closed loop's diagram are.
const METHOD: &str = "the method and its block diagram: docs/method.md (docs/img/closed-loop.svg)";

/// What `ppctl reproduce` found: `summary.md`, where it is, and whether the paper's claims
/// held.
#[derive(Debug)]
pub struct Reproduced {
    /// The text of `summary.md`.
    pub summary: String,
    /// The output folder.
    pub out: std::path::PathBuf,
    /// The first case that did not keep its funnel, else the first claim of the paper that
    /// does not hold; None if every case kept it and every claim holds.
    pub failure: Option<String>,
}

impl std::fmt::Display for Reproduced {
    /// What `ppctl reproduce` prints: the summary, where it is, and where the method is.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.summary)?;
        writeln!(f, "\nwrote {}", self.out.display())?;
        writeln!(f, "{METHOD}")
    }
}

/// Runs the three cases and writes everything under `out`, whatever the runs found: an error
/// only if a file cannot be written or a case cannot run.
pub fn reproduce(out: &Path) -> Result<Reproduced> {
    create_dir(out)
        .and_then(|()| check_writable(out, &["summary.md"]))
        .map_err(|e| crate::BadInput(format!("{e:#}")))?;
    // summary.md is written last: while it is absent the output is not complete.
    report::remove_stale(out, "summary.md")?;
    for (case, _, _) in CASES {
        report::remove_stale(&out.join(case), "metrics.json")?;
    }
    let results: Vec<CaseResult> = CASES
        .par_iter()
        .map(|&c| run_case(c))
        .collect::<Result<_>>()?;
    for r in &results {
        let title = format!("{} (t_s = {} s)", r.case, fmt_ts(r.report().ts));
        report::write(&out.join(r.case), &r.measured, None, &title, true)?;
    }
    let traj = |c: &str| {
        &results
            .iter()
            .find(|r| r.case == c)
            .expect("all cases run")
            .measured
            .run
            .trajectory
    };
    figures::paper_figures(traj("qiu"), traj("proposed"), traj("proposed-ts3"), out)
        .context("drawing the paper's figures")?;
    let checks = checks(&results);
    let text = summary(&results, &checks);
    write_atomic(&out.join("summary.md"), text.as_bytes())?;
    let stopped = results
        .iter()
        .find(|r| r.report().verdict.outcome != Outcome::Kept)
        .map(|r| format!("case {}: {}", r.case, r.report().verdict_line()));
    let failed = checks.iter().find(|c| !c.holds).map(|c| {
        format!(
            "a claim of the paper does not hold: {} ({})",
            c.claim, c.measured
        )
    });
    Ok(Reproduced {
        summary: text,
        out: out.to_path_buf(),
        failure: stopped.or(failed),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_points_into_the_repository_only() {
        let text = summary(&[], &[]);
        assert!(
            text.contains("(docs/method.md, “The example of Section 4"),
            "{text}"
        );
        assert!(
            text.contains("Reference values of an independent implementation (docs/method.md"),
            "{text}"
        );
        for outside in ["EQUATIONS", "../", "shared"] {
            assert!(
                !text.contains(outside),
                "summary.md mentions {outside}:\n{text}"
            );
        }
        assert!(METHOD.contains("docs/method.md") && METHOD.contains("docs/img/closed-loop.svg"));
    }
}
