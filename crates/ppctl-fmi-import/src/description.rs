//! The model description of an FMI 2.0 FMU (`modelDescription.xml`): what the FMU is called,
//! its interfaces, its variables and which of them are the continuous states.
//!
//! Attribute defaults are those of the FMI 2.0.x standard (§2.2.7): `causality` is `local`,
//! `variability` is `continuous`, and `initial` follows the standard's table from the two
//! ([`default_initial`]). A variable with a `declaredType` takes `min`, `max`, `nominal` and
//! `unit` from that `<SimpleType>` unless it gives its own. The continuous states are read from
//! `<ModelStructure><Derivatives>`: the $i$-th `<Unknown>` names the derivative
//! $\dot x_i$, and its `derivative` attribute names $x_i$.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use crate::error::{ImportError, Result};

/// `causality` of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// `parameter`: set by the environment before initialisation (fixed) or at events
    /// (tunable).
    Parameter,
    /// `calculatedParameter`: computed by the FMU from parameters; read-only.
    CalculatedParameter,
    /// `input`: set by the environment at any time.
    Input,
    /// `output`: computed by the FMU, to be read.
    Output,
    /// `local` (the default): internal, readable for inspection; continuous states often are.
    Local,
    /// `independent`: the time.
    Independent,
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        })
    }
}

/// `variability` of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// `constant`: never changes; cannot be set.
    Constant,
    /// `fixed`: settable only before initialisation (`fmi2EnterInitializationMode`).
    Fixed,
    /// `tunable`: settable before initialisation and at events.
    Tunable,
    /// `discrete`: changes only at events.
    Discrete,
    /// `continuous` (the default): may change at any time; only Real variables can be.
    Continuous,
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        })
    }
}

/// `initial` of a variable: how its start value is meant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// `exact`: initialised with `start`; settable before initialisation.
    Exact,
    /// `approx`: `start` is an iteration start value; settable before initialisation.
    Approx,
    /// `calculated`: computed by the FMU during initialisation.
    Calculated,
}

impl fmt::Display for Initial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        })
    }
}

/// The type element of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableKind {
    /// `<Real>`.
    Real,
    /// `<Integer>`.
    Integer,
    /// `<Boolean>`.
    Boolean,
    /// `<String>`.
    String,
    /// `<Enumeration>`.
    Enumeration,
}

impl fmt::Display for VariableKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            VariableKind::Real => "Real",
            VariableKind::Integer => "Integer",
            VariableKind::Boolean => "Boolean",
            VariableKind::String => "String",
            VariableKind::Enumeration => "Enumeration",
        })
    }
}

/// One `<ScalarVariable>`.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ScalarVariable {
    /// `name`, unique in the FMU.
    pub name: String,
    /// `valueReference`, the handle `fmi2GetReal`/`fmi2SetReal` take. Aliases share one.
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
    /// `start`, as a number (Boolean `true` is 1; [`None`] for String variables).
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
    /// [`ModelDescription::variables`], 0-based) of that state; from the 1-based `derivative`
    /// attribute.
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
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `completedIntegratorStepNotNeeded` (model exchange only; `false` otherwise).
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

/// A parsed `modelDescription.xml` (FMI 2.0).
///
/// Indices into [`variables`](Self::variables) are 0-based; the XML's are 1-based.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct ModelDescription {
    /// The FMU file the description came from, named in every error.
    pub path: PathBuf,
    /// `fmiVersion`: always `2.0` (anything else is refused).
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`, which the binary checks at `fmi2Instantiate`.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// `numberOfEventIndicators` (default 0).
    pub number_of_event_indicators: usize,
    /// `<ModelExchange>`, if the FMU offers it.
    pub model_exchange: Option<Interface>,
    /// `<CoSimulation>`, if the FMU offers it.
    pub co_simulation: Option<Interface>,
    /// `<DefaultExperiment>` (all [`None`] when absent).
    pub default_experiment: DefaultExperiment,
    /// `<ModelVariables>`, in order.
    pub variables: Vec<ScalarVariable>,
    /// `<ModelStructure><Outputs>`: indices into `variables`.
    pub outputs: Vec<usize>,
    /// `<ModelStructure><Derivatives>`: indices into `variables` of $\dot x_1, …, \dot x_n$,
    /// the order of `fmi2GetDerivatives`.
    pub derivatives: Vec<usize>,
    /// The continuous states $x_1, …, x_n$ (indices into `variables`), in the order of
    /// `fmi2GetContinuousStates`: the `derivative` attribute of each of `derivatives`.
    pub continuous_states: Vec<usize>,
}

/// The names listed in an unknown-variable error at most.
const MAX_LISTED: usize = 40;

/// The standard's default `initial` for a causality and variability (FMI 2.0.x, §2.2.7, the
/// table after the definition of `initial`): cases A (`exact`), B and C (`calculated`);
/// [`None`] for D and E (inputs, the independent variable) and the combinations the standard
/// does not allow.
pub fn default_initial(causality: Causality, variability: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (variability, causality) {
        (V::Constant, C::Output | C::Local) => Some(Initial::Exact),
        (V::Fixed | V::Tunable, C::Parameter) => Some(Initial::Exact),
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => Some(Initial::Calculated),
        (V::Discrete | V::Continuous, C::Output | C::Local) => Some(Initial::Calculated),
        _ => None,
    }
}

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
    /// `derivative`. An `fmiVersion` other than `2.0` gives
    /// [`ImportError::UnsupportedVersion`].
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

    /// The first Real variable with value reference `vr` (aliases share one).
    pub fn real_by_reference(&self, vr: u32) -> Option<&ScalarVariable> {
        self.variables
            .iter()
            .find(|v| v.value_reference == vr && v.kind == VariableKind::Real)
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
            v.causality == Causality::Input && v.kind == VariableKind::Real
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
        let v = self.find(name, "output or local", |v| {
            ok(v) && v.kind == VariableKind::Real
        })?;
        self.real(v)?;
        if !ok(v) {
            return Err(self.wrong_causality(v, "an output or a local variable"));
        }
        Ok(v)
    }

    /// The variable `name`, checked to be a Real parameter whose start value ppctl may set.
    ///
    /// ppctl sets parameters once, before `fmi2EnterInitializationMode`, where FMI 2.0 lets
    /// both `fixed` and `tunable` parameters be set. Refused: other causalities (a
    /// `calculatedParameter` is computed by the FMU), and a parameter of any other variability
    /// (which the standard does not allow).
    pub fn check_parameter(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.causality == Causality::Parameter
                && matches!(v.variability, Variability::Fixed | Variability::Tunable)
        };
        let v = self.find(name, "parameter", |v| ok(v) && v.kind == VariableKind::Real)?;
        self.real(v)?;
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
    /// `exact` or `approx` that is not constant (how a plant's initial state is set).
    pub fn check_start(&self, name: &str) -> Result<&ScalarVariable> {
        let ok = |v: &ScalarVariable| {
            v.variability != Variability::Constant
                && (matches!(v.causality, Causality::Input | Causality::Parameter)
                    || matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        };
        let v = self.find(name, "settable", |v| ok(v) && v.kind == VariableKind::Real)?;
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
        if v.kind == VariableKind::Real {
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

/// A `<SimpleType>`'s attributes that a variable inherits.
#[derive(Default)]
struct SimpleType {
    min: Option<f64>,
    max: Option<f64>,
    nominal: Option<f64>,
    unit: Option<String>,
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
        if fmi_version != "2.0" {
            return Err(ImportError::UnsupportedVersion {
                path: self.path.to_path_buf(),
                found: fmi_version,
            });
        }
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
        let default_experiment = match Self::child(root, "DefaultExperiment") {
            None => DefaultExperiment::default(),
            Some(node) => DefaultExperiment {
                start_time: self.number(node, "startTime")?,
                stop_time: self.number(node, "stopTime")?,
                tolerance: self.number(node, "tolerance")?,
                step_size: self.number(node, "stepSize")?,
            },
        };
        Ok(ModelDescription {
            path: self.path.to_path_buf(),
            fmi_version,
            model_name: self.required(root, "modelName")?.to_string(),
            guid: self.required(root, "guid")?.to_string(),
            description: root.attribute("description").map(str::to_string),
            generation_tool: root.attribute("generationTool").map(str::to_string),
            number_of_event_indicators: self.integer(root, "numberOfEventIndicators")?.unwrap_or(0),
            model_exchange: Self::child(root, "ModelExchange")
                .map(|n| self.interface(n))
                .transpose()?,
            co_simulation: Self::child(root, "CoSimulation")
                .map(|n| self.interface(n))
                .transpose()?,
            default_experiment,
            variables,
            outputs,
            derivatives,
            continuous_states,
        })
    }

    fn interface(&self, node: Node<'_, 'x>) -> Result<Interface> {
        Ok(Interface {
            model_identifier: self.required(node, "modelIdentifier")?.to_string(),
            needs_execution_tool: self.boolean(node, "needsExecutionTool")?,
            can_be_instantiated_only_once_per_process: self
                .boolean(node, "canBeInstantiatedOnlyOncePerProcess")?,
            can_get_and_set_fmu_state: self.boolean(node, "canGetAndSetFMUstate")?,
            completed_integrator_step_not_needed: self
                .boolean(node, "completedIntegratorStepNotNeeded")?,
            can_handle_variable_communication_step_size: self
                .boolean(node, "canHandleVariableCommunicationStepSize")?,
        })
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
        let value_reference = self
            .integer::<u32>(node, "valueReference")?
            .ok_or_else(|| {
                self.error(
                    node,
                    format!("variable `{name}` has no `valueReference` attribute"),
                )
            })?;
        let causality = match node.attribute("causality").unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            other => {
                return Err(self.error(node, format!(
                    "variable `{name}` has causality \"{other}\"; allowed: parameter, calculatedParameter, input, output, local, independent"
                )))
            }
        };
        let variability = match node.attribute("variability").unwrap_or("continuous") {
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
        };
        let initial = match node.attribute("initial") {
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
        };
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
        let inherited = match element.attribute("declaredType") {
            None => None,
            Some(t) => Some(types.get(t).ok_or_else(|| {
                self.error(
                    element,
                    format!("variable `{name}` has declaredType \"{t}\", which <TypeDefinitions> does not define"),
                )
            })?),
        };
        let start = match kind {
            VariableKind::String => None,
            VariableKind::Boolean => self.boolean(element, "start").map(|b| {
                element
                    .attribute("start")
                    .map(|_| if b { 1.0 } else { 0.0 })
            })?,
            _ => self.number(element, "start")?,
        };
        let or_inherited = |own: Option<f64>, pick: fn(&SimpleType) -> Option<f64>| {
            own.or_else(|| inherited.and_then(pick))
        };
        let variable = ScalarVariable {
            description: node.attribute("description").map(str::to_string),
            value_reference,
            causality,
            variability,
            initial,
            kind,
            start,
            min: or_inherited(self.number(element, "min")?, |t| t.min),
            max: or_inherited(self.number(element, "max")?, |t| t.max),
            nominal: or_inherited(self.number(element, "nominal")?, |t| t.nominal),
            unit: element
                .attribute("unit")
                .map(str::to_string)
                .or_else(|| inherited.and_then(|t| t.unit.clone())),
            derivative: None,
            name,
        };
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
    fn fmi3_and_fmi1_are_refused_by_version() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t"/>"#;
        match parse(xml) {
            Err(ImportError::UnsupportedVersion { found, .. }) => assert_eq!(found, "3.0"),
            other => panic!("expected UnsupportedVersion, got {other:?}"),
        }
        let xml = r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g"/>"#;
        assert!(matches!(
            parse(xml),
            Err(ImportError::UnsupportedVersion { .. })
        ));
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
