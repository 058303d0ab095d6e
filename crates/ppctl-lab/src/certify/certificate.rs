//! From the $N$ runs to the certificate: the violations counted, the passes with the smallest
//! margins rerun finer, and the statement issued or refused.

use super::bound::clopper_pearson;
use super::spec::{Certification, CHECKED_PASSES, CHECK_REFINEMENT};
use crate::scenario::spec::IntegratorKind;
use crate::scenario::{Provenance, ScenarioError};
use crate::study::axis::AxisSpec;
use crate::study::results::metric;
use crate::study::{envelope_grid, run_point, RunRecord};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

/// The metric a pass's margin is: $\min_t \min(e - h_{low}, h_{up} - e)$, in $e$'s unit.
pub const MARGIN: &str = "min_funnel_distance";

/// A sample that did not keep its funnel.
#[derive(Debug, Clone, Serialize)]
pub struct Violation {
    /// Its run index (sample $j$ of the certificate's stream).
    pub run: u64,
    /// `left`, `stopped`, `failed` or `error`.
    pub outcome: &'static str,
    /// When it left the funnel or stopped, if it did.
    pub at: Option<f64>,
    /// Why it stopped, if it did.
    pub reason: Option<String>,
    /// Its values of the random axes, by key.
    pub values: BTreeMap<String, toml::Value>,
    /// The command line that runs it again.
    pub replay: String,
}

/// One pass run again, finer.
#[derive(Debug, Clone, Serialize)]
pub struct Recheck {
    /// Its run index.
    pub run: u64,
    /// Its margin as certified.
    pub margin: f64,
    /// Its outcome, finer.
    pub refined_outcome: &'static str,
    /// Its margin, finer (none if it did not run to the end).
    pub refined_margin: Option<f64>,
    /// Whether it kept its outcome and its margin moved by less than itself.
    pub holds: bool,
}

/// The numerical check: the passes with the smallest margins, rerun [`CHECK_REFINEMENT`]
/// times finer.
#[derive(Debug, Clone, Serialize)]
pub struct NumericalCheck {
    /// What was refined: `dt = 0.0001 → 1e-05`, or the tolerances.
    pub refinement: String,
    /// The passes, smallest margin first.
    pub passes: Vec<Recheck>,
    /// Whether every one holds.
    pub holds: bool,
}

/// The smallest margin of a pass.
#[derive(Debug, Clone, Serialize)]
pub struct SmallestMargin {
    /// The run.
    pub run: u64,
    /// Its margin.
    pub margin: f64,
    /// Its values of the random axes.
    pub values: BTreeMap<String, toml::Value>,
    /// The command line that runs it again.
    pub replay: String,
}

/// What `ppctl certify` writes as `certificate.json`, and renders as `certificate.md`.
#[derive(Debug, Clone, Serialize)]
pub struct Certificate {
    /// The ppctl that issued it.
    pub ppctl_version: String,
    /// The certify file.
    pub certify_file: String,
    /// The study file whose distribution it samples.
    pub study_file: String,
    /// The scenario file.
    pub scenario_file: String,
    /// The controller certified, when the study has a controller axis.
    pub controller: Option<String>,
    /// The scenario every sample starts from, resolved (every default written), as TOML.
    pub scenario: String,
    /// SHA-256 of [`scenario`](Self::scenario).
    pub scenario_sha256: String,
    /// The overrides applied to every run, in order.
    pub overrides: Vec<String>,
    /// The random axes, by key, as the study writes them.
    pub distribution: BTreeMap<String, AxisSpec>,
    /// $\varepsilon$.
    pub epsilon: f64,
    /// $\beta$.
    pub beta: f64,
    /// $k$.
    pub failures: u64,
    /// $N$.
    pub samples: u64,
    /// The samples' stream.
    pub seed: u64,
    /// How the stream is drawn.
    pub stream: String,
    /// Seeds it was checked against and does not reuse, by what they are.
    pub refused_seeds: Vec<(String, u64)>,
    /// The integrator, sampling and noise.
    pub provenance: Option<Provenance>,
    /// Samples that did not keep the funnel, in run order.
    pub violations: Vec<Violation>,
    /// The Clopper–Pearson interval of the violation probability at the observed count, at
    /// confidence $1 - \beta$.
    pub violation_interval: (f64, f64),
    /// The smallest margin of a pass.
    pub smallest_margin: Option<SmallestMargin>,
    /// The numerical check.
    pub check: NumericalCheck,
    /// Whether the statement holds.
    pub holds: bool,
    /// The statement, when it holds.
    pub statement: Option<String>,
    /// Why it is refused, when it does not.
    pub refused: Option<String>,
}

/// The overrides that integrate every run [`CHECK_REFINEMENT`] times finer, and what they
/// change in words.
pub fn refinement(cert: &Certification) -> Result<(Vec<String>, String), ScenarioError> {
    let (scenario, _) = cert.study.nominal()?;
    let sim = &scenario.spec.simulation;
    Ok(match sim.integrator {
        IntegratorKind::Dopri5 => {
            let (rtol, atol) = (sim.rtol / CHECK_REFINEMENT, sim.atol / CHECK_REFINEMENT);
            (
                vec![
                    format!("simulation.rtol={rtol:e}"),
                    format!("simulation.atol={atol:e}"),
                ],
                format!(
                    "dopri5 at rtol = {} → {rtol:e}, atol = {} → {atol:e}",
                    sim.rtol, sim.atol
                ),
            )
        }
        IntegratorKind::Rk4 | IntegratorKind::Euler => {
            let dt = sim.dt / CHECK_REFINEMENT;
            (
                vec![format!("simulation.dt={dt:e}")],
                format!("{:?} at dt = {} → {dt:e}", sim.integrator, sim.dt).to_lowercase(),
            )
        }
    })
}

/// Reruns the [`CHECKED_PASSES`] passes of `records` with the smallest margins, finer: each
/// must keep its funnel again, and its margin move by less than the margin itself.
pub fn numerical_check(
    cert: &Certification,
    records: &[RunRecord],
) -> Result<NumericalCheck, ScenarioError> {
    use rayon::prelude::*;
    let (sets, refinement) = refinement(cert)?;
    let finer = cert.study.with_sets(&sets)?;
    let grid = envelope_grid(&finer)?;
    let mut passes: Vec<(&RunRecord, f64)> = records
        .iter()
        .filter(|r| r.funnel_kept())
        .filter_map(|r| Some((r, metric(r, MARGIN)?)))
        .collect();
    passes.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.run.cmp(&b.0.run)));
    passes.truncate(CHECKED_PASSES);
    let rechecks: Vec<Recheck> = passes
        .par_iter()
        .map(|&(r, margin)| {
            let again = run_point(&finer, &finer.design.point(r.run), &grid);
            let refined_margin = metric(&again, MARGIN);
            let holds =
                again.funnel_kept() && refined_margin.is_some_and(|m| (m - margin).abs() < margin);
            Recheck {
                run: r.run,
                margin,
                refined_outcome: again.outcome_name(),
                refined_margin,
                holds,
            }
        })
        .collect();
    Ok(NumericalCheck {
        refinement,
        holds: rechecks.iter().all(|c| c.holds),
        passes: rechecks,
    })
}

/// The certificate of `cert` from its runs `records` (every one of its $N$ samples, by run
/// index) and their numerical `check`.
pub fn certificate(
    cert: &Certification,
    records: &[RunRecord],
    check: NumericalCheck,
) -> Result<Certificate, ScenarioError> {
    let study = &cert.study;
    let keys: Vec<&String> = study.design.axes.iter().map(|(k, _)| k).collect();
    let values_of = |r: &RunRecord| -> BTreeMap<String, toml::Value> {
        keys.iter()
            .map(|k| (*k).clone())
            .zip(r.values.iter().cloned())
            .filter(|(k, _)| k != crate::study::spec::CONTROLLER_AXIS)
            .collect()
    };
    let replay = |r: &RunRecord| study.replay_command(&study.design.point(r.run));
    let violations: Vec<Violation> = records
        .iter()
        .filter(|r| !r.funnel_kept())
        .map(|r| Violation {
            run: r.run,
            outcome: r.outcome_name(),
            at: r.funnel_left_at.or(r.ended_at),
            reason: r.reason.clone(),
            values: values_of(r),
            replay: replay(r),
        })
        .collect();
    let smallest_margin = records
        .iter()
        .filter(|r| r.funnel_kept())
        .filter_map(|r| Some((r, metric(r, MARGIN)?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(r, margin)| SmallestMargin {
            run: r.run,
            margin,
            values: values_of(r),
            replay: replay(r),
        });
    let (scenario, _) = study.nominal()?;
    let resolved = toml::to_string(&scenario.resolved_tree()).unwrap_or_default();
    let sha = Sha256::digest(resolved.as_bytes());
    let c = &cert.section;
    let count = violations.len() as u64;
    let n = records.len() as u64;
    let (holds, statement, refused) = if n != cert.samples {
        (
            false,
            None,
            Some(format!(
                "{n} runs of the {} the statement needs",
                cert.samples
            )),
        )
    } else if count > cert.failures {
        (
            false,
            None,
            Some(format!(
                "{count} of the {n} samples did not keep the funnel, more than the {} allowed",
                cert.failures
            )),
        )
    } else if !check.holds {
        (
            false,
            None,
            Some(format!(
                "the numerical check failed: a pass with one of the {} smallest margins, rerun with {}, did not keep its outcome or moved its margin by more than the margin itself; the margins are within the integration's own error",
                check.passes.len(),
                check.refinement
            )),
        )
    } else {
        let confidence = 1.0 - c.beta;
        (
            true,
            Some(format!(
                "With confidence 1 − β = {} (β = {}), a run drawn from this distribution leaves its funnel with probability at most ε = {}: {count} of {n} independent samples left it, at most k = {} allowed.",
                percent(confidence),
                shown(c.beta),
                shown(c.epsilon),
                cert.failures
            )),
            None,
        )
    };
    Ok(Certificate {
        ppctl_version: env!("CARGO_PKG_VERSION").into(),
        certify_file: cert.origin.clone(),
        study_file: cert.study_file.clone(),
        scenario_file: study.scenario_origin.clone(),
        controller: c.controller.clone(),
        scenario: resolved,
        scenario_sha256: sha.iter().map(|b| format!("{b:02x}")).collect(),
        overrides: study.sets.clone(),
        distribution: study
            .resolved
            .study
            .vary
            .iter()
            .filter(|(k, _)| *k != crate::study::spec::CONTROLLER_AXIS)
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect(),
        epsilon: c.epsilon,
        beta: c.beta,
        failures: cert.failures,
        samples: cert.samples,
        seed: c.seed,
        stream: format!(
            "sample j draws its values and its noise seed from ChaCha8 seeded by SplitMix64 of (seed {}, j), j = 0..{}: independent draws (a Latin hypercube's samples are not independent, so the study's sampling is not used)",
            c.seed,
            cert.samples
        ),
        refused_seeds: cert.refused_seeds.clone(),
        provenance: study.provenance(),
        violation_interval: clopper_pearson(count, n.max(1), 1.0 - c.beta),
        violations,
        smallest_margin,
        check,
        holds,
        statement,
        refused,
    })
}

/// `x` in its shortest round-trip form, in exponent form below $10^{-2}$ (`1e-3`, not
/// `0.001`) and from $10^{16}$ up.
pub fn shown(x: f64) -> String {
    if x != 0.0 && x.is_finite() && (x.abs() < 1e-2 || x.abs() >= 1e16) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `0.999999` as `99.9999 %`.
fn percent(p: f64) -> String {
    let text = format!("{:.10}", 100.0 * p);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    format!("{text} %")
}

impl Certificate {
    /// The certificate as Markdown: the statement or its refusal, what it covers and what it
    /// does not, and everything it rests on.
    pub fn markdown(&self) -> String {
        let mut md = String::from("# Certificate\n\n");
        match (&self.statement, &self.refused) {
            (Some(s), _) => md += &format!("**Statement.** {s}\n\n"),
            (None, Some(why)) => md += &format!("**Refused.** No statement: {why}.\n\n"),
            (None, None) => {}
        }
        md += &format!(
            "Violations: {} of {} samples. Clopper–Pearson interval of the violation probability at confidence 1 − β: [{}, {}].\n\n",
            self.violations.len(),
            self.samples,
            shown(self.violation_interval.0),
            shown(self.violation_interval.1)
        );
        md += "## What it covers\n\n";
        md += &format!(
            "This model (the scenario below, SHA-256 `{}`), this distribution of its keys, this integrator and sampling. The samples are independent draws that no tuning or study of the design used. It says nothing of a case outside the distribution, and it is not a worst case: a rare case can still break the funnel. `ppctl falsify` searches for one.\n\n",
            self.scenario_sha256
        );
        md += "## The rule\n\n";
        md += &format!(
            "With N independent samples and at most k violations, the statement holds when Σ_(i≤k) C(N,i) εⁱ (1−ε)^(N−i) ≤ β (Tempo, Calafiore & Dabbene 2013; Campi & Garatti 2008). ε = {}, β = {}, k = {}: N = {}.\n\n",
            shown(self.epsilon),
            shown(self.beta),
            self.failures,
            self.samples
        );
        md += "## The distribution\n\n| key | distribution |\n|---|---|\n";
        for (key, axis) in &self.distribution {
            let text = toml::Value::try_from(axis).map_or_else(|_| "?".into(), |v| v.to_string());
            md += &format!("| `{key}` | `{text}` |\n");
        }
        md += &format!("\nSamples: {}.\n\n", self.stream);
        for (what, seed) in &self.refused_seeds {
            md += &format!("- not seed {seed}: {what}\n");
        }
        md += "\n## The runs\n\n";
        md += &format!(
            "Study `{}` on scenario `{}`{}.\n",
            self.study_file,
            self.scenario_file,
            self.controller
                .as_ref()
                .map_or(String::new(), |c| format!(", controller `{c}`"))
        );
        if let Some(p) = &self.provenance {
            md += &format!("Produced with: {}.\n", p.line());
        }
        md += "\n## Violations\n\n";
        if self.violations.is_empty() {
            md += "None.\n";
        } else {
            md += "| run | outcome | at (s) | values | replay |\n|---|---|---|---|---|\n";
            for v in &self.violations {
                let values: Vec<String> =
                    v.values.iter().map(|(k, x)| format!("{k} = {x}")).collect();
                md += &format!(
                    "| {} | {} | {} | {} | `{}` |\n",
                    v.run,
                    v.outcome,
                    v.at.map_or("—".into(), shown),
                    values.join(", "),
                    v.replay
                );
            }
        }
        md += "\n## The smallest margin and the numerical check\n\n";
        match &self.smallest_margin {
            Some(m) => {
                md += &format!(
                    "The smallest margin of a pass, min over t of the distance of e to the nearer bound: {} (run {}): `{}`.\n\n",
                    shown(m.margin),
                    m.run,
                    m.replay
                )
            }
            None => md += "No sample kept its funnel.\n\n",
        }
        if self.check.passes.is_empty() {
            md += "There is no pass to check.\n";
        } else {
            md += &format!(
                "The {} passes with the smallest margins, rerun with {}: each must keep its funnel, and its margin move by less than the margin itself. {}\n\n",
                self.check.passes.len(),
                self.check.refinement,
                if self.check.holds { "Every one does." } else { "**Not every one does.**" }
            );
            md += "| run | margin | finer: outcome | finer: margin | holds |\n|---|---|---|---|---|\n";
            for c in &self.check.passes {
                md += &format!(
                    "| {} | {} | {} | {} | {} |\n",
                    c.run,
                    shown(c.margin),
                    c.refined_outcome,
                    c.refined_margin.map_or("—".into(), shown),
                    if c.holds { "yes" } else { "**no**" }
                );
            }
        }
        md += "\n## The scenario, resolved\n\n```toml\n";
        md += &self.scenario;
        md += "```\n";
        md
    }
}
