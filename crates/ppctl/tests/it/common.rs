//! Helpers the command line's end-to-end tests share: the binary, the shipped scenarios, a
//! fresh folder a case. Each test file uses some of them.
#![allow(dead_code)]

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
