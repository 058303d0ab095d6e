//! Reads `modelDescription.xml` into a [`ModelDescription`].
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
use std::path::Path;

use roxmltree::{Document, Node};

use crate::description::{DefaultExperiment, Interface, ModelDescription, ScalarVariable};
use crate::error::{ImportError, Result};
use crate::variable::{default_initial, Causality, FmiVersion, Initial, Variability, VariableKind};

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
    use crate::test_support::{malformed, parse, DUFFING, DUFFING3};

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
