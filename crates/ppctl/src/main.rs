//! `ppctl`: reproduce the paper, run scenarios, compare controllers, run studies, plot.
//!
//! The command line's front end: it parses the flags, calls the library (`src/lib.rs`) and
//! prints what it returns, its results on standard output and its warnings, notes and progress
//! on standard error.
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (a scenario, a flag, an output folder).

use clap::{Parser, Subcommand};
use ppctl::{compare, reproduce, run, study, tune, BadInput, Feedback};
use ppctl_lab::scenario::ScenarioError;
use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::{Mutex, PoisonError};

/// The command line's [`Feedback`]: warnings and notes on standard error, and there a progress
/// bar of each stage of long work (the rate and the time left) when it is a terminal.
#[derive(Default)]
struct Terminal {
    bar: Mutex<Option<indicatif::ProgressBar>>,
}

impl Terminal {
    fn bar(&self) -> std::sync::MutexGuard<'_, Option<indicatif::ProgressBar>> {
        self.bar.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl Feedback for Terminal {
    fn warning(&self, text: &str) {
        eprintln!("warning: {text}");
    }

    fn note(&self, text: &str) {
        eprintln!("{text}");
    }

    fn start(&self, units: &str, len: u64, done: u64) {
        use std::io::IsTerminal;
        let bar = if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(len);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{bar:40}} {{pos}}/{{len}} {units}  {{per_sec}}  eta {{eta}}"
                ))
                .expect("a valid template"),
            );
            bar
        } else {
            indicatif::ProgressBar::hidden()
        };
        bar.inc(done);
        *self.bar() = Some(bar);
    }

    fn advance(&self) {
        if let Some(bar) = &*self.bar() {
            bar.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(bar) = self.bar().take() {
            bar.finish_and_clear();
        }
    }
}

/// Prints a command's result on standard output, then ends as the result says: an error
/// (exit 1) with `failure` if it is one.
fn print_result(result: impl Display, failure: Option<String>) -> anyhow::Result<()> {
    print!("{result}");
    failure.map_or(Ok(()), |why| Err(anyhow::Error::msg(why)))
}

/// A flag Ctrl-C sets, so that a study stops taking runs and says how to resume; a second
/// Ctrl-C ends the process at once (the journal keeps every finished run either way).
fn stop_on_ctrl_c() -> &'static std::sync::atomic::AtomicBool {
    use std::sync::atomic::{AtomicBool, Ordering};
    static STOP: AtomicBool = AtomicBool::new(false);
    let installed = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: finishing the runs in flight (Ctrl-C again to quit now)");
    });
    if let Err(e) = installed {
        eprintln!("warning: Ctrl-C will end the study without a message: {e}");
    }
    &STOP
}

/// What `ppctl export` writes.
#[derive(Debug, Subcommand)]
enum Export {
    /// A co-simulation FMU of the scenario's controller: inputs x1..xn, output mu (before the
    /// actuator), e, lower, upper, yd, fhat; every controller key a parameter.
    Fmu {
        /// The scenario (TOML).
        scenario: PathBuf,
        /// The FMU to write.
        #[arg(long, default_value = "controller.fmu")]
        out: PathBuf,
        /// Override a key by its dotted path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// The FMI version.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
        fmi: u8,
        /// The FMU's binary (default: libppctl_fmu.so beside ppctl; `cargo build --release -p
        /// ppctl-fmu` makes it).
        #[arg(long)]
        binary: Option<PathBuf>,
    },
}

/// The arguments of `ppctl tune` and `ppctl falsify`: one search, two goals.
#[derive(Debug, clap::Args)]
struct SearchArgs {
    /// The tune or falsify file (TOML: `scenario = "…"` and `[tune]` or `[falsify]`); for
    /// `tune`, a scenario too, whose controller's main gains are then searched.
    file: PathBuf,
    /// Output directory (default: `tuning/out/<file stem>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Complete the search in `--out` from its journal.
    #[arg(long)]
    resume: bool,
    /// Evaluations of a candidate (replaces the file's `budget`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    budget: Option<u64>,
    /// Seed of the optimiser (replaces the file's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Override a key of the scenario (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Write no figures.
    #[arg(long)]
    no_plots: bool,
}

/// Runs `ppctl tune` or `ppctl falsify`.
fn search(
    mode: ppctl_lab::tune::Mode,
    a: &SearchArgs,
    feedback: &dyn Feedback,
) -> anyhow::Result<()> {
    let out = a.out.clone().unwrap_or_else(|| tune::default_out(&a.file));
    let searched = tune::search(&tune::Options {
        mode,
        path: &a.file,
        out: &out,
        threads: a.threads.map(usize::from),
        resume: a.resume,
        budget: a.budget.map(|b| b as usize),
        seed: a.seed,
        plots: !a.no_plots,
        sets: &a.sets,
        feedback,
    })?;
    print_result(&searched, searched.failure())
}

/// Runs `ppctl run`: the verification's line, then the run's, and the hint of a run that did
/// not keep its funnel.
fn run_scenario(
    scenario: &Path,
    sets: &[String],
    out: Option<&Path>,
    plots: bool,
    verify_threshold: Option<f64>,
    feedback: &dyn Feedback,
) -> anyhow::Result<()> {
    let ran = run::run(scenario, sets, out, plots, verify_threshold, feedback)?;
    match &ran.verification {
        Some(v) if v.passed => println!("{v}"),
        Some(v) => eprintln!("warning: {v}"),
        None => {}
    }
    print!("{ran}");
    let failure = ran.failure();
    if let (Some(_), Some(hint)) = (&failure, &ran.hint) {
        eprintln!("hint: {hint}");
    }
    print_result("", failure)
}

/// Runs `ppctl certify`: $N$ first, then a dry run's estimate or the certification's result.
fn certify(o: &study::Options, dry_run: bool) -> anyhow::Result<()> {
    let cert = ppctl_lab::certify::Certification::load(o.path, o.sets)?;
    println!("{}", ppctl::certify::headline(&cert, o.path));
    if dry_run {
        println!("{}", ppctl::certify::dry_run(&cert)?);
        return Ok(());
    }
    let certified = ppctl::certify::run_certification(&cert, o)?;
    print_result(&certified, certified.failure())
}

/// Prescribed-performance control of uncertain nonlinear systems.
#[derive(Debug, Parser)]
#[command(name = "ppctl", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Reproduce Section 4 of the paper: the runs, their metrics and Figures 1–2, 4–9.
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
    },
    /// Run a scenario file: trajectory.csv, metrics.json and plots.
    Run {
        /// The scenario (TOML; see docs/scenarios.md).
        scenario: PathBuf,
        /// Output directory (default: `runs/<scenario file stem>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a key by its dotted path, e.g. --set controller.ts=3 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Write no plots.
        #[arg(long)]
        no_plots: bool,
        /// Rerun at half the step (fixed-step) or a tenth of the tolerances (adaptive) and
        /// report the largest change of e(t); warn when it exceeds --verify-threshold.
        #[arg(long)]
        verify: bool,
        /// Threshold of --verify.
        #[arg(long, default_value_t = 1e-6, requires = "verify", value_parser = positive_f64)]
        verify_threshold: f64,
    },
    /// Run a study: one scenario over grids of its keys and random draws, in parallel;
    /// runs.csv, runs.parquet, summary.json, summary.md and figures (see docs/studies.md).
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Study {
        /// `merge`: join the parts of a sharded study.
        #[command(subcommand)]
        action: Option<StudyAction>,
        /// The study file (TOML).
        #[arg(required = true)]
        study: Option<PathBuf>,
        /// Keep the trajectories of the K worst runs (in `worst/run-<i>/trajectory.csv`).
        #[arg(long, value_name = "K", default_value_t = 0)]
        keep_trajectories: usize,
        #[command(flatten)]
        engine: EngineArgs,
    },
    /// Certify: N fresh samples of a study's distribution, then "with confidence 1 − β, a run
    /// leaves its funnel with probability at most ε", or its refusal (docs/certify.md).
    /// Exit 1 when refused.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Certify {
        /// `merge`: join the parts of a sharded certification and certify them.
        #[command(subcommand)]
        action: Option<CertifyAction>,
        /// The certify file (TOML).
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// Print N and the work it means (from a few timed runs), and stop.
        #[arg(long)]
        dry_run: bool,
        #[command(flatten)]
        engine: EngineArgs,
    },
    /// Run one scenario with several controllers, each judged by the same funnel:
    /// comparison.csv, comparison.md, figures, and a folder a controller (see
    /// docs/comparison.md).
    Compare {
        /// The scenario (TOML); its `[compare]` section may list the controllers.
        scenario: PathBuf,
        /// The controllers, by kind or `[compare.NAME]` table, comma-separated (default: the
        /// scenario's `[compare]` list, else every kind that fits the plant).
        #[arg(long, value_delimiter = ',')]
        controllers: Option<Vec<String>>,
        /// Output directory (default: `runs/compare-<scenario file stem>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a key for every controller (`KEY=VALUE`) or for one (`NAME:KEY=VALUE`),
        /// e.g. --set pid:controller.kp=8 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// The metric that ranks the controllers that ran to the end (default: the
        /// scenario's `[compare] rank_by`, else `iae`); see docs/comparison.md.
        #[arg(long, value_name = "METRIC")]
        rank_by: Option<String>,
        /// Tune every controller first, over its main gains, with BUDGET evaluations each, on
        /// the scenario's `[compare.tune]` objective and constraints (docs/comparison.md).
        #[arg(long, value_name = "BUDGET", value_parser = clap::value_parser!(u64).range(1..))]
        tune: Option<u64>,
        /// Write no figures.
        #[arg(long)]
        no_plots: bool,
    },
    /// Tune a scenario's keys: CMA-ES minimises weighted metrics under constraints
    /// (docs/tuning.md); best.toml, evaluations.csv/parquet, summary.md/json, figures.
    Tune(SearchArgs),
    /// The adversary: search a box of uncertain keys for a case that makes the controller leave
    /// its funnel (docs/tuning.md); worst.toml, evaluations, summary. Exit 1 if one is found.
    Falsify(SearchArgs),
    /// Export a scenario's controller for another tool (docs/fmu.md).
    Export {
        #[command(subcommand)]
        what: Export,
    },
    /// An interactive page on 127.0.0.1: move a gain, watch the funnel (docs/serve.md). Offers
    /// the shipped scenarios and any given here; Ctrl-C stops it.
    #[cfg(feature = "serve")]
    Serve {
        /// Scenario files to offer besides the shipped ones.
        scenarios: Vec<PathBuf>,
        /// The port (0: any free one; the address is printed).
        #[arg(long, default_value_t = 8765)]
        port: u16,
        /// Open the page in the desktop's browser.
        #[arg(long)]
        open: bool,
        /// The longest a run may take, in seconds: a longer one is cut with an error.
        #[arg(long, default_value_t = ppctl::serve::TIME_LIMIT.as_secs_f64(), value_name = "SECONDS")]
        time_limit: f64,
    },
    /// List every key a scenario reads — type, default or rule, resolved value, allowed range,
    /// meaning — or, without a scenario, every key of every kind.
    Keys {
        /// The scenario (omit it for every key of every kind).
        scenario: Option<PathBuf>,
        /// Override a key by its dotted path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// As JSON: an array of objects with key, table, type, default, value, range, min,
        /// max, meaning and equation.
        #[arg(long, conflicts_with = "markdown")]
        json: bool,
        /// As Markdown tables, one per table and kind (the tables of docs/scenarios.md).
        #[arg(long)]
        markdown: bool,
    },
    /// Validate a scenario without running it and print it with every default.
    Check {
        /// The scenario.
        scenario: PathBuf,
        /// Override a key by its dotted path (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
}

/// The study engine's flags, shared by `study` and `certify`.
#[derive(Debug, clap::Args)]
struct EngineArgs {
    /// Output directory (default: `studies/out/<file stem>` for a study,
    /// `certify/out/<file stem>` for a certification, and for a shard `…/part-K-of-N`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Complete an interrupted run in its output folder, without redoing finished runs.
    #[arg(long)]
    resume: bool,
    /// Write no figures.
    #[arg(long)]
    no_plots: bool,
    /// Run only share K of N (1 <= K <= N) into a part folder, for `… merge`. Also taken
    /// from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// With Kubernetes' JOB_COMPLETION_INDEX (0-based) in the environment: the number of
    /// shards N.
    #[arg(long, value_name = "N")]
    shards: Option<u64>,
    /// Override a key by its dotted path: `study.…` keys change the study, `certify.…` the
    /// certify file, others the scenario of every run (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

impl EngineArgs {
    /// The study engine's options for `path`, its output folder by `default_out` unless
    /// `--out` gives one.
    fn options<'a>(
        &'a self,
        path: &'a Path,
        out: &'a mut PathBuf,
        default_out: fn(&Path, Option<study::Shard>) -> PathBuf,
        keep_trajectories: usize,
        feedback: &'a dyn Feedback,
    ) -> anyhow::Result<study::Options<'a>> {
        let shard = study::shard_from(self.shard.as_deref(), self.shards)?;
        *out = self.out.clone().unwrap_or_else(|| default_out(path, shard));
        Ok(study::Options {
            path,
            out,
            threads: self.threads.map(usize::from),
            resume: self.resume,
            plots: !self.no_plots,
            shard,
            keep_trajectories,
            sets: &self.sets,
            stop: Some(stop_on_ctrl_c()),
            feedback,
        })
    }
}

#[derive(Debug, Subcommand)]
enum StudyAction {
    /// Join the part folders of a sharded study into the files the unsharded study writes.
    Merge {
        /// The part folders, one per shard.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Write no figures.
        #[arg(long)]
        no_plots: bool,
    },
}

#[derive(Debug, Subcommand)]
enum CertifyAction {
    /// Join the part folders of a sharded certification and certify the whole.
    Merge {
        /// The part folders, one per shard.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Write no figure.
        #[arg(long)]
        no_plots: bool,
    },
}

fn positive_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a finite number > 0")),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let terminal = Terminal::default();
    let result = match &cli.command {
        Command::Reproduce { out } => {
            reproduce::reproduce(out).and_then(|r| print_result(&r, r.failure.clone()))
        }
        Command::Run {
            scenario,
            out,
            sets,
            no_plots,
            verify,
            verify_threshold,
        } => run_scenario(
            scenario,
            sets,
            out.as_deref(),
            !no_plots,
            verify.then_some(*verify_threshold),
            &terminal,
        ),
        Command::Check { scenario, sets } => run::check(scenario, sets, &terminal).map(|s| {
            println!("# {}: valid; every key with its value:", s.origin);
            print!("{}", s.to_toml());
        }),
        Command::Tune(a) => search(ppctl_lab::tune::Mode::Tune, a, &terminal),
        Command::Falsify(a) => search(ppctl_lab::tune::Mode::Falsify, a, &terminal),
        Command::Export {
            what:
                Export::Fmu {
                    scenario,
                    out,
                    sets,
                    fmi,
                    binary,
                },
        } => ppctl::export::fmu(&ppctl::export::Options {
            scenario,
            sets,
            out,
            fmi: *fmi,
            binary: binary.as_deref(),
        })
        .and_then(|e| print_result(e, None)),
        #[cfg(feature = "serve")]
        Command::Serve {
            scenarios,
            port,
            open,
            time_limit,
        } => match std::time::Duration::try_from_secs_f64(*time_limit) {
            Ok(limit) if *time_limit > 0.0 => ppctl::serve::serve(&ppctl::serve::Options {
                scenarios,
                port: *port,
                open: *open,
                time_limit: limit,
            }),
            _ => Err(BadInput(format!(
                "--time-limit {time_limit}: must be a number of seconds > 0"
            ))
            .into()),
        },
        Command::Keys {
            scenario,
            sets,
            json,
            markdown,
        } => {
            let format = match (json, markdown) {
                (true, _) => run::KeysFormat::Json,
                (_, true) => run::KeysFormat::Markdown,
                _ => run::KeysFormat::Plain,
            };
            run::keys(scenario.as_deref(), sets, format).map(|text| print!("{text}"))
        }
        Command::Compare {
            scenario,
            controllers,
            out,
            sets,
            rank_by,
            tune,
            no_plots,
        } => compare::compare(&compare::Options {
            rank_by: rank_by.as_deref(),
            tune: tune.map(|b| b as usize),
            path: scenario,
            controllers: controllers.as_deref(),
            sets,
            out: &out
                .clone()
                .unwrap_or_else(|| compare::default_out(scenario)),
            plots: !no_plots,
            feedback: &terminal,
        })
        .and_then(|c| print_result(c, None)),
        Command::Study {
            action:
                Some(StudyAction::Merge {
                    parts,
                    out,
                    no_plots,
                }),
            ..
        } => study::merge(parts, out, !no_plots).and_then(|m| print_result(m, None)),
        Command::Study {
            action: None,
            study,
            keep_trajectories,
            engine,
        } => {
            let path = study.as_deref().expect("clap requires the study file");
            let mut out = PathBuf::new();
            engine
                .options(
                    path,
                    &mut out,
                    study::default_out,
                    *keep_trajectories,
                    &terminal,
                )
                .and_then(|o| study::study(&o))
                .and_then(|s| print_result(s, None))
        }
        Command::Certify {
            action:
                Some(CertifyAction::Merge {
                    parts,
                    out,
                    no_plots,
                }),
            ..
        } => {
            ppctl::certify::merge(parts, out, !no_plots).and_then(|c| print_result(&c, c.failure()))
        }
        Command::Certify {
            action: None,
            file,
            dry_run,
            engine,
        } => {
            let path = file.as_deref().expect("clap requires the certify file");
            let mut out = PathBuf::new();
            engine
                .options(path, &mut out, ppctl::certify::default_out, 0, &terminal)
                .and_then(|o| certify(&o, *dry_run))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let bad_input = e
                .chain()
                .any(|c| c.is::<ScenarioError>() || c.is::<BadInput>());
            ExitCode::from(if bad_input { 2 } else { 1 })
        }
    }
}
