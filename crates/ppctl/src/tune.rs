//! `ppctl tune` and `ppctl falsify`: one search over a scenario's keys (`ppctl_lab::tune`), each
//! evaluation journalled as it finishes so that `--resume` completes an interrupted search to
//! the uninterrupted result.
//!
//! Into the output folder: `tune.json` (which search the folder holds), `evaluations.jsonl` (the
//! journal), then `evaluations.csv` and `.parquet`, `summary.json`, the scenario with the found
//! values in place (`best.toml` for a tuning, `worst.toml` for a falsification; `ppctl run` takes
//! it unchanged), `convergence.svg/png` and that run's folder (`best/`, `worst/`); `summary.md`
//! last.

use crate::feedback::Feedback;
use crate::output::{create_dir, write_atomic};
use crate::plot::{self, palette, Figure, Panel, Series, Style};
use crate::report;
use crate::BadInput;
use anyhow::{bail, Context, Result};
use ppctl_lab::tune::results::{convergence, evaluations_table, summary, Summary};
use ppctl_lab::tune::{self, Evaluation, Mode, Tune};
use ppctl_sim::closed_loop::Outcome;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Options of `ppctl tune` and `ppctl falsify`.
pub struct Options<'a> {
    /// Which of the two.
    pub mode: Mode,
    /// The tune file.
    pub path: &'a Path,
    /// Output folder.
    pub out: &'a Path,
    /// Worker threads (all cores if `None`).
    pub threads: Option<usize>,
    /// Complete the tuning in `out`.
    pub resume: bool,
    /// Replaces `tune.budget`.
    pub budget: Option<usize>,
    /// Replaces `tune.seed`.
    pub seed: Option<u64>,
    /// Write no figures.
    pub plots: bool,
    /// `key=value` overrides of the scenario.
    pub sets: &'a [String],
    /// Told what the search is and of each evaluation as it finishes.
    pub feedback: &'a dyn Feedback,
}

/// The default output folder: `tuning/out/<file stem>`.
pub fn default_out(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(|| "search".into(), |s| s.to_string_lossy().into_owned());
    Path::new("tuning").join("out").join(stem)
}

/// The name of the found scenario and of its run's folder: `best` or `worst`.
fn found(mode: Mode) -> &'static str {
    match mode {
        Mode::Tune => "best",
        Mode::Falsify => "worst",
    }
}

/// Which tuning a folder holds: the tune file's text and everything that changes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
    tune_file: String,
    text: String,
    sets: Vec<String>,
    budget: usize,
    #[serde(default)]
    seed: u64,
    ppctl_version: String,
}

/// A line of the journal.
#[derive(Debug, Serialize, Deserialize)]
struct Journalled {
    point: Vec<f64>,
    evaluation: Evaluation,
}

/// What a search found: its summary (`summary.json`), and where its files are.
#[derive(Debug)]
pub struct Searched {
    /// Which search it was.
    pub mode: Mode,
    /// The output folder.
    pub out: PathBuf,
    /// The summary.
    pub summary: Summary,
}

impl Searched {
    /// Why `ppctl tune` or `ppctl falsify` fails (exit 1) though its files are written: a
    /// tuning that found no feasible candidate, a falsification that found a run that did not
    /// keep its funnel. None otherwise.
    pub fn failure(&self) -> Option<String> {
        let s = &self.summary;
        let best = s.best.map_or("none".into(), |i| format!("evaluation {i}"));
        match self.mode {
            Mode::Falsify => s
                .verdict
                .as_ref()
                .filter(|v| v.outcome != Outcome::Kept)
                .map(|v| {
                    format!(
                        "found a violation: {} ({best}); worst.toml runs it",
                        v.describe()
                    )
                }),
            Mode::Tune => (!s.feasible_found).then(|| {
                format!(
                    "no candidate met every constraint in {} evaluations; best.toml holds the \
                     least violating one (violation {})",
                    s.evaluations,
                    s.violation.map_or("-".into(), |v| format!("{v:.4}"))
                )
            }),
        }
    }
}

impl std::fmt::Display for Searched {
    /// What `ppctl tune` and `ppctl falsify` print: the evaluations and the best (or worst)
    /// found, and for a tuning its values, its main metrics and how to run it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (s, out) = (&self.summary, self.out.display());
        let best = s.best.map_or("none".into(), |i| format!("evaluation {i}"));
        let objective = s.objective.map_or("-".into(), |j| format!("{j:.6}"));
        if self.mode == Mode::Falsify {
            let values: Vec<String> = s.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            return writeln!(
                f,
                "wrote {out}: {} evaluations; smallest distance to a bound {objective} ({best}: {})",
                s.evaluations,
                values.join(", ")
            );
        }
        writeln!(
            f,
            "wrote {out}: {} evaluations, {} feasible{}; best: {best}, objective {objective}",
            s.evaluations,
            s.feasible,
            s.first_feasible
                .map_or(String::new(), |i| format!(", the first at evaluation {i}")),
        )?;
        for (key, value) in &s.values {
            writeln!(f, "  {key} = {value}")?;
        }
        if let Some(m) = &s.metrics {
            writeln!(
                f,
                "  iae = {:.5}, peak |u| = {:.5}, total variation of u = {:.5}",
                m.iae, m.peak_abs_u, m.control_total_variation
            )?;
        }
        writeln!(
            f,
            "run it: ppctl run {}",
            self.out.join("best.toml").display()
        )
    }
}

/// Runs the search and writes its files; its summary, whatever it found: an error only for
/// bad input, a folder that cannot be written, or a search in which not one candidate could
/// run.
pub fn search(o: &Options) -> Result<Searched> {
    let mut t = Tune::load(o.mode, o.path, o.sets, o.budget)?;
    if let Some(seed) = o.seed {
        t.seed = seed;
    }
    create_dir(o.out).map_err(|e| BadInput(format!("{e:#}")))?;
    let manifest = Manifest {
        tune_file: o.path.display().to_string(),
        text: std::fs::read_to_string(o.path).unwrap_or_default(),
        sets: o.sets.to_vec(),
        budget: t.budget,
        seed: t.seed,
        ppctl_version: env!("CARGO_PKG_VERSION").into(),
    };
    let journal_path = o.out.join("evaluations.jsonl");
    let known = prepare_folder(o, &manifest, &journal_path)?;
    o.feedback.note(&format!(
        "{}: {} dimensions{}, budget {} ({} evaluated before)",
        o.path.display(),
        t.dimensions.len(),
        t.samples.as_ref().map_or(String::new(), |m| format!(
            ", {} samples each",
            m.points.len()
        )),
        t.budget,
        known.len()
    ));
    let journal = Mutex::new(
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&journal_path)
            .with_context(|| format!("cannot open {}", journal_path.display()))?,
    );
    let failure = Mutex::new(None::<String>);
    o.feedback
        .start("evaluations", t.budget as u64, known.len() as u64);
    let done = |point: &[f64], e: &Evaluation| {
        let line = serde_json::to_string(&Journalled {
            point: point.to_vec(),
            evaluation: e.clone(),
        });
        let written = line.map_err(anyhow::Error::from).and_then(|line| {
            let mut f = journal
                .lock()
                .map_err(|_| anyhow::anyhow!("journal lock"))?;
            writeln!(f, "{line}")?;
            f.flush()?;
            Ok(())
        });
        if let Err(err) = written {
            if let Ok(mut f) = failure.lock() {
                f.get_or_insert(format!(
                    "cannot append to {}: {err:#}",
                    journal_path.display()
                ));
            }
        }
        o.feedback.advance();
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let evaluations = pool.install(|| tune::run(&t, known, &done));
    o.feedback.finish();
    if let Some(err) = failure.into_inner().ok().flatten() {
        bail!(err);
    }
    write_results(&t, &evaluations, o.out, o.plots)?;
    Ok(Searched {
        mode: o.mode,
        out: o.out.to_path_buf(),
        summary: could_run(summary(&t, &evaluations), &evaluations)?,
    })
}

/// `summary`, or an error if not one candidate of `evaluations` could run (their values made
/// every scenario invalid).
pub fn could_run(summary: Summary, evaluations: &tune::Evaluations) -> Result<Summary> {
    if summary.verdict.is_none() {
        let reason = evaluations
            .first()
            .and_then(|e| e.value.reason.clone())
            .unwrap_or_default();
        bail!(
            "no candidate could run in {} evaluations (the first: {reason})",
            summary.evaluations
        );
    }
    Ok(summary)
}

/// Checks what `out` holds and returns the candidates evaluated there before.
fn prepare_folder(
    o: &Options,
    manifest: &Manifest,
    journal: &Path,
) -> Result<Vec<(Vec<f64>, Evaluation)>> {
    let manifest_path = o.out.join("tune.json");
    match std::fs::read_to_string(&manifest_path).ok() {
        Some(text) => {
            let old: Manifest = serde_json::from_str(&text).map_err(|_| {
                BadInput(format!(
                    "{} is not a search's manifest; choose another --out",
                    manifest_path.display()
                ))
            })?;
            if &old != manifest {
                return Err(BadInput(format!(
                    "{} holds another search (of {}, budget {}, --set {:?}); choose another --out",
                    o.out.display(),
                    old.tune_file,
                    old.budget,
                    old.sets
                ))
                .into());
            }
            if !o.resume {
                return Err(BadInput(format!(
                    "{} already holds this search; add --resume to complete it, or choose another --out",
                    o.out.display()
                ))
                .into());
            }
            read_journal(journal)
        }
        None => {
            if journal.exists() {
                return Err(BadInput(format!(
                    "{} has a journal but no tune.json; choose another --out",
                    o.out.display()
                ))
                .into());
            }
            write_atomic(
                &manifest_path,
                serde_json::to_string_pretty(manifest)?.as_bytes(),
            )?;
            Ok(Vec::new())
        }
    }
}

/// The journal's evaluations; a line cut short by a kill is skipped (its candidate is run
/// again).
fn read_journal(path: &Path) -> Result<Vec<(Vec<f64>, Evaluation)>> {
    let Ok(file) = std::fs::File::open(path) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for line in std::io::BufReader::new(file).lines() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        if let Ok(j) = serde_json::from_str::<Journalled>(&line) {
            out.push((j.point, j.evaluation));
        }
    }
    Ok(out)
}

/// The result files, `summary.md` last.
fn write_results(t: &Tune, evaluations: &tune::Evaluations, out: &Path, plots: bool) -> Result<()> {
    let table = evaluations_table(t, evaluations)?;
    crate::table::write_csv(&out.join("evaluations.csv"), &table)?;
    crate::table::write_parquet(&out.join("evaluations.parquet"), &table)?;
    let s = summary(t, evaluations);
    write_atomic(
        &out.join("summary.json"),
        (serde_json::to_string_pretty(&s)? + "\n").as_bytes(),
    )?;
    // A candidate that could not run (its values make the scenario invalid) has no scenario
    // to write: only one that ran is found.
    if let Some(b) = tune::best(evaluations).filter(|b| b.value.verdict.is_some()) {
        let name = found(t.mode);
        let tree = t.tree_of(&b.point)?;
        let over = t.samples.as_ref().map_or(String::new(), |m| {
            format!(
                "\n# over {} samples of {}; this is its nominal scenario",
                m.points.len(),
                m.origin
            )
        });
        let text = format!(
            "# Found by `ppctl {} {}` (evaluation {} of {}): {}{over}\n{}",
            t.mode.section(),
            t.origin,
            s.best.unwrap_or(0),
            s.evaluations,
            t.sets_of(&b.point).join(", "),
            toml::to_string(&tree).with_context(|| format!("writing {name}.toml"))?
        );
        write_atomic(&out.join(format!("{name}.toml")), text.as_bytes())?;
        // The found run, as `ppctl run` writes it.
        let scenario = t.scenario(&b.point)?;
        let mut built = scenario.build()?;
        let measured = report::run(&scenario, &mut built)?;
        report::write(
            &out.join(name),
            &measured,
            None,
            &format!(
                "{}: {name}",
                scenario.spec.name.as_deref().unwrap_or(&t.scenario_origin)
            ),
            plots,
        )?;
    }
    if plots && !evaluations.is_empty() {
        convergence_figure(t, evaluations, &out.join("convergence"))?;
    }
    write_atomic(&out.join("summary.md"), summary_md(t, &s).as_bytes())
}

/// `convergence.svg/png`: the best feasible objective and the smallest violation so far,
/// against the evaluations.
fn convergence_figure(t: &Tune, evaluations: &tune::Evaluations, stem: &Path) -> Result<()> {
    let (objective, violation) = convergence(evaluations);
    // The evaluations table's numbering, from 0.
    let k: Vec<f64> = (0..evaluations.len()).map(|i| i as f64).collect();
    let objective: Vec<f64> = objective.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    // On a log scale: a violation of 1.74 against a first one of 500 is not 0. Zero (a
    // feasible candidate found) has no logarithm and is not drawn.
    let violation: Vec<f64> = violation
        .iter()
        .map(|&v| {
            if v > 0.0 && v < f64::MAX {
                v.log10()
            } else {
                f64::NAN
            }
        })
        .collect();
    let feasible_from = objective.iter().position(|j| j.is_finite());
    let objective_title = match feasible_from {
        None => "best feasible objective: no feasible candidate yet".to_string(),
        Some(i) => format!("best feasible objective (the first at evaluation {i})"),
    };
    let violation_title = match feasible_from {
        None => "smallest total violation V (docs/tuning.md), log10".to_string(),
        Some(i) => {
            format!("smallest total violation V (docs/tuning.md), log10; 0 from evaluation {i} on")
        }
    };
    let fig = Figure {
        title: Some(format!(
            "{} {}: best so far\n{} dimensions · budget {} · seed {}",
            t.mode.section(),
            t.origin,
            t.dimensions.len(),
            t.budget,
            t.seed
        )),
        panels: vec![
            Panel {
                legend: None,
                ..Panel::new(objective_title, "evaluation", "objective").with(Series::new(
                    "",
                    k.clone(),
                    objective,
                    Style::solid(palette::BLUE),
                ))
            },
            Panel {
                legend: None,
                ..Panel::new(violation_title, "evaluation", "log10 V").with(Series::new(
                    "",
                    k,
                    violation,
                    Style::solid(palette::RED),
                ))
            },
        ],
        layout: (2, 1),
    };
    plot::save(&fig, stem)
}

/// `summary.md`.
fn summary_md(t: &Tune, s: &Summary) -> String {
    let over = match (&t.samples, &t.study) {
        (None, None) => format!("Scenario `{}`", s.scenario),
        (None, Some(study)) => format!(
            "Scenario `{}` as study `{study}` runs it, over the supports of the study's axes",
            s.scenario
        ),
        (Some(m), _) => format!(
            "Study `{}`: every candidate on the same {} samples, objective aggregated by {}; \
             a constraint holds only if it holds in every sample",
            m.origin,
            m.points.len(),
            m.aggregate.name()
        ),
    };
    let mut md = format!(
        "# ppctl {} {}\n\n{over}; seed {}, budget {}, {} evaluations",
        t.mode.section(),
        s.tune,
        s.seed,
        s.budget,
        s.evaluations,
    );
    md += &match t.mode {
        Mode::Tune => format!(", {} feasible.\n\n", s.feasible),
        Mode::Falsify => ".\n\n".into(),
    };
    let weights: Vec<String> = s
        .objective_weights
        .iter()
        .map(|(m, w)| format!("{w} × {m}"))
        .collect();
    md += &format!("Objective: {}.\n\n", weights.join(" + "));
    if t.mode == Mode::Tune && !s.feasible_found {
        md += "**No candidate met every constraint.** The best below is the least violating.\n\n";
    }
    md += "| key | min | max | scale | best |\n|---|---|---|---|---|\n";
    for d in &t.dimensions {
        md += &format!(
            "| `{}` | {} | {} | {:?} | {} |\n",
            d.key,
            d.min,
            d.max,
            d.scale,
            s.values
                .get(&d.key)
                .map_or("—".into(), |v| format!("{v:.6}"))
        );
    }
    md += &format!(
        "\n{}: evaluation {}, objective {}, outcome {}.\n",
        match t.mode {
            Mode::Tune => "Best",
            Mode::Falsify => "Worst case (the smallest distance to a bound)",
        },
        s.best.map_or("—".into(), |i| i.to_string()),
        s.objective.map_or("—".into(), |j| format!("{j:.6}")),
        s.outcome
    );
    if !s.constraints.is_empty() {
        md += "\n| constraint | holds | margin |\n|---|---|---|\n";
    }
    for c in &s.constraints {
        md += &format!(
            "| {} | {} | {} |\n",
            c.name,
            if c.holds { "yes" } else { "**no**" },
            c.margin.map_or("—".into(), |m| format!("{m:.6}"))
        );
    }
    let name = found(t.mode);
    match (&s.verdict, s.study.as_ref().and_then(|m| m.samples)) {
        (Some(v), Some(n)) => {
            md += &format!(
                "\nIts samples: {} of {} kept the funnel; the worst (run {} of the study): {}.\n",
                n.kept,
                n.runs,
                n.worst,
                v.describe()
            );
        }
        (Some(v), None) => md += &format!("\nIts run: {}.\n", v.describe()),
        _ => {}
    }
    md += &format!("\n`{name}.toml` runs unchanged with `ppctl run`; `{name}/` holds that run.\n");
    md
}
