//! `ppctl compare`: one scenario run with several controllers (`ppctl_lab::compare`), each
//! into its own folder as `ppctl run` writes it, and the comparison: `comparison.csv`,
//! `comparison.md`, `comparison.json` and three figures (`docs/comparison.md`).

mod figures;

use crate::feedback::Feedback;
use crate::output::{check_writable, create_dir, write_atomic};
use crate::report::{self, Measured};
use crate::BadInput;
use anyhow::{Context, Result};
use ppctl_lab::compare::{csv, larger_is_better, verdict, Comparison, Row, COLUMNS};
use ppctl_lab::scenario::{ControllerKind, Provenance};
use ppctl_lab::tune::comparison::{entry_tune, tune_entry, Tuned};
use ppctl_lab::tune::results::{evaluations_table, summary};
use ppctl_lab::tune::{self, Constraint, Tune};
use ppctl_sim::closed_loop::Outcome;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The files of the comparison itself, besides one folder a controller.
pub const FILES: &[&str] = &[
    "comparison.csv",
    "comparison.md",
    "comparison.json",
    "comparison-error.svg",
    "comparison-error.png",
    "comparison-control.svg",
    "comparison-control.png",
    "comparison-metrics.svg",
    "comparison-metrics.png",
];

/// The default output folder: `runs/compare-<file stem>`.
pub fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map_or_else(|| "scenario".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(format!("compare-{stem}"))
}

/// What `ppctl compare` was asked to do.
pub struct Options<'a> {
    /// The scenario file.
    pub path: &'a Path,
    /// `--controllers`, replacing the scenario's `[compare]` list.
    pub controllers: Option<&'a [String]>,
    /// `--set`, for every entry or (`NAME:key=value`) for one.
    pub sets: &'a [String],
    /// `--rank-by`, replacing the scenario's `[compare] rank_by`.
    pub rank_by: Option<&'a str>,
    /// Output folder.
    pub out: &'a Path,
    /// Write figures.
    pub plots: bool,
    /// `--tune BUDGET`: tune every controller with this many evaluations first.
    pub tune: Option<usize>,
    /// Told of every entry's warnings, and of each tuning's progress.
    pub feedback: &'a dyn Feedback,
}

/// What a comparison found: its rows, best first, and where its files are.
#[derive(Debug)]
pub struct Compared {
    /// The scenario's origin: its path, as given.
    pub origin: String,
    /// The output folder.
    pub out: PathBuf,
    /// One row a controller, in rank order (`comparison.csv`).
    pub rows: Vec<Row>,
    /// The metric that ranked them.
    pub rank_by: String,
}

impl std::fmt::Display for Compared {
    /// What `ppctl compare` prints: the controllers in their order, each with its verdict, and
    /// which one the ranking chose.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{}: {} controllers -> {}",
            self.origin,
            self.rows.len(),
            self.out.display()
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "  {:>2}. {:<10} {}",
                r.rank,
                r.controller,
                r.verdict.describe()
            )?;
        }
        writeln!(f, "{}", verdict(&self.rows, &self.rank_by))
    }
}

/// Runs the comparison and writes its files.
pub fn compare(o: &Options) -> Result<Compared> {
    let mut comparison = Comparison::load(o.path, o.controllers, o.sets)?;
    if let Some(metric) = o.rank_by {
        comparison = comparison.with_rank_by(metric)?;
    }
    // Every entry's tuning is read (and so checked) before anything runs.
    let tunes: Vec<Tune> = match o.tune {
        None => Vec::new(),
        Some(budget) => (0..comparison.entries.len())
            .map(|i| entry_tune(&comparison, i, budget))
            .collect::<Result<_, _>>()?,
    };
    // Every entry is built (and so checked) before anything runs or is written.
    let mut scenarios = comparison.scenarios()?;
    for (s, _) in &scenarios {
        for w in s.warnings() {
            o.feedback.warning(&w);
        }
    }
    create_dir(o.out).map_err(|e| BadInput(format!("{e:#}")))?;
    check_writable(o.out, FILES).map_err(|e| BadInput(format!("{e:#}")))?;
    for name in ["comparison.md", "comparison.csv", "comparison.json"] {
        report::remove_stale(o.out, name)?;
    }
    let mut tuned = Vec::new();
    for (i, t) in tunes.into_iter().enumerate() {
        let name = comparison.entries[i].name.clone();
        let feedback = o.feedback;
        feedback.start(&format!("{name}: evaluations"), t.budget as u64, 0);
        let done = tune_entry(&mut comparison, i, t, &|_, _| feedback.advance());
        feedback.finish();
        let done = done.map_err(anyhow::Error::msg)?;
        feedback.note(&format!(
            "{name}: tuned in {} evaluations{}: {}",
            done.evaluations.len(),
            if tune::best(&done.evaluations).is_some_and(|b| b.value.feasible) {
                ""
            } else {
                " (nothing feasible: the least violating)"
            },
            done.values.join(", ")
        ));
        tuned.push(done);
    }
    if !tuned.is_empty() {
        scenarios = comparison.scenarios()?;
    }
    let measured: Vec<Measured> = ppctl_lab::compare::run(scenarios)?;
    let title = comparison
        .tree
        .get("name")
        .and_then(|v| v.as_str())
        .unwrap_or("scenario");
    let rows = comparison.rows(&measured);
    for (entry, m) in comparison.entries.iter().zip(&measured) {
        report::write(
            &o.out.join(&entry.name),
            m,
            None,
            &format!("{title}: {}", entry.name),
            o.plots,
        )?;
    }
    for (entry, t) in comparison.entries.iter().zip(&tuned) {
        let dir = o.out.join(&entry.name);
        let table = evaluations_table(&t.tune, &t.evaluations)?;
        crate::table::write_csv(&dir.join("tuning.csv"), &table)?;
        let json = serde_json::to_string_pretty(&summary(&t.tune, &t.evaluations))?;
        write_atomic(&dir.join("tuning.json"), (json + "\n").as_bytes())?;
    }
    if o.plots {
        let runs: Vec<(&str, &Measured)> = comparison
            .entries
            .iter()
            .map(|e| e.name.as_str())
            .zip(&measured)
            .collect();
        let tuned_by = o.tune.map_or(String::new(), |b| {
            format!(" · each tuned first (--tune {b})")
        });
        let subtitle = format!(
            "{title} · {}{tuned_by}",
            common_provenance(&comparison, &measured).line()
        );
        figures::error(o.out, &runs, &subtitle)?;
        figures::control(o.out, &runs, &subtitle)?;
        let listed: Vec<&str> = comparison.entries.iter().map(|e| e.name.as_str()).collect();
        figures::metrics(o.out, &rows, &listed, &subtitle)?;
    }
    write_atomic(&o.out.join("comparison.csv"), csv(&rows).as_bytes())?;
    let json = serde_json::to_string_pretty(&rows).context("serialising the comparison")?;
    write_atomic(&o.out.join("comparison.json"), (json + "\n").as_bytes())?;
    // Written last: its presence means the rest is complete.
    write_atomic(
        &o.out.join("comparison.md"),
        markdown(&comparison, &rows, &measured, &tuned).as_bytes(),
    )?;
    Ok(Compared {
        origin: comparison.origin.clone(),
        out: o.out.to_path_buf(),
        rows,
        rank_by: comparison.rank_by.clone(),
    })
}

/// A number for a table: four significant digits, `—` where undefined.
fn short(v: Option<f64>) -> String {
    match v {
        None => "—".into(),
        Some(0.0) => "0".into(),
        Some(v) if v.abs() >= 1e4 || v.abs() < 1e-3 => format!("{v:.3e}"),
        Some(v) => {
            let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
            format!("{v:.digits$}")
        }
    }
}

/// A TOML value for a table, its numbers to four significant digits.
fn value(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => short(Some(*f)),
        toml::Value::Array(a) => {
            format!("[{}]", a.iter().map(value).collect::<Vec<_>>().join(", "))
        }
        toml::Value::Table(t) => {
            let kv: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", value(v)))
                .collect();
            format!("{{ {} }}", kv.join(", "))
        }
        other => other.to_string(),
    }
}

/// What each kind's law reads, beyond the measured state and $\xi_d$.
fn reads(kind: &str) -> &'static str {
    ControllerKind::from_name(kind).map_or("", |k| k.law().reads)
}

/// What produced every run of the comparison: the first's integrator, sampling and noise
/// (every entry shares them), with the overrides common to every entry.
fn common_provenance(c: &Comparison, measured: &[Measured]) -> Provenance {
    let mut p = measured
        .first()
        .map(|o| o.report.provenance.clone())
        .unwrap_or_else(|| Provenance {
            overrides: Vec::new(),
            integrator: String::new(),
            sampling: String::new(),
            noise: String::new(),
        });
    p.overrides
        .retain(|o| c.entries.iter().all(|e| e.sets.contains(o)));
    p
}

/// `comparison.md`: the verdict, the ranked table, how each controller was set, and what each
/// law reads.
fn markdown(c: &Comparison, rows: &[Row], measured: &[Measured], tuned: &[Tuned]) -> String {
    let mut s = String::from("# ppctl compare\n\n");
    let _ = writeln!(s, "Scenario: `{}`.", c.origin);
    if let Some(d) = c.tree.get("description").and_then(|v| v.as_str()) {
        let _ = writeln!(s, "{d}.");
    }
    if let Some(first) = measured.first() {
        let r = &first.report;
        let p = common_provenance(c, measured);
        let common: Vec<String> = p.overrides.iter().map(|o| format!("`--set {o}`")).collect();
        let _ = writeln!(
            s,
            "\nEvery controller runs on the same plant, actuator, reference, disturbance, sampling \
             and noise, and is judged by the same funnel (t_s = {}, final band ({}, {})) unless \
             its table below says otherwise. Integrator: {}; {}; noise {}; overrides: {}.\n",
            r.ts.map_or("∞".into(), |t| t.to_string()),
            r.final_band[0],
            r.final_band[1],
            p.integrator,
            p.sampling,
            p.noise,
            if common.is_empty() { "none".into() } else { common.join(" ") }
        );
    }
    let _ = writeln!(s, "**Verdict.** {}\n", verdict(rows, &c.rank_by));
    let _ = writeln!(
        s,
        "Ranked: the runs that kept the funnel first, by `{}` ({} is better); then the others \
         by how long they kept it, whatever their metrics; a run that diverged last. Equal \
         places are ties. A partial run's metrics (*italic*) cover only the seconds it ran.\n",
        c.rank_by,
        if larger_is_better(&c.rank_by) {
            "larger"
        } else {
            "smaller"
        }
    );
    s.push_str("| rank | controller | outcome | max \\|e\\| after t_s | settling | IAE | ITAE | ∫u² | TV(u) | peak \\|u\\| | RMS(f̂ − f̄) | min margin |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let partial = r.metrics.as_ref().is_some_and(|m| m.partial);
        let m = |name: &str| {
            let v = short(r.metric(name));
            if partial && v != "—" {
                format!("*{v}*")
            } else {
                v
            }
        };
        let outcome = if r.verdict.outcome == Outcome::Kept {
            r.verdict.describe()
        } else {
            format!("**{}**", r.verdict.describe())
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.rank,
            r.controller,
            outcome,
            m("max_abs_error_after_ts"),
            m("settling_time"),
            m("iae"),
            m("itae"),
            m("control_energy"),
            m("control_total_variation"),
            m("peak_abs_u"),
            m("disturbance_rms_error"),
            m("min_funnel_margin"),
        );
    }
    s.push_str(
        "\n— : undefined (no t_s, never settled, no estimate of f̄, or f̄ unknown: an FMU plant).\n",
    );
    let stopped: Vec<&Row> = rows.iter().filter(|r| r.reason.is_some()).collect();
    if !stopped.is_empty() {
        s.push_str("\nRuns that ended early:\n\n");
        for r in stopped {
            let _ = writeln!(
                s,
                "- {}: {}",
                r.controller,
                r.reason.as_deref().unwrap_or("")
            );
        }
    }
    if let Some(first) = tuned.first() {
        s.push_str(&tuning_md(c, first, tuned));
    }
    s.push_str("\n## The controllers\n\n| controller | reads | parameters |\n|---|---|---|\n");
    for r in rows {
        // The keys the kind reads, without the funnel every entry shares and the tables.
        let own: Vec<&str> = ControllerKind::from_name(r.kind).map_or_else(Vec::new, |k| {
            k.keys()
                .iter()
                .map(|key| key.split('.').next().unwrap_or(key))
                .collect()
        });
        let params: Vec<String> = r
            .parameters
            .iter()
            .filter(|(k, _)| {
                let k = k.as_str();
                (k == "ts" || k == "slope" || own.contains(&k)) && k != "fuzzy"
            })
            .map(|(k, v)| format!("{k} = {}", value(v)))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            r.controller,
            reads(r.kind),
            params.join(", ")
        );
    }
    s.push_str(
        "\nA law whose “reads” names no funnel runs without one and is judged by the \
         scenario's. ppc-lc and funnel control hold e in the scenario's funnel and their inner \
         stages in funnels of their own (`rho…`, `psi…`).\n\nEach controller's folder holds its \
         `trajectory.csv`, `metrics.json` (with every parameter) and `overview.png`.\n",
    );
    s
}

/// The section of `comparison.md` on `--tune`: what every controller was tuned on, and what
/// each tuning found.
fn tuning_md(c: &Comparison, first: &Tuned, tuned: &[Tuned]) -> String {
    let t = &first.tune;
    let weights: Vec<String> = t
        .objective
        .iter()
        .map(|(m, w)| format!("{w} × {m}"))
        .collect();
    let constraints: Vec<String> = t
        .constraints
        .iter()
        .map(|k| match k {
            Constraint::FunnelKept => "the funnel kept".to_string(),
            Constraint::Metric { name, min, max } => [
                min.map(|b| format!("{name} ≥ {b}")),
                max.map(|b| format!("{name} ≤ {b}")),
            ]
            .into_iter()
            .flatten()
            .collect::<Vec<_>>()
            .join(", "),
        })
        .collect();
    let mut s = format!(
        "\n## Tuning\n\nEvery controller was tuned first (`--tune {}`): CMA-ES over its main gains \
         (docs/comparison.md), seed {}, {} evaluations each, minimising {} subject to {}. Each \
         controller's `tuning.csv` holds its evaluations, `tuning.json` its summary.\n\n\
         | controller | keys | feasible | best objective | tuned values |\n|---|---|---|---|---|\n",
        t.budget,
        t.seed,
        t.budget,
        weights.join(" + "),
        if constraints.is_empty() {
            "nothing".into()
        } else {
            constraints.join(" and ")
        }
    );
    for (entry, t) in c.entries.iter().zip(tuned) {
        let sum = summary(&t.tune, &t.evaluations);
        let values: Vec<String> = t
            .tune
            .dimensions
            .iter()
            .filter_map(|d| {
                sum.values
                    .get(&d.key)
                    .map(|v| format!("{} = {}", d.key, short(Some(*v))))
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} of {} | {} | {} |",
            entry.name,
            t.tune.dimensions.len(),
            sum.feasible,
            sum.evaluations,
            if sum.feasible_found {
                short(sum.objective)
            } else {
                "none feasible".into()
            },
            values.join(", ")
        );
    }
    let infeasible: Vec<&str> = c
        .entries
        .iter()
        .zip(tuned)
        .filter(|(_, t)| !t.evaluations.iter().any(|e| e.value.feasible))
        .map(|(e, _)| e.name.as_str())
        .collect();
    if !infeasible.is_empty() {
        let _ = writeln!(
            s,
            "\n**No candidate met every constraint** for {}: each is compared at its least \
             violating candidate, which the table above judges as any other run.",
            infeasible.join(", ")
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_keep_four_significant_digits() {
        assert_eq!(short(Some(1234.5)), "1234");
        assert_eq!(short(Some(0.012346)), "0.01235");
        assert_eq!(short(Some(3.0)), "3.000");
        assert_eq!(short(Some(2.5e-5)), "2.500e-5");
        assert_eq!(short(Some(0.0)), "0");
        assert_eq!(short(None), "—");
    }
}
