//! `ppctl study`: a study file run in parallel, each finished run appended to a journal, so
//! that an interrupted study keeps what it finished and `--resume` completes it.
//!
//! Files in the output folder: `study.json` (what study this is: its hash and the ppctl
//! version), `runs.jsonl` (the journal: a finished run a line), and when every run is done
//! `runs.csv`, `runs.parquet`, `summary.json`, `summary.md` and the figures, each written
//! atomically. `docs/studies.md` documents them.

use crate::output::{create_dir, write_atomic};
use crate::table::{Column, Table};
use crate::BadInput;
use anyhow::{bail, Context, Result};
use ppctl_sim::study::summary::{quantiles, wilson, Quantiles, Rate};
use ppctl_sim::study::{run_point, Envelope, RunRecord, Status, Study};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, Write};
use std::path::Path;

/// The metrics of `metrics.json`, in its order: the runs table's metric columns.
const METRICS: &[&str] = &[
    "max_abs_error_after_ts",
    "settling_time",
    "min_funnel_margin",
    "min_funnel_distance",
    "iae",
    "ise",
    "itae",
    "control_total_variation",
    "control_energy",
    "peak_abs_u",
    "disturbance_rms_error",
];

/// What `study.json` says: which study the folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Manifest {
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
}

/// Where a part's study came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct PartOrigin {
    study_file: String,
    scenario_file: String,
    study: String,
}

/// Share `k` of `n` (1-based): the runs $i$ with $i \bmod n = k - 1$.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// $k$.
    pub k: u64,
    /// $n$.
    pub n: u64,
}

impl Shard {
    fn holds(&self, run: u64) -> bool {
        run % self.n == self.k - 1
    }
}

/// The shard of `--shard K/N`, else of Slurm's `SLURM_ARRAY_TASK_ID` and
/// `SLURM_ARRAY_TASK_COUNT` (less `SLURM_ARRAY_TASK_MIN`), else of Kubernetes'
/// `JOB_COMPLETION_INDEX` with `--shards N`; none if none is given.
pub fn shard_from(flag: Option<&str>, shards: Option<u64>) -> Result<Option<Shard>> {
    let env = |name: &str| std::env::var(name).ok();
    let parse = |what: &str, v: &str| -> Result<u64> {
        v.trim()
            .parse::<u64>()
            .map_err(|_| BadInput(format!("{what} = {v:?} is not a whole number")).into())
    };
    let shard = if let Some(flag) = flag {
        let (k, n) = flag
            .split_once('/')
            .ok_or_else(|| BadInput(format!("--shard {flag:?}: expected K/N, e.g. 2/8")))?;
        Shard {
            k: parse("--shard's K", k)?,
            n: parse("--shard's N", n)?,
        }
    } else if let (Some(id), Some(count)) =
        (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
    {
        let min =
            env("SLURM_ARRAY_TASK_MIN").map_or(Ok(0), |m| parse("SLURM_ARRAY_TASK_MIN", &m))?;
        let id = parse("SLURM_ARRAY_TASK_ID", &id)?;
        Shard {
            k: id.checked_sub(min).map(|k| k + 1).ok_or_else(|| {
                BadInput(format!(
                    "SLURM_ARRAY_TASK_ID = {id} is below SLURM_ARRAY_TASK_MIN = {min}"
                ))
            })?,
            n: parse("SLURM_ARRAY_TASK_COUNT", &count)?,
        }
    } else if let Some(n) = shards {
        let index = env("JOB_COMPLETION_INDEX").ok_or_else(|| {
            BadInput("--shards N needs JOB_COMPLETION_INDEX in the environment (a Kubernetes Indexed Job); or give --shard K/N".into())
        })?;
        Shard {
            k: parse("JOB_COMPLETION_INDEX", &index)? + 1,
            n,
        }
    } else {
        return Ok(None);
    };
    if shard.n == 0 || shard.k == 0 || shard.k > shard.n {
        return Err(BadInput(format!(
            "shard {}/{}: K must be in 1..=N and N at least 1",
            shard.k, shard.n
        ))
        .into());
    }
    Ok(Some(shard))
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
}

/// Runs the study.
pub fn study(o: &Options) -> Result<()> {
    let study = Study::load(o.path, o.sets)?;
    let total = study.design.total();
    let started = std::time::Instant::now();
    let manifest = Manifest {
        study_hash: study_hash(&study),
        ppctl_version: env!("CARGO_PKG_VERSION").into(),
        runs: total,
        shard: o.shard,
        part: o.shard.map(|_| PartOrigin {
            study_file: study.origin.clone(),
            scenario_file: study.scenario_origin.clone(),
            study: study.self_contained(),
        }),
    };
    create_dir(o.out)?;
    let journal_path = o.out.join("runs.jsonl");
    let done = prepare_folder(o, &manifest, &journal_path)?;
    let grid = envelope_grid(&study)?;

    let mine = |i: &u64| o.shard.is_none_or(|s| s.holds(*i));
    let todo: Vec<u64> = (0..total)
        .filter(|i| mine(i) && !done.contains(i))
        .collect();
    eprintln!(
        "{}: {} runs ({} done, {} to run)",
        o.path.display(),
        total,
        done.len(),
        todo.len()
    );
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
    let progress = progress_bar(todo.len() as u64);
    let (tx, rx) = std::sync::mpsc::channel::<RunRecord>();
    let written = std::thread::scope(|scope| -> Result<()> {
        let worker = scope.spawn(|| {
            pool.install(|| {
                todo.par_iter().for_each_with(tx, |tx, &i| {
                    let record = run_point(&study, &study.design.point(i), &grid);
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
            progress.inc(1);
        }
        worker
            .join()
            .map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
        Ok(())
    });
    progress.finish_and_clear();
    written?;

    let mut envelope = grid.clone();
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
    if let Some(s) = o.shard {
        println!(
            "wrote {}: part {}/{} of the study, {} runs; join the parts with `ppctl study merge`",
            o.out.display(),
            s.k,
            s.n,
            records.len()
        );
        return Ok(());
    }
    write_results(
        &study,
        &records,
        &envelope,
        o.out,
        o.plots,
        Some(started.elapsed().as_secs_f64()),
    )?;
    keep_worst(&study, &records, o.keep_trajectories, o.out)?;
    let kept = records
        .iter()
        .filter(|r| r.status == Status::Complete)
        .count();
    println!(
        "wrote {}: {} runs, funnel kept in {}",
        o.out.display(),
        total,
        kept
    );
    Ok(())
}

/// Checks what `out` already holds and returns the runs finished there.
fn prepare_folder(o: &Options, manifest: &Manifest, journal: &Path) -> Result<BTreeSet<u64>> {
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
                return Err(BadInput(format!(
                    "{} holds another study (hash {}, this one {}); choose another --out",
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
fn read_journal(path: &Path, mut envelope: Option<&mut Envelope>) -> Result<Vec<RunRecord>> {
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
            env.add(&r.e_on_grid);
        }
        r.e_on_grid = Vec::new();
        runs.insert(r.run, r);
    }
    Ok(runs.into_values().collect())
}

/// A hash of everything that decides the runs: the resolved study file, the scenario it
/// starts from and the overrides. FNV-1a over their TOML text: stable across platforms and
/// builds.
fn study_hash(study: &Study) -> String {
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

/// The envelope's time grid, from the base scenario's simulated interval.
fn envelope_grid(study: &Study) -> Result<Envelope> {
    let (_, built) = study.scenario(&study.design.point(0)).or_else(|_| {
        // Run 0 itself may be an error row; the grid only needs the interval.
        study.scenario(&ppctl_sim::study::RunPoint {
            values: Vec::new(),
            ..study.design.point(0)
        })
    })?;
    let s = built.settings;
    Ok(Envelope::new(s.t0, s.t_end, study.envelope_points))
}

fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  eta {eta}")
            .expect("a valid template"),
    );
    bar
}

/// The summary of a group of runs (the whole study, or one grid cell).
#[derive(Debug, Serialize)]
struct GroupSummary {
    /// Runs by status.
    status: BTreeMap<&'static str, u64>,
    /// Runs that kept the funnel to the end.
    funnel_kept: Rate,
    /// Quantiles of every metric.
    metrics: BTreeMap<&'static str, Quantiles>,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
struct Summary {
    study: String,
    scenario: String,
    runs: u64,
    axes: Vec<String>,
    all: GroupSummary,
    /// One per grid cell, when the study has grid axes.
    cells: Vec<CellSummary>,
    worst: Option<Worst>,
    /// Seconds this invocation took (none for a merge); kept out of the runs files so that
    /// they compare byte for byte.
    wall_seconds: Option<f64>,
}

#[derive(Debug, Serialize)]
struct CellSummary {
    values: BTreeMap<String, toml::Value>,
    summary: GroupSummary,
}

/// The run with the smallest funnel margin (or the first to leave the funnel), and how to
/// replay it.
#[derive(Debug, Serialize)]
struct Worst {
    run: u64,
    status: &'static str,
    reason: Option<String>,
    values: BTreeMap<String, toml::Value>,
    min_funnel_margin: Option<f64>,
    replay: String,
}

fn metric(r: &RunRecord, name: &str) -> Option<f64> {
    let m = r.metrics.as_ref()?;
    let v = serde_json::to_value(m).ok()?;
    v.get(name)?.as_f64()
}

fn group(records: &[&RunRecord]) -> GroupSummary {
    let mut status = BTreeMap::new();
    for r in records {
        *status.entry(r.status.as_str()).or_insert(0) += 1;
    }
    let kept = records
        .iter()
        .filter(|r| r.status == Status::Complete)
        .count() as u64;
    GroupSummary {
        status,
        funnel_kept: wilson(kept, records.len() as u64),
        metrics: METRICS
            .iter()
            .map(|&m| (m, quantiles(records.iter().map(|r| metric(r, m)))))
            .collect(),
    }
}

fn write_results(
    study: &Study,
    records: &[RunRecord],
    envelope: &Envelope,
    out: &Path,
    plots: bool,
    wall_seconds: Option<f64>,
) -> Result<()> {
    let keys: Vec<String> = study.design.axes.iter().map(|(k, _)| k.clone()).collect();
    let table = runs_table(&keys, records)?;
    crate::table::write_csv(&out.join("runs.csv"), &table)?;
    crate::table::write_parquet(&out.join("runs.parquet"), &table)?;

    let all: Vec<&RunRecord> = records.iter().collect();
    let values_of = |r: &RunRecord| -> BTreeMap<String, toml::Value> {
        keys.iter().cloned().zip(r.values.iter().cloned()).collect()
    };
    let runs_per_cell = study.design.runs;
    let cells = if study.design.cells() > 1 {
        records
            .chunks(runs_per_cell as usize)
            .map(|chunk| {
                let group_records: Vec<&RunRecord> = chunk.iter().collect();
                let grid_only: BTreeMap<String, toml::Value> = values_of(&chunk[0])
                    .into_iter()
                    .filter(|(k, _)| is_grid(study, k))
                    .collect();
                CellSummary {
                    values: grid_only,
                    summary: group(&group_records),
                }
            })
            .collect()
    } else {
        Vec::new()
    };
    let worst = worst_first(records).into_iter().next().map(|r| {
        let point = study.design.point(r.run);
        let sets: Vec<String> = study
            .replay_sets(&point)
            .iter()
            .map(|s| format!("--set '{s}'"))
            .collect();
        Worst {
            run: r.run,
            status: r.status.as_str(),
            reason: r.reason.clone(),
            values: values_of(r),
            min_funnel_margin: metric(r, "min_funnel_margin"),
            replay: format!("ppctl run {} {}", study.scenario_origin, sets.join(" ")),
        }
    });
    let summary = Summary {
        study: study.origin.clone(),
        scenario: study.scenario_origin.clone(),
        runs: records.len() as u64,
        axes: keys.clone(),
        all: group(&all),
        cells,
        worst,
        wall_seconds,
    };
    let json = serde_json::to_string_pretty(&summary)?;
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    write_atomic(&out.join("summary.md"), summary_md(&summary).as_bytes())?;

    if plots {
        write_figures(study, records, envelope, out)?;
    }
    Ok(())
}

fn is_grid(study: &Study, key: &str) -> bool {
    study
        .design
        .axes
        .iter()
        .any(|(k, a)| k == key && matches!(a, ppctl_sim::study::axis::Axis::Grid(_)))
}

/// The runs table: `run`, `seed`, one column per axis, `status`, `reason`, `funnel_left_at`,
/// the metrics, `steps`.
fn runs_table(keys: &[String], records: &[RunRecord]) -> Result<Table> {
    let mut t = Table::new();
    t.push_column("run", Column::U64(records.iter().map(|r| r.run).collect()))?;
    t.push_column(
        "seed",
        Column::U64(records.iter().map(|r| r.seed).collect()),
    )?;
    for (a, key) in keys.iter().enumerate() {
        let values: Vec<&toml::Value> = records.iter().map(|r| &r.values[a]).collect();
        let column = if values
            .iter()
            .all(|v| matches!(v, toml::Value::Float(_) | toml::Value::Integer(_)))
        {
            Column::F64(
                values
                    .iter()
                    .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                    .collect(),
            )
        } else {
            Column::Str(
                values
                    .iter()
                    .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
                    .collect(),
            )
        };
        t.push_column(key, column)?;
    }
    t.push_column(
        "status",
        Column::Str(records.iter().map(|r| r.status.as_str().into()).collect()),
    )?;
    t.push_column(
        "reason",
        Column::Str(
            records
                .iter()
                .map(|r| r.reason.clone().unwrap_or_default())
                .collect(),
        ),
    )?;
    t.push_column(
        "funnel_left_at",
        Column::F64(records.iter().map(|r| r.funnel_left_at).collect()),
    )?;
    for &m in METRICS {
        t.push_column(
            m,
            Column::F64(records.iter().map(|r| metric(r, m)).collect()),
        )?;
    }
    t.push_column(
        "steps",
        Column::U64(records.iter().map(|r| r.steps).collect()),
    )?;
    Ok(t)
}

/// A number for the summary's tables: five significant figures, `—` for none.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "—".into();
    }
    let digits = if v == 0.0 {
        0
    } else {
        (4 - v.abs().log10().floor() as i32).clamp(0, 10)
    };
    format!("{v:.*}", digits as usize)
}

fn summary_md(s: &Summary) -> String {
    let mut md = format!(
        "# Study {}\n\nScenario `{}`, {} runs; axes: {}.\n\n",
        s.study,
        s.scenario,
        s.runs,
        if s.axes.is_empty() {
            "none".to_string()
        } else {
            s.axes
                .iter()
                .map(|a| format!("`{a}`"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    let rate = |r: &Rate| {
        format!(
            "{} of {} ({:.1}%, 95% Wilson interval {:.1}–{:.1}%)",
            r.count,
            r.of,
            100.0 * r.rate,
            100.0 * r.low,
            100.0 * r.high
        )
    };
    let status: Vec<String> = s
        .all
        .status
        .iter()
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    md += &format!(
        "Runs by status: {}. Funnel kept: {}.\n\n",
        status.join(", "),
        rate(&s.all.funnel_kept)
    );
    md += "| metric | n | min | 5% | median | 95% | max |\n|---|---|---|---|---|---|---|\n";
    for (name, q) in &s.all.metrics {
        md += &format!(
            "| {name} | {} | {} | {} | {} | {} | {} |\n",
            q.n,
            num(q.min),
            num(q.p05),
            num(q.p50),
            num(q.p95),
            num(q.max)
        );
    }
    if !s.cells.is_empty() {
        md += "\n## By grid cell\n\n| cell | funnel kept | min funnel margin, median | max |e| after t_s, median |\n|---|---|---|---|\n";
        for c in &s.cells {
            let cell: Vec<String> = c.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            md += &format!(
                "| {} | {} | {} | {} |\n",
                cell.join(", "),
                rate(&c.summary.funnel_kept),
                num(c.summary.metrics["min_funnel_margin"].p50),
                num(c.summary.metrics["max_abs_error_after_ts"].p50)
            );
        }
    }
    if let Some(w) = &s.worst {
        md +=
            &format!(
            "\n## Worst run\n\nRun {} ({}{}), min funnel margin {}. Replay:\n\n```sh\n{}\n```\n",
            w.run,
            w.status,
            w.reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default(),
            w.min_funnel_margin.map_or("—".into(), |m| format!("{m:.5}")),
            w.replay
        );
    }
    md
}

/// The study's figures: the envelope, the metrics' histograms, and with one or two numeric grid
/// axes the funnel margin against them (a series or a figure per controller).
fn write_figures(study: &Study, records: &[RunRecord], env: &Envelope, out: &Path) -> Result<()> {
    use crate::study_figures as fig;
    let q = env.quantiles();
    let (lower, upper) = nominal_funnel(study, &q.t)?;
    fig::envelope(
        out,
        "envelope",
        &fig::Envelope {
            e: q,
            lower: Some(lower),
            upper: Some(upper),
            runs: records.len(),
        },
    )?;
    let shown = [
        "min_funnel_margin",
        "max_abs_error_after_ts",
        "control_total_variation",
        "iae",
        "peak_abs_u",
        "disturbance_rms_error",
    ];
    // Per controller when the study compares controllers: their distributions differ.
    let controller_of = |r: &RunRecord| -> Option<String> {
        let a = study
            .design
            .axes
            .iter()
            .position(|(k, _)| k == ppctl_sim::study::spec::CONTROLLER_AXIS)?;
        r.values[a].as_str().map(str::to_string)
    };
    let groups: Vec<Option<String>> = distinct(records.iter().map(controller_of));
    let mut panels: Vec<(String, Vec<f64>)> = Vec::new();
    for m in shown {
        for g in &groups {
            let values = records
                .iter()
                .filter(|r| controller_of(r) == *g)
                .map(|r| metric(r, m).unwrap_or(f64::NAN))
                .collect();
            let name = g.as_ref().map_or(m.to_string(), |g| format!("{m}, {g}"));
            panels.push((name, values));
        }
    }
    let hist: Vec<(&str, &[f64])> = panels
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    fig::histograms(out, "histograms", &hist)?;

    // The grid: numeric axes, and the controller axis as series.
    let grid_keys: Vec<&str> = study
        .design
        .axes
        .iter()
        .filter(|(_, a)| matches!(a, ppctl_sim::study::axis::Axis::Grid(_)))
        .map(|(k, _)| k.as_str())
        .collect();
    let cells: Vec<Vec<toml::Value>> = (0..study.design.cells())
        .map(|c| study.design.cell_values(c))
        .collect();
    let numeric: Vec<usize> = (0..grid_keys.len())
        .filter(|&g| {
            grid_keys[g] != ppctl_sim::study::spec::CONTROLLER_AXIS
                && cells.iter().all(|c| as_number(&c[g]).is_some())
        })
        .collect();
    let series_axis = grid_keys
        .iter()
        .position(|&k| k == ppctl_sim::study::spec::CONTROLLER_AXIS);
    let series: Vec<String> = match series_axis {
        Some(g) => distinct(
            cells
                .iter()
                .map(|c| c[g].as_str().unwrap_or("?").to_string()),
        ),
        None => vec!["all runs".into()],
    };
    let runs = study.design.runs as usize;
    let cell_records = |c: usize| &records[c * runs..(c + 1) * runs];
    let in_series = |c: usize, s: &str| series_axis.is_none_or(|g| cells[c][g].as_str() == Some(s));
    let axis_values = |g: usize| -> Vec<f64> {
        let mut v: Vec<f64> = cells.iter().filter_map(|c| as_number(&c[g])).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let label = |g: usize| -> String {
        let array = cells.iter().any(|c| matches!(c[g], toml::Value::Array(_)));
        if array {
            format!("{} (first entry)", grid_keys[g])
        } else {
            grid_keys[g].to_string()
        }
    };
    let quantile3 = |rs: &[&RunRecord], m: &str| -> (f64, f64, f64) {
        let q = quantiles(rs.iter().map(|r| metric(r, m)));
        (q.p05, q.p50, q.p95)
    };
    match numeric.as_slice() {
        [g] => {
            let xs = axis_values(*g);
            for m in ["min_funnel_margin", "max_abs_error_after_ts"] {
                let lines: Vec<(&str, Vec<fig::Quantiles>)> = series
                    .iter()
                    .map(|s| {
                        let qs = xs
                            .iter()
                            .map(|x| {
                                let rs: Vec<&RunRecord> = (0..cells.len())
                                    .filter(|&c| {
                                        in_series(c, s) && as_number(&cells[c][*g]) == Some(*x)
                                    })
                                    .flat_map(|c| cell_records(c).iter())
                                    .collect();
                                quantile3(&rs, m)
                            })
                            .collect();
                        (s.as_str(), qs)
                    })
                    .collect();
                let stem = format!("{}-vs-{}", short(m), slug(grid_keys[*g]));
                fig::metric_vs_axis(out, &stem, &label(*g), &xs, m, &lines)?;
            }
        }
        [gx, gy] => {
            let (xs, ys) = (axis_values(*gx), axis_values(*gy));
            for s in &series {
                let cell_of = |x: f64, y: f64| -> Option<usize> {
                    (0..cells.len()).find(|&c| {
                        in_series(c, s)
                            && as_number(&cells[c][*gx]) == Some(x)
                            && as_number(&cells[c][*gy]) == Some(y)
                    })
                };
                let grid = |f: &dyn Fn(&[RunRecord]) -> f64| -> Vec<Vec<f64>> {
                    ys.iter()
                        .map(|&y| {
                            xs.iter()
                                .map(|&x| cell_of(x, y).map_or(f64::NAN, |c| f(cell_records(c))))
                                .collect()
                        })
                        .collect()
                };
                let margin =
                    grid(&|rs| quantiles(rs.iter().map(|r| metric(r, "min_funnel_margin"))).p50);
                let kept = grid(&|rs| {
                    rs.iter().filter(|r| r.status == Status::Complete).count() as f64
                        / rs.len() as f64
                });
                let variation = grid(&|rs| {
                    quantiles(rs.iter().map(|r| metric(r, "control_total_variation"))).p50
                });
                let marked: Vec<Vec<bool>> = kept
                    .iter()
                    .map(|row| row.iter().map(|&k| k < 1.0).collect())
                    .collect();
                let suffix = if series_axis.is_some() {
                    format!("-{}", slug(s))
                } else {
                    String::new()
                };
                let title = |what: &str| {
                    if series_axis.is_some() {
                        format!("{what}, {s}")
                    } else {
                        what.to_string()
                    }
                };
                fig::heatmap(
                    out,
                    &format!("margin-heatmap{suffix}"),
                    &label(*gx),
                    &xs,
                    &label(*gy),
                    &ys,
                    &title("min funnel margin (median)"),
                    &margin,
                    &marked,
                    "funnel left in a run",
                )?;
                fig::heatmap(
                    out,
                    &format!("variation-heatmap{suffix}"),
                    &label(*gx),
                    &xs,
                    &label(*gy),
                    &ys,
                    &title("total variation of u (median)"),
                    &variation,
                    &marked,
                    "funnel left in a run",
                )?;
                fig::heatmap(
                    out,
                    &format!("kept-heatmap{suffix}"),
                    &label(*gx),
                    &xs,
                    &label(*gy),
                    &ys,
                    &title("funnel kept (share of runs)"),
                    &kept,
                    &marked,
                    "funnel left in a run",
                )?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// The funnel of the scenario without the axes applied, at `t`: what the envelope is drawn in.
fn nominal_funnel(study: &Study, t: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    use ppctl_core::controller::Controller;
    use ppctl_core::funnel::ErrorTransform;
    let point = ppctl_sim::study::RunPoint {
        values: Vec::new(),
        ..study.design.point(0)
    };
    let (_, built) = study.scenario(&point)?;
    let funnel = built.closed_loop.controller.funnel();
    Ok(t.iter()
        .map(|&t| {
            let (lo, up) = funnel.bounds(t);
            (lo.value, up.value)
        })
        .unzip())
}

/// A grid value as a number: itself, or an array's first entry.
fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Array(a) => a.first().and_then(as_number),
        _ => None,
    }
}

/// The values in order of first appearance, each once.
fn distinct<T: PartialEq>(values: impl Iterator<Item = T>) -> Vec<T> {
    let mut seen = Vec::new();
    for v in values {
        if !seen.contains(&v) {
            seen.push(v);
        }
    }
    seen
}

/// A file-name-safe form of a key: `controller.ts` → `controller-ts`.
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

fn short(metric: &str) -> &str {
    match metric {
        "min_funnel_margin" => "margin",
        "max_abs_error_after_ts" => "error-after-ts",
        other => other,
    }
}

/// `ppctl study merge`: checks that `parts` are every share of one study, each complete, and
/// writes into `out` the files the unsharded study writes.
pub fn merge(parts: &[std::path::PathBuf], out: &Path, plots: bool) -> Result<()> {
    let mut manifests = Vec::new();
    for dir in parts {
        let path = dir.join("study.json");
        let text = std::fs::read_to_string(&path)
            .map_err(|e| BadInput(format!("{}: cannot read: {e}", path.display())))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| BadInput(format!("{}: not a study manifest: {e}", path.display())))?;
        let Some(shard) = m.shard else {
            return Err(BadInput(format!(
                "{} is not a part of a sharded study",
                dir.display()
            ))
            .into());
        };
        manifests.push((dir, m, shard));
    }
    let (first_dir, first, first_shard) = &manifests[0];
    for (dir, m, shard) in &manifests[1..] {
        if m.study_hash != first.study_hash || shard.n != first_shard.n {
            return Err(BadInput(format!(
                "{} holds another study than {} (hash {} of {} shards against {} of {})",
                dir.display(),
                first_dir.display(),
                m.study_hash,
                shard.n,
                first.study_hash,
                first_shard.n
            ))
            .into());
        }
    }
    let n = first_shard.n;
    let mut seen = BTreeMap::new();
    for (dir, _, shard) in &manifests {
        if let Some(other) = seen.insert(shard.k, dir) {
            return Err(BadInput(format!(
                "share {}/{n} is given twice: {} and {}",
                shard.k,
                other.display(),
                dir.display()
            ))
            .into());
        }
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| !seen.contains_key(k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(BadInput(format!("the shares {} are missing", missing.join(", "))).into());
    }
    let origin = first.part.as_ref().ok_or_else(|| {
        BadInput(format!(
            "{}: the manifest carries no study",
            first_dir.display()
        ))
    })?;
    let mut study = Study::parse(&origin.study, &origin.study_file, Path::new("."), &[])?;
    study.origin = origin.study_file.clone();
    study.scenario_origin = origin.scenario_file.clone();
    let mut records = Vec::new();
    let mut envelope = envelope_grid(&study)?;
    for (dir, _, shard) in &manifests {
        let part = read_journal(&dir.join("runs.jsonl"), Some(&mut envelope))?;
        let expected = (0..first.runs).filter(|&i| shard.holds(i)).count();
        if part.len() != expected || part.iter().any(|r| !shard.holds(r.run)) {
            return Err(BadInput(format!(
                "{} holds {} of the {} runs of share {}/{n}: finish it first (ppctl study … --shard {}/{n} --resume)",
                dir.display(),
                part.len(),
                expected,
                shard.k,
                shard.k
            ))
            .into());
        }
        records.extend(part);
    }
    records.sort_by_key(|r| r.run);
    create_dir(out)?;
    let manifest = Manifest {
        study_hash: first.study_hash.clone(),
        ppctl_version: first.ppctl_version.clone(),
        runs: first.runs,
        shard: None,
        part: None,
    };
    write_atomic(
        &out.join("study.json"),
        serde_json::to_string_pretty(&manifest)?.as_bytes(),
    )?;
    // The parts' journals one after the other, line by line.
    crate::output::write_atomic_with(&out.join("runs.jsonl"), |tmp| {
        let mut joined = std::io::BufWriter::new(std::fs::File::create(tmp)?);
        for (dir, _, _) in &manifests {
            let mut part = std::fs::File::open(dir.join("runs.jsonl"))?;
            std::io::copy(&mut part, &mut joined)?;
        }
        joined.flush()?;
        Ok(())
    })?;
    write_results(&study, &records, &envelope, out, plots, None)?;
    println!(
        "wrote {}: {} runs from {n} parts",
        out.display(),
        records.len()
    );
    Ok(())
}

/// The runs from worst to best: an error first, then the earliest to leave the funnel, then
/// the smallest funnel margin; ties by run index.
fn worst_first(records: &[RunRecord]) -> Vec<&RunRecord> {
    let key = |r: &RunRecord| {
        (
            r.status != Status::Error,
            r.funnel_left_at.unwrap_or(f64::INFINITY),
            metric(r, "min_funnel_margin").unwrap_or(f64::NEG_INFINITY),
        )
    };
    let mut order: Vec<&RunRecord> = records.iter().collect();
    order.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
            .then(a.run.cmp(&b.run))
    });
    order
}

/// `--keep-trajectories K`: the K worst runs run again (each is deterministic) and their
/// `trajectory.csv` written to `worst/run-<i>/`, so no trajectory is held during the study.
fn keep_worst(study: &Study, records: &[RunRecord], k: usize, out: &Path) -> Result<()> {
    for r in worst_first(records).into_iter().take(k) {
        let point = study.design.point(r.run);
        let Ok((_, mut built)) = study.scenario(&point) else {
            continue; // an error row has no trajectory
        };
        let run = built
            .run()
            .with_context(|| format!("run {} could not start again", r.run))?;
        let dir = out.join("worst").join(format!("run-{}", r.run));
        create_dir(&dir)?;
        write_atomic(
            &dir.join("trajectory.csv"),
            crate::output::trajectory_csv(&run.trajectory).as_bytes(),
        )?;
    }
    Ok(())
}
