//! `ppctl`: reproduce the paper, run scenarios, plot.
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (clap's usage errors included).

mod figures;
mod output;
mod plot;
mod reproduce;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Reproduce { out } => reproduce::reproduce(out),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
