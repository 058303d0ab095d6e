//! Writing results: every file goes to a temporary name in its folder and is renamed when
//! complete, so a crash never leaves a file that looks finished.

use anyhow::{Context, Result};
use ppctl_lab::table::NumberText;
use ppctl_sim::record::Trajectory;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The temporary name `path` is written under before the rename: hidden, in the same folder
/// (so the rename cannot cross file systems), unique within the process, and with `path`'s
/// extension (plotters' PNG encoder picks the format from it).
fn temporary_name(path: &Path) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = format!(".{name}.{}-{n}.tmp", std::process::id());
    if let Some(ext) = path.extension() {
        tmp.push('.');
        tmp.push_str(&ext.to_string_lossy());
    }
    path.with_file_name(tmp)
}

/// Writes `contents` to `path` atomically (temporary file, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    write_atomic_with(path, |tmp| Ok(std::fs::write(tmp, contents)?))
}

/// Writes `path` atomically with `write`, which creates the file at the temporary path it is
/// given: the file is then synced and renamed to `path`, or removed if anything failed. A
/// file with the final name is therefore always complete.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = temporary_name(path);
    let result = write(&tmp).and_then(|()| {
        std::fs::File::open(&tmp)?.sync_all()?;
        std::fs::rename(&tmp, path)?;
        Ok(())
    });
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

/// Writes `tr` as CSV to `path` atomically (see [`write_atomic_with`]), row by row through
/// one buffer, so the file's text is never held whole.
pub fn write_trajectory_csv(path: &Path, tr: &Trajectory) -> Result<()> {
    write_atomic_with(path, |tmp| {
        let mut w = BufWriter::new(File::create(tmp)?);
        trajectory_csv(tr, &mut w)?;
        w.flush()?;
        Ok(())
    })
}

/// The trajectory as CSV into `w`: a header row of column names, then one row per sample.
/// Numbers are written as [`number`](ppctl_lab::table::number) writes them, so the file is
/// byte-identical run to run.
pub fn trajectory_csv(tr: &Trajectory, w: &mut impl Write) -> std::io::Result<()> {
    w.write_all(tr.names().join(",").as_bytes())?;
    w.write_all(b"\n")?;
    let mut numbers = NumberText::new();
    for i in 0..tr.len() {
        for (j, v) in tr.row(i).enumerate() {
            if j > 0 {
                w.write_all(b",")?;
            }
            w.write_all(numbers.format(v).as_bytes())?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use ppctl_lab::table::number;

    fn csv(tr: &Trajectory) -> String {
        let mut bytes = Vec::new();
        trajectory_csv(tr, &mut bytes).unwrap();
        String::from_utf8(bytes).unwrap()
    }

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
    fn a_failed_writer_leaves_no_file_at_all() {
        let d = temp_dir("failed");
        let p = d.join("half.png");
        let err = write_atomic_with(&p, |tmp| {
            // The temporary keeps the extension, for encoders that pick the format from it.
            assert_eq!(tmp.extension(), p.extension());
            assert_eq!(tmp.parent(), p.parent());
            std::fs::write(tmp, b"half a file")?;
            anyhow::bail!("the encoder gave up")
        })
        .unwrap_err();
        assert_eq!(
            format!("{err:#}"),
            format!("cannot write {}: the encoder gave up", p.display())
        );
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
    }

    #[test]
    fn a_writer_that_creates_nothing_is_an_error() {
        let d = temp_dir("nothing");
        let p = d.join("none.svg");
        assert!(write_atomic_with(&p, |_| Ok(())).is_err());
        assert!(!p.exists());
    }

    #[test]
    fn rewriting_replaces_the_whole_file() {
        let d = temp_dir("rewrite");
        let p = d.join("m.json");
        write_atomic(&p, b"a much longer first version").unwrap();
        write_atomic(&p, b"short").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"short");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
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
        assert_eq!(csv(&tr), "t,e\n0,5\n0.01,4.99\n");
    }

    #[test]
    fn large_numbers_are_written_with_an_exponent_and_read_back_the_same() {
        let mut tr = Trajectory::new(["t", "e"]);
        let xs = [
            5.6e84,
            -1.373e91,
            1e16,
            9999999999999998.0,
            f64::MAX,
            0.1 + 0.2,
            1e-7,
        ];
        for &x in &xs {
            tr.push(&[0.0, x]);
        }
        let text = csv(&tr);
        let cells: Vec<&str> = text.lines().skip(1).map(|l| &l[2..]).collect();
        assert_eq!(
            cells,
            [
                "5.6e84",
                "-1.373e91",
                "1e16",
                "9999999999999998",
                "1.7976931348623157e308",
                "0.30000000000000004",
                "0.0000001"
            ]
        );
        for (cell, x) in cells.iter().zip(xs) {
            assert_eq!(
                cell.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{cell}"
            );
        }
        assert_eq!(number(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(number(f64::NAN).to_string(), "NaN");
    }

    #[test]
    fn the_trajectory_file_is_written_whole_and_atomically() {
        let d = temp_dir("trajectory");
        let p = d.join("trajectory.csv");
        let mut tr = Trajectory::new(["t", "e"]);
        for i in 0..5000 {
            tr.push(&[f64::from(i) * 0.01, 1.0 / (1.0 + f64::from(i))]);
        }
        write_trajectory_csv(&p, &tr).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), csv(&tr));
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
    }

    #[test]
    fn json_writes_large_numbers_with_an_exponent_too() {
        // serde_json (zmij) switches to exponent form itself, and reads it back exactly.
        let text = serde_json::to_string(&[5.6e84, 1e16, 0.1]).unwrap();
        assert_eq!(text, "[5.6e+84,1e+16,0.1]");
        let back: Vec<f64> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, [5.6e84, 1e16, 0.1]);
    }
}
