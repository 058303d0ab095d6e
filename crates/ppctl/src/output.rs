//! Writing results: every file goes to a temporary name in its folder and is renamed when
//! complete, so a crash never leaves a file that looks finished.

use anyhow::{Context, Result};
use ppctl_sim::record::Trajectory;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The temporary name `path` is written under before the rename.
fn temporary_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

/// Writes `contents` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let tmp = temporary_name(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// Creates `dir` (and its parents), naming it in the error.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))
}

/// Checks, before any work, that files `names` can be written into `dir`: a probe file is
/// written and removed, and no name is taken by a folder.
pub fn check_writable(dir: &Path, names: &[&str]) -> Result<()> {
    let probe = dir.join(format!(".ppctl-probe-{}", std::process::id()));
    std::fs::write(&probe, b"probe")
        .and_then(|()| std::fs::remove_file(&probe))
        .with_context(|| format!("cannot write into output directory {}", dir.display()))?;
    for name in names {
        let path = dir.join(name);
        if path.is_dir() {
            anyhow::bail!(
                "cannot write {}: a folder of that name is in the way",
                path.display()
            );
        }
    }
    Ok(())
}

/// The trajectory as CSV: a header row of column names, then one row per sample. Numbers are
/// written in Rust's shortest round-trip form, so the file is byte-identical run to run.
pub fn trajectory_csv(tr: &Trajectory) -> String {
    let mut s = String::with_capacity(tr.len() * tr.names().len() * 12);
    s.push_str(&tr.names().join(","));
    s.push('\n');
    for i in 0..tr.len() {
        for (j, v) in tr.row(i).enumerate() {
            if j > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ppctl-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn atomic_write_leaves_only_the_final_file() {
        let d = temp_dir("atomic");
        let p = d.join("a.txt");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
    }

    #[test]
    fn unwritable_path_names_the_file() {
        let p = Path::new("/nonexistent-dir-ppctl/x.csv");
        let err = format!("{:#}", write_atomic(p, b"x").unwrap_err());
        assert!(err.contains("/nonexistent-dir-ppctl/x.csv"), "{err}");
    }

    #[test]
    fn csv_has_header_and_rows() {
        let mut tr = Trajectory::new(["t", "e"]);
        tr.push(&[0.0, 5.0]);
        tr.push(&[0.01, 4.99]);
        assert_eq!(trajectory_csv(&tr), "t,e\n0,5\n0.01,4.99\n");
    }
}
