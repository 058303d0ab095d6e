//! The model description of an FMI 2.0 or 3.0 FMU (`modelDescription.xml`): what the FMU is
//! called, its interfaces, its variables and which of them are the continuous states.
//!
//! Both versions read into the same [`ModelDescription`]; what differs is how the XML says it.
//!
//! | | FMI 2.0 | FMI 3.0 |
//! |---|---|---|
//! | a variable | `<ScalarVariable name …><Real start …/></ScalarVariable>` | `<Float64 name … start …/>` (and `<Int32>`, `<Boolean>`, …) |
//! | the binary checks | `guid` | `instantiationToken` (kept in [`ModelDescription::guid`]) |
//! | $\dot x_i$ and $x_i$ | the $i$-th `<Derivatives><Unknown index>`, its `derivative` an index | the $i$-th `<ContinuousStateDerivative valueReference>`, its `derivative` a value reference |
//! | outputs | `<Outputs><Unknown index>` | `<Output valueReference>` |
//! | event indicators | `numberOfEventIndicators` | the `<EventIndicator>` elements |
//! | declared types | `<SimpleType name><Real …/></SimpleType>` | `<Float64Type name …/>` |
//!
//! Attribute defaults are those of the standards (FMI 2.0.x §2.2.7, FMI 3.0 §2.4.7):
//! `causality` is `local`, `variability` is `continuous` (in 3.0 only for `Float32`/`Float64`,
//! `discrete` for the others), and `initial` follows the standard's table from the two
//! ([`default_initial`]). A variable with a `declaredType` takes `min`, `max`, `nominal` and
//! `unit` from that type unless it gives its own. FMI 3.0 arrays (a variable with
//! `<Dimension>`) are refused, naming the variable ([`ImportError::ArrayVariable`]); an
//! `<Alias>` of a 3.0 variable is listed as a variable of its own, sharing the value reference.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use crate::error::{ImportError, Result};
use crate::variable::{default_initial, Causality, FmiVersion, Initial, Variability, VariableKind};

/// One `<ScalarVariable>` (FMI 2.0), or one scalar variable element (FMI 3.0).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ScalarVariable {
    /// `name`, unique in the FMU.
    pub name: String,
    /// `valueReference`, the handle `fmi2GetReal`/`fmi2SetReal` (`fmi3GetFloat64`/
    /// `fmi3SetFloat64`) take. Aliases share one.
    pub value_reference: u32,
    /// `description`.
    pub description: Option<String>,
    /// `causality` (default `local`).
    pub causality: Causality,
    /// `variability` (default `continuous`).
    pub variability: Variability,
    /// `initial`, or the standard's default for the causality and variability ([`None`] where
    /// the standard allows none: inputs, the independent variable, invalid combinations).
    pub initial: Option<Initial>,
    /// The type element.
    pub kind: VariableKind,
    /// `start`, as a number (Boolean `true` is 1; [`None`] for String, Binary and Clock
    /// variables).
    pub start: Option<f64>,
    /// `min` (of the variable, or else of its declared type).
    pub min: Option<f64>,
    /// `max` (of the variable, or else of its declared type).
    pub max: Option<f64>,
    /// `nominal` of a Real (of the variable, or else of its declared type).
    pub nominal: Option<f64>,
    /// `unit` of a Real (of the variable, or else of its declared type).
    pub unit: Option<String>,
    /// For the derivative of a continuous state: the index (into
    /// [`ModelDescription::variables`], 0-based) of that state; from the `derivative` attribute
    /// (FMI 2.0: a 1-based index; FMI 3.0: the state's value reference).
    pub derivative: Option<usize>,
}

/// `<ModelExchange>` or `<CoSimulation>`: an interface the FMU implements.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct Interface {
    /// `modelIdentifier`: the binary is `binaries/<platform>/<modelIdentifier>.<so|dylib|dll>`.
    pub model_identifier: String,
    /// `needsExecutionTool`: the binary needs a tool beside it (pythonfmu's: a Python).
    pub needs_execution_tool: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canGetAndSetFMUstate` (FMI 3.0: `canGetAndSetFMUState`).
    pub can_get_and_set_fmu_state: bool,
    /// `completedIntegratorStepNotNeeded` (model exchange only; `false` otherwise). FMI 3.0
    /// says the opposite, `needsCompletedIntegratorStep`; this is its negation there.
    pub completed_integrator_step_not_needed: bool,
    /// `canHandleVariableCommunicationStepSize` (co-simulation only; `false` otherwise).
    pub can_handle_variable_communication_step_size: bool,
}

/// `<DefaultExperiment>`: what the FMU's author suggests.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`: for co-simulation, the suggested communication step.
    pub step_size: Option<f64>,
}

/// A parsed `modelDescription.xml` (FMI 2.0 or 3.0).
///
/// Indices into [`variables`](Self::variables) are 0-based; the XML's are 1-based.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ModelDescription {
    /// The FMU file the description came from, named in every error.
    pub path: PathBuf,
    /// `fmiVersion`: `2.0` or `3.0`, or a minor version of either (anything else is
    /// refused).
    pub fmi_version: String,
    /// Which standard: from `fmiVersion`.
    pub version: FmiVersion,
    /// `modelName`.
    pub model_name: String,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0), which the binary checks at
    /// instantiation.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `numberOfEventIndicators` (FMI 2.0, default 0), or the number of
    /// `<ModelStructure><EventIndicator>` (FMI 3.0).
    pub number_of_event_indicators: usize,
    /// `<ModelExchange>`, if the FMU offers it.
    pub model_exchange: Option<Interface>,
    /// `<CoSimulation>`, if the FMU offers it.
    pub co_simulation: Option<Interface>,
    /// `<DefaultExperiment>` (all [`None`] when absent).
    pub default_experiment: DefaultExperiment,
    /// `<ModelVariables>`, in order.
    pub variables: Vec<ScalarVariable>,
    /// `<ModelStructure><Outputs>` (FMI 3.0: `<Output>`): indices into `variables`.
    pub outputs: Vec<usize>,
    /// `<ModelStructure><Derivatives>` (FMI 3.0: `<ContinuousStateDerivative>`): indices into
    /// `variables` of $\dot x_1, …, \dot x_n$, the order of `fmi2GetDerivatives`
    /// (`fmi3GetContinuousStateDerivatives`).
    pub derivatives: Vec<usize>,
    /// The continuous states $x_1, …, x_n$ (indices into `variables`), in the order of
    /// `fmi2GetContinuousStates` (`fmi3GetContinuousStates`): the `derivative` attribute of
    /// each of `derivatives`.
    pub continuous_states: Vec<usize>,
}

/// The names listed in an unknown-variable error at most.
const MAX_LISTED: usize = 40;

/// The nearest of `candidates` to `word`, if near enough to be a likely typo (the rule of
/// ppctl-lab's scenario keys: Damerau–Levenshtein distance at most max(2, len/3)).
fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

impl ModelDescription {
    /// Parses `modelDescription.xml` text; `path` is the FMU it came from, for the errors.
    ///
    /// Refuses, with the line and column: text that is not XML, a root other than
    /// `<fmiModelDescription>`, a missing required attribute (`fmiVersion`, `modelName`,
    /// `guid`, `modelIdentifier`, a variable's `name` and `valueReference`), a value that is
    /// not of its type, an unknown causality/variability/initial, a variable without a type
    /// element, an unknown `declaredType`, an index out of range, and a derivative without
    /// `derivative`; for FMI 3.0 also an unknown variable element, a value reference used
    /// twice or naming no variable, and an array ([`ImportError::ArrayVariable`]). An
    /// `fmiVersion` other than `2.0` and `3.0` gives [`ImportError::UnsupportedVersion`].
    pub fn parse(xml: &str, path: &Path) -> Result<ModelDescription> {
        let doc = Document::parse(xml).map_err(|e| {
            let pos = e.pos();
            ImportError::DescriptionMalformed {
                path: path.to_path_buf(),
                line: pos.row,
                column: pos.col,
                message: e.to_string(),
            }
        })?;
        Parser { doc: &doc, path }.description()
    }

    /// The variable named `name`; an unknown name gets a did-you-mean over all names.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.find(name, "", |_| true)
    }

    /// The index into [`variables`](Self::variables) of the variable named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// The first Real (Float64) variable with value reference `vr` (aliases share one).
    pub fn real_by_reference(&self, vr: u32) -> Option<&ScalarVariable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.kind.is_real())
    }

    /// Where the variable named `name` stands among the continuous states (0-based), if it is
    /// one.
    pub fn state_position(&self, name: &str) -> Option<usize> {
        let index = self.index_of(name)?;
        self.continuous_states.iter().position(|&s| s == index)
    }

    /// The variable `name`, checked to be a Real input (causality `input`): where ppctl's
    /// control u or the disturbance enters.
    pub fn check_input(&self, name: &str) -> Result<&ScalarVariable> {
        let v = self.find(name, "input", |v| {
            v.causality == Causality::Input && v.kind.is_real()
        })?;
        self.real(v)?;
        if v.causality != Causality::Input {
            return Err(self.wrong_causality(v, "an input (causality input)"));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real that evolves and can be read as a state ξ
    /// of the plant: causality `output` or `local`.
    pub fn check_readable(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| matches!(v.causality, Causality::Output | Causality::Local);
        let v = self.find(name, "output or local", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if !ok(v) {
            return Err(self.wrong_causality(v, "an output or a local variable"));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real parameter whose start value ppctl may set.
    ///
    /// ppctl sets parameters once, before `fmi2EnterInitializationMode`
    /// (`fmi3EnterInitializationMode`), where both standards let `fixed` and `tunable`
    /// parameters be set. Refused: other causalities (a `calculatedParameter` is computed by
    /// the FMU; an FMI 3.0 `structuralParameter` is settable only in configuration mode, which
    /// ppctl does not enter), and a parameter of any other variability (which the standard
    /// does not allow).
    pub fn check_parameter(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.causality == Causality::Parameter
                && matches!(v.variability, Variability::Fixed | Variability::Tunable)
        };
        let v = self.find(name, "parameter", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if v.causality == Causality::StructuralParameter {
            return Err(self.wrong_causality(
                v,
                "a parameter (causality parameter, variability fixed or tunable; a structural \
                 parameter is settable only in configuration mode, which ppctl does not enter)",
            ));
        }
        if !ok(v) {
            return Err(self.wrong_causality(
                v,
                "a parameter (causality parameter, variability fixed or tunable)",
            ));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real whose start value may be set before
    /// initialisation: an input, a fixed or tunable parameter, or a variable with `initial`
    /// `exact` or `approx` that is not constant (how a plant's initial state is set); not an
    /// FMI 3.0 structural parameter (settable only in configuration mode).
    pub fn check_start(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.variability != Variability::Constant
                && v.causality != Causality::StructuralParameter
                && (matches!(v.causality, Causality::Input | Causality::Parameter)
                    || matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        };
        let v = self.find(name, "settable", |v| ok(v) && v.kind.is_real())?;
        self.real(v)?;
        if !ok(v) {
            return Err(self.wrong_causality(
                v,
                "a variable whose start can be set (initial exact or approx, not constant)",
            ));
        }
        Ok(v)
    }

    fn find(
        &self,
        name: &str,
        wanted: &'static str,
        fits: impl Fn(&ScalarVariable) -> bool,
    ) -> Result<&ScalarVariable> {
        if let Some(v) = self.variables.iter().find(|v| v.name == name) {
            return Ok(v);
        }
        let fitting: Vec<&str> = self
            .variables
            .iter()
            .filter(|v| fits(v))
            .map(|v| v.name.as_str())
            .collect();
        Err(ImportError::UnknownVariable {
            path: self.path.clone(),
            name: name.to_string(),
            wanted: if wanted.is_empty() { "model's" } else { wanted },
            suggestion: nearest(name, fitting.iter().copied()).map(str::to_string),
            allowed: fitting
                .iter()
                .take(MAX_LISTED)
                .map(|s| s.to_string())
                .collect(),
        })
    }

    fn real(&self, v: &ScalarVariable) -> Result<()> {
        if v.kind.is_real() {
            Ok(())
        } else {
            Err(ImportError::WrongType {
                path: self.path.clone(),
                name: v.name.clone(),
                kind: v.kind,
            })
        }
    }

    fn wrong_causality(&self, v: &ScalarVariable, wanted: &'static str) -> ImportError {
        ImportError::WrongCausality {
            path: self.path.clone(),
            name: v.name.clone(),
            causality: v.causality,
            variability: v.variability,
            wanted,
        }
    }
}

/// The variables and the model structure, as either version gives them.
struct Structure {
    variables: Vec<ScalarVariable>,
    outputs: Vec<usize>,
    derivatives: Vec<usize>,
    continuous_states: Vec<usize>,
    /// FMI 3.0: the `<EventIndicator>` elements.
    event_indicators: usize,
}

/// `Int8` … `UInt64` as a kind.
fn int_kind(tag: &str) -> Option<VariableKind> {
    let (signed, bits) = match tag.strip_prefix('U') {
        Some(rest) => (false, rest.strip_prefix("Int")?),
        None => (true, tag.strip_prefix("Int")?),
    };
    let bits = match bits {
        "8" => 8,
        "16" => 16,
        "32" => 32,
        "64" => 64,
        _ => return None,
    };
    Some(VariableKind::Int { bits, signed })
}

/// A declared type's attributes that a variable inherits (FMI 2.0's `<SimpleType>`, FMI 3.0's
/// `<Float64Type>` and the like).
#[derive(Default)]
struct SimpleType {
    min: Option<f64>,
    max: Option<f64>,
    nominal: Option<f64>,
    unit: Option<String>,
}

/// A variable's attributes that both versions write on its own element.
struct Attributes {
    name: String,
    value_reference: u32,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
}

struct Parser<'d, 'x> {
    doc: &'d Document<'x>,
    path: &'d Path,
}

impl<'d, 'x> Parser<'d, 'x> {
    fn error(&self, node: Node<'_, '_>, message: String) -> ImportError {
        let pos = self.doc.text_pos_at(node.range().start);
        ImportError::DescriptionMalformed {
            path: self.path.to_path_buf(),
            line: pos.row,
            column: pos.col,
            message,
        }
    }

    fn required<'n>(&self, node: Node<'n, 'x>, name: &str) -> Result<&'n str> {
        node.attribute(name).ok_or_else(|| {
            self.error(
                node,
                format!("<{}> has no `{name}` attribute", node.tag_name().name()),
            )
        })
    }

    fn number(&self, node: Node<'_, '_>, name: &str) -> Result<Option<f64>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(text) => text.trim().parse::<f64>().map(Some).map_err(|_| {
                self.error(
                    node,
                    format!(
                        "`{name}` of <{}> is \"{text}\", not a number",
                        node.tag_name().name()
                    ),
                )
            }),
        }
    }

    fn integer<T: std::str::FromStr>(&self, node: Node<'_, '_>, name: &str) -> Result<Option<T>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(text) => text.trim().parse::<T>().map(Some).map_err(|_| {
                self.error(
                    node,
                    format!(
                        "`{name}` of <{}> is \"{text}\", not a non-negative integer",
                        node.tag_name().name()
                    ),
                )
            }),
        }
    }

    fn boolean(&self, node: Node<'_, '_>, name: &str) -> Result<bool> {
        match node.attribute(name).map(str::trim) {
            None | Some("false") | Some("0") => Ok(false),
            Some("true") | Some("1") => Ok(true),
            Some(other) => Err(self.error(
                node,
                format!(
                    "`{name}` of <{}> is \"{other}\"; allowed: true, false",
                    node.tag_name().name()
                ),
            )),
        }
    }

    fn children<'n>(node: Node<'n, 'x>, tag: &'static str) -> impl Iterator<Item = Node<'n, 'x>> {
        node.children()
            .filter(move |c| c.is_element() && c.tag_name().name() == tag)
    }

    fn child<'n>(node: Node<'n, 'x>, tag: &'static str) -> Option<Node<'n, 'x>> {
        Self::children(node, tag).next()
    }

    fn description(&self) -> Result<ModelDescription> {
        let root = self.doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(self.error(
                root,
                format!(
                    "the root element is <{}>; an FMI model description's is <fmiModelDescription>",
                    root.tag_name().name()
                ),
            ));
        }
        let fmi_version = self.required(root, "fmiVersion")?.trim().to_string();
        let version = if fmi_version == "2.0" {
            FmiVersion::Fmi2
        } else if fmi_version == "3.0" || fmi_version.starts_with("3.0.") {
            FmiVersion::Fmi3
        } else {
            return Err(ImportError::UnsupportedVersion {
                path: self.path.to_path_buf(),
                found: fmi_version,
            });
        };
        let structure = match version {
            FmiVersion::Fmi2 => self.structure2(root)?,
            FmiVersion::Fmi3 => self.structure3(root)?,
        };
        let default_experiment = match Self::child(root, "DefaultExperiment") {
            None => DefaultExperiment::default(),
            Some(node) => DefaultExperiment {
                start_time: self.number(node, "startTime")?,
                stop_time: self.number(node, "stopTime")?,
                tolerance: self.number(node, "tolerance")?,
                step_size: self.number(node, "stepSize")?,
            },
        };
        let (guid, number_of_event_indicators) = match version {
            FmiVersion::Fmi2 => (
                self.required(root, "guid")?,
                self.integer(root, "numberOfEventIndicators")?.unwrap_or(0),
            ),
            FmiVersion::Fmi3 => (
                self.required(root, "instantiationToken")?,
                structure.event_indicators,
            ),
        };
        Ok(ModelDescription {
            path: self.path.to_path_buf(),
            fmi_version,
            version,
            model_name: self.required(root, "modelName")?.to_string(),
            guid: guid.to_string(),
            description: root.attribute("description").map(str::to_string),
            generation_tool: root.attribute("generationTool").map(str::to_string),
            number_of_event_indicators,
            model_exchange: Self::child(root, "ModelExchange")
                .map(|n| self.interface(n, version))
                .transpose()?,
            co_simulation: Self::child(root, "CoSimulation")
                .map(|n| self.interface(n, version))
                .transpose()?,
            default_experiment,
            variables: structure.variables,
            outputs: structure.outputs,
            derivatives: structure.derivatives,
            continuous_states: structure.continuous_states,
        })
    }

    /// FMI 2.0's `<ModelVariables>` of `<ScalarVariable>` and its `<ModelStructure>` of
    /// `<Unknown index>`.
    fn structure2(&self, root: Node<'_, 'x>) -> Result<Structure> {
        let types = self.type_definitions(root)?;
        let mut variables = Vec::new();
        let mut derivative_nodes = Vec::new();
        if let Some(list) = Self::child(root, "ModelVariables") {
            for node in Self::children(list, "ScalarVariable") {
                let (v, derivative) = self.variable(node, &types)?;
                derivative_nodes.push((node, derivative));
                variables.push(v);
            }
        }
        for (i, (node, derivative)) in derivative_nodes.into_iter().enumerate() {
            if let Some(d) = derivative {
                variables[i].derivative =
                    Some(self.index(node, "derivative", d, variables.len())?);
            }
        }
        let (mut outputs, mut derivatives) = (Vec::new(), Vec::new());
        let mut continuous_states = Vec::new();
        if let Some(structure) = Self::child(root, "ModelStructure") {
            if let Some(list) = Self::child(structure, "Outputs") {
                for unknown in Self::children(list, "Unknown") {
                    outputs.push(self.unknown(unknown, variables.len())?);
                }
            }
            if let Some(list) = Self::child(structure, "Derivatives") {
                for unknown in Self::children(list, "Unknown") {
                    let d = self.unknown(unknown, variables.len())?;
                    let state = variables[d].derivative.ok_or_else(|| {
                        self.error(
                            unknown,
                            format!(
                                "<Derivatives> lists `{}`, which has no `derivative` attribute naming its state",
                                variables[d].name
                            ),
                        )
                    })?;
                    derivatives.push(d);
                    continuous_states.push(state);
                }
            }
        }
        Ok(Structure {
            variables,
            outputs,
            derivatives,
            continuous_states,
            event_indicators: 0,
        })
    }

    /// FMI 3.0's `<ModelVariables>` of typed elements and its `<ModelStructure>` of elements
    /// naming value references.
    fn structure3(&self, root: Node<'_, 'x>) -> Result<Structure> {
        let types = self.type_definitions3(root)?;
        let mut variables = Vec::new();
        // (the variable's index, its element, its `derivative` value reference)
        let mut derivative_nodes = Vec::new();
        // The variable of each value reference (not its aliases).
        let mut by_reference = HashMap::new();
        if let Some(list) = Self::child(root, "ModelVariables") {
            for node in list.children().filter(|c| c.is_element()) {
                let (v, derivative) = self.variable3(node, &types)?;
                if let Some(&first) = by_reference.get(&v.value_reference) {
                    let first: &ScalarVariable = &variables[first];
                    return Err(self.error(
                        node,
                        format!(
                            "variable `{}` has valueReference {}, which `{}` has already (FMI 3.0 value references are unique)",
                            v.name, v.value_reference, first.name
                        ),
                    ));
                }
                by_reference.insert(v.value_reference, variables.len());
                derivative_nodes.push((variables.len(), node, derivative));
                let aliases: Vec<ScalarVariable> = Self::children(node, "Alias")
                    .map(|alias| {
                        Ok(ScalarVariable {
                            name: self.required(alias, "name")?.to_string(),
                            description: alias
                                .attribute("description")
                                .map(str::to_string)
                                .or_else(|| v.description.clone()),
                            ..v.clone()
                        })
                    })
                    .collect::<Result<_>>()?;
                variables.push(v);
                variables.extend(aliases);
            }
        }
        for (i, node, derivative) in derivative_nodes {
            if let Some(vr) = derivative {
                let state = *by_reference.get(&vr).ok_or_else(|| {
                    self.error(
                        node,
                        format!(
                            "`derivative` of `{}` is {vr}, the value reference of no variable",
                            variables[i].name
                        ),
                    )
                })?;
                // Its aliases, which follow it, are derivatives of the same state.
                let vr_of_i = variables[i].value_reference;
                for v in variables[i..]
                    .iter_mut()
                    .take_while(|v| v.value_reference == vr_of_i)
                {
                    v.derivative = Some(state);
                }
            }
        }
        let mut structure = Structure {
            variables: Vec::new(),
            outputs: Vec::new(),
            derivatives: Vec::new(),
            continuous_states: Vec::new(),
            event_indicators: 0,
        };
        if let Some(list) = Self::child(root, "ModelStructure") {
            for node in list.children().filter(|c| c.is_element()) {
                let tag = node.tag_name().name();
                if !matches!(
                    tag,
                    "Output" | "ContinuousStateDerivative" | "EventIndicator"
                ) {
                    // InitialUnknown, ClockedState: nothing ppctl uses.
                    continue;
                }
                let vr = self
                    .integer::<u32>(node, "valueReference")?
                    .ok_or_else(|| {
                        self.error(node, format!("<{tag}> has no `valueReference` attribute"))
                    })?;
                let i = *by_reference.get(&vr).ok_or_else(|| {
                    self.error(
                        node,
                        format!("<{tag} valueReference=\"{vr}\"> names no variable"),
                    )
                })?;
                match tag {
                    "Output" => structure.outputs.push(i),
                    "ContinuousStateDerivative" => {
                        let state = variables[i].derivative.ok_or_else(|| {
                            self.error(
                                node,
                                format!(
                                    "<ContinuousStateDerivative> names `{}`, which has no `derivative` attribute naming its state",
                                    variables[i].name
                                ),
                            )
                        })?;
                        structure.derivatives.push(i);
                        structure.continuous_states.push(state);
                    }
                    _ => structure.event_indicators += 1,
                }
            }
        }
        structure.variables = variables;
        Ok(structure)
    }

    fn interface(&self, node: Node<'_, 'x>, version: FmiVersion) -> Result<Interface> {
        let is_me = node.tag_name().name() == "ModelExchange";
        let (state, not_needed) = match version {
            FmiVersion::Fmi2 => (
                self.boolean(node, "canGetAndSetFMUstate")?,
                self.boolean(node, "completedIntegratorStepNotNeeded")?,
            ),
            FmiVersion::Fmi3 => (
                self.boolean(node, "canGetAndSetFMUState")?,
                is_me && !self.boolean(node, "needsCompletedIntegratorStep")?,
            ),
        };
        Ok(Interface {
            model_identifier: self.required(node, "modelIdentifier")?.to_string(),
            needs_execution_tool: self.boolean(node, "needsExecutionTool")?,
            can_be_instantiated_only_once_per_process: self
                .boolean(node, "canBeInstantiatedOnlyOncePerProcess")?,
            can_get_and_set_fmu_state: state,
            completed_integrator_step_not_needed: not_needed,
            can_handle_variable_communication_step_size: self
                .boolean(node, "canHandleVariableCommunicationStepSize")?,
        })
    }

    /// FMI 3.0's `<TypeDefinitions>`: `<Float64Type name …>` and the other `…Type` elements.
    fn type_definitions3(&self, root: Node<'_, 'x>) -> Result<HashMap<String, SimpleType>> {
        let mut types = HashMap::new();
        let Some(list) = Self::child(root, "TypeDefinitions") else {
            return Ok(types);
        };
        for node in list.children().filter(|c| c.is_element()) {
            types.insert(
                self.required(node, "name")?.to_string(),
                SimpleType {
                    min: self.number(node, "min")?,
                    max: self.number(node, "max")?,
                    nominal: self.number(node, "nominal")?,
                    unit: node.attribute("unit").map(str::to_string),
                },
            );
        }
        Ok(types)
    }

    /// An FMI 3.0 variable element, and its `derivative` attribute (a value reference),
    /// resolved once all are read.
    fn variable3(
        &self,
        node: Node<'_, 'x>,
        types: &HashMap<String, SimpleType>,
    ) -> Result<(ScalarVariable, Option<u32>)> {
        let tag = node.tag_name().name();
        let kind = match tag {
            "Float64" => VariableKind::Float64,
            "Float32" => VariableKind::Float32,
            "Boolean" => VariableKind::Boolean,
            "String" => VariableKind::String,
            "Binary" => VariableKind::Binary,
            "Enumeration" => VariableKind::Enumeration,
            "Clock" => VariableKind::Clock,
            _ => match int_kind(tag) {
                Some(kind) => kind,
                None => {
                    return Err(self.error(
                        node,
                        format!(
                        "<ModelVariables> holds <{tag}>; allowed: Float32, Float64, Int8, UInt8, \
                             Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean, String, Binary, \
                             Enumeration, Clock"
                    ),
                    ))
                }
            },
        };
        let name = self.required(node, "name")?.to_string();
        if let Some(dimension) = Self::child(node, "Dimension") {
            let pos = self.doc.text_pos_at(dimension.range().start);
            return Err(ImportError::ArrayVariable {
                path: self.path.to_path_buf(),
                line: pos.row,
                name,
            });
        }
        let default_variability = if matches!(kind, VariableKind::Float64 | VariableKind::Float32) {
            "continuous"
        } else {
            "discrete"
        };
        let attributes = self.attributes(node, name, default_variability)?;
        let inherited = self.declared_type(node, &attributes.name, types)?;
        let start = match kind {
            VariableKind::String | VariableKind::Binary | VariableKind::Clock => None,
            VariableKind::Boolean => node
                .attribute("start")
                .map(|_| self.boolean(node, "start"))
                .transpose()?
                .map(|b| if b { 1.0 } else { 0.0 }),
            _ => self.number(node, "start")?,
        };
        let variable = self.scalar(node, node, attributes, kind, start, inherited)?;
        let derivative = self.integer::<u32>(node, "derivative")?;
        Ok((variable, derivative))
    }

    /// What both versions write on a variable's own element: its `valueReference`,
    /// `causality`, `variability` (absent: `default_variability`) and `initial`.
    fn attributes(
        &self,
        node: Node<'_, '_>,
        name: String,
        default_variability: &str,
    ) -> Result<Attributes> {
        let value_reference = self
            .integer::<u32>(node, "valueReference")?
            .ok_or_else(|| {
                self.error(
                    node,
                    format!("variable `{name}` has no `valueReference` attribute"),
                )
            })?;
        let causality = self.causality(node, &name)?;
        let variability = self.variability(node, &name, default_variability)?;
        let initial = self.initial(node, &name, causality, variability)?;
        Ok(Attributes {
            name,
            value_reference,
            causality,
            variability,
            initial,
        })
    }

    /// The variable of `attributes`, of `kind`, starting at `start`: its `description` from
    /// `node`, its `min`, `max`, `nominal` and `unit` from `typed` (FMI 2.0: its type element;
    /// 3.0: `node` itself), each absent one from its declared type.
    fn scalar(
        &self,
        node: Node<'_, '_>,
        typed: Node<'_, '_>,
        attributes: Attributes,
        kind: VariableKind,
        start: Option<f64>,
        inherited: Option<&SimpleType>,
    ) -> Result<ScalarVariable> {
        let or_inherited = |own: Option<f64>, pick: fn(&SimpleType) -> Option<f64>| {
            own.or_else(|| inherited.and_then(pick))
        };
        Ok(ScalarVariable {
            description: node.attribute("description").map(str::to_string),
            value_reference: attributes.value_reference,
            causality: attributes.causality,
            variability: attributes.variability,
            initial: attributes.initial,
            kind,
            start,
            min: or_inherited(self.number(typed, "min")?, |t| t.min),
            max: or_inherited(self.number(typed, "max")?, |t| t.max),
            nominal: or_inherited(self.number(typed, "nominal")?, |t| t.nominal),
            unit: typed
                .attribute("unit")
                .map(str::to_string)
                .or_else(|| inherited.and_then(|t| t.unit.clone())),
            derivative: None,
            name: attributes.name,
        })
    }

    fn causality(&self, node: Node<'_, '_>, name: &str) -> Result<Causality> {
        Ok(match node.attribute("causality").unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "structuralParameter" if self.fmi3() => Causality::StructuralParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            other => {
                let structural = if self.fmi3() {
                    "structuralParameter, "
                } else {
                    ""
                };
                return Err(self.error(node, format!(
                    "variable `{name}` has causality \"{other}\"; allowed: parameter, calculatedParameter, {structural}input, output, local, independent"
                )));
            }
        })
    }

    fn variability(&self, node: Node<'_, '_>, name: &str, default: &str) -> Result<Variability> {
        Ok(match node.attribute("variability").unwrap_or(default) {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            other => {
                return Err(self.error(node, format!(
                    "variable `{name}` has variability \"{other}\"; allowed: constant, fixed, tunable, discrete, continuous"
                )))
            }
        })
    }

    fn initial(
        &self,
        node: Node<'_, '_>,
        name: &str,
        causality: Causality,
        variability: Variability,
    ) -> Result<Option<Initial>> {
        Ok(match node.attribute("initial") {
            None => default_initial(causality, variability),
            Some("exact") => Some(Initial::Exact),
            Some("approx") => Some(Initial::Approx),
            Some("calculated") => Some(Initial::Calculated),
            Some(other) => {
                return Err(self.error(
                    node,
                    format!(
                    "variable `{name}` has initial \"{other}\"; allowed: exact, approx, calculated"
                ),
                ))
            }
        })
    }

    fn declared_type<'t>(
        &self,
        element: Node<'_, '_>,
        name: &str,
        types: &'t HashMap<String, SimpleType>,
    ) -> Result<Option<&'t SimpleType>> {
        match element.attribute("declaredType") {
            None => Ok(None),
            Some(t) => types.get(t).map(Some).ok_or_else(|| {
                self.error(
                    element,
                    format!("variable `{name}` has declaredType \"{t}\", which <TypeDefinitions> does not define"),
                )
            }),
        }
    }

    /// Whether the document is an FMI 3.0 description.
    fn fmi3(&self) -> bool {
        self.doc
            .root_element()
            .attribute("fmiVersion")
            .is_some_and(|v| v.trim().starts_with('3'))
    }

    fn type_definitions(&self, root: Node<'_, 'x>) -> Result<HashMap<String, SimpleType>> {
        let mut types = HashMap::new();
        let Some(list) = Self::child(root, "TypeDefinitions") else {
            return Ok(types);
        };
        for node in Self::children(list, "SimpleType") {
            let name = self.required(node, "name")?.to_string();
            let Some(element) = node.children().find(|c| c.is_element()) else {
                return Err(self.error(
                    node,
                    format!("<SimpleType name=\"{name}\"> has no type element"),
                ));
            };
            types.insert(
                name,
                SimpleType {
                    min: self.number(element, "min")?,
                    max: self.number(element, "max")?,
                    nominal: self.number(element, "nominal")?,
                    unit: element.attribute("unit").map(str::to_string),
                },
            );
        }
        Ok(types)
    }

    /// A variable, and its `derivative` attribute (1-based), resolved once all are read.
    fn variable(
        &self,
        node: Node<'_, 'x>,
        types: &HashMap<String, SimpleType>,
    ) -> Result<(ScalarVariable, Option<usize>)> {
        let name = self.required(node, "name")?.to_string();
        let attributes = self.attributes(node, name, "continuous")?;
        let name = &attributes.name;
        let Some(element) = node.children().find(|c| c.is_element()) else {
            return Err(self.error(
                node,
                format!("variable `{name}` has no type element (<Real>, <Integer>, <Boolean>, <String> or <Enumeration>)"),
            ));
        };
        let kind = match element.tag_name().name() {
            "Real" => VariableKind::Real,
            "Integer" => VariableKind::Integer,
            "Boolean" => VariableKind::Boolean,
            "String" => VariableKind::String,
            "Enumeration" => VariableKind::Enumeration,
            other => {
                return Err(self.error(
                    element,
                    format!("variable `{name}` has the type element <{other}>; allowed: Real, Integer, Boolean, String, Enumeration"),
                ))
            }
        };
        let inherited = self.declared_type(element, name, types)?;
        let start = match kind {
            VariableKind::String => None,
            VariableKind::Boolean => self.boolean(element, "start").map(|b| {
                element
                    .attribute("start")
                    .map(|_| if b { 1.0 } else { 0.0 })
            })?,
            _ => self.number(element, "start")?,
        };
        let variable = self.scalar(node, element, attributes, kind, start, inherited)?;
        let derivative = self.integer::<usize>(element, "derivative")?;
        Ok((variable, derivative))
    }

    /// A 1-based index attribute as a 0-based index below `len`.
    fn index(
        &self,
        node: Node<'_, '_>,
        attribute: &str,
        one_based: usize,
        len: usize,
    ) -> Result<usize> {
        if (1..=len).contains(&one_based) {
            Ok(one_based - 1)
        } else {
            Err(self.error(
                node,
                format!("`{attribute}` is {one_based}; the variables are numbered 1 to {len}"),
            ))
        }
    }

    fn unknown(&self, node: Node<'_, 'x>, len: usize) -> Result<usize> {
        let i = self
            .integer::<usize>(node, "index")?
            .ok_or_else(|| self.error(node, "<Unknown> has no `index` attribute".to_string()))?;
        self.index(node, "index", i, len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DUFFING: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Duffing" guid="{abc}"
    generationTool="hand" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="duffing" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="duffing_cs" canHandleVariableCommunicationStepSize="true"
      canBeInstantiatedOnlyOncePerProcess="false"/>
  <TypeDefinitions>
    <SimpleType name="Position"><Real unit="m" min="-10" max="10" nominal="2"/></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x1" valueReference="2" causality="output" initial="exact">
      <Real declaredType="Position" start="1" max="5"/></ScalarVariable>
    <ScalarVariable name="x2" valueReference="3"><Real/></ScalarVariable>
    <ScalarVariable name="delta" valueReference="4" causality="parameter" variability="tunable"
        description="damping"><Real start="0.3" min="0"/></ScalarVariable>
    <ScalarVariable name="h" valueReference="5" causality="parameter" variability="fixed"><Real start="1e-4"/></ScalarVariable>
    <ScalarVariable name="der(x1)" valueReference="6"><Real derivative="2"/></ScalarVariable>
    <ScalarVariable name="der(x2)" valueReference="7"><Real derivative="3"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="8" variability="constant"><Real start="9.81"/></ScalarVariable>
    <ScalarVariable name="omega" valueReference="9" causality="calculatedParameter" variability="fixed"><Real/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="0" causality="parameter" variability="fixed"><Integer start="2"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="1" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="0" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
    <ScalarVariable name="time" valueReference="10" causality="independent"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="2"/></Outputs>
    <Derivatives><Unknown index="7"/><Unknown index="6"/></Derivatives>
  </ModelStructure>
</fmiModelDescription>"#;

    fn parse(xml: &str) -> Result<ModelDescription> {
        ModelDescription::parse(xml, Path::new("test.fmu"))
    }

    fn malformed(xml: &str) -> (u32, String) {
        match parse(xml) {
            Err(ImportError::DescriptionMalformed { line, message, .. }) => (line, message),
            other => panic!("expected DescriptionMalformed, got {other:?}"),
        }
    }

    #[test]
    fn header_interfaces_and_default_experiment() {
        let md = parse(DUFFING).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, "Duffing");
        assert_eq!(md.guid, "{abc}");
        assert_eq!(md.generation_tool.as_deref(), Some("hand"));
        assert_eq!(md.number_of_event_indicators, 1);
        let me = md.model_exchange.as_ref().unwrap();
        assert_eq!(me.model_identifier, "duffing");
        assert!(me.completed_integrator_step_not_needed);
        assert!(!me.needs_execution_tool);
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "duffing_cs");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(!cs.can_be_instantiated_only_once_per_process);
        assert_eq!(
            md.default_experiment,
            DefaultExperiment {
                start_time: Some(0.0),
                stop_time: Some(20.0),
                tolerance: None,
                step_size: Some(1e-3),
            }
        );
    }

    #[test]
    fn variables_take_the_standards_defaults() {
        let md = parse(DUFFING).unwrap();
        assert_eq!(md.variables.len(), 13);
        let x2 = md.variable("x2").unwrap();
        assert_eq!(x2.causality, Causality::Local);
        assert_eq!(x2.variability, Variability::Continuous);
        assert_eq!(x2.initial, Some(Initial::Calculated));
        let u = md.variable("u").unwrap();
        assert_eq!(
            (u.causality, u.initial, u.start),
            (Causality::Input, None, Some(0.0))
        );
        let delta = md.variable("delta").unwrap();
        assert_eq!(delta.value_reference, 4);
        assert_eq!(delta.initial, Some(Initial::Exact));
        assert_eq!(
            (delta.start, delta.min, delta.max),
            (Some(0.3), Some(0.0), None)
        );
        assert_eq!(delta.description.as_deref(), Some("damping"));
        let g = md.variable("g").unwrap();
        assert_eq!(
            (g.variability, g.initial),
            (Variability::Constant, Some(Initial::Exact))
        );
        let omega = md.variable("omega").unwrap();
        assert_eq!(omega.initial, Some(Initial::Calculated));
        assert_eq!(md.variable("time").unwrap().initial, None);
        assert_eq!(md.variable("mode").unwrap().kind, VariableKind::Integer);
        assert_eq!(md.variable("mode").unwrap().start, Some(2.0));
        assert_eq!(md.variable("on").unwrap().start, Some(1.0));
        assert_eq!(md.variable("label").unwrap().kind, VariableKind::String);
        assert_eq!(md.variable("label").unwrap().start, None);
    }

    #[test]
    fn a_declared_type_gives_what_the_variable_does_not() {
        let md = parse(DUFFING).unwrap();
        let x1 = md.variable("x1").unwrap();
        assert_eq!(x1.initial, Some(Initial::Exact));
        assert_eq!(
            (x1.min, x1.max, x1.nominal),
            (Some(-10.0), Some(5.0), Some(2.0))
        );
        assert_eq!(x1.unit.as_deref(), Some("m"));
    }

    #[test]
    fn states_follow_the_order_of_derivatives() {
        let md = parse(DUFFING).unwrap();
        // <Derivatives> lists der(x2) (index 7) first, then der(x1) (index 6).
        assert_eq!(md.derivatives, [6, 5]);
        assert_eq!(md.continuous_states, [2, 1]);
        assert_eq!(md.variables[5].derivative, Some(1));
        assert_eq!(md.outputs, [1]);
        assert_eq!(md.state_position("x2"), Some(0));
        assert_eq!(md.state_position("x1"), Some(1));
        assert_eq!(md.state_position("u"), None);
    }

    #[test]
    fn the_initial_table_of_the_standard() {
        use Causality as C;
        use Variability as V;
        assert_eq!(
            default_initial(C::Parameter, V::Fixed),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::Parameter, V::Tunable),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::CalculatedParameter, V::Tunable),
            Some(Initial::Calculated)
        );
        assert_eq!(
            default_initial(C::Output, V::Constant),
            Some(Initial::Exact)
        );
        assert_eq!(
            default_initial(C::Output, V::Discrete),
            Some(Initial::Calculated)
        );
        assert_eq!(
            default_initial(C::Local, V::Fixed),
            Some(Initial::Calculated)
        );
        assert_eq!(default_initial(C::Input, V::Continuous), None);
        assert_eq!(default_initial(C::Independent, V::Continuous), None);
        assert_eq!(default_initial(C::Parameter, V::Continuous), None);
    }

    #[test]
    fn checks_accept_the_right_variables() {
        let md = parse(DUFFING).unwrap();
        assert_eq!(md.check_input("u").unwrap().name, "u");
        assert_eq!(md.check_readable("x1").unwrap().name, "x1");
        assert_eq!(md.check_readable("x2").unwrap().name, "x2");
        assert_eq!(md.check_parameter("delta").unwrap().name, "delta");
        assert_eq!(md.check_parameter("h").unwrap().name, "h");
        assert_eq!(md.check_start("x1").unwrap().name, "x1");
        assert_eq!(md.check_start("delta").unwrap().name, "delta");
    }

    #[test]
    fn checks_refuse_the_wrong_causality_and_say_what_is_wanted() {
        let md = parse(DUFFING).unwrap();
        let refused = |r: Result<&ScalarVariable>| match r {
            Err(ImportError::WrongCausality { name, wanted, .. }) => (name, wanted),
            other => panic!("expected WrongCausality, got {other:?}"),
        };
        assert_eq!(refused(md.check_input("x1")).0, "x1");
        let (name, wanted) = refused(md.check_parameter("g"));
        assert_eq!(name, "g");
        assert!(wanted.contains("fixed or tunable"));
        refused(md.check_parameter("omega"));
        refused(md.check_parameter("u"));
        refused(md.check_readable("delta"));
        refused(md.check_readable("u"));
        refused(md.check_start("x2"));
        refused(md.check_start("g"));
        let e = md.check_parameter("omega").unwrap_err().to_string();
        assert!(
            e.contains("`omega` has causality calculatedParameter"),
            "{e}"
        );
        assert!(e.starts_with("test.fmu: "), "{e}");
    }

    #[test]
    fn checks_refuse_non_real_variables() {
        let md = parse(DUFFING).unwrap();
        match md.check_parameter("mode") {
            Err(ImportError::WrongType { name, kind, .. }) => {
                assert_eq!((name.as_str(), kind), ("mode", VariableKind::Integer))
            }
            other => panic!("expected WrongType, got {other:?}"),
        }
    }

    #[test]
    fn an_unknown_name_gets_a_did_you_mean_among_the_wanted_kind() {
        let md = parse(DUFFING).unwrap();
        match md.check_parameter("detla") {
            Err(ImportError::UnknownVariable {
                name,
                suggestion,
                allowed,
                wanted,
                ..
            }) => {
                assert_eq!(name, "detla");
                assert_eq!(suggestion.as_deref(), Some("delta"));
                assert_eq!(allowed, ["delta", "h"]);
                assert_eq!(wanted, "parameter");
            }
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
        let e = md.check_input("uu").unwrap_err().to_string();
        assert_eq!(
            e,
            "test.fmu: no variable `uu` in modelDescription.xml; did you mean `u`?; the input variables are: u"
        );
        match md.variable("zzzzzz") {
            Err(ImportError::UnknownVariable { suggestion, .. }) => assert_eq!(suggestion, None),
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
    }

    #[test]
    fn fmi1_and_fmi4_are_refused_by_version() {
        for version in ["1.0", "4.0", "2.1"] {
            let xml =
                format!(r#"<fmiModelDescription fmiVersion="{version}" modelName="m" guid="g"/>"#);
            match parse(&xml) {
                Err(ImportError::UnsupportedVersion { found, .. }) => assert_eq!(found, version),
                other => panic!("expected UnsupportedVersion, got {other:?}"),
            }
        }
        let e = parse(r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g"/>"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("only FMI 2.0 and 3.0 FMUs"), "{e}");
    }

    const DUFFING3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Duffing3" instantiationToken="{tok}"
    generationTool="hand">
  <ModelExchange modelIdentifier="duffing3" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="duffing3_cs" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUState="true" fixedInternalStepSize="1e-4"/>
  <TypeDefinitions>
    <Float64Type name="Position" unit="m" min="-10" max="10" nominal="2"/>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="1e-3"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float64 name="x1" valueReference="2" causality="output" initial="exact" declaredType="Position" start="1" max="5">
      <Alias name="position" description="x1 by another name"/>
    </Float64>
    <Float64 name="x2" valueReference="3" causality="local"/>
    <Float64 name="delta" valueReference="4" causality="parameter" variability="tunable" start="0.3" min="0" description="damping"/>
    <Float64 name="h" valueReference="5" causality="parameter" variability="fixed" start="1e-4"/>
    <Float64 name="der(x1)" valueReference="6" derivative="2"/>
    <Float64 name="der(x2)" valueReference="7" derivative="3"/>
    <Float64 name="omega" valueReference="8" causality="calculatedParameter" variability="fixed"/>
    <Float64 name="g" valueReference="9" variability="constant" start="9.81"/>
    <Float64 name="z" valueReference="10" causality="local"/>
    <UInt16 name="n" valueReference="11" causality="structuralParameter" variability="fixed" start="3"/>
    <Int32 name="mode" valueReference="12" causality="parameter" variability="fixed" start="2"/>
    <Boolean name="on" valueReference="13" causality="parameter" variability="fixed" start="true"/>
    <Float32 name="f32" valueReference="14" causality="output"/>
    <String name="label" valueReference="15" causality="parameter" variability="fixed"><Start value="hi"/></String>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
    <Output valueReference="14"/>
    <ContinuousStateDerivative valueReference="7"/>
    <ContinuousStateDerivative valueReference="6"/>
    <InitialUnknown valueReference="6"/>
    <EventIndicator valueReference="10"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn fmi3_header_interfaces_and_event_indicators() {
        let md = parse(DUFFING3).unwrap();
        assert_eq!(md.version, FmiVersion::Fmi3);
        assert_eq!(md.fmi_version, "3.0");
        assert_eq!(md.guid, "{tok}");
        assert_eq!(md.number_of_event_indicators, 1);
        let me = md.model_exchange.as_ref().unwrap();
        assert_eq!(me.model_identifier, "duffing3");
        assert!(!me.completed_integrator_step_not_needed);
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "duffing3_cs");
        assert!(cs.can_handle_variable_communication_step_size);
        assert!(cs.can_get_and_set_fmu_state);
        assert!(!cs.completed_integrator_step_not_needed);
        assert_eq!(md.default_experiment.step_size, Some(1e-3));
        // needsCompletedIntegratorStep defaults to false: not needed.
        let md = parse(&DUFFING3.replace(r#" needsCompletedIntegratorStep="true""#, "")).unwrap();
        assert!(
            md.model_exchange
                .unwrap()
                .completed_integrator_step_not_needed
        );
        // A 3.0.x version is 3.0.
        let md = parse(&DUFFING3.replace(r#"fmiVersion="3.0""#, r#"fmiVersion="3.0.2""#)).unwrap();
        assert_eq!(md.version, FmiVersion::Fmi3);
    }

    #[test]
    fn fmi3_variables_take_their_kinds_defaults_and_declared_types() {
        let md = parse(DUFFING3).unwrap();
        // 16 elements and one alias.
        assert_eq!(md.variables.len(), 17);
        let x1 = md.variable("x1").unwrap();
        assert_eq!((x1.kind, x1.value_reference), (VariableKind::Float64, 2));
        assert_eq!(
            (x1.start, x1.min, x1.max, x1.nominal),
            (Some(1.0), Some(-10.0), Some(5.0), Some(2.0))
        );
        assert_eq!(x1.unit.as_deref(), Some("m"));
        let alias = md.variable("position").unwrap();
        assert_eq!((alias.value_reference, alias.start), (2, Some(1.0)));
        assert_eq!(alias.description.as_deref(), Some("x1 by another name"));
        let x2 = md.variable("x2").unwrap();
        assert_eq!(
            (x2.variability, x2.initial),
            (Variability::Continuous, Some(Initial::Calculated))
        );
        let mode = md.variable("mode").unwrap();
        assert_eq!(
            (mode.kind, mode.start),
            (
                VariableKind::Int {
                    bits: 32,
                    signed: true
                },
                Some(2.0)
            )
        );
        assert_eq!(mode.kind.to_string(), "Int32");
        let n = md.variable("n").unwrap();
        assert_eq!(n.kind.to_string(), "UInt16");
        assert_eq!(n.causality, Causality::StructuralParameter);
        assert_eq!(n.initial, Some(Initial::Exact));
        assert_eq!(md.variable("on").unwrap().start, Some(1.0));
        assert_eq!(md.variable("label").unwrap().start, None);
        // Non-float variables are discrete by default in 3.0.
        assert_eq!(
            md.variable("label").unwrap().variability,
            Variability::Fixed
        );
        let f32 = md.variable("f32").unwrap();
        assert_eq!(
            (f32.kind, f32.variability),
            (VariableKind::Float32, Variability::Continuous)
        );
        assert!(!f32.kind.is_real() && VariableKind::Float64.is_real());
        assert_eq!(md.real_by_reference(12), None);
        assert_eq!(md.real_by_reference(4).unwrap().name, "delta");
    }

    #[test]
    fn fmi3_states_follow_the_order_of_continuous_state_derivatives() {
        let md = parse(DUFFING3).unwrap();
        let index = |name| md.index_of(name).unwrap();
        // <ContinuousStateDerivative> lists der(x2) first, then der(x1).
        assert_eq!(md.derivatives, [index("der(x2)"), index("der(x1)")]);
        assert_eq!(md.continuous_states, [index("x2"), index("x1")]);
        assert_eq!(md.variables[index("der(x1)")].derivative, Some(index("x1")));
        assert_eq!(md.outputs, [index("x1"), index("f32")]);
        assert_eq!(md.state_position("x2"), Some(0));
        assert_eq!(md.state_position("x1"), Some(1));
    }

    #[test]
    fn fmi3_checks_map_the_causalities_as_2_0_does() {
        let md = parse(DUFFING3).unwrap();
        assert_eq!(md.check_input("u").unwrap().name, "u");
        assert_eq!(md.check_readable("x1").unwrap().name, "x1");
        assert_eq!(md.check_readable("x2").unwrap().name, "x2");
        assert_eq!(md.check_parameter("delta").unwrap().name, "delta");
        assert_eq!(md.check_parameter("h").unwrap().name, "h");
        assert_eq!(md.check_start("x1").unwrap().name, "x1");
        let refused = |r: Result<&ScalarVariable>| match r {
            Err(ImportError::WrongCausality { name, wanted, .. }) => (name, wanted),
            other => panic!("expected WrongCausality, got {other:?}"),
        };
        refused(md.check_input("x1"));
        refused(md.check_parameter("omega"));
        refused(md.check_parameter("g"));
        refused(md.check_readable("delta"));
        refused(md.check_start("x2"));
        match md.check_parameter("f32") {
            Err(ImportError::WrongType { kind, .. }) => assert_eq!(kind, VariableKind::Float32),
            other => panic!("expected WrongType, got {other:?}"),
        }
        let e = md.check_parameter("f32").unwrap_err().to_string();
        assert!(
            e.contains("of type Float32") && e.contains("Float64"),
            "{e}"
        );
        // A structural parameter: settable in configuration mode only, refused saying so.
        let md = parse(&DUFFING3.replace(
            r#"<UInt16 name="n" valueReference="11" causality="structuralParameter" variability="fixed" start="3"/>"#,
            r#"<Float64 name="n" valueReference="11" causality="structuralParameter" variability="tunable" start="3"/>"#,
        ))
        .unwrap();
        let (name, wanted) = refused(md.check_parameter("n"));
        assert_eq!(name, "n");
        assert!(wanted.contains("configuration mode"), "{wanted}");
        refused(md.check_start("n"));
        let e = md.check_parameter("n").unwrap_err().to_string();
        assert!(e.contains("`n` has causality structuralParameter"), "{e}");
        // Did-you-mean among the 3.0 parameters.
        match md.check_parameter("detla") {
            Err(ImportError::UnknownVariable {
                suggestion,
                allowed,
                ..
            }) => {
                assert_eq!(suggestion.as_deref(), Some("delta"));
                assert_eq!(allowed, ["delta", "h"]);
            }
            other => panic!("expected UnknownVariable, got {other:?}"),
        }
    }

    #[test]
    fn fmi3_refuses_arrays_naming_the_variable() {
        let xml = DUFFING3.replace(
            r#"<Float64 name="z" valueReference="10" causality="local"/>"#,
            "<Float64 name=\"z\" valueReference=\"10\" causality=\"local\">\n<Dimension start=\"3\"/></Float64>",
        );
        match parse(&xml) {
            Err(ImportError::ArrayVariable { name, line, .. }) => {
                assert_eq!(name, "z");
                assert_eq!(line, 25);
            }
            other => panic!("expected ArrayVariable, got {other:?}"),
        }
        let e = parse(&xml).unwrap_err().to_string();
        assert!(e.contains("`z` is an array"), "{e}");
    }

    #[test]
    fn fmi3_structure_errors_name_the_reference() {
        let (line, message) = malformed(&DUFFING3.replace(
            r#"<Output valueReference="14"/>"#,
            r#"<Output valueReference="99"/>"#,
        ));
        assert_eq!(line, 33);
        assert!(
            message.contains(r#"<Output valueReference="99"> names no variable"#),
            "{message}"
        );
        let (_, message) = malformed(&DUFFING3.replace(
            r#"<ContinuousStateDerivative valueReference="6"/>"#,
            r#"<ContinuousStateDerivative valueReference="4"/>"#,
        ));
        assert!(
            message.contains("`delta`, which has no `derivative`"),
            "{message}"
        );
        let (line, message) =
            malformed(&DUFFING3.replace(r#"derivative="3""#, r#"derivative="42""#));
        assert_eq!(line, 21);
        assert!(
            message.contains("`derivative` of `der(x2)` is 42"),
            "{message}"
        );
        let (_, message) = malformed(&DUFFING3.replace(
            r#"valueReference="10" causality="local""#,
            r#"valueReference="9" causality="local""#,
        ));
        assert!(
            message.contains("`z` has valueReference 9, which `g` has already"),
            "{message}"
        );
        let (_, message) = malformed(&DUFFING3.replace("<Float32 ", "<Real "));
        assert!(message.contains("holds <Real>"), "{message}");
        let (_, message) = malformed(&DUFFING3.replace(r#"instantiationToken="{tok}""#, ""));
        assert!(message.contains("`instantiationToken`"), "{message}");
        let (_, message) = malformed(&DUFFING3.replace(
            r#"causality="output" initial"#,
            r#"causality="state" initial"#,
        ));
        assert!(message.contains("structuralParameter"), "{message}");
        let (_, message) =
            malformed(&DUFFING3.replace(r#"declaredType="Position""#, r#"declaredType="Length""#));
        assert!(message.contains(r#"declaredType "Length""#), "{message}");
    }

    #[test]
    fn errors_carry_the_line() {
        // Not XML: the unclosed element, reported where the parser stopped.
        let (line, _) = malformed(
            "<fmiModelDescription fmiVersion=\"2.0\">\n<ModelVariables>\n</fmiModelDescription>",
        );
        assert_eq!(line, 3);
        let (line, message) = malformed(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n\
             <ScalarVariable name=\"a\" valueReference=\"0\"><Real/></ScalarVariable>\n\
             <ScalarVariable name=\"b\" valueReference=\"x\"><Real/></ScalarVariable>\n\
             </ModelVariables></fmiModelDescription>",
        );
        assert_eq!(line, 4);
        assert!(
            message.contains("`valueReference`") && message.contains("\"x\""),
            "{message}"
        );
        let (line, message) = malformed(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n\n\
             <ScalarVariable name=\"a\" valueReference=\"0\" causality=\"state\"><Real/></ScalarVariable>\n\
             </ModelVariables></fmiModelDescription>",
        );
        assert_eq!(line, 4);
        assert!(message.contains("allowed: parameter"), "{message}");
        let (line, message) = malformed("<fmiModelDescription\n fmiVersion=\"2.0\" guid=\"g\"/>");
        assert_eq!(line, 1);
        assert!(message.contains("`modelName`"), "{message}");
        let (line, message) = malformed("<model fmiVersion=\"2.0\"/>");
        assert_eq!(line, 1);
        assert!(message.contains("<fmiModelDescription>"), "{message}");
    }

    #[test]
    fn structure_errors_name_the_index() {
        let head = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n\
                    <ScalarVariable name=\"x\" valueReference=\"0\"><Real/></ScalarVariable>\n\
                    <ScalarVariable name=\"dx\" valueReference=\"1\"><Real derivative=\"DERIV\"/></ScalarVariable>\n\
                    </ModelVariables>\n<ModelStructure><Derivatives>\n<Unknown index=\"INDEX\"/>\n\
                    </Derivatives></ModelStructure></fmiModelDescription>";
        let xml = |d: &str, i: &str| head.replace("DERIV", d).replace("INDEX", i);
        let md = parse(&xml("1", "2")).unwrap();
        assert_eq!(
            (md.derivatives.as_slice(), md.continuous_states.as_slice()),
            (&[1][..], &[0][..])
        );
        let (line, message) = malformed(&xml("1", "3"));
        assert_eq!(line, 7);
        assert!(message.contains("numbered 1 to 2"), "{message}");
        let (line, message) = malformed(&xml("9", "2"));
        assert_eq!(line, 4);
        assert!(message.contains("`derivative` is 9"), "{message}");
        let (line, message) = malformed(&xml("1", "1"));
        assert_eq!(line, 7);
        assert!(
            message.contains("`x`, which has no `derivative`"),
            "{message}"
        );
    }

    #[test]
    fn a_variable_needs_a_type_element_and_a_known_declared_type() {
        let (_, message) = malformed(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables>\
             <ScalarVariable name=\"a\" valueReference=\"0\"/></ModelVariables></fmiModelDescription>",
        );
        assert!(message.contains("`a` has no type element"), "{message}");
        let (_, message) = malformed(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><ModelVariables>\
             <ScalarVariable name=\"a\" valueReference=\"0\"><Real declaredType=\"T\"/></ScalarVariable>\
             </ModelVariables></fmiModelDescription>",
        );
        assert!(message.contains("declaredType \"T\""), "{message}");
    }
}
