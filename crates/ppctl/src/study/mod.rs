//! `ppctl study`: a study file run in parallel, each finished run appended to a journal, so
//! that an interrupted study keeps what it finished and `--resume` completes it.
//!
//! Files in the output folder: `study.json` (what study this is: its hash and the ppctl
//! version), `runs.jsonl` (the journal: a finished run a line), and when every run is done
//! `runs.csv`, `runs.parquet`, `summary.json`, `summary.md` and the figures, each written
//! atomically. `docs/studies.md` documents them.

use crate::feedback::Feedback;
use crate::output::{create_dir, write_atomic};
use crate::BadInput;
use anyhow::{bail, Context, Result};
use ppctl_lab::study::results::summarised;
use ppctl_lab::study::summary::{quantiles, Rate};
use ppctl_lab::study::{envelope_grid, run_point, Envelope, RunRecord, Study};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

mod plots;
mod results;
mod shard;

use plots::write_figures;
use ppctl_lab::study::results::metric;
use results::{keep_worst, write_results};
pub(crate) use shard::gather;
pub use shard::{merge, shard_from, Merged, Shard};

/// What `study.json` says: which study the folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Manifest {
    /// A hash of the resolved study: file, scenario, overrides.
    study_hash: String,
    /// The ppctl that ran it.
    ppctl_version: String,
    /// Runs in the study.
    runs: u64,
    /// The share of a sharded study this folder holds, if it is a part.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    shard: Option<Shard>,
    /// A part's study as one self-contained file, and where its files were: what `merge`
    /// rebuilds it from.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    part: Option<PartOrigin>,
    /// The study as one self-contained file: what a resume of another study is compared
    /// with, to name the keys that differ.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    definition: Option<String>,
}

/// Where a part's study came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct PartOrigin {
    study_file: String,
    scenario_file: String,
    study: String,
}

/// The default output folder of a study: `studies/out/<file stem>`, and for a shard
/// `…/part-K-of-N`.
pub fn default_out(study: &Path, shard: Option<Shard>) -> std::path::PathBuf {
    let stem = study
        .file_stem()
        .map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
    let dir = Path::new("studies").join("out").join(stem);
    match shard {
        Some(s) => dir.join(format!("part-{}-of-{}", s.k, s.n)),
        None => dir,
    }
}

/// Options of `ppctl study`.
pub struct Options<'a> {
    /// The study file.
    pub path: &'a Path,
    /// Output folder.
    pub out: &'a Path,
    /// Worker threads (all cores if `None`).
    pub threads: Option<usize>,
    /// Complete the study in `out` instead of refusing a folder with runs in it.
    pub resume: bool,
    /// Write no figures.
    pub plots: bool,
    /// Only this share of the runs, into a part folder.
    pub shard: Option<Shard>,
    /// Keep the trajectories of this many worst runs.
    pub keep_trajectories: usize,
    /// `key=value` overrides.
    pub sets: &'a [String],
    /// Set (by the command line's Ctrl-C handler) to stop taking new runs: the runs in flight
    /// finish into the journal and the study ends saying how to resume it.
    pub stop: Option<&'a AtomicBool>,
    /// Told how many runs there are and how many are done, and of each run as it finishes.
    pub feedback: &'a dyn Feedback,
}

/// What a study (or a share of one) left in its folder.
#[derive(Debug)]
pub struct Studied {
    /// The output folder.
    pub out: std::path::PathBuf,
    /// The share it ran, for a part folder; None for the whole study.
    pub shard: Option<Shard>,
    /// Runs in the folder.
    pub runs: usize,
    /// Of those, the runs that kept their funnel (counted for the whole study only).
    pub kept: usize,
}

impl std::fmt::Display for Studied {
    /// What `ppctl study` prints: the folder, its runs, and how many kept their funnel or, for
    /// a part, how to join the parts.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.shard {
            Some(s) => writeln!(
                f,
                "wrote {}: part {}/{} of the study, {} runs; join the parts with `ppctl study merge`",
                self.out.display(),
                s.k,
                s.n,
                self.runs
            ),
            None => writeln!(
                f,
                "wrote {}: {} runs, funnel kept in {}",
                self.out.display(),
                self.runs,
                self.kept
            ),
        }
    }
}

/// Runs the study and writes its files.
pub fn study(o: &Options) -> Result<Studied> {
    let study = Study::load(o.path, o.sets)?;
    let started = std::time::Instant::now();
    let (records, envelope) = match execute(&study, o)? {
        Executed::Part(s, runs) => {
            return Ok(Studied {
                out: o.out.to_path_buf(),
                shard: Some(s),
                runs,
                kept: 0,
            });
        }
        Executed::All(records, envelope) => (records, envelope),
    };
    write_results(
        &study,
        &records,
        &envelope,
        o.out,
        o.plots,
        Some(started.elapsed().as_secs_f64()),
    )?;
    keep_worst(&study, &records, o.keep_trajectories, o.out)?;
    Ok(Studied {
        out: o.out.to_path_buf(),
        shard: None,
        runs: records.len(),
        kept: records.iter().filter(|r| r.funnel_kept()).count(),
    })
}

/// What [`execute`] leaves: a shard's part folder complete, or every run of the study.
pub(crate) enum Executed {
    /// The share, and how many runs it holds.
    Part(Shard, usize),
    /// Every run, by run index, and their envelopes.
    All(Vec<RunRecord>, Envelopes),
}

/// The study engine: runs the runs of `study` (of `o.shard`'s share, if given) that `o.out`'s
/// journal does not hold yet, in parallel, appending each to the journal as it finishes. An
/// interrupted run (`o.stop`) ends with the error that says how to resume.
pub(crate) fn execute(study: &Study, o: &Options) -> Result<Executed> {
    let total = study.design.total();
    let manifest = Manifest {
        study_hash: study_hash(study),
        ppctl_version: env!("CARGO_PKG_VERSION").into(),
        runs: total,
        shard: o.shard,
        part: o.shard.map(|_| PartOrigin {
            study_file: study.origin.clone(),
            scenario_file: study.scenario_origin.clone(),
            study: study.self_contained(),
        }),
        definition: Some(study.self_contained()),
    };
    create_dir(o.out)?;
    let journal_path = o.out.join("runs.jsonl");
    let done = prepare_folder(o, &manifest, &journal_path)?;
    let grid = envelope_grid(study)?;

    let mine = |i: &u64| o.shard.is_none_or(|s| s.holds(*i));
    let todo: Vec<u64> = (0..total)
        .filter(|i| mine(i) && !done.contains(i))
        .collect();
    o.feedback.note(&format!(
        "{}: {} runs ({} done, {} to run)",
        o.path.display(),
        total,
        done.len(),
        todo.len()
    ));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let mut journal = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&journal_path)
        .with_context(|| format!("cannot open {}", journal_path.display()))?;
    // A kill in the middle of a line leaves it without its end: end it, so that the next
    // record starts a line of its own (the cut one is ignored when read).
    if std::fs::read(&journal_path).is_ok_and(|b| b.last().is_some_and(|&c| c != b'\n')) {
        writeln!(journal)
            .with_context(|| format!("cannot append to {}", journal_path.display()))?;
    }
    o.feedback.start("runs", todo.len() as u64, 0);
    let (tx, rx) = std::sync::mpsc::channel::<RunRecord>();
    let written = std::thread::scope(|scope| -> Result<()> {
        let worker = scope.spawn(|| {
            pool.install(|| {
                todo.par_iter().for_each_with(tx, |tx, &i| {
                    if o.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                        return;
                    }
                    let record = run_point(study, &study.design.point(i), &grid);
                    // The receiver only goes away on a write error, which is reported there.
                    let _ = tx.send(record);
                });
            });
        });
        for record in rx {
            let line = serde_json::to_string(&record).context("cannot encode a run")?;
            writeln!(journal, "{line}")
                .and_then(|()| journal.flush())
                .with_context(|| format!("cannot append to {}", journal_path.display()))?;
            o.feedback.advance();
        }
        worker
            .join()
            .map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
        Ok(())
    });
    o.feedback.finish();
    written?;
    if o.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
        let finished = read_journal(&journal_path, None)?.len();
        let expected = (0..total).filter(|i| mine(i)).count();
        bail!(
            "interrupted: {finished} of {expected} runs are in {}; to complete the study, run \
             the same command with --resume",
            journal_path.display()
        );
    }

    let mut envelope = Envelopes::new(study)?;
    let records = read_journal(&journal_path, Some(&mut envelope))?;
    let expected = (0..total).filter(|i| mine(i)).count();
    if records.len() != expected {
        bail!(
            "{} holds {} of {} runs",
            journal_path.display(),
            records.len(),
            expected
        );
    }
    Ok(match o.shard {
        Some(s) => Executed::Part(s, records.len()),
        None => Executed::All(records, envelope),
    })
}

/// Checks what `out` already holds and returns the runs finished there.
pub(super) fn prepare_folder(
    o: &Options,
    manifest: &Manifest,
    journal: &Path,
) -> Result<BTreeSet<u64>> {
    let manifest_path = o.out.join("study.json");
    let existing = std::fs::read_to_string(&manifest_path).ok();
    match existing {
        Some(text) => {
            let old: Manifest = serde_json::from_str(&text).map_err(|_| {
                BadInput(format!(
                    "{} is not a study manifest; choose another --out",
                    manifest_path.display()
                ))
            })?;
            if old.study_hash != manifest.study_hash {
                let differ = match (&old.definition, &manifest.definition) {
                    (Some(a), Some(b)) => differing_keys(a, b),
                    _ => Vec::new(),
                };
                let which = if differ.is_empty() {
                    String::new()
                } else {
                    format!("; they differ in {}", differ.join(", "))
                };
                return Err(BadInput(format!(
                    "{} holds another study (hash {}, this one {}{which}); choose another --out",
                    o.out.display(),
                    old.study_hash,
                    manifest.study_hash
                ))
                .into());
            }
            if old.shard != manifest.shard {
                let share = |s: Option<Shard>| {
                    s.map_or("the whole study".into(), |s| {
                        format!("share {}/{}", s.k, s.n)
                    })
                };
                return Err(BadInput(format!(
                    "{} holds {} of this study, not {}; choose another --out",
                    o.out.display(),
                    share(old.shard),
                    share(manifest.shard)
                ))
                .into());
            }
            if !o.resume {
                return Err(BadInput(format!(
                    "{} already holds this study; add --resume to complete it, or choose another --out",
                    o.out.display()
                ))
                .into());
            }
            Ok(read_journal(journal, None)?.iter().map(|r| r.run).collect())
        }
        None => {
            if journal.exists() {
                return Err(BadInput(format!(
                    "{} has a journal but no study.json; choose another --out",
                    o.out.display()
                ))
                .into());
            }
            let text = serde_json::to_string_pretty(manifest)?;
            write_atomic(&manifest_path, text.as_bytes())?;
            Ok(BTreeSet::new())
        }
    }
}

/// The finished runs in the journal, by run index, each added to `envelope` (if given) as it
/// is read and kept without its error on the grid: what stays in memory is a row per run.
/// A last line cut short by a kill is ignored; it is run again.
pub(super) fn read_journal(
    path: &Path,
    mut envelope: Option<&mut Envelopes>,
) -> Result<Vec<RunRecord>> {
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    };
    let mut runs = BTreeMap::new();
    for line in std::io::BufReader::new(file).lines() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        let Ok(mut r) = serde_json::from_str::<RunRecord>(&line) else {
            continue;
        };
        if runs.contains_key(&r.run) {
            continue;
        }
        if let Some(env) = envelope.as_deref_mut() {
            env.add(&r);
        }
        r.e_on_grid = Vec::new();
        runs.insert(r.run, r);
    }
    Ok(runs.into_values().collect())
}

/// A hash of everything that decides the runs: the resolved study file, the scenario it
/// starts from and the overrides. FNV-1a over their TOML text: stable across platforms and
/// builds.
/// The dotted keys whose values differ between two studies' self-contained TOML texts (at
/// most ten, then `…`).
fn differing_keys(a: &str, b: &str) -> Vec<String> {
    fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flatten(&key, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let read = |text: &str| {
        let mut out = BTreeMap::new();
        if let Ok(t) = toml::from_str::<toml::Table>(text) {
            flatten("", &toml::Value::Table(t), &mut out);
        }
        out
    };
    let (a, b) = (read(a), read(b));
    let keys: BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let mut differ: Vec<String> = keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| format!("`{k}`"))
        .collect();
    if differ.len() > 10 {
        differ.truncate(10);
        differ.push("…".into());
    }
    differ
}

pub(super) fn study_hash(study: &Study) -> String {
    let text = format!(
        "{}\n{}\n{:?}",
        toml::to_string(&study.resolved).unwrap_or_default(),
        toml::to_string(&study.base).unwrap_or_default(),
        study.sets
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The envelope of every run, and on a `controller` axis one of each controller's runs: a
/// fixed size each, however many runs are added.
pub(super) struct Envelopes {
    /// Every run.
    pub(super) all: Envelope,
    /// Each controller's runs, by its table's name.
    pub(super) by_controller: BTreeMap<String, Envelope>,
    /// Where the controller axis is among the axes.
    axis: Option<usize>,
}

impl Envelopes {
    /// Empty envelopes on the study's time grid.
    pub(super) fn new(study: &Study) -> Result<Self> {
        Ok(Self {
            all: envelope_grid(study)?,
            by_controller: BTreeMap::new(),
            axis: study
                .design
                .axes
                .iter()
                .position(|(k, _)| k == ppctl_lab::study::spec::CONTROLLER_AXIS),
        })
    }

    /// Adds a run's error on the grid to every envelope it belongs to.
    fn add(&mut self, r: &RunRecord) {
        self.all.add(&r.e_on_grid);
        if let Some(name) = self.axis.and_then(|a| r.values.get(a)?.as_str()) {
            let empty = || {
                let t = &self.all.t;
                Envelope::new(t[0], t[t.len() - 1], t.len())
            };
            if !self.by_controller.contains_key(name) {
                self.by_controller.insert(name.to_string(), empty());
            }
            if let Some(env) = self.by_controller.get_mut(name) {
                env.add(&r.e_on_grid);
            }
        }
    }
}
