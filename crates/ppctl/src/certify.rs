//! `ppctl certify`: $N$ fresh samples of a study's distribution run on the study engine
//! (parallel, journalled, `--resume`, shards), then the statement "with confidence
//! $1 - \beta$, a run leaves its funnel with probability at most $\varepsilon$" issued or
//! refused.
//!
//! Files in the output folder: the study engine's `study.json` and `runs.jsonl`; when every
//! run is done `runs.csv`, `runs.parquet`, `certificate.json`, `certificate.md`, `margins.svg`
//! and `.png`, `certify.json` (what merges a shard), and `worst.toml` (the earliest
//! violation) when there is one. `docs/certify.md` documents them.

use crate::output::{create_dir, write_atomic};
use crate::study::{self, Executed, Shard};
use crate::BadInput;
use anyhow::{Context, Result};
use ppctl_lab::certify::certificate::{shown, MARGIN};
use ppctl_lab::certify::{certificate, numerical_check, Certificate, Certification, Header};
use ppctl_lab::study::results::{metric, runs_table};
use ppctl_lab::study::{run_point, RunRecord, Study};
use std::path::{Path, PathBuf};

/// The default output folder: `certify/out/<file stem>`, and for a shard `…/part-K-of-N`.
pub fn default_out(path: &Path, shard: Option<Shard>) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(|| "certify".into(), |s| s.to_string_lossy().into_owned());
    let dir = Path::new("certify").join("out").join(stem);
    match shard {
        Some(s) => dir.join(format!("part-{}-of-{}", s.k, s.n)),
        None => dir,
    }
}

/// The runs [`dry_run`] times to estimate the work.
const TIMED_RUNS: u64 = 4;

/// What [`run`] leaves.
#[derive(Debug)]
pub enum Certified {
    /// A shard's part folder, complete.
    Part {
        /// The share.
        shard: Shard,
        /// Runs it holds.
        runs: usize,
        /// The part folder.
        out: PathBuf,
    },
    /// Every sample run: the certificate, issued or refused, and its files written.
    Done {
        /// The certificate.
        certificate: Box<Certificate>,
        /// The output folder.
        out: PathBuf,
    },
}

impl Certified {
    /// Why `ppctl certify` fails (exit 1) though its files are written: the statement was
    /// refused. None for a statement issued, or a part.
    pub fn failure(&self) -> Option<String> {
        match self {
            Self::Done { certificate: c, .. } if c.statement.is_none() => Some(format!(
                "refused: {}",
                c.refused
                    .as_deref()
                    .unwrap_or("the statement does not hold")
            )),
            _ => None,
        }
    }
}

impl std::fmt::Display for Certified {
    /// What `ppctl certify` prints at its end: the samples and violations with their interval,
    /// and the statement, or the first violations of a refusal; for a part, how to join the
    /// parts.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (c, out) = match self {
            Self::Part { shard, runs, out } => {
                return writeln!(
                    f,
                    "wrote {}: part {}/{} of the certification, {runs} runs; join the parts with `ppctl certify merge PART… --out DIR`",
                    out.display(),
                    shard.k,
                    shard.n
                )
            }
            Self::Done { certificate, out } => (certificate, out),
        };
        writeln!(
            f,
            "wrote {}: {} samples, {} violations (Clopper–Pearson at 1 − β: [{}, {}])",
            out.display(),
            c.samples,
            c.violations.len(),
            shown(c.violation_interval.0),
            shown(c.violation_interval.1)
        )?;
        if let Some(s) = &c.statement {
            return writeln!(f, "{s}");
        }
        for v in c.violations.iter().take(10) {
            writeln!(f, "  violation: run {} {} — {}", v.run, v.outcome, v.replay)?;
        }
        if c.violations.len() > 10 {
            writeln!(f, "  … {} more in certificate.md", c.violations.len() - 10)?;
        }
        Ok(())
    }
}

/// The line `ppctl certify` prints before any run: ε, β, the failures allowed $k$, the
/// samples $N$ they need, and the seed.
pub fn headline(cert: &Certification, path: &Path) -> String {
    let c = &cert.section;
    format!(
        "{}: ε = {}, β = {}, k = {}: N = {} samples, seed {}",
        path.display(),
        shown(c.epsilon),
        shown(c.beta),
        cert.failures,
        cert.samples,
        c.seed
    )
}

/// Runs the certification of `o.path` into `o.out` on the study engine and writes its
/// files: the certificate, issued or refused, is the result (the front end decides what a
/// refusal means).
pub fn run(o: &study::Options) -> Result<Certified> {
    let cert = Certification::load(o.path, o.sets)?;
    run_certification(&cert, o)
}

/// [`run`] of a certification already read.
pub fn run_certification(cert: &Certification, o: &study::Options) -> Result<Certified> {
    let out = o.out.to_path_buf();
    Ok(match study::execute(&cert.study, o)? {
        Executed::Part(shard, runs) => {
            write_header(cert, o.out)?;
            Certified::Part { shard, runs, out }
        }
        Executed::All(records, _) => Certified::Done {
            certificate: Box::new(finish(cert, &records, o.out, o.plots)?),
            out,
        },
    })
}

/// `ppctl certify merge`: the parts of a sharded certification joined, and certified as the
/// unsharded run would be; the statement's refusal is [`Certified::failure`].
pub fn merge(parts: &[PathBuf], out: &Path, plots: bool) -> Result<Certified> {
    Ok(Certified::Done {
        certificate: Box::new(merged(parts, out, plots)?),
        out: out.to_path_buf(),
    })
}

/// The certificate of the parts joined into `out`, its files written.
pub fn merged(parts: &[PathBuf], out: &Path, plots: bool) -> Result<Certificate> {
    let g = study::gather(parts, "ppctl certify")?;
    let mut header: Option<Header> = None;
    for dir in parts {
        let path = dir.join("certify.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            BadInput(format!(
                "{}: cannot read: {e}; is it a part of `ppctl certify`?",
                path.display()
            ))
        })?;
        let h: Header = serde_json::from_str(&text)
            .map_err(|e| BadInput(format!("{}: not a certification: {e}", path.display())))?;
        match &header {
            Some(first) if *first != h => {
                return Err(BadInput(format!(
                    "{} holds another certification than {}",
                    dir.display(),
                    parts[0].display()
                ))
                .into())
            }
            _ => header = Some(h),
        }
    }
    let header = header.ok_or_else(|| BadInput("no part folders given".into()))?;
    g.write_journal(out)?;
    let cert = Certification::from_header(header, g.study);
    finish(&cert, &g.records, out, plots)
}

/// `certify.json`: what merges a part.
fn write_header(cert: &Certification, out: &Path) -> Result<()> {
    let text = serde_json::to_string_pretty(&cert.header())?;
    write_atomic(&out.join("certify.json"), text.as_bytes())
}

/// Counts, checks and writes the certificate of every run `records`.
fn finish(
    cert: &Certification,
    records: &[RunRecord],
    out: &Path,
    plots: bool,
) -> Result<Certificate> {
    create_dir(out)?;
    write_header(cert, out)?;
    let check = numerical_check(cert, records)?;
    let c = certificate(cert, records, check)?;
    let study = &cert.study;
    let keys: Vec<String> = study.design.axes.iter().map(|(k, _)| k.clone()).collect();
    let table = runs_table(&keys, records)?;
    crate::table::write_csv(&out.join("runs.csv"), &table)?;
    crate::table::write_parquet(&out.join("runs.parquet"), &table)?;
    write_atomic(
        &out.join("certificate.json"),
        serde_json::to_string_pretty(&c)?.as_bytes(),
    )?;
    write_atomic(&out.join("certificate.md"), c.markdown().as_bytes())?;
    let worst = out.join("worst.toml");
    match earliest_violation(&c) {
        Some(run) => write_atomic(&worst, worst_toml(study, run)?.as_bytes())?,
        None if worst.exists() => std::fs::remove_file(&worst)
            .with_context(|| format!("cannot remove {}", worst.display()))?,
        None => {}
    }
    if plots {
        let margins: Vec<f64> = records
            .iter()
            .filter(|r| r.funnel_kept())
            .filter_map(|r| metric(r, MARGIN))
            .collect();
        let subtitle = study.provenance().map(|p| p.line()).unwrap_or_default();
        let folder = crate::study_figures::Folder {
            dir: out,
            subtitle: &subtitle,
        };
        crate::study_figures::margins(
            &folder,
            "margins",
            MARGIN,
            &margins,
            c.smallest_margin.as_ref().map(|m| m.margin),
        )?;
    }
    Ok(c)
}

/// The run of the earliest violation: the one that left its funnel first (a run that could
/// not start counts at $t = 0$), the lower run index on a tie.
fn earliest_violation(c: &Certificate) -> Option<u64> {
    c.violations
        .iter()
        .min_by(|a, b| {
            let t = |v: &ppctl_lab::certify::certificate::Violation| v.at.unwrap_or(0.0);
            t(a).total_cmp(&t(b)).then(a.run.cmp(&b.run))
        })
        .map(|v| v.run)
}

/// Run `run`'s scenario as one file: `ppctl run worst.toml` replays it.
fn worst_toml(study: &Study, run: u64) -> Result<String> {
    let point = study.design.point(run);
    let pairs: Vec<(&str, &toml::Value)> = study
        .design
        .axes
        .iter()
        .map(|(k, _)| k.as_str())
        .zip(&point.values)
        .collect();
    let tree = study.tree_with(&pairs, Some(point.noise_seed))?;
    Ok(format!(
        "# Sample {run} of the certification: the earliest violation. `ppctl run` replays it.\n{}",
        toml::to_string(&tree)?
    ))
}

/// `--dry-run`: $N$, and the work it means from a few timed runs, in the line the command
/// prints; nothing is written.
pub fn dry_run(cert: &Certification) -> Result<String> {
    let study = &cert.study;
    let grid = ppctl_lab::study::envelope_grid(study)?;
    let timed = TIMED_RUNS.min(cert.samples);
    let started = std::time::Instant::now();
    for i in 0..timed {
        run_point(study, &study.design.point(i), &grid);
    }
    // One thread, one run after another: its wall-clock time is the runs' CPU time on a
    // machine that is not busy.
    let each = started.elapsed().as_secs_f64() / timed.max(1) as f64;
    let threads = rayon::current_num_threads();
    Ok(format!(
        "dry run: {} runs; the first {timed} took {:.3} s each on one thread, so about {} of CPU in all, {} on {threads} threads; nothing written",
        cert.samples,
        each,
        duration(each * cert.samples as f64),
        duration(each * cert.samples as f64 / threads as f64),
    ))
}

/// Seconds in words: `42 s`, `3.5 min`, `2.1 h`, `4.0 days`.
fn duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / 86_400.0)
    }
}
