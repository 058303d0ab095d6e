//! The FMU's variables, from the scenario and its key table, and `modelDescription.xml`.
//!
//! Value references, in order:
//!
//! | vr | name | causality |
//! |---|---|---|
//! | $0 \dots n-1$ | `x1` … `xn`, the measured state | input |
//! | $n$ … | `mu` (the command before the actuator), `e`, `lower`, `upper`, `yd`, and `fhat` where the law estimates $\bar f$ | output |
//! | then | every number of the controller's table, by its key path: `controller.ts`, `controller.k[1]` (1-based entries of an array) | parameter |
//!
//! The same scenario gives the same variables in the exporter and in the FMU's binary, which
//! rebuilds them from the scenario the FMU carries.

use ppctl_lab::scenario::keys::of_scenario;
use ppctl_lab::scenario::{Built, Scenario};
use std::fmt::Write as _;

/// The FMU's model identifier: its binary is `binaries/<platform>/ppctl_fmu.so`.
pub const MODEL_IDENTIFIER: &str = "ppctl_fmu";

/// The FMU's own resource: the scenario it runs, every default written out.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// What a variable is to the importing tool.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set by the tool at every communication point: the measured state.
    Input,
    /// Computed from the inputs at the same time.
    Output,
    /// Set before initialisation, fixed after.
    Parameter,
}

/// An output of the law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// $\mu$.
    Mu,
    /// $e = x_1 - y_d$.
    E,
    /// The funnel's lower bound.
    Lower,
    /// The funnel's upper bound.
    Upper,
    /// $y_d$.
    Yd,
    /// $\hat f$.
    Fhat,
}

/// One variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name in the tool.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// What it is.
    pub causality: Causality,
    /// Its start value.
    pub start: f64,
    /// What it means.
    pub description: String,
    /// For a parameter, the scenario key `--set` writes (`controller.k.0`).
    pub key: Option<String>,
    /// For an output, which.
    pub output: Option<Output>,
    /// The allowed range where finite.
    pub min: Option<f64>,
    /// The allowed range where finite.
    pub max: Option<f64>,
}

/// The FMU's variables and identity.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The plant order $n$.
    pub order: usize,
    /// Every variable, by value reference.
    pub variables: Vec<Variable>,
    /// The scenario's name, for the description.
    pub name: String,
    /// A hash of the scenario text: the FMU refuses another scenario's GUID.
    pub guid: String,
}

impl Model {
    /// The variables of `scenario`, built as `built`, whose text is `text` (for the GUID).
    pub fn of(scenario: &Scenario, built: &Built, text: &str) -> Self {
        let n = built.x0.len();
        let mut variables = Vec::new();
        let mut next = |v: Variable| {
            let vr = variables.len() as u32;
            variables.push(Variable { vr, ..v });
        };
        let blank = Variable {
            name: String::new(),
            vr: 0,
            causality: Causality::Input,
            start: 0.0,
            description: String::new(),
            key: None,
            output: None,
            min: None,
            max: None,
        };
        for (i, x0) in built.x0.iter().enumerate() {
            next(Variable {
                name: format!("x{}", i + 1),
                start: *x0,
                description: format!("measured state xi_{}", i + 1),
                ..blank.clone()
            });
        }
        let estimates = has_fhat(built);
        let outputs = [
            (Output::Mu, "mu", "the command before the actuator (mu)"),
            (Output::E, "e", "the tracking error e = x1 - yd"),
            (Output::Lower, "lower", "the funnel's lower bound"),
            (Output::Upper, "upper", "the funnel's upper bound"),
            (Output::Yd, "yd", "the reference yd"),
            (
                Output::Fhat,
                "fhat",
                "the law's estimate of the mixed disturbance f_bar",
            ),
        ];
        for (output, name, description) in outputs {
            if output == Output::Fhat && !estimates {
                continue;
            }
            next(Variable {
                name: name.into(),
                causality: Causality::Output,
                description: description.into(),
                output: Some(output),
                ..blank.clone()
            });
        }
        for row in of_scenario(&scenario.resolved_tree()) {
            let Some(rest) = row.key.strip_prefix("controller.") else {
                continue;
            };
            let entries: Vec<(String, String, f64)> = match &row.value {
                Some(toml::Value::Float(f)) => vec![(row.key.clone(), row.key.clone(), *f)],
                Some(toml::Value::Integer(i)) if rest != "funnel.order" => {
                    vec![(row.key.clone(), row.key.clone(), *i as f64)]
                }
                Some(toml::Value::Array(a)) => a
                    .iter()
                    .enumerate()
                    .filter_map(|(i, v)| {
                        v.as_float().map(|f| {
                            (
                                format!("{}[{}]", row.key, i + 1),
                                format!("{}.{i}", row.key),
                                f,
                            )
                        })
                    })
                    .collect(),
                _ => Vec::new(),
            };
            for (name, key, start) in entries {
                next(Variable {
                    name,
                    causality: Causality::Parameter,
                    start,
                    description: row.meaning.clone(),
                    key: Some(key),
                    min: row.min.filter(|m| m.is_finite()),
                    max: row.max.filter(|m| m.is_finite()),
                    ..blank.clone()
                });
            }
        }
        Self {
            order: n,
            variables,
            name: scenario
                .spec
                .name
                .clone()
                .unwrap_or_else(|| "scenario".into()),
            guid: guid(text),
        }
    }

    /// The variable of value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&Variable> {
        self.variables.get(vr as usize)
    }

    /// `modelDescription.xml` for FMI 2.0 co-simulation.
    pub fn xml(&self) -> String {
        let mut x = String::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="ppctl {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
            escape(&format!("ppctl controller: {}", self.name)),
            self.guid,
            escape("A prescribed-performance controller exported by ppctl export fmu"),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false"/>"#
        );
        let _ = writeln!(x, "  <ModelVariables>");
        for v in &self.variables {
            let (attributes, value) = attributes(v);
            let _ = writeln!(
                x,
                r#"    <ScalarVariable {attributes}><Real{value}/></ScalarVariable>"#
            );
        }
        let _ = writeln!(x, "  </ModelVariables>");
        let _ = writeln!(x, "  <ModelStructure>");
        let _ = writeln!(x, "    <Outputs>");
        for v in self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, v.vr + 1);
        }
        let _ = writeln!(x, "    </Outputs>");
        let _ = writeln!(x, "    <InitialUnknowns>");
        for v in self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let _ = writeln!(x, r#"      <Unknown index="{}"/>"#, v.vr + 1);
        }
        let _ = writeln!(x, "    </InitialUnknowns>");
        let _ = writeln!(x, "  </ModelStructure>");
        let _ = writeln!(x, "</fmiModelDescription>");
        x
    }
}

impl Model {
    /// The value reference of FMI 3.0's independent variable `time` (after every other).
    pub fn time_vr(&self) -> u32 {
        self.variables.len() as u32
    }

    /// `modelDescription.xml` for FMI 3.0 co-simulation: the same variables as Float64, and
    /// the independent variable `time` that FMI 3.0 asks for.
    pub fn xml3(&self) -> String {
        let mut x = String::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" generationTool="ppctl {}" variableNamingConvention="structured">"#,
            escape(&format!("ppctl controller: {}", self.name)),
            self.guid,
            escape("A prescribed-performance controller exported by ppctl export fmu"),
            env!("CARGO_PKG_VERSION")
        );
        let _ = writeln!(
            x,
            r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="false" canSerializeFMUState="false" hasEventMode="false"/>"#
        );
        let _ = writeln!(x, "  <ModelVariables>");
        let _ = writeln!(
            x,
            r#"    <Float64 name="time" valueReference="{}" causality="independent" variability="continuous" description="the FMU's time"/>"#,
            self.time_vr()
        );
        for v in &self.variables {
            let (attributes, value) = attributes(v);
            let _ = writeln!(x, r#"    <Float64 {attributes}{value}/>"#);
        }
        let _ = writeln!(x, "  </ModelVariables>");
        let _ = writeln!(x, "  <ModelStructure>");
        for v in self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let _ = writeln!(x, r#"    <Output valueReference="{}"/>"#, v.vr);
        }
        for v in self
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
        }
        let _ = writeln!(x, "  </ModelStructure>");
        let _ = writeln!(x, "</fmiModelDescription>");
        x
    }
}

/// A variable's attributes in either version's description: its name, value reference,
/// causality, variability, initial and description; then its value's (`start`, `min`, `max`),
/// which FMI 2.0 writes on an inner `<Real>` and FMI 3.0 on the variable itself.
fn attributes(v: &Variable) -> (String, String) {
    let (causality, variability, initial) = match v.causality {
        Causality::Input => ("input", "continuous", ""),
        Causality::Output => ("output", "continuous", ""),
        Causality::Parameter => ("parameter", "fixed", r#" initial="exact""#),
    };
    let start = match v.causality {
        Causality::Output => String::new(),
        _ => format!(r#" start="{}""#, v.start),
    };
    let range: String = [("min", v.min), ("max", v.max)]
        .iter()
        .filter_map(|(k, b)| b.map(|b| format!(r#" {k}="{b}""#)))
        .collect();
    (
        format!(
            r#"name="{}" valueReference="{}" causality="{causality}" variability="{variability}"{initial} description="{}""#,
            escape(&v.name),
            v.vr,
            escape(&v.description)
        ),
        format!("{start}{range}"),
    )
}

/// Whether the law of `built` estimates $\bar f$.
fn has_fhat(built: &Built) -> bool {
    use ppctl_core::controller::Controller;
    let cl = &built.closed_loop;
    let c = &cl.controller;
    let t0 = built.settings.t0;
    let r = cl.reference_at(t0);
    let mut z = vec![0.0; c.state_len()];
    let mut rate = vec![0.0; c.state_len()];
    c.initial_state(t0, &built.x0, r, &mut z)
        .and_then(|()| c.evaluate(t0, &built.x0, r, &z, &mut rate))
        .map(|out| out.fhat.is_some())
        .unwrap_or(false)
}

/// A GUID from `text`: two FNV-1a hashes, as `{8-4-4-4-12}` hex.
fn guid(text: &str) -> String {
    let hash = |seed: u64| {
        text.bytes().fold(seed, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (hash(0xcbf2_9ce4_8422_2325), hash(0x8422_2325_cbf2_9ce4));
    let hex = format!("{a:016x}{b:016x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// `s` for an XML attribute.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
