//! Helpers the command line's end-to-end tests share: the binary, the shipped scenarios, a
//! fresh folder a case. Each test file uses some of them.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `ppctl` binary of this build, as a command to add arguments to.
pub fn ppctl_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ppctl"))
}

/// Runs `ppctl` with `args`.
pub fn ppctl(args: &[&str]) -> Output {
    ppctl_command().args(args).output().expect("ppctl runs")
}

/// The repository's `scenarios/`.
pub fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// A fresh, empty folder for one case: `ppctl-<file>-<tag>-<pid>` in the system's temp dir.
pub fn temp_dir(file: &str, tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ppctl-{file}-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What a command printed, stdout then stderr.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A CSV file the command line writes (`comparison.csv`, `runs.csv`) as rows of named cells.
/// A cell in double quotes may hold commas (a run's `reason`), and `""` in it is a quote.
pub fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = csv_cells(lines.next().expect("a header line"));
    lines
        .map(|line| header.iter().cloned().zip(csv_cells(line)).collect())
        .collect()
}

/// The cells of one CSV line.
fn csv_cells(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        let cell = cells.last_mut().unwrap();
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(String::new()),
            c => cell.push(c),
        }
    }
    cells
}
