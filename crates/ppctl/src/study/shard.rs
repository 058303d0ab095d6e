//! Shards: a share of a study's runs into a part folder, and `merge`, which joins the parts
//! into the files the unsharded study writes.

use super::*;

/// Share `k` of `n` (1-based): the runs $i$ with $i \bmod n = k - 1$.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// $k$.
    pub k: u64,
    /// $n$.
    pub n: u64,
}

impl Shard {
    pub(super) fn holds(&self, run: u64) -> bool {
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

/// Every share of one study, each complete, read from its part folder.
pub(crate) struct Gathered {
    /// The study, as the parts' manifests carry it.
    pub(crate) study: Study,
    /// Every run, by run index.
    pub(crate) records: Vec<RunRecord>,
    /// The envelopes of every run.
    pub(crate) envelope: Envelopes,
    /// The study's manifest, as the unsharded study writes it.
    manifest: Manifest,
    /// The part folders, in the order given.
    parts: Vec<std::path::PathBuf>,
}

impl Gathered {
    /// Writes `study.json` and the parts' journals joined into `out`, as the unsharded study
    /// leaves them.
    pub(crate) fn write_journal(&self, out: &Path) -> Result<()> {
        create_dir(out)?;
        write_atomic(
            &out.join("study.json"),
            serde_json::to_string_pretty(&self.manifest)?.as_bytes(),
        )?;
        // The parts' journals one after the other, line by line.
        crate::output::write_atomic_with(&out.join("runs.jsonl"), |tmp| {
            let mut joined = std::io::BufWriter::new(std::fs::File::create(tmp)?);
            for dir in &self.parts {
                let mut part = std::fs::File::open(dir.join("runs.jsonl"))?;
                std::io::copy(&mut part, &mut joined)?;
            }
            joined.flush()?;
            Ok(())
        })?;
        Ok(())
    }
}

/// What `ppctl study merge` joined.
#[derive(Debug)]
pub struct Merged {
    /// The output folder.
    pub out: std::path::PathBuf,
    /// Runs in it.
    pub runs: usize,
    /// Part folders joined.
    pub parts: usize,
}

impl std::fmt::Display for Merged {
    /// What `ppctl study merge` prints: the folder, its runs and its parts.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "wrote {}: {} runs from {} parts",
            self.out.display(),
            self.runs,
            self.parts
        )
    }
}

/// `ppctl study merge`: checks that `parts` are every share of one study, each complete, and
/// writes into `out` the files the unsharded study writes.
pub fn merge(parts: &[std::path::PathBuf], out: &Path, plots: bool) -> Result<Merged> {
    let g = gather(parts, "ppctl study")?;
    g.write_journal(out)?;
    write_results(&g.study, &g.records, &g.envelope, out, plots, None)?;
    Ok(Merged {
        out: out.to_path_buf(),
        runs: g.records.len(),
        parts: g.parts.len(),
    })
}

/// Reads `parts`, checks that they are every share of one study, each complete (`command`
/// names the command that completes one), and gathers their runs.
pub(crate) fn gather(parts: &[std::path::PathBuf], command: &str) -> Result<Gathered> {
    if parts.is_empty() {
        return Err(BadInput("no part folders given".into()).into());
    }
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
    let mut envelope = Envelopes::new(&study)?;
    for (dir, _, shard) in &manifests {
        let part = read_journal(&dir.join("runs.jsonl"), Some(&mut envelope))?;
        let expected = (0..first.runs).filter(|&i| shard.holds(i)).count();
        if part.len() != expected || part.iter().any(|r| !shard.holds(r.run)) {
            return Err(BadInput(format!(
                "{} holds {} of the {} runs of share {}/{n}: finish it first ({command} … --shard {}/{n} --resume)",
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
    let manifest = Manifest {
        study_hash: first.study_hash.clone(),
        ppctl_version: first.ppctl_version.clone(),
        runs: first.runs,
        shard: None,
        part: None,
        definition: first.definition.clone(),
    };
    Ok(Gathered {
        study,
        records,
        envelope,
        manifest,
        parts: manifests.iter().map(|(d, _, _)| (*d).clone()).collect(),
    })
}
