//! `ppctl export fmu`: a scenario's controller as an FMI 2.0 (or, with `--fmi 3`, 3.0)
//! co-simulation FMU
//! (`ppctl_fmu`, `docs/fmu.md`): `modelDescription.xml` from the key table, the FMU's binary
//! (this build's `libppctl_fmu.so`, beside the `ppctl` binary unless `--binary` says), and the
//! scenario, every default written out, under `resources/`.

use crate::output::write_atomic;
use crate::BadInput;
use anyhow::{Context, Result};
use ppctl_fmu::model::{Model, MODEL_IDENTIFIER, SCENARIO_FILE};
use ppctl_lab::scenario::Scenario;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// What `ppctl export fmu` was asked to do.
pub struct Options<'a> {
    /// The scenario file.
    pub scenario: &'a Path,
    /// `--set` overrides.
    pub sets: &'a [String],
    /// The FMU to write.
    pub out: &'a Path,
    /// The FMI version: 2 or 3.
    pub fmi: u8,
    /// The FMU's binary, if not beside `ppctl`.
    pub binary: Option<&'a Path>,
}

/// The platform folder of this machine as FMI `fmi` names it, and the binary's file name.
fn platform(fmi: u8) -> Result<(String, &'static str)> {
    let file = match std::env::consts::OS {
        "macos" => "libppctl_fmu.dylib",
        "windows" => "ppctl_fmu.dll",
        _ => "libppctl_fmu.so",
    };
    let folder = match (fmi, std::env::consts::OS, std::env::consts::ARCH) {
        (2, "linux", "x86_64") => "linux64".to_string(),
        (2, "linux", "x86") => "linux32".to_string(),
        (2, "macos", _) => "darwin64".to_string(),
        (2, "windows", "x86_64") => "win64".to_string(),
        // FMI 3.0: <arch>-<os>, `x86_64-linux`, `aarch64-darwin`.
        (3, os, arch) => format!("{arch}-{}", if os == "macos" { "darwin" } else { os }),
        (_, os, arch) => {
            return Err(BadInput(format!("no FMI {fmi}.0 platform for {os} on {arch}")).into())
        }
    };
    Ok((folder, file))
}

/// What `ppctl export fmu` wrote.
#[derive(Debug)]
pub struct Exported {
    /// The FMU.
    pub out: PathBuf,
    /// Its FMI version: 2 or 3.
    pub fmi: u8,
    /// The plant's order: the inputs are x1..xn.
    pub order: usize,
    /// The names of its outputs.
    pub outputs: Vec<String>,
    /// How many parameters it has.
    pub parameters: usize,
}

impl std::fmt::Display for Exported {
    /// What `ppctl export fmu` prints: the file, its FMI version, inputs, outputs and
    /// parameters.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "wrote {}: FMI {}.0 co-simulation, inputs x1..x{}, outputs {}, {} parameters",
            self.out.display(),
            self.fmi,
            self.order,
            self.outputs.join(", "),
            self.parameters
        )
    }
}

/// Writes the FMU.
pub fn fmu(o: &Options) -> Result<Exported> {
    if o.fmi != 2 && o.fmi != 3 {
        return Err(BadInput(format!("--fmi {}: 2 or 3", o.fmi)).into());
    }
    let scenario = Scenario::load(o.scenario, o.sets)?;
    // The FMU carries the resolved scenario: the same run whatever the defaults become.
    let mut resolved = scenario.resolved_tree();
    if let ppctl_lab::scenario::spec::PlantModel::Fmu(_) = &scenario.spec.plant.model {
        // The plant belongs to the tool the controller goes into; the controller needs only
        // its order and ξ(0), read from the plant FMU here, so the carried scenario names a
        // chain of that order (whose f the controller never reads) and loads no FMU.
        let x0 = scenario.build()?.x0;
        let mut plant = toml::Table::new();
        plant.insert("kind".into(), "chain".into());
        plant.insert("order".into(), (x0.len() as i64).into());
        plant.insert("f".into(), "0".into());
        let x0: toml::value::Array = x0.into_iter().map(toml::Value::Float).collect();
        plant.insert("initial_state".into(), x0.into());
        resolved.insert("plant".into(), plant.into());
    }
    let text = toml::to_string(&resolved).context("writing the scenario")?;
    // Read back as the FMU will, so that the GUID and the variables are the FMU's own.
    let carried = Scenario::from_tree(
        ppctl_lab::scenario::parse_tree(&text, SCENARIO_FILE)?,
        SCENARIO_FILE,
    )?;
    let model = Model::of(&carried, &carried.build()?, &text);
    let (folder, file) = platform(o.fmi)?;
    let binary: PathBuf = match o.binary {
        Some(b) => b.to_path_buf(),
        None => std::env::current_exe()
            .context("cannot find the ppctl binary")?
            .with_file_name(file),
    };
    let library = std::fs::read(&binary).map_err(|e| {
        BadInput(format!(
            "cannot read the FMU's binary {}: {e}; build it with `cargo build --release -p ppctl-fmu` \
             (it lands beside ppctl), or name it with --binary",
            binary.display()
        ))
    })?;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let xml = if o.fmi == 3 {
        model.xml3()
    } else {
        model.xml()
    };
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (
            format!("binaries/{folder}/{MODEL_IDENTIFIER}.{}", extension(file)),
            &library,
        ),
        (format!("resources/{SCENARIO_FILE}"), text.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)?;
        zip.write_all(bytes)?;
    }
    let archive = zip.finish()?.into_inner();
    write_atomic(o.out, &archive)?;
    let of =
        |c: ppctl_fmu::model::Causality| model.variables.iter().filter(move |v| v.causality == c);
    Ok(Exported {
        out: o.out.to_path_buf(),
        fmi: o.fmi,
        order: model.order,
        outputs: of(ppctl_fmu::model::Causality::Output)
            .map(|v| v.name.clone())
            .collect(),
        parameters: of(ppctl_fmu::model::Causality::Parameter).count(),
    })
}

/// `so`, `dylib` or `dll`.
fn extension(file: &str) -> &str {
    file.rsplit('.').next().unwrap_or("so")
}
